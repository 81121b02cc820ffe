//! The vendored fixtures cannot drift unseen from the team's copies.
//!
//! `tests/data/fixtures`, `tests/data/fixtures-hs` and
//! `tests/data/study-paper.csv` are copies of the team's shared folder
//! (`tests/data/README.md`). Where that folder exists (`$TIMPLAN_SHARED`,
//! else `../shared` beside the repository), every file of each set must
//! equal its counterpart byte for byte, and neither side may hold a file
//! the other lacks. A bare clone has no such folder, and the check says it
//! skipped. This is the one place in the repository that names it.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("TIMPLAN_SHARED") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"),
    };
    dir.is_dir().then_some(dir)
}

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// Every file under `root`, as paths relative to it.
fn files_under(root: &Path) -> BTreeSet<PathBuf> {
    let mut found = BTreeSet::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                found.insert(path.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    found
}

fn same_bytes(ours: &Path, theirs: &Path) -> bool {
    std::fs::read(ours).unwrap_or_else(|e| panic!("{}: {e}", ours.display()))
        == std::fs::read(theirs).unwrap_or_else(|e| panic!("{}: {e}", theirs.display()))
}

#[test]
fn the_vendored_fixtures_equal_the_teams_copies() {
    let Some(shared) = shared_dir() else {
        eprintln!("skipped: no shared folder beside the repository (set TIMPLAN_SHARED)");
        return;
    };
    let mut drift = Vec::new();
    for (ours, theirs) in [
        (data().join("fixtures"), shared.join("fixtures")),
        (data().join("fixtures-hs"), shared.join("fixtures-hs")),
    ] {
        let (a, b) = (files_under(&ours), files_under(&theirs));
        for only in a.symmetric_difference(&b) {
            let side = if a.contains(only) {
                "only in tests/data"
            } else {
                "missing from tests/data"
            };
            drift.push(format!("{}: {side}", ours.join(only).display()));
        }
        for file in a.intersection(&b) {
            if !same_bytes(&ours.join(file), &theirs.join(file)) {
                drift.push(format!(
                    "{}: differs from {}",
                    ours.join(file).display(),
                    theirs.join(file).display()
                ));
            }
        }
    }
    let (ours, theirs) = (
        data().join("study-paper.csv"),
        shared.join("spec/study-paper.csv"),
    );
    if !same_bytes(&ours, &theirs) {
        drift.push(format!(
            "{}: differs from {}",
            ours.display(),
            theirs.display()
        ));
    }
    assert!(
        drift.is_empty(),
        "the vendored test data drifted from the team's copies; copy them again:\n{}",
        drift.join("\n")
    );
}
