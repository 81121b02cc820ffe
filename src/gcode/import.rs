//! Canonical moves into what the model reads: strokes, their per-segment
//! amounts, and dots (`docs/programs.md`, Import).
//!
//! A **stroke** is a maximal run of XY feed moves with the dispenser on; it
//! ends where the dispenser goes off, at a rapid that moves, at a stop, or at
//! an arc outside XY. The timing rule of the profile's codes holds: a
//! synchronised (NextMotion) switch takes effect at the start of the next
//! motion, so a dwell right after `M62` runs with the valve still closed.
//! Material is time: the pump delivers `rate` mm³/s while on, so a feed move
//! at `v` mm/s lays `rate·t` over its length (`rate / v` per mm on a plain
//! XY move) and a dwell, or a move along Z alone, lays a **dot** of
//! `rate × time`. Arcs stay arcs here; only `to_path` cuts them into chords.

use super::arc;
use super::canon::{Canon, Move, SourcePos, Timing};
use super::error::GcodeError;
use super::interp::{ReadSummary, interpret};
use super::options::ReadOptions;
use crate::path::{Dot, Path};

/// The dispenser's state under the timing rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Valve {
    open: bool,
    /// A synchronised switch waiting for the next motion.
    pending: Option<bool>,
}

impl Valve {
    /// A switch command. An immediate one does not cancel a synchronised
    /// one still waiting (LinuxCNC applies that at the next motion).
    pub fn command(&mut self, on: bool, timing: Timing) {
        match timing {
            Timing::Immediate => self.open = on,
            Timing::NextMotion => self.pending = Some(on),
        }
    }

    /// Whether material flows now, with the head standing still.
    pub fn is_open(&self) -> bool {
        self.open
    }

    /// Whether material will flow during a motion starting now.
    pub fn open_for_next_motion(&self) -> bool {
        self.pending.unwrap_or(self.open)
    }

    /// A motion starts: a waiting switch takes effect. Returns whether
    /// material flows during it.
    pub fn start_motion(&mut self) -> bool {
        if let Some(on) = self.pending.take() {
            self.open = on;
        }
        self.open
    }

    /// Follows one canonical move from `from` (mm): switches, and motions
    /// that move the head (a zero-length move is no motion).
    pub fn apply(&mut self, from: [f64; 3], canon: &Canon) {
        match canon {
            Canon::Dispenser { on, timing } => self.command(*on, *timing),
            c if moves_head(from, c) => {
                self.start_motion();
            }
            _ => {}
        }
    }
}

/// Where a move ends, if it moves the head.
pub fn end_point(canon: &Canon) -> Option<[f64; 3]> {
    match canon {
        Canon::Rapid { to }
        | Canon::Line { to, .. }
        | Canon::Arc { to, .. }
        | Canon::ArcOffPlane { to, .. } => Some(*to),
        _ => None,
    }
}

/// Whether a move changes the head's position (arcs always do: an arc that
/// ends where it starts is a full circle).
pub fn moves_head(from: [f64; 3], canon: &Canon) -> bool {
    match canon {
        Canon::Rapid { to } | Canon::Line { to, .. } => *to != from,
        Canon::Arc { .. } | Canon::ArcOffPlane { .. } => true,
        _ => false,
    }
}

/// A stroke before cutting into chords: where it starts (mm) and its XY
/// feed moves (`Canon::Line` and `Canon::Arc`), all laid with the dispenser on.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonStroke {
    pub start: [f64; 3],
    pub moves: Vec<Move>,
    /// Each move's flow as a fraction of the profile's rate (`Canon::Flow`;
    /// 1 unless a PWM duty set it).
    pub flows: Vec<f64>,
}

/// Material laid with the head standing still in XY: during a dwell or a
/// feed move along Z alone.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonDot {
    pub at: [f64; 3],
    pub seconds: f64,
    pub pos: SourcePos,
    /// The flow as a fraction of the profile's rate (`Canon::Flow`).
    pub flow: f64,
}

/// What a program lays, in canonical moves.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Dispensing {
    pub strokes: Vec<CanonStroke>,
    pub dots: Vec<CanonDot>,
    /// Rapids that moved with the dispenser on: they lay material as feed
    /// moves at the machine's rapid speed (and are reported as warnings).
    pub rapids_with_dispenser_on: Vec<SourcePos>,
}

/// Groups canonical moves into strokes and dots. The head starts at the
/// origin (as LinuxCNC's interpreter assumes); the interpreter refuses a
/// dispensing move whose start no move has set. A rapid with the dispenser
/// on lays material like a feed move at the default rapid speed.
pub fn dispensing(moves: &[Move]) -> Dispensing {
    dispensing_with_rapid(moves, super::options::DEFAULT_RAPID_MM_PER_MIN)
}

/// `dispensing`, where a rapid with the dispenser on lays material like a
/// feed move at `rapid_mm_per_min` (spec: Import).
pub fn dispensing_with_rapid(moves: &[Move], rapid_mm_per_min: f64) -> Dispensing {
    let mut out = Dispensing::default();
    let mut valve = Valve::default();
    let mut at = [0.0; 3];
    let mut stroke: Option<CanonStroke> = None;
    // A pump axis moving with the next motion lays material as an open
    // dispenser does (docs/programs.md, Dispenser kinds: `axis`).
    let mut pump_moves = false;
    let mut flow = 1.0;
    fn finish(stroke: &mut Option<CanonStroke>, out: &mut Dispensing) {
        if let Some(s) = stroke.take().filter(|s| !s.moves.is_empty()) {
            out.strokes.push(s);
        }
    }
    for m in moves {
        match &m.canon {
            Canon::Flow { fraction } => flow = *fraction,
            Canon::Dispenser { on, timing } => {
                valve.command(*on, *timing);
                if !valve.is_open() {
                    finish(&mut stroke, &mut out);
                }
            }
            Canon::Dwell { seconds } => {
                if valve.is_open() && *seconds > 0.0 {
                    out.dots.push(CanonDot {
                        at,
                        seconds: *seconds,
                        pos: m.pos,
                        flow,
                    });
                }
            }
            Canon::Stop => {
                finish(&mut stroke, &mut out);
            }
            Canon::Pump {
                travel,
                alone: false,
                ..
            } => pump_moves = *travel >= 0.0,
            Canon::Pump {
                travel,
                alone: true,
                feed_per_min,
            } => {
                if *travel > 0.0 && *feed_per_min > 0.0 {
                    out.dots.push(CanonDot {
                        at,
                        seconds: travel / (feed_per_min / 60.0),
                        pos: m.pos,
                        flow,
                    });
                }
            }
            canon => {
                if !moves_head(at, canon) {
                    continue;
                }
                let open = valve.start_motion() || std::mem::take(&mut pump_moves);
                let to = end_point(canon).unwrap_or(at);
                let as_feed;
                let (canon, m) = match canon {
                    Canon::Rapid { to } if open => {
                        out.rapids_with_dispenser_on.push(m.pos);
                        as_feed = Move {
                            canon: Canon::Line {
                                to: *to,
                                feed_mm_per_min: rapid_mm_per_min,
                            },
                            pos: m.pos,
                        };
                        (&as_feed.canon, &as_feed)
                    }
                    _ => (canon, m),
                };
                match canon {
                    Canon::Line {
                        feed_mm_per_min, ..
                    } if open && to[0] == at[0] && to[1] == at[1] => {
                        let seconds = (to[2] - at[2]).abs() / (feed_mm_per_min / 60.0);
                        out.dots.push(CanonDot {
                            at,
                            seconds,
                            pos: m.pos,
                            flow,
                        });
                    }
                    Canon::Line { .. } | Canon::Arc { .. } if open => {
                        let s = stroke.get_or_insert_with(|| CanonStroke {
                            start: at,
                            moves: Vec::new(),
                            flows: Vec::new(),
                        });
                        s.moves.push(m.clone());
                        s.flows.push(flow);
                    }
                    _ => finish(&mut stroke, &mut out),
                }
                at = to;
                if !valve.is_open() && !open {
                    finish(&mut stroke, &mut out);
                }
            }
        }
    }
    finish(&mut stroke, &mut out);
    out
}

/// The strokes and dots as the model's `Path`: arcs cut into chords within
/// `chord_tolerance_mm`, each segment's amount the volume its move lays over
/// the XY length it covers (for a plain XY line `rate / feed`; a ramp or a
/// helix lays more per XY mm, and the chords of an arc share its volume).
pub fn to_path(d: &Dispensing, rate_mm3_per_s: f64, chord_tolerance_mm: f64) -> Path {
    let mut strokes = Vec::new();
    let mut lambdas = Vec::new();
    for s in &d.strokes {
        let mut points = vec![[s.start[0], s.start[1]]];
        let mut lambda = Vec::new();
        let mut from = s.start;
        for (m, flow) in s.moves.iter().zip(&s.flows) {
            let (to, feed, pieces, length_3d) = match &m.canon {
                Canon::Line {
                    to,
                    feed_mm_per_min,
                } => {
                    let xy = vec![[to[0], to[1]]];
                    let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
                    (
                        *to,
                        *feed_mm_per_min,
                        xy,
                        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
                    )
                }
                Canon::Arc {
                    to,
                    center,
                    clockwise,
                    turns,
                    feed_mm_per_min,
                } => {
                    let (a, b) = ([from[0], from[1]], [to[0], to[1]]);
                    let xy = arc::chords(a, b, *center, *clockwise, *turns, chord_tolerance_mm);
                    let plane = arc::plane_length(a, b, *center, *clockwise, *turns);
                    (*to, *feed_mm_per_min, xy, plane.hypot(to[2] - from[2]))
                }
                _ => continue,
            };
            let volume = rate_mm3_per_s * flow * length_3d / (feed / 60.0);
            let mut last = *points.last().unwrap_or(&[from[0], from[1]]);
            let start_index = points.len();
            let mut covered = 0.0;
            for p in pieces {
                let l = crate::geom::dist(last, p);
                if l > 0.0 {
                    covered += l;
                    points.push(p);
                    last = p;
                }
            }
            let per_mm = if covered > 0.0 { volume / covered } else { 0.0 };
            lambda.extend(std::iter::repeat_n(per_mm, points.len() - start_index));
            from = to;
        }
        if points.len() >= 2 {
            strokes.push(points);
            lambdas.push(lambda);
        }
    }
    let dots = d
        .dots
        .iter()
        .map(|dot| Dot {
            at: [dot.at[0], dot.at[1]],
            volume_mm3: rate_mm3_per_s * dot.flow * dot.seconds,
        })
        .collect();
    Path {
        strokes,
        amount_mm3: None,
        lambda_mm3_per_mm: Some(lambdas),
        dots,
        extra: Default::default(),
    }
}

/// A program read into a `Path`, and what the reader noticed.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    pub path: Path,
    pub moves: Vec<Move>,
    pub dispensing: Dispensing,
    pub summary: ReadSummary,
}

impl Import {
    /// Total volume the program lays (mm³): strokes and dots.
    pub fn volume_mm3(&self) -> f64 {
        let lambdas = self.path.lambda_mm3_per_mm.iter().flatten();
        let strokes: f64 = self
            .path
            .segment_lengths()
            .iter()
            .zip(lambdas)
            .map(|(ls, lam)| ls.iter().zip(lam).map(|(l, k)| l * k).sum::<f64>())
            .sum();
        strokes + self.path.dots.iter().map(|d| d.volume_mm3).sum::<f64>()
    }
}

/// Reads a program's text into a `Path` under `options`.
pub fn import_program(text: &[u8], options: &ReadOptions) -> Result<Import, GcodeError> {
    let program = interpret(text, options)?;
    let dispensing = dispensing_with_rapid(&program.moves, options.rapid_mm_per_min);
    let path = to_path(
        &dispensing,
        options.rate_mm3_per_s,
        options.chord_tolerance_mm,
    );
    Ok(Import {
        path,
        moves: program.moves,
        dispensing,
        summary: program.summary,
    })
}
