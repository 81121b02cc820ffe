//! Grid masks against the independent implementation's fixtures
//! (`tests/data/fixtures/*/expected.json`, `docs/model.md §1`): `M_cool` and
//! `M_tab` to 1e-9 relative per cell, and the grid's size and cell.
//!
//! Every fixture folder present is checked, including ones added later.
//! The folder is the vendored `tests/data/fixtures`, or the one named by
//! `TIMPLAN_FIXTURES`.

use std::path::PathBuf;

use serde_json::Value;
use timplan::product::{Masks, Product};

fn fixtures_dir() -> PathBuf {
    match std::env::var_os("TIMPLAN_FIXTURES") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fixtures")),
    }
}

fn fixture_folders() -> Vec<PathBuf> {
    let dir = fixtures_dir();
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| {
        panic!(
            "cannot read the fixtures folder {} ({e}); set TIMPLAN_FIXTURES",
            dir.display()
        )
    });
    let mut folders: Vec<PathBuf> = entries
        .map(|e| e.expect("readable fixtures entry").path())
        .filter(|p| p.join("product.toml").is_file())
        .collect();
    folders.sort();
    assert!(
        !folders.is_empty(),
        "no fixture folders in {}",
        dir.display()
    );
    folders
}

fn grid_of(expected: &Value, key: &str, folder: &str) -> Vec<f64> {
    expected["grids"][key]
        .as_array()
        .unwrap_or_else(|| panic!("{folder}: expected.json has no grids.{key}"))
        .iter()
        .map(|v| v.as_f64().expect("grid values are numbers"))
        .collect()
}

/// Per-cell agreement "to 1e-9 relative" (fixtures README); a zero must be a zero.
fn mismatches(ours: &[f64], theirs: &[f64], nx: usize) -> Vec<String> {
    ours.iter()
        .zip(theirs)
        .enumerate()
        .filter(|(_, (a, b))| (*a - *b).abs() > 1e-9 * a.abs().max(b.abs()))
        .map(|(i, (a, b))| format!("cell ({}, {}): ours {a}, theirs {b}", i % nx, i / nx))
        .collect()
}

#[test]
fn masks_match_every_fixture() {
    let mut failures = Vec::new();
    for folder in fixture_folders() {
        let name = folder.file_name().unwrap().to_string_lossy().to_string();
        let product = Product::load(&folder.join("product.toml"))
            .unwrap_or_else(|e| panic!("{name}: the fixture product is refused: {e}"));
        let text = std::fs::read_to_string(folder.join("expected.json")).expect("expected.json");
        let expected: Value = serde_json::from_str(&text).expect("expected.json is JSON");
        let masks = Masks::new(&product);

        let grid = &expected["grid"];
        let (nx, ny) = (
            grid["nx"].as_u64().unwrap() as usize,
            grid["ny"].as_u64().unwrap() as usize,
        );
        let cell = grid["cell"].as_f64().unwrap();
        assert_eq!(
            (masks.grid.nx, masks.grid.ny),
            (nx, ny),
            "{name}: grid size"
        );
        assert!(
            (masks.grid.cell - cell).abs() <= 1e-12 * cell,
            "{name}: cell {} vs {cell}",
            masks.grid.cell
        );

        for (key, ours) in [("M_cool", &masks.cool), ("M_tab", &masks.tab)] {
            let theirs = grid_of(&expected, key, &name);
            assert_eq!(ours.len(), theirs.len(), "{name}: {key} length");
            let bad = mismatches(ours, &theirs, nx);
            if !bad.is_empty() {
                failures.push(format!(
                    "{name} {key}: {} cells differ, first: {}",
                    bad.len(),
                    bad[0]
                ));
            }
        }
        for (c, o) in masks.cool.iter().zip(&masks.over) {
            assert_eq!(*o, 1.0 - c, "{name}: M_over is 1 − M_cool");
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
