//! The programs themselves: one reviewed snapshot per shipped profile, and
//! LinuxCNC's own interpreter (`rs274 -g`, Debian `linuxcnc-uspace`) as the
//! reference reader of every LinuxCNC program the export writes. Without
//! rs274 the reference tests skip locally but fail in CI (env `CI` set).

mod machine_common;
use machine_common::*;
use timplan::gcode::canon::{Canon, Move};
use timplan::gcode::import::dispensing;
use timplan::gcode::rs274::{self, Rs274Dispenser};
use timplan::machine::{ExportOptions, ExportOutcome, Profile, export};
use timplan::path::Path;

fn export_ok(p: &Profile, path: &Path, amount: f64, round_corners: bool) -> ExportOutcome {
    let opts = ExportOptions {
        round_corners,
        ..Default::default()
    };
    let out = export(&product("sample pad"), path, amount, p, &opts).unwrap();
    assert!(out.program.is_some(), "{}:\n{}", p.name, out.report);
    out
}

#[test]
fn every_shipped_profile_writes_the_sample_serpentine() {
    for name in SHIPPED.iter().filter(|n| **n != "fanuc-cell") {
        // A thick bead keeps the pumps that run at rate_max slow enough for
        // arcs of v²/a in the serpentine's 6 mm legs.
        let out = export_ok(&profile(name), &serpentine(), THICK_MM3, true);
        insta::assert_snapshot!(format!("serpentine_{name}"), out.program.unwrap());
    }
}

#[test]
fn the_fanuc_cell_writes_the_sample_serpentine() {
    let out = export_ok(&profile("fanuc-cell"), &serpentine(), THICK_MM3, true);
    insta::assert_snapshot!("serpentine_fanuc-cell", out.program.unwrap());
}

/// rs274 is there, or this is a local run that may skip.
fn rs274_or_skip() -> bool {
    if rs274::available() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "rs274 (Debian package linuxcnc-uspace) is required when CI is set"
    );
    eprintln!("rs274 not installed: LinuxCNC reference test skipped");
    false
}

fn point_close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

/// rs274's strokes must be ours: the same feed moves, to 1e-3 mm (it prints
/// four decimals), at the reported feed.
fn assert_same_strokes(rs: &[Move], intended: &[Canon], feed: f64, what: &str) {
    let ours: Vec<Move> = intended
        .iter()
        .map(|c| Move {
            canon: c.clone(),
            pos: Default::default(),
        })
        .collect();
    let (theirs, ours) = (dispensing(rs), dispensing(&ours));
    assert_eq!(theirs.strokes.len(), ours.strokes.len(), "{what}: strokes");
    assert!(theirs.rapids_with_dispenser_on.is_empty(), "{what}");
    for (s, (t, o)) in theirs.strokes.iter().zip(&ours.strokes).enumerate() {
        assert!(
            point_close(t.start, o.start, 1e-3),
            "{what}: stroke {s} starts at {:?}, not {:?}",
            t.start,
            o.start
        );
        assert_eq!(t.moves.len(), o.moves.len(), "{what}: stroke {s}");
        for (k, (tm, om)) in t.moves.iter().zip(&o.moves).enumerate() {
            let ok = match (&tm.canon, &om.canon) {
                (
                    Canon::Line {
                        to: a,
                        feed_mm_per_min: f,
                    },
                    Canon::Line { to: b, .. },
                ) => point_close(*a, *b, 1e-3) && (f - feed).abs() < 1e-4,
                (
                    Canon::Arc {
                        to: a,
                        center: ca,
                        clockwise: wa,
                        feed_mm_per_min: f,
                        ..
                    },
                    Canon::Arc {
                        to: b,
                        center: cb,
                        clockwise: wb,
                        ..
                    },
                ) => {
                    point_close(*a, *b, 1e-3)
                        && point_close([ca[0], ca[1], 0.0], [cb[0], cb[1], 0.0], 1e-3)
                        && wa == wb
                        && (f - feed).abs() < 1e-4
                }
                _ => false,
            };
            assert!(
                ok,
                "{what}: stroke {s} move {k}: rs274 {:?}, intended {:?}",
                tm.canon, om.canon
            );
        }
    }
}

fn run_rs274(out: &ExportOutcome, dispenser: Rs274Dispenser, what: &str) -> Vec<Move> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("program.ngc");
    std::fs::write(&file, out.program.as_deref().unwrap()).unwrap();
    let read = rs274::run(&file, dispenser)
        .expect("rs274 is available")
        .unwrap();
    assert!(
        read.error.is_none(),
        "{what}: rs274 refused the program: {:?}\n{}",
        read.error,
        out.program.as_deref().unwrap()
    );
    read.moves
}

fn two_strokes() -> Path {
    // Gentle bends only (interior angles ≥ 160°), so nothing is rounded.
    Path::from_strokes(vec![
        vec![[8.0, 8.0], [20.0, 9.0], [32.0, 8.0]],
        vec![[32.0, 20.0], [20.0, 21.5], [8.0, 20.0]],
    ])
}

#[test]
fn linuxcnc_reads_every_exported_program_as_the_intended_strokes() {
    if !rs274_or_skip() {
        return;
    }
    let rotated = profile_with("linuxcnc-gantry", "rotation = 0.0", "rotation = 30.0");
    let cases = [
        (
            "gantry serpentine, rounded",
            profile("linuxcnc-gantry"),
            serpentine(),
            AMOUNT_MM3,
            true,
        ),
        (
            "gantry two strokes",
            profile("linuxcnc-gantry"),
            two_strokes(),
            150.0,
            false,
        ),
        ("gantry rotated 30°", rotated, two_strokes(), 150.0, false),
        (
            "spindle valve serpentine, rounded",
            profile("linuxcnc-spindle-valve"),
            serpentine(),
            AMOUNT_MM3,
            true,
        ),
    ];
    for (what, p, path, amount, round) in cases {
        let out = export_ok(&p, &path, amount, round);
        let dispenser = if p
            .dispenser
            .on
            .as_deref()
            .is_some_and(|on| on.starts_with("M3"))
        {
            Rs274Dispenser::Spindle
        } else {
            Rs274Dispenser::Output(0)
        };
        let rs = run_rs274(&out, dispenser, what);
        let intended: Vec<Canon> = out.moves.iter().map(|m| m.canon.clone()).collect();
        assert_same_strokes(&rs, &intended, out.report.feed.feed_mm_per_min, what);
    }
}

#[test]
fn linuxcnc_strokes_are_the_input_points_placed_by_the_fixture() {
    if !rs274_or_skip() {
        return;
    }
    // Independent of the emitter: place the input points with the fixture's
    // rotation (30° about the product origin) and origin (100, 100).
    let p = profile_with("linuxcnc-gantry", "rotation = 0.0", "rotation = 30.0");
    let out = export_ok(&p, &two_strokes(), 150.0, false);
    let rs = run_rs274(&out, Rs274Dispenser::Output(0), "rotated");
    let (s, c) = 30f64.to_radians().sin_cos();
    let place = |q: [f64; 2]| {
        [
            100.0 + c * q[0] - s * q[1],
            100.0 + s * q[0] + c * q[1],
            40.8,
        ]
    };
    let laid = dispensing(&rs);
    assert_eq!(laid.strokes.len(), 2);
    for (stroke, input) in laid.strokes.iter().zip(&two_strokes().strokes) {
        assert!(
            point_close(stroke.start, place(input[0]), 1e-3),
            "{:?}",
            stroke.start
        );
        for (m, q) in stroke.moves.iter().zip(&input[1..]) {
            match m.canon {
                Canon::Line { to, .. } => {
                    assert!(point_close(to, place(*q), 1e-3), "{to:?} vs {q:?}")
                }
                ref other => panic!("{other:?}"),
            }
        }
    }
    // The pre-flow dwell runs with the output already on (M64), the
    // post-flow before it goes off (M63 acts with the lift).
    assert_eq!(laid.dots.len(), 4, "{:?}", laid.dots);
    assert!(
        (laid.dots[0].seconds - 0.15).abs() < 1e-9 && (laid.dots[1].seconds - 0.1).abs() < 1e-9
    );
}
