//! Rings cut by axis-parallel lines (Sutherland–Hodgman), for the masks of
//! `raster` (`docs/model.md §1`, exact per-cell clipping) and the taboo
//! clip at the domain's edge.
//!
//! A ring cut to a band `lo ≤ coordinate ≤ hi` keeps only what each edge
//! emits, and an edge that lies wholly past either line emits nothing
//! (see [`clip_band`]). So the masks cut each band from the edges that
//! reach it ([`Bands`], an edge sweep bucketed per row, then per cell
//! column), not from the whole ring: the cost follows edges × bands they
//! cross, not vertices × cells, and the points written are the very ones
//! the two whole-ring clips would write, in the same order, so the areas
//! are the same to the bit.

use crate::geom::Point;

/// A half-plane bounded by an axis-parallel line: the side that is kept.
#[derive(Clone, Copy)]
pub enum Side {
    /// `x ≥ value`
    Right(f64),
    /// `x ≤ value`
    Left(f64),
    /// `y ≥ value`
    Above(f64),
    /// `y ≤ value`
    Below(f64),
}

impl Side {
    /// Signed distance into the kept side (≥ 0 is kept).
    fn depth(self, p: Point) -> f64 {
        match self {
            Side::Right(v) => p[0] - v,
            Side::Left(v) => v - p[0],
            Side::Above(v) => p[1] - v,
            Side::Below(v) => v - p[1],
        }
    }

    fn keeps(self, p: Point) -> bool {
        self.depth(p) >= 0.0
    }

    /// Where segment `a`–`b` crosses the boundary line, with the crossing
    /// coordinate set exactly on the line.
    fn crossing(self, a: Point, b: Point) -> Point {
        let (da, db) = (self.depth(a), self.depth(b));
        let t = da / (da - db);
        let lerp = |u: f64, v: f64| u + t * (v - u);
        match self {
            Side::Right(v) | Side::Left(v) => [v, lerp(a[1], b[1])],
            Side::Above(v) | Side::Below(v) => [lerp(a[0], b[0]), v],
        }
    }
}

/// One step of Sutherland–Hodgman: the edge from `prev` (kept or not) to
/// `p` writes its crossing and `p` if kept; returns whether `p` is kept.
fn step(side: Side, prev: Point, prev_in: bool, p: Point, out: &mut Vec<Point>) -> bool {
    let p_in = side.keeps(p);
    if p_in != prev_in {
        out.push(side.crossing(prev, p));
    }
    if p_in {
        out.push(p);
    }
    p_in
}

/// Sutherland–Hodgman: `ring` cut to one half-plane, written into `out`.
pub fn clip(ring: &[Point], out: &mut Vec<Point>, side: Side) {
    out.clear();
    let Some(&last) = ring.last() else { return };
    let (mut prev, mut prev_in) = (last, side.keeps(last));
    for &p in ring {
        prev_in = step(side, prev, prev_in, p, out);
        prev = p;
    }
}

/// `ring` cut to `lo`, then to `hi` (two half-planes whose lines are
/// parallel, `hi`'s inside `lo`'s kept side), from only the edges listed:
/// edge `k` runs from vertex `k − 1` (cyclically) to vertex `k`, and
/// `edges` must hold, in ring order, at least every edge that reaches the
/// band between the lines. Written into `out`, the same points as
/// `clip(lo)` then `clip(hi)` of the whole ring.
///
/// Why that holds: `clip(lo)` writes, per edge, its crossing of `lo` and
/// its end if kept; an edge wholly past `lo` writes nothing. `clip(hi)`
/// then sees, before an edge's first point, the edge's start when `lo`
/// keeps it (the edge before ended there), else a crossing of `lo`, which
/// lies on `lo`'s line and so inside `hi`; an edge wholly past `hi` goes
/// from outside to outside and writes nothing. So each edge's output
/// depends on the edge alone, and the edges left out write nothing.
pub fn clip_band(ring: &[Point], edges: &[u32], lo: Side, hi: Side, out: &mut Vec<Point>) {
    out.clear();
    let n = ring.len();
    for &k in edges {
        let k = k as usize;
        let (a, b) = (ring[(k + n - 1) % n], ring[k]);
        let (a_lo, b_lo) = (lo.keeps(a), lo.keeps(b));
        // What `clip(hi)` has seen last: `a`, or else a crossing of `lo`,
        // kept by `hi` (its position is then never read: the edge's first
        // point is also on `lo`'s line, kept too, so no crossing is cut).
        let (mut prev, mut prev_hi) = (a, !a_lo || hi.keeps(a));
        let crossing = (a_lo != b_lo).then(|| lo.crossing(a, b));
        for q in crossing.into_iter().chain(b_lo.then_some(b)) {
            prev_hi = step(hi, prev, prev_hi, q, out);
            prev = q;
        }
    }
}

/// A ring's edges bucketed by the bands of cells `first..=last` along one
/// axis that they may reach, each band's edges in ring order (a counting
/// sort: linear in the edges and the bands they cross).
#[derive(Default)]
pub struct Bands {
    first: usize,
    /// Band `b`'s edges are `edges[start[b - first]..start[b - first + 1]]`.
    start: Vec<usize>,
    edges: Vec<u32>,
}

impl Bands {
    /// Buckets `ring`'s edges by band along `axis` (0: x, 1: y) for bands
    /// `first..=last` of width `cell`. A band is widened by one on each side,
    /// so that rounding in `coordinate / cell` never leaves out an edge that
    /// touches it; an edge listed but not reaching the band writes nothing.
    pub fn build(&mut self, ring: &[Point], axis: usize, cell: f64, first: usize, last: usize) {
        let n = ring.len();
        let count = last + 1 - first;
        self.first = first;
        self.start.clear();
        self.start.resize(count + 1, 0);
        let span = |k: usize| {
            let (a, b) = (ring[(k + n - 1) % n][axis], ring[k][axis]);
            let lo = (a.min(b) / cell).floor() - 1.0;
            let hi = (a.max(b) / cell).floor() + 1.0;
            let lo = lo.max(first as f64);
            let hi = hi.min(last as f64);
            (lo <= hi).then(|| (lo as usize - first, hi as usize - first))
        };
        for k in 0..n {
            if let Some((lo, hi)) = span(k) {
                for b in lo..=hi {
                    self.start[b + 1] += 1;
                }
            }
        }
        for b in 0..count {
            self.start[b + 1] += self.start[b];
        }
        self.edges.clear();
        self.edges.resize(self.start[count], 0);
        let mut next = self.start[..count].to_vec();
        for k in 0..n {
            if let Some((lo, hi)) = span(k) {
                for b in lo..=hi {
                    self.edges[next[b]] = k as u32;
                    next[b] += 1;
                }
            }
        }
    }

    /// The edges that may reach band `b`, in ring order.
    pub fn of(&self, b: usize) -> &[u32] {
        let b = b - self.first;
        &self.edges[self.start[b]..self.start[b + 1]]
    }
}

/// Signed area of `ring ∩ box`, box `[xmin, ymin, xmax, ymax]`, mm².
pub fn ring_area_in_box(ring: &[Point], b: [f64; 4]) -> f64 {
    signed_area_about(&ring_in_box(ring, b), [b[0], b[1]])
}

/// `ring` clipped to the box `[xmin, ymin, xmax, ymax]` (Sutherland–
/// Hodgman): exactly `ring ∩ box` when the ring is convex; a concave ring
/// may keep degenerate bridge edges along the box (see `raster`).
pub fn ring_in_box(ring: &[Point], b: [f64; 4]) -> Vec<Point> {
    let (mut one, mut two) = (Vec::new(), Vec::new());
    clip(ring, &mut one, Side::Right(b[0]));
    clip(&one, &mut two, Side::Left(b[2]));
    clip(&two, &mut one, Side::Above(b[1]));
    clip(&one, &mut two, Side::Below(b[3]));
    two
}

/// Shoelace area with coordinates taken relative to `origin` (the cell's
/// corner), which keeps the rounding error relative to the cell, not the
/// domain.
pub fn signed_area_about(ring: &[Point], origin: Point) -> f64 {
    let n = ring.len();
    let mut twice = 0.0;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (ax, ay) = (a[0] - origin[0], a[1] - origin[1]);
        let (bx, by) = (b[0] - origin[0], b[1] - origin[1]);
        twice += ax * by - bx * ay;
    }
    0.5 * twice
}
