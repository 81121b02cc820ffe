//! The path as the machine will run it: strokes of straight and circular
//! elements (the rounded corners are arcs), each remembering which piece of
//! the original path it comes from, so that every check can name it the way
//! the user's path.json does (`strokes[0][3]`).

use crate::gcode::arc;
use crate::gcode::canon::{Canon, Plane};
use crate::geom::{Point, dist};
use std::f64::consts::TAU;

/// One piece of a stroke in the XY plane, from the end of the previous one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Element {
    Line {
        to: Point,
    },
    /// A circular arc of less than a full turn.
    Arc {
        to: Point,
        center: Point,
        clockwise: bool,
    },
}

/// Which piece of the original path an element comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "from", rename_all = "snake_case")]
pub enum Origin {
    /// Segment `k`, from vertex `k` to `k + 1` (shortened where a corner at
    /// either end was rounded).
    Segment { segment: usize },
    /// The arc that replaces the corner at vertex `k`.
    Corner { vertex: usize },
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Segment { segment } => write!(f, "segment [{segment}]→[{}]", segment + 1),
            Origin::Corner { vertex } => write!(f, "rounded corner at [{vertex}]"),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunElement {
    pub element: Element,
    pub origin: Origin,
}

/// A stroke as it will be run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStroke {
    pub start: Point,
    pub elements: Vec<RunElement>,
}

impl RunStroke {
    /// The stroke unchanged: one line per segment.
    pub fn from_polyline(points: &[Point]) -> RunStroke {
        RunStroke {
            start: points.first().copied().unwrap_or([0.0, 0.0]),
            elements: points
                .windows(2)
                .enumerate()
                .map(|(segment, w)| RunElement {
                    element: Element::Line { to: w[1] },
                    origin: Origin::Segment { segment },
                })
                .collect(),
        }
    }

    /// Each element with the point it starts from.
    pub fn pieces(&self) -> impl Iterator<Item = (Point, &RunElement)> {
        let mut from = self.start;
        self.elements.iter().map(move |e| {
            let start = from;
            from = e.element.end();
            (start, e)
        })
    }

    pub fn end(&self) -> Point {
        self.elements.last().map_or(self.start, |e| e.element.end())
    }

    pub fn length_mm(&self) -> f64 {
        self.pieces().map(|(from, e)| e.element.length(from)).sum()
    }

    /// The same stroke with every point (and centre) mapped by a rigid motion
    /// that keeps orientation (the fixture transform).
    pub fn mapped(&self, f: impl Fn(Point) -> Point) -> RunStroke {
        RunStroke {
            start: f(self.start),
            elements: self
                .elements
                .iter()
                .map(|e| RunElement {
                    element: match e.element {
                        Element::Line { to } => Element::Line { to: f(to) },
                        Element::Arc {
                            to,
                            center,
                            clockwise,
                        } => Element::Arc {
                            to: f(to),
                            center: f(center),
                            clockwise,
                        },
                    },
                    origin: e.origin,
                })
                .collect(),
        }
    }

    /// The stroke as a polyline, arcs cut into chords whose sagitta is at
    /// most `tolerance_mm` (what the model evaluates).
    pub fn polyline(&self, tolerance_mm: f64) -> Vec<Point> {
        let mut out = vec![self.start];
        for (from, e) in self.pieces() {
            out.extend(e.element.chords(from, tolerance_mm));
        }
        out
    }
}

impl Element {
    pub fn end(&self) -> Point {
        match *self {
            Element::Line { to } | Element::Arc { to, .. } => to,
        }
    }

    pub fn length(&self, from: Point) -> f64 {
        match *self {
            Element::Line { to } => dist(from, to),
            Element::Arc {
                to,
                center,
                clockwise,
            } => arc::plane_length(from, to, center, clockwise, 0),
        }
    }

    /// Unit direction of travel where the element starts (or ends).
    pub fn direction(&self, from: Point, at_end: bool) -> Option<[f64; 2]> {
        match *self {
            Element::Line { to } => unit([to[0] - from[0], to[1] - from[1]]),
            Element::Arc {
                to,
                center,
                clockwise,
            } => {
                let p = if at_end { to } else { from };
                arc_tangent(p, center, clockwise)
            }
        }
    }

    /// The points after `from` up to the element's end, arcs as chords of
    /// sagitta ≤ `tolerance_mm`.
    pub fn chords(&self, from: Point, tolerance_mm: f64) -> Vec<Point> {
        match *self {
            Element::Line { to } => vec![to],
            Element::Arc {
                to,
                center,
                clockwise,
            } => arc::chords(from, to, center, clockwise, 0, tolerance_mm),
        }
    }
}

/// Unit vector, `None` for a zero vector.
pub fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let n = v[0].hypot(v[1]);
    (n > 1e-12).then(|| [v[0] / n, v[1] / n])
}

/// Direction of travel on a circle around `center` at `p`.
pub fn arc_tangent(p: Point, center: Point, clockwise: bool) -> Option<[f64; 2]> {
    let r = unit([p[0] - center[0], p[1] - center[1]])?;
    Some(if clockwise {
        [r[1], -r[0]]
    } else {
        [-r[1], r[0]]
    })
}

/// Bounding box `[[xmin, ymin], [xmax, ymax]]` of an arc, including the
/// axis crossings it sweeps over.
pub fn arc_bounds(
    from: Point,
    to: Point,
    center: Point,
    clockwise: bool,
    turns: u32,
) -> [Point; 2] {
    let mut lo = [from[0].min(to[0]), from[1].min(to[1])];
    let mut hi = [from[0].max(to[0]), from[1].max(to[1])];
    let r = dist(from, center).max(dist(to, center));
    let sweep = arc::sweep(from, to, center, clockwise, turns);
    let a0 = (from[1] - center[1]).atan2(from[0] - center[0]);
    for k in 0..4 {
        let axis_angle = k as f64 * std::f64::consts::FRAC_PI_2;
        let reach = if clockwise {
            (a0 - axis_angle).rem_euclid(TAU)
        } else {
            (axis_angle - a0).rem_euclid(TAU)
        };
        if reach < sweep - 1e-12 || sweep >= TAU - 1e-12 {
            let p = [
                center[0] + r * axis_angle.cos(),
                center[1] + r * axis_angle.sin(),
            ];
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
    }
    [lo, hi]
}

/// The points a motion passes through after `from` (arcs as chords within
/// `tolerance_mm`, Z interpolated along helices); `None` for what is no
/// motion.
pub fn motion_points(from: [f64; 3], canon: &Canon, tolerance_mm: f64) -> Option<Vec<[f64; 3]>> {
    Some(match *canon {
        Canon::Rapid { to } | Canon::Line { to, .. } => vec![to],
        Canon::Arc {
            to,
            center,
            clockwise,
            turns,
            ..
        } => {
            let xy = arc::chords(
                [from[0], from[1]],
                [to[0], to[1]],
                center,
                clockwise,
                turns,
                tolerance_mm,
            );
            let n = xy.len() as f64;
            xy.iter()
                .enumerate()
                .map(|(k, p)| [p[0], p[1], from[2] + (to[2] - from[2]) * (k + 1) as f64 / n])
                .collect()
        }
        Canon::ArcOffPlane {
            plane,
            to,
            center,
            clockwise,
            turns,
            ..
        } => off_plane_points(from, to, center, plane, clockwise, turns, tolerance_mm),
        Canon::Dwell { .. }
        | Canon::Dispenser { .. }
        | Canon::Stop
        | Canon::Setpoint { .. }
        | Canon::Flow { .. }
        | Canon::Pump { .. } => return None,
    })
}

/// Points of an arc in the XZ or YZ plane after `from`, chords within
/// `tolerance_mm` (axes ordered as `Canon::ArcOffPlane` says: Z then X, Y
/// then Z; the axis across the plane stays at the start's value).
pub fn off_plane_points(
    from: [f64; 3],
    to: [f64; 3],
    center: [f64; 3],
    plane: Plane,
    clockwise: bool,
    turns: u32,
    tolerance_mm: f64,
) -> Vec<[f64; 3]> {
    let (u, v) = match plane {
        Plane::Xz => (2, 0),
        Plane::Yz => (1, 2),
    };
    let mut points: Vec<[f64; 3]> = arc::chords(
        [from[u], from[v]],
        [to[u], to[v]],
        [center[u], center[v]],
        clockwise,
        turns,
        tolerance_mm,
    )
    .into_iter()
    .map(|q| {
        let mut p = from;
        p[u] = q[0];
        p[v] = q[1];
        p
    })
    .collect();
    // The last chord ends exactly at `to`, across-axis included.
    if let Some(last) = points.last_mut() {
        *last = to;
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn an_arcs_box_holds_the_axis_crossings_it_sweeps() {
        // Clockwise from (1, 0) to (0, 1) around the origin: three quarters.
        let [lo, hi] = arc_bounds([1.0, 0.0], [0.0, 1.0], [0.0, 0.0], true, 0);
        assert_eq!((lo, hi), ([-1.0, -1.0], [1.0, 1.0]));
        let [lo, hi] = arc_bounds([0.6, 0.8], [-0.6, 0.8], [0.0, 0.0], false, 0);
        assert_relative_eq!(hi[1], 1.0);
        assert_relative_eq!(lo[1], 0.8);
    }

    #[test]
    fn chords_stay_within_the_sagitta_tolerance() {
        let (from, to, c) = ([10.0, 0.0], [-10.0, 0.0], [0.0, 0.0]);
        let pts = Element::Arc {
            to,
            center: c,
            clockwise: false,
        }
        .chords(from, 0.01);
        assert_eq!(*pts.last().unwrap(), to);
        let mut prev = from;
        for p in pts {
            let mid = [(prev[0] + p[0]) / 2.0, (prev[1] + p[1]) / 2.0];
            assert!(10.0 - dist(mid, c) <= 0.01 + 1e-12);
            prev = p;
        }
    }
}
