//! Chains and rings (`docs/cad.md`, "Reading"): open pieces (`LINE`,
//! `ARC`, open polylines) whose ends meet within the join tolerance are
//! joined, into rings for regions and into strokes for paths; rings of one
//! layer nest by containment into outer rings and holes.

use std::collections::HashMap;

use super::{Drawing, DrawingError, Geometry, Shape, ShapeSource, fmt_point};
use crate::geom::{Point, dist, ring_signed_area};

/// Spec: ends meet within 1e-6 × the drawing's extent, at most 0.001 mm.
pub fn join_tolerance_mm(extent_mm: f64) -> f64 {
    (1e-6 * extent_mm).min(0.001)
}

/// A region drawn on one layer: its outer ring and the rings nested in it
/// as holes, each with where it came from. `circle` is set when the outer
/// ring was a `CIRCLE` entity and it has no holes.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnRegion {
    pub source: ShapeSource,
    pub outer: Vec<Point>,
    pub holes: Vec<(ShapeSource, Vec<Point>)>,
    pub circle: Option<(Point, f64)>,
}

/// A stroke drawn on a path layer, in the order the drawing gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnStroke {
    pub source: ShapeSource,
    pub points: Vec<Point>,
}

/// One ring before nesting.
struct Ring {
    source: ShapeSource,
    points: Vec<Point>,
    circle: Option<(Point, f64)>,
}

/// The regions of `shapes`: closed shapes as they are, open pieces joined
/// into rings (an open end is an error naming it), then nested per layer.
/// `circle_ring` turns a `CIRCLE` into its polygon.
pub fn regions(
    drawing: &Drawing,
    shapes: &[Shape],
    join_tol_mm: f64,
    circle_ring: &dyn Fn(Point, f64) -> Vec<Point>,
) -> Result<Vec<DrawnRegion>, DrawingError> {
    let mut rings = Vec::new();
    let mut pieces = Vec::new();
    for shape in shapes {
        match &shape.geometry {
            Geometry::Ring(points) => rings.push(Ring {
                source: shape.source.clone(),
                points: points.clone(),
                circle: None,
            }),
            Geometry::Circle { center, radius } => rings.push(Ring {
                source: shape.source.clone(),
                points: circle_ring(*center, *radius),
                circle: Some((*center, *radius)),
            }),
            Geometry::Open(points) => pieces.push((shape.source.clone(), points.clone())),
            Geometry::Dot(_) => {}
        }
    }
    for chain in join(drawing, &pieces, join_tol_mm)? {
        if !chain.closed {
            let (a, b) = (chain.points[0], chain.points[chain.points.len() - 1]);
            return Err(drawing.entity_error(
                &chain.source,
                format!(
                    "an open chain ({}) does not close into a ring: its loose ends are at {} and \
                     {} mm, {:.6} mm apart; ends join when they meet within {} mm",
                    chain.members.join(" → "),
                    fmt_point(a),
                    fmt_point(b),
                    dist(a, b),
                    join_tol_mm
                ),
            ));
        }
        rings.push(Ring {
            source: chain.source,
            points: chain.points,
            circle: None,
        });
    }
    Ok(nest(rings))
}

/// The strokes of `shapes` in drawing order: open pieces joined where
/// their ends meet, closed shapes as closed strokes (first point repeated).
pub fn strokes(
    drawing: &Drawing,
    shapes: &[Shape],
    join_tol_mm: f64,
    circle_ring: &dyn Fn(Point, f64) -> Vec<Point>,
) -> Result<Vec<DrawnStroke>, DrawingError> {
    // Each shape's place in the drawing orders the strokes.
    let mut out: Vec<(usize, DrawnStroke)> = Vec::new();
    let mut pieces = Vec::new();
    let mut piece_order = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let closed = |mut points: Vec<Point>| {
            points.push(points[0]);
            DrawnStroke {
                source: shape.source.clone(),
                points,
            }
        };
        match &shape.geometry {
            Geometry::Ring(points) => out.push((i, closed(points.clone()))),
            Geometry::Circle { center, radius } => {
                out.push((i, closed(circle_ring(*center, *radius))))
            }
            Geometry::Open(points) => {
                pieces.push((shape.source.clone(), points.clone()));
                piece_order.push(i);
            }
            Geometry::Dot(_) => {}
        }
    }
    for chain in join(drawing, &pieces, join_tol_mm)? {
        let mut points = chain.points;
        if chain.closed {
            points.push(points[0]);
        }
        out.push((
            piece_order[chain.first_piece],
            DrawnStroke {
                source: chain.source,
                points,
            },
        ));
    }
    out.sort_by_key(|(i, _)| *i);
    Ok(out.into_iter().map(|(_, s)| s).collect())
}

/// Joined pieces: a ring (`closed`, no closing vertex) or an open chain.
struct Chain {
    source: ShapeSource,
    members: Vec<String>,
    points: Vec<Point>,
    closed: bool,
    first_piece: usize,
}

/// Joins pieces end to end. End `2i` is piece `i`'s start, `2i + 1` its
/// end; each end meets at most one other (three ends at a point would make
/// the ring ambiguous: an error). Found through a hash of the ends on a
/// grid of the tolerance, so the cost is linear in the pieces.
fn join(
    drawing: &Drawing,
    pieces: &[(ShapeSource, Vec<Point>)],
    tol: f64,
) -> Result<Vec<Chain>, DrawingError> {
    let end = |e: usize| {
        let points = &pieces[e / 2].1;
        if e.is_multiple_of(2) {
            points[0]
        } else {
            points[points.len() - 1]
        }
    };
    let h = tol.max(f64::MIN_POSITIVE);
    let key = |p: Point| ((p[0] / h).floor() as i64, (p[1] / h).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for e in 0..2 * pieces.len() {
        grid.entry(key(end(e))).or_default().push(e);
    }
    let mut partner: Vec<Option<usize>> = vec![None; 2 * pieces.len()];
    for e in 0..2 * pieces.len() {
        let p = end(e);
        let (kx, ky) = key(p);
        let mut near = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &f in grid.get(&(kx + dx, ky + dy)).into_iter().flatten() {
                    if f != e && dist(p, end(f)) <= tol {
                        near.push(f);
                    }
                }
            }
        }
        near.sort_unstable();
        match near.as_slice() {
            [] => {}
            [f] => partner[e] = Some(*f),
            _ => {
                let names: Vec<&str> = std::iter::once(e)
                    .chain(near.iter().copied())
                    .map(|f| pieces[f / 2].0.entity.as_str())
                    .collect();
                return Err(drawing.entity_error(
                    &pieces[e / 2].0,
                    format!(
                        "{} ends meet at {} mm ({}); a chain must pass each point once",
                        names.len(),
                        fmt_point(p),
                        names.join(", ")
                    ),
                ));
            }
        }
    }
    let mut used = vec![false; pieces.len()];
    let mut chains = Vec::new();
    // Open chains first, from their loose start, then the rings left.
    let starts = (0..2 * pieces.len())
        .filter(|&e| partner[e].is_none())
        .chain((0..pieces.len()).map(|i| 2 * i));
    for start in starts {
        if used[start / 2] {
            continue;
        }
        let mut chain = Chain {
            source: pieces[start / 2].0.clone(),
            members: Vec::new(),
            points: Vec::new(),
            closed: false,
            first_piece: start / 2,
        };
        let mut e = start;
        loop {
            let i = e / 2;
            used[i] = true;
            chain.members.push(pieces[i].0.entity.clone());
            let mut points = pieces[i].1.clone();
            if e % 2 == 1 {
                points.reverse();
            }
            let skip = usize::from(!chain.points.is_empty());
            chain.points.extend_from_slice(&points[skip..]);
            match partner[e ^ 1] {
                Some(next) if next == start => {
                    chain.closed = true;
                    chain.points.pop();
                    break;
                }
                Some(next) if !used[next / 2] => e = next,
                _ => break,
            }
        }
        chain.first_piece = chain.first_piece.min(start / 2);
        chains.push(chain);
    }
    Ok(chains)
}

/// Rings of one layer nest by containment: a ring inside an even number of
/// others is an outer ring, inside an odd number a hole of the smallest
/// ring around it. Rings of different layers never nest.
fn nest(rings: Vec<Ring>) -> Vec<DrawnRegion> {
    let bounds: Vec<[f64; 4]> = rings.iter().map(|r| bbox(&r.points)).collect();
    let area: Vec<f64> = rings
        .iter()
        .map(|r| ring_signed_area(&r.points).abs())
        .collect();
    let inside = |i: usize, j: usize| {
        let (a, b) = (bounds[i], bounds[j]);
        i != j
            && rings[i]
                .source
                .layer
                .eq_ignore_ascii_case(&rings[j].source.layer)
            && a[0] >= b[0]
            && a[1] >= b[1]
            && a[2] <= b[2]
            && a[3] <= b[3]
            && area[i] < area[j]
            && ring_inside(&rings[i].points, &rings[j].points)
    };
    let n = rings.len();
    let containers: Vec<Vec<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| inside(i, j)).collect())
        .collect();
    let mut regions: Vec<Option<DrawnRegion>> = vec![None; n];
    let mut parent_of = vec![None; n];
    for i in 0..n {
        if containers[i].len().is_multiple_of(2) {
            regions[i] = Some(DrawnRegion {
                source: rings[i].source.clone(),
                outer: rings[i].points.clone(),
                holes: Vec::new(),
                circle: rings[i].circle,
            });
        } else {
            let parent = containers[i]
                .iter()
                .copied()
                .filter(|&j| containers[j].len() + 1 == containers[i].len())
                .min_by(|&a, &b| area[a].total_cmp(&area[b]));
            parent_of[i] = parent;
        }
    }
    for i in 0..n {
        if let Some(p) = parent_of[i]
            && let Some(region) = regions[p].as_mut()
        {
            region
                .holes
                .push((rings[i].source.clone(), rings[i].points.clone()));
            region.circle = None;
        }
    }
    regions.into_iter().flatten().collect()
}

fn bbox(points: &[Point]) -> [f64; 4] {
    points
        .iter()
        .fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        })
}

/// True when `inner` lies inside `outer`: decided by the first vertex of
/// `inner` that is not on `outer`'s boundary (rings that cross are not
/// nested; the product's overlap rule refuses them later).
fn ring_inside(inner: &[Point], outer: &[Point]) -> bool {
    for &p in inner {
        match point_in_ring(p, outer) {
            Some(inside) => return inside,
            None => continue,
        }
    }
    false
}

/// Even–odd test; `None` when `p` lies on the ring.
fn point_in_ring(p: Point, ring: &[Point]) -> Option<bool> {
    let mut inside = false;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let within = p[0] >= a[0].min(b[0])
            && p[0] <= a[0].max(b[0])
            && p[1] >= a[1].min(b[1])
            && p[1] <= a[1].max(b[1]);
        if cross == 0.0 && within {
            return None;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    Some(inside)
}
