//! O-word statements as LinuxCNC writes them (`docs/programs.md`, Import:
//! "`O` control flow … inside one file"): `o100 sub`, `o<name> call [1] [2]`,
//! `o101 if [#1 GT 0]`, `o102 while […]`, `o103 repeat [5]`, `break`,
//! `continue`, `return [v]`. This module reads one statement; `flow` runs
//! them.

use super::canon::SourcePos;
use super::error::GcodeError;
use super::expr::{Expr, ReadError, Reader};

/// An O-word's label: `o100` or `o<name>` (lower case, blanks dropped).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Label {
    Number(u32),
    Name(String),
}

impl std::fmt::Display for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Label::Number(n) => write!(f, "o{n}"),
            Label::Name(s) => write!(f, "o<{s}>"),
        }
    }
}

/// What an O-word statement does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Keyword {
    Sub,
    EndSub,
    Call,
    Return,
    If,
    ElseIf,
    Else,
    EndIf,
    Do,
    While,
    EndWhile,
    Repeat,
    EndRepeat,
    Break,
    Continue,
}

impl Keyword {
    const ALL: [(&'static str, Keyword); 15] = [
        ("ENDSUB", Keyword::EndSub),
        ("SUB", Keyword::Sub),
        ("CALL", Keyword::Call),
        ("RETURN", Keyword::Return),
        ("ELSEIF", Keyword::ElseIf),
        ("ELSE", Keyword::Else),
        ("ENDIF", Keyword::EndIf),
        ("IF", Keyword::If),
        ("DO", Keyword::Do),
        ("WHILE", Keyword::While),
        ("ENDWHILE", Keyword::EndWhile),
        ("REPEAT", Keyword::Repeat),
        ("ENDREPEAT", Keyword::EndRepeat),
        ("BREAK", Keyword::Break),
        ("CONTINUE", Keyword::Continue),
    ];

    pub fn name(self) -> &'static str {
        Keyword::ALL
            .iter()
            .find(|(_, k)| *k == self)
            .map_or("?", |(n, _)| n)
    }
}

/// One O-word statement.
#[derive(Debug, Clone, PartialEq)]
pub struct Control {
    pub label: Label,
    pub keyword: Keyword,
    /// `call`: its arguments; `if`/`elseif`/`while`/`repeat`: the condition
    /// or count; `endsub`/`return`: the value returned, if any.
    pub args: Vec<Expr>,
    pub pos: SourcePos,
}

/// Reads the statement that starts at byte `offset` of `line` (at the `O`);
/// returns it and the offset after it.
pub fn parse(
    line: &[u8],
    offset: usize,
    line_number: usize,
    column: &impl Fn(&[u8], usize) -> usize,
) -> Result<(Control, usize), GcodeError> {
    let at = |offset: usize| SourcePos {
        line: line_number,
        column: column(line, offset),
    };
    let fail = |e: ReadError| GcodeError::syntax(at(e.offset), e.message);
    let pos = at(offset);
    let mut r = Reader::new(line, offset + 1);
    let label = match r.peek() {
        Some(b'<') => Label::Name(r.name().map_err(fail)?),
        _ => {
            let start = r.at;
            match r.number().map_err(fail)? {
                Expr::Num(n) if n >= 0.0 && n.fract() == 0.0 && n < 1e9 => Label::Number(n as u32),
                _ => {
                    return Err(GcodeError::syntax(
                        at(start),
                        "an O-word's label is a whole number or a <name>",
                    ));
                }
            }
        }
    };
    let mut keyword = None;
    for (name, k) in Keyword::ALL {
        let start = r.at;
        let matched = name.bytes().all(|c| {
            let ok = r.peek() == Some(c);
            r.at += usize::from(ok);
            ok
        });
        // `else` is a prefix of `elseif`, `end…` keywords are listed first.
        if matched && !r.peek().is_some_and(|c| c.is_ascii_alphabetic()) {
            keyword = Some(k);
            break;
        }
        r.at = start;
    }
    let keyword = keyword.ok_or_else(|| {
        GcodeError::syntax(
            at(r.at),
            format!(
                "{label} needs a keyword: sub, endsub, call, return, if, elseif, else, endif, \
                 do, while, endwhile, repeat, endrepeat, break or continue"
            ),
        )
    })?;
    let mut args = Vec::new();
    let (min, max) = match keyword {
        Keyword::Call => (0, 30),
        Keyword::If | Keyword::ElseIf | Keyword::While | Keyword::Repeat => (1, 1),
        Keyword::EndSub | Keyword::Return => (0, 1),
        _ => (0, 0),
    };
    while args.len() < max && r.peek() == Some(b'[') {
        args.push(r.value().map_err(fail)?);
    }
    if args.len() < min {
        return Err(GcodeError::syntax(
            at(r.at),
            format!(
                "{label} {} needs its [expression]",
                keyword.name().to_lowercase()
            ),
        ));
    }
    let control = Control {
        label,
        keyword,
        args,
        pos,
    };
    Ok((control, r.at))
}
