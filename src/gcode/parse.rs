//! The G-code parser: one line of text into one block of words, each word
//! and comment with its line and column (`docs/programs.md`, Import).
//!
//! It reads RS-274 as real controllers write it: `( )` and `;` comments (also
//! between words), `N` line numbers (decimals too), either case, blanks
//! anywhere outside comments (LinuxCNC's rule: `G 1`, `X - 1 . 5`), explicit
//! `+`, leading-dot numbers, `%` lines, block delete `/`, and Marlin's
//! `*checksum`, verified when present; LinuxCNC's parameters (`#1 = 2`,
//! `X#<pitch>`), expressions (`X[2 * #1]`, `expr`) and O-words (`oword`);
//! Fanuc's `:1001` program numbers, grbl's `$H`/`$X` lines. Polar `@`/`^`
//! words are recognised here so that the error names them.
//!
//! The input is bytes, not `str`: a program may be in any 8-bit encoding, and
//! any byte sequence gives either blocks or a positioned error, never a panic.
//! Columns count characters (UTF-8 lead bytes), as editors show them.

use super::canon::SourcePos;
use super::error::{Construct, GcodeError};
use super::expr::{Expr, Reader};
use super::oword::Control;
use nom::bytes::complete::{take_while, take_while1};
use nom::character::complete::one_of;
use nom::combinator::{opt, recognize};
use nom::multi::many0;
use nom::{IResult, Parser};

/// One word: a letter (upper case) and its number.
#[derive(Debug, Clone, PartialEq)]
pub struct Word {
    pub letter: char,
    pub value: f64,
    /// The number exactly as written, blanks included (`"-1.50"`, `" .5"`).
    pub text: String,
    /// Where the letter stands.
    pub pos: SourcePos,
    /// The value as written when it is not a plain number (`#1`, `[…]`,
    /// `SIN[…]`): `value` is then 0 until the interpreter evaluates it.
    pub expr: Option<Box<Expr>>,
}

/// A parameter setting `#1 = …` or `#<name> = …`: it takes effect after
/// every value of its line was read (LinuxCNC's order).
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// `Expr::Numbered` or `Expr::Named`.
    pub target: Expr,
    pub value: Expr,
    pub pos: SourcePos,
}

/// A comment, `( ... )` or `; ...`, without its delimiters.
#[derive(Debug, Clone, PartialEq)]
pub struct Comment {
    pub text: String,
    pub pos: SourcePos,
}

/// One line of a program.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Block {
    /// 1-based line number in the file.
    pub line: usize,
    /// The line starts with `/` (block delete).
    pub block_delete: bool,
    /// The line is a `%` delimiter.
    pub percent: bool,
    /// The `N` word, if any (it must come first).
    pub line_number: Option<Word>,
    /// Every other word, in the order written.
    pub words: Vec<Word>,
    pub comments: Vec<Comment>,
    /// A verified Marlin checksum.
    pub checksum: Option<u8>,
    /// A Fanuc-style program number: `O<digits>` alone on its line (with
    /// comments at most), or Fanuc's `:1001`.
    pub program_number: Option<Word>,
    /// Parameter settings, in the order written.
    pub assignments: Vec<Assignment>,
    /// An O-word statement (`o100 sub`, `o<loop> while [#1 LT 3]`, ...).
    pub control: Option<Control>,
    /// A grbl system command (`$H`, `$X`), the whole line.
    pub system_command: Option<String>,
}

impl Block {
    /// Whether the block holds no words (blank, comment-only or `%`).
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// Whether a word's value must be evaluated, or a parameter set.
    pub fn needs_evaluation(&self) -> bool {
        !self.assignments.is_empty() || self.words.iter().any(|w| w.expr.is_some())
    }
}

/// Larger numbers are typing errors, and would overflow into infinities in
/// the arithmetic that follows.
const MAX_VALUE: f64 = 1e12;

type NomResult<'a, O> = IResult<&'a [u8], O, nom::error::Error<&'a [u8]>>;

fn is_blank(c: u8) -> bool {
    c == b' ' || c == b'\t' || c == b'\r'
}

fn blanks(input: &[u8]) -> NomResult<'_, &[u8]> {
    take_while(is_blank).parse(input)
}

fn digits_or_dots(input: &[u8]) -> NomResult<'_, &[u8]> {
    take_while1(|c: u8| c.is_ascii_digit() || c == b'.').parse(input)
}

/// The text of a number: sign, then digits and dots with blanks between
/// them (LinuxCNC drops blanks before reading a line). Trailing blanks are
/// not taken.
fn number_text(input: &[u8]) -> NomResult<'_, &[u8]> {
    recognize((
        opt(one_of("+-")),
        blanks,
        digits_or_dots,
        many0((blanks, digits_or_dots)),
    ))
    .parse(input)
}

/// Reads a number's text (blanks removed) as f64, if it is one:
/// `[+-]` then `digits[.digits]`, `digits.` or `.digits`.
fn number_value(text: &[u8]) -> Option<f64> {
    let clean: String = text
        .iter()
        .filter(|c| !is_blank(**c))
        .map(|c| *c as char)
        .collect();
    let body = clean.trim_start_matches(['+', '-']);
    let dots = body.matches('.').count();
    let has_digit = body.bytes().any(|c| c.is_ascii_digit());
    if dots > 1 || !has_digit || body.len() + 1 < clean.len() {
        return None;
    }
    clean.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// 1-based column of byte `offset` in `line`, counting characters.
fn column(line: &[u8], offset: usize) -> usize {
    1 + line[..offset.min(line.len())]
        .iter()
        .filter(|b| (**b & 0xC0) != 0x80)
        .count()
}

/// Parses one line (without its `\n`); `line` is its 1-based number.
pub fn parse_line(text: &[u8], line: usize) -> Result<Block, GcodeError> {
    let at = |rest: &[u8]| SourcePos {
        line,
        column: column(text, text.len() - rest.len()),
    };
    let mut block = Block {
        line,
        ..Block::default()
    };
    let mut rest = skip_blanks(text);
    // After `%`, a checksum or an O-word only blanks and comments may follow.
    let mut closed = false;
    match rest.first() {
        Some(b'%') => {
            block.percent = true;
            closed = true;
            rest = &rest[1..];
        }
        Some(b'/') => {
            block.block_delete = true;
            rest = &rest[1..];
        }
        _ => {}
    }
    if let Some((after, number)) = program_number(rest, at(rest)) {
        block.program_number = Some(number);
        rest = after;
    } else if matches!(rest.first(), Some(b'O' | b'o')) {
        let offset = text.len() - rest.len();
        let (control, after) = super::oword::parse(text, offset, line, &column)?;
        block.control = Some(control);
        rest = &text[after..];
        closed = true;
    } else if rest.first() == Some(&b'$') {
        let command = String::from_utf8_lossy(rest).trim().to_uppercase();
        if command == "$H" || command == "$X" {
            block.system_command = Some(command);
            return Ok(block);
        }
        return Err(GcodeError::refused(
            at(rest),
            Construct::GCode(format!("grbl system command {command}")),
        ));
    }
    loop {
        rest = skip_blanks(rest);
        let Some(&c) = rest.first() else { break };
        let here = at(rest);
        match c {
            b'(' => {
                let (after, comment) = paren_comment(rest, here)?;
                block.comments.push(comment);
                rest = after;
            }
            b';' => {
                block.comments.push(Comment {
                    text: String::from_utf8_lossy(&rest[1..]).trim_end().to_string(),
                    pos: here,
                });
                break;
            }
            _ if closed => {
                let what = if block.percent {
                    "a '%' line"
                } else if block.control.is_some() {
                    "an O-word statement"
                } else {
                    "the checksum"
                };
                return Err(GcodeError::syntax(
                    here,
                    format!("only comments may follow {what}, found {}", show(c)),
                ));
            }
            b'*' => {
                let offset = text.len() - rest.len();
                let (after, given) = checksum_digits(&rest[1..], here)?;
                let computed = text[..offset].iter().fold(0u8, |x, b| x ^ b);
                if u32::from(computed) != given {
                    return Err(GcodeError {
                        pos: here,
                        kind: super::error::ErrorKind::Checksum { given, computed },
                    });
                }
                block.checksum = Some(computed);
                closed = true;
                rest = after;
            }
            b'#' => {
                let offset = text.len() - rest.len();
                let (assignment, after) = assignment(text, offset, here, &column)?;
                block.assignments.push(assignment);
                rest = &text[after..];
            }
            b'@' | b'^' => {
                let word = format!("'{}' word", c as char);
                return Err(GcodeError::refused(here, Construct::Polar(word)));
            }
            c if c.is_ascii_alphabetic() => {
                let (after, word) = word(rest, here, &at)?;
                rest = after;
                if word.letter == 'N' {
                    if !block.words.is_empty() || block.line_number.is_some() {
                        return Err(GcodeError::syntax(
                            here,
                            "a line number N must come first in the block",
                        ));
                    }
                    block.line_number = Some(word);
                } else {
                    block.words.push(word);
                }
            }
            _ => {
                return Err(GcodeError::syntax(
                    here,
                    format!(
                        "unexpected {}; expected a word such as X1.5, or a comment",
                        show(c)
                    ),
                ));
            }
        }
    }
    Ok(block)
}

/// `O` and digits followed by nothing but blanks and comments: a program
/// number line, not a subroutine or control-flow O-word.
fn program_number(input: &[u8], pos: SourcePos) -> Option<(&[u8], Word)> {
    if !matches!(input.first(), Some(b'O' | b'o' | b':')) {
        return None;
    }
    let digits = input[1..].iter().take_while(|c| c.is_ascii_digit()).count();
    if digits == 0 || digits > 9 {
        return None;
    }
    let after = &input[1 + digits..];
    let tail = skip_blanks(after);
    let only_comments = tail.is_empty() || tail[0] == b';' || tail[0] == b'(';
    if !only_comments {
        return None;
    }
    let text = String::from_utf8_lossy(&input[1..1 + digits]).into_owned();
    let value = text.parse::<f64>().ok()?;
    Some((
        after,
        Word {
            letter: 'O',
            value,
            text,
            pos,
            expr: None,
        },
    ))
}

fn skip_blanks(input: &[u8]) -> &[u8] {
    match blanks(input) {
        Ok((rest, _)) => rest,
        Err(_) => input,
    }
}

fn show(c: u8) -> String {
    if c.is_ascii_graphic() {
        format!("character '{}'", c as char)
    } else {
        format!("byte 0x{c:02X}")
    }
}

/// A letter, blanks, and its number (or a refused `#`/`[` in its place).
fn word<'a>(
    input: &'a [u8],
    pos: SourcePos,
    at: &impl Fn(&[u8]) -> SourcePos,
) -> Result<(&'a [u8], Word), GcodeError> {
    let letter = input[0].to_ascii_uppercase() as char;
    if letter == 'O' {
        return Err(GcodeError::syntax(
            pos,
            "an O-word must begin its block (o100 sub, o<name> call, ...)",
        ));
    }
    let after_letter = skip_blanks(&input[1..]);
    if starts_expression(after_letter) {
        return expression_word(input, letter, pos, at);
    }
    let missing = || {
        GcodeError::syntax(
            at(after_letter),
            format!("{letter} must be followed by a number, such as {letter}1.5"),
        )
    };
    let (rest, text) = number_text(after_letter).map_err(|_| missing())?;
    let value = number_value(text).ok_or_else(|| {
        GcodeError::syntax(
            at(after_letter),
            format!(
                "'{}' after {letter} is not a number (expected digits with at most one '.')",
                String::from_utf8_lossy(text)
            ),
        )
    })?;
    if value.abs() > MAX_VALUE {
        return Err(GcodeError::syntax(
            at(after_letter),
            format!(
                "{letter}{} is too large for any machine (at most {MAX_VALUE:e})",
                String::from_utf8_lossy(text)
            ),
        ));
    }
    let word = Word {
        letter,
        value,
        text: String::from_utf8_lossy(text).into_owned(),
        pos,
        expr: None,
    };
    Ok((rest, word))
}

/// Whether a word's value is more than a number: `#`, `[`, a function
/// name, or a sign before one of these.
fn starts_expression(value: &[u8]) -> bool {
    let value = match value.first() {
        Some(b'+' | b'-') => skip_blanks(&value[1..]),
        _ => value,
    };
    matches!(value.first(), Some(c) if *c == b'#' || *c == b'[' || c.is_ascii_alphabetic())
}

/// A word whose value is an expression, read with `expr::Reader` from the
/// letter on; the value is evaluated later, by the interpreter.
fn expression_word<'a>(
    input: &'a [u8],
    letter: char,
    pos: SourcePos,
    at: &impl Fn(&[u8]) -> SourcePos,
) -> Result<(&'a [u8], Word), GcodeError> {
    let mut reader = Reader::new(input, 1);
    let expr = reader.value().map_err(|e| {
        let here = at(&input[e.offset..]);
        GcodeError::syntax(here, format!("in the value of {letter}: {}", e.message))
    })?;
    let text = String::from_utf8_lossy(&input[1..reader.at])
        .trim()
        .to_string();
    let word = Word {
        letter,
        value: 0.0,
        text,
        pos,
        expr: Some(Box::new(expr)),
    };
    Ok((&input[reader.at..], word))
}

/// `#target = value` from byte `offset` of `line` (at the `#`); returns it
/// and the offset after it.
fn assignment(
    line: &[u8],
    offset: usize,
    pos: SourcePos,
    column: &impl Fn(&[u8], usize) -> usize,
) -> Result<(Assignment, usize), GcodeError> {
    let fail = |e: super::expr::ReadError| {
        let here = SourcePos {
            line: pos.line,
            column: column(line, e.offset),
        };
        GcodeError::syntax(here, format!("in a parameter setting: {}", e.message))
    };
    let mut reader = Reader::new(line, offset + 1);
    let target = reader.parameter().map_err(fail)?;
    if reader.peek() != Some(b'=') {
        let e = super::expr::ReadError {
            offset: reader.at,
            message: "expected '=' after the parameter (#1 = 2.5), since a parameter \
                      cannot stand alone"
                .into(),
        };
        return Err(fail(e));
    }
    reader.at += 1;
    let value = reader.value().map_err(fail)?;
    let assignment = Assignment { target, value, pos };
    Ok((assignment, reader.at))
}

/// A `( ... )` comment; LinuxCNC refuses a `(` inside one, and so do we.
fn paren_comment(input: &[u8], pos: SourcePos) -> Result<(&[u8], Comment), GcodeError> {
    let body = &input[1..];
    match body.iter().position(|c| *c == b')' || *c == b'(') {
        Some(k) if body[k] == b')' => Ok((
            &body[k + 1..],
            Comment {
                text: String::from_utf8_lossy(&body[..k]).into_owned(),
                pos,
            },
        )),
        Some(_) => Err(GcodeError::syntax(
            pos,
            "a comment opened here contains another '(' (comments do not nest)",
        )),
        None => Err(GcodeError::syntax(
            pos,
            "a comment opened here is not closed with ')' on this line",
        )),
    }
}

fn checksum_digits(input: &[u8], pos: SourcePos) -> Result<(&[u8], u32), GcodeError> {
    let input = skip_blanks(input);
    let (rest, digits) = take_while1::<_, _, nom::error::Error<&[u8]>>(|c: u8| c.is_ascii_digit())
        .parse(input)
        .map_err(|_| GcodeError::syntax(pos, "'*' must be followed by a checksum (0 to 255)"))?;
    let given = std::str::from_utf8(digits)
        .ok()
        .and_then(|d| d.parse::<u32>().ok())
        .filter(|v| *v <= 255)
        .ok_or_else(|| GcodeError::syntax(pos, "a checksum lies between 0 and 255"))?;
    Ok((rest, given))
}

/// The lines of a program as blocks, lazily: a reader may stop at the
/// program end (M2, M30, the closing `%`) without reading what follows,
/// as controllers do.
pub fn blocks(text: &[u8]) -> impl Iterator<Item = Result<Block, GcodeError>> + '_ {
    let text = skip_bom(text);
    let ends_with_newline = text.last() == Some(&b'\n');
    let count = text.split(|c| *c == b'\n').count() - usize::from(ends_with_newline);
    text.split(|c| *c == b'\n')
        .take(count)
        .enumerate()
        .map(|(k, line)| parse_line(line, k + 1))
}

/// The text without a UTF-8 byte-order mark (Windows Notepad writes one).
pub fn skip_bom(text: &[u8]) -> &[u8] {
    text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(text)
}

/// Every line of a program as blocks; the first error stops it.
pub fn parse_program(text: &[u8]) -> Result<Vec<Block>, GcodeError> {
    blocks(text).collect()
}
