//! The importer against LinuxCNC's own interpreter on the sample programs
//! LinuxCNC ships (`/usr/share/linuxcnc/ncfiles`), with the spindle as the
//! dispenser (M3/M4 on, M5 off, immediate: how plasma and laser programs
//! signal "process on"); rapids with it on lay material too (spec: Import).
//! For every program, either our strokes and dots are rs274's, or our
//! importer refuses it naming the construct. Never a panic, never a
//! different path, never a hang.
//!
//! rs274 runs each time with the same tool table (tools 1–99, zero
//! offsets) and a fresh parameter file (all zero, `#5220` = 1), written by
//! `rs274::run`. It prints positions with 4 decimals in the program's
//! units, so "exactly" means: within half of the last printed digit (plus
//! one more digit where a work offset, itself printed rounded, is added).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use timplan::gcode::canon::{Canon, Move};
use timplan::gcode::import::{
    Dispensing, dispensing_with_rapid, end_point, import_program, moves_head,
};
use timplan::gcode::options::{DwellWords, ReadOptions, Units};
use timplan::gcode::rs274::{self, Rs274Dispenser};

const SAMPLES: &str = "/usr/share/linuxcnc/ncfiles";

/// Programs rs274 runs to the end that must match, among them ones with
/// parameters, expressions, O-word loops and subroutines.
const MUST_MATCH: &[&str] = &[
    "3dtest.ngc",
    "arcspiral.ngc",
    "cds.ngc",
    "plasmatest.ngc",
    "tort.ngc",
];

/// At least this many of the programs rs274 runs to the end must match.
const AT_LEAST_MATCHED: usize = 90;

/// The rapid speed of the reading options: rapids with the dispenser on
/// are feed moves at this speed on both sides.
const RAPID: f64 = 10_000.0;

fn ngc_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            ngc_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "ngc") {
            out.push(path);
        }
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn close3(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| close(*x, *y, tol))
}

fn same_move(ours: &Move, theirs: &Move, tol: f64) -> Result<(), String> {
    let ok = match (&ours.canon, &theirs.canon) {
        (
            Canon::Line {
                to: a,
                feed_mm_per_min: fa,
            },
            Canon::Line {
                to: b,
                feed_mm_per_min: fb,
            },
        ) => close3(a, b, tol) && close(*fa, *fb, tol),
        (
            Canon::Arc {
                to: a,
                center: ca,
                clockwise: da,
                turns: ta,
                feed_mm_per_min: fa,
            },
            Canon::Arc {
                to: b,
                center: cb,
                clockwise: db,
                turns: tb,
                feed_mm_per_min: fb,
            },
        ) => {
            close3(a, b, tol) && close3(ca, cb, tol) && da == db && ta == tb && close(*fa, *fb, tol)
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "line {}: ours {:?}, rs274 (output line {}) {:?}",
            ours.pos.line, ours.canon, theirs.pos.line, theirs.canon
        ))
    }
}

/// Every canonical motion and dwell, in order, against rs274's.
fn compare_moves(ours: &[Move], theirs: &[Move], tol: f64) -> Result<(), String> {
    // Zero-length moves move nothing (rs274 prints one for a tool change
    // at the tool-change position, which the importer ignores).
    let motions = |moves: &[Move]| -> Vec<Move> {
        let mut at = [0.0; 3];
        let mut out = Vec::new();
        for m in moves {
            match &m.canon {
                Canon::Dispenser { .. } | Canon::Stop => {}
                Canon::Dwell { .. } => out.push(m.clone()),
                c => {
                    if moves_head(at, c) {
                        out.push(m.clone());
                    }
                    at = end_point(c).unwrap_or(at);
                }
            }
        }
        out
    };
    let (a, b) = (motions(ours), motions(theirs));
    if a.len() != b.len() {
        return Err(format!("{} motions, rs274 {}", a.len(), b.len()));
    }
    for (m, n) in a.iter().zip(&b) {
        let same = match (&m.canon, &n.canon) {
            (Canon::Rapid { to: x }, Canon::Rapid { to: y }) => close3(x, y, tol),
            (Canon::Dwell { seconds: x }, Canon::Dwell { seconds: y }) => close(*x, *y, 1e-4),
            (
                Canon::ArcOffPlane {
                    to: x,
                    center: cx,
                    clockwise: dx,
                    ..
                },
                Canon::ArcOffPlane {
                    to: y,
                    center: cy,
                    clockwise: dy,
                    ..
                },
            ) => close3(x, y, tol) && close3(cx, cy, tol) && dx == dy,
            _ => same_move(m, n, tol).is_ok(),
        };
        if !same {
            return Err(format!(
                "line {}: ours {:?}, rs274 (output line {}) {:?}",
                m.pos.line, m.canon, n.pos.line, n.canon
            ));
        }
    }
    Ok(())
}

fn compare(ours: &Dispensing, theirs: &Dispensing, tol: f64) -> Result<(), String> {
    if ours.rapids_with_dispenser_on.len() != theirs.rapids_with_dispenser_on.len() {
        return Err(format!(
            "{} rapids with the dispenser on, rs274 {}",
            ours.rapids_with_dispenser_on.len(),
            theirs.rapids_with_dispenser_on.len()
        ));
    }
    if ours.strokes.len() != theirs.strokes.len() {
        return Err(format!(
            "{} strokes, rs274 {}",
            ours.strokes.len(),
            theirs.strokes.len()
        ));
    }
    for (k, (a, b)) in ours.strokes.iter().zip(&theirs.strokes).enumerate() {
        if !close3(&a.start, &b.start, tol) {
            return Err(format!(
                "stroke {k} starts at {:?}, rs274 {:?}",
                a.start, b.start
            ));
        }
        if a.moves.len() != b.moves.len() {
            return Err(format!(
                "stroke {k} has {} moves, rs274 {}",
                a.moves.len(),
                b.moves.len()
            ));
        }
        for (m, n) in a.moves.iter().zip(&b.moves) {
            same_move(m, n, tol).map_err(|e| format!("stroke {k}: {e}"))?;
        }
    }
    if ours.dots.len() != theirs.dots.len() {
        return Err(format!(
            "{} dots, rs274 {}",
            ours.dots.len(),
            theirs.dots.len()
        ));
    }
    for (a, b) in ours.dots.iter().zip(&theirs.dots) {
        if !close3(&a.at, &b.at, tol) || !close(a.seconds, b.seconds, 1e-4) {
            return Err(format!("dot {a:?}, rs274 {b:?}"));
        }
    }
    Ok(())
}

#[derive(Default)]
struct Counts {
    matched: Vec<String>,
    refused: BTreeMap<&'static str, Vec<String>>,
    /// Refused programs that rs274 runs to the end.
    refused_rs274_ran: usize,
    rs274_failed: Vec<String>,
    failures: Vec<String>,
}

#[test]
fn importer_reproduces_rs274_or_names_what_it_refuses_on_every_sample() {
    if !rs274::available() {
        assert!(
            std::env::var_os("CI").is_none(),
            "rs274 (Debian package linuxcnc-uspace) is required in CI"
        );
        eprintln!("skipped: rs274 is not installed (Debian package linuxcnc-uspace)");
        return;
    }
    let mut files = Vec::new();
    ngc_files(Path::new(SAMPLES), &mut files);
    files.sort();
    assert!(
        files.len() > 100,
        "expected LinuxCNC's samples under {SAMPLES}"
    );
    let options = ReadOptions {
        rapid_mm_per_min: RAPID,
        ..ReadOptions::from_commands(&["M3"], &["M5"], false, DwellWords::PSeconds, 1.0).unwrap()
    };
    let mut counts = Counts::default();
    for file in &files {
        let name = file.strip_prefix(SAMPLES).unwrap().display().to_string();
        let name = name.trim_start_matches('/').to_string();
        let text = std::fs::read(file).unwrap();
        let ours = std::panic::catch_unwind(|| import_program(&text, &options));
        let Ok(ours) = ours else {
            counts
                .failures
                .push(format!("{name}: the importer panicked"));
            continue;
        };
        let theirs = || rs274::run(file, Rs274Dispenser::Spindle).unwrap();
        match ours {
            Err(e) => match e.construct() {
                Some(c) => {
                    let rs274_ends = matches!(theirs(), Ok(t) if t.error.is_none());
                    counts.refused_rs274_ran += usize::from(rs274_ends);
                    counts
                        .refused
                        .entry(c.category())
                        .or_default()
                        .push(format!(
                            "{name}{}: {e}",
                            if rs274_ends { " (rs274 runs it)" } else { "" }
                        ));
                }
                None => match theirs() {
                    Ok(t) if t.error.is_some() => counts.rs274_failed.push(format!(
                        "{name}: both refuse; ours: {e}; rs274: {}",
                        t.error
                            .as_deref()
                            .unwrap_or_default()
                            .lines()
                            .next()
                            .unwrap_or("")
                    )),
                    _ => counts
                        .failures
                        .push(format!("{name}: refused without naming a construct: {e}")),
                },
            },
            Ok(import) => {
                let theirs = match theirs() {
                    Ok(t) => t,
                    Err(e) => {
                        counts.failures.push(format!(
                            "{name}: accepted, but rs274 did what we cannot read: {e}"
                        ));
                        continue;
                    }
                };
                if let Some(err) = &theirs.error {
                    counts.rs274_failed.push(format!(
                        "{name}: accepted; rs274: {}",
                        err.lines().next().unwrap_or("")
                    ));
                    continue;
                }
                let inches = import.summary.units.contains(&Units::Inch)
                    || theirs.units.contains(&Units::Inch);
                let digits = if theirs.offsets_used { 1.5 } else { 0.5 };
                let tol_mm = digits * 1e-4 * if inches { 25.4 } else { 1.0 } + 1e-9;
                let same = compare_moves(&import.moves, &theirs.moves, tol_mm).and_then(|()| {
                    compare(
                        &import.dispensing,
                        &dispensing_with_rapid(&theirs.moves, RAPID),
                        tol_mm,
                    )
                });
                match same {
                    Ok(()) => {
                        let d = &import.dispensing;
                        let moves: usize = d.strokes.iter().map(|s| s.moves.len()).sum();
                        counts.matched.push(format!(
                            "{name} ({} canonical moves; {} strokes of {moves} moves, {} dots)",
                            import.moves.len(),
                            d.strokes.len(),
                            d.dots.len()
                        ));
                    }
                    Err(e) => counts
                        .failures
                        .push(format!("{name}: a different path: {e}")),
                }
            }
        }
    }
    eprintln!("matched ({}):", counts.matched.len());
    for m in &counts.matched {
        eprintln!("  {m}");
    }
    let refused: usize = counts.refused.values().map(Vec::len).sum();
    eprintln!("refused ({refused}):");
    for (category, list) in &counts.refused {
        eprintln!("  {category}: {}", list.len());
        for l in list {
            eprintln!("    {l}");
        }
    }
    eprintln!("rs274 failed ({}):", counts.rs274_failed.len());
    for l in &counts.rs274_failed {
        eprintln!("  {l}");
    }
    eprintln!(
        "total {}: matched {}, refused {refused} ({} of them run by rs274 to the end), \
         rs274 failed {}, failures {}",
        files.len(),
        counts.matched.len(),
        counts.refused_rs274_ran,
        counts.rs274_failed.len(),
        counts.failures.len()
    );
    assert!(counts.failures.is_empty(), "{}", counts.failures.join("\n"));
    assert!(
        counts.matched.len() >= AT_LEAST_MATCHED,
        "only {} programs match rs274",
        counts.matched.len()
    );
    for must in MUST_MATCH {
        assert!(
            counts
                .matched
                .iter()
                .any(|m| m.split(' ').next() == Some(*must)),
            "{must} must match rs274"
        );
    }
}

/// Programs written for this test, one construct each (a dot array in a
/// `repeat`, a subroutine serpentine with a pitch argument, work offsets by
/// G10 L2/L20 and G92, `do`/`while`/`break`/`continue`/`elseif` with
/// functions), read by us and by rs274: every canonical move, stroke and
/// dot must agree.
#[test]
fn our_programs_with_each_construct_match_rs274() {
    if !rs274::available() {
        assert!(std::env::var_os("CI").is_none(), "rs274 is required in CI");
        return;
    }
    let options = ReadOptions {
        rapid_mm_per_min: RAPID,
        ..ReadOptions::from_commands(&["M3"], &["M5"], false, DwellWords::PSeconds, 1.0).unwrap()
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gcode");
    for (name, strokes, dots) in [
        ("dot-array-repeat.ngc", 0, 12),
        ("serpentine-sub.ngc", 1, 0),
        ("work-offsets.ngc", 4, 0),
        ("control-flow.ngc", 1, 2),
    ] {
        let file = dir.join(name);
        let text = std::fs::read(&file).unwrap();
        let ours = import_program(&text, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let theirs = rs274::run(&file, Rs274Dispenser::Spindle).unwrap().unwrap();
        assert!(theirs.error.is_none(), "{name}: rs274: {:?}", theirs.error);
        let tol = if theirs.offsets_used { 1.5e-4 } else { 0.5e-4 } + 1e-9;
        compare_moves(&ours.moves, &theirs.moves, tol).unwrap_or_else(|e| panic!("{name}: {e}"));
        compare(
            &ours.dispensing,
            &dispensing_with_rapid(&theirs.moves, RAPID),
            tol,
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let d = &ours.dispensing;
        assert_eq!((d.strokes.len(), d.dots.len()), (strokes, dots), "{name}");
    }
}
