//! The delivered path (`docs/optimizer.md`, "Paths that hold under
//! physics"): every run's finalists scored under both models, the usable
//! one of least `R = max(L_heuristic, L_hele-shaw)` selected, then
//! polished on `R` without ever ending worse; the outputs give both
//! models.

mod common;

use common::{read_json, timplan};
use timplan::model::{Model, ModelOptions, crosscheck};
use timplan::optimize::deliver::Selection;
use timplan::optimize::runs::{Problem, Progress, Runs, RunsConfig, SegmentRange, optimize};
use timplan::product::Product;

/// A ring pad round a bolt boss (the kind of part where the heuristic's
/// last escape channel traps air under Hele-Shaw), small enough for a test.
fn ring() -> Product {
    let circle = |r: f64| common::circle_ring([12.0, 12.0], r, 24);
    let text = format!(
        "name = \"ring\"\n[domain]\nwidth = 24.0\nheight = 24.0\ncell = 0.8\n[process]\n\
         gap = 0.25\nbead_width = 1.6\n[[cooling]]\nouter = {}\nholes = [{}]\n[[taboo]]\n\
         circle = {{ center = [12.0, 12.0], radius = 2.0 }}\n",
        circle(10.0),
        circle(3.5)
    );
    Product::from_toml_str(&text, "ring.toml").unwrap()
}

fn config(selection: Selection, threads_seed: u64) -> RunsConfig {
    RunsConfig {
        runs: 4,
        evaluations: 300,
        segments: SegmentRange { min: 5, max: 6 },
        seed: threads_seed,
        selection,
        ..RunsConfig::default()
    }
}

fn run(product: &Product, config: &RunsConfig, threads: usize) -> Runs {
    let model = Model::new(product, ModelOptions::default());
    let problem = Problem::whole(&model, product.domain.width, product.domain.height);
    optimize(&problem, config, Some(threads), &Progress::default()).unwrap()
}

#[test]
fn the_selected_path_has_the_least_r_among_the_usable_finalists() {
    let product = ring();
    let runs = run(
        &product,
        &config(Selection::Robust { polish_share: 0.0 }, 1),
        2,
    );
    let d = runs.delivered.as_ref().expect("a delivered path");
    // Score every finalist under both models anew, independently of the
    // selection's own code, and find the least R among the usable.
    let heuristic = Model::new(&product, ModelOptions::default());
    let hele_shaw = crosscheck::hele_shaw_of(&heuristic);
    let mut best: Option<(f64, usize, usize)> = None;
    let mut count = 0;
    for r in &runs.runs {
        for (place, f) in r.finalists.iter().enumerate() {
            count += 1;
            let h = heuristic
                .evaluate(&f.path, &mut heuristic.workspace())
                .unwrap();
            let s = hele_shaw
                .evaluate(&f.path, &mut hele_shaw.workspace())
                .unwrap();
            assert_eq!(h.objective, f.evaluation.objective);
            let rr = h.objective.max(s.objective);
            if h.metrics.converged && s.metrics.converged && best.is_none_or(|(b, _, _)| rr < b) {
                best = Some((rr, r.run, place));
            }
        }
    }
    assert!(
        count > runs.runs.len(),
        "each run keeps more than its best: {count}"
    );
    assert_eq!(d.candidates, count);
    let (r, run, place) = best.expect("a usable finalist");
    assert_eq!(
        (d.judged.r, d.judged.run, d.judged.place),
        (r, run, Some(place))
    );
    assert!(d.usable() && runs.converged);
    assert_eq!(d.polish.evaluations, 0);
}

#[test]
fn the_polish_ends_at_or_below_the_selected_path_and_holds_under_hele_shaw() {
    let product = ring();
    let runs = run(
        &product,
        &config(Selection::Robust { polish_share: 0.05 }, 2),
        2,
    );
    let d = runs.delivered.as_ref().unwrap();
    assert_eq!(d.polish.evaluations, 60, "5 % of 4 × 300");
    assert!(d.polish.to <= d.polish.from, "{:?}", d.polish);
    assert!(d.usable());
    assert!(
        d.judged.hele_shaw.metrics.void <= 0.005,
        "{:?}",
        d.judged.hele_shaw.metrics
    );
    // best_path() is the delivered path, whatever run it came from.
    assert_eq!(runs.best_path().path, d.judged.best.path);
    assert_eq!(runs.best_run, d.judged.run);
}

#[test]
fn the_delivered_path_is_the_same_on_one_thread_and_on_two() {
    let product = ring();
    let c = config(Selection::ROBUST, 3);
    let (one, two) = (run(&product, &c, 1), run(&product, &c, 2));
    assert_eq!(one.delivered, two.delivered);
}

#[test]
fn the_heuristic_selection_delivers_nothing_new() {
    let product = ring();
    let runs = run(&product, &config(Selection::Heuristic, 1), 2);
    assert!(runs.delivered.is_none());
    assert!(runs.runs.iter().all(|r| !r.finalists.is_empty()));
}

#[test]
fn best_json_gives_both_models_and_r_and_heuristic_gives_the_papers_rule() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("ring.toml");
    std::fs::write(
        &product,
        r#"name = "square"
[domain]
width = 20.0
height = 20.0
[process]
gap = 0.3
bead_width = 1.8
[[cooling]]
outer = [[4.0, 4.0], [16.0, 4.0], [16.0, 16.0], [4.0, 16.0]]
"#,
    )
    .unwrap();
    let p = product.to_str().unwrap();
    let out = dir.path().join("o");
    let o = timplan(&[
        "optimize",
        p,
        "--runs",
        "2",
        "--evals",
        "200",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("delivered path (robust selection)"), "{text}");
    assert!(text.contains("Hele-Shaw: coverage"), "{text}");
    let best = read_json(&out.join("best.json"));
    let d = &best["delivered"];
    let (h, s) = (
        d["heuristic"]["objective"].as_f64().unwrap(),
        d["hele_shaw"]["objective"].as_f64().unwrap(),
    );
    assert_eq!(d["r"].as_f64().unwrap(), h.max(s));
    assert_eq!(d["selection"], "robust");
    assert_eq!(best["converged"], d["usable"]);
    assert_eq!(d["parts"][0]["polish"]["evaluations"], 20, "5 % of 2 × 200");
    // The metrics are the delivered path's: evaluate re-scores best.json.
    let e = timplan(&[
        "evaluate",
        p,
        out.join("best.json").to_str().unwrap(),
        "--json",
    ]);
    let e: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
    assert_eq!(e["objective"], best["metrics"]["objective"]);
    assert_eq!(e["objective"].as_f64().unwrap(), h);

    let out2 = dir.path().join("h");
    let o = timplan(&[
        "optimize",
        p,
        "--runs",
        "2",
        "--evals",
        "200",
        "--quiet",
        "--select",
        "heuristic",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let best = read_json(&out2.join("best.json"));
    assert_eq!(best["delivered"]["selection"], "heuristic");
    assert_eq!(best["delivered"]["parts"][0], serde_json::json!({}));
}

#[test]
fn a_split_products_join_is_chosen_on_the_whole_product_and_beats_both_plain_joins() {
    use timplan::optimize::split::optimize_split;
    // Sample E: two halves stitched on a bridge, where the halves' fronts
    // meet; each half's delivered path is judged on its own window.
    let product = Product::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/e-split.toml"),
    )
    .unwrap();
    let config = RunsConfig {
        runs: 3,
        evaluations: 200,
        segments: SegmentRange { min: 4, max: 5 },
        seed: 1,
        selection: Selection::ROBUST,
        ..RunsConfig::default()
    };
    let split = optimize_split(
        &product,
        ModelOptions::default(),
        &config,
        Some(2),
        &Progress::default(),
        None,
    )
    .unwrap();
    let w = split
        .whole
        .expect("the join was chosen on the whole product");
    let no_worse = |a: (f64, bool), b: (f64, bool)| (a.1 && !b.1) || (a.1 == b.1 && a.0 <= b.0);
    assert!(no_worse(w.delivered, w.parts_alone), "{w:?}");
    assert!(no_worse(w.delivered, w.heuristic), "{w:?}");
    assert!(w.joins_tried > 1, "{w:?}");
    // What is delivered is what the whole product says of the joined path.
    let whole = Model::new(&product, ModelOptions::default());
    let hs = crosscheck::hele_shaw_of(&whole);
    let h = whole.evaluate(&split.path, &mut whole.workspace()).unwrap();
    let s = hs.evaluate(&split.path, &mut hs.workspace()).unwrap();
    assert_eq!(h.objective.max(s.objective), w.delivered.0);
    assert_eq!(h, split.evaluation);
}
