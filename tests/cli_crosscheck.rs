//! The Hele-Shaw model as a user runs it (`docs/hele-shaw.md`):
//! `evaluate --model hele-shaw --json` agrees with the fixtures, `bench`
//! and `render` take `--model`, and `crosscheck` gives its verdict, JSON,
//! exit code and picture.

mod common;

use common::*;

fn case(name: &str) -> (String, String) {
    case_files(&fixtures_hs_dir().join(name))
}

#[test]
fn evaluate_with_the_hele_shaw_model_agrees_with_every_fixture_and_names_its_model() {
    for dir in cases_in(fixtures_hs_dir()) {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let (product, path) = case(&name);
        let out = timplan(&[
            "evaluate",
            &product,
            &path,
            "--model",
            "hele-shaw",
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let want = read_json(&dir.join("expected.json"));
        assert_eq!(got["model"], "hele-shaw");
        for key in [
            "objective",
            "coverage",
            "taboo",
            "void",
            "lost_mm3",
            "sealed_cells",
        ] {
            let (g, w) = (got[key].as_f64().unwrap(), want[key].as_f64().unwrap());
            assert!(metric_agrees(g, w), "{name}: {key}: got {g}, want {w}");
        }
    }
}

#[test]
fn bench_and_render_take_the_model() {
    let (product, path) = case("01-straight-bead");
    let out = timplan(&[
        "bench",
        &product,
        &path,
        "--evals",
        "3",
        "--model",
        "hele-shaw",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(got["model"], "hele-shaw");
    assert!(got["work_per_eval"]["pressure_solves"].as_u64().unwrap() > 0);
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("hs.svg");
    let svg = svg.to_str().unwrap();
    let out = timplan(&["render", &product, &path, "--model", "hele-shaw", "-o", svg]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(svg).unwrap().starts_with("<svg"));
    let out = timplan(&["evaluate", &product, &path, "--model", "navier-stokes"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("hele-shaw"));
}

#[test]
fn crosscheck_agrees_on_the_serpentine_and_differs_on_the_straight_bead() {
    // The fixtures of both models: 02's IoU is 0.966 and its coverages
    // 91.72 % and 91.79 %; 01's IoU is 0.926 and coverage 90.4 % against 88.7 %.
    let (product, path) = case("02-serpentine-screw-holes");
    let out = timplan(&["crosscheck", &product, &path, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(got["verdict"], "agree");
    let iou = got["checkpoints"][0]["iou"].as_f64().unwrap();
    assert!((iou - 0.9663).abs() < 1e-3, "IoU {iou}");
    let want = read_json(&fixtures_hs_dir().join("02-serpentine-screw-holes/expected.json"));
    let hs = got["hele_shaw"]["coverage"].as_f64().unwrap();
    assert!(metric_agrees(hs, want["coverage"].as_f64().unwrap()));
    let heuristic = read_json(&fixtures_dir().join("02-serpentine-screw-holes/expected.json"));
    let h = got["heuristic"]["coverage"].as_f64().unwrap();
    assert!(metric_agrees(h, heuristic["coverage"].as_f64().unwrap()));

    let (product, path) = case("01-straight-bead");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("cc.svg");
    let svg = svg.to_str().unwrap();
    let out = timplan(&["crosscheck", &product, &path, "-o", svg]);
    assert_eq!(out.status.code(), Some(1), "a difference exits 1");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("verdict: DIFFER")
            && text.contains("IoU 0.926")
            && text.contains("coverage: 90.43 %"),
        "{text}"
    );
    let picture = std::fs::read_to_string(svg).unwrap();
    assert!(picture.contains("Hele-Shaw") && picture.contains("differ"));
    // Each view has its own title, and the difference panels count the
    // cells wetted under one model only, not voids.
    for title in [
        "Heuristic, squeezed to gap",
        "Hele-Shaw, squeezed to gap",
        "Difference at gap",
        "cells wet in one model only",
    ] {
        assert!(picture.contains(title), "{title}");
    }
    assert!(!picture.contains(">Squeezed to gap"));
    // The picture is never written over an input.
    let out = timplan(&["crosscheck", &product, &path, "-o", &path, "--force"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `optimize --select crosscheck` picks, among the top runs, the path with
/// the lowest Hele-Shaw objective: never above the default selection's.
#[test]
fn optimize_select_crosscheck_never_picks_a_path_worse_under_hele_shaw() {
    let product = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/b-power-module.toml");
    let dir = tempfile::tempdir().unwrap();
    let hele_shaw_objective = |select: &str| {
        let out_dir = dir.path().join(select);
        let out = timplan(&[
            "optimize",
            product,
            "--runs",
            "4",
            "--evals",
            "80",
            "--threads",
            "1",
            "--quiet",
            "--json",
            "--select",
            select,
            "--top",
            "4",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.code().is_some_and(|c| c <= 1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let cross = &summary["crosscheck"];
        assert!(cross["verdict"] == "agree" || cross["verdict"] == "differ");
        // The summary's cross-check is of the path written to best.json.
        let best = out_dir.join("best.json");
        let check = timplan(&["crosscheck", product, best.to_str().unwrap(), "--json"]);
        let check: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        assert_eq!(
            check["hele_shaw"]["objective"],
            cross["hele_shaw"]["objective"]
        );
        cross["hele_shaw"]["objective"].as_f64().unwrap()
    };
    let default = hele_shaw_objective("objective");
    let chosen = hele_shaw_objective("crosscheck");
    assert!(chosen <= default, "chosen {chosen}, default {default}");
}

/// `--select crosscheck` on a split product selects again in each
/// sub-area, and the summary cross-checks the joined path of best.json.
#[test]
fn optimize_select_crosscheck_takes_split_products() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("halves.toml");
    std::fs::write(&product, common::TWO_HALVES).unwrap();
    let product = product.to_str().unwrap();
    let out_dir = dir.path().join("out");
    let out = timplan(&[
        "optimize",
        product,
        "--runs",
        "3",
        "--evals",
        "40",
        "--segments",
        "3..3",
        "--threads",
        "1",
        "--select",
        "crosscheck",
        "--top",
        "3",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code().is_some_and(|c| c <= 1), "{stderr}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let best = out_dir.join("best.json");
    let check = timplan(&["crosscheck", product, best.to_str().unwrap(), "--json"]);
    let check: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    assert_eq!(
        check["hele_shaw"]["objective"],
        summary["crosscheck"]["hele_shaw"]["objective"]
    );
    assert_eq!(
        check["heuristic"]["objective"],
        summary["crosscheck"]["heuristic"]["objective"]
    );
}
