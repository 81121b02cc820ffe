//! Corners (`docs/programs.md` step 3). A controller takes a corner at the
//! junction speed of the grbl/Marlin deviation model; with a constant pump
//! rate a slower head lays more material there. Corners too slow for the
//! profile are violations, or, with `--round-corners`, are replaced by
//! tangent arcs the head can run at full feed.

use super::geometry::{Element, Origin, RunElement, RunStroke, unit};
use crate::geom::{Point, dist};
use crate::path::Stroke;
use serde::Serialize;

/// Junction speed (mm/s) at a corner of interior angle `theta` (rad):
/// `sqrt(a·δ·sin(θ/2)/(1 − sin(θ/2)))`; infinite on a straight line.
pub fn junction_speed(theta_rad: f64, accel_mm_per_s2: f64, deviation_mm: f64) -> f64 {
    let s = (theta_rad / 2.0).sin();
    if s >= 1.0 - 1e-12 {
        f64::INFINITY
    } else {
        (accel_mm_per_s2 * deviation_mm * s / (1.0 - s)).sqrt()
    }
}

/// Interior angle (rad, 0 = reversal, π = straight on) between the
/// direction arriving at a junction and the one leaving it.
pub fn interior_angle(arrive: [f64; 2], leave: [f64; 2]) -> f64 {
    let cos_turn = (arrive[0] * leave[0] + arrive[1] * leave[1]).clamp(-1.0, 1.0);
    std::f64::consts::PI - cos_turn.acos()
}

/// A vertex where the head would slow below the profile's ratio.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlowCorner {
    pub stroke: usize,
    pub vertex: usize,
    /// Product coordinates, as in path.json.
    pub at: Point,
    pub interior_angle_deg: f64,
    pub junction_speed_mm_per_s: f64,
    /// `v_j / v`.
    pub speed_ratio: f64,
    /// `v / v_j`: about how many times the material lands there; `None`
    /// when the head stops (a reversal).
    pub over_deposit: Option<f64>,
}

impl std::fmt::Display for SlowCorner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "corner strokes[{}][{}] at ({:.3}, {:.3}): interior angle {:.1}°, junction speed {:.2} mm/s = {:.2} of the feed, ",
            self.stroke,
            self.vertex,
            self.at[0],
            self.at[1],
            self.interior_angle_deg,
            self.junction_speed_mm_per_s,
            self.speed_ratio
        )?;
        match self.over_deposit {
            Some(x) => write!(f, "lays about {x:.1}× the material"),
            None => write!(
                f,
                "the head stops there (a reversal) and the pump keeps running"
            ),
        }
    }
}

/// The speed of stroke `s` among `speeds_mm_per_s` (one per stroke; the
/// last serves any stroke past the list, so one speed serves all).
fn speed_of(speeds_mm_per_s: &[f64], s: usize) -> f64 {
    speeds_mm_per_s
        .get(s)
        .or(speeds_mm_per_s.last())
        .copied()
        .unwrap_or(f64::NAN)
}

/// Every interior vertex of every stroke whose junction speed is below
/// `min_ratio·v` (spec step 3), `v` the stroke's own feed speed
/// (`speeds_mm_per_s`, one per stroke: docs/programs.md, Dispenser kinds,
/// per-stroke amounts). Vertices next to a zero-length segment have no
/// angle; the segment check reports them.
pub fn slow_corners(
    strokes: &[Stroke],
    speeds_mm_per_s: &[f64],
    accel_mm_per_s2: f64,
    deviation_mm: f64,
    min_ratio: f64,
) -> Vec<SlowCorner> {
    let mut out = Vec::new();
    for (stroke, points) in strokes.iter().enumerate() {
        let speed_mm_per_s = speed_of(speeds_mm_per_s, stroke);
        for vertex in 1..points.len().saturating_sub(1) {
            let (a, p, b) = (points[vertex - 1], points[vertex], points[vertex + 1]);
            let (Some(arrive), Some(leave)) = (
                unit([p[0] - a[0], p[1] - a[1]]),
                unit([b[0] - p[0], b[1] - p[1]]),
            ) else {
                continue;
            };
            let theta = interior_angle(arrive, leave);
            let vj = junction_speed(theta, accel_mm_per_s2, deviation_mm).min(speed_mm_per_s);
            let ratio = vj / speed_mm_per_s;
            if ratio < min_ratio {
                out.push(SlowCorner {
                    stroke,
                    vertex,
                    at: p,
                    interior_angle_deg: theta.to_degrees(),
                    junction_speed_mm_per_s: vj,
                    speed_ratio: ratio,
                    over_deposit: (vj > 0.0).then(|| speed_mm_per_s / vj),
                });
            }
        }
    }
    out
}

/// A corner replaced by an arc.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoundedCorner {
    pub stroke: usize,
    pub vertex: usize,
    pub radius_mm: f64,
    /// How far from the vertex the arc leaves each segment.
    pub setback_mm: f64,
}

/// A slow corner that could not be rounded, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnroundedCorner {
    pub corner: SlowCorner,
    pub reason: String,
}

/// The result of `round_corners`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rounding {
    pub strokes: Vec<RunStroke>,
    pub rounded: Vec<RoundedCorner>,
    pub unrounded: Vec<UnroundedCorner>,
}

/// Replaces each slow corner by a tangent arc of radius `≥ v²/a`, `v` its
/// stroke's own speed in `speeds_mm_per_s` (so the head keeps the feed
/// through it) that fits inside half of each
/// neighbouring segment (spec step 3). The arc is at least `min_segment_mm`
/// long too: a larger radius only lets the head go faster, and an arc
/// shorter than the shortest move the controller runs well would fail the
/// segment check it was made to pass. Stitch points are kept: the path must
/// pass through them exactly. `min_segment_mm`: where two arcs would leave
/// less than this of the segment between them, both grow to meet in its
/// middle instead of leaving a sliver the controller cannot run.
pub fn round_corners(
    strokes: &[Stroke],
    slow: &[SlowCorner],
    speeds_mm_per_s: &[f64],
    accel_mm_per_s2: f64,
    keep: &[Point],
    min_segment_mm: f64,
) -> Rounding {
    let mut rounded = Vec::new();
    let mut unrounded = Vec::new();
    let mut out = Vec::new();
    for (s, points) in strokes.iter().enumerate() {
        let speed_mm_per_s = speed_of(speeds_mm_per_s, s);
        let min_radius = speed_mm_per_s * speed_mm_per_s / accel_mm_per_s2;
        let n = points.len();
        // setback[k]: tangent distance of the arc at vertex k, 0 if sharp.
        let mut setback = vec![0.0; n];
        let mut half_turn = vec![0.0; n];
        for corner in slow.iter().filter(|c| c.stroke == s) {
            let k = corner.vertex;
            let turn = std::f64::consts::PI - corner.interior_angle_deg.to_radians();
            half_turn[k] = turn / 2.0;
            // 1e-6 over min_segment, so that the arc's length in floating
            // point never comes out a hair below it (the caller adds the
            // print margin for the printed digits).
            let radius = min_radius.max(min_segment_mm * (1.0 + 1e-6) / turn.max(1e-12));
            let t = radius * (turn / 2.0).tan();
            let room = dist(points[k - 1], points[k]).min(dist(points[k], points[k + 1])) / 2.0;
            let reason = if keep.iter().any(|q| dist(*q, points[k]) <= 1e-9) {
                Some("it is a stitch point, which the path must pass through".to_string())
            } else if turn >= std::f64::consts::PI - 1e-9 {
                Some("the path reverses there; no arc is tangent to both segments".to_string())
            } else if t > room {
                Some(format!(
                    "an arc of radius {radius:.3} mm (v²/a = {min_radius:.3} mm, and at least \
                     {min_segment_mm} mm long) needs {t:.3} mm of each segment, but half of the \
                     shorter neighbour is {room:.3} mm"
                ))
            } else {
                None
            };
            match reason {
                Some(reason) => unrounded.push(UnroundedCorner {
                    corner: corner.clone(),
                    reason,
                }),
                None => setback[k] = t,
            }
        }
        // Grow two arcs that would leave a sliver between them until they meet.
        for k in 1..n.saturating_sub(2) {
            let len = dist(points[k], points[k + 1]);
            let left = len - setback[k] - setback[k + 1];
            if setback[k] > 0.0 && setback[k + 1] > 0.0 && left > 0.0 && left < min_segment_mm {
                let fits =
                    |j: usize, other: usize| dist(points[j], points[other]) / 2.0 >= len / 2.0;
                if fits(k, k - 1) && fits(k + 1, k + 2) {
                    setback[k] = len / 2.0;
                    setback[k + 1] = len / 2.0;
                }
            }
        }
        let mut stroke = RunStroke {
            start: points.first().copied().unwrap_or([0.0, 0.0]),
            elements: Vec::new(),
        };
        for segment in 0..n.saturating_sub(1) {
            let (a, b) = (points[segment], points[segment + 1]);
            let t_end = setback[segment + 1];
            let line_end = toward(b, a, t_end);
            if dist(stroke.end(), line_end) > 1e-9 || t_end == 0.0 {
                stroke.elements.push(RunElement {
                    element: Element::Line { to: line_end },
                    origin: Origin::Segment { segment },
                });
            }
            if t_end > 0.0 {
                let k = segment + 1;
                let c = points[k + 1];
                let arc_end = toward(b, c, t_end);
                let radius = t_end / half_turn[k].tan();
                let (d_in, d_out) = (dir(a, b), dir(b, c));
                let left_turn = d_in[0] * d_out[1] - d_in[1] * d_out[0] > 0.0;
                let normal = if left_turn {
                    [-d_in[1], d_in[0]]
                } else {
                    [d_in[1], -d_in[0]]
                };
                let center = [
                    line_end[0] + normal[0] * radius,
                    line_end[1] + normal[1] * radius,
                ];
                stroke.elements.push(RunElement {
                    element: Element::Arc {
                        to: arc_end,
                        center,
                        clockwise: !left_turn,
                    },
                    origin: Origin::Corner { vertex: k },
                });
                rounded.push(RoundedCorner {
                    stroke: s,
                    vertex: k,
                    radius_mm: radius,
                    setback_mm: t_end,
                });
            }
        }
        out.push(stroke);
    }
    Rounding {
        strokes: out,
        rounded,
        unrounded,
    }
}

/// The point `t` mm from `from` toward `to` (`from` itself when `t` is 0).
fn toward(from: Point, to: Point, t: f64) -> Point {
    if t == 0.0 {
        return from;
    }
    let d = dir(from, to);
    [from[0] + d[0] * t, from[1] + d[1] * t]
}

fn dir(a: Point, b: Point) -> [f64; 2] {
    unit([b[0] - a[0], b[1] - a[1]]).unwrap_or([0.0, 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn junction_speed_follows_the_deviation_model() {
        // 90°: sin 45° = 0.70711; a·δ = 1500·0.02 = 30 → sqrt(30·0.70711/0.29289) = 8.510.
        assert_relative_eq!(
            junction_speed(std::f64::consts::FRAC_PI_2, 1500.0, 0.02),
            8.5104,
            epsilon = 1e-4
        );
        assert_eq!(
            junction_speed(std::f64::consts::PI, 1500.0, 0.02),
            f64::INFINITY
        );
        assert_eq!(junction_speed(0.0, 1500.0, 0.02), 0.0);
    }

    #[test]
    fn right_angle_is_slow_and_named_with_its_factor() {
        let strokes = vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]];
        let slow = slow_corners(&strokes, &[50.0], 1500.0, 0.02, 0.5);
        assert_eq!(slow.len(), 1);
        let c = &slow[0];
        assert_eq!((c.stroke, c.vertex, c.at), (0, 1, [10.0, 0.0]));
        assert_relative_eq!(c.interior_angle_deg, 90.0, epsilon = 1e-9);
        assert_relative_eq!(c.over_deposit.unwrap(), 50.0 / 8.5104, epsilon = 1e-3);
        // A gentle 10° bend (interior 170°) keeps the feed: sqrt(30·0.99619/0.00381) = 88.6 mm/s.
        let gentle = vec![vec![
            [0.0, 0.0],
            [10.0, 0.0],
            [20.0, 10f64.to_radians().tan() * 10.0],
        ]];
        assert!(slow_corners(&gentle, &[50.0], 1500.0, 0.02, 0.5).is_empty());
    }

    #[test]
    fn rounding_puts_a_tangent_arc_of_radius_v2_over_a() {
        // v = 50 mm/s, a = 1500 → r = 1.6667 mm; a 90° corner sets back r.
        let strokes = vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]];
        let slow = slow_corners(&strokes, &[50.0], 1500.0, 0.02, 0.5);
        let r = round_corners(&strokes, &slow, &[50.0], 1500.0, &[], 0.2);
        assert!(r.unrounded.is_empty());
        let e = &r.strokes[0].elements;
        assert_eq!(e.len(), 3);
        let rr = 2500.0 / 1500.0;
        assert_eq!(
            e[0].element,
            Element::Line {
                to: [10.0 - rr, 0.0]
            }
        );
        match e[1].element {
            Element::Arc {
                to,
                center,
                clockwise,
            } => {
                assert!(!clockwise, "a left turn is counter-clockwise");
                assert_relative_eq!(to[0], 10.0);
                assert_relative_eq!(to[1], rr);
                assert_relative_eq!(center[0], 10.0 - rr);
                assert_relative_eq!(center[1], rr);
            }
            other => panic!("{other:?}"),
        }
        // Length: 2·(10 − r) + (π/2)·r.
        assert_relative_eq!(
            r.strokes[0].length_mm(),
            2.0 * (10.0 - rr) + std::f64::consts::FRAC_PI_2 * rr,
            epsilon = 1e-9
        );
    }

    #[test]
    fn a_rounding_arc_is_never_shorter_than_min_segment() {
        // v = 5 mm/s, a = 1500: v²/a = 0.0167 mm, a 90° arc of 0.026 mm. With
        // min_segment 0.2 mm the radius grows to 0.2/(π/2) = 0.127 mm.
        let strokes = vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]];
        let slow = slow_corners(&strokes, &[5.0], 1500.0, 0.0001, 0.99);
        assert_eq!(slow.len(), 1);
        let r = round_corners(&strokes, &slow, &[5.0], 1500.0, &[], 0.2);
        assert!(r.unrounded.is_empty());
        let radius = r.rounded[0].radius_mm;
        assert_relative_eq!(
            radius,
            0.2 / std::f64::consts::FRAC_PI_2,
            max_relative = 1e-5
        );
        assert!(radius * std::f64::consts::FRAC_PI_2 >= 0.2);
    }

    #[test]
    fn corners_without_room_or_on_stitch_points_stay_sharp_with_a_reason() {
        // 2 mm legs: half is 1 mm < r = 1.667 mm.
        let short = vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]];
        let slow = slow_corners(&short, &[50.0], 1500.0, 0.02, 0.5);
        let r = round_corners(&short, &slow, &[50.0], 1500.0, &[], 0.2);
        assert_eq!(r.unrounded.len(), 1);
        assert!(
            r.unrounded[0].reason.contains("1.667"),
            "{}",
            r.unrounded[0].reason
        );
        let long = vec![vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]];
        let slow = slow_corners(&long, &[50.0], 1500.0, 0.02, 0.5);
        let r = round_corners(&long, &slow, &[50.0], 1500.0, &[[10.0, 0.0]], 0.2);
        assert!(r.unrounded[0].reason.contains("stitch point"));
        assert_eq!(r.strokes[0], RunStroke::from_polyline(&long[0]));
    }
}
