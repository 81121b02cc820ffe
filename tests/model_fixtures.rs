//! Parity with the independent implementation of `docs/model.md`: every
//! case in `tests/data/fixtures/` goes through the product parser and the
//! path reader and must agree with its `expected.json` to the tolerances of
//! the fixtures README (metrics, terms, every grid, sealed cells, initial
//! void area). The cases are discovered, not listed, so new ones are
//! checked too.

mod common;

use common::*;
use timplan::model::{Model, ModelOptions};
use timplan::path::Path;
use timplan::product::{Masks, Product};

fn grid_of(expected: &serde_json::Value, name: &str) -> Vec<f64> {
    expected["grids"][name]
        .as_array()
        .unwrap_or_else(|| panic!("grid {name} missing"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn compare_grid(case: &str, name: &str, got: &[f64], want: &[f64], failures: &mut Vec<String>) {
    assert_eq!(got.len(), want.len(), "{case}: grid {name} size");
    let bad: Vec<usize> = (0..got.len())
        .filter(|&c| !cell_agrees(got[c], want[c]))
        .collect();
    if let Some(&c) = bad.first() {
        failures.push(format!(
            "{case}: {name}: {} cells differ, first at {c}: got {:.17e}, want {:.17e}",
            bad.len(),
            got[c],
            want[c]
        ));
    }
}

/// Runs one case with the given masks and returns the disagreements.
fn check_case(dir: &std::path::Path, masks: Masks, product: &Product) -> Vec<String> {
    let case = dir.file_name().unwrap().to_string_lossy().to_string();
    let expected = read_json(&dir.join("expected.json"));
    let path = Path::load(&dir.join("path.json")).expect("path.json");
    let mut failures = Vec::new();
    compare_grid(
        &case,
        "M_cool",
        &masks.cool,
        &grid_of(&expected, "M_cool"),
        &mut failures,
    );
    compare_grid(
        &case,
        "M_tab",
        &masks.tab,
        &grid_of(&expected, "M_tab"),
        &mut failures,
    );
    let model = Model::from_masks(
        masks,
        product.process,
        product.objective,
        ModelOptions::default(),
    );
    let mut ws = model.workspace();
    let eval = model.evaluate(&path, &mut ws).expect("evaluation settles");
    compare_grid(
        &case,
        "V0",
        &ws.v0,
        &grid_of(&expected, "V0"),
        &mut failures,
    );
    for cp in &ws.squeeze.checkpoints {
        let name = format!("M_comp@{}", cp.gap_mm);
        compare_grid(
            &case,
            &name,
            &cp.m_comp,
            &grid_of(&expected, &name),
            &mut failures,
        );
    }
    let m = &eval.metrics;
    let metric = |failures: &mut Vec<String>, name: &str, got: f64, want: &serde_json::Value| {
        let want = want
            .as_f64()
            .unwrap_or_else(|| panic!("{case}: {name} missing"));
        if !metric_agrees(got, want) {
            failures.push(format!("{case}: {name}: got {got:.17e}, want {want:.17e}"));
        }
    };
    metric(
        &mut failures,
        "objective",
        eval.objective,
        &expected["objective"],
    );
    metric(&mut failures, "coverage", m.coverage, &expected["coverage"]);
    metric(&mut failures, "taboo", m.taboo, &expected["taboo"]);
    metric(&mut failures, "void", m.void, &expected["void"]);
    metric(
        &mut failures,
        "void_init",
        m.void_init,
        &expected["void_init"],
    );
    metric(&mut failures, "void_med", m.void_med, &expected["void_med"]);
    metric(
        &mut failures,
        "amount_mm3",
        m.amount_mm3,
        &expected["amount_mm3"],
    );
    metric(&mut failures, "lost_mm3", m.lost_mm3, &expected["lost_mm3"]);
    metric(
        &mut failures,
        "initial_void_area_mm2",
        eval.initial_void_area_mm2,
        &expected["initial_void_area_mm2"],
    );
    metric(
        &mut failures,
        "sealed_cells",
        eval.sealed_cells as f64,
        &expected["sealed_cells"],
    );
    match (m.overflow_ratio, expected["overflow_ratio"].as_f64()) {
        (Some(got), Some(want)) => metric(&mut failures, "overflow_ratio", got, &want.into()),
        (None, None) => {}
        (got, want) => failures.push(format!(
            "{case}: overflow_ratio: got {got:?}, want {want:?}"
        )),
    }
    if m.converged != expected["converged"].as_bool().unwrap() {
        failures.push(format!("{case}: converged: got {}", m.converged));
    }
    let t = &eval.terms;
    let terms = &expected["terms"];
    // Every term, by the names of `evaluate --json` and the fixtures.
    for (name, got) in t.entries() {
        metric(&mut failures, &format!("terms.{name}"), got, &terms[name]);
    }
    failures
}

#[test]
fn every_fixture_agrees_with_the_independent_implementation() {
    let mut failures = Vec::new();
    for dir in fixture_cases() {
        let product = Product::load(&dir.join("product.toml")).expect("product.toml");
        let masks = Masks::new(&product);
        failures.extend(check_case(&dir, masks, &product));
    }
    assert!(
        failures.is_empty(),
        "fixture disagreements:\n{}",
        failures.join("\n")
    );
}

/// The model alone, fed the fixture's own masks: separates a model
/// disagreement from a rasterization one.
#[test]
fn the_model_agrees_given_the_fixture_masks() {
    use timplan::product::{Domain, Grid, ObjectiveConfig, Process, Weighting};
    let mut failures = Vec::new();
    for dir in fixture_cases() {
        let expected = read_json(&dir.join("expected.json"));
        let text = std::fs::read_to_string(dir.join("product.toml")).unwrap();
        let doc: toml::Table = text.parse().unwrap();
        let num = |t: &toml::Value, k: &str| {
            t.get(k)
                .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
        };
        let p = &doc["process"];
        let process = Process {
            gap_mm: num(p, "gap").unwrap(),
            gap_min_mm: num(p, "gap_min"),
            gap_max_mm: num(p, "gap_max"),
            bead_width_mm: num(p, "bead_width").unwrap(),
            amount_factor: num(p, "amount_factor").unwrap_or(1.0),
        };
        let mut objective = ObjectiveConfig::default();
        if let Some(o) = doc.get("objective") {
            let f = |k: &str, d: Weighting| {
                o.get(k)
                    .and_then(|v| v.as_str())
                    .map(|s| Weighting::from_name(s).unwrap())
                    .unwrap_or(d)
            };
            objective.f_con = f("f_con", objective.f_con);
            objective.f_area = f("f_area", objective.f_area);
            objective.f_init = f("f_init", objective.f_init);
            objective.w_void_bin = num(o, "w_void_bin").unwrap_or(objective.w_void_bin);
        }
        let g = &expected["grid"];
        let grid = Grid {
            nx: g["nx"].as_u64().unwrap() as usize,
            ny: g["ny"].as_u64().unwrap() as usize,
            cell: g["cell"].as_f64().unwrap(),
        };
        let cool = grid_of(&expected, "M_cool");
        let masks = Masks {
            grid,
            vent: vec![false; cool.len()],
            floors: Vec::new(),
            over: cool.iter().map(|c| 1.0 - c).collect(),
            tab: grid_of(&expected, "M_tab"),
            cool,
        };
        let product = Product {
            name: String::new(),
            domain: Domain {
                width: 0.0,
                height: 0.0,
                cell: grid.cell,
            },
            process,
            cooling: vec![],
            taboo: vec![],
            objective,
            splits: vec![],
        };
        failures.extend(check_case(&dir, masks, &product));
    }
    assert!(
        failures.is_empty(),
        "fixture disagreements:\n{}",
        failures.join("\n")
    );
}
