//! Running a program: its lines in order, O-word control flow within the
//! file (`docs/programs.md`, Import), and the limit on blocks executed.
//!
//! Lines are parsed when they run, not before: a loop re-reads its lines
//! (parsing is cheap, and memory stays flat however long the program), a
//! reader stops at the program end without reading what follows, and a
//! forward jump (`if` false, a `sub` definition skipped, `break`) scans
//! only the O-word lines on the way. The targets found are remembered, so a
//! loop scans once.
//!
//! The rules are LinuxCNC's: `sub … endsub` is skipped where it stands and
//! runs when called, with `#1`…`#30` set to the arguments (the rest 0) and
//! the caller's restored on return; `return [v]`/`endsub [v]` set
//! `#<_value>` and `#<_value_returned>`; `do … while [c]` runs once before
//! testing; `repeat [n]` runs n times; `break`/`continue` name their
//! `while` or `do` loop (LinuxCNC refuses them in a `repeat`).

use super::canon::SourcePos;
use super::error::{Construct, GcodeError};
use super::interp::{Interpreter, Program};
use super::options::{DecimalInput, ReadOptions};
use super::oword::{Control, Keyword, Label};
use super::parse::{parse_line, skip_bom};
use std::collections::HashMap;

/// Deeper calls are a runaway recursion.
const MAX_CALL_DEPTH: usize = 100;

/// The program's lines, found once.
struct Lines<'t> {
    text: &'t [u8],
    /// Byte offset where each line starts, and one past the end.
    starts: Vec<usize>,
}

impl<'t> Lines<'t> {
    fn new(text: &'t [u8]) -> Lines<'t> {
        let mut starts = vec![0];
        starts.extend(
            text.iter()
                .enumerate()
                .filter(|(_, c)| **c == b'\n')
                .map(|(k, _)| k + 1),
        );
        if starts.last() != Some(&text.len()) {
            starts.push(text.len() + 1);
        }
        Lines { text, starts }
    }

    fn len(&self) -> usize {
        self.starts.len() - 1
    }

    fn get(&self, k: usize) -> &'t [u8] {
        let end = (self.starts[k + 1] - 1).min(self.text.len());
        &self.text[self.starts[k]..end]
    }

    /// The O-word statement of line `k`, if it holds one that reads.
    fn control(&self, k: usize) -> Option<Control> {
        let line = self.get(k);
        let first = line
            .iter()
            .position(|c| !matches!(c, b' ' | b'\t' | b'/'))?;
        if !matches!(line[first], b'o' | b'O') {
            return None;
        }
        parse_line(line, k + 1).ok()?.control
    }
}

struct Call {
    label: Label,
    return_to: usize,
    saved: [f64; 30],
    /// Loops open when the call was made.
    loops: usize,
}

struct Loop {
    label: Label,
    keyword: Keyword,
    /// The line of `while`, `do` or `repeat`.
    start: usize,
    remaining: f64,
}

struct Flow<'t> {
    lines: Lines<'t>,
    calls: Vec<Call>,
    loops: Vec<Loop>,
    subs: HashMap<Label, usize>,
    /// (line, what is looked for) → the line found.
    found: HashMap<(usize, Keyword), usize>,
}

/// Runs a program's text into canonical moves.
pub(super) fn run(text: &[u8], options: &ReadOptions) -> Result<Program, GcodeError> {
    let mut state = Interpreter::new(options);
    let mut flow = Flow {
        lines: Lines::new(skip_bom(text)),
        calls: Vec::new(),
        loops: Vec::new(),
        subs: HashMap::new(),
        found: HashMap::new(),
    };
    let mut opened_by_percent = false;
    let mut seen_words = false;
    let mut executed: u64 = 0;
    let mut pc = 0;
    while pc < flow.lines.len() {
        executed += 1;
        if executed > options.max_blocks {
            let at = SourcePos {
                line: pc + 1,
                column: 1,
            };
            return Err(GcodeError::refused(
                at,
                Construct::BlockLimit(options.max_blocks),
            ));
        }
        let mut block = parse_line(flow.lines.get(pc), pc + 1)?;
        if let Some(control) = block.control.take() {
            seen_words = true;
            pc = flow.control(&control, pc, &mut state)?;
            continue;
        }
        if block.percent {
            if seen_words || opened_by_percent {
                state.summary.program_end = Some(SourcePos {
                    line: block.line,
                    column: 1,
                });
                break;
            }
            opened_by_percent = true;
            pc += 1;
            continue;
        }
        if let Some(number) = &block.program_number {
            // Only the program's first block may name its number.
            if seen_words {
                return Err(GcodeError::syntax(
                    number.pos,
                    "a program number (O1234, :1234) may only begin the program; \
                     an O-word needs a keyword (o100 sub, o100 call, ...)",
                ));
            }
            state.ignore("O (program number)");
        }
        if let Some(command) = &block.system_command {
            if !options.dialect.housekeeping.contains(&command.as_str()) {
                return Err(GcodeError::refused(
                    SourcePos {
                        line: block.line,
                        column: 1,
                    },
                    Construct::GCode(format!("grbl system command {command}")),
                ));
            }
            state.ignore(command.clone());
        }
        seen_words |= !block.is_empty() || block.program_number.is_some();
        let increments = options.dialect.decimal_input == DecimalInput::Increment;
        if block.needs_evaluation() || (increments && !block.words.is_empty()) {
            state.prepare(&mut block)?;
        }
        if state.block(&block)? {
            break;
        }
        pc += 1;
    }
    if let Some(call) = flow.calls.last() {
        return Err(GcodeError::invalid(
            SourcePos {
                line: flow.lines.len(),
                column: 1,
            },
            format!("the program ends inside a call of {}", call.label),
        ));
    }
    state.summary.blocks_executed = executed;
    Ok(Program {
        moves: state.moves,
        summary: state.summary,
    })
}

impl Flow<'_> {
    /// The first line after `from` with `label` and one of `keywords`.
    fn find(
        &mut self,
        from: usize,
        label: &Label,
        keywords: &[Keyword],
        at: SourcePos,
    ) -> Result<(usize, Control), GcodeError> {
        if let Some(k) = self.found.get(&(from, keywords[0]))
            && let Some(c) = self.lines.control(*k)
        {
            return Ok((*k, c));
        }
        for k in from + 1..self.lines.len() {
            if let Some(c) = self.lines.control(k)
                && c.label == *label
                && keywords.contains(&c.keyword)
            {
                self.found.insert((from, keywords[0]), k);
                return Ok((k, c));
            }
        }
        let names: Vec<String> = keywords.iter().map(|k| k.name().to_lowercase()).collect();
        Err(GcodeError::invalid(
            at,
            format!(
                "{label} is not closed: no {label} {} follows",
                names.join(" or ")
            ),
        ))
    }

    /// Runs one O-word statement at line `pc`; returns the next line.
    fn control(
        &mut self,
        c: &Control,
        pc: usize,
        state: &mut Interpreter,
    ) -> Result<usize, GcodeError> {
        let arg = |state: &Interpreter, k: usize| -> Result<f64, GcodeError> {
            state.value_of(&c.args[k], c.pos)
        };
        Ok(match c.keyword {
            Keyword::Sub => {
                self.subs.insert(c.label.clone(), pc);
                self.find(pc, &c.label, &[Keyword::EndSub], c.pos)?.0 + 1
            }
            Keyword::Call => {
                let args = (0..c.args.len())
                    .map(|k| arg(state, k))
                    .collect::<Result<Vec<_>, _>>()?;
                let sub = self.sub_line(&c.label, c.pos)?;
                if self.calls.len() >= MAX_CALL_DEPTH {
                    return Err(GcodeError::invalid(
                        c.pos,
                        format!("calls nested deeper than {MAX_CALL_DEPTH} (a runaway recursion?)"),
                    ));
                }
                let saved = state.params.enter(&args);
                self.calls.push(Call {
                    label: c.label.clone(),
                    return_to: pc + 1,
                    saved,
                    loops: self.loops.len(),
                });
                sub + 1
            }
            Keyword::EndSub | Keyword::Return => {
                let value = match c.args.first() {
                    Some(_) => Some(arg(state, 0)?),
                    None => None,
                };
                let Some(call) = self.calls.pop() else {
                    return Err(GcodeError::invalid(
                        c.pos,
                        format!(
                            "{} {} outside a call",
                            c.label,
                            c.keyword.name().to_lowercase()
                        ),
                    ));
                };
                // LinuxCNC lets a `return` carry the label of the `if` it
                // stands in (its own retval.ngc does); an `endsub` closes its own.
                if c.keyword == Keyword::EndSub && call.label != c.label {
                    return Err(GcodeError::invalid(
                        c.pos,
                        format!("{} returns from inside a call of {}", c.label, call.label),
                    ));
                }
                self.loops.truncate(call.loops);
                state.params.leave(&call.saved);
                state.params.set_named("_value", value.unwrap_or(0.0));
                state
                    .params
                    .set_named("_value_returned", f64::from(u8::from(value.is_some())));
                call.return_to
            }
            Keyword::If => {
                if arg(state, 0)? != 0.0 {
                    return Ok(pc + 1);
                }
                let mut from = pc;
                loop {
                    let keywords = [Keyword::ElseIf, Keyword::Else, Keyword::EndIf];
                    let (k, next) = self.find(from, &c.label, &keywords, c.pos)?;
                    match next.keyword {
                        Keyword::ElseIf if state.value_of(&next.args[0], next.pos)? == 0.0 => {
                            from = k;
                        }
                        _ => break k + 1,
                    }
                }
            }
            // Reached after a branch ran: on to the end of the `if`.
            Keyword::ElseIf | Keyword::Else => {
                self.find(pc, &c.label, &[Keyword::EndIf], c.pos)?.0 + 1
            }
            Keyword::EndIf => pc + 1,
            Keyword::Do => {
                self.open_loop(c, pc, 0.0);
                pc + 1
            }
            Keyword::While => {
                let closes_do = self
                    .loops
                    .last()
                    .is_some_and(|l| l.label == c.label && l.keyword == Keyword::Do);
                let go_on = arg(state, 0)? != 0.0;
                if closes_do {
                    let start = self.loops.last().map_or(pc, |l| l.start);
                    if go_on {
                        start + 1
                    } else {
                        self.loops.pop();
                        pc + 1
                    }
                } else if go_on {
                    self.open_loop(c, pc, 0.0);
                    pc + 1
                } else {
                    self.close_loop(c, pc);
                    self.find(pc, &c.label, &[Keyword::EndWhile], c.pos)?.0 + 1
                }
            }
            Keyword::EndWhile => self.innermost(c)?.start,
            Keyword::Repeat => {
                let n = arg(state, 0)?;
                if n >= 1.0 {
                    self.open_loop(c, pc, n);
                    pc + 1
                } else {
                    self.find(pc, &c.label, &[Keyword::EndRepeat], c.pos)?.0 + 1
                }
            }
            Keyword::EndRepeat => {
                let l = self.innermost(c)?;
                l.remaining -= 1.0;
                if l.remaining >= 1.0 {
                    l.start + 1
                } else {
                    self.loops.pop();
                    pc + 1
                }
            }
            Keyword::Break | Keyword::Continue => self.break_or_continue(c, pc)?,
        })
    }

    /// The line of a subroutine's `sub`, found before or after the call.
    fn sub_line(&mut self, label: &Label, at: SourcePos) -> Result<usize, GcodeError> {
        if let Some(k) = self.subs.get(label) {
            return Ok(*k);
        }
        let k = (0..self.lines.len())
            .find(|k| {
                self.lines
                    .control(*k)
                    .is_some_and(|c| c.label == *label && c.keyword == Keyword::Sub)
            })
            .ok_or_else(|| GcodeError::refused(at, Construct::SubroutineFile(label.to_string())))?;
        self.subs.insert(label.clone(), k);
        Ok(k)
    }

    /// Enters a loop at line `pc`, unless it is already the innermost (a
    /// `while` tested again).
    fn open_loop(&mut self, c: &Control, pc: usize, remaining: f64) {
        if self.loops.last().is_some_and(|l| l.start == pc) {
            return;
        }
        self.loops.push(Loop {
            label: c.label.clone(),
            keyword: c.keyword,
            start: pc,
            remaining,
        });
    }

    fn close_loop(&mut self, c: &Control, pc: usize) {
        if self
            .loops
            .last()
            .is_some_and(|l| l.start == pc && l.label == c.label)
        {
            self.loops.pop();
        }
    }

    /// The innermost loop, which must be the one `c` names.
    fn innermost(&mut self, c: &Control) -> Result<&mut Loop, GcodeError> {
        let base = self.calls.last().map_or(0, |call| call.loops);
        let open = self.loops.len() > base;
        match self.loops.last_mut() {
            Some(l) if l.label == c.label && open => Ok(l),
            _ => Err(GcodeError::invalid(
                c.pos,
                format!(
                    "{} {} is not inside the loop {} opens",
                    c.label,
                    c.keyword.name().to_lowercase(),
                    c.label
                ),
            )),
        }
    }

    fn break_or_continue(&mut self, c: &Control, pc: usize) -> Result<usize, GcodeError> {
        let base = self.calls.last().map_or(0, |call| call.loops);
        let Some(depth) = self.loops[base..]
            .iter()
            .rposition(|l| l.label == c.label)
            .map(|d| d + base)
        else {
            return Err(GcodeError::invalid(
                c.pos,
                format!(
                    "{} {} outside a loop {} opens",
                    c.label,
                    c.keyword.name().to_lowercase(),
                    c.label
                ),
            ));
        };
        let (keyword, start) = (self.loops[depth].keyword, self.loops[depth].start);
        if keyword == Keyword::Do && c.keyword == Keyword::Continue {
            // rs274 takes the closing `while` for the head of a new loop and
            // leaves the `do` loop: not what the program says; not guessed.
            return Err(GcodeError::invalid(
                c.pos,
                format!(
                    "{} continue in a do loop: LinuxCNC leaves the loop there instead of \
                     continuing it; write a while loop",
                    c.label
                ),
            ));
        }
        if keyword == Keyword::Repeat {
            return Err(GcodeError::invalid(
                c.pos,
                format!(
                    "{} {} in a repeat loop: LinuxCNC breaks and continues only while and do loops",
                    c.label,
                    c.keyword.name().to_lowercase()
                ),
            ));
        }
        self.loops.truncate(depth + 1);
        let end = match keyword {
            Keyword::Do => Keyword::While,
            _ => Keyword::EndWhile,
        };
        let (end_line, _) = self.find(start.max(pc), &c.label, &[end], c.pos)?;
        Ok(match (c.keyword, keyword) {
            (Keyword::Break, _) => {
                self.loops.pop();
                end_line + 1
            }
            (_, Keyword::While) => start,
            _ => end_line,
        })
    }
}
