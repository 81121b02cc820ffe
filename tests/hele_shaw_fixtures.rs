//! Parity of `--model hele-shaw` with the independent implementation of
//! `docs/hele-shaw.md`: every case in `tests/data/fixtures-hs/` goes through
//! the product parser and the path reader and must agree with its
//! `expected.json` to the tolerances of `docs/model.md` (metrics, terms,
//! every `M_comp` grid, sealed cells). The cases are discovered, not
//! listed, so new ones are checked too.

mod common;

use common::*;
use timplan::model::{Model, ModelOptions, Routing};
use timplan::path::Path;
use timplan::product::Product;

fn check_case(dir: &std::path::Path) -> Vec<String> {
    let case = dir.file_name().unwrap().to_string_lossy().to_string();
    let expected = read_json(&dir.join("expected.json"));
    assert_eq!(
        expected["model"], "hele-shaw",
        "{case}: not a Hele-Shaw case"
    );
    let product = Product::load(&dir.join("product.toml")).expect("product.toml");
    let path = Path::load(&dir.join("path.json")).expect("path.json");
    let options = ModelOptions {
        routing: Routing::HeleShaw,
        ..ModelOptions::default()
    };
    let model = Model::new(&product, options);
    let mut ws = model.workspace();
    let eval = model.evaluate(&path, &mut ws).expect("evaluation settles");
    let mut failures = Vec::new();
    for cp in &ws.squeeze.checkpoints {
        let name = format!("M_comp@{}", cp.gap_mm);
        let want: Vec<f64> = expected["grids"][&name]
            .as_array()
            .unwrap_or_else(|| panic!("{case}: grid {name} missing"))
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(cp.m_comp.len(), want.len(), "{case}: grid {name} size");
        let bad: Vec<usize> = (0..want.len())
            .filter(|&c| !cell_agrees(cp.m_comp[c], want[c]))
            .collect();
        if let Some(&c) = bad.first() {
            failures.push(format!(
                "{case}: {name}: {} cells differ, first at {c}: got {:.17e}, want {:.17e}",
                bad.len(),
                cp.m_comp[c],
                want[c]
            ));
        }
    }
    let m = &eval.metrics;
    let t = &eval.terms;
    let mut metric = |name: &str, got: f64, want: &serde_json::Value| {
        let want = want
            .as_f64()
            .unwrap_or_else(|| panic!("{case}: {name} missing"));
        if !metric_agrees(got, want) {
            failures.push(format!("{case}: {name}: got {got:.17e}, want {want:.17e}"));
        }
    };
    for (name, got) in [
        ("objective", eval.objective),
        ("coverage", m.coverage),
        ("taboo", m.taboo),
        ("void", m.void),
        ("void_init", m.void_init),
        ("void_med", m.void_med),
        ("amount_mm3", m.amount_mm3),
        ("lost_mm3", m.lost_mm3),
        ("sealed_cells", eval.sealed_cells as f64),
    ] {
        metric(name, got, &expected[name]);
    }
    if let Some(want) = expected["overflow_ratio"].as_f64() {
        metric(
            "overflow_ratio",
            m.overflow_ratio.unwrap_or(f64::NAN),
            &want.into(),
        );
    }
    // Every term, by the names of `evaluate --json` and the fixtures.
    for (name, got) in t.entries() {
        metric(&format!("terms.{name}"), got, &expected["terms"][name]);
    }
    if m.converged != expected["converged"].as_bool().unwrap() {
        failures.push(format!("{case}: converged: got {}", m.converged));
    }
    failures
}

#[test]
fn every_hele_shaw_fixture_agrees_with_the_independent_implementation() {
    let mut failures = Vec::new();
    for dir in cases_in(fixtures_hs_dir()) {
        failures.extend(check_case(&dir));
    }
    assert!(
        failures.is_empty(),
        "Hele-Shaw fixture disagreements:\n{}",
        failures.join("\n")
    );
}
