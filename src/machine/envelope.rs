//! The work envelope (`docs/programs.md` step 4): every point the program
//! reaches, safe heights and the extents of arcs included, must lie inside
//! the machine's travel.

use super::geometry::{arc_bounds, motion_points};
use super::plan::walk;
use super::profile::Envelope;
use crate::gcode::canon::Canon;
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeViolation {
    pub move_index: usize,
    pub at: String,
    pub axis: char,
    /// The farthest the move reaches on that axis, machine coordinates.
    pub value_mm: f64,
    pub range_mm: [f64; 2],
}

impl std::fmt::Display for EnvelopeViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: reaches {} = {:.3} mm, outside the envelope {} = [{}, {}]",
            self.at, self.axis, self.value_mm, self.axis, self.range_mm[0], self.range_mm[1]
        )
    }
}

/// Every move that leaves the envelope, once per axis. The first
/// `unknown_xy_moves` moves start from wherever the head happens to be (the
/// program's opening lift), so only their Z is judged.
pub fn check_envelope(
    moves: &[Canon],
    envelope: &Envelope,
    unknown_xy_moves: usize,
    describe: &dyn Fn(usize) -> String,
) -> Vec<EnvelopeViolation> {
    let mut out = Vec::new();
    for step in walk(moves, super::plan::START) {
        let (lo, hi) = match *step.canon {
            Canon::Rapid { to } | Canon::Line { to, .. } => (to, to),
            Canon::Arc {
                to,
                center,
                clockwise,
                turns,
                ..
            } => {
                let [lo, hi] = arc_bounds(
                    [step.from[0], step.from[1]],
                    [to[0], to[1]],
                    center,
                    clockwise,
                    turns,
                );
                (
                    [lo[0], lo[1], to[2].min(step.from[2])],
                    [hi[0], hi[1], to[2].max(step.from[2])],
                )
            }
            _ => {
                // Arcs outside the XY plane: the extremes of their chords
                // (within 1 µm of the arc's own).
                let Some(points) = motion_points(step.from, step.canon, 0.001) else {
                    continue;
                };
                points.iter().fold((step.from, step.from), |(lo, hi), p| {
                    (
                        [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                        [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
                    )
                })
            }
        };
        let first_axis = if step.index < unknown_xy_moves { 2 } else { 0 };
        for axis in first_axis..3 {
            let [min, max] = envelope.axis(axis);
            let worst = if lo[axis] < min - 1e-9 {
                Some(lo[axis])
            } else if hi[axis] > max + 1e-9 {
                Some(hi[axis])
            } else {
                None
            };
            if let Some(value_mm) = worst {
                out.push(EnvelopeViolation {
                    move_index: step.index,
                    at: describe(step.index),
                    axis: ['X', 'Y', 'Z'][axis],
                    value_mm,
                    range_mm: [min, max],
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arc_that_bulges_past_the_edge_is_caught_at_its_extreme() {
        let env = Envelope {
            x: [0.0, 100.0],
            y: [0.0, 100.0],
            z: [0.0, 50.0],
        };
        // Radius 5 around (97, 55), from (97, 50) to (97, 60) counter-clockwise:
        // its ends are inside but it reaches x = 102.
        let moves = [
            Canon::Rapid {
                to: [97.0, 50.0, 10.0],
            },
            Canon::Arc {
                to: [97.0, 60.0, 10.0],
                center: [97.0, 55.0],
                clockwise: false,
                turns: 0,
                feed_mm_per_min: 600.0,
            },
        ];
        let v = check_envelope(&moves, &env, 0, &|i| format!("move {i}"));
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].move_index, v[0].axis), (1, 'X'));
        assert!((v[0].value_mm - 102.0).abs() < 1e-9);
        // The same arc clockwise bulges to x = 92: inside.
        let cw = [
            moves[0].clone(),
            Canon::Arc {
                to: [97.0, 60.0, 10.0],
                center: [97.0, 55.0],
                clockwise: true,
                turns: 0,
                feed_mm_per_min: 600.0,
            },
        ];
        assert!(check_envelope(&cw, &env, 0, &|i| format!("move {i}")).is_empty());
    }

    #[test]
    fn the_opening_lift_is_judged_by_its_height_only() {
        let env = Envelope {
            x: [10.0, 100.0],
            y: [10.0, 100.0],
            z: [0.0, 50.0],
        };
        let lift = [Canon::Rapid {
            to: [0.0, 0.0, 60.0],
        }];
        let v = check_envelope(&lift, &env, 1, &|_| "lift".into());
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].axis, v[0].value_mm), ('Z', 60.0));
    }
}
