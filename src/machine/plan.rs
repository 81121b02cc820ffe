//! The program as intended: what the emitter is asked to write (strokes in
//! machine coordinates, the feed) and what it promises the text will do (the
//! canonical moves, each labelled with the part of the path it serves). The
//! checks run on these moves, so they judge exactly what the machine runs.

use super::feed::Feed;
use super::geometry::{Origin, RunStroke};
use crate::gcode::canon::Canon;
use crate::gcode::import::{Valve, end_point, moves_head};
use serde::Serialize;

/// What the emitter renders.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramPlan {
    /// Goes into a comment only (made inert by the emitter).
    pub product_name: String,
    /// Further user text for comments.
    pub notes: Vec<String>,
    /// Strokes in machine XY.
    pub strokes: Vec<RunStroke>,
    /// One feed per stroke (`docs/programs.md`, Dispenser kinds: each
    /// stroke's feed lays its own amount); all equal for a path without
    /// per-stroke amounts.
    pub feeds: Vec<Feed>,
}

/// Which part of the program a canonical move belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "part", rename_all = "snake_case")]
pub enum Label {
    /// The first move: up to safe Z from wherever the head is.
    Lift,
    Approach {
        stroke: usize,
    },
    Descent {
        stroke: usize,
    },
    On {
        stroke: usize,
    },
    PreFlow {
        stroke: usize,
    },
    Dispense {
        stroke: usize,
        origin: Origin,
    },
    PostFlow {
        stroke: usize,
    },
    Off {
        stroke: usize,
    },
    SnapOff {
        stroke: usize,
    },
    Retract {
        stroke: usize,
    },
}

impl Label {
    /// The stroke this move serves; `None` for the first lift.
    pub fn stroke(&self) -> Option<usize> {
        match *self {
            Label::Lift => None,
            Label::Approach { stroke }
            | Label::Descent { stroke }
            | Label::On { stroke }
            | Label::PreFlow { stroke }
            | Label::Dispense { stroke, .. }
            | Label::PostFlow { stroke }
            | Label::Off { stroke }
            | Label::SnapOff { stroke }
            | Label::Retract { stroke } => Some(stroke),
        }
    }
}

impl std::fmt::Display for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Label::Lift => write!(f, "the first lift to safe Z"),
            Label::Approach { stroke } => write!(f, "the rapid to strokes[{stroke}]"),
            Label::Descent { stroke } => write!(f, "the descent to strokes[{stroke}]"),
            Label::On { stroke } => write!(f, "the dispenser on at strokes[{stroke}]"),
            Label::PreFlow { stroke } => write!(f, "the pre-flow dwell of strokes[{stroke}]"),
            Label::Dispense { stroke, origin } => write!(f, "strokes[{stroke}] {origin}"),
            Label::PostFlow { stroke } => write!(f, "the post-flow dwell of strokes[{stroke}]"),
            Label::Off { stroke } => write!(f, "the dispenser off after strokes[{stroke}]"),
            Label::SnapOff { stroke } => write!(f, "the snap-off after strokes[{stroke}]"),
            Label::Retract { stroke } => write!(f, "the lift after strokes[{stroke}]"),
        }
    }
}

/// One intended canonical move.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedMove {
    pub canon: Canon,
    pub label: Label,
}

/// A move as the machine makes it: where it starts and whether material
/// flows meanwhile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<'a> {
    pub index: usize,
    pub from: [f64; 3],
    pub canon: &'a Canon,
    /// The dispenser is open during this move (or dwell).
    pub dispensing: bool,
}

/// Walks canonical moves from `start`, applying each dispenser command with
/// its timing as the importer does (`gcode::import::Valve`): an immediate
/// one at once, a synchronised one with the start of the next motion (so a
/// dwell right after it still runs with the old state; spec, the timing
/// fact).
pub fn walk<'a>(moves: impl IntoIterator<Item = &'a Canon>, start: [f64; 3]) -> Vec<Step<'a>> {
    let mut at = start;
    let mut valve = Valve::default();
    let mut out = Vec::new();
    for (index, canon) in moves.into_iter().enumerate() {
        let dispensing = match canon {
            Canon::Dispenser { on, timing } => {
                valve.command(*on, *timing);
                valve.is_open()
            }
            c if moves_head(at, c) => valve.start_motion(),
            Canon::Dwell { .. } | Canon::Stop => valve.is_open(),
            // A move to where the head already is: no motion, nothing applies.
            _ => valve.open_for_next_motion(),
        };
        out.push(Step {
            index,
            from: at,
            canon,
            dispensing,
        });
        at = end_point(canon).unwrap_or(at);
    }
    out
}

/// Where the canonical readers (LinuxCNC's and ours) assume the head is
/// before the first move.
pub const START: [f64; 3] = [0.0, 0.0, 0.0];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcode::canon::Timing;

    #[test]
    fn synchronised_on_opens_with_the_next_motion_not_the_dwell() {
        let moves = [
            Canon::Dispenser {
                on: true,
                timing: Timing::NextMotion,
            },
            Canon::Dwell { seconds: 0.5 },
            Canon::Line {
                to: [1.0, 0.0, 0.0],
                feed_mm_per_min: 60.0,
            },
            Canon::Dispenser {
                on: false,
                timing: Timing::NextMotion,
            },
            Canon::Dwell { seconds: 0.5 },
            Canon::Rapid {
                to: [1.0, 0.0, 5.0],
            },
        ];
        let open: Vec<bool> = walk(&moves, START).iter().map(|s| s.dispensing).collect();
        assert_eq!(open, [false, false, true, true, true, false]);
        let immediate = [
            Canon::Dispenser {
                on: true,
                timing: Timing::Immediate,
            },
            Canon::Dwell { seconds: 0.5 },
        ];
        assert!(walk(&immediate, START)[1].dispensing);
    }
}
