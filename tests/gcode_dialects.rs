//! Each dialect's number rules and housekeeping codes, with programs
//! written the way each controller's manual shows them (`docs/programs.md`,
//! Import, dialect rules).

use timplan::gcode::canon::Canon;
use timplan::gcode::import::import_program;
use timplan::gcode::interp::interpret;
use timplan::gcode::options::{DwellWords, ReadOptions};

fn options(on: &str, off: &str, dwell: DwellWords, dialect: &str) -> ReadOptions {
    ReadOptions::from_commands(&[on], &[off], false, dwell, 1.0)
        .unwrap()
        .with_dialect(dialect)
}

fn lines(text: &str, o: &ReadOptions) -> Vec<[f64; 3]> {
    interpret(text.as_bytes(), o)
        .unwrap()
        .moves
        .iter()
        .filter_map(|m| match m.canon {
            Canon::Line { to, .. } | Canon::Rapid { to } => Some(to),
            _ => None,
        })
        .collect()
}

#[test]
fn fanuc_numbers_without_a_decimal_point_are_least_increments() {
    let o = options("M8", "M9", DwellWords::XSecondsPMilliseconds, "fanuc");
    // Fanuc: X383 is 0.383 mm, X383. is 383 mm; G04 X200 is 0.2 s.
    let to = lines("G21 G90\nG01 X383 Y12.5 F1000\nX383. Y0\n", &o);
    assert_eq!(to, vec![[0.383, 12.5, 0.0], [383.0, 0.0, 0.0]]);
    let i = import_program(b"G21 G90\nG00 X0 Y0\nM8\nG04 X200\nG04 X1.5\nM9\n", &o).unwrap();
    let seconds: Vec<f64> = i.dispensing.dots.iter().map(|d| d.seconds).collect();
    assert_eq!(seconds, vec![0.2, 1.5]);
    // The calculator rule (LinuxCNC) reads both as mm.
    let linuxcnc = options("M8", "M9", DwellWords::PSeconds, "linuxcnc");
    assert_eq!(lines("G1 X383 F100\n", &linuxcnc), vec![[383.0, 0.0, 0.0]]);
}

#[test]
fn fanuc_housekeeping_codes_and_program_numbers_are_accepted_and_listed() {
    let o = options("M8", "M9", DwellWords::XSecondsPMilliseconds, "fanuc");
    let p = interpret(
        b":1001\nG05.1 Q1\nG08 P1\nG21 G90\nG01 X1. F100.\nM99\n",
        &o,
    )
    .unwrap();
    assert!(
        p.summary.ignored.contains_key("G5.1"),
        "{:?}",
        p.summary.ignored
    );
    assert!(p.summary.ignored.contains_key("G8"));
    assert!(p.summary.program_end.is_some());
    // LinuxCNC has no G05.1 Q1: its G5.1 is a spline, refused.
    let linuxcnc = options("M8", "M9", DwellWords::PSeconds, "linuxcnc");
    assert!(interpret(b"G05.1 Q1\n", &linuxcnc).is_err());
}

#[test]
fn marlin_and_grbl_housekeeping_is_accepted_and_listed() {
    let marlin = options(
        "M106 S255",
        "M107",
        DwellWords::PMillisecondsSSeconds,
        "marlin",
    );
    let p = interpret(
        b"M104 S0\nM140 S0\nM82\nG28\nG1 X5 Y5 F600\nM400\nM84\n",
        &marlin,
    )
    .unwrap();
    for code in ["M104", "M140", "M82", "M400", "M84", "G28 (homing)"] {
        assert!(
            p.summary.ignored.contains_key(code),
            "{code}: {:?}",
            p.summary.ignored
        );
    }
    let grbl = options("M8", "M9", DwellWords::PSeconds, "grbl");
    let p = interpret(b"$H\n$X\nG1 X1 F100\n", &grbl).unwrap();
    assert!(p.summary.ignored.contains_key("$H") && p.summary.ignored.contains_key("$X"));
    assert!(interpret(b"$J=X10 F100\n", &grbl).is_err());
}

#[test]
fn m4_opens_a_spindle_valve_as_m3_does() {
    let o = options("M3", "M5", DwellWords::PSeconds, "linuxcnc");
    let i = import_program(b"G0 X0 Y0\nM4\nG1 X10 F600\nM5\n", &o).unwrap();
    assert_eq!(i.path.strokes, vec![vec![[0.0, 0.0], [10.0, 0.0]]]);
}

#[test]
fn a_byte_order_mark_is_skipped_and_a_mid_program_g20_is_a_notice() {
    let o = options("M8", "M9", DwellWords::PSeconds, "linuxcnc");
    let p = interpret(b"\xEF\xBB\xBFG21 G1 X1 F100\nG20\nG1 X1\n", &o).unwrap();
    assert_eq!(p.summary.notices.len(), 1, "{:?}", p.summary.notices);
    assert!(p.summary.notices[0].starts_with("line 2:"));
    let to: Vec<_> = p
        .moves
        .iter()
        .filter_map(|m| match m.canon {
            Canon::Line { to, .. } => Some(to[0]),
            _ => None,
        })
        .collect();
    assert_eq!(to, vec![1.0, 25.4]);
}

#[test]
fn a_loop_that_never_ends_stops_at_the_block_limit_with_its_line() {
    let o = ReadOptions {
        max_blocks: 1000,
        ..options("M8", "M9", DwellWords::PSeconds, "linuxcnc")
    };
    let e = interpret(b"G21\no1 while [1]\nG1 X1 F100\no1 endwhile\n", &o).unwrap_err();
    assert!(e.to_string().contains("more than 1000 blocks"), "{e}");
    assert!((2..=4).contains(&e.pos.line), "{e}");
    // The same loop with an end runs.
    let p = interpret(
        b"#1=0\no1 while [#1 LT 100]\nG1 X#1 F100\n#1=[#1+1]\no1 endwhile\n",
        &o,
    )
    .unwrap();
    assert_eq!(p.moves.len(), 100);
}

#[test]
fn errors_in_expressions_and_o_words_say_where() {
    let o = options("M8", "M9", DwellWords::PSeconds, "linuxcnc");
    for (text, line, column, says) in [
        ("G1 X[1/0] F100\n", 1, 4, "division by zero"),
        (
            "G21\nG1 X#<nope> F100\n",
            2,
            4,
            "before the program sets it",
        ),
        ("G1 X[1 + F100\n", 1, 10, "expected a number"),
        ("o1 if [0]\nG1 X1 F100\n", 1, 1, "not closed"),
        ("o<missing> call\n", 1, 1, "not defined in the program"),
        ("o2 endwhile\n", 1, 1, "not inside the loop"),
    ] {
        let e = interpret(text.as_bytes(), &o).unwrap_err();
        assert_eq!((e.pos.line, e.pos.column), (line, column), "{text:?}: {e}");
        assert!(e.to_string().contains(says), "{text:?}: {e}");
    }
}

/// Volume a program lays under `o`, and the reader's warnings.
fn volume(text: &str, o: &ReadOptions) -> (f64, Vec<String>) {
    let i = import_program(text.as_bytes(), o).unwrap();
    (i.volume_mm3(), i.summary.warnings)
}

#[test]
fn marlin_m106_s_is_that_fraction_of_full_flow() {
    // Marlin's manual: `M106 S<0-255>`, no S is full speed, M107 is off.
    let o = options(
        "M106 S255",
        "M107",
        DwellWords::PMillisecondsSSeconds,
        "marlin",
    );
    let stroke = |on: &str| format!("G1 X0 Y0 F600\n{on}\nG1 X10 F600\nM107\n");
    // 10 mm at 10 mm/s with the pump at 1 mm³/s: 1 mm³ at full flow.
    let (full, _) = volume(&stroke("M106 S255"), &o);
    assert!((full - 1.0).abs() < 1e-12, "{full}");
    for (on, want) in [
        ("M106 S128", 128.0 / 255.0),
        ("M106 S64", 64.0 / 255.0),
        ("M106", 1.0),
        // Marlin reads S as a whole number.
        ("M106 S127.9", 127.0 / 255.0),
        ("M106 S0", 0.0),
    ] {
        let (v, warnings) = volume(&stroke(on), &o);
        assert!((v - want).abs() < 1e-12, "{on}: {v} mm³, want {want}");
        assert!(warnings.is_empty(), "{on}: {warnings:?}");
    }
    // Above full duty Marlin holds the fan at 255: full flow, and a warning.
    let (v, warnings) = volume(&stroke("M106 S300"), &o);
    assert!((v - 1.0).abs() < 1e-12, "{v}");
    assert!(warnings[0].contains("S300"), "{warnings:?}");
    let e = import_program(stroke("M106 S-5").as_bytes(), &o).unwrap_err();
    assert!(e.to_string().contains("negative"), "{e}");
    // A dwell at half duty lays a dot of half the volume (1 s at 1 mm³/s).
    let i = import_program(b"G1 X5 Y5 F600\nM106 S128\nG4 S1\nM107\n", &o).unwrap();
    assert_eq!(i.path.dots.len(), 1);
    assert!((i.path.dots[0].volume_mm3 - 128.0 / 255.0).abs() < 1e-12);
    // The duty may change within a stroke: each move lays at its own.
    let i = import_program(
        b"G1 X0 Y0 F600\nM106 S255\nG1 X10\nM106 S51\nG1 X20\nM107\n",
        &o,
    )
    .unwrap();
    let lambda = i.path.lambda_mm3_per_mm.unwrap();
    assert_eq!(i.path.strokes.len(), 1);
    assert!((lambda[0][0] - 0.1).abs() < 1e-12 && (lambda[0][1] - 0.02).abs() < 1e-12);
}

#[test]
fn the_rate_belongs_to_the_profiles_own_duty() {
    // A valve measured at S128: S255 lays 255/128 of its rate.
    let o = options(
        "M106 S128",
        "M107",
        DwellWords::PMillisecondsSSeconds,
        "marlin",
    );
    let (v, _) = volume("G1 X0 Y0 F600\nM106 S255\nG1 X10\nM107\n", &o);
    assert!((v - 255.0 / 128.0).abs() < 1e-12, "{v}");
    let (v, _) = volume("G1 X0 Y0 F600\nM106 S128\nG1 X10\nM107\n", &o);
    assert!((v - 1.0).abs() < 1e-12, "{v}");
}

#[test]
fn an_s_word_is_no_duty_outside_marlins_m106() {
    // LinuxCNC's M3 S is a spindle speed: a valve on the spindle enable
    // opens whatever it is.
    let o = options("M3 S1", "M5", DwellWords::PSeconds, "linuxcnc");
    let (v, _) = volume("G1 X0 Y0 F600\nM3 S500\nG1 X10\nM5\n", &o);
    assert!((v - 1.0).abs() < 1e-12, "{v}");
    // M106 on a LinuxCNC profile is the profile's own code, not a fan.
    let o = options("M106 S255", "M107", DwellWords::PSeconds, "linuxcnc");
    let (v, _) = volume("G1 X0 Y0 F600\nM106 S128\nG1 X10\nM107\n", &o);
    assert!((v - 1.0).abs() < 1e-12, "{v}");
}

#[test]
fn check_reads_a_pwm_duty_on_the_marlin_valve_as_run() {
    // The as-run path that `check` and `evaluate` use follows the duty too:
    // the same stroke at S128 lays 128/255 of what it lays at S255, with
    // the same planned speed.
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/machines/marlin-dispenser.toml"
    );
    let profile = timplan::machine::Profile::load(std::path::Path::new(file)).unwrap();
    let program = |s: &str| {
        format!(
            "G21\nG90\nG0 Z15\nG0 X70 Y70\nG1 Z10.6 F600\nM106 {s}\nG1 X100 F400\n\
             G1 Y80\nM107\nG0 Z15\n"
        )
    };
    let bead = |s: &str| {
        let (import, as_run) = timplan::machine::read_program(&program(s), &profile, 0.25).unwrap();
        (import.volume_mm3(), as_run.bead_mm3)
    };
    let (import_full, full) = bead("S255");
    let (import_half, half) = bead("S128");
    assert!(full > 0.0);
    assert!(
        (half / full - 128.0 / 255.0).abs() < 1e-12,
        "{half} / {full}"
    );
    assert!((import_half / import_full - 128.0 / 255.0).abs() < 1e-12);
}
