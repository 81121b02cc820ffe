//! Checks on the shape of the path as run: segments too short for the
//! controller (`docs/programs.md` step 3) and the stitch points of a split
//! product (step 5), which the joined path must pass through exactly, as one
//! stroke.

use super::geometry::RunStroke;
use crate::geom::{Point, dist};
use crate::product::Product;
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShortSegment {
    pub stroke: usize,
    /// `segment [2]→[3]`, or `rounded corner at [4]`.
    pub at: String,
    pub length_mm: f64,
    pub min_segment_mm: f64,
    /// What a planned element must clear `min_segment_mm` by, so that it
    /// still does once printed (`Profile::print_margin_mm`); 0 for a
    /// program read back.
    pub margin_mm: f64,
}

impl ShortSegment {
    /// The length it needed: `min_segment_mm + margin_mm`.
    pub fn needed_mm(&self) -> f64 {
        self.min_segment_mm + self.margin_mm
    }
}

impl std::fmt::Display for ShortSegment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "strokes[{}] {} is {:.4} mm long, shorter than min_segment = {} mm",
            self.stroke, self.at, self.length_mm, self.min_segment_mm
        )?;
        if self.margin_mm > 0.0 && self.length_mm >= self.min_segment_mm {
            write!(f, " and its {} mm for the printed digits", self.margin_mm)?;
        }
        Ok(())
    }
}

/// Every element shorter than `min_segment_mm + margin_mm` (zero-length
/// ones included).
pub fn short_segments(
    strokes: &[RunStroke],
    min_segment_mm: f64,
    margin_mm: f64,
) -> Vec<ShortSegment> {
    let mut out = Vec::new();
    for (stroke, s) in strokes.iter().enumerate() {
        for (from, e) in s.pieces() {
            let length_mm = e.element.length(from);
            if length_mm < min_segment_mm + margin_mm {
                out.push(ShortSegment {
                    stroke,
                    at: e.origin.to_string(),
                    length_mm,
                    min_segment_mm,
                    margin_mm,
                });
            }
        }
    }
    out
}

/// The stitch points of a split product: sub-area `i`'s end where it is
/// sub-area `i+1`'s start (`docs/optimizer.md`, "Split products").
pub fn stitch_points(product: &Product) -> Vec<Point> {
    product
        .splits
        .windows(2)
        .filter_map(|w| match (w[0].end, w[1].start) {
            (Some(end), Some(start)) if dist(end, start) <= 1e-9 => Some(end),
            _ => None,
        })
        .collect()
}

/// Problems with the stitch points: the path must be one stroke and pass
/// through each of them, in order, within 1e-9 mm.
pub fn stitch_problems(strokes: &[RunStroke], stitches: &[Point]) -> Vec<String> {
    if stitches.is_empty() {
        return Vec::new();
    }
    if strokes.len() != 1 {
        return vec![format!(
            "a path joined through {} stitch point(s) must be one stroke, so that the nozzle stays on there; it has {}",
            stitches.len(),
            strokes.len()
        )];
    }
    let stroke = &strokes[0];
    let vertices: Vec<Point> = std::iter::once(stroke.start)
        .chain(stroke.elements.iter().map(|e| e.element.end()))
        .collect();
    let mut out = Vec::new();
    let mut from = 0;
    for (i, q) in stitches.iter().enumerate() {
        match vertices[from..].iter().position(|v| dist(*v, *q) <= 1e-9) {
            Some(k) => from += k,
            None => {
                let nearest = vertices
                    .iter()
                    .map(|v| dist(*v, *q))
                    .fold(f64::INFINITY, f64::min);
                out.push(format!(
                    "stitch point {i} at ({:.4}, {:.4}) is not on the path (in order); the nearest vertex is {nearest:.6} mm away",
                    q[0], q[1]
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stitch_points_must_be_vertices_in_order_of_one_stroke() {
        let through = RunStroke::from_polyline(&[[0.0, 0.0], [10.0, 5.0], [20.0, 0.0]]);
        assert!(stitch_problems(std::slice::from_ref(&through), &[[10.0, 5.0]]).is_empty());
        let near = stitch_problems(std::slice::from_ref(&through), &[[10.0, 5.001]]);
        assert!(near[0].contains("0.001000 mm away"), "{near:?}");
        let two = stitch_problems(&[through.clone(), through], &[[10.0, 5.0]]);
        assert!(two[0].contains("one stroke"));
    }

    #[test]
    fn zero_and_short_segments_are_named() {
        let s = RunStroke::from_polyline(&[[0.0, 0.0], [0.1, 0.0], [0.1, 0.0], [5.0, 0.0]]);
        let short = short_segments(&[s], 0.2, 0.0);
        let at: Vec<&str> = short.iter().map(|v| v.at.as_str()).collect();
        assert_eq!(at, ["segment [0]→[1]", "segment [1]→[2]"]);
        assert!((short[0].length_mm - 0.1).abs() < 1e-12);
    }
}
