//! The bead check of `optimize --machine` (issue 32; `src/machine/bead.rs`):
//! a bead taller than the nozzle's height above the part is warned of
//! before the runs and after them, with its numbers; a flat one is not.

mod common;

fn product(gap: f64, bead_width: f64) -> String {
    format!(
        "name = \"bead\"\n[domain]\nwidth = 40.0\nheight = 40.0\ncell = 1.0\n\
         [process]\ngap = {gap}\nbead_width = {bead_width}\n\
         [[cooling]]\nouter = [[5.0, 5.0], [35.0, 5.0], [35.0, 35.0], [5.0, 35.0]]\n"
    )
}

fn stderr_of(text: &str, name: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = common::timplan(&[
        "optimize",
        file.to_str().unwrap(),
        "--machine",
        "grbl-desktop",
        "--runs",
        "2",
        "--evals",
        "60",
        "--out",
        dir.path().join("out").to_str().unwrap(),
        "--quiet",
    ]);
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_bead_taller_than_the_nozzle_is_warned_of_before_and_after_the_runs() {
    // 900 mm² × 0.5 mm = 450 mm³ over a stroke of some 100 mm: λ ≈ 4.5,
    // 1.8 mm tall at 2.5 mm wide, under grbl-desktop's nozzle at 0.6 mm.
    let err = stderr_of(&product(0.5, 2.5), "tall");
    assert!(err.contains("the runs' first stroke"), "{err}");
    assert!(
        err.contains("the delivered path's bead on grbl-desktop"),
        "{err}"
    );
    assert!(err.contains("dispense_z = 0.6 mm above the part"), "{err}");
}

#[test]
fn a_flat_bead_is_not() {
    // 900 mm² × 0.05 mm = 45 mm³: λ ≈ 0.5, 0.1 mm tall at 5 mm wide.
    let err = stderr_of(&product(0.05, 5.0), "flat");
    assert!(!err.contains("is a bead"), "{err}");
}
