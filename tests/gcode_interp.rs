//! The modal interpreter: what each supported word does to the canonical
//! moves, the order of execution within a block, and what it refuses
//! (`docs/programs.md`, Import).

use timplan::gcode::canon::{Canon, Plane, SourcePos, Timing};
use timplan::gcode::error::GcodeError;
use timplan::gcode::interp::{Program, interpret};
use timplan::gcode::options::{DwellWords, ReadOptions, Units};

/// LinuxCNC with the dispenser on output 0 (M62–M65 P0).
fn linuxcnc() -> ReadOptions {
    ReadOptions::from_commands(&["M64 P0"], &["M63 P0"], false, DwellWords::PSeconds, 1.0).unwrap()
}

fn read(text: &str) -> Program {
    interpret(text.as_bytes(), &linuxcnc()).unwrap_or_else(|e| panic!("{text}\n{e}"))
}

fn canon(text: &str) -> Vec<Canon> {
    read(text).moves.into_iter().map(|m| m.canon).collect()
}

fn refuse(text: &str) -> GcodeError {
    match interpret(text.as_bytes(), &linuxcnc()) {
        Err(e) => e,
        Ok(p) => panic!("{text}: expected an error, got {:?}", p.moves),
    }
}

fn assert_close(a: &[f64], b: &[f64]) {
    assert!(
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9) && a.len() == b.len(),
        "{a:?} != {b:?}"
    );
}

fn arc_of(c: &Canon) -> ([f64; 3], [f64; 2], bool, u32) {
    match c {
        Canon::Arc {
            to,
            center,
            clockwise,
            turns,
            ..
        } => (*to, *center, *clockwise, *turns),
        other => panic!("expected an arc, got {other:?}"),
    }
}

#[test]
fn positions_are_millimetres_and_the_programs_units_are_kept() {
    let p = read("G20 G90\nG0 X1 Y2\nG1 X2 F10\nG21\nG1 X60");
    let moves: Vec<Canon> = p.moves.iter().map(|m| m.canon.clone()).collect();
    assert_eq!(
        moves[0],
        Canon::Rapid {
            to: [25.4, 50.8, 0.0]
        }
    );
    match &moves[1] {
        Canon::Line {
            to,
            feed_mm_per_min,
        } => {
            assert_close(to, &[50.8, 50.8, 0.0]);
            assert!((feed_mm_per_min - 254.0).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    match &moves[2] {
        Canon::Line { to, .. } => assert_close(to, &[60.0, 50.8, 0.0]),
        other => panic!("{other:?}"),
    }
    assert_eq!(p.summary.units, vec![Units::Inch, Units::Mm]);
    assert_eq!(p.moves[1].pos, SourcePos { line: 3, column: 1 });
}

#[test]
fn incremental_distance_adds_to_the_position() {
    let moves = canon("G0 X1 Y1\nG91 G1 X2 Y-1 F100\nX1");
    assert_eq!(
        &moves[1..],
        &[
            Canon::Line {
                to: [3.0, 0.0, 0.0],
                feed_mm_per_min: 100.0
            },
            Canon::Line {
                to: [4.0, 0.0, 0.0],
                feed_mm_per_min: 100.0
            }
        ]
    );
}

#[test]
fn arc_centres_from_incremental_and_absolute_i_j() {
    let moves = canon("G0 X0 Y0\nG2 X10 Y0 I5 J0 F60\nG90.1 G3 X0 Y0 I5 J0\nG91.1 G3 X10 I5");
    assert_eq!(arc_of(&moves[1]), ([10.0, 0.0, 0.0], [5.0, 0.0], true, 0));
    assert_eq!(arc_of(&moves[2]), ([0.0, 0.0, 0.0], [5.0, 0.0], false, 0));
    assert_eq!(arc_of(&moves[3]), ([10.0, 0.0, 0.0], [5.0, 0.0], false, 0));
}

#[test]
fn r_arcs_take_the_short_way_when_positive_and_the_long_way_when_negative() {
    // From (0,0) to (2,0) with radius √2 the centre is (1, -1) or (1, 1).
    let r = 2f64.sqrt();
    let cases = [
        ("G2", r, [1.0, -1.0]),
        ("G2", -r, [1.0, 1.0]),
        ("G3", r, [1.0, 1.0]),
        ("G3", -r, [1.0, -1.0]),
    ];
    for (g, radius, centre) in cases {
        let moves = canon(&format!("G0 X0 Y0\n{g} X2 Y0 R{radius:.12} F60"));
        let (_, c, _, _) = arc_of(&moves[1]);
        assert!(
            (c[0] - centre[0]).abs() < 1e-9 && (c[1] - centre[1]).abs() < 1e-9,
            "{g} R{radius}: {c:?}"
        );
    }
}

#[test]
fn full_circles_turns_and_helices() {
    let moves = canon("G0 X0 Y0 Z0\nG2 I5 F60\nG3 X0 Y0 I5 P3\nG2 X10 Y0 Z-1 I5");
    assert_eq!(arc_of(&moves[1]), ([0.0, 0.0, 0.0], [5.0, 0.0], true, 0));
    assert_eq!(arc_of(&moves[2]), ([0.0, 0.0, 0.0], [5.0, 0.0], false, 2));
    assert_eq!(arc_of(&moves[3]), ([10.0, 0.0, -1.0], [5.0, 0.0], true, 0));
}

#[test]
fn an_arc_whose_end_is_off_its_circle_is_refused_beyond_grbls_tolerance() {
    // Radius 5 at the start; at the end 5.001 (within 0.005 mm) or 5.099.
    assert_eq!(canon("G0 X0 Y0\nG2 X10 Y0.1 I5 F60").len(), 2);
    let e = refuse("G0 X0 Y0\nG2 X10 Y1 I5 F60");
    assert_eq!(e.pos, SourcePos { line: 2, column: 1 });
    assert!(e.to_string().contains("not on its circle"), "{e}");
    assert!(
        refuse("G0 X0 Y0\nG2 X10 Y0 R4 F60")
            .to_string()
            .contains("too small")
    );
    assert!(
        refuse("G0 X0 Y0\nG2 X0 Y0 R4 F60")
            .to_string()
            .contains("full circle needs I and J")
    );
    assert!(
        refuse("G0 X0 Y0\nG2 X10 F60")
            .to_string()
            .contains("needs its centre")
    );
    assert!(
        refuse("G0 X0 Y0\nG90.1 G2 X10 I5 F60")
            .to_string()
            .contains("both I and J")
    );
    assert!(
        refuse("G0 X0 Y0\nG2 X10 I5 K1 F60")
            .to_string()
            .contains("K has no meaning")
    );
    assert!(
        refuse("G0 X0 Y0\nG2 X10 I5 R5 F60")
            .to_string()
            .contains("either R or")
    );
    assert!(
        refuse("G0 X0 Y0\nG2 X0 I5 P0 F60")
            .to_string()
            .contains("turns")
    );
}

#[test]
fn arcs_outside_xy_move_the_head_only_while_the_dispenser_is_off() {
    let moves = canon("G0 X1 Y2 Z3\nG18 G2 X2 Z3.5 I0.5 K0.25 F60\nG17 G1 X0");
    assert_eq!(
        moves[1],
        Canon::ArcOffPlane {
            plane: Plane::Xz,
            to: [2.0, 2.0, 3.5],
            center: [1.5, 2.0, 3.25],
            clockwise: true,
            turns: 0,
            feed_mm_per_min: 60.0
        }
    );
    let e = refuse("G0 X1 Y2 Z3\nM64 P0\nG18 G2 X2 Z3.5 I0.5 K0.25 F60");
    assert_eq!(e.pos, SourcePos { line: 3, column: 5 });
    assert_eq!(
        e.construct().map(|c| c.category()),
        Some("arc outside the XY plane")
    );
}

#[test]
fn the_dispenser_codes_switch_with_their_own_timing() {
    let on_off = |text: &str| -> Vec<(bool, Timing)> {
        canon(text)
            .into_iter()
            .filter_map(|c| match c {
                Canon::Dispenser { on, timing } => Some((on, timing)),
                _ => None,
            })
            .collect()
    };
    assert_eq!(
        on_off("M62 P0\nM63 P0\nM64 P0\nM65 P0"),
        vec![
            (true, Timing::NextMotion),
            (false, Timing::NextMotion),
            (true, Timing::Immediate),
            (false, Timing::Immediate)
        ]
    );
    // Another output is not the dispenser: accepted, reported, no switch.
    let p = read("M64 P1\nM65 P1");
    assert!(p.moves.is_empty());
    assert_eq!(p.summary.ignored.get("M64 P1"), Some(&1));
    // grbl-style profile codes with the profile's timing.
    let grbl =
        ReadOptions::from_commands(&["M8"], &["M9"], true, DwellWords::PSeconds, 1.0).unwrap();
    let moves = interpret(b"M8\nM9", &grbl).unwrap().moves;
    assert_eq!(
        moves[0].canon,
        Canon::Dispenser {
            on: true,
            timing: Timing::NextMotion
        }
    );
}

#[test]
fn a_block_runs_in_rs274ngc_order_feed_outputs_dwell_units_motion_stop() {
    // Written backwards on purpose. The feed is set in mm/min before G20
    // and stays that speed; X1 is read after G20, in inches.
    let moves = canon("G0 X0 Y0\nF10\nM2 X1 G20 G1 M64 P0");
    assert_eq!(
        moves[1..],
        [
            Canon::Dispenser {
                on: true,
                timing: Timing::Immediate
            },
            Canon::Line {
                to: [25.4, 0.0, 0.0],
                feed_mm_per_min: 10.0
            },
            Canon::Stop
        ]
    );
    // One P per block: with grbl's M8/M9 a dwell and a switch can share one.
    let grbl =
        ReadOptions::from_commands(&["M8"], &["M9"], false, DwellWords::PSeconds, 1.0).unwrap();
    let moves = interpret(b"G4 P0.5 M9", &grbl).unwrap().moves;
    let moves: Vec<Canon> = moves.into_iter().map(|m| m.canon).collect();
    assert_eq!(
        moves[..],
        [
            Canon::Dispenser {
                on: false,
                timing: Timing::Immediate
            },
            Canon::Dwell { seconds: 0.5 }
        ]
    );
}

#[test]
fn dwell_time_words_follow_the_dialect() {
    let dwell = |words: DwellWords, text: &str| -> f64 {
        let options = ReadOptions {
            dwell: words,
            ..ReadOptions::new(1.0)
        };
        match interpret(text.as_bytes(), &options).unwrap().moves[0].canon {
            Canon::Dwell { seconds } => seconds,
            ref other => panic!("{other:?}"),
        }
    };
    assert_eq!(dwell(DwellWords::PSeconds, "G4 P1.5"), 1.5);
    assert_eq!(dwell(DwellWords::PMillisecondsSSeconds, "G4 P1500"), 1.5);
    assert_eq!(dwell(DwellWords::PMillisecondsSSeconds, "G4 S2"), 2.0);
    assert_eq!(dwell(DwellWords::XSecondsPMilliseconds, "G04 X2.5"), 2.5);
    assert_eq!(dwell(DwellWords::XSecondsPMilliseconds, "G04 P250"), 0.25);
    assert!(refuse("G4").to_string().contains("P<seconds>"));
    assert!(refuse("G4 P-1").to_string().contains("negative"));
}

#[test]
fn words_without_effect_on_the_material_are_ignored_and_counted() {
    let p = read("G17 G40 G49 G54 G80 G61.1 G94\nT1 M6\nS1000 M3\nM8\nM9\nM5\nG43 H1\nS200");
    let ignored: Vec<(&str, usize)> = p
        .summary
        .ignored
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .collect();
    assert_eq!(
        ignored,
        vec![
            ("G40", 1),
            ("G43", 1),
            ("G49", 1),
            ("G61.1", 1),
            ("G80", 1),
            ("H", 1),
            ("M3", 1),
            ("M5", 1),
            ("M6", 1),
            ("M8", 1),
            ("M9", 1),
            ("S", 2),
            ("T", 1)
        ]
    );
    assert!(p.moves.is_empty());
    let p = read("G64 P0.01\nG61\nG64 P0.01");
    assert_eq!(
        p.summary.path_modes,
        vec!["G64 P0.01".to_string(), "G61".to_string()]
    );
}

#[test]
fn modal_rules_one_code_per_group_and_every_word_used() {
    let cases = [
        ("G0 G1 X1", 4, "one modal group"),
        ("G90 G91", 5, "one modal group"),
        ("G20 G21", 5, "one modal group"),
        ("M3 M5", 4, "one modal group"),
        ("G0 X1 X2", 7, "second X"),
        ("X1", 1, "needs a motion mode"),
        ("G80 X1", 5, "needs a motion mode"),
        ("G0 I1", 4, "needs an arc"),
        ("P1", 1, "nothing to use it"),
        ("G1 X1", 1, "no feed rate"),
        ("G1.25", 1, "not a G code"),
        ("F-1", 1, "negative"),
    ];
    for (text, column, what) in cases {
        let e = refuse(text);
        assert_eq!(e.pos, SourcePos { line: 1, column }, "{text}: {e}");
        assert!(e.to_string().contains(what), "{text}: {e}");
    }
    // A motion word without axis words moves nothing.
    assert!(canon("G0 X0 Y0\nG1 F100\nG2\nG0").len() == 1);
}

#[test]
fn refused_constructs_name_line_column_and_construct() {
    let cases = [
        ("G41 D1", 1, "cutter compensation"),
        ("G42.1 D1", 1, "cutter compensation"),
        ("G93", 1, "inverse-time feed"),
        ("G95", 1, "feed per revolution"),
        ("G5 X1 I1 J1 P1 Q1", 1, "spline"),
        ("G16", 1, "polar coordinates"),
        ("G10 L1 P1 Z0", 1, "coordinate-system change"),
        ("G10 L2 P1 R30", 11, "coordinate-system change"),
        ("G52 X1", 1, "coordinate-system change"),
        ("G81 X1 Z-1 R1", 1, "canned cycle"),
        ("G12", 1, "unsupported G code"),
        ("M123", 1, "unsupported M code"),
        ("G0 A1", 4, "axis other than X, Y, Z"),
        ("G1 X1 E0.5 F1", 7, "axis other than X, Y, Z"),
        ("D1", 1, "unknown letter"),
        ("G20 F10", 5, "F with a change of units"),
        (
            "M64 P0 G1 X1 F100",
            8,
            "dispensing from an unknown position",
        ),
    ];
    for (text, column, category) in cases {
        let e = refuse(&format!("G21 G90\n{text}"));
        assert_eq!(e.pos, SourcePos { line: 2, column }, "{text}: {e}");
        let construct = e.construct().unwrap_or_else(|| panic!("{text}: {e}"));
        assert_eq!(construct.category(), category, "{text}");
        assert!(
            e.to_string()
                .starts_with(&format!("line 2, column {column}: "))
        );
    }
}

#[test]
fn a_pause_with_the_dispenser_on_is_refused_its_amount_is_unknown() {
    assert!(read("M0\nM1").moves.iter().all(|m| m.canon == Canon::Stop));
    let e = refuse("M64 P0\nM0");
    assert_eq!(e.pos, SourcePos { line: 2, column: 1 });
    assert!(e.to_string().contains("pause"), "{e}");
}

#[test]
fn the_program_ends_at_m2_m30_or_the_closing_percent() {
    let p = read("G0 X1\nM30\nthis is not G-code");
    assert_eq!(p.moves.len(), 2);
    assert_eq!(
        p.summary.program_end,
        Some(SourcePos { line: 2, column: 1 })
    );
    let p = read("%\nG0 X1\n%\nnot read either");
    assert_eq!(p.moves.len(), 1);
    assert_eq!(
        p.summary.program_end,
        Some(SourcePos { line: 3, column: 1 })
    );
    assert_eq!(read("G0 X1").summary.program_end, None);
}

#[test]
fn block_delete_lines_run_unless_the_switch_is_on() {
    let text = b"G0 X1\n/G0 X2\n";
    let off = interpret(text, &linuxcnc()).unwrap();
    assert_eq!(off.moves.len(), 2);
    assert_eq!(off.summary.block_delete_lines, 1);
    let on = ReadOptions {
        block_delete: true,
        ..linuxcnc()
    };
    assert_eq!(interpret(text, &on).unwrap().moves.len(), 1);
}

#[test]
fn options_come_from_a_profiles_command_strings() {
    let o = ReadOptions::from_commands(
        &["M106 S255"],
        &["M107"],
        true,
        DwellWords::PMillisecondsSSeconds,
        2.0,
    )
    .unwrap();
    assert_eq!(o.dispenser_on[0].m, 106);
    assert_eq!(o.dispenser_on[0].s, Some(255.0));
    assert_eq!(o.dispenser_on[0].timing, Timing::NextMotion);
    // Its S belongs to the command: not reported as ignored.
    let p = interpret(b"M106 S255\nM107", &o).unwrap();
    assert!(p.summary.ignored.is_empty(), "{:?}", p.summary.ignored);
    let o = ReadOptions::from_commands(&["M64 P2"], &["M63 P2"], false, DwellWords::PSeconds, 1.0)
        .unwrap();
    assert_eq!(o.linuxcnc_output, Some(2));
    for (on, off) in [
        (&["G1"][..], &["M9"][..]),
        (&["M64"], &["M65"]),
        (&["M8"], &[]),
        (&["M64 P0"], &["M65 P1"]),
    ] {
        assert!(
            ReadOptions::from_commands(on, off, false, DwellWords::PSeconds, 1.0).is_err(),
            "{on:?} {off:?}"
        );
    }
}

#[test]
fn work_offsets_g92_g53_and_g28_give_machine_coordinates() {
    // Hand-computed from LinuxCNC's rules (and what rs274 prints for it).
    let to: Vec<[f64; 3]> = canon(
        "G21 G90\nG10 L2 P1 X10 Y5\nG0 X1 Y1\nG92 X0 Y0\nG1 X1 F100\n\
         G10 L2 P2 X40\nG55 G0 X0 Y0\nG92.1\nG53 G0 X2 Y3\nG28.1\nG0 X7\nG28\n\
         G10 L20 P3 X0 Y0\nG56 G0 X1 Y1\n",
    )
    .iter()
    .filter_map(|c| match c {
        Canon::Rapid { to } | Canon::Line { to, .. } => Some(*to),
        _ => None,
    })
    .collect();
    assert_eq!(
        to,
        vec![
            [11.0, 6.0, 0.0],
            [12.0, 6.0, 0.0],
            // G92 made the head (11, 6) program (0, 0) under G54 (10, 5):
            // a shift of (1, 1), which G55 (40, 0) keeps.
            [40.0 + 1.0, 1.0, 0.0],
            [2.0, 3.0, 0.0],
            // Still G55, the shift cleared by G92.1.
            [47.0, 3.0, 0.0],
            [2.0, 3.0, 0.0],
            [3.0, 4.0, 0.0],
        ]
    );
}
