//! Region geometry: normalising rings, the circle's 64-gon, and the checks
//! of `docs/model.md §1` that need polygon algebra (validity, overlap,
//! leaving the domain), done with `geo` rather than hand-written booleans.
//!
//! Messages here say what is wrong; the caller adds which region and where
//! in the file.

use std::f64::consts::PI;

use geo::coordinate_position::CoordPos;
use geo::dimensions::Dimensions;
use geo::relate::IntersectionMatrix;
use geo::{
    Area, BooleanOps, Coord, Intersects, Line, LineString, Polygon, PreparedGeometry, Rect, Relate,
};

use super::clip::{ring_area_in_box, ring_in_box};
use super::{Circle, Region};
use crate::geom::{Point, dist, polyline_length, ring_signed_area};

/// Overlap below this share of the smaller area is touching, not
/// overlapping: `geo`'s booleans leave slivers of that order on shared edges.
pub const AREA_REL_TOL: f64 = 1e-9;

/// Vertices of a circle's polygon (spec §1, fixed).
pub const CIRCLE_VERTICES: usize = 64;

impl Circle {
    /// The regular 64-gon at `center + r·(cos 2πk/64, sin 2πk/64)`, CCW.
    pub fn polygon(&self) -> Vec<Point> {
        (0..CIRCLE_VERTICES)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / CIRCLE_VERTICES as f64;
                [
                    self.center[0] + self.radius * a.cos(),
                    self.center[1] + self.radius * a.sin(),
                ]
            })
            .collect()
    }
}

impl Region {
    /// Area in mm²: the outer ring's minus its holes'.
    pub fn area_mm2(&self) -> f64 {
        ring_signed_area(&self.outer).abs()
            - self
                .holes
                .iter()
                .map(|h| ring_signed_area(h).abs())
                .sum::<f64>()
    }

    /// `[xmin, ymin, xmax, ymax]` of the outer ring.
    pub fn bounds(&self) -> [f64; 4] {
        ring_bounds(&self.outer)
    }

    /// "polygon" or "circle", as the region was written.
    pub fn shape_name(&self) -> &'static str {
        if self.circle.is_some() {
            "circle"
        } else {
            "polygon"
        }
    }

    /// `cooling[1] (polygon)`, or `cooling[1] "pad left" (polygon)`: how
    /// messages name a region.
    pub fn label(&self) -> String {
        match &self.name {
            None => format!(
                "{}[{}] ({})",
                self.kind.table(),
                self.index,
                self.shape_name()
            ),
            Some(name) => format!(
                "{}[{}] \"{name}\" ({})",
                self.kind.table(),
                self.index,
                self.shape_name()
            ),
        }
    }

    /// The region's name in tables: its name, else `cooling[1]`.
    pub fn display_name(&self) -> String {
        match &self.name {
            Some(name) => name.clone(),
            None => format!("{}[{}]", self.kind.table(), self.index),
        }
    }

    pub(super) fn to_geo(&self) -> Polygon<f64> {
        Polygon::new(
            to_line_string(&self.outer),
            self.holes.iter().map(|h| to_line_string(h)).collect(),
        )
    }
}

pub(super) fn ring_bounds(ring: &[Point]) -> [f64; 4] {
    crate::geom::bounds(ring)
}

fn to_line_string(ring: &[Point]) -> LineString<f64> {
    LineString::from(ring.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>())
}

/// A geo ring back to our form: closing vertex and repeats dropped.
pub(super) fn from_line_string(ring: &LineString<f64>) -> Vec<Point> {
    dedup_ring(ring.coords().map(|c| [c.x, c.y]).collect())
}

pub(super) fn rect_polygon(b: [f64; 4]) -> Polygon<f64> {
    Rect::new(Coord { x: b[0], y: b[1] }, Coord { x: b[2], y: b[3] }).to_polygon()
}

fn fmt_point(p: Point) -> String {
    format!("[{}, {}]", p[0], p[1])
}

/// Drops a closing vertex equal to the first and consecutive repeats: they
/// change nothing about the shape (spec §1).
fn dedup_ring(mut ring: Vec<Point>) -> Vec<Point> {
    ring.dedup();
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    ring
}

/// Validates one ring as written and returns it counter-clockwise.
/// `role` names it in messages ("the outer ring", "hole 0").
pub(super) fn normalize_ring(points: Vec<Point>, role: &str) -> Result<Vec<Point>, String> {
    if let Some(p) = points
        .iter()
        .find(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(format!(
            "{role} has a vertex that is not a finite number: {p:?}"
        ));
    }
    let mut ring = dedup_ring(points);
    let mut distinct = ring.clone();
    distinct.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    distinct.dedup();
    if distinct.len() < 3 {
        return Err(format!(
            "{role} has {} distinct vertices; a ring needs at least 3",
            distinct.len()
        ));
    }
    if all_collinear(&ring) {
        return Err(format!(
            "{role} has zero area: its vertices lie on one line"
        ));
    }
    if distinct.len() < ring.len() {
        let repeated = repeated_vertex(&ring);
        return Err(format!(
            "{role} intersects itself: it passes through vertex {} twice",
            fmt_point(repeated)
        ));
    }
    check_simple(&ring, role)?;
    let area = ring_signed_area(&ring);
    if area == 0.0 {
        return Err(format!("{role} has zero area"));
    }
    if area < 0.0 {
        ring.reverse();
    }
    Ok(ring)
}

fn all_collinear(ring: &[Point]) -> bool {
    let p0 = ring[0];
    let far = ring
        .iter()
        .copied()
        .max_by(|a, b| {
            let da = (a[0] - p0[0]).hypot(a[1] - p0[1]);
            let db = (b[0] - p0[0]).hypot(b[1] - p0[1]);
            da.total_cmp(&db)
        })
        .expect("ring is not empty");
    let (ux, uy) = (far[0] - p0[0], far[1] - p0[1]);
    let len2 = ux * ux + uy * uy;
    ring.iter().all(|p| {
        let cross = ux * (p[1] - p0[1]) - uy * (p[0] - p0[0]);
        cross.abs() <= 1e-12 * len2
    })
}

fn repeated_vertex(ring: &[Point]) -> Point {
    for (i, p) in ring.iter().enumerate() {
        if ring[i + 1..].contains(p) {
            return *p;
        }
    }
    ring[0]
}

/// No two edges meet except neighbours at their shared vertex, and no
/// vertex folds an edge back over its neighbour (a spike).
///
/// Edges are swept in order of their left end, each tested only against
/// the edges whose x range it overlaps, so that an outline of 100 000
/// vertices is checked in a blink rather than in 5·10⁹ pair tests
/// (`docs/cad.md`); of all pairs that meet, the first in edge order is
/// reported, as a test of every pair would.
fn check_simple(ring: &[Point], role: &str) -> Result<(), String> {
    let n = ring.len();
    let edge = |i: usize| (ring[i], ring[(i + 1) % n]);
    let line = |i: usize| {
        let (a, b) = edge(i);
        Line::new(Coord { x: a[0], y: a[1] }, Coord { x: b[0], y: b[1] })
    };
    for i in 0..n {
        let (a, b) = edge(i);
        let c = ring[(i + 2) % n];
        let (ux, uy, vx, vy) = (b[0] - a[0], b[1] - a[1], c[0] - b[0], c[1] - b[1]);
        if ux * vy - uy * vx == 0.0 && ux * vx + uy * vy < 0.0 {
            return Err(format!(
                "{role} intersects itself: it folds back on itself at vertex {}",
                fmt_point(b)
            ));
        }
    }
    let span = |i: usize| {
        let (a, b) = edge(i);
        [
            a[0].min(b[0]),
            a[1].min(b[1]),
            a[0].max(b[0]),
            a[1].max(b[1]),
        ]
    };
    let spans: Vec<[f64; 4]> = (0..n).map(span).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| spans[i][0].total_cmp(&spans[j][0]).then(i.cmp(&j)));
    let neighbours = |i: usize, j: usize| {
        let (lo, hi) = (i.min(j), i.max(j));
        hi == lo + 1 || (lo == 0 && hi == n - 1)
    };
    let mut active: Vec<usize> = Vec::new();
    let mut first: Option<(usize, usize)> = None;
    for &j in &order {
        let sj = spans[j];
        active.retain(|&i| spans[i][2] >= sj[0]);
        for &i in &active {
            let si = spans[i];
            if i == j || neighbours(i, j) || si[1] > sj[3] || sj[1] > si[3] {
                continue;
            }
            if line(i).intersects(&line(j)) {
                let pair = (i.min(j), i.max(j));
                first = Some(first.map_or(pair, |f| f.min(pair)));
            }
        }
        active.push(j);
    }
    if let Some((i, j)) = first {
        let (a, b) = edge(i);
        let (c, d) = edge(j);
        return Err(format!(
            "{role} intersects itself: edge {}→{} meets edge {}→{}",
            fmt_point(a),
            fmt_point(b),
            fmt_point(c),
            fmt_point(d)
        ));
    }
    Ok(())
}

/// The rules between a region's outer ring and its holes (spec §1: a hole
/// outside its ring, or crossing it, is refused).
///
/// These are the ring-to-ring rules of `geo`'s polygon validation, through
/// its prepared (R-tree) `relate`; its per-ring self-intersection test
/// compares every pair of edges, and each ring has passed our own sweep
/// (`check_simple`) already.
pub(super) fn check_holes(outer: &[Point], holes: &[Vec<Point>]) -> Result<(), String> {
    if holes.is_empty() {
        return Ok(());
    }
    let hole = |i: usize| format!("hole {i}");
    let on_a_line = |m: &IntersectionMatrix| {
        m.get(CoordPos::OnBoundary, CoordPos::OnBoundary) == Dimensions::OneDimensional
    };
    let exterior = Polygon::new(to_line_string(outer), vec![]);
    let exterior = PreparedGeometry::from(&exterior);
    let rings: Vec<Polygon<f64>> = holes
        .iter()
        .map(|h| Polygon::new(to_line_string(h), vec![]))
        .collect();
    for (i, ring) in rings.iter().enumerate() {
        let prepared = PreparedGeometry::from(ring);
        let m = exterior.relate(&prepared);
        if !m.is_contains() {
            return Err(format!(
                "{} is not inside the outer ring (it lies outside it or crosses it)",
                hole(i)
            ));
        }
        if on_a_line(&m) {
            return Err(shared_stretch("the outer ring", &hole(i)));
        }
        for (j, other) in rings.iter().enumerate().skip(i + 1) {
            let m = prepared.relate(other);
            if m.get(CoordPos::Inside, CoordPos::Inside) == Dimensions::TwoDimensional {
                return Err(format!("{} and {} overlap", hole(i), hole(j)));
            }
            if on_a_line(&m) {
                return Err(shared_stretch(&hole(i), &hole(j)));
            }
        }
    }
    Ok(())
}

fn shared_stretch(a: &str, b: &str) -> String {
    format!(
        "{a} and {b} share a stretch of boundary; a hole must lie inside the outer ring \
         (draw a notch in the outer ring instead) and holes must not touch along a line"
    )
}

fn bounds_overlap(a: [f64; 4], b: [f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// `[xmin, ymin, xmax, ymax]` around both boxes.
fn union_bounds(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[2].max(b[2]),
        a[3].max(b[3]),
    ]
}

/// Perimeter of all rings, mm.
pub(super) fn perimeter_mm(region: &Region) -> f64 {
    std::iter::once(&region.outer)
        .chain(&region.holes)
        .map(|ring| polyline_length(ring) + dist(ring[ring.len() - 1], ring[0]))
        .sum()
}

/// How far an area from `geo`'s booleans may be off by rounding alone.
/// They run on i_overlay, which rounds every coordinate to a fixed-point
/// grid of step ≤ extent·2⁻³⁰ (extent: the larger side of both operands'
/// box), so an edge may move by a step and an area by about perimeter ×
/// step. Two shapes that share an edge with a vertex of one lying on an
/// edge of the other produce such a sliver; it is touching, not overlap.
pub(super) fn rounding_area_mm2(a: [f64; 4], b: [f64; 4], perimeters_mm: f64) -> f64 {
    let u = union_bounds(a, b);
    let extent = (u[2] - u[0]).max(u[3] - u[1]);
    4.0 * extent * 2f64.powi(-30) * perimeters_mm
}

/// Area of `a ∩ b` in mm², 0 when the bounding boxes do not overlap.
pub(super) fn overlap_area(a: &Region, b: &Region) -> f64 {
    if !bounds_overlap(a.bounds(), b.bounds()) {
        return 0.0;
    }
    a.to_geo().intersection(&b.to_geo()).unsigned_area()
}

/// True when `a` and `b` share positive area (spec §1: touching along an
/// edge or at a point is allowed).
pub(super) fn overlaps(a: &Region, b: &Region) -> bool {
    let tol = AREA_REL_TOL * a.area_mm2().min(b.area_mm2())
        + rounding_area_mm2(a.bounds(), b.bounds(), perimeter_mm(a) + perimeter_mm(b));
    overlap_area(a, b) > tol
}

/// Area of the region outside the rectangle `[xmin, ymin, xmax, ymax]`,
/// by the same exact clipping as the masks.
pub(super) fn area_outside(region: &Region, rect: [f64; 4]) -> f64 {
    let b = region.bounds();
    if b[0] >= rect[0] && b[1] >= rect[1] && b[2] <= rect[2] && b[3] <= rect[3] {
        return 0.0;
    }
    let inside: f64 = std::iter::once(&region.outer)
        .chain(&region.holes)
        .map(|ring| ring_area_in_box(ring, rect))
        .sum();
    (region.area_mm2() - inside).max(0.0)
}

/// A convex region without holes (a screw's circle, a rectangular
/// keep-out) clipped to a box by exact half-plane clipping, so that its
/// masks stay those of exact clipping; `None` for other regions (`geo`'s
/// booleans, which round to a fixed-point grid, cut those) or when nothing
/// of it is left in the box.
pub(super) fn convex_in_box(region: &Region, b: [f64; 4]) -> Option<Region> {
    if !region.holes.is_empty() || !is_convex(&region.outer) {
        return None;
    }
    let outer = dedup_ring(ring_in_box(&region.outer, b));
    if outer.len() < 3 || ring_signed_area(&outer) <= 0.0 {
        return None;
    }
    Some(Region {
        outer,
        circle: None,
        ..region.clone()
    })
}

/// A counter-clockwise ring that turns left (or goes straight) at every vertex.
fn is_convex(ring: &[Point]) -> bool {
    let n = ring.len();
    (0..n).all(|i| {
        let (a, b, c) = (ring[i], ring[(i + 1) % n], ring[(i + 2) % n]);
        (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) >= 0.0
    })
}
