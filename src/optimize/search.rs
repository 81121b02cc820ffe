//! The search space (`spec/optimizer.md`, "Search space"): a candidate is
//! one stroke of `K` segments, `K + 1` points inside the optimization
//! window, each coordinate normalised to `[0, 1]` over the window. Fixed
//! points (a fixed start or end, a stitch point) belong to the stroke but
//! are not searched, so the CMA-ES sees `2 · (K + 1 − fixed)` coordinates.
//!
//! The amount is not searched either: the path carries none, so the model
//! lays the product's default amount (`spec/model.md §2`) at a constant feed.

use crate::geom::Point;
use crate::path::Path;

/// Why a search space cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchSpaceError {
    #[error("the optimization window [{}, {}, {}, {}] has no positive size", .window[0], .window[1], .window[2], .window[3])]
    EmptyWindow { window: [f64; 4] },
    #[error("a stroke needs at least 1 segment, got {segments}")]
    NoSegments { segments: usize },
    #[error(
        "{segments} segment(s) with a fixed start and a fixed end leave no point to search; \
         use at least 2 segments"
    )]
    NothingToSearch { segments: usize },
    #[error("the fixed {which} point [{}, {}] lies outside the optimization window", .point[0], .point[1])]
    FixedOutside { which: &'static str, point: Point },
}

/// One stroke of `segments` segments in `window`, with optional fixed ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    /// `[x0, y0, x1, y1]`, mm, in the coordinates of the model evaluated.
    window: [f64; 4],
    segments: usize,
    start: Option<Point>,
    end: Option<Point>,
}

/// How far a fixed point may sit outside the window and still count as on
/// its edge (mm): the product's stitch tolerance.
const ON_EDGE_MM: f64 = crate::product::STITCH_TOL_MM;

impl SearchSpace {
    pub fn new(
        window: [f64; 4],
        segments: usize,
        start: Option<Point>,
        end: Option<Point>,
    ) -> Result<SearchSpace, SearchSpaceError> {
        if !(window[2] > window[0] && window[3] > window[1]) {
            return Err(SearchSpaceError::EmptyWindow { window });
        }
        if segments == 0 {
            return Err(SearchSpaceError::NoSegments { segments });
        }
        if segments == 1 && start.is_some() && end.is_some() {
            return Err(SearchSpaceError::NothingToSearch { segments });
        }
        for (which, point) in [("start", start), ("end", end)] {
            if let Some(p) = point {
                let inside = p[0] >= window[0] - ON_EDGE_MM
                    && p[0] <= window[2] + ON_EDGE_MM
                    && p[1] >= window[1] - ON_EDGE_MM
                    && p[1] <= window[3] + ON_EDGE_MM;
                if !inside {
                    return Err(SearchSpaceError::FixedOutside { which, point: p });
                }
            }
        }
        Ok(SearchSpace {
            window,
            segments,
            start,
            end,
        })
    }

    /// The whole domain of a model, `[0, width] × [0, height]`, no fixed points.
    pub fn domain(
        width_mm: f64,
        height_mm: f64,
        segments: usize,
    ) -> Result<SearchSpace, SearchSpaceError> {
        SearchSpace::new([0.0, 0.0, width_mm, height_mm], segments, None, None)
    }

    /// `K`.
    pub fn segments(&self) -> usize {
        self.segments
    }

    pub fn window(&self) -> [f64; 4] {
        self.window
    }

    /// Points of the stroke that the optimizer moves.
    pub fn free_points(&self) -> usize {
        self.segments + 1 - usize::from(self.start.is_some()) - usize::from(self.end.is_some())
    }

    /// The fixed start and end points, if any.
    pub fn fixed_points(&self) -> (Option<Point>, Option<Point>) {
        (self.start, self.end)
    }

    /// Coordinates the CMA-ES searches.
    pub fn dimension(&self) -> usize {
        2 * self.free_points()
    }

    /// The stroke's points for a candidate `x` (length [`Self::dimension`],
    /// values in `[0, 1]`): the fixed start, the free points in order, the
    /// fixed end. Fixed points are copied bit for bit.
    pub fn points(&self, x: &[f64]) -> Vec<Point> {
        debug_assert_eq!(x.len(), self.dimension());
        let [x0, y0, x1, y1] = self.window;
        let mut points = Vec::with_capacity(self.segments + 1);
        points.extend(self.start);
        points.extend(
            x.chunks_exact(2)
                .map(|uv| [x0 + uv[0] * (x1 - x0), y0 + uv[1] * (y1 - y0)]),
        );
        points.extend(self.end);
        points
    }

    /// The spec's start mean: every free point at the window centre.
    pub fn centre(&self) -> Vec<f64> {
        vec![0.5; self.dimension()]
    }

    /// The candidate whose stroke is `points` (`K + 1` of them, fixed ones
    /// included and skipped), clamped to the window.
    pub fn encode(&self, points: &[Point]) -> Vec<f64> {
        debug_assert_eq!(points.len(), self.segments + 1);
        let [x0, y0, x1, y1] = self.window;
        let first = usize::from(self.start.is_some());
        let last = points.len() - usize::from(self.end.is_some());
        points[first..last]
            .iter()
            .flat_map(|p| {
                [
                    ((p[0] - x0) / (x1 - x0)).clamp(0.0, 1.0),
                    ((p[1] - y0) / (y1 - y0)).clamp(0.0, 1.0),
                ]
            })
            .collect()
    }

    /// The candidate as a one-stroke path with the default amount.
    pub fn path(&self, x: &[f64]) -> Path {
        Path::from_strokes(vec![self.points(x)])
    }
}

/// The same stroke with `segments` segments: each of the stroke's own
/// segments cut into equal pieces, the first `segments mod k` of them into
/// one piece more than the rest. The points lie on the stroke, so it lays
/// the same bead (up to where the deposit places its pieces).
pub fn subdivide(stroke: &[Point], segments: usize) -> Vec<Point> {
    let k = stroke.len().saturating_sub(1);
    if k == 0 || segments <= k {
        return stroke.to_vec();
    }
    let mut out = Vec::with_capacity(segments + 1);
    out.push(stroke[0]);
    for (j, ab) in stroke.windows(2).enumerate() {
        let pieces = segments / k + usize::from(j < segments % k);
        let (a, b) = (ab[0], ab[1]);
        for p in 1..pieces {
            let t = p as f64 / pieces as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
        // The old points are kept bit for bit: a fixed end stays fixed.
        out.push(b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_stroke_of_k_segments_searches_k_plus_1_points() {
        let space = SearchSpace::domain(40.0, 30.0, 5).unwrap();
        assert_eq!(space.free_points(), 6);
        assert_eq!(space.dimension(), 12);
    }

    #[test]
    fn coordinates_are_normalised_over_the_window() {
        let space = SearchSpace::new([10.0, 20.0, 30.0, 60.0], 1, None, None).unwrap();
        let points = space.points(&[0.0, 0.0, 0.25, 1.0]);
        assert_eq!(points, vec![[10.0, 20.0], [15.0, 60.0]]);
    }

    #[test]
    fn fixed_ends_are_kept_exactly_and_not_searched() {
        let start = [0.1 + 0.2, 5.0];
        let end = [20.0, 7.0];
        let space = SearchSpace::new([0.0, 0.0, 20.0, 10.0], 3, Some(start), Some(end)).unwrap();
        assert_eq!(space.dimension(), 4);
        let points = space.points(&[0.5, 0.5, 1.0, 0.0]);
        assert_eq!(points.len(), 4);
        assert_eq!(points[0][0].to_bits(), start[0].to_bits());
        assert_eq!(points[1], [10.0, 5.0]);
        assert_eq!(points[2], [20.0, 0.0]);
        assert_eq!(points[3], end);
    }

    #[test]
    fn subdividing_cuts_each_segment_into_equal_pieces_first_ones_first() {
        let stroke = [[0.0, 0.0], [4.0, 0.0], [4.0, 6.0]];
        assert_eq!(
            subdivide(&stroke, 5),
            vec![
                [0.0, 0.0],
                [4.0 / 3.0, 0.0],
                [8.0 / 3.0, 0.0],
                [4.0, 0.0],
                [4.0, 3.0],
                [4.0, 6.0]
            ]
        );
        assert_eq!(subdivide(&stroke, 2), stroke.to_vec());
    }

    #[test]
    fn encode_is_the_inverse_of_points_for_free_points() {
        let space = SearchSpace::new([10.0, 0.0, 30.0, 10.0], 2, Some([10.0, 5.0]), None).unwrap();
        let x = [0.25, 0.5, 1.0, 0.75];
        assert_eq!(space.encode(&space.points(&x)), x.to_vec());
    }

    #[test]
    fn one_segment_between_two_fixed_points_is_refused() {
        let err = SearchSpace::new([0.0, 0.0, 1.0, 1.0], 1, Some([0.0, 0.0]), Some([1.0, 1.0]));
        assert_eq!(err, Err(SearchSpaceError::NothingToSearch { segments: 1 }));
    }

    #[test]
    fn fixed_point_outside_the_window_is_refused() {
        let err = SearchSpace::new([0.0, 0.0, 1.0, 1.0], 4, None, Some([1.5, 0.5]));
        assert!(matches!(
            err,
            Err(SearchSpaceError::FixedOutside { which: "end", .. })
        ));
    }
}
