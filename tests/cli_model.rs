//! The model commands as a user runs them: `evaluate`, `render`, `bench`.

mod common;

use common::*;

fn case(name: &str) -> (String, String) {
    case_files(&fixtures_dir().join(name))
}

#[test]
fn evaluate_json_has_every_metric_and_term_and_matches_the_fixture() {
    let (product, path) = case("04-ring-traps-air");
    let out = timplan(&["evaluate", &product, &path, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let want = read_json(&fixtures_dir().join("04-ring-traps-air/expected.json"));
    for key in [
        "objective",
        "coverage",
        "taboo",
        "void",
        "void_init",
        "void_med",
        "overflow_ratio",
        "amount_mm3",
        "lost_mm3",
    ] {
        assert!(
            metric_agrees(got[key].as_f64().unwrap(), want[key].as_f64().unwrap()),
            "{key}: {} vs {}",
            got[key],
            want[key]
        );
    }
    assert_eq!(got["converged"], want["converged"]);
    for key in [
        "comp_cool",
        "comp_over",
        "comp_tab",
        "init_over",
        "void_area_init",
        "void_area_med",
        "void_bin_init",
        "void_bin_med",
    ] {
        assert!(got["terms"][key].is_number(), "terms.{key}");
    }
}

#[test]
fn evaluate_prints_a_readable_table() {
    let (product, path) = case("02-serpentine-screw-holes");
    let out = timplan(&["evaluate", &product, &path]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success());
    for word in ["coverage", "overflow ratio", "converged", "comp_over"] {
        assert!(text.contains(word), "{word} missing in:\n{text}");
    }
}

#[test]
fn bad_inputs_exit_non_zero_with_a_message_naming_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let bad_path = dir.path().join("path.json");
    std::fs::write(&bad_path, r#"{"strokes": [[[1, 2], [3]]]}"#).unwrap();
    let (product, _) = case("01-straight-bead");
    let out = timplan(&["evaluate", &product, bad_path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("strokes[0][1]") && err.contains("expected 2 numbers"),
        "{err}"
    );
    let out = timplan(&[
        "evaluate",
        "/nonexistent/product.toml",
        bad_path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/product.toml"));
}

#[test]
fn render_writes_one_svg_with_a_panel_per_checkpoint_and_never_overwrites_silently() {
    let (product, path) = case("05-random-tolerances");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("out.svg");
    let out = timplan(&["render", &product, &path, "-o", svg.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") || text.starts_with("<?xml"));
    assert!(
        text.contains("0.65 mm") && text.contains("0.4 mm"),
        "both checkpoints are drawn"
    );
    // A second render without --force is refused and the file is kept.
    std::fs::write(&svg, "keep me").unwrap();
    let out = timplan(&["render", &product, &path, "-o", svg.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), "keep me");
    // An input is never an output, even with --force.
    let copy = dir.path().join("product.toml");
    std::fs::copy(&product, &copy).unwrap();
    let out = timplan(&[
        "render",
        copy.to_str().unwrap(),
        "-o",
        copy.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(std::fs::read_to_string(&copy).unwrap().contains("[domain]"));
}

#[test]
fn bench_reports_microseconds_per_evaluation() {
    let (product, path) = case("01-straight-bead");
    let out = timplan(&["bench", &product, &path, "--evals", "3", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(got["evals"], 3);
    assert!(got["us_per_eval"].as_f64().unwrap() > 0.0);
    assert!(got["seconds"].as_f64().unwrap() > 0.0);
}

/// A path that lays nothing (spec §2: zero total stroke length, no dots) is
/// bad input for every command that reads a path, not a score: each says
/// so, exits 2 and writes nothing.
#[test]
fn a_path_that_lays_nothing_is_refused_by_every_command_that_reads_one() {
    let (product, _) = case("02-serpentine-screw-holes");
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("empty.json", r#"{"strokes": []}"#),
        (
            "points.json",
            r#"{"strokes": [[[10, 10], [10, 10]], [[5, 5]]]}"#,
        ),
    ] {
        let file = dir.path().join(name);
        std::fs::write(&file, text).unwrap();
        let file = file.to_str().unwrap();
        let program = dir.path().join("out.ngc");
        let program = program.to_str().unwrap();
        for args in [
            vec!["evaluate", &product, file],
            vec!["evaluate", &product, file, "--json"],
            vec!["bench", &product, file, "--evals", "1"],
            vec![
                "export",
                &product,
                file,
                "--machine",
                "linuxcnc-gantry",
                "-o",
                program,
            ],
            vec!["check", &product, file, "--machine", "linuxcnc-gantry"],
        ] {
            let out = timplan(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains(name) && err.contains("lays nothing") && err.contains("no dots"),
                "{args:?}: {err}"
            );
            assert!(out.stdout.is_empty(), "{args:?} printed a result");
        }
        assert!(!std::path::Path::new(program).exists());
    }
}

#[test]
fn evaluate_json_names_the_model_version_and_writes_no_negative_zero() {
    let (product, path) = case("01-straight-bead");
    let out = timplan(&["evaluate", &product, &path, "--json"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let got: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(got["model_version"], 2);
    assert!(
        !text.contains("-0.0,") && !text.contains("-0.0\n"),
        "{text}"
    );
    let out = timplan(&["evaluate", &product, &path]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(!table.contains("-0.000"), "{table}");
    assert!(table.contains("lost off the grid"), "{table}");
}

/// What the spec accepts but an engineer hardly meant is said on stderr,
/// and the evaluation goes on: a gap given in µm, a bead wider than half
/// the part, a tolerance band that no path can meet. `optimize` stops
/// before the runs on the band, unless --force.
#[test]
fn implausible_products_are_warned_about_and_an_unmeetable_band_stops_optimize() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, process: &str| {
        let file = dir.path().join(name);
        std::fs::write(
            &file,
            format!(
                "name = \"pad\"\n[domain]\nwidth = 30.0\nheight = 20.0\ncell = 1.0\n\
                 [process]\n{process}\n[[cooling]]\n\
                 outer = [[1.0, 1.0], [29.0, 1.0], [29.0, 19.0], [1.0, 19.0]]\n"
            ),
        )
        .unwrap();
        file.display().to_string()
    };
    let path = dir.path().join("path.json");
    std::fs::write(&path, r#"{"strokes": [[[5, 10], [25, 10]]]}"#).unwrap();
    let path = path.to_str().unwrap();
    for (name, process, says) in [
        (
            "um.toml",
            "gap = 150.0\nbead_width = 2.0",
            "the gap is 150 mm",
        ),
        (
            "bead.toml",
            "gap = 0.5\nbead_width = 12.0",
            "the bead is 12 mm wide",
        ),
        (
            "band.toml",
            "gap = 0.15\ngap_min = 0.1\ngap_max = 0.2\nbead_width = 2.0",
            "the tolerance band 0.1–0.2 mm cannot be met: the amount that fills the cooling \
             surface at 0.2 mm needs 504.0 mm² more",
        ),
    ] {
        let product = write(name, process);
        let out = timplan(&["evaluate", &product, path, "--json"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{name}: {err}");
        assert!(
            err.contains("warning") && err.contains(says),
            "{name}: {err}"
        );
    }
    // A 28 × 18 mm pad in a 30 × 20 mm domain: 96 mm² of free overflow area.
    let band = write(
        "band.toml",
        "gap = 0.15\ngap_min = 0.1\ngap_max = 0.2\nbead_width = 2.0",
    );
    let out_dir = dir.path().join("result");
    let o = out_dir.to_str().unwrap();
    let small = ["--runs", "1", "--evals", "20", "--segments", "2", "--quiet"];
    let mut args = vec!["optimize", band.as_str(), "-o", o];
    args.extend(small);
    let out = timplan(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("only 96.0 mm²") && err.contains("--force"),
        "{err}"
    );
    assert!(!out_dir.join("best.json").exists());
    args.push("--force");
    let out = timplan(&args);
    assert_ne!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out_dir.join("best.json").exists());
}

/// A program given where a path.json is expected is named as a program,
/// with what to do instead (import it, or check it), by every command.
#[test]
fn a_program_where_a_path_is_expected_is_named_as_one() {
    let (product, _) = case("02-serpentine-screw-holes");
    let program = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/samples/experts/b-power-module/serpentine.ngc"
    );
    for args in [
        vec!["export", &product, program, "--machine", "linuxcnc-gantry"],
        vec!["bench", &product, program, "--evals", "1"],
        vec!["evaluate", &product, program],
    ] {
        let out = timplan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("JSON"), "{args:?}: {err}");
        assert!(err.contains("--machine"), "{args:?}: {err}");
    }
}

/// `evaluate PRODUCT -` (the evaluation service for scripts, issue 15's
/// Optuna comparison): every fixture's path, fed on stdin among bad lines,
/// scores what the independent implementation computed; a bad line gets
/// its line number and an error, and the service goes on.
#[test]
fn evaluate_on_stdin_scores_each_line_as_the_fixtures_and_survives_bad_lines() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    for dir in fixture_cases() {
        let (product, path) = case_files(&dir);
        let want = read_json(&dir.join("expected.json"));
        let one_line = serde_json::to_string(&read_json(std::path::Path::new(&path))).unwrap();
        let input = format!(
            "{one_line}\nnot json\n\n{{\"strokes\": [[[1.0, 1.0]]]}}\n{{\"strokes\": 3}}\n{one_line}\n"
        );
        let mut child = Command::new(env!("CARGO_BIN_EXE_timplan"))
            .args(["evaluate", &product, "-"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        let case = dir.display();
        assert!(
            out.status.success(),
            "{case}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        // Line 3 is empty and skipped: one answer per path line.
        let numbers: Vec<u64> = lines.iter().map(|l| l["line"].as_u64().unwrap()).collect();
        assert_eq!(numbers, [1, 2, 4, 5, 6], "{case}");
        for good in [&lines[0], &lines[4]] {
            for key in [
                "objective",
                "coverage",
                "taboo",
                "void",
                "overflow_ratio",
                "lost_mm3",
            ] {
                match (good[key].as_f64(), want[key].as_f64()) {
                    (Some(g), Some(w)) => assert!(metric_agrees(g, w), "{case} {key}: {g} vs {w}"),
                    _ => assert_eq!(good[key], want[key], "{case} {key}"),
                }
            }
            assert_eq!(good["converged"], want["converged"], "{case}");
        }
        for (bad, says) in [
            (&lines[1], "not valid JSON"),
            (&lines[2], "lays nothing"),
            (&lines[3], "strokes"),
        ] {
            let error = bad["error"]
                .as_str()
                .unwrap_or_else(|| panic!("{case}: {bad}"));
            assert!(
                error.contains("stdin, line") && error.contains(says),
                "{case}: {error}"
            );
        }
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("3 line(s) of stdin could not be evaluated"),
            "{case}: {stderr}"
        );
    }
}
