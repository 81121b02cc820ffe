//! The search space (`docs/optimizer.md`, "Search space"): a candidate is
//! one stroke of `K` segments, `K + 1` points inside the optimization
//! window, each coordinate normalised to `[0, 1]` over the window. Fixed
//! points (a fixed start or end, a stitch point) belong to the stroke but
//! are not searched, so the CMA-ES sees `2 · (K + 1 − fixed)` coordinates.
//!
//! The amount is not searched either: the path carries none, so the model
//! lays the product's default amount (`docs/model.md §2`) at a constant feed.
//!
//! `optimize --from PATH` searches the strokes of a given path instead:
//! several strokes of their own segment counts, the nozzle off between
//! them, their points normalised alike, one `λ` over their whole length
//! ([`SearchSpace::strokes`]). That goes past the spec's one stroke per
//! area: it lets an engineer's pattern of crossing strokes (an X) be
//! refined, which one stroke cannot reproduce.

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
    #[error("no strokes to search: give at least one stroke")]
    NoStrokes,
}

/// One stroke of `segments` segments in `window`, with optional fixed ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    /// `[x0, y0, x1, y1]`, mm, in the coordinates of the model evaluated.
    window: [f64; 4],
    /// Of the first stroke, the only one unless [`SearchSpace::strokes`].
    segments: usize,
    start: Option<Point>,
    end: Option<Point>,
    /// Segments of each stroke after the first (no fixed points there).
    more: Vec<usize>,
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
            more: Vec::new(),
        })
    }

    /// Several free strokes in `window`, stroke `i` of `segments[i]`
    /// segments; the candidate holds their points stroke after stroke.
    pub fn strokes(window: [f64; 4], segments: &[usize]) -> Result<SearchSpace, SearchSpaceError> {
        let (&first, rest) = segments.split_first().ok_or(SearchSpaceError::NoStrokes)?;
        if let Some(&k) = rest.iter().find(|&&k| k == 0) {
            return Err(SearchSpaceError::NoSegments { segments: k });
        }
        let mut space = SearchSpace::new(window, first, None, None)?;
        space.more = rest.to_vec();
        Ok(space)
    }

    /// Segments of each stroke.
    pub fn stroke_segments(&self) -> Vec<usize> {
        std::iter::once(self.segments)
            .chain(self.more.iter().copied())
            .collect()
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

    /// Points of the strokes that the optimizer moves.
    pub fn free_points(&self) -> usize {
        self.segments + 1 - usize::from(self.start.is_some()) - usize::from(self.end.is_some())
            + self.more.iter().map(|k| k + 1).sum::<usize>()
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
    /// fixed end. Fixed points are copied bit for bit. Of a space of
    /// several strokes, the first stroke's ([`Self::stroke_points`] gives all).
    pub fn points(&self, x: &[f64]) -> Vec<Point> {
        debug_assert_eq!(x.len(), self.dimension());
        let first = 2
            * (self.segments + 1
                - usize::from(self.start.is_some())
                - usize::from(self.end.is_some()));
        let mut points = Vec::with_capacity(self.segments + 1);
        points.extend(self.start);
        points.extend(self.denormalised(&x[..first]));
        points.extend(self.end);
        points
    }

    /// Every stroke's points for a candidate `x`, in order.
    pub fn stroke_points(&self, x: &[f64]) -> Vec<Vec<Point>> {
        let first = 2 * (self.dimension() / 2 - self.more.iter().map(|k| k + 1).sum::<usize>());
        let mut strokes = vec![self.points(x)];
        let mut at = first;
        for k in &self.more {
            let n = 2 * (k + 1);
            strokes.push(self.denormalised(&x[at..at + n]).collect());
            at += n;
        }
        strokes
    }

    fn denormalised<'x>(&self, x: &'x [f64]) -> impl Iterator<Item = Point> + 'x {
        let [x0, y0, x1, y1] = self.window;
        x.chunks_exact(2)
            .map(move |uv| [x0 + uv[0] * (x1 - x0), y0 + uv[1] * (y1 - y0)])
    }

    /// The spec's start mean: every free point at the window centre.
    pub fn centre(&self) -> Vec<f64> {
        vec![0.5; self.dimension()]
    }

    /// The candidate whose stroke is `points` (`K + 1` of them, fixed ones
    /// included and skipped), clamped to the window.
    pub fn encode(&self, points: &[Point]) -> Vec<f64> {
        debug_assert_eq!(points.len(), self.segments + 1);
        let first = usize::from(self.start.is_some());
        let last = points.len() - usize::from(self.end.is_some());
        points[first..last]
            .iter()
            .flat_map(|&p| self.normalised(p))
            .collect()
    }

    /// The candidate of a space of several strokes: their points, stroke
    /// after stroke (each `segments + 1` of them), clamped to the window.
    pub fn encode_strokes(&self, strokes: &[Vec<Point>]) -> Vec<f64> {
        debug_assert_eq!(strokes.len(), 1 + self.more.len());
        let mut x = self.encode(&strokes[0]);
        for (stroke, k) in strokes[1..].iter().zip(&self.more) {
            debug_assert_eq!(stroke.len(), k + 1);
            x.extend(stroke.iter().flat_map(|&p| self.normalised(p)));
        }
        x
    }

    /// `p` in window units, clamped to the window.
    fn normalised(&self, p: Point) -> [f64; 2] {
        let [x0, y0, x1, y1] = self.window;
        [
            ((p[0] - x0) / (x1 - x0)).clamp(0.0, 1.0),
            ((p[1] - y0) / (y1 - y0)).clamp(0.0, 1.0),
        ]
    }

    /// The candidate as a path with the default amount: one stroke, or
    /// the strokes of [`Self::strokes`].
    pub fn path(&self, x: &[f64]) -> Path {
        if self.more.is_empty() {
            Path::from_strokes(vec![self.points(x)])
        } else {
            Path::from_strokes(self.stroke_points(x))
        }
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
    fn several_strokes_are_searched_stroke_after_stroke() {
        let space = SearchSpace::strokes([0.0, 0.0, 20.0, 10.0], &[1, 2]).unwrap();
        assert_eq!(space.stroke_segments(), vec![1, 2]);
        assert_eq!(space.free_points(), 5);
        assert_eq!(space.dimension(), 10);
        let x = [0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.25, 0.0, 1.0, 0.5];
        let strokes = space.stroke_points(&x);
        assert_eq!(
            strokes,
            vec![
                vec![[0.0, 0.0], [20.0, 10.0]],
                vec![[10.0, 5.0], [5.0, 0.0], [20.0, 5.0]]
            ]
        );
        assert_eq!(space.encode_strokes(&strokes), x.to_vec());
        assert_eq!(space.path(&x).strokes, strokes);
        assert_eq!(
            SearchSpace::strokes([0.0, 0.0, 1.0, 1.0], &[]),
            Err(SearchSpaceError::NoStrokes)
        );
        assert_eq!(
            SearchSpace::strokes([0.0, 0.0, 1.0, 1.0], &[2, 0]),
            Err(SearchSpaceError::NoSegments { segments: 0 })
        );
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
