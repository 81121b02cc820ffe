//! The optimize report with a machine (issue 14, Report): the as-run path
//! drawn over the product and coloured by its bead `λ`, the planned speed
//! and `λ` along the path, and what the machine cost against a machine-free
//! optimization given with `--baseline`.

mod common;

use common::{read_json, timplan};
use serde_json::Value;
use std::path::Path as FsPath;
use std::process::Output;
use timplan::machine::{Profile, read_program};
use timplan::path::Path;
use timplan::product::Product;
use timplan::report::style::sig;
use timplan::report::{AS_RUN_TITLE, MACHINE_COST_TITLE, SPEED_CHART_TITLE};

const PRODUCT: &str = "samples/a-ecu-pad.toml";
const MACHINE: &str = "linuxcnc-gantry";

/// `optimize` of sample A, small, into `out`, with `more` arguments.
fn optimize(out: &FsPath, more: &[&str]) -> Output {
    let mut args = vec![
        "optimize",
        PRODUCT,
        "--runs",
        "2",
        "--evals",
        "300",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend(more);
    timplan(&args)
}

/// The two numbers of the as-run panel's note, "λ from LO to HI mm³/mm".
fn legend_range(html: &str) -> (String, String) {
    let (_, rest) = html.split_once("λ from ").expect("the λ panel's note");
    let (range, _) = rest.split_once(" mm³/mm").unwrap();
    let (lo, hi) = range.split_once(" to ").unwrap();
    (lo.to_string(), hi.to_string())
}

/// The least and the most λ of a path's pieces.
fn lambda_range(path: &Path) -> (f64, f64) {
    path.lambda_mm3_per_mm
        .as_ref()
        .expect("a program's own amounts")
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), l| {
            (lo.min(*l), hi.max(*l))
        })
}

#[test]
fn the_report_draws_the_as_run_path_by_lambda_and_plots_speed_and_lambda_along_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let run = optimize(&out, &["--machine", MACHINE]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let svg = std::fs::read_to_string(out.join("best.svg")).unwrap();
    for (what, text) in [("report.html", &html), ("best.svg", &svg)] {
        assert!(text.contains(AS_RUN_TITLE), "{what}: no as-run panel");
        assert!(
            text.contains("class=\"lambda-scale\""),
            "{what}: no λ scale"
        );
        // Pre- and post-flow of the gantry's valve: two dots a stroke.
        assert!(text.contains(" dwell dots"), "{what}: no dots");
    }
    assert!(html.contains(SPEED_CHART_TITLE), "no speed and λ chart");
    assert!(html.contains(MACHINE_COST_TITLE));
    assert!(
        html.contains("--baseline DIR0/best.json"),
        "without --baseline the report says how to compare"
    );

    // The legend's ends are the as-run path's least and most λ, as
    // best.json gives them, printed to four significant digits.
    let best = read_json(&out.join("best.json"));
    let as_run = &best["machine"]["as_run"];
    let (lo, hi) = (
        as_run["lambda_mm3_per_mm"]["min"].as_f64().unwrap(),
        as_run["lambda_mm3_per_mm"]["max"].as_f64().unwrap(),
    );
    assert!(0.0 < lo && lo <= hi, "{lo} .. {hi}");
    let (lo_text, hi_text) = legend_range(&html);
    assert_eq!(
        (lo_text.as_str(), hi_text.as_str()),
        (sig(lo).as_str(), sig(hi).as_str())
    );

    // And, independently, the λ that the program itself lays: its text
    // read back (parser, interpreter, as-run path) in pieces of cell/4.
    let root = FsPath::new(env!("CARGO_MANIFEST_DIR"));
    let product = Product::load(&root.join(PRODUCT)).unwrap();
    let profile = Profile::load(&root.join(format!("machines/{MACHINE}.toml"))).unwrap();
    let text = std::fs::read_to_string(out.join("best.ngc")).unwrap();
    let (_, read) = read_program(&text, &profile, product.domain.cell / 4.0).unwrap();
    let (read_lo, read_hi) = lambda_range(&read.path);
    for (shown, laid) in [(&lo_text, read_lo), (&hi_text, read_hi)] {
        let shown: f64 = shown.parse().unwrap();
        assert!(
            (shown - laid).abs() <= 1e-3 * laid,
            "legend {shown}, the program lays {laid} mm³/mm"
        );
    }

    // The chart's speeds are the planned ones: never above the feed, and
    // the feed's reference line is labelled with it.
    let feed_mm_per_s = best["machine"]["feed_mm_per_min"].as_f64().unwrap() / 60.0;
    let fastest = as_run["speed_mm_per_s"]["max"].as_f64().unwrap();
    let slowest = as_run["speed_mm_per_s"]["min"].as_f64().unwrap();
    assert!(0.0 < slowest && slowest < fastest, "{slowest} .. {fastest}");
    assert!(
        fastest <= feed_mm_per_s * (1.0 + 1e-9),
        "{fastest} > {feed_mm_per_s}"
    );
    assert!(html.contains(&format!("feed {}", sig(feed_mm_per_s))));
    let length = as_run["length_mm"].as_f64().unwrap();
    assert!(length > 0.0 && as_run["pieces"].as_u64().unwrap() > 1);
}

#[test]
fn a_baseline_sets_the_machine_aware_result_beside_the_machine_free_one() {
    let dir = tempfile::tempdir().unwrap();
    let (free, aware) = (dir.path().join("free"), dir.path().join("aware"));
    let run = optimize(&free, &[]);
    assert_eq!(run.status.code(), Some(0));
    let baseline_file = free.join("best.json");
    let baseline = baseline_file.to_str().unwrap();
    let run = optimize(&aware, &["--machine", MACHINE, "--baseline", baseline]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (before, after) = (
        read_json(&baseline_file),
        read_json(&aware.join("best.json")),
    );
    let b = &after["machine"]["baseline"];
    for key in ["coverage", "objective", "overflow_ratio"] {
        assert_eq!(b[key], before["metrics"][key], "{key}");
        assert!(b[key].is_f64(), "{key}: {}", b[key]);
    }
    assert_eq!(b["file"], baseline);
    let pct = |x: &Value| format!("{:.2} %", 100.0 * x.as_f64().unwrap());
    let line = format!(
        "machine cost: coverage {} vs {} without the machine; objective {:.6} vs {:.6}",
        pct(&after["metrics"]["coverage"]),
        pct(&before["metrics"]["coverage"]),
        after["metrics"]["objective"].as_f64().unwrap(),
        before["metrics"]["objective"].as_f64().unwrap()
    );
    assert!(stdout.contains(&line), "{line}\nnot in:\n{stdout}");
    let html = std::fs::read_to_string(aware.join("report.html")).unwrap();
    assert!(html.contains(MACHINE_COST_TITLE));
    assert!(
        html.contains("without the machine"),
        "the comparison's sentence"
    );
    assert!(!html.contains("--baseline DIR0/best.json"));
}

#[test]
fn a_baseline_of_another_product_or_without_a_machine_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("other.json");
    std::fs::write(
        &other,
        r#"{"strokes": [], "product": "Some other pad", "metrics": {"objective": 1.0, "coverage": 0.9}}"#,
    )
    .unwrap();
    let other_name = other.to_str().unwrap();
    let out = dir.path().join("out");
    let run = optimize(&out, &["--machine", MACHINE, "--baseline", other_name]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains(other_name), "{err}");
    assert!(err.contains("Some other pad"), "{err}");
    assert!(!out.join("best.json").exists(), "refused before the work");

    let missing = dir.path().join("missing.json");
    let run = optimize(
        &out,
        &[
            "--machine",
            MACHINE,
            "--baseline",
            missing.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("missing.json"), "{err}");

    let run = optimize(&out, &["--baseline", other_name]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("--machine"), "{err}");
}
