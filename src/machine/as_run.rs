//! The as-run path (`docs/programs.md`, "Dispenser kinds and the as-run
//! path"): what the machine actually lays, in the model's own format, from
//! the canonical moves of a program. Export calls it on the moves it means
//! the text to make, `check` and `import` on the moves read back from the
//! text, and the optimizer may score candidates by it; so what the optimizer
//! sees, what `check` reports and what the machine lays are one thing.
//!
//! Per dispensing move, the planned speed `v(s)` (`cycle::plan_speeds`:
//! junctions, arc-speed law, acceleration ramps) is integrated over pieces
//! of at most `piece_mm` along the move: `λ_k = rate · Δt_k / ℓ_k` for a
//! pump whose bead follows the speed (`valve`, `analog`), the move's own
//! volume over its length for an `axis` pump, `rate / F` for a setpoint the
//! controller scales with the speed (grbl `M4`). Dwells with the pump
//! running, and pump-axis moves with the head standing still, are dots.

use super::cycle::{Planned, plan_speeds};
use super::plan::START;
use super::profile::{Kind, Profile};
use crate::gcode::arc;
use crate::gcode::canon::Canon;
use crate::gcode::import::{Valve, end_point, moves_head};
use crate::geom::{Point, dist};
use crate::path::{Dot, Path};

/// What the machine lays: the path (product coordinates) and its volumes.
#[derive(Debug, Clone, PartialEq)]
pub struct AsRun {
    pub path: Path,
    /// Laid along the strokes, mm³.
    pub bead_mm3: f64,
    /// Laid standing still (pre-/post-flow), mm³.
    pub dots_mm3: f64,
}

impl AsRun {
    pub fn total_mm3(&self) -> f64 {
        self.bead_mm3 + self.dots_mm3
    }
}

/// A program whose material cannot be told from its moves.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("move {index}: {message}")]
pub struct AsRunError {
    /// Index of the canonical move.
    pub index: usize,
    pub message: String,
}

/// One piece of the as-run path with the planned speed over it: what the
/// report plots against the length along the path. The pieces and their
/// `λ` are the as-run path's own, in its order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSample {
    /// Length along the as-run path's strokes (their chords, travel left
    /// out) to where the piece starts, mm.
    pub start_mm: f64,
    pub length_mm: f64,
    /// Mean planned speed over the piece: its length over its time, mm/s.
    pub speed_mm_per_s: f64,
    pub lambda_mm3_per_mm: f64,
    /// The as-run path's stroke the piece belongs to (from 0).
    pub stroke: usize,
}

/// The as-run path of `moves` (machine coordinates, starting at
/// `plan::START`) under `profile`, cut into pieces of at most `piece_mm`
/// (the spec's `cell/4`).
pub fn as_run(moves: &[Canon], profile: &Profile, piece_mm: f64) -> Result<AsRun, AsRunError> {
    let mut out = Builder::default();
    lay_moves(moves, profile, piece_mm, &mut out)?;
    Ok(out.into_as_run(profile))
}

/// [`as_run`], and what each of `moves` lays (mm³, one entry per move):
/// the export sums it per stroke to give each stroke its own amount
/// (`docs/programs.md`, Dispenser kinds: per-stroke amounts).
pub fn as_run_by_move(
    moves: &[Canon],
    profile: &Profile,
    piece_mm: f64,
) -> Result<(AsRun, Vec<f64>), AsRunError> {
    let mut out = Builder {
        by_move: Some(vec![0.0; moves.len()]),
        ..Builder::default()
    };
    lay_moves(moves, profile, piece_mm, &mut out)?;
    let by_move = out.by_move.take().unwrap_or_default();
    Ok((out.into_as_run(profile), by_move))
}

/// What [`as_run`] lays, without its path: the total (mm³) and, with
/// `by_move`, what each of `moves` lays. A flowing move's volume is taken
/// whole (its rate times its planned time), not piece by piece, so this
/// costs a fraction of `as_run`: the export's amount search
/// (`export::solve`) tries several feeds with it and builds the path once,
/// for the feed it keeps. Equal to `as_run`'s volumes up to rounding.
pub fn laid_mm3(
    moves: &[Canon],
    profile: &Profile,
    by_move: bool,
) -> Result<(f64, Vec<f64>), AsRunError> {
    let mut out = Builder {
        by_move: by_move.then(|| vec![0.0; moves.len()]),
        totals_only: true,
        ..Builder::default()
    };
    // The piece length plays no part when moves are taken whole.
    lay_moves(moves, profile, f64::INFINITY, &mut out)?;
    Ok((
        out.bead_mm3 + out.dots_mm3,
        out.by_move.take().unwrap_or_default(),
    ))
}

/// The pieces of [`as_run`]'s path with their planned speeds. Made apart
/// from `as_run`, once for a chosen path, so that the optimizer's
/// evaluations do not pay for the speeds.
pub fn speed_profile(
    moves: &[Canon],
    profile: &Profile,
    piece_mm: f64,
) -> Result<Vec<RunSample>, AsRunError> {
    let mut out = Builder {
        samples: Some(Vec::new()),
        ..Builder::default()
    };
    lay_moves(moves, profile, piece_mm, &mut out)?;
    Ok(out.samples.unwrap_or_default())
}

fn lay_moves(
    moves: &[Canon],
    profile: &Profile,
    piece_mm: f64,
    out: &mut Builder,
) -> Result<(), AsRunError> {
    let speeds = plan_speeds(moves, profile);
    let accel = profile.motion.max_accel_mm_per_s2;
    let d = &profile.dispenser;
    let follows_speed = d.analog.as_ref().is_some_and(|a| a.follows_speed);
    let mm3_per_unit = d.axis.as_ref().map_or(0.0, |a| a.mm3_per_unit);
    let mut rate = match d.kind {
        Kind::Valve => Some(d.rate_mm3_per_s),
        Kind::Analog | Kind::Axis => None,
    };
    let mut valve = Valve::default();
    let mut at = START;
    // An axis pump's volume for the next motion (its words ride with it).
    let mut pending: Option<f64> = None;
    let err = |index: usize, message: String| AsRunError { index, message };
    let rate_now = |rate: Option<f64>, index: usize| {
        rate.ok_or_else(|| {
            err(
                index,
                "the dispenser runs before any setpoint was commanded".into(),
            )
        })
    };
    for (index, canon) in moves.iter().enumerate() {
        out.index = index;
        match *canon {
            Canon::Setpoint { value } => {
                if let Some(analog) = &d.analog {
                    rate = Some(analog.rate(value));
                }
            }
            // A valve's PWM duty (docs/programs.md, Import: `M106 S128`).
            Canon::Flow { fraction } => {
                if d.kind == Kind::Valve {
                    rate = Some(d.rate_mm3_per_s * fraction);
                }
            }
            Canon::Dispenser { on, timing } => {
                valve.command(on, timing);
                if !valve.is_open() && d.kind != Kind::Axis {
                    out.finish();
                }
            }
            Canon::Dwell { seconds } => {
                if valve.is_open() && d.kind != Kind::Axis && !follows_speed && seconds > 0.0 {
                    out.dot(at, rate_now(rate, index)? * seconds);
                }
            }
            Canon::Pump { travel, alone, .. } => {
                if travel < 0.0 {
                    return Err(err(
                        index,
                        format!(
                            "the pump axis runs backwards ({travel} units): where that material \
                             goes is unknown"
                        ),
                    ));
                }
                if alone {
                    if travel > 0.0 {
                        out.dot(at, travel * mm3_per_unit);
                    }
                } else {
                    pending = Some(travel * mm3_per_unit);
                }
            }
            Canon::Stop => out.finish(),
            ref motion => {
                if !moves_head(at, motion) {
                    continue;
                }
                let open = valve.start_motion();
                let to = end_point(motion).unwrap_or(at);
                let flows = match d.kind {
                    Kind::Axis => pending.is_some(),
                    _ => open,
                };
                let planned = speeds[index];
                let xy_moves = to[0] != at[0] || to[1] != at[1];
                match (motion, planned) {
                    (Canon::Line { .. } | Canon::Arc { .. }, Some(p)) if flows && !xy_moves => {
                        let volume = match d.kind {
                            Kind::Axis => pending.unwrap_or(0.0),
                            _ if follows_speed => 0.0,
                            _ => rate_now(rate, index)? * p.time(accel),
                        };
                        out.dot(at, volume);
                    }
                    (
                        Canon::Line {
                            feed_mm_per_min, ..
                        }
                        | Canon::Arc {
                            feed_mm_per_min, ..
                        },
                        Some(p),
                    ) if flows => {
                        let bead = match d.kind {
                            Kind::Axis => Bead::Volume(pending.unwrap_or(0.0)),
                            _ if follows_speed => {
                                Bead::PerMm(rate_now(rate, index)? / (feed_mm_per_min / 60.0))
                            }
                            _ => Bead::Rate(rate_now(rate, index)?),
                        };
                        out.lay(at, motion, &p, bead, accel, piece_mm);
                    }
                    _ => out.finish(),
                }
                pending = None;
                at = to;
                if d.kind != Kind::Axis && !valve.is_open() {
                    out.finish();
                }
            }
        }
    }
    out.finish();
    Ok(())
}

/// How a move's material is laid along it.
#[derive(Debug, Clone, Copy)]
enum Bead {
    /// The pump runs at this rate (mm³/s): the bead follows the speed.
    Rate(f64),
    /// A constant amount per mm.
    PerMm(f64),
    /// The move's whole volume, spread evenly over its length.
    Volume(f64),
}

#[derive(Default)]
struct Builder {
    strokes: Vec<Vec<Point>>,
    lambdas: Vec<Vec<f64>>,
    dots: Vec<Dot>,
    /// The stroke being laid: points in machine XY, amounts per segment.
    points: Vec<Point>,
    lambda: Vec<f64>,
    bead_mm3: f64,
    dots_mm3: f64,
    /// `Some` to record each piece's planned speed ([`speed_profile`]).
    samples: Option<Vec<RunSample>>,
    /// Length laid so far, mm (kept only with `samples`).
    laid_mm: f64,
    /// `Some` to add up what each move lays ([`as_run_by_move`]).
    by_move: Option<Vec<f64>>,
    /// The move being laid.
    index: usize,
    /// Only the volumes ([`laid_mm3`]): no points, each move laid whole.
    totals_only: bool,
}

impl Builder {
    fn finish(&mut self) {
        if self.points.len() >= 2 {
            self.strokes.push(std::mem::take(&mut self.points));
            self.lambdas.push(std::mem::take(&mut self.lambda));
        }
        self.points.clear();
        self.lambda.clear();
    }

    fn dot(&mut self, at: [f64; 3], volume: f64) {
        if volume > 0.0 {
            self.dots.push(Dot {
                at: [at[0], at[1]],
                volume_mm3: volume,
            });
            self.dots_mm3 += volume;
            self.count(volume);
        }
    }

    fn count(&mut self, volume: f64) {
        if let Some(slot) = self.by_move.as_mut().and_then(|v| v.get_mut(self.index)) {
            *slot += volume;
        }
    }

    /// Lays one feed move from `from` in pieces of at most `piece_mm`.
    fn lay(
        &mut self,
        from: [f64; 3],
        motion: &Canon,
        planned: &Planned,
        bead: Bead,
        accel: f64,
        piece_mm: f64,
    ) {
        let start = [from[0], from[1]];
        if self.totals_only {
            let volume = match (bead, motion) {
                // The pieces' times telescope to this (`time_to`, not
                // `move_time`, whose rounding differs where the head stops).
                (Bead::Rate(rate), _) => rate * planned.time_between(0.0, planned.len, accel),
                (Bead::PerMm(per_mm), &Canon::Line { to, .. }) => {
                    per_mm * dist(start, [to[0], to[1]])
                }
                (
                    Bead::PerMm(per_mm),
                    &Canon::Arc {
                        to,
                        center,
                        clockwise,
                        turns,
                        ..
                    },
                ) => per_mm * arc::plane_length(start, [to[0], to[1]], center, clockwise, turns),
                (Bead::Volume(v), Canon::Line { .. } | Canon::Arc { .. }) => v,
                _ => return,
            };
            self.bead_mm3 += volume;
            self.count(volume);
            return;
        }
        if self.points.is_empty() {
            self.points.push(start);
        }
        let (xy_len, point_at): (f64, Box<dyn Fn(f64) -> Point>) = match *motion {
            Canon::Arc {
                to,
                center,
                clockwise,
                turns,
                ..
            } => {
                let end = [to[0], to[1]];
                let angle = arc::sweep(start, end, center, clockwise, turns);
                let r0 = dist(start, center);
                let r1 = dist(end, center);
                let a0 = (start[1] - center[1]).atan2(start[0] - center[0]);
                let sign = if clockwise { -1.0 } else { 1.0 };
                (
                    arc::plane_length(start, end, center, clockwise, turns),
                    Box::new(move |t: f64| {
                        if t >= 1.0 {
                            return end;
                        }
                        let a = a0 + sign * angle * t;
                        let r = r0 + (r1 - r0) * t;
                        [center[0] + r * a.cos(), center[1] + r * a.sin()]
                    }),
                )
            }
            Canon::Line { to, .. } => {
                let end = [to[0], to[1]];
                (
                    dist(start, end),
                    Box::new(move |t: f64| {
                        if t >= 1.0 {
                            end
                        } else {
                            [
                                start[0] + (end[0] - start[0]) * t,
                                start[1] + (end[1] - start[1]) * t,
                            ]
                        }
                    }),
                )
            }
            _ => return,
        };
        // Arcs also keep the importer's chord tolerance (0.01 mm).
        let n_len = (xy_len / piece_mm).ceil();
        let n_arc = chords_needed(from, motion);
        let n = n_len.max(n_arc).clamp(1.0, 1e6) as usize;
        let mut last = start;
        for k in 0..n {
            let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            let p = point_at(t1);
            let chord = dist(last, p);
            if chord <= 0.0 {
                continue;
            }
            let time = || planned.time_between(t0 * planned.len, t1 * planned.len, accel);
            let volume = match bead {
                Bead::Rate(rate) => rate * time(),
                Bead::PerMm(per_mm) => per_mm * xy_len * (t1 - t0),
                Bead::Volume(v) => v * (t1 - t0),
            };
            if let Some(samples) = &mut self.samples {
                samples.push(RunSample {
                    start_mm: self.laid_mm,
                    length_mm: chord,
                    speed_mm_per_s: xy_len * (t1 - t0) / time(),
                    lambda_mm3_per_mm: volume / chord,
                    stroke: self.strokes.len(),
                });
                self.laid_mm += chord;
            }
            self.points.push(p);
            self.lambda.push(volume / chord);
            self.bead_mm3 += volume;
            self.count(volume);
            last = p;
        }
    }

    fn into_as_run(self, profile: &Profile) -> AsRun {
        let product = |p: Point| profile.to_product(p);
        let strokes: Vec<Vec<Point>> = self
            .strokes
            .iter()
            .map(|s| s.iter().map(|p| product(*p)).collect())
            .collect();
        let dots = self
            .dots
            .iter()
            .map(|d| Dot {
                at: product(d.at),
                volume_mm3: d.volume_mm3,
            })
            .collect();
        let mut path = Path::from_strokes(strokes);
        path.lambda_mm3_per_mm = Some(self.lambdas);
        path.dots = dots;
        path.amount_mm3 = Some(self.bead_mm3 + self.dots_mm3);
        AsRun {
            path,
            bead_mm3: self.bead_mm3,
            dots_mm3: self.dots_mm3,
        }
    }
}

/// Chords an arc needs to stay within the importer's 0.01 mm of it.
fn chords_needed(from: [f64; 3], motion: &Canon) -> f64 {
    match *motion {
        Canon::Arc {
            to,
            center,
            clockwise,
            turns,
            ..
        } => arc::chords(
            [from[0], from[1]],
            [to[0], to[1]],
            center,
            clockwise,
            turns,
            super::export::CHORD_TOLERANCE_MM,
        )
        .len() as f64,
        _ => 1.0,
    }
}
