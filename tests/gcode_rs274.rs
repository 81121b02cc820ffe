//! The reader of LinuxCNC's `rs274 -g` output, and our interpreter against
//! rs274 on the LinuxCNC dialect's own dispenser codes (M62–M65).

use timplan::gcode::canon::{Canon, Plane, Timing};
use timplan::gcode::import::{dispensing, import_program};
use timplan::gcode::options::{DwellWords, ReadOptions, Units};
use timplan::gcode::rs274::{self, Rs274Dispenser, read_output};

/// Lines as rs274 prints them (copied from a run of rs274 on a test program).
const OUTPUT: &str = "executing
    1 N..... USE_LENGTH_UNITS(CANON_UNITS_MM)
    2 N..... SET_G5X_OFFSET(1, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000)
    7 N..... SET_FEED_RATE(600.0000)
    9 N..... STRAIGHT_TRAVERSE(3.0000, 0.5000, 0.0000, 0.0000, 0.0000, 0.0000)
   11 N..... START_SPINDLE_CLOCKWISE(0)
   12 N..... ARC_FEED(5.0000, 0.5000, 4.0000, 0.5000, -1, 0.0000, 0.0000, 0.0000, 0.0000)
   13 N..... ARC_FEED(5.0000, 0.5000, 7.0000, 0.5000, 2, 0.0000, 0.0000, 0.0000, 0.0000)
   14 N..... COMMENT(\"a, comment (with) parentheses\")
   20 N..... DWELL(1.5000)
   21 N..... SET_AUX_OUTPUT_BIT(0)
   23 N..... SET_MOTION_OUTPUT_BIT(1)
   27 N..... USE_LENGTH_UNITS(CANON_UNITS_INCHES)
   28 N..... STRAIGHT_FEED(1.0000, 0.0394, 0.0394, 0.0000, 0.0000, 0.0000)
   29 N..... SELECT_PLANE(CANON_PLANE_XZ)
   30 N..... ARC_FEED(3.5000, 2.0000, 3.2500, 1.5000, -1, 7.0000, 0.0000, 0.0000, 0.0000)
   31 N..... STOP_SPINDLE_TURNING(0)
   32 N..... PROGRAM_END()
";

#[test]
fn rs274_output_becomes_canonical_moves_in_mm() {
    let out = read_output(OUTPUT, Rs274Dispenser::Spindle).unwrap();
    let moves: Vec<Canon> = out.moves.iter().map(|m| m.canon.clone()).collect();
    assert_eq!(out.units, vec![Units::Mm, Units::Inch]);
    assert_eq!(
        moves[0],
        Canon::Rapid {
            to: [3.0, 0.5, 0.0]
        }
    );
    assert_eq!(
        moves[1],
        Canon::Dispenser {
            on: true,
            timing: Timing::Immediate
        }
    );
    // rotation -1: clockwise, no extra turn; 2: counter-clockwise, one extra.
    assert_eq!(
        moves[2],
        Canon::Arc {
            to: [5.0, 0.5, 0.0],
            center: [4.0, 0.5],
            clockwise: true,
            turns: 0,
            feed_mm_per_min: 600.0
        }
    );
    assert_eq!(
        moves[3],
        Canon::Arc {
            to: [5.0, 0.5, 0.0],
            center: [7.0, 0.5],
            clockwise: false,
            turns: 1,
            feed_mm_per_min: 600.0
        }
    );
    assert_eq!(moves[4], Canon::Dwell { seconds: 1.5 });
    // Inches after USE_LENGTH_UNITS; the feed set in mm/min stays that speed.
    match &moves[5] {
        Canon::Line {
            to,
            feed_mm_per_min,
        } => {
            assert!((to[0] - 25.4).abs() < 1e-9 && (to[1] - 0.0394 * 25.4).abs() < 1e-9);
            assert_eq!(*feed_mm_per_min, 600.0);
        }
        other => panic!("{other:?}"),
    }
    // XZ: first axis Z, second X, then Y.
    match &moves[6] {
        Canon::ArcOffPlane {
            plane: Plane::Xz,
            to,
            center,
            clockwise: true,
            ..
        } => {
            let inch = |v: f64| v * 25.4;
            assert!(
                (to[0] - inch(2.0)).abs() < 1e-9
                    && (to[1] - inch(7.0)).abs() < 1e-9
                    && (to[2] - inch(3.5)).abs() < 1e-9
            );
            assert!((center[0] - inch(1.5)).abs() < 1e-9 && (center[2] - inch(3.25)).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        moves[7],
        Canon::Dispenser {
            on: false,
            timing: Timing::Immediate
        }
    );
    assert_eq!(moves[8], Canon::Stop);
    // With output 1 as the dispenser, the motion bit switches it at the next motion.
    let out = read_output(OUTPUT, Rs274Dispenser::Output(1)).unwrap();
    let switches: Vec<&Canon> = out
        .moves
        .iter()
        .map(|m| &m.canon)
        .filter(|c| matches!(c, Canon::Dispenser { .. }))
        .collect();
    assert_eq!(
        switches,
        vec![&Canon::Dispenser {
            on: true,
            timing: Timing::NextMotion
        }]
    );
}

#[test]
fn offsets_make_machine_coordinates_and_what_canon_cannot_hold_is_refused() {
    // rs274 prints program coordinates: the G5x and G92 offsets are added.
    let out = read_output(
        "  1 N..... SET_G5X_OFFSET(2, 10.0000, 5.0000, 0.0000, 0.0000, 0.0000, 0.0000)\n\
         2 N..... SET_G92_OFFSET(1.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000)\n\
         3 N..... STRAIGHT_TRAVERSE(1.0000, 2.0000, 3.0000, 0.0000, 0.0000, 0.0000)",
        Rs274Dispenser::Spindle,
    )
    .unwrap();
    assert_eq!(
        out.moves[0].canon,
        Canon::Rapid {
            to: [12.0, 7.0, 3.0]
        }
    );
    assert!(out.offsets_used);
    assert!(
        read_output(
            "  2 N..... SET_XY_ROTATION(30.0000)",
            Rs274Dispenser::Spindle
        )
        .is_err()
    );
    assert!(
        read_output(
            "  2 N..... STRAIGHT_PROBE(1.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0)",
            Rs274Dispenser::Spindle
        )
        .is_err()
    );
    let out = read_output(
        "Radius to end of arc differs\ng2 x5 y0 i1\n",
        Rs274Dispenser::Spindle,
    )
    .unwrap();
    assert!(out.error.is_some());
}

/// A LinuxCNC dispensing program with every timing case of M62–M65.
const DISPENSE: &str = "G21 G90 G94 G17 G64 P0.01
G0 Z5
G0 X10 Y10
G1 Z0.2 F300
M64 P0
G4 P0.4
G1 X30 F1200
G2 X40 Y20 I0 J10
G3 X40 Y20 I-5 J0 P2
G1 X40.5 Y20 Z0.3
G1 Z0.2
M63 P0
G4 P0.2
G1 Y30
M62 P0
G4 P0.1
G1 X10
M65 P0
G0 Z5
M2
";

#[test]
fn our_reading_of_m62_to_m65_matches_rs274() {
    if !rs274::available() {
        assert!(std::env::var_os("CI").is_none(), "rs274 is required in CI");
        eprintln!("skipped: rs274 is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("dispense.ngc");
    std::fs::write(&file, DISPENSE).unwrap();
    let options =
        ReadOptions::from_commands(&["M62 P0"], &["M63 P0"], true, DwellWords::PSeconds, 1.0)
            .unwrap();
    let ours = import_program(DISPENSE.as_bytes(), &options).unwrap();
    let theirs = rs274::run(&file, Rs274Dispenser::Output(0))
        .unwrap()
        .unwrap();
    assert_eq!(theirs.error, None);
    let theirs = dispensing(&theirs.moves);
    // Two strokes: up to the Z blip is one stroke (Z moves do not break it).
    assert_eq!(
        ours.dispensing.strokes.len(),
        2,
        "{:?}",
        ours.dispensing.strokes
    );
    assert_eq!(ours.dispensing.strokes.len(), theirs.strokes.len());
    for (a, b) in ours.dispensing.strokes.iter().zip(&theirs.strokes) {
        assert_eq!(a.moves.len(), b.moves.len());
        assert!(
            a.start
                .iter()
                .zip(&b.start)
                .all(|(x, y)| (x - y).abs() < 1e-4)
        );
    }
    // Dots: the M64 pre-flow dwell, the Z-only move, the dwell after M63;
    // not the dwell after M62 (the valve opens at the next motion).
    let seconds: Vec<f64> = ours.dispensing.dots.iter().map(|d| d.seconds).collect();
    assert_eq!(seconds.len(), 3, "{seconds:?}");
    assert!((seconds[0] - 0.4).abs() < 1e-12 && (seconds[2] - 0.2).abs() < 1e-12);
    assert_eq!(ours.dispensing.dots.len(), theirs.dots.len());
    for (a, b) in ours.dispensing.dots.iter().zip(&theirs.dots) {
        assert!((a.seconds - b.seconds).abs() < 1e-4, "{a:?} {b:?}");
    }
}
