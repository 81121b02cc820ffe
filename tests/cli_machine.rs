//! The machine commands as a user runs them: `export` writes a program only
//! when every check passes, `check` judges paths and programs, `import`
//! reads a program back, and `evaluate` takes a program with `--machine`.

mod common;

use common::*;
use std::process::Command;

fn timplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_timplan"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run timplan")
}

fn serpentine() -> (String, String) {
    let dir = fixtures_dir().join("02-serpentine-screw-holes");
    (
        dir.join("product.toml").display().to_string(),
        dir.join("path.json").display().to_string(),
    )
}

#[test]
fn a_refused_export_writes_nothing_and_keeps_an_existing_file() {
    let (product, path) = serpentine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pad.ngc");
    std::fs::write(&out, "old program").unwrap();
    // Sharp 90° corners at full feed: the corner check refuses.
    let run = timplan(&[
        "export",
        &product,
        &path,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(
        run.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report = String::from_utf8_lossy(&run.stdout);
    assert!(
        report.contains("[FAIL] corners") && report.contains("strokes[0][1]"),
        "{report}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old program");
}

#[test]
fn export_with_round_corners_writes_a_program_that_check_import_and_evaluate_read_back() {
    let (product, path) = serpentine();
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("pad.ngc");
    let p = program.to_str().unwrap();
    let run = timplan(&[
        "export",
        &product,
        &path,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        p,
        "--round-corners",
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["passed"], true);
    assert!(report["model_as_run"]["coverage"].as_f64().unwrap() > 0.8);
    let text = std::fs::read_to_string(&program).unwrap();
    assert!(
        text.contains("G2") || text.contains("G3"),
        "rounded corners are arcs"
    );
    // Without --force an existing program is kept.
    let again = timplan(&[
        "export",
        &product,
        &path,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        p,
        "--round-corners",
    ]);
    assert_eq!(again.status.code(), Some(2));
    // The program passes its own check.
    let check = timplan(&["check", &product, p, "--machine", "linuxcnc-gantry"]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    // Import gives one stroke through the path's end points.
    let json = dir.path().join("back.json");
    let import = timplan(&[
        "import",
        p,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        json.to_str().unwrap(),
    ]);
    assert!(
        import.status.success(),
        "{}",
        String::from_utf8_lossy(&import.stderr)
    );
    let back = timplan::path::Path::load(&json).unwrap();
    assert_eq!(back.strokes.len(), 1);
    let (first, last) = (back.strokes[0][0], *back.strokes[0].last().unwrap());
    assert!(
        (first[0] - 8.0).abs() < 1e-6 && (first[1] - 8.0).abs() < 1e-6,
        "{first:?}"
    );
    assert!(
        (last[0] - 32.0).abs() < 1e-6 && (last[1] - 20.0).abs() < 1e-6,
        "{last:?}"
    );
    assert!(back.lambda_mm3_per_mm.is_some());
    // evaluate reads the program too, given the machine, and refuses it without.
    let eval = timplan(&[
        "evaluate",
        &product,
        p,
        "--machine",
        "linuxcnc-gantry",
        "--json",
    ]);
    assert!(eval.status.success());
    let without = timplan(&["evaluate", &product, p]);
    assert_eq!(without.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&without.stderr).contains("--machine"));
}

#[test]
fn check_of_a_path_that_enters_a_keep_out_zone_fails_and_names_the_zone() {
    let (product, _) = serpentine();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    // Straight through the screw hole at (2.5, 2.5).
    std::fs::write(&path, r#"{"strokes": [[[1.0, 2.5], [20.0, 2.5]]]}"#).unwrap();
    let run = timplan(&[
        "check",
        &product,
        path.to_str().unwrap(),
        "--machine",
        "linuxcnc-gantry",
    ]);
    assert_eq!(run.status.code(), Some(1));
    let report = String::from_utf8_lossy(&run.stdout);
    assert!(
        report.contains("[FAIL] keep-out") && report.contains("taboo[0]"),
        "{report}"
    );
}

/// Three strokes on sample B that the model calls not converged (coverage
/// about 78 %, below 80 %).
fn unconverged(dir: &std::path::Path) -> (String, String) {
    let path = dir.join("three.json");
    std::fs::write(
        &path,
        r#"{"strokes":[[[5,20],[35,20]],[[5,30],[35,30]],[[5,40],[35,40]]]}"#,
    )
    .unwrap();
    (
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples/b-power-module.toml")
            .display()
            .to_string(),
        path.display().to_string(),
    )
}

#[test]
fn a_path_the_model_calls_not_converged_gets_no_program_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let (product, path) = unconverged(dir.path());
    let out = dir.path().join("three.ngc");
    let o = out.to_str().unwrap();
    let run = timplan(&[
        "export",
        &product,
        &path,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        o,
    ]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("NOT CONVERGED") && err.contains("--allow-unconverged"),
        "{err}"
    );
    assert!(!out.exists());
    let allowed = timplan(&[
        "export",
        &product,
        &path,
        "--machine",
        "linuxcnc-gantry",
        "-o",
        o,
        "--allow-unconverged",
    ]);
    assert_eq!(
        allowed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&allowed.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines()
            .take(6)
            .any(|l| l.contains("allow-unconverged") && l.contains("NOT CONVERGED")),
        "{text}"
    );
}

#[test]
fn a_program_with_no_motion_is_refused_on_import() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("empty.ngc");
    std::fs::write(&program, "(nothing here)\nG21 G90\nM2\n").unwrap();
    let out = dir.path().join("path.json");
    let run = timplan(&[
        "import",
        program.to_str().unwrap(),
        "--machine",
        "linuxcnc-gantry",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("empty.ngc") && err.contains("no motion"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn implausible_profiles_are_refused_naming_field_value_and_range_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (product, path) = serpentine();
    let shipped = |name: &str| {
        std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("machines")
                .join(format!("{name}.toml")),
        )
        .unwrap()
    };
    let cases: Vec<(&str, String, &[&str])> = vec![
        (
            "nan feed",
            shipped("linuxcnc-gantry").replace("max_feed = 15000.0", "max_feed = nan"),
            &["motion.max_feed", "positive number, got NaN"],
        ),
        (
            "absurd feed",
            shipped("linuxcnc-gantry")
                .replace("max_feed = 15000.0", "max_feed = 1e12")
                .replace("rapid_feed = 20000.0", "rapid_feed = 2e12"),
            &[
                "motion.max_feed",
                "1000000000000 mm/min is implausible",
                "up to 100000 mm/min",
                "unchecked_limits",
            ],
        ),
        (
            "feed above rapid",
            shipped("linuxcnc-gantry").replace("max_feed = 15000.0", "max_feed = 25000.0"),
            &[
                "motion.max_feed",
                "above rapid_feed = 20000",
                "max_feed ≤ rapid_feed",
            ],
        ),
        (
            "absurd rate",
            shipped("linuxcnc-gantry").replace("rate_max = 200.0", "rate_max = 2e6"),
            &["dispenser.rate_max", "implausible", "up to 100000 mm³/s"],
        ),
        (
            "marlin line numbers",
            shipped("marlin-dispenser")
                .replace("percent = false", "percent = false\nline_number_step = 10"),
            &["program.line_number_step", "checksum"],
        ),
        (
            "fanuc program number",
            shipped("fanuc-cell").replace("program_number = 1001", "program_number = 123456789"),
            &["program.program_number", "program_digits = 4", "0 to 9999"],
        ),
    ];
    for (what, text, expected) in cases {
        let file = dir.path().join(format!("{}.toml", what.replace(' ', "-")));
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join(format!("{}.ngc", what.replace(' ', "-")));
        let run = timplan(&[
            "export",
            &product,
            &path,
            "--machine",
            file.to_str().unwrap(),
            "--round-corners",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(2), "{what}");
        let err = String::from_utf8_lossy(&run.stderr);
        for e in expected {
            assert!(err.contains(e), "{what}: {e:?} not in {err}");
        }
        assert!(!out.exists(), "{what}");
    }
}

/// The whole chain on a shipped sample (issue 14), for a valve, an analog
/// pump and an axis pump: `optimize --machine` writes the program, `check`
/// on that program passes every check, and reports the metrics that
/// `best.json` gives, to 1e-6.
#[test]
fn optimize_with_a_machine_writes_a_program_that_check_passes_with_the_same_metrics() {
    for (machine, ext) in [
        ("linuxcnc-gantry", "ngc"),
        ("linuxcnc-analog", "ngc"),
        ("marlin-syringe", "gcode"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a");
        let o = out.to_str().unwrap();
        let run = timplan(&[
            "optimize",
            "samples/a-ecu-pad.toml",
            "--machine",
            machine,
            "--runs",
            "2",
            "--evals",
            "300",
            "--quiet",
            "-o",
            o,
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(0), "{machine}: {err}");
        let program = out.join(format!("best.{ext}"));
        assert!(program.is_file(), "{machine}: no program:\n{err}");
        let check = timplan(&[
            "check",
            "samples/a-ecu-pad.toml",
            program.to_str().unwrap(),
            "--machine",
            machine,
            "--json",
        ]);
        assert_eq!(check.status.code(), Some(0), "{machine}");
        let checked: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        assert_eq!(checked["passed"], true, "{machine}");
        let best: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("best.json")).unwrap()).unwrap();
        assert_eq!(best["machine"]["profile"], machine);
        assert_eq!(best["machine"]["l_machine"], 0.0, "{machine}");
        for key in [
            "objective",
            "coverage",
            "void",
            "taboo",
            "lost_mm3",
            "overflow_ratio",
        ] {
            let (a, b) = (
                best["metrics"][key].as_f64().unwrap(),
                checked["model_as_run"][key].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1e-9),
                "{machine}: {key}: optimize {a}, check {b}"
            );
        }
        assert_eq!(best["converged"], true);
    }
}

/// `evaluate --machine M --json` on a path.json scores it as the machine
/// lays it: `terms.machine` is `L_machine`, with its violations, and the
/// objective adds `w_machine` times it.
#[test]
fn evaluate_with_a_machine_reports_the_machine_term_and_its_violations() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hairpin.json");
    // Out along the pad and straight back: a reversal no arc can round.
    std::fs::write(
        &path,
        r#"{"strokes": [[[10.0, 20.0], [40.0, 20.0], [10.0, 20.0]]]}"#,
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let run = timplan(&[
        "evaluate",
        "samples/a-ecu-pad.toml",
        p,
        "--machine",
        "linuxcnc-gantry",
        "--json",
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let l = v["terms"]["machine"].as_f64().unwrap();
    assert!((l - 1.0).abs() < 1e-9, "{v}");
    let violations = v["machine"]["violations"].as_array().unwrap();
    assert_eq!(violations.len(), 1, "{v}");
    assert_eq!(violations[0]["check"], "corners");
    let model = v["machine"]["model_objective"].as_f64().unwrap();
    let objective = v["objective"].as_f64().unwrap();
    assert!(
        (objective - (model + 1000.0 * l)).abs() < 1e-9 * objective,
        "{v}"
    );
    // Without the machine the same file is scored as a polyline, with no
    // machine term.
    let plain = timplan(&["evaluate", "samples/a-ecu-pad.toml", p, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(v["terms"].get("machine").is_none(), "{v}");
}

/// `--feed` is for pumps whose feed is free; a valve's follows from its rate.
#[test]
fn optimize_refuses_machine_limits_it_cannot_honour() {
    let cases: [(&[&str], &str); 3] = [
        (&["--machine", "linuxcnc-gantry", "--feed", "600"], "valve"),
        (&["--feed", "600"], "--machine"),
        (
            &["--machine", "linuxcnc-analog", "--max-cycle-time", "0"],
            "positive",
        ),
    ];
    for (extra, expected) in cases {
        let dir = tempfile::tempdir().unwrap();
        let o = dir.path().join("out");
        let mut args = vec![
            "optimize",
            "samples/a-ecu-pad.toml",
            "--runs",
            "1",
            "--evals",
            "10",
            "-o",
        ];
        args.push(o.to_str().unwrap());
        args.extend_from_slice(extra);
        let run = timplan(&args);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
        assert!(!o.join("best.json").exists());
    }
}
