//! Helpers shared by the integration tests: where the fixtures are, the
//! parity tolerances of `tests/data/fixtures/README.md`, and the binary.
#![allow(dead_code)]

use std::path::PathBuf;

/// The vendored test data: `tests/data/` in the repository.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The model fixtures: `$TIMPLAN_FIXTURES`, else the vendored copy in
/// `tests/data/fixtures` (`tests/data/README.md`).
pub fn fixtures_dir() -> PathBuf {
    match std::env::var_os("TIMPLAN_FIXTURES") {
        Some(dir) => PathBuf::from(dir),
        None => data_dir().join("fixtures"),
    }
}

/// The Hele-Shaw fixtures: `$TIMPLAN_FIXTURES_HS`, else the vendored copy
/// in `tests/data/fixtures-hs`.
pub fn fixtures_hs_dir() -> PathBuf {
    match std::env::var_os("TIMPLAN_FIXTURES_HS") {
        Some(dir) => PathBuf::from(dir),
        None => data_dir().join("fixtures-hs"),
    }
}

/// Every fixture case (a folder with `product.toml`), sorted by name.
pub fn fixture_cases() -> Vec<PathBuf> {
    cases_in(fixtures_dir())
}

/// Every case folder (with `product.toml`) in `dir`, sorted by name.
pub fn cases_in(dir: PathBuf) -> Vec<PathBuf> {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("fixtures at {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("product.toml").is_file())
        .collect();
    cases.sort();
    assert!(!cases.is_empty(), "no fixture cases in {}", dir.display());
    cases
}

/// Metrics agree to 1e-6 relative, or 1e-9 absolute near zero.
pub fn metric_agrees(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-9 || (got - want).abs() <= 1e-6 * want.abs()
}

/// Grid cells agree to 1e-9 relative (absolute near zero).
pub fn cell_agrees(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-9 * want.abs().max(1e-9)
}

pub fn read_json(path: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `timplan ARGS…`, run to the end.
pub fn timplan(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args(args)
        .output()
        .expect("run timplan")
}

/// A fixture case's `product.toml` and `path.json`, as arguments.
pub fn case_files(dir: &std::path::Path) -> (String, String) {
    (
        dir.join("product.toml").display().to_string(),
        dir.join("path.json").display().to_string(),
    )
}

/// A 32 × 16 mm strip in two 16 × 16 sub-areas, stitched at [16, 8]; the
/// first starts at [2, 8].
pub const TWO_HALVES: &str = r#"
name = "two halves"
[domain]
width = 32.0
height = 16.0
cell = 0.8
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[3.0, 3.0], [29.0, 3.0], [29.0, 13.0], [3.0, 13.0]]
[[split]]
window = [0.0, 0.0, 16.0, 16.0]
start = [2.0, 8.0]
end = [16.0, 8.0]
[[split]]
window = [16.0, 0.0, 32.0, 16.0]
start = [16.0, 8.0]
"#;

/// A product file's ring of `n` vertices on the circle of `radius` round
/// `centre`, as `[[x, y], ...]` with 4 decimals.
pub fn circle_ring(centre: [f64; 2], radius: f64, n: usize) -> String {
    let points: Vec<String> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            format!(
                "[{:.4}, {:.4}]",
                centre[0] + radius * a.cos(),
                centre[1] + radius * a.sin()
            )
        })
        .collect();
    format!("[{}]", points.join(", "))
}
