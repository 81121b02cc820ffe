//! Import: canonical moves into strokes, per-segment amounts and dots, under
//! the timing rule of the dispenser codes (`docs/programs.md`, Import and
//! the M62 timing fact in Machine profiles).

use timplan::gcode::import::import_program;
use timplan::gcode::options::{DwellWords, ReadOptions};
use timplan::path::Dot;

/// LinuxCNC, dispenser on output 0, pump at 2 mm³/s.
fn options() -> ReadOptions {
    ReadOptions::from_commands(&["M64 P0"], &["M65 P0"], false, DwellWords::PSeconds, 2.0).unwrap()
}

fn import(text: &str) -> timplan::gcode::import::Import {
    import_program(text.as_bytes(), &options()).unwrap_or_else(|e| panic!("{text}\n{e}"))
}

#[test]
fn a_stroke_is_the_run_of_feed_moves_with_the_dispenser_on_at_rate_over_feed() {
    // F600 = 10 mm/s; 2 mm³/s / 10 mm/s = 0.2 mm³/mm.
    let i = import("G0 X0 Y0\nG1 X5 F600\nM64 P0\nG1 X10\nY5\nM65 P0\nG1 X20");
    assert_eq!(
        i.path.strokes,
        vec![vec![[5.0, 0.0], [10.0, 0.0], [10.0, 5.0]]]
    );
    assert_eq!(i.path.lambda_mm3_per_mm, Some(vec![vec![0.2, 0.2]]));
    assert_eq!(i.path.amount_mm3, None);
    assert!(i.path.dots.is_empty());
    assert!((i.volume_mm3() - 2.0).abs() < 1e-12);
}

#[test]
fn a_rapid_with_the_dispenser_on_lays_material_at_the_rapid_speed_and_is_a_warning() {
    // spec: Import, "a dispensing G0 lays material like a G1 at the rapid
    // feed (and is reported as a warning)"; the stroke is not split.
    let i = import("G0 X0 Y0\nM64 P0\nG1 X1 F600\nG0 X2\nG1 X3\nM65 P0");
    assert_eq!(
        i.path.strokes,
        vec![vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]]
    );
    let rapid_mm_per_s = timplan::gcode::options::DEFAULT_RAPID_MM_PER_MIN / 60.0;
    let lambda = i.path.lambda_mm3_per_mm.as_ref().unwrap();
    assert!(
        (lambda[0][1] - 2.0 / rapid_mm_per_s).abs() < 1e-12,
        "{lambda:?}"
    );
    assert!((lambda[0][0] - 0.2).abs() < 1e-12);
    assert_eq!(i.dispensing.rapids_with_dispenser_on.len(), 1);
    assert_eq!(i.dispensing.rapids_with_dispenser_on[0].line, 4);
    assert_eq!(i.summary.warnings.len(), 1);
    assert!(
        i.summary.warnings[0].starts_with("line 4:"),
        "{:?}",
        i.summary.warnings
    );
}

#[test]
fn a_synchronised_switch_takes_effect_at_the_next_motion_not_during_a_dwell() {
    // M62 then G4: the dwell runs with the valve still closed; the move after opens it.
    let i = import("G0 X0 Y0\nM62 P0\nG4 P1\nG1 X4 F600\nM63 P0\nG4 P0.5\nG1 X5\n");
    assert!(i.path.dots.iter().any(|d| d.at == [4.0, 0.0]));
    assert_eq!(i.path.dots.len(), 1, "{:?}", i.path.dots);
    // M63 then G4: the dwell still runs with the valve open: a dot of 2 × 0.5.
    assert_eq!(
        i.path.dots[0],
        Dot {
            at: [4.0, 0.0],
            volume_mm3: 1.0
        }
    );
    assert_eq!(i.path.strokes, vec![vec![[0.0, 0.0], [4.0, 0.0]]]);
}

#[test]
fn an_immediate_switch_and_a_dwell_lay_a_dot_of_rate_times_time() {
    let i = import("G0 X3 Y4\nM64 P0\nG4 P1.5\nM65 P0\nG4 P9");
    assert_eq!(
        i.path.dots,
        vec![Dot {
            at: [3.0, 4.0],
            volume_mm3: 3.0
        }]
    );
    assert!(i.path.strokes.is_empty());
}

#[test]
fn a_move_along_z_alone_lays_a_dot_and_a_ramp_lays_more_per_xy_millimetre() {
    // Z down 1 mm at 10 mm/s with 2 mm³/s: 0.2 mm³ where the head stands.
    let i = import("G0 X0 Y0 Z1\nM64 P0\nG1 Z0 F600\nG1 X3 Z4\nM65 P0");
    assert_eq!(
        i.path.dots,
        vec![Dot {
            at: [0.0, 0.0],
            volume_mm3: 0.2
        }]
    );
    // The ramp is 5 mm long (3 in XY, 4 in Z): 0.5 s, 1 mm³ over 3 XY mm,
    // more than the 0.2 mm³/mm of a flat move at that feed.
    let lambda = i.path.lambda_mm3_per_mm.as_ref().unwrap();
    assert!((lambda[0][0] - 1.0 / 3.0).abs() < 1e-12, "{lambda:?}");
}

#[test]
fn arcs_are_cut_into_chords_within_the_tolerance_and_keep_their_volume() {
    // A full circle of radius 5 at 10 mm/s: length 10π mm, π s, 2π mm³.
    let i = import("G0 X0 Y0\nM64 P0\nG2 I5 F600\nM65 P0");
    let stroke = &i.path.strokes[0];
    assert_eq!(stroke.first(), Some(&[0.0, 0.0]));
    assert_eq!(stroke.last(), Some(&[0.0, 0.0]));
    for w in stroke.windows(2) {
        let mid = [(w[0][0] + w[1][0]) / 2.0, (w[0][1] + w[1][1]) / 2.0];
        let sagitta = 5.0 - ((mid[0] - 5.0).hypot(mid[1]));
        assert!((0.0..=0.01).contains(&sagitta), "{sagitta}");
        for p in w {
            assert!(((p[0] - 5.0).hypot(p[1]) - 5.0).abs() < 1e-9);
        }
    }
    // Clockwise from (0,0) around (5,0): the first chord heads up (+Y).
    assert!(stroke[1][1] > 0.0);
    assert!((i.volume_mm3() - 2.0 * std::f64::consts::PI).abs() < 1e-9);
    // A coarser tolerance gives fewer chords.
    let coarse = ReadOptions {
        chord_tolerance_mm: 0.1,
        ..options()
    };
    let c = import_program(b"G0 X0 Y0\nM64 P0\nG2 I5 F600\nM65 P0", &coarse).unwrap();
    assert!(c.path.strokes[0].len() < stroke.len());
}

#[test]
fn zero_length_moves_neither_lay_nor_break_a_stroke() {
    let i = import("G0 X0 Y0\nM64 P0\nG1 X1 F600\nG1 X1\nG0 X1\nG1 X2\nM65 P0");
    assert_eq!(
        i.path.strokes,
        vec![vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]]
    );
}

#[test]
fn the_summary_lists_ignored_words_modes_and_units() {
    let i = import("G21 G64 P0.02\nS100 M3\nG0 X0 Y0\nM5");
    assert_eq!(i.summary.ignored.get("S"), Some(&1));
    assert_eq!(i.summary.ignored.get("M3"), Some(&1));
    assert_eq!(i.summary.path_modes, vec!["G64 P0.02".to_string()]);
    assert_eq!(i.summary.units, vec![timplan::gcode::options::Units::Mm]);
}
