//! `timplan optimize` on the command line: the files it writes, the
//! `--json` summary, refusing to replace a result without `--force`, and
//! clear errors for bad arguments and bad split products.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SMALL_PAD: &str = r#"
name = "small pad"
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

fn timplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args(args)
        .output()
        .expect("run timplan")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn write_product(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

fn small_run<'a>(product: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "optimize",
        product,
        "--runs",
        "3",
        "--evals",
        "25",
        "--segments",
        "2..3",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn writes_the_four_result_files_next_to_the_product() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let out = timplan(&small_run(product.to_str().unwrap(), &[]));
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "{}",
        stderr(&out)
    );
    let result = dir.path().join("pad.timplan");
    for name in ["best.json", "runs.csv", "best.svg", "report.html"] {
        let file = result.join(name);
        assert!(file.is_file(), "{} missing", file.display());
        assert!(std::fs::metadata(&file).unwrap().len() > 0);
    }
    let csv = std::fs::read_to_string(result.join("runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 3);
    assert!(lines[0].starts_with(
        "run,seed,segments,evaluations,best_objective,coverage,overflow_ratio,void,taboo,converged"
    ));
    assert!(
        lines[1].starts_with("0,16294208416658607535,2,25,"),
        "{}",
        lines[1]
    );
    assert!(lines[2].starts_with("1,"));
    assert!(lines[3].starts_with("2,"));
    let svg = std::fs::read_to_string(result.join("best.svg")).unwrap();
    assert!(svg.contains("<svg"));
    let html = std::fs::read_to_string(result.join("report.html")).unwrap();
    assert!(html.contains("small pad"));

    // best.json is a path.json: `evaluate` reads it and finds its metrics.
    let best = result.join("best.json");
    let eval = timplan(&[
        "evaluate",
        product.to_str().unwrap(),
        best.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(eval.status.code(), Some(0), "{}", stderr(&eval));
    let evaluated: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&best).unwrap()).unwrap();
    assert_eq!(evaluated["objective"], stored["metrics"]["objective"]);
    assert_eq!(stored["run"]["evaluations"], 25);
}

#[test]
fn an_existing_result_is_replaced_only_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let out_dir = dir.path().join("result");
    let p = product.to_str().unwrap();
    let o = out_dir.to_str().unwrap();
    let first = timplan(&small_run(p, &["--out", o]));
    assert!(out_dir.join("best.json").is_file(), "{}", stderr(&first));
    std::fs::write(out_dir.join("runs.csv"), "kept").unwrap();

    let again = timplan(&small_run(p, &["--out", o, "--seed", "1"]));
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    assert_eq!(
        std::fs::read_to_string(out_dir.join("runs.csv")).unwrap(),
        "kept"
    );

    let forced = timplan(&small_run(p, &["--out", o, "--seed", "1", "--force"]));
    assert!(forced.status.code() != Some(2), "{}", stderr(&forced));
    assert!(
        std::fs::read_to_string(out_dir.join("runs.csv"))
            .unwrap()
            .starts_with("run,")
    );
}

#[test]
fn json_summary_has_the_best_path_every_run_seconds_and_evaluations() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let out = timplan(&small_run(
        product.to_str().unwrap(),
        &["--json", "--threads", "2"],
    ));
    assert!(out.status.code() != Some(2), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The runs' budget, and the delivered path's polish: 5 % of it, rounded up.
    assert_eq!(summary["evals"], 3 * 25 + 4);
    assert!(summary["seconds"].as_f64().unwrap() > 0.0);
    assert!(summary["metrics"]["coverage"].as_f64().is_some());
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    let segments: Vec<u64> = runs
        .iter()
        .map(|r| r["segments"].as_u64().unwrap())
        .collect();
    assert_eq!(segments, vec![2, 3, 2]);
    let best = summary["best_run"].as_u64().unwrap() as usize;
    assert_eq!(summary["path"], runs[best]["path"]);
    assert_eq!(
        summary["path"]["strokes"][0].as_array().unwrap().len(),
        segments[best] as usize + 1
    );
}

#[test]
fn a_reversed_segment_range_or_zero_runs_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let p = product.to_str().unwrap();
    let reversed = timplan(&["optimize", p, "--segments", "7..5", "--quiet"]);
    assert_eq!(reversed.status.code(), Some(2));
    assert!(
        stderr(&reversed).contains("reversed"),
        "{}",
        stderr(&reversed)
    );
    let zero = timplan(&["optimize", p, "--runs", "0", "--quiet"]);
    assert_eq!(zero.status.code(), Some(2));
    assert!(stderr(&zero).contains("--runs"), "{}", stderr(&zero));
    assert!(!dir.path().join("pad.timplan").exists());
}

#[test]
fn a_split_whose_stitch_point_does_not_match_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{SMALL_PAD}\n[[split]]\nwindow = [0.0, 0.0, 10.0, 16.0]\nend = [10.0, 8.0]\n\
         [[split]]\nwindow = [10.0, 0.0, 20.0, 16.0]\nstart = [10.0, 8.5]\n"
    );
    let product = write_product(dir.path(), "split.toml", &text);
    let out = timplan(&small_run(product.to_str().unwrap(), &[]));
    assert_eq!(out.status.code(), Some(2));
    let message = stderr(&out);
    assert!(message.contains("stitch point"), "{message}");
    assert!(message.contains("split[1]"), "{message}");
    assert!(!dir.path().join("split.timplan").exists());
}

#[test]
fn a_split_product_writes_one_row_per_area_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{SMALL_PAD}\n[[split]]\nwindow = [0.0, 0.0, 10.0, 16.0]\nend = [10.0, 8.0]\n\
         [[split]]\nwindow = [10.0, 0.0, 20.0, 16.0]\nstart = [10.0, 8.0]\n"
    );
    let product = write_product(dir.path(), "split.toml", &text);
    let out = timplan(&small_run(product.to_str().unwrap(), &["--json"]));
    assert!(out.status.code() != Some(2), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Each area's runs and its polish (5 % of its budget, rounded up).
    assert_eq!(summary["evals"], 2 * (3 * 25 + 4));
    assert_eq!(summary["areas"].as_array().unwrap().len(), 2);
    assert_eq!(summary["path"]["strokes"].as_array().unwrap().len(), 1);
    let csv = std::fs::read_to_string(dir.path().join("split.timplan/runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("area,run,"));
    assert_eq!(lines.len(), 1 + 2 * 3);
    assert!(lines[4].starts_with("1,0,"), "{}", lines[4]);
}

/// The results carry their model version, and the report lists every term
/// of the objective and the paste lost off the grid (model version 2).
#[test]
fn best_json_and_the_report_carry_the_model_version_and_every_term() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let out = timplan(&small_run(product.to_str().unwrap(), &[]));
    assert!(out.status.code() != Some(2), "{}", stderr(&out));
    let result = dir.path().join("pad.timplan");
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(result.join("best.json")).unwrap()).unwrap();
    assert_eq!(best["model_version"], 2);
    assert_eq!(best["metrics"]["model_version"], 2);
    let html = std::fs::read_to_string(result.join("report.html")).unwrap();
    for term in [
        "comp_cool",
        "comp_over",
        "comp_tab",
        "init_over",
        "void_area_init",
        "void_area_med",
        "void_bin_init",
        "void_bin_med",
    ] {
        assert!(
            html.contains(&format!("term {term}")),
            "term {term} missing"
        );
    }
    assert!(html.contains("lost off the grid"));
    assert!(html.contains("docs/model.md version 2"));
}

/// An output folder that cannot be written is refused before the runs, not
/// after them, and the message names the folder.
#[test]
fn an_output_folder_that_cannot_be_written_is_refused_before_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let blocker = write_product(dir.path(), "a-file", "not a folder");
    let out_dir = blocker.join("results");
    let o = out_dir.to_str().unwrap();
    let p = product.to_str().unwrap();
    // The early check's message ("cannot be written"), not a failed write
    // of best.json after 10 000 evaluations.
    let out = timplan(&[
        "optimize", p, "--runs", "4", "--evals", "2500", "--quiet", "-o", o,
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains(o) && err.contains("cannot be written"),
        "{err}"
    );
    assert!(!err.contains(&format!("{o}/.tmp")), "{err}");
    assert!(!out_dir.exists());
}

#[test]
fn force_removes_the_program_an_earlier_run_wrote_beside_its_results() {
    let dir = tempfile::tempdir().unwrap();
    let product = write_product(dir.path(), "pad.toml", SMALL_PAD);
    let out_dir = dir.path().join("result");
    let (p, o) = (product.to_str().unwrap(), out_dir.to_str().unwrap());
    let first = timplan(&small_run(p, &["--out", o]));
    assert!(out_dir.join("best.json").is_file(), "{}", stderr(&first));
    // As `optimize --machine` leaves it; the new run has no program.
    std::fs::write(out_dir.join("best.ngc"), "(an older program)\n").unwrap();
    let forced = timplan(&small_run(p, &["--out", o, "--seed", "1", "--force"]));
    assert!(forced.status.code() != Some(2), "{}", stderr(&forced));
    assert!(!out_dir.join("best.ngc").exists(), "{}", stderr(&forced));
    assert!(
        stderr(&forced).contains("removed the earlier program"),
        "{}",
        stderr(&forced)
    );
}
