//! Each dialect's number rules and housekeeping codes, with programs
//! written the way each controller's manual shows them (`spec/programs.md`,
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
