//! Every shipped sample product (`samples/*.toml`), optimized with the
//! defaults of `timplan optimize` (16 runs × 1 000 evaluations, K = 5..10,
//! seed 0), gives a converged path (`docs/model.md §5`: coverage ≥ 0.80,
//! taboo ≤ 0.01, voids ≤ 0.05); the split sample's path is one stroke
//! through its stitch point, the two-pad sample's one stroke per pad.
//!
//! 16 000 evaluations per sample: run on purpose, in release,
//! `cargo test --release --test optimize_samples -- --ignored`. The suite
//! (and CI) runs every sample at a budget it can wait for, 4 runs × 400
//! evaluations, and asks the same of it: a delivered path usable under
//! both models (`docs/optimizer.md`, "Paths that hold under physics").

use std::path::PathBuf;
use std::process::Command;

fn optimize_sample(name: &str) -> serde_json::Value {
    optimize_sample_with(name, &[])
}

fn optimize_sample_with(name: &str, budget: &[&str]) -> serde_json::Value {
    let product = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name);
    let out = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args([
            "optimize",
            product.to_str().unwrap(),
            "--quiet",
            "--json",
            "--out",
        ])
        .arg(out.path())
        .args(budget)
        .output()
        .unwrap();
    assert_eq!(
        output.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

fn assert_converged(name: &str, summary: &serde_json::Value) {
    let m = &summary["metrics"];
    let (coverage, taboo, void) = (
        m["coverage"].as_f64().unwrap(),
        m["taboo"].as_f64().unwrap(),
        m["void"].as_f64().unwrap(),
    );
    assert!(
        coverage >= 0.80 && taboo <= 0.01 && void <= 0.05,
        "{name}: coverage {coverage}, taboo {taboo}, void {void}"
    );
    assert_eq!(summary["converged"], true);
}

/// CI's budget: 4 runs × 400 evaluations (about 17 s for all seven
/// samples in release on two cores).
const CI_BUDGET: [&str; 4] = ["--runs", "4", "--evals", "400"];

#[test]
fn every_sample_at_ci_budget_delivers_a_path_usable_under_both_models() {
    for name in [
        "a-ecu-pad.toml",
        "b-power-module.toml",
        "c-l-shape.toml",
        "d-inverter-strip.toml",
        "e-split.toml",
        "f-dxf-baseplate.toml",
        "g-igbt-two-pads.toml",
    ] {
        let summary = optimize_sample_with(name, &CI_BUDGET);
        assert_converged(name, &summary);
        let d = &summary["delivered"];
        assert_eq!(d["usable"], true, "{name}: {d}");
        for model in ["heuristic", "hele_shaw"] {
            let m = &d[model];
            assert_eq!(m["converged"], true, "{name} under {model}: {m}");
            assert!(
                m["void"].as_f64().unwrap() <= 0.005,
                "{name} under {model}: {m}"
            );
        }
    }
}

#[test]
#[ignore = "16 000 evaluations per sample: run with --ignored, in release"]
fn every_single_area_sample_gives_a_converged_path() {
    for name in [
        "a-ecu-pad.toml",
        "b-power-module.toml",
        "c-l-shape.toml",
        "d-inverter-strip.toml",
    ] {
        let summary = optimize_sample(name);
        assert_converged(name, &summary);
        // The runs' budget and the delivered path's polish (5 % of it).
        assert_eq!(summary["evals"], 16 * 1000 + 800);
    }
}

#[test]
#[ignore = "2 × 16 000 evaluations: run with --ignored, in release"]
fn split_sample_gives_one_converged_stroke_through_the_stitch_point() {
    let summary = optimize_sample("e-split.toml");
    assert_converged("e-split.toml", &summary);
    let strokes = summary["path"]["strokes"].as_array().unwrap();
    assert_eq!(strokes.len(), 1);
    let stitch = serde_json::json!([40.0, 25.0]);
    assert_eq!(
        strokes[0]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| **p == stitch)
            .count(),
        1
    );
    assert_eq!(summary["areas"].as_array().unwrap().len(), 2);
}

#[test]
#[ignore = "2 × 16 000 evaluations: run with --ignored, in release"]
fn two_pad_sample_gives_a_converged_stroke_per_pad() {
    let summary = optimize_sample("g-igbt-two-pads.toml");
    assert_converged("g-igbt-two-pads.toml", &summary);
    assert_eq!(summary["path"]["strokes"].as_array().unwrap().len(), 2);
    let areas = summary["areas"].as_array().unwrap();
    assert_eq!(areas.len(), 2);
    for area in areas {
        let runs = area["runs"].as_array().unwrap();
        let converged = runs.iter().filter(|r| r["converged"] == true).count();
        assert!(
            10 * converged >= 9 * runs.len(),
            "group {}: {converged} of {} runs converged",
            area["group"],
            runs.len()
        );
    }
}
