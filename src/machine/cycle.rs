//! Cycle time (`docs/programs.md` step 8), planned as a motion controller
//! does: consecutive feed moves blend through junction speeds from the
//! deviation model (and arcs are held to the controller's arc-speed law,
//! `sqrt(ratio·a·r)`), a backward and a
//! forward pass keep every speed change within `max_accel`, each move is a
//! trapezoid or a triangle; rapids (Z moves included) run rest to rest at
//! `rapid_feed`, dwells last their time.

use super::corners::{interior_angle, junction_speed};
use super::geometry::{arc_tangent, motion_points, unit};
use super::profile::Profile;
use crate::gcode::arc;
use crate::gcode::canon::{Canon, Timing};
use crate::geom::dist;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleTime {
    pub total_s: f64,
    /// Feed moves (dispensing).
    pub feed_s: f64,
    /// Rapids, including the moves down to and up from the part.
    pub rapid_s: f64,
    pub dwell_s: f64,
}

/// Time to run `len` mm entering at `v0` and leaving at `v1` (mm/s), never
/// faster than `vmax`, accelerating at `a`: a trapezoid when `vmax` is
/// reached, else a triangle. Assumes `|v1² − v0²| ≤ 2·a·len` (the passes
/// guarantee it).
pub fn move_time(len: f64, v0: f64, v1: f64, vmax: f64, a: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    let peak2 = (2.0 * a * len + v0 * v0 + v1 * v1) / 2.0;
    if peak2 <= vmax * vmax {
        let peak = peak2.sqrt();
        (2.0 * peak - v0 - v1) / a
    } else {
        let accel_len = (vmax * vmax - v0 * v0) / (2.0 * a);
        let decel_len = (vmax * vmax - v1 * v1) / (2.0 * a);
        (vmax - v0) / a + (vmax - v1) / a + (len - accel_len - decel_len) / vmax
    }
}

/// Time to cover the first `s` mm of a move of `len` mm planned as in
/// `move_time` (entering at `v0`, leaving at `v1`, at most `vmax`): what
/// the as-run path integrates piece by piece.
pub fn time_to(s: f64, len: f64, v0: f64, v1: f64, vmax: f64, a: f64) -> f64 {
    if len <= 0.0 || s <= 0.0 {
        return 0.0;
    }
    let s = s.min(len);
    let peak = ((2.0 * a * len + v0 * v0 + v1 * v1) / 2.0).sqrt().min(vmax);
    let accel_end = ((peak * peak - v0 * v0) / (2.0 * a)).clamp(0.0, len);
    let decel_start = (len - (peak * peak - v1 * v1) / (2.0 * a))
        .min(len)
        .max(accel_end);
    if s <= accel_end {
        return ((v0 * v0 + 2.0 * a * s).sqrt() - v0) / a;
    }
    let cruise_from = (peak - v0).max(0.0) / a;
    if s <= decel_start {
        return cruise_from + (s - accel_end) / peak;
    }
    let at = (peak * peak - 2.0 * a * (s - decel_start)).max(0.0).sqrt();
    cruise_from + (decel_start - accel_end) / peak + (peak - at) / a
}

/// A feed move as planned: its length, the speeds it enters and leaves
/// with, and the fastest it may run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planned {
    pub len: f64,
    pub v0: f64,
    pub v1: f64,
    pub cruise: f64,
}

impl Planned {
    pub fn time(&self, a: f64) -> f64 {
        move_time(self.len, self.v0, self.v1, self.cruise, a)
    }

    /// Time over `[s0, s1]` mm of the move.
    pub fn time_between(&self, s0: f64, s1: f64, a: f64) -> f64 {
        let t = |s| time_to(s, self.len, self.v0, self.v1, self.cruise, a);
        t(s1) - t(s0)
    }
}

/// A feed move reduced to what the planner needs.
struct Piece {
    index: usize,
    len: f64,
    cruise: f64,
    arrive: Option<[f64; 2]>,
    leave: Option<[f64; 2]>,
}

/// The planned speeds of every feed move (`None` for the other moves), as
/// a motion controller blends them: junction speeds from the deviation
/// model, arcs capped by the controller's arc-speed law, a backward and a
/// forward pass keeping every change within `max_accel`, at rest at the
/// ends of each chain (rapids, dwells, immediate switches and stops break
/// the chain). The moves start at `plan::START`.
pub fn plan_speeds(moves: &[Canon], profile: &Profile) -> Vec<Option<Planned>> {
    let a = profile.motion.max_accel_mm_per_s2;
    let arc_a = profile.arc_accel_mm_per_s2();
    let delta = profile.motion.junction_deviation_mm;
    let mut out = vec![None; moves.len()];
    let mut at = super::plan::START;
    let mut chain: Vec<Piece> = Vec::new();
    for (index, canon) in moves.iter().enumerate() {
        match *canon {
            Canon::Line {
                to,
                feed_mm_per_min,
            } => {
                let d = [to[0] - at[0], to[1] - at[1], to[2] - at[2]];
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let dir = unit([d[0], d[1]]);
                if len > 1e-12 {
                    chain.push(Piece {
                        index,
                        len,
                        cruise: feed_mm_per_min / 60.0,
                        arrive: dir,
                        leave: dir,
                    });
                }
                at = to;
            }
            Canon::Arc {
                to,
                center,
                clockwise,
                turns,
                feed_mm_per_min,
            } => {
                let from = [at[0], at[1]];
                let r = dist(from, center);
                let len = arc::plane_length(from, [to[0], to[1]], center, clockwise, turns)
                    .hypot(to[2] - at[2]);
                // The controller's arc-speed law (docs/programs.md, safe start).
                let cruise = (feed_mm_per_min / 60.0).min((arc_a * r).sqrt());
                if len > 1e-12 {
                    chain.push(Piece {
                        index,
                        len,
                        cruise,
                        arrive: arc_tangent(from, center, clockwise),
                        leave: arc_tangent([to[0], to[1]], center, clockwise),
                    });
                }
                at = to;
            }
            Canon::ArcOffPlane {
                to,
                feed_mm_per_min,
                ..
            } => {
                // Outside the XY plane: no tangent to blend with, so it runs
                // from rest to rest, its length from its chords.
                let mut from = at;
                let mut len = 0.0;
                for p in motion_points(at, canon, 0.001).unwrap_or_default() {
                    len += ((p[0] - from[0]).powi(2)
                        + (p[1] - from[1]).powi(2)
                        + (p[2] - from[2]).powi(2))
                    .sqrt();
                    from = p;
                }
                flush(&mut chain, &mut out, a, delta);
                if len > 1e-12 {
                    chain.push(Piece {
                        index,
                        len,
                        cruise: feed_mm_per_min / 60.0,
                        arrive: None,
                        leave: None,
                    });
                }
                flush(&mut chain, &mut out, a, delta);
                at = to;
            }
            // A synchronised switch rides along with the motion, and a
            // setpoint or the pump words of the next move do not stop it.
            Canon::Dispenser {
                timing: Timing::NextMotion,
                ..
            }
            | Canon::Setpoint { .. }
            | Canon::Flow { .. }
            | Canon::Pump { alone: false, .. } => {}
            Canon::Rapid { to } => {
                flush(&mut chain, &mut out, a, delta);
                at = to;
            }
            Canon::Dwell { .. }
            | Canon::Pump { alone: true, .. }
            | Canon::Dispenser {
                timing: Timing::Immediate,
                ..
            }
            | Canon::Stop => flush(&mut chain, &mut out, a, delta),
        }
    }
    flush(&mut chain, &mut out, a, delta);
    out
}

/// Plans a chain of blended feed moves that starts and ends at rest.
fn flush(chain: &mut Vec<Piece>, out: &mut [Option<Planned>], a: f64, delta: f64) {
    let n = chain.len();
    if n == 0 {
        return;
    }
    // junction[k]: speed between piece k-1 and piece k; at rest at both ends.
    let mut junction = vec![0.0; n + 1];
    for k in 1..n {
        let (prev, next) = (&chain[k - 1], &chain[k]);
        let vj = match (prev.leave, next.arrive) {
            (Some(l), Some(r)) => junction_speed(interior_angle(l, r), a, delta),
            _ => 0.0,
        };
        junction[k] = vj.min(prev.cruise).min(next.cruise);
    }
    for k in (0..n).rev() {
        junction[k] = junction[k].min((junction[k + 1].powi(2) + 2.0 * a * chain[k].len).sqrt());
    }
    for k in 1..=n {
        junction[k] =
            junction[k].min((junction[k - 1].powi(2) + 2.0 * a * chain[k - 1].len).sqrt());
    }
    for (k, p) in chain.iter().enumerate() {
        out[p.index] = Some(Planned {
            len: p.len,
            v0: junction[k],
            v1: junction[k + 1],
            cruise: p.cruise,
        });
    }
    chain.clear();
}

/// The time of `moves` from move `from_move` on (the moves before it start
/// from an unknown position).
pub fn cycle_time(moves: &[Canon], profile: &Profile, from_move: usize) -> CycleTime {
    let a = profile.motion.max_accel_mm_per_s2;
    let rapid = profile.motion.rapid_feed_mm_per_min / 60.0;
    let speeds = plan_speeds(moves, profile);
    let mut t = CycleTime {
        total_s: 0.0,
        feed_s: 0.0,
        rapid_s: 0.0,
        dwell_s: 0.0,
    };
    let mut at = super::plan::START;
    for (i, canon) in moves.iter().enumerate() {
        let counted = i >= from_move;
        if let (Some(p), true) = (&speeds[i], counted) {
            t.feed_s += p.time(a);
        }
        match *canon {
            Canon::Rapid { to } if counted => {
                let len = dist3(at, to);
                t.rapid_s += move_time(len, 0.0, 0.0, rapid, a);
            }
            Canon::Dwell { seconds } if counted => t.dwell_s += seconds,
            Canon::Pump {
                travel,
                alone: true,
                feed_per_min,
            } if counted && feed_per_min > 0.0 => t.dwell_s += travel.abs() / (feed_per_min / 60.0),
            _ => {}
        }
        at = crate::gcode::import::end_point(canon).unwrap_or(at);
    }
    t.total_s = t.feed_s + t.rapid_s + t.dwell_s;
    t
}

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn trapezoid_and_triangle() {
        // 100 mm at 50 mm/s, a = 1500: 2·(50/1500) + (100 − 2·50²/3000)/50.
        assert_relative_eq!(
            move_time(100.0, 0.0, 0.0, 50.0, 1500.0),
            2.0 / 30.0 + (100.0 - 5.0 / 3.0) / 50.0
        );
        // 1 mm never reaches 50 mm/s: peak sqrt(1500) = 38.73 mm/s, t = 2·38.73/1500.
        assert_relative_eq!(
            move_time(1.0, 0.0, 0.0, 50.0, 1500.0),
            2.0 * 1500f64.sqrt() / 1500.0
        );
    }

    fn chain_of(points: &[[f64; 2]]) -> Vec<Canon> {
        let mut moves = vec![Canon::Rapid {
            to: [points[0][0], points[0][1], 0.0],
        }];
        moves.extend(points[1..].iter().map(|p| Canon::Line {
            to: [p[0], p[1], 0.0],
            feed_mm_per_min: 3000.0,
        }));
        moves
    }

    #[test]
    fn a_right_angle_costs_its_slowdown_and_a_straight_line_blends() {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/linuxcnc-gantry.toml"),
        )
        .unwrap();
        let p = Profile::from_toml_str(&text, "gantry").unwrap();
        // Two 10 mm legs at 50 mm/s, a = 1500, δ = 0.02: the corner's junction
        // speed is 8.5104 mm/s; each leg accelerates from (decelerates to) it.
        let corner = cycle_time(&chain_of(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), &p, 1);
        let vj = 8.510_423_f64;
        let leg = 50.0 / 1500.0
            + (50.0 - vj) / 1500.0
            + (10.0 - 2500.0 / 3000.0 - (2500.0 - vj * vj) / 3000.0) / 50.0;
        assert_relative_eq!(corner.feed_s, 2.0 * leg, epsilon = 1e-6);
        // Straight on through the middle vertex: the same as one 20 mm move.
        let straight = cycle_time(&chain_of(&[[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]]), &p, 1);
        assert_relative_eq!(
            straight.feed_s,
            move_time(20.0, 0.0, 0.0, 50.0, 1500.0),
            epsilon = 1e-12
        );
        assert!(corner.feed_s > straight.feed_s);
    }

    #[test]
    fn rapids_and_dwells_add_up() {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("machines/linuxcnc-gantry.toml"),
        )
        .unwrap();
        let p = Profile::from_toml_str(&text, "gantry").unwrap();
        let moves = [
            Canon::Rapid {
                to: [0.0, 0.0, 10.0],
            },
            Canon::Rapid {
                to: [100.0, 0.0, 10.0],
            },
            Canon::Dwell { seconds: 0.25 },
        ];
        let t = cycle_time(&moves, &p, 1);
        // 100 mm at 20000/60 mm/s with a = 1500.
        assert_relative_eq!(
            t.rapid_s,
            move_time(100.0, 0.0, 0.0, 20000.0 / 60.0, 1500.0)
        );
        assert_relative_eq!(t.total_s, t.rapid_s + 0.25);
    }
}
