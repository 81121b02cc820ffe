//! Per-stroke feeds (`docs/programs.md`, Dispenser kinds: per-stroke
//! amounts): a path whose strokes carry amounts of their own (the joined
//! path of a product with separate cooling groups) runs each stroke at the
//! feed that lays its share, with its corners judged and rounded at that
//! feed; a path without them writes the same program as before.

mod machine_common;
use machine_common::{profile, repo};
use std::process::Command;
use timplan::gcode::canon::Canon;
use timplan::geom::{dist, polyline_length};
use timplan::machine::plan::Label;
use timplan::machine::{ExportError, ExportOptions, ExportOutcome, export};
use timplan::path::Path;
use timplan::product::Product;

fn timplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_timplan"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run timplan")
}

fn data(name: &str) -> std::path::PathBuf {
    repo().join("tests/data/per-stroke").join(name)
}

/// Sample A: a 36 × 24 mm pad at a 0.4 mm gap, so its default amount is
/// 36 · 24 · 0.4 = 345.6 mm³.
fn sample_a() -> Product {
    Product::load(&repo().join("samples/a-ecu-pad.toml")).unwrap()
}

const SAMPLE_A_MM3: f64 = 345.6;

/// Two strokes: a gently bent row, then a row with a loop back (two sharp
/// corners), 108.72 mm together; tests/data/per-stroke/two-strokes.json.
fn two_strokes() -> Path {
    Path::load(&data("two-strokes.json")).unwrap()
}

/// The same strokes with a bead of 1 mm³/mm on the first and 3 on the
/// second: the second stroke's share is 3·ℓ₁ / (ℓ₀ + 3·ℓ₁) of the amount.
fn own_amounts(first: f64, second: f64) -> Path {
    let mut path = two_strokes();
    path.lambda_mm3_per_mm = Some(
        path.strokes
            .iter()
            .zip([first, second])
            .map(|(s, l)| vec![l; s.len() - 1])
            .collect(),
    );
    path
}

fn rounded(name: &str, path: &Path, amount: f64) -> ExportOutcome {
    let opts = ExportOptions {
        round_corners: true,
        ..Default::default()
    };
    export(&sample_a(), path, amount, &profile(name), &opts).unwrap()
}

/// The F of each stroke's dispensing moves, one list per stroke.
fn dispensing_feeds(out: &ExportOutcome) -> Vec<Vec<f64>> {
    let mut feeds: Vec<Vec<f64>> = Vec::new();
    for m in &out.moves {
        let Label::Dispense { stroke, .. } = m.label else {
            continue;
        };
        let f = match m.canon {
            Canon::Line {
                feed_mm_per_min, ..
            }
            | Canon::Arc {
                feed_mm_per_min, ..
            } => feed_mm_per_min,
            _ => continue,
        };
        if feeds.len() <= stroke {
            feeds.resize(stroke + 1, Vec::new());
        }
        feeds[stroke].push(f);
    }
    feeds
}

/// What each stroke of the as-run path lays: its pieces' `λ·ℓ`, and the
/// dots at its ends (each dot goes to the stroke with the nearest end).
fn laid_per_stroke(run: &Path) -> Vec<f64> {
    let lambdas = run.lambda_mm3_per_mm.as_ref().unwrap();
    let mut laid: Vec<f64> = run
        .strokes
        .iter()
        .zip(lambdas)
        .map(|(s, l)| s.windows(2).zip(l).map(|(w, l)| l * dist(w[0], w[1])).sum())
        .collect();
    for dot in &run.dots {
        let nearest = |s: &Vec<[f64; 2]>| dist(s[0], dot.at).min(dist(s[s.len() - 1], dot.at));
        let (i, _) = run
            .strokes
            .iter()
            .enumerate()
            .min_by(|a, b| nearest(a.1).total_cmp(&nearest(b.1)))
            .unwrap();
        laid[i] += dot.volume_mm3;
    }
    laid
}

#[test]
fn strokes_without_their_own_amounts_write_mains_programs_byte_for_byte() {
    // The programs in tests/data/per-stroke/main-*.txt were written by the
    // binary of main before per-stroke feeds (86982a8), with
    // `export samples/a-ecu-pad.toml two-strokes.json --machine M
    // [--round-corners] --allow-unconverged`. The same path with one λ on
    // every segment (its own amounts follow the lengths) writes them too.
    // Except marlin-syringe-rc, rewritten when the amount search began to
    // judge its trial feeds on each move's volume taken whole: an axis
    // pump's printed E words make the trials' misses near ties, so the
    // search ended one feed step away, F1259.5063 for F1259.5049 and one E
    // word 1e-4 apart, laying the same 345.600 mm³.
    let dir = tempfile::tempdir().unwrap();
    let uniform = dir.path().join("uniform.json");
    std::fs::write(&uniform, own_amounts(2.0, 2.0).to_json_value().to_string()).unwrap();
    let mut compared = 0;
    for entry in std::fs::read_dir(data("")).unwrap() {
        let file = entry.unwrap().path();
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let Some(case) = name
            .strip_prefix("main-two-")
            .and_then(|n| n.strip_suffix(".txt"))
        else {
            continue;
        };
        let (machine, round) = match case.strip_suffix("-rc") {
            Some(m) => (m, true),
            None => (case, false),
        };
        let want = std::fs::read_to_string(&file).unwrap();
        for path in [data("two-strokes.json"), uniform.clone()] {
            let out = dir.path().join(format!("{case}.prog"));
            let mut args = vec![
                "export".to_string(),
                "samples/a-ecu-pad.toml".into(),
                path.display().to_string(),
                "--machine".into(),
                machine.into(),
                "--allow-unconverged".into(),
                "--force".into(),
                "-o".into(),
                out.display().to_string(),
            ];
            if round {
                args.push("--round-corners".into());
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let run = timplan(&args);
            assert_eq!(
                run.status.code(),
                Some(0),
                "{case}: {}{}",
                String::from_utf8_lossy(&run.stdout),
                String::from_utf8_lossy(&run.stderr)
            );
            let got = std::fs::read_to_string(&out).unwrap();
            assert!(
                got == want,
                "{case} from {}: the program changed",
                path.display()
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 18, "nine of main's programs, from two paths each");
}

#[test]
fn two_strokes_with_their_own_amounts_run_at_their_own_feeds_and_lay_them() {
    let path = own_amounts(1.0, 3.0);
    let l: Vec<f64> = path.strokes.iter().map(|s| polyline_length(s)).collect();
    let share = [
        SAMPLE_A_MM3 * l[0] / (l[0] + 3.0 * l[1]),
        SAMPLE_A_MM3 * 3.0 * l[1] / (l[0] + 3.0 * l[1]),
    ];
    // A valve, an analog pump whose rate follows the speed (grbl M4) and
    // two axis pumps.
    for name in [
        "linuxcnc-gantry",
        "grbl-laser-pump",
        "linuxcnc-auger",
        "marlin-syringe",
    ] {
        let out = rounded(name, &path, SAMPLE_A_MM3);
        assert!(out.program.is_some(), "{name}: {}", out.report);
        let feeds = dispensing_feeds(&out);
        assert_eq!(feeds.len(), 2, "{name}");
        for (s, f) in feeds.iter().enumerate() {
            assert!(
                f.iter().all(|x| *x == f[0]),
                "{name}: strokes[{s}] has {f:?}"
            );
        }
        // The thicker second bead runs slower.
        assert!(feeds[1][0] < feeds[0][0], "{name}: {feeds:?}");
        let text = out.program.as_ref().unwrap();
        for f in [feeds[0][0], feeds[1][0]] {
            assert!(
                text.lines().any(|line| line.starts_with("G1")
                    && line
                        .split(' ')
                        .any(
                            |w| w.strip_prefix('F').and_then(|v| v.parse::<f64>().ok()) == Some(f)
                        )),
                "{name}: no move at F{f}:\n{text}"
            );
        }
        let laid = laid_per_stroke(&out.run_path);
        assert_eq!(laid.len(), 2, "{name}");
        // An axis pump's words are printed: a stroke's volume can be off by
        // half a last digit of the axis (the solve stops there), 1e-3 mm³ on
        // the syringe (19.635 mm³ a unit, 4 decimals).
        let p = profile(name);
        let print_mm3 = p.dispenser.axis.as_ref().map_or(0.0, |a| {
            0.5 * 10f64.powi(-(p.program.decimals as i32)) * a.mm3_per_unit
        });
        for s in 0..2 {
            let miss = (laid[s] - share[s]).abs();
            assert!(
                miss <= (1e-6 * share[s]).max(print_mm3),
                "{name}: strokes[{s}] lays {} mm³, its share is {} mm³",
                laid[s],
                share[s]
            );
        }
    }
}

#[test]
fn check_reads_a_per_stroke_program_back_with_the_exports_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("own.json");
    std::fs::write(&path, own_amounts(1.0, 3.0).to_json_value().to_string()).unwrap();
    for name in ["linuxcnc-gantry", "grbl-laser-pump", "marlin-syringe"] {
        let program = dir.path().join(format!("{name}.prog"));
        let (path, program) = (path.display().to_string(), program.display().to_string());
        let export = timplan(&[
            "export",
            "samples/a-ecu-pad.toml",
            &path,
            "--machine",
            name,
            "--round-corners",
            "--allow-unconverged",
            "--json",
            "-o",
            &program,
        ]);
        assert_eq!(export.status.code(), Some(0), "{name}");
        let exported: serde_json::Value = serde_json::from_slice(&export.stdout).unwrap();
        let strokes = exported["report"]["strokes"].as_array().unwrap();
        assert_eq!(strokes.len(), 2, "{name}");
        let check = timplan(&[
            "check",
            "samples/a-ecu-pad.toml",
            &program,
            "--machine",
            name,
            "--json",
        ]);
        assert_eq!(
            check.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&check.stdout)
        );
        let checked: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        assert_eq!(checked["passed"], true, "{name}");
        // The program's two F words, as check reads them.
        let feeds = checked["report"]["feeds_mm_per_min"].as_array().unwrap();
        assert_eq!(feeds.len(), 2, "{name}: {feeds:?}");
        let (e, c) = (&exported["model_as_run"], &checked["model_as_run"]);
        let mut compared = 0;
        for (metrics, of) in [(e, c), (&e["terms"], &c["terms"])] {
            for (key, a) in metrics.as_object().unwrap() {
                let Some(a) = a.as_f64() else { continue };
                let b = of[key].as_f64().unwrap_or(f64::NAN);
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs().max(1e-9),
                    "{name}: {key} {a} exported, {b} checked"
                );
                compared += 1;
            }
        }
        assert!(compared >= 15, "{name}: {compared} metrics");
    }
}

/// A long thin first stroke, and a short second one with a 135° turn
/// whose shorter neighbour is 1.2 mm; 120 mm³ in all.
fn corner_path(own: bool) -> Path {
    let s = std::f64::consts::FRAC_1_SQRT_2 * 1.2;
    let mut path = Path::from_strokes(vec![
        vec![[8.0, 12.0], [42.0, 12.0]],
        vec![[10.0, 20.0], [16.0, 20.0], [16.0 - s, 20.0 + s]],
    ]);
    if own {
        path.lambda_mm3_per_mm = Some(vec![vec![1.0], vec![2.75, 2.75]]);
    }
    path
}

#[test]
fn a_corner_that_rounds_only_at_its_own_strokes_feed_is_rounded() {
    // The gantry's valve (60 mm³/s, arcs at 0.866 · 1500 = 1299 mm/s²). One feed over
    // both strokes: λ ≈ 2.11, v ≈ 28.4 mm/s, an arc of v²/a ≈ 0.62 mm needs
    // 1.5 mm of each neighbour, but half of the shorter one is 0.6 mm.
    let one = rounded("linuxcnc-gantry", &corner_path(false), 120.0);
    assert_eq!(one.report.unrounded.len(), 1, "{}", one.report);
    assert_eq!(
        (
            one.report.unrounded[0].corner.stroke,
            one.report.unrounded[0].corner.vertex
        ),
        (1, 1)
    );
    assert!(one.program.is_none());
    // Its own share (about 44 of the 120 mm³) runs the second stroke at
    // λ ≈ 4.2, v ≈ 14 mm/s: still slow at the corner (its junction speed
    // is 4.3 mm/s), and an arc of ≈ 0.18 mm fits.
    let own = rounded("linuxcnc-gantry", &corner_path(true), 120.0);
    assert!(own.report.unrounded.is_empty(), "{}", own.report);
    let r: Vec<(usize, usize)> = own
        .report
        .rounded
        .iter()
        .map(|r| (r.stroke, r.vertex))
        .collect();
    assert_eq!(r, vec![(1, 1)], "{}", own.report);
    assert!(own.program.is_some(), "{}", own.report);
    let v1 = own.report.strokes[1].feed.speed_mm_per_s;
    assert!((13.0..16.0).contains(&v1), "{v1}");
    // At least v²/a at its own speed (a = 0.866 · 1500 mm/s², LinuxCNC's
    // arc law), and far below the 0.62 mm the joined feed needs.
    let radius = own.report.rounded[0].radius_mm;
    assert!(radius >= v1 * v1 / 1299.0 && radius < 0.25, "{radius}");
}

#[test]
fn a_stroke_without_a_share_is_refused_by_name() {
    let err = export(
        &sample_a(),
        &own_amounts(0.0, 3.0),
        SAMPLE_A_MM3,
        &profile("linuxcnc-gantry"),
        &ExportOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, ExportError::NothingToDispense(_)));
    assert!(err.to_string().contains("strokes[0]"), "{err}");
}

/// A user's template that writes the top-level `feed` into a move, as a
/// one-feed template may, makes `F1200 / 850` when the strokes run at feeds
/// of their own: the program is not written, and the self-check says why
/// and what to write instead. The same template with one feed works.
#[test]
fn a_template_writing_the_top_level_feed_into_moves_is_told_to_use_the_strokes() {
    let shipped = profile("linuxcnc-gantry");
    let text = std::fs::read_to_string(repo().join("machines/linuxcnc-gantry.toml")).unwrap();
    let from = "\" F\" ~ stroke.feed";
    assert!(shipped.template.text.contains(from));
    // linuxcnc-gantry with its moves' F written as `to`.
    let user = |to: &str| {
        let template = timplan::machine::profile::Template {
            path: shipped.template.path.clone(),
            text: shipped.template.text.replace(from, to),
        };
        timplan::machine::Profile::from_parts(&text, "my-gantry.toml", template).unwrap()
    };
    let opts = ExportOptions {
        round_corners: true,
        ..Default::default()
    };
    // The per-stroke path exported with `to`: no program, and its
    // self-check.
    let refused = |to: &str| {
        let out = export(
            &sample_a(),
            &own_amounts(1.0, 3.0),
            SAMPLE_A_MM3,
            &user(to),
            &opts,
        );
        let out = out.unwrap();
        assert!(out.program.is_none(), "{}", out.report);
        let check = out
            .report
            .checks
            .into_iter()
            .find(|c| c.name == "self-check");
        check.unwrap()
    };
    let check = refused("\" F\" ~ feed");
    assert!(!check.passed);
    assert!(
        check
            .problems
            .iter()
            .any(|p| p.contains("write a move's F with `stroke.feed`")),
        "{:?}",
        check.problems
    );
    // One feed for the whole path: the top-level `feed` is that feed.
    let one = export(
        &sample_a(),
        &two_strokes(),
        SAMPLE_A_MM3,
        &user("\" F\" ~ feed"),
        &opts,
    );
    let one = one.unwrap();
    assert!(one.program.is_some(), "{}", one.report);
    // A template that runs every stroke at the first one's F reads back,
    // but not as intended: the same hint.
    let check = refused("\" F\" ~ strokes[0].feed");
    assert_eq!(check.summary, "the program does not read back as intended");
    assert!(
        check.problems[0].ends_with("write a move's F with `stroke.feed`)"),
        "{:?}",
        check.problems
    );
}
