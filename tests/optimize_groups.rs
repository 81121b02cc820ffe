//! Products with separate cooling regions (`docs/optimizer.md`, "Products
//! with separate cooling regions"): one stroke per group, each optimized in
//! its own window with its own amount, joined by travel with the nozzle
//! off, the whole path evaluated on the whole product; `--strokes 1` and
//! products of one group are optimized as before, to the byte.

mod common;

use common::{read_json, timplan};
use timplan::model::{Model, ModelOptions};
use timplan::optimize::groups::{Strokes, optimize_groups, separate_groups, travel_mm};
use timplan::optimize::runs::{Progress, RunsConfig, SegmentRange};
use timplan::optimize::split::Joined;
use timplan::product::Product;

/// Two 8 × 8 mm pads 6 mm apart (more than two 2 mm beads), and a third
/// pad 3 mm from the second (their grown outlines overlap).
const THREE_PADS: &str = r#"
name = "three pads"
[domain]
width = 40.0
height = 14.0
cell = 0.8
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
name = "left"
outer = [[3.0, 3.0], [11.0, 3.0], [11.0, 11.0], [3.0, 11.0]]
[[cooling]]
name = "middle"
outer = [[17.0, 3.0], [25.0, 3.0], [25.0, 11.0], [17.0, 11.0]]
[[cooling]]
name = "right"
outer = [[28.0, 3.0], [36.0, 3.0], [36.0, 11.0], [28.0, 11.0]]
"#;

const ONE_PAD: &str = r#"
name = "one pad"
[domain]
width = 20.0
height = 16.0
cell = 0.8
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[3.0, 3.0], [17.0, 3.0], [17.0, 13.0], [3.0, 13.0]]
"#;

fn config() -> RunsConfig {
    RunsConfig {
        runs: 2,
        evaluations: 30,
        segments: SegmentRange { min: 3, max: 4 },
        seed: 5,
        ..RunsConfig::default()
    }
}

fn three_pads() -> Product {
    Product::from_toml_str(THREE_PADS, "three pads").unwrap()
}

#[test]
fn separate_pads_get_a_stroke_each_in_their_windows() {
    let product = three_pads();
    let groups = separate_groups(&product, Strokes::Auto).unwrap();
    let members: Vec<_> = groups.iter().map(|g| g.regions.clone()).collect();
    assert_eq!(members, vec![vec![0], vec![1, 2]]);
    let progress = Progress::default();
    let result = optimize_groups(
        &product,
        &groups,
        ModelOptions::default(),
        &config(),
        Some(2),
        &progress,
        None,
    )
    .unwrap();
    assert_eq!(result.joined, Joined::Travel);
    assert_eq!(progress.evaluations(), 2 * 2 * 30);
    assert_eq!(result.path.strokes.len(), 2);
    // Each stroke is its group's best stroke, shifted back to the product
    // (maybe laid backwards), and lies in its group's window.
    for stroke in &result.path.strokes {
        let owner = result
            .areas
            .iter()
            .find(|a| {
                let best = &a.runs.best_path().path.strokes[0];
                let shifted: Vec<_> = best
                    .iter()
                    .map(|p| [p[0] + a.origin[0], p[1] + a.origin[1]])
                    .collect();
                let back: Vec<_> = shifted.iter().rev().copied().collect();
                *stroke == shifted || *stroke == back
            })
            .expect("every stroke is a group's best stroke");
        let w = owner.window;
        assert!(
            stroke
                .iter()
                .all(|p| p[0] >= w[0] && p[0] <= w[2] && p[1] >= w[1] && p[1] <= w[3])
        );
    }
    // Each group with its own amount: its own cooling area × the gap.
    let amounts: Vec<f64> = result
        .areas
        .iter()
        .map(|a| a.runs.best_path().evaluation.metrics.amount_mm3)
        .collect();
    assert!((amounts[0] - 32.0).abs() < 1e-9, "{amounts:?}");
    assert!((amounts[1] - 64.0).abs() < 1e-9, "{amounts:?}");
    // ... and each stroke lays its group's amount in the whole path, at
    // one λ along the stroke.
    let lambdas = result.path.lambda_mm3_per_mm.as_ref().unwrap();
    let lengths = result.path.segment_lengths();
    for ((stroke, lambda), length) in result.path.strokes.iter().zip(lambdas).zip(&lengths) {
        assert!(lambda.iter().all(|l| *l == lambda[0]));
        let laid: f64 = lambda.iter().zip(length).map(|(l, s)| l * s).sum();
        let group = if stroke[0][0] < 14.0 { 32.0 } else { 64.0 };
        assert!((laid - group).abs() < 1e-9, "{laid} vs {group}");
    }
    // The whole path on the whole product, with the whole product's amount.
    let whole = Model::new(&product, ModelOptions::default());
    let again = whole
        .evaluate(&result.path, &mut whole.workspace())
        .unwrap();
    assert_eq!(again, result.evaluation);
    assert!((result.evaluation.metrics.amount_mm3 - 96.0).abs() < 1e-9);
}

#[test]
fn threads_never_change_a_grouped_result() {
    let product = three_pads();
    let groups = separate_groups(&product, Strokes::Auto).unwrap();
    let run = |threads| {
        optimize_groups(
            &product,
            &groups,
            ModelOptions::default(),
            &config(),
            Some(threads),
            &Progress::default(),
            None,
        )
        .unwrap()
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.path, three.path);
    assert_eq!(one.evaluation, three.evaluation);
    for (a, b) in one.areas.iter().zip(&three.areas) {
        assert_eq!(a.runs, b.runs);
    }
}

#[test]
fn one_group_one_stroke_or_split_tables_mean_no_groups() {
    let one = Product::from_toml_str(ONE_PAD, "one pad").unwrap();
    assert_eq!(one.cooling_groups().len(), 1);
    assert!(separate_groups(&one, Strokes::Auto).is_none());
    assert!(separate_groups(&three_pads(), Strokes::One).is_none());
    let split = format!(
        "{THREE_PADS}[[split]]\nwindow = [0.0, 0.0, 14.0, 14.0]\n\
         [[split]]\nwindow = [14.0, 0.0, 40.0, 14.0]\n"
    );
    let split = Product::from_toml_str(&split, "split").unwrap();
    assert!(separate_groups(&split, Strokes::Auto).is_none());
}

fn optimize_cli(product: &std::path::Path, out: &std::path::Path, extra: &[&str]) {
    let mut args = vec![
        "optimize",
        product.to_str().unwrap(),
        "--runs",
        "2",
        "--evals",
        "30",
        "--segments",
        "3..4",
        "--seed",
        "5",
        "--quiet",
        "--force",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = timplan(&args);
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn a_product_of_one_group_gives_the_same_bytes_with_strokes_auto_and_1() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("pad.toml");
    std::fs::write(&product, ONE_PAD).unwrap();
    let (auto, one) = (dir.path().join("auto"), dir.path().join("one"));
    optimize_cli(&product, &auto, &[]);
    optimize_cli(&product, &one, &["--strokes", "1"]);
    for file in ["best.json", "runs.csv", "best.svg"] {
        assert_eq!(
            std::fs::read(auto.join(file)).unwrap(),
            std::fs::read(one.join(file)).unwrap(),
            "{file}"
        );
    }
    let best = read_json(&auto.join("best.json"));
    assert!(best["config"].get("strokes").is_none());
    assert!(best.get("travel_mm").is_none());
}

#[test]
fn the_command_line_writes_a_stroke_per_group_and_draws_the_travel_dashed() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("pads.toml");
    std::fs::write(&product, THREE_PADS).unwrap();
    let out = dir.path().join("auto");
    optimize_cli(&product, &out, &[]);
    let best = read_json(&out.join("best.json"));
    let strokes = best["strokes"].as_array().unwrap();
    assert_eq!(strokes.len(), 2);
    assert_eq!(best["config"]["strokes"], "auto");
    let areas = best["areas"].as_array().unwrap();
    assert_eq!(areas.len(), 2);
    assert_eq!(areas[0]["group"], 0);
    assert_eq!(areas[1]["cooling"], serde_json::json!(["middle", "right"]));
    // travel_mm is the rapid from the first stroke's end to the second's start.
    let path = timplan::path::Path::load(&out.join("best.json")).unwrap();
    assert_eq!(
        best["travel_mm"].as_f64().unwrap(),
        travel_mm(&path.strokes)
    );
    // best.json is a path that `evaluate` scores as optimize did.
    let evaluate = timplan(&[
        "evaluate",
        product.to_str().unwrap(),
        out.join("best.json").to_str().unwrap(),
        "--json",
    ]);
    let metrics: serde_json::Value = serde_json::from_slice(&evaluate.stdout).unwrap();
    assert_eq!(metrics["objective"], best["metrics"]["objective"]);
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(csv.starts_with("group,run,"), "{csv}");
    assert_eq!(csv.lines().count(), 1 + 2 * 2);
    // The travel is drawn once, dashed, from the end of one stroke to the
    // start of the next.
    let svg = std::fs::read_to_string(out.join("best.svg")).unwrap();
    let travel = svg
        .split("class=\"travel\"")
        .nth(1)
        .expect("a travel group");
    assert!(
        travel
            .split('>')
            .next()
            .unwrap()
            .contains("stroke-dasharray")
    );
    let group = &travel[..travel.find("</g>").unwrap()];
    assert_eq!(group.matches("<polyline").count(), 1);

    let single = dir.path().join("one");
    optimize_cli(&product, &single, &["--strokes", "1"]);
    let best = read_json(&single.join("best.json"));
    assert_eq!(best["strokes"].as_array().unwrap().len(), 1);
    assert_eq!(best["config"]["strokes"], "1");
    assert!(best.get("areas").is_none());
    let svg = std::fs::read_to_string(single.join("best.svg")).unwrap();
    assert!(!svg.contains("class=\"travel\""));
}

#[test]
fn with_a_machine_the_joined_path_lays_each_groups_amount_at_its_own_feed() {
    // docs/programs.md, Dispenser kinds: the joined path carries each
    // group's amount per stroke, and the machine runs each stroke at the
    // feed that lays it (32 and 64 mm³ here), not one bead over both.
    let product = three_pads();
    let groups = separate_groups(&product, Strokes::Auto).unwrap();
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/linuxcnc-gantry.toml");
    let profile = timplan::machine::Profile::load(&file).unwrap();
    let result = optimize_groups(
        &product,
        &groups,
        ModelOptions::default(),
        &config(),
        Some(2),
        &Progress::default(),
        Some((&profile, Default::default())),
    )
    .unwrap();
    let score = result.machine.as_ref().expect("scored on the machine");
    assert_eq!(score.feeds.len(), 2);
    assert_ne!(score.feeds[0], score.feeds[1]);
    let run = &score.as_run;
    assert_eq!(run.strokes.len(), 2);
    let lambdas = run.lambda_mm3_per_mm.as_ref().unwrap();
    for (stroke, lambda) in run.strokes.iter().zip(lambdas) {
        let bead: f64 = stroke
            .windows(2)
            .zip(lambda)
            .map(|(w, l)| l * timplan::geom::dist(w[0], w[1]))
            .sum();
        // This stroke's dwell dots stand at its ends.
        let ends = [stroke[0], stroke[stroke.len() - 1]];
        let dots: f64 = run
            .dots
            .iter()
            .filter(|d| ends.iter().any(|e| timplan::geom::dist(*e, d.at) < 1e-6))
            .map(|d| d.volume_mm3)
            .sum();
        let group = if stroke[0][0] < 14.0 { 32.0 } else { 64.0 };
        let laid = bead + dots;
        assert!(
            (laid - group).abs() <= 1e-6 * group,
            "a stroke lays {laid} mm³, its group's amount is {group} mm³"
        );
    }
}
