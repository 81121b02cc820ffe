//! Initial voids: air that the freshly laid bead encloses (`docs/model.md §4.3`).
//!
//! The definition is a raster `refine` times finer than the grid: a pixel is
//! material if its centre lies within `bead_width/2` of a positive-length
//! segment or of a dot; enclosed air pixels are the 4-connected air
//! components that do not reach outside air. Two exact shortcuts keep this
//! cheap:
//! - the bead is a union of convex pieces (one capsule per segment), so by
//!   the nerve theorem it encloses nothing unless two pieces that are not
//!   neighbours in their stroke overlap; most candidate paths stop here;
//! - otherwise, each pixel row of the pieces' bounding box is a few
//!   material intervals computed analytically (a capsule meets a line in
//!   one interval), and enclosed air is found by joining air runs of
//!   adjacent rows with a union–find, never touching single pixels.

use super::deposit::Layout;
use crate::geom::{Point, dist2_point_segment};
use crate::product::Grid;

/// A convex piece of the bead: a capsule (a dot has `a == b`).
#[derive(Debug, Clone, Copy)]
struct Piece {
    a: Point,
    b: Point,
    /// Stroke index, `usize::MAX` for dots.
    stroke: usize,
    /// Position among the stroke's positive-length segments.
    seq: usize,
    /// The rows `y` the capsule meets: `[min y − r, max y + r]`.
    y_lo: f64,
    y_hi: f64,
    /// Unit direction and length of `a → b` (zero for a dot).
    dir: (f64, f64, f64),
}

impl Piece {
    /// The capsule of radius `r` around `a → b`.
    fn new(a: Point, b: Point, r: f64, stroke: usize, seq: usize) -> Piece {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        let dir = if len > 0.0 {
            (dx / len, dy / len, len)
        } else {
            (0.0, 0.0, 0.0)
        };
        Piece {
            a,
            b,
            stroke,
            seq,
            y_lo: a[1].min(b[1]) - r,
            y_hi: a[1].max(b[1]) + r,
            dir,
        }
    }
}

/// Reusable buffers for the initial-void raster.
#[derive(Debug, Default, Clone)]
pub struct InitialVoids {
    pieces: Vec<Piece>,
    intervals: Vec<(i64, i64)>,
    prev_runs: Vec<(i64, i64, usize)>,
    runs: Vec<(i64, i64, usize)>,
    parent: Vec<usize>,
    outside: Vec<bool>,
    length: Vec<i64>,
}

impl InitialVoids {
    /// Enclosed air area in mm² for the bead of `layout`.
    pub fn area_mm2(
        &mut self,
        layout: &Layout,
        grid: Grid,
        bead_width_mm: f64,
        refine: usize,
    ) -> f64 {
        self.area_mm2_vented(layout, grid, bead_width_mm, refine, None)
    }

    /// [`InitialVoids::area_mm2`] where `vent` (one flag per grid cell)
    /// marks vent cells (`docs/model.md §1`, Vents): air that reaches a
    /// pixel of a vent cell escapes through it, as air that reaches the
    /// grid's edge does.
    pub fn area_mm2_vented(
        &mut self,
        layout: &Layout,
        grid: Grid,
        bead_width_mm: f64,
        refine: usize,
        vent: Option<&[bool]>,
    ) -> f64 {
        let r = bead_width_mm / 2.0;
        self.collect_pieces(layout, r);
        if !self.any_cycle(bead_width_mm) {
            return 0.0;
        }
        let pixel = grid.cell / refine as f64;
        let (cols, rows) = ((grid.nx * refine) as i64, (grid.ny * refine) as i64);
        // Bounding box of all pieces, one pixel around, clipped to the grid.
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &self.pieces {
            x0 = x0.min(p.a[0].min(p.b[0]) - r);
            x1 = x1.max(p.a[0].max(p.b[0]) + r);
            y0 = y0.min(p.y_lo);
            y1 = y1.max(p.y_hi);
        }
        let c0 = ((x0 / pixel).floor() as i64 - 1).max(0);
        let c1 = ((x1 / pixel).ceil() as i64 + 1).min(cols - 1);
        let r0 = ((y0 / pixel).floor() as i64 - 1).max(0);
        let r1 = ((y1 / pixel).ceil() as i64 + 1).min(rows - 1);
        if c0 > c1 || r0 > r1 {
            return 0.0;
        }
        self.parent.clear();
        self.outside.clear();
        self.length.clear();
        self.prev_runs.clear();
        for row in r0..=r1 {
            let yc = (row as f64 + 0.5) * pixel;
            self.material_intervals(yc, pixel, r, c0, c1);
            // Air runs are the gaps between material intervals.
            self.runs.clear();
            let mut start = c0;
            for k in 0..=self.intervals.len() {
                let end = if k < self.intervals.len() {
                    self.intervals[k].0 - 1
                } else {
                    c1
                };
                if start <= end {
                    let id = self.parent.len();
                    self.parent.push(id);
                    let touches_side = start == c0
                        || end == c1
                        || row == r0
                        || row == r1
                        || vent.is_some_and(|v| {
                            let iy = row as usize / refine;
                            (start as usize / refine..=end as usize / refine)
                                .any(|ix| v[iy * grid.nx + ix])
                        });
                    self.outside.push(touches_side);
                    self.length.push(end - start + 1);
                    self.runs.push((start, end, id));
                }
                if k < self.intervals.len() {
                    start = self.intervals[k].1 + 1;
                }
            }
            // Join with the runs of the row below that share a column.
            let (mut i, mut j) = (0, 0);
            while i < self.runs.len() && j < self.prev_runs.len() {
                let (s, e, id) = self.runs[i];
                let (ps, pe, pid) = self.prev_runs[j];
                if s <= pe && ps <= e {
                    union(&mut self.parent, &mut self.outside, id, pid);
                }
                if e < pe {
                    i += 1;
                } else {
                    j += 1;
                }
            }
            std::mem::swap(&mut self.runs, &mut self.prev_runs);
        }
        let mut enclosed = 0i64;
        for id in 0..self.parent.len() {
            let root = find(&mut self.parent, id);
            if !self.outside[root] {
                enclosed += self.length[id];
            }
        }
        enclosed as f64 * pixel * pixel
    }

    /// The capsules of radius `r` of `layout`'s segments and dots, with two
    /// simplifications that keep the union of the capsules (so the
    /// definition's pixels): consecutive segments running on in the same
    /// direction are one capsule (the capsules of `a → b` and `b → c` on one
    /// line are that of `a → c`), and a dot centred on a segment lies inside
    /// its capsule. Both matter for the as-run path of a machine
    /// (`optimize --machine`): its segments are cut into pieces of cell/4,
    /// and its pre- and post-flow dots sit on the stroke's ends, which
    /// would fail the nerve test below on every candidate.
    fn collect_pieces(&mut self, layout: &Layout, r: f64) {
        self.pieces.clear();
        for (s, &first) in layout.stroke_starts.iter().enumerate() {
            let last = layout
                .stroke_starts
                .get(s + 1)
                .copied()
                .unwrap_or(layout.pieces.len());
            let mut seq = 0;
            let mut open: Option<(Point, Point)> = None;
            for piece in &layout.pieces[first..last] {
                if piece.a == piece.b {
                    continue;
                }
                open = match open {
                    Some((a, b)) if b == piece.a && runs_on(a, b, piece.b) => Some((a, piece.b)),
                    Some((a, b)) => {
                        self.pieces.push(Piece::new(a, b, r, s, seq));
                        seq += 1;
                        Some((piece.a, piece.b))
                    }
                    None => Some((piece.a, piece.b)),
                };
            }
            if let Some((a, b)) = open {
                self.pieces.push(Piece::new(a, b, r, s, seq));
            }
        }
        let segments = self.pieces.len();
        for &(at, _) in &layout.dots {
            let inside = self.pieces[..segments]
                .iter()
                .any(|p| at == p.a || at == p.b || dist2_point_segment(at, p.a, p.b) == 0.0);
            if !inside {
                self.pieces.push(Piece::new(at, at, r, usize::MAX, 0));
            }
        }
    }

    /// True when two pieces that are not stroke neighbours overlap (nerve
    /// theorem: only then can the union enclose anything). Conservative by
    /// a hair so that touching pieces are rastered too.
    fn any_cycle(&self, bead_width_mm: f64) -> bool {
        let reach = bead_width_mm * (1.0 + 1e-9) + 1e-12;
        let reach2 = reach * reach;
        let n = self.pieces.len();
        for i in 0..n {
            let p = self.pieces[i];
            let (px0, px1) = (p.a[0].min(p.b[0]) - reach, p.a[0].max(p.b[0]) + reach);
            let (py0, py1) = (p.a[1].min(p.b[1]) - reach, p.a[1].max(p.b[1]) + reach);
            for q in &self.pieces[i + 1..] {
                let neighbours =
                    p.stroke == q.stroke && p.stroke != usize::MAX && q.seq == p.seq + 1;
                if neighbours {
                    continue;
                }
                if q.a[0].max(q.b[0]) < px0 || q.a[0].min(q.b[0]) > px1 {
                    continue;
                }
                if q.a[1].max(q.b[1]) < py0 || q.a[1].min(q.b[1]) > py1 {
                    continue;
                }
                if segment_distance2(p.a, p.b, q.a, q.b) <= reach2 {
                    return true;
                }
            }
        }
        false
    }

    /// The merged material column intervals of the pixel row at `yc`,
    /// clipped to `c0..=c1`, sorted.
    fn material_intervals(&mut self, yc: f64, pixel: f64, r: f64, c0: i64, c1: i64) {
        self.intervals.clear();
        let r2 = r * r;
        for p in &self.pieces {
            // A capsule meets only the rows of its own y extent.
            if yc < p.y_lo || yc > p.y_hi {
                continue;
            }
            let Some((lo, hi)) = capsule_row(p.a, p.b, p.dir, r, yc) else {
                continue;
            };
            let material =
                |i: i64| dist2_point_segment([(i as f64 + 0.5) * pixel, yc], p.a, p.b) <= r2;
            // The analytic interval fixes the run to a pixel; the exact
            // distance test decides the pixels at its ends, where an end
            // lies so near a pixel centre that rounding could move it.
            let (f_lo, f_hi) = (lo / pixel - 0.5, hi / pixel - 0.5);
            let mut i_lo = f_lo.ceil() as i64;
            let mut i_hi = f_hi.floor() as i64;
            if near_integer(f_lo) {
                while material(i_lo - 1) {
                    i_lo -= 1;
                }
                while i_lo <= i_hi && !material(i_lo) {
                    i_lo += 1;
                }
            }
            if near_integer(f_hi) {
                while material(i_hi + 1) {
                    i_hi += 1;
                }
                while i_hi >= i_lo && !material(i_hi) {
                    i_hi -= 1;
                }
            }
            let (i_lo, i_hi) = (i_lo.max(c0), i_hi.min(c1));
            if i_lo <= i_hi {
                self.intervals.push((i_lo, i_hi));
            }
        }
        self.intervals.sort_unstable();
        let mut merged = 0;
        for k in 0..self.intervals.len() {
            let cur = self.intervals[k];
            if merged > 0 && cur.0 <= self.intervals[merged - 1].1 + 1 {
                let last = &mut self.intervals[merged - 1];
                last.1 = last.1.max(cur.1);
            } else {
                self.intervals[merged] = cur;
                merged += 1;
            }
        }
        self.intervals.truncate(merged);
    }
}

/// The x-interval where the line `y = yc` meets the capsule of radius `r`
/// around segment `a`–`b`, whose unit direction is `(ux, uy)` and length
/// `len` (convex, so one interval: the hull of what the two end discs and
/// the middle band give).
fn capsule_row(
    a: Point,
    b: Point,
    (ux, uy, len): (f64, f64, f64),
    r: f64,
    yc: f64,
) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in [a, b] {
        let dy = yc - c[1];
        if dy * dy <= r * r {
            let s = (r * r - dy * dy).sqrt();
            lo = lo.min(c[0] - s);
            hi = hi.max(c[0] + s);
        }
    }
    if len > 0.0 {
        let ry = yc - a[1];
        // Band across the segment: |ux·ry − uy·(x − ax)| ≤ r.
        let (mut blo, mut bhi) = if uy == 0.0 {
            if ry.abs() > r {
                return finite(lo, hi);
            }
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let e1 = a[0] + (ux * ry - r) / uy;
            let e2 = a[0] + (ux * ry + r) / uy;
            (e1.min(e2), e1.max(e2))
        };
        // Projection within the segment: 0 ≤ ux·(x − ax) + uy·ry ≤ len.
        if ux == 0.0 {
            let t = uy * ry;
            if t < 0.0 || t > len {
                return finite(lo, hi);
            }
        } else {
            let p1 = a[0] + (0.0 - uy * ry) / ux;
            let p2 = a[0] + (len - uy * ry) / ux;
            blo = blo.max(p1.min(p2));
            bhi = bhi.min(p1.max(p2));
        }
        if blo <= bhi && blo.is_finite() && bhi.is_finite() {
            lo = lo.min(blo);
            hi = hi.max(bhi);
        }
    }
    finite(lo, hi)
}

/// True when `f` (an interval end in pixel units, centres at integers) is
/// within 10⁻⁶ pixel of a pixel centre. The analytic ends carry rounding
/// errors of about 10⁻¹¹ pixel (coordinates up to metres, pixels down to
/// micrometres): farther away, which side a centre lies on is certain.
/// `b → c` goes on from `a → b` in the same direction: the turn at `b` is
/// within rounding of none (the cross product within 1e-12 of the lengths'
/// product, which only the rounding of pieces cut from one segment gives).
fn runs_on(a: Point, b: Point, c: Point) -> bool {
    let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
    let cross = u[0] * v[1] - u[1] * v[0];
    let dot = u[0] * v[0] + u[1] * v[1];
    dot > 0.0 && cross.abs() <= 1e-12 * u[0].hypot(u[1]) * v[0].hypot(v[1])
}

fn near_integer(f: f64) -> bool {
    (f - f.round()).abs() < 1e-6
}

fn finite(lo: f64, hi: f64) -> Option<(f64, f64)> {
    (lo <= hi).then_some((lo, hi))
}

/// Squared distance between segments `a`–`b` and `c`–`d` (points allowed).
fn segment_distance2(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_cross(a, b, c, d) {
        return 0.0;
    }
    dist2_point_segment(a, c, d)
        .min(dist2_point_segment(b, c, d))
        .min(dist2_point_segment(c, a, b))
        .min(dist2_point_segment(d, a, b))
}

fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let orient = |p: Point, q: Point, r: Point| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], outside: &mut [bool], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra] = rb;
        outside[rb] |= outside[ra];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::deposit::Piece as LaidPiece;

    fn layout(strokes: &[&[Point]]) -> Layout {
        let mut l = Layout::default();
        for s in strokes {
            l.stroke_starts.push(l.pieces.len());
            for w in s.windows(2) {
                l.pieces.push(LaidPiece {
                    a: w[0],
                    b: w[1],
                    lambda_mm3_per_mm: 1.0,
                });
            }
        }
        l
    }

    /// The definition, pixel by pixel, with a 4-connected flood fill.
    fn brute(l: &Layout, grid: Grid, w: f64, refine: usize) -> f64 {
        let p = grid.cell / refine as f64;
        let (cols, rows) = (grid.nx * refine, grid.ny * refine);
        let r2 = (w / 2.0) * (w / 2.0);
        let mut material = vec![false; cols * rows];
        for j in 0..rows {
            for i in 0..cols {
                let c = [(i as f64 + 0.5) * p, (j as f64 + 0.5) * p];
                material[j * cols + i] = l
                    .pieces
                    .iter()
                    .any(|s| s.a != s.b && dist2_point_segment(c, s.a, s.b) <= r2);
            }
        }
        let mut outside = vec![false; cols * rows];
        let mut stack: Vec<usize> = (0..cols * rows)
            .filter(|&k| {
                let (i, j) = (k % cols, k / cols);
                (i == 0 || j == 0 || i == cols - 1 || j == rows - 1) && !material[k]
            })
            .collect();
        for &k in &stack {
            outside[k] = true;
        }
        while let Some(k) = stack.pop() {
            let (i, j) = (k % cols, k / cols);
            let mut next = vec![];
            if i > 0 {
                next.push(k - 1)
            }
            if i + 1 < cols {
                next.push(k + 1)
            }
            if j > 0 {
                next.push(k - cols)
            }
            if j + 1 < rows {
                next.push(k + cols)
            }
            for q in next {
                if !material[q] && !outside[q] {
                    outside[q] = true;
                    stack.push(q);
                }
            }
        }
        let enclosed = (0..cols * rows)
            .filter(|&k| !material[k] && !outside[k])
            .count();
        enclosed as f64 * p * p
    }

    #[test]
    fn a_square_loop_encloses_what_the_pixel_definition_says() {
        let grid = Grid {
            nx: 12,
            ny: 10,
            cell: 1.0,
        };
        let l = layout(&[&[[2.0, 2.0], [9.3, 2.1], [9.0, 8.2], [2.4, 7.7], [2.0, 2.0]]]);
        let fast = InitialVoids::default().area_mm2(&l, grid, 1.5, 8);
        assert!(fast > 20.0);
        assert_eq!(fast, brute(&l, grid, 1.5, 8));
    }

    #[test]
    fn an_open_serpentine_encloses_nothing() {
        let grid = Grid {
            nx: 12,
            ny: 10,
            cell: 1.0,
        };
        let l = layout(&[&[
            [1.0, 1.0],
            [10.0, 1.0],
            [10.0, 4.0],
            [1.0, 4.0],
            [1.0, 7.0],
            [10.0, 7.0],
        ]]);
        assert_eq!(InitialVoids::default().area_mm2(&l, grid, 1.5, 8), 0.0);
    }

    #[test]
    fn crossing_strokes_and_a_loop_cut_by_the_grid_edge_match_the_definition() {
        let grid = Grid {
            nx: 12,
            ny: 10,
            cell: 1.0,
        };
        for strokes in [
            vec![
                vec![[1.0, 3.0], [11.0, 3.0]],
                vec![[1.0, 7.0], [11.0, 7.0]],
                vec![[3.0, 1.0], [3.0, 9.0]],
                vec![[8.0, 1.0], [8.5, 9.0]],
            ],
            vec![vec![[-1.0, 2.0], [6.0, 2.0], [6.0, 8.0], [-1.0, 8.0]]],
            vec![vec![
                [2.0, 2.0],
                [10.0, 5.0],
                [2.0, 8.0],
                [6.0, 1.0],
                [6.5, 9.5],
            ]],
        ] {
            let refs: Vec<&[Point]> = strokes.iter().map(|s| s.as_slice()).collect();
            let l = layout(&refs);
            assert_eq!(
                InitialVoids::default().area_mm2(&l, grid, 1.2, 6),
                brute(&l, grid, 1.2, 6),
                "{strokes:?}"
            );
        }
    }
}
