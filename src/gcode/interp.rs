//! The modal interpreter: blocks of words into canonical moves, as
//! RS-274/NGC executes them (`docs/programs.md`, Import). Each block is
//! checked against the modal rules (one code per modal group, every word
//! used), then executed in LinuxCNC's order: feed, S, T, outputs, tool
//! change, spindle, coolant, user M codes, dwell, plane, units, cutter and
//! length compensation, work offset, path control, distance modes, motion,
//! stop.
//!
//! Positions are kept in the program's coordinates and current units, as
//! LinuxCNC keeps them (so arc centres come out of the same arithmetic),
//! and converted to machine millimetres in each canonical move (work
//! offsets in `coords`). Parameters and expressions are evaluated before a
//! block runs (`values`); O-word control flow is `flow`'s.

use super::arc;
use super::canon::{Canon, Move, SourcePos};
use super::codes::{self, ArcPlane, GCode, MAction, Motion};
use super::error::{Construct, GcodeError};
use super::import::Valve;
use super::modal::{self, Words};
use super::options::{DwellWords, ReadOptions, Units};
use super::params::Store;
use super::parse::Block;
use std::collections::BTreeMap;

/// What the reader noticed besides the moves.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadSummary {
    /// Words accepted with no effect on where material goes, with counts
    /// (`"S"`, `"T"`, `"M6"`, `"M8"`, `"G40"`, `"G43"`, `"M64 P2"`, ...).
    pub ignored: BTreeMap<String, usize>,
    /// Path-control modes (`"G61"`, `"G64 P0.01"`), in order of first use.
    pub path_modes: Vec<String>,
    /// Units the program set, in order of first use; empty: it set none and
    /// the options' default applied.
    pub units: Vec<Units>,
    /// Lines starting with `/`, skipped or not as the options say.
    pub block_delete_lines: usize,
    /// Where the program ended (M2, M30, closing `%`); `None`: at the end of the text.
    pub program_end: Option<SourcePos>,
    /// Things the user should know that change no number (a mid-program G20).
    pub notices: Vec<String>,
    /// Things that may not be what the program meant (a dispensing G0).
    pub warnings: Vec<String>,
    /// Lines run, each pass of a loop counted again (the block limit's count).
    pub blocks_executed: u64,
}

/// A program read into canonical moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    pub moves: Vec<Move>,
    pub summary: ReadSummary,
}

/// Reads a program's text into canonical moves under `options`: the
/// blocks run in `flow`, which follows the O-words and counts blocks.
pub fn interpret(text: &[u8], options: &ReadOptions) -> Result<Program, GcodeError> {
    super::flow::run(text, options)
}

pub(super) struct Interpreter<'o> {
    pub options: &'o ReadOptions,
    pub units: Units,
    /// Current position in program coordinates and units (LinuxCNC's
    /// `current_x`…: arcs are computed there).
    pub pos: [f64; 3],
    /// The selected work offset and the G92 offset, mm: machine =
    /// program × unit + g5x + g92 (`coords`).
    pub g5x: [f64; 3],
    pub g92: [f64; 3],
    /// The selected coordinate system, 1 (G54) … 9 (G59.3).
    pub system: usize,
    pub params: Store,
    /// Whether an absolute move has set each axis yet.
    pub known: [bool; 3],
    pub incremental: bool,
    arc_centre_absolute: bool,
    pub plane: ArcPlane,
    pub motion: Option<Motion>,
    pub feed_mm_per_min: f64,
    pub valve: Valve,
    /// The pump axis's position (its own units) and whether its words are
    /// relative (Marlin `M83`).
    pump_pos: f64,
    pump_relative: bool,
    /// A valve's flow as a fraction of the profile's rate (`Canon::Flow`).
    flow: f64,
    pub moves: Vec<Move>,
    pub summary: ReadSummary,
    /// Whether any motion has run (a later G20/G21 is reported).
    moved: bool,
}

impl<'o> Interpreter<'o> {
    pub fn new(options: &'o ReadOptions) -> Interpreter<'o> {
        Interpreter {
            options,
            units: options.default_units,
            pos: [0.0; 3],
            g5x: [0.0; 3],
            g92: [0.0; 3],
            system: 1,
            params: Store::default(),
            moved: false,
            known: [false; 3],
            incremental: false,
            arc_centre_absolute: false,
            plane: ArcPlane::Xy,
            motion: None,
            feed_mm_per_min: 0.0,
            valve: Valve::default(),
            pump_pos: 0.0,
            pump_relative: false,
            flow: 1.0,
            moves: Vec::new(),
            summary: ReadSummary::default(),
        }
    }

    pub fn ignore(&mut self, what: impl Into<String>) {
        *self.summary.ignored.entry(what.into()).or_insert(0) += 1;
    }

    pub fn emit(&mut self, canon: Canon, pos: SourcePos) {
        self.valve.apply(self.mm(self.pos), &canon);
        self.moves.push(Move { canon, pos });
    }

    /// A point in program coordinates as machine coordinates in mm.
    pub fn mm(&self, p: [f64; 3]) -> [f64; 3] {
        let k = self.units.mm();
        [0, 1, 2].map(|i| p[i] * k + self.g5x[i] + self.g92[i])
    }

    /// Executes one block; `Ok(true)` when the program ends here.
    pub fn block(&mut self, block: &Block) -> Result<bool, GcodeError> {
        if block.block_delete {
            self.summary.block_delete_lines += 1;
            if self.options.block_delete {
                return Ok(false);
            }
        }
        let w = modal::sort_words(block, self.options)?;
        let dwell = w.dwells();
        let motion = match w.g(1) {
            Some((GCode::Motion(m), _)) => m,
            _ => self.motion,
        };
        let is_arc = matches!(motion, Some(Motion::Arc { .. }));
        let dwell_x = dwell && self.options.dwell == DwellWords::XSecondsPMilliseconds;
        modal::check_words_are_used(&w, motion, dwell, dwell_x, self.options)?;

        // Feed (LinuxCNC reads F before G20/G21 of the same block, grbl
        // after: refuse the one case where they differ).
        if let Some(f) = w.get('F') {
            if matches!(w.g(6), Some((GCode::Units(u), _)) if u != self.units) {
                return Err(GcodeError::refused(f.pos, Construct::FeedWithUnitChange));
            }
            if f.value < 0.0 {
                return Err(GcodeError::invalid(
                    f.pos,
                    "a feed rate F cannot be negative",
                ));
            }
            self.feed_mm_per_min = f.value * self.units.mm();
        }
        // A setpoint carried by the S word alone (grbl's modal spindle
        // speed) is set here, before the M codes switch (LinuxCNC's order).
        let modal_setpoint = self
            .options
            .setpoint
            .as_ref()
            .filter(|sp| sp.m.is_none())
            .and_then(|sp| w.get(sp.word));
        if let Some(word) = modal_setpoint {
            self.emit(Canon::Setpoint { value: word.value }, word.pos);
        }
        let s_used =
            w.m.iter()
                .any(|(a, _, _)| matches!(a, MAction::Dispenser { uses_s: true, .. }))
                || (dwell && self.options.dwell == DwellWords::PMillisecondsSSeconds)
                || modal_setpoint.is_some_and(|word| word.letter == 'S');
        if w.get('S').is_some() && !s_used {
            self.ignore("S");
        }
        if w.get('T').is_some() {
            self.ignore("T");
        }
        let mut m_steps: Vec<_> = w.m.iter().collect();
        m_steps.sort_by_key(|(_, m, _)| codes::m_group(*m).1);
        for (action, _, word) in &m_steps {
            match action {
                MAction::Dispenser {
                    on, timing, duty, ..
                } => {
                    let on = match duty {
                        Some(duty) => self.set_duty(duty, w.get('S'), word)?,
                        None => *on,
                    };
                    self.emit(
                        Canon::Dispenser {
                            on,
                            timing: *timing,
                        },
                        word.pos,
                    );
                }
                MAction::Ignored(name) => self.ignore(name.clone()),
                MAction::Setpoint => {
                    let sp = self.options.setpoint.as_ref();
                    let letter = sp.map_or('Q', |sp| sp.word);
                    let selector = sp.and_then(|sp| sp.selector);
                    if let Some((l, want)) = selector
                        && w.get(l).map(|x| x.value) != Some(want)
                    {
                        self.ignore(format!("M{m} ({l} other than {want})", m = word.value));
                        continue;
                    }
                    let Some(value) = w.get(letter) else {
                        return Err(GcodeError::invalid(
                            word.pos,
                            format!("the setpoint command needs its value {letter}"),
                        ));
                    };
                    self.emit(Canon::Setpoint { value: value.value }, value.pos);
                }
                MAction::PumpRelative(relative) => self.pump_relative = *relative,
                MAction::Pause | MAction::End => {}
            }
        }
        if let Some((GCode::Dwell, g4)) = w.g(0) {
            let seconds = modal::dwell_seconds(&w, g4, self.options.dwell)?;
            self.emit(Canon::Dwell { seconds }, g4.pos);
        }
        for (g, _) in &w.g {
            match *g {
                GCode::Plane(p) => self.plane = p,
                GCode::Units(u) => {
                    self.set_units(u, w.g(6).map_or_else(SourcePos::default, |(_, g)| g.pos))
                }
                GCode::CutterCompensationOff => self.ignore("G40"),
                GCode::ToolLength { on } => {
                    self.ignore(if on { "G43" } else { "G49" });
                    if on && w.get('H').is_some() {
                        self.ignore("H");
                    }
                }
                GCode::WorkOffset(n) => self.select_system(n, w.g(12).map(|(_, g)| g.pos))?,
                GCode::Housekeeping(code) => self.ignore(codes::name('G', code)),
                GCode::MachineCoords
                | GCode::SetOffsets
                | GCode::Home { .. }
                | GCode::AxisOffset(_) => {}
                GCode::PathControl(611) => self.ignore("G61.1"),
                GCode::PathControl(code) => {
                    let mut mode = codes::name('G', code);
                    for letter in ['P', 'Q'] {
                        if let Some(v) = w.get(letter) {
                            mode.push_str(&format!(" {letter}{}", v.text.trim()));
                        }
                    }
                    if !self.summary.path_modes.contains(&mode) {
                        self.summary.path_modes.push(mode);
                    }
                }
                GCode::Incremental(inc) => self.incremental = inc,
                GCode::ArcCentreAbsolute(abs) => self.arc_centre_absolute = abs,
                GCode::Motion(None) => self.ignore("G80"),
                GCode::Motion(Some(_)) | GCode::Dwell | GCode::FeedPerMinute => {}
            }
        }
        self.motion = motion;
        if let Some(g) = w.axis_user() {
            self.offsets_or_home(g, &w)?;
        }
        let pump_given = self.options.pump_axis.and_then(|l| w.get(l));
        let axis_given = ['X', 'Y', 'Z']
            .iter()
            .any(|l| w.get(*l).is_some() && !(dwell_x && *l == 'X'))
            || pump_given.is_some();
        let offsets_given = ['I', 'J', 'K'].iter().any(|l| w.get(*l).is_some());
        let moves = axis_given || (is_arc && (offsets_given || w.get('R').is_some()));
        if let Some(m) = motion.filter(|_| moves && w.axis_user().is_none()) {
            self.motion_block(m, &w, dwell_x, block)?;
        }
        for (action, m, word) in &w.m {
            match action {
                MAction::Pause => {
                    if self.valve.is_open() {
                        return Err(GcodeError::invalid(
                            word.pos,
                            format!(
                                "program pause M{m} with the dispenser on: the amount laid \
                                 while paused is unknown"
                            ),
                        ));
                    }
                    self.emit(Canon::Stop, word.pos);
                }
                MAction::End => {
                    self.emit(Canon::Stop, word.pos);
                    self.summary.program_end = Some(word.pos);
                    return Ok(true);
                }
                _ => {}
            }
        }
        Ok(false)
    }

    /// A PWM on-code (`M106 S128`): the valve's flow becomes that fraction
    /// of full flow, relative to the duty the profile's `rate` belongs to
    /// (`options::Pwm`). Returns whether the output is on (`S0` is off).
    fn set_duty(
        &mut self,
        duty: &codes::Duty,
        s: Option<&super::parse::Word>,
        code: &super::parse::Word,
    ) -> Result<bool, GcodeError> {
        if duty.calibrated <= 0.0 {
            return Err(GcodeError::invalid(
                code.pos,
                format!(
                    "the profile's on command switches M{} off (S0): give it the duty its rate \
                     was measured at",
                    code.value
                ),
            ));
        }
        let commanded = match s {
            None => duty.full,
            Some(s) if s.value < 0.0 => {
                return Err(GcodeError::invalid(
                    s.pos,
                    format!("a PWM duty S0 to S{} cannot be negative", duty.full),
                ));
            }
            Some(s) => {
                if s.value.trunc() > duty.full {
                    self.summary.warnings.push(format!(
                        "line {}: S{} is above full duty: the controller holds it at S{}",
                        s.pos.line, s.value, duty.full
                    ));
                }
                s.value.trunc().min(duty.full)
            }
        };
        if commanded == 0.0 {
            return Ok(false);
        }
        let fraction = commanded / duty.calibrated;
        if fraction != self.flow {
            self.flow = fraction;
            self.emit(Canon::Flow { fraction }, s.map_or(code.pos, |s| s.pos));
        }
        Ok(true)
    }

    fn set_units(&mut self, units: Units, at: SourcePos) {
        if units != self.units && self.moved {
            self.summary.notices.push(format!(
                "line {}: the program changes units to {} after it has moved (G{})",
                at.line,
                if units == Units::Inch { "inches" } else { "mm" },
                if units == Units::Inch { 20 } else { 21 }
            ));
        }
        if units != self.units {
            let k = self.units.mm() / units.mm();
            self.pos = self.pos.map(|c| c * k);
            self.units = units;
        }
        if !self.summary.units.contains(&units) {
            self.summary.units.push(units);
        }
    }

    pub fn target(&self, w: &Words, dwell_x: bool) -> [f64; 3] {
        let mut to = self.pos;
        for (k, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            if dwell_x && letter == 'X' {
                continue;
            }
            if let Some(word) = w.get(letter) {
                to[k] = if self.incremental {
                    self.pos[k] + word.value
                } else {
                    word.value
                };
            }
        }
        to
    }

    fn motion_block(
        &mut self,
        motion: Motion,
        w: &Words,
        dwell_x: bool,
        block: &Block,
    ) -> Result<(), GcodeError> {
        let to = if w.g(0).is_some_and(|(g, _)| g == GCode::MachineCoords) {
            self.machine_target(w, motion)?
        } else {
            self.target(w, dwell_x)
        };
        let pump = self.options.pump_axis.and_then(|l| w.get(l));
        let head_moves = ['X', 'Y', 'Z']
            .iter()
            .any(|l| w.get(*l).is_some() && !(dwell_x && *l == 'X'));
        let at = w
            .g(1)
            .map(|(_, word)| word.pos)
            .or_else(|| {
                block
                    .words
                    .iter()
                    .find(|x| "XYZIJKR".contains(x.letter))
                    .map(|x| x.pos)
            })
            .unwrap_or(SourcePos {
                line: block.line,
                column: 1,
            });
        if motion != Motion::Rapid {
            if self.feed_mm_per_min <= 0.0 {
                return Err(GcodeError::invalid(
                    at,
                    "a feed move with no feed rate: set F (units per minute) first",
                ));
            }
            if self.valve.open_for_next_motion() && !(self.known[0] && self.known[1]) {
                return Err(GcodeError::refused(at, Construct::UnknownStart));
            }
        }
        if let Some(word) = pump {
            let travel = if self.pump_relative || self.incremental {
                word.value
            } else {
                word.value - self.pump_pos
            };
            self.pump_pos = if self.pump_relative || self.incremental {
                self.pump_pos + travel
            } else {
                word.value
            };
            if !head_moves && motion != Motion::Line {
                return Err(GcodeError::invalid(
                    word.pos,
                    format!(
                        "{} alone moves only the pump: write it with G1 and a feed",
                        word.letter
                    ),
                ));
            }
            self.emit(
                Canon::Pump {
                    travel,
                    alone: !head_moves,
                    feed_per_min: self.feed_mm_per_min / self.units.mm(),
                },
                word.pos,
            );
            if !head_moves {
                return Ok(());
            }
        }
        let canon = match motion {
            Motion::Rapid => Canon::Rapid { to: self.mm(to) },
            Motion::Line => Canon::Line {
                to: self.mm(to),
                feed_mm_per_min: self.feed_mm_per_min,
            },
            Motion::Arc { clockwise } => self.arc(to, clockwise, w, at)?,
        };
        if motion == Motion::Rapid && self.valve.open_for_next_motion() && to != self.pos {
            self.summary.warnings.push(format!(
                "line {}: a rapid (G0) with the dispenser on lays material as a feed move \
                 at the rapid speed ({} mm/min)",
                at.line, self.options.rapid_mm_per_min
            ));
        }
        self.emit(canon, at);
        for (k, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            if w.get(letter).is_some() && !(dwell_x && letter == 'X') {
                self.known[k] |= !self.incremental;
            }
        }
        self.pos = to;
        self.moved = true;
        Ok(())
    }

    /// An arc's canonical move: centre from I/J/K or R, end on its circle.
    fn arc(
        &mut self,
        to: [f64; 3],
        clockwise: bool,
        w: &Words,
        at: SourcePos,
    ) -> Result<Canon, GcodeError> {
        // In-plane axes (first, second) and their offset letters, in
        // LinuxCNC's order: XY: X,Y (I,J); XZ: Z,X (K,I); YZ: Y,Z (J,K).
        let (axes, letters, wrong) = match self.plane {
            ArcPlane::Xy => ([0, 1], ['I', 'J'], 'K'),
            ArcPlane::Xz => ([2, 0], ['K', 'I'], 'J'),
            ArcPlane::Yz => ([1, 2], ['J', 'K'], 'I'),
        };
        if let Some(word) = w.get(wrong) {
            return Err(GcodeError::invalid(
                word.pos,
                format!("{wrong} has no meaning for an arc in this plane"),
            ));
        }
        let start = [self.pos[axes[0]], self.pos[axes[1]]];
        let end = [to[axes[0]], to[axes[1]]];
        let offsets = letters.map(|l| w.get(l));
        let centre = if let Some(r) = w.get('R') {
            if let Some(o) = offsets.iter().flatten().next() {
                return Err(GcodeError::invalid(
                    o.pos,
                    "an arc takes either R or its centre (I, J, K), not both",
                ));
            }
            let tolerance = arc::R_TOO_SMALL_TOLERANCE_MM
                / match self.units {
                    Units::Mm => 1.0,
                    Units::Inch => 10.0,
                };
            arc::centre_from_radius(start, end, r.value, clockwise, tolerance)
                .map_err(|m| GcodeError::invalid(r.pos, m))?
        } else if self.arc_centre_absolute {
            match offsets {
                [Some(a), Some(b)] => [a.value, b.value],
                _ => {
                    return Err(GcodeError::invalid(
                        at,
                        format!(
                            "with absolute arc centres (G90.1) an arc needs both {} and {}",
                            letters[0], letters[1]
                        ),
                    ));
                }
            }
        } else {
            if offsets.iter().all(|o| o.is_none()) {
                return Err(GcodeError::invalid(
                    at,
                    format!(
                        "an arc needs its centre ({}, {}) or a radius R",
                        letters[0], letters[1]
                    ),
                ));
            }
            let off = offsets.map(|o| o.map_or(0.0, |o| o.value));
            [start[0] + off[0], start[1] + off[1]]
        };
        arc::check_radius(start, end, centre, self.units.mm())
            .map_err(|m| GcodeError::invalid(at, m))?;
        let turns = match w.get('P') {
            None => 0,
            Some(p) if p.value >= 1.0 && p.value.fract() == 0.0 && p.value <= 1000.0 => {
                p.value as u32 - 1
            }
            Some(p) => {
                return Err(GcodeError::invalid(
                    p.pos,
                    "P of an arc counts its turns: a whole number from 1 to 1000",
                ));
            }
        };
        let feed_mm_per_min = self.feed_mm_per_min;
        if self.plane == ArcPlane::Xy {
            let c = self.mm([centre[0], centre[1], 0.0]);
            return Ok(Canon::Arc {
                to: self.mm(to),
                center: [c[0], c[1]],
                clockwise,
                turns,
                feed_mm_per_min,
            });
        }
        let (name, plane) = match self.plane {
            ArcPlane::Xz => ("G18", super::canon::Plane::Xz),
            _ => ("G19", super::canon::Plane::Yz),
        };
        if self.valve.open_for_next_motion() {
            return Err(GcodeError::refused(
                at,
                Construct::ArcOutsideXy(format!("{name} {}", if clockwise { "G2" } else { "G3" })),
            ));
        }
        let mut c3 = self.pos;
        c3[axes[0]] = centre[0];
        c3[axes[1]] = centre[1];
        Ok(Canon::ArcOffPlane {
            plane,
            to: self.mm(to),
            center: self.mm(c3),
            clockwise,
            turns,
            feed_mm_per_min,
        })
    }
}
