//! The parser reads RS-274 as controllers write it, and names what it
//! refuses with line and column (`docs/programs.md`, Import).

use timplan::gcode::canon::SourcePos;
use timplan::gcode::error::{Construct, ErrorKind, GcodeError};
use timplan::gcode::parse::{Block, parse_line, parse_program};

fn line(text: &str) -> Block {
    parse_line(text.as_bytes(), 1).unwrap_or_else(|e| panic!("{text:?}: {e}"))
}

fn error(text: &[u8]) -> GcodeError {
    match parse_line(text, 7) {
        Err(e) => e,
        Ok(b) => panic!(
            "{:?}: expected an error, got {b:?}",
            String::from_utf8_lossy(text)
        ),
    }
}

fn letters_values(b: &Block) -> Vec<(char, f64)> {
    b.words.iter().map(|w| (w.letter, w.value)).collect()
}

#[test]
fn words_carry_letter_value_exact_text_and_position() {
    let b = line("G1 X-1.50 y.5");
    assert_eq!(
        letters_values(&b),
        vec![('G', 1.0), ('X', -1.5), ('Y', 0.5)]
    );
    assert_eq!(b.words[1].text, "-1.50");
    assert_eq!(b.words[2].text, ".5");
    let columns: Vec<usize> = b.words.iter().map(|w| w.pos.column).collect();
    assert_eq!(columns, vec![1, 4, 11]);
    assert!(b.words.iter().all(|w| w.pos.line == 1));
}

#[test]
fn blanks_may_stand_inside_words_and_numbers_as_linuxcnc_allows() {
    let b = line("g 1 x - 1 . 5 Y+ 2\tz1.");
    assert_eq!(
        letters_values(&b),
        vec![('G', 1.0), ('X', -1.5), ('Y', 2.0), ('Z', 1.0)]
    );
    assert_eq!(b.words[1].text, "- 1 . 5");
    // Without blanks at all.
    let b = line("G01X10Y-.25F600");
    assert_eq!(
        letters_values(&b),
        vec![('G', 1.0), ('X', 10.0), ('Y', -0.25), ('F', 600.0)]
    );
}

#[test]
fn comments_between_words_and_to_the_end_of_the_line() {
    let b = line("G1 (move right) X1 ; then stop");
    assert_eq!(letters_values(&b), vec![('G', 1.0), ('X', 1.0)]);
    assert_eq!(b.comments.len(), 2);
    assert_eq!(b.comments[0].text, "move right");
    assert_eq!(b.comments[0].pos.column, 4);
    assert_eq!(b.comments[1].text, " then stop");
    assert_eq!(b.comments[1].pos.column, 20);
    assert!(line("(only a comment)").is_empty());
    assert!(line("").is_empty());
}

#[test]
fn line_numbers_come_first_and_may_have_decimals() {
    let b = line("N10.5 G0 X1");
    assert_eq!(b.line_number.as_ref().map(|n| n.value), Some(10.5));
    assert_eq!(letters_values(&b), vec![('G', 0.0), ('X', 1.0)]);
    let e = error(b"G0 N10 X1");
    assert_eq!(e.pos, SourcePos { line: 7, column: 4 });
    assert!(
        e.to_string().contains("line number N must come first"),
        "{e}"
    );
}

#[test]
fn percent_lines_block_delete_and_carriage_returns() {
    assert!(line("%").percent);
    assert!(line("  % (program start)").percent);
    let e = error(b"% G1");
    assert_eq!(e.pos.column, 3);
    let b = line("/G1 X1\r");
    assert!(b.block_delete);
    assert_eq!(letters_values(&b), vec![('G', 1.0), ('X', 1.0)]);
}

#[test]
fn marlin_checksum_is_the_xor_of_the_bytes_before_the_star() {
    // The RepRap wiki's example: N3 T0*57.
    let b = line("N3 T0*57");
    assert_eq!(b.checksum, Some(57));
    let e = error(b"N3 T0*58");
    assert_eq!(e.pos.column, 6);
    assert_eq!(
        e.kind,
        ErrorKind::Checksum {
            given: 58,
            computed: 57
        }
    );
    assert!(
        error(b"N3 T0*57 X1")
            .to_string()
            .contains("only comments may follow")
    );
    assert!(line("N3 T0*57 ; ok").checksum.is_some());
    assert!(error(b"N3 T0*").to_string().contains("checksum"));
    assert!(
        error(b"N3 T0*999")
            .to_string()
            .contains("between 0 and 255")
    );
}

#[test]
fn refused_constructs_are_named_with_their_column() {
    let cases: [(&[u8], usize, Construct); 2] = [
        (b"G1 @1 ^30", 4, Construct::Polar("'@' word".into())),
        (b"G1 ^30", 4, Construct::Polar("'^' word".into())),
    ];
    for (text, column, construct) in cases {
        let e = error(text);
        assert_eq!(e.pos, SourcePos { line: 7, column }, "{e}");
        assert_eq!(e.construct(), Some(&construct), "{e}");
        let message = e.to_string();
        assert!(
            message.starts_with(&format!("line 7, column {column}: ")),
            "{message}"
        );
        assert!(message.contains(&construct.to_string()), "{message}");
    }
}

#[test]
fn malformed_numbers_and_stray_characters_are_positioned_errors() {
    let cases: [(&[u8], usize, &str); 9] = [
        (b"G1 X1.2.3", 5, "not a number"),
        (b"G1 X-", 5, "must be followed by a number"),
        (b"G1 X", 5, "must be followed by a number"),
        (b"G1 X.", 5, "not a number"),
        (b"G1 X1 $", 7, "character '$'"),
        (b"G1 X1 \xff", 7, "byte 0xFF"),
        (b"G1 (open", 4, "not closed"),
        (b"G1 (a (b) c)", 4, "do not nest"),
        (b"G1 X1234567890123456", 5, "too large"),
    ];
    for (text, column, what) in cases {
        let e = error(text);
        assert_eq!(e.pos.column, column, "{e}");
        assert!(e.to_string().contains(what), "{e}");
    }
}

#[test]
fn columns_count_characters_and_comments_may_hold_any_bytes() {
    let b = line("(°) X1");
    assert_eq!(b.words[0].pos.column, 5);
    let b = parse_line(b"(\xff\xfe) G1", 1).unwrap();
    assert_eq!(b.words[0].letter, 'G');
    assert_eq!(b.words[0].pos.column, 6);
}

#[test]
fn a_program_is_its_lines_numbered_from_one() {
    let blocks = parse_program(b"G21\n\nG0 X1\r\nM2\n").unwrap();
    assert_eq!(blocks.len(), 4);
    assert_eq!(
        blocks.iter().map(|b| b.line).collect::<Vec<_>>(),
        vec![1, 2, 3, 4]
    );
    assert!(blocks[1].is_empty());
    let e = parse_program(b"G21\nG0 X1\nG1 X1.2.3\n").unwrap_err();
    assert_eq!(e.pos, SourcePos { line: 3, column: 5 });
}

#[test]
fn a_lone_program_number_line_is_accepted_and_o_words_need_a_keyword() {
    use timplan::gcode::interp::interpret;
    use timplan::gcode::options::ReadOptions;
    let options = ReadOptions::from_commands(
        &["M8"],
        &["M9"],
        false,
        timplan::gcode::options::DwellWords::PSeconds,
        10.0,
    )
    .unwrap();
    let ok = interpret(
        b"%\nO1001 (TIM PAD)\nG21 G90\nG1 X1 Y2 F100\nM30\n%\n",
        &options,
    );
    assert!(ok.is_ok(), "{ok:?}");
    for (text, line, says) in [
        (&b"G21\nO1001\nG1 X1 Y1 F100\n"[..], 2, "program number"),
        (&b"O1001 G1 X1\n"[..], 1, "needs a keyword"),
        (&b"G1 X1 O100 F100\n"[..], 1, "O-word must begin"),
    ] {
        let err = interpret(text, &options).unwrap_err();
        assert_eq!(err.pos.line, line, "{err}");
        assert!(err.to_string().contains(says), "{err}");
    }
    let sub = interpret(b"o100 sub\nG1 X1 F100\no100 endsub\nM2\n", &options).unwrap();
    assert!(
        sub.moves
            .iter()
            .all(|m| m.canon == timplan::gcode::canon::Canon::Stop)
    );
}
