//! The self-check (`docs/programs.md` step 7): the emitted text is read
//! back with the project's own importer under the same profile, and its
//! canonical moves must be the intended ones: lines by their end points,
//! arcs by end point and centre, to 1e-6 mm; the same feed; the dispenser
//! switched at the same places with the same timing; the same dwells.

use super::plan::PlannedMove;
use super::profile::{DwellUnit, Kind, Profile};
use crate::gcode::canon::{Canon, Move, Timing};
use crate::gcode::interp::interpret;
use crate::gcode::options::{DwellWords, ReadOptions, SetpointWord};
use serde::Serialize;

/// Positions (and arc centres) must agree to this, mm.
pub const POSITION_TOLERANCE_MM: f64 = 1e-6;

/// The reader's options for programs of this profile: its own on/off
/// commands with their declared timing, its dwell syntax, its nominal rate.
pub fn read_options(profile: &Profile) -> Result<ReadOptions, String> {
    let d = &profile.dispenser;
    let dwell = dwell_words(profile).ok_or_else(|| {
        format!(
            "dispenser.dwell_word = {:?} with dwell_unit = {:?} is no dwell syntax the importer \
             reads (P seconds, P milliseconds, S seconds, X seconds)",
            d.dwell_word, d.dwell_unit
        )
    })?;
    let mut options = ReadOptions::from_commands(
        &d.on.iter().map(String::as_str).collect::<Vec<_>>(),
        &d.off.iter().map(String::as_str).collect::<Vec<_>>(),
        d.on_timing == Timing::NextMotion,
        dwell,
        d.rate_mm3_per_s,
    )
    .map_err(|e| e.to_string())?;
    options = options.with_dialect(&profile.dialect);
    options.rapid_mm_per_min = profile.motion.rapid_feed_mm_per_min;
    // docs/programs.md, Dispenser kinds: the setpoint or the pump axis is
    // read from the program itself.
    if let Some(analog) = d.analog.as_ref().filter(|_| d.kind == Kind::Analog) {
        let command = match &analog.command {
            Some(block) => Some(setpoint_command(block)?),
            None => None,
        };
        options.setpoint = Some(SetpointWord {
            m: command.map(|c| c.0),
            selector: command.and_then(|c| c.1),
            word: analog.word.chars().next().unwrap_or('S'),
        });
    }
    if let Some(axis) = d.axis.as_ref().filter(|_| d.kind == Kind::Axis) {
        options.pump_axis = axis.letter.chars().next();
    }
    // The profile declares each command's timing on its own.
    for code in &mut options.dispenser_off {
        code.timing = d.off_timing;
    }
    Ok(options)
}

/// The M number and selector word of a setpoint block (`M68 E0`).
fn setpoint_command(block: &str) -> Result<(u32, Option<(char, f64)>), String> {
    let words = super::validate::words(block);
    let mut m = None;
    let mut selector = None;
    for w in &words {
        let (letter, number) = w.split_at(1);
        let value: f64 = number
            .parse()
            .map_err(|_| format!("dispenser.analog.command {block:?}: {w} has no number"))?;
        match letter {
            "M" if m.is_none() && value.fract() == 0.0 && value >= 0.0 => m = Some(value as u32),
            l if selector.is_none() && m.is_some() => {
                selector = Some((l.chars().next().unwrap_or('E'), value))
            }
            _ => {
                return Err(format!(
                    "dispenser.analog.command {block:?}: expected one M code and at most one \
                     selector word (like \"M68 E0\")"
                ));
            }
        }
    }
    let m = m.ok_or_else(|| format!("dispenser.analog.command {block:?}: no M code"))?;
    Ok((m, selector))
}

/// The importer's reading of the profile's dwell syntax, if it has one.
pub fn dwell_words(profile: &Profile) -> Option<DwellWords> {
    match (
        profile.dispenser.dwell_word.as_str(),
        profile.dispenser.dwell_unit,
    ) {
        ("P", DwellUnit::S) => Some(DwellWords::PSeconds),
        ("P", DwellUnit::Ms) | ("S", DwellUnit::S) => Some(DwellWords::PMillisecondsSSeconds),
        ("X", DwellUnit::S) => Some(DwellWords::XSecondsPMilliseconds),
        _ => None,
    }
}

/// What the reader makes of the profile's on (or off) command on its own:
/// `Some(timing)` when it switches the dispenser.
pub fn read_timing(profile: &Profile, options: &ReadOptions, on: bool) -> Option<Timing> {
    let block = if on {
        profile.dispenser.on.as_ref()?
    } else {
        profile.dispenser.off.as_ref()?
    };
    let program = interpret(format!("{block}\n").as_bytes(), options).ok()?;
    program.moves.iter().find_map(|m| match m.canon {
        Canon::Dispenser { on: o, timing } if o == on => Some(timing),
        _ => None,
    })
}

/// The first place where the program read back differs from the intent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mismatch {
    /// Index of the canonical move.
    pub index: usize,
    /// What the move was meant to be for (`strokes[0] segment [1]→[2]`).
    pub at: String,
    pub intended: String,
    pub read: String,
    /// The program line the read move came from.
    pub line: Option<usize>,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "move {} ({}): intended {}, ",
            self.index, self.at, self.intended
        )?;
        match self.line {
            Some(line) => write!(f, "the program says {} (line {line})", self.read),
            None => write!(f, "the program says {}", self.read),
        }
    }
}

/// Compares the moves read back with the intended ones. A program end
/// (M2/M30) after the last move is no move and is not compared.
pub fn compare(intended: &[PlannedMove], read: &[Move]) -> Option<Mismatch> {
    let mut read: Vec<&Move> = read.iter().collect();
    while read.last().is_some_and(|m| m.canon == Canon::Stop) {
        read.pop();
    }
    let n = intended.len().max(read.len());
    for index in 0..n {
        let (want, got) = (intended.get(index), read.get(index));
        if let (Some(w), Some(g)) = (want, got)
            && same(&w.canon, &g.canon)
        {
            continue;
        }
        return Some(Mismatch {
            index,
            at: want.map_or("after the last intended move".into(), |w| {
                w.label.to_string()
            }),
            intended: want.map_or("nothing".into(), |w| describe(&w.canon)),
            read: got.map_or("nothing more".into(), |g| describe(&g.canon)),
            line: got.map(|g| g.pos.line),
        });
    }
    None
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= POSITION_TOLERANCE_MM)
}

fn same_feed(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}

fn same(a: &Canon, b: &Canon) -> bool {
    match (a, b) {
        (Canon::Rapid { to: t1 }, Canon::Rapid { to: t2 }) => close(t1, t2),
        (
            Canon::Line {
                to: t1,
                feed_mm_per_min: f1,
            },
            Canon::Line {
                to: t2,
                feed_mm_per_min: f2,
            },
        ) => close(t1, t2) && same_feed(*f1, *f2),
        (
            Canon::Arc {
                to: t1,
                center: c1,
                clockwise: w1,
                turns: n1,
                feed_mm_per_min: f1,
            },
            Canon::Arc {
                to: t2,
                center: c2,
                clockwise: w2,
                turns: n2,
                feed_mm_per_min: f2,
            },
        ) => close(t1, t2) && close(c1, c2) && w1 == w2 && n1 == n2 && same_feed(*f1, *f2),
        (Canon::Dwell { seconds: s1 }, Canon::Dwell { seconds: s2 }) => (s1 - s2).abs() <= 1e-9,
        (Canon::Dispenser { .. }, Canon::Dispenser { .. }) | (Canon::Stop, Canon::Stop) => a == b,
        (Canon::Setpoint { value: v1 }, Canon::Setpoint { value: v2 })
        | (Canon::Flow { fraction: v1 }, Canon::Flow { fraction: v2 }) => {
            (v1 - v2).abs() <= 1e-9 * v1.abs().max(1.0)
        }
        (
            Canon::Pump {
                travel: t1,
                alone: a1,
                feed_per_min: f1,
            },
            Canon::Pump {
                travel: t2,
                alone: a2,
                feed_per_min: f2,
            },
        ) => (t1 - t2).abs() <= 1e-9 && a1 == a2 && (!*a1 || same_feed(*f1, *f2)),
        _ => false,
    }
}

fn xyz(p: &[f64; 3]) -> String {
    format!("({:.6}, {:.6}, {:.6})", p[0], p[1], p[2])
}

/// A canonical move in words, with enough digits to see a 1e-6 difference.
pub fn describe(c: &Canon) -> String {
    match c {
        Canon::Rapid { to } => format!("a rapid to {}", xyz(to)),
        Canon::Line {
            to,
            feed_mm_per_min,
        } => format!("a line to {} at F{feed_mm_per_min}", xyz(to)),
        Canon::Arc {
            to,
            center,
            clockwise,
            turns,
            feed_mm_per_min,
        } => format!(
            "a {} arc to {} around ({:.6}, {:.6}){} at F{feed_mm_per_min}",
            if *clockwise {
                "clockwise"
            } else {
                "counter-clockwise"
            },
            xyz(to),
            center[0],
            center[1],
            if *turns > 0 {
                format!(" plus {turns} turns")
            } else {
                String::new()
            }
        ),
        Canon::ArcOffPlane { plane, to, .. } => {
            format!("an arc in the {plane:?} plane to {}", xyz(to))
        }
        Canon::Dwell { seconds } => format!("a dwell of {seconds} s"),
        Canon::Dispenser { on, timing } => format!(
            "the dispenser {} ({})",
            if *on { "on" } else { "off" },
            match timing {
                Timing::Immediate => "at once",
                Timing::NextMotion => "with the next motion",
            }
        ),
        Canon::Stop => "a program stop".into(),
        Canon::Setpoint { value } => format!("the dispenser's setpoint {value}"),
        Canon::Flow { fraction } => format!("the valve at {fraction} of its rate (PWM duty)"),
        Canon::Pump { travel, alone, .. } => format!(
            "{travel} units of the pump axis{}",
            if *alone {
                ", the head standing still"
            } else {
                ""
            }
        ),
    }
}

/// Reads `text` back under the profile and compares: `Ok(None)` when the
/// program does what was intended, `Ok(Some(mismatch))` when it does not,
/// `Err` when the importer cannot read it at all.
pub fn self_check(
    text: &str,
    intended: &[PlannedMove],
    profile: &Profile,
) -> Result<Option<Mismatch>, String> {
    let options = read_options(profile)?;
    let program = interpret(text.as_bytes(), &options).map_err(|e| e.to_string())?;
    Ok(compare(intended, &program.moves))
}
