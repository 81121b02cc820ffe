//! Entities to plane shapes (`docs/cad.md`, "Reading"): polylines with
//! bulges, lines, arcs, circles, ellipses, splines and points, through
//! nested block inserts, in mm. Curves become polygons whose chord error
//! (the largest distance between the curve and its chord) is at most the
//! tolerance; their vertices lie on the curve.

use std::f64::consts::PI;

use dxf::entities::{Entity, EntityType};

use super::{Drawing, DrawingError, Geometry, Shape, ShapeSource, Shapes, layer_matches};
use crate::geom::Point;

/// Inserts nest at most this deep: past it a block that inserts itself
/// would never end.
const MAX_INSERT_DEPTH: usize = 16;

/// No curve is cut into more pieces than this (a tolerance far below the
/// drawing's scale would otherwise ask for billions).
const MAX_CURVE_PIECES: usize = 1 << 20;

/// `x' = a·x + b·y + e`, `y' = c·x + d·y + f`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    e: f64,
    f: f64,
}

impl Affine {
    fn scale(s: f64) -> Affine {
        Affine {
            a: s,
            b: 0.0,
            c: 0.0,
            d: s,
            e: 0.0,
            f: 0.0,
        }
    }

    fn apply(&self, p: Point) -> Point {
        [
            self.a * p[0] + self.b * p[1] + self.e,
            self.c * p[0] + self.d * p[1] + self.f,
        ]
    }

    /// `self ∘ inner`: `inner` first.
    fn then_inner(&self, inner: &Affine) -> Affine {
        Affine {
            a: self.a * inner.a + self.b * inner.c,
            b: self.a * inner.b + self.b * inner.d,
            c: self.c * inner.a + self.d * inner.c,
            d: self.c * inner.b + self.d * inner.d,
            e: self.a * inner.e + self.b * inner.f + self.e,
            f: self.c * inner.e + self.d * inner.f + self.f,
        }
    }

    /// How much the map stretches a length at most (for the tolerance in
    /// block coordinates).
    fn max_stretch(&self) -> f64 {
        let col = |x: f64, y: f64| x.hypot(y);
        col(self.a, self.c).max(col(self.b, self.d)) * std::f64::consts::SQRT_2
    }

    /// True when the map preserves circles (a similarity).
    fn is_similarity(&self) -> bool {
        let s1 = self.a.hypot(self.c);
        let s2 = self.b.hypot(self.d);
        let dot = self.a * self.b + self.c * self.d;
        (s1 - s2).abs() <= 1e-12 * s1.max(s2) && dot.abs() <= 1e-12 * s1 * s2
    }
}

/// Where one entity is being read: the transform to mm in world
/// coordinates, the layer an entity on layer `0` takes (inside a block,
/// the insert's), and the insert chain for messages.
#[derive(Clone)]
struct Context {
    to_mm: Affine,
    layer: Option<String>,
    via: String,
    depth: usize,
}

pub(super) fn collect(
    drawing: &Drawing,
    globs: &[String],
    tol_mm: f64,
    out: &mut Shapes,
) -> Result<(), DrawingError> {
    let root = Context {
        to_mm: Affine::scale(drawing.units.mm()),
        layer: None,
        via: String::new(),
        depth: 0,
    };
    for entity in drawing.dxf.entities() {
        if entity.common.is_in_paper_space {
            continue;
        }
        read_entity(drawing, entity, &root, globs, tol_mm, out)?;
    }
    Ok(())
}

fn entity_layer(entity: &Entity, ctx: &Context) -> String {
    match &ctx.layer {
        Some(outer) if entity.common.layer == "0" => outer.clone(),
        _ => entity.common.layer.clone(),
    }
}

fn read_entity(
    drawing: &Drawing,
    entity: &Entity,
    ctx: &Context,
    globs: &[String],
    tol_mm: f64,
    out: &mut Shapes,
) -> Result<(), DrawingError> {
    let layer = entity_layer(entity, ctx);
    let source = ShapeSource {
        layer: layer.clone(),
        entity: format!(
            "{} #{}{}",
            type_name(&entity.specific),
            entity.common.handle.as_string(),
            ctx.via
        ),
    };
    if let EntityType::Insert(insert) = &entity.specific {
        return read_insert(drawing, insert, &layer, &source, ctx, globs, tol_mm, out);
    }
    if !globs.iter().any(|g| layer_matches(g, &layer)) {
        return Ok(());
    }
    let error = |message: String| drawing.entity_error(&source, message);
    // Tolerance in the entity's own units, before the transform stretches it.
    let tol = tol_mm / ctx.to_mm.max_stretch();
    let ocs = |normal: &dxf::Vector| plane(normal).ok_or_else(|| error(not_flat(normal)));
    let geometry = match &entity.specific {
        // A LINE is given in world coordinates whatever its extrusion.
        EntityType::Line(line) => {
            Geometry::Open(vec![[line.p1.x, line.p1.y], [line.p2.x, line.p2.y]])
        }
        EntityType::Arc(arc) => {
            let t = ocs(&arc.normal)?;
            let (a0, a1) = (arc.start_angle.to_radians(), arc.end_angle.to_radians());
            let sweep = (a1 - a0).rem_euclid(2.0 * PI);
            let sweep = if sweep == 0.0 { 2.0 * PI } else { sweep };
            let c = [arc.center.x, arc.center.y];
            let mut pts = vec![on_circle(c, arc.radius, a0)];
            push_arc(&mut pts, c, arc.radius, a0, sweep, tol, true);
            Geometry::Open(map_all(&t, pts))
        }
        EntityType::Circle(circle) => {
            let t = ocs(&circle.normal)?;
            let to = ctx.to_mm.then_inner(&t);
            if !to.is_similarity() {
                // A circle through a stretching insert is an ellipse.
                let c = [circle.center.x, circle.center.y];
                let mut pts = vec![on_circle(c, circle.radius, 0.0)];
                push_arc(&mut pts, c, circle.radius, 0.0, 2.0 * PI, tol, false);
                Geometry::Ring(map_all(&to, pts))
            } else {
                let center = to.apply([circle.center.x, circle.center.y]);
                let radius = circle.radius * to.a.hypot(to.c);
                push(out, source, Geometry::Circle { center, radius });
                return Ok(());
            }
        }
        EntityType::Ellipse(ellipse) => {
            let t = ocs(&ellipse.normal)?;
            let (pts, closed) = ellipse_points(ellipse, tol);
            let pts = map_all(&t, pts);
            if closed {
                Geometry::Ring(pts)
            } else {
                Geometry::Open(pts)
            }
        }
        EntityType::LwPolyline(poly) => {
            let t = ocs(&poly.extrusion_direction)?;
            let vertices: Vec<(Point, f64)> = poly
                .vertices
                .iter()
                .map(|v| ([v.x, v.y], v.bulge))
                .collect();
            polyline_geometry(&vertices, poly.flags & 1 != 0, &t, tol)
        }
        EntityType::Polyline(poly) => {
            if poly.flags & (16 | 64) != 0 {
                return Err(error(
                    "a 3D mesh or polyface POLYLINE is no plane outline; draw the outline as a \
                     2D polyline"
                        .into(),
                ));
            }
            let t = ocs(&poly.normal)?;
            // Frame control points (flag 16) are not on the curve; the fit
            // vertices (flag 8) are.
            let vertices: Vec<(Point, f64)> = poly
                .vertices()
                .filter(|v| v.flags & 16 == 0)
                .map(|v| ([v.location.x, v.location.y], v.bulge))
                .collect();
            polyline_geometry(&vertices, poly.flags & 1 != 0, &t, tol)
        }
        EntityType::Spline(spline) => {
            let t = ocs(&spline.normal)?;
            let pts = super::spline::points(spline, tol).map_err(error)?;
            let closed = spline.flags & 1 != 0 || pts.first() == pts.last();
            let pts = map_all(&t, pts);
            if closed {
                Geometry::Ring(pts)
            } else {
                Geometry::Open(pts)
            }
        }
        EntityType::ModelPoint(point) => Geometry::Dot([point.location.x, point.location.y]),
        other => {
            *out.ignored.entry(type_name(other).to_string()).or_default() += 1;
            return Ok(());
        }
    };
    let geometry = match geometry {
        Geometry::Ring(p) => Geometry::Ring(map_all(&ctx.to_mm, p)),
        Geometry::Open(p) => Geometry::Open(map_all(&ctx.to_mm, p)),
        Geometry::Dot(p) => Geometry::Dot(ctx.to_mm.apply(p)),
        circle => circle,
    };
    push(out, source, geometry);
    Ok(())
}

fn push(out: &mut Shapes, source: ShapeSource, geometry: Geometry) {
    out.shapes.push(Shape { source, geometry });
}

#[allow(clippy::too_many_arguments)]
fn read_insert(
    drawing: &Drawing,
    insert: &dxf::entities::Insert,
    layer: &str,
    source: &ShapeSource,
    ctx: &Context,
    globs: &[String],
    tol_mm: f64,
    out: &mut Shapes,
) -> Result<(), DrawingError> {
    let error = |message: String| drawing.entity_error(source, message);
    if ctx.depth >= MAX_INSERT_DEPTH {
        return Err(error(format!(
            "block inserts nest deeper than {MAX_INSERT_DEPTH} levels (does block {} insert \
             itself?)",
            insert.name
        )));
    }
    let Some(block) = drawing
        .dxf
        .blocks()
        .find(|b| b.name.eq_ignore_ascii_case(&insert.name))
    else {
        return Err(error(format!(
            "inserts block \"{}\", which the drawing does not define",
            insert.name
        )));
    };
    let ocs = plane(&insert.extrusion_direction)
        .ok_or_else(|| error(not_flat(&insert.extrusion_direction)))?;
    let (s, c) = insert.rotation.to_radians().sin_cos();
    let (xs, ys) = (insert.x_scale_factor, insert.y_scale_factor);
    let base = [block.base_point.x, block.base_point.y];
    // DXF: scale about the block's base point, rotate, move to the insertion
    // point; a MINSERT repeats that along its rotated columns and rows.
    for row in 0..insert.row_count.max(1) {
        for col in 0..insert.column_count.max(1) {
            let (dx, dy) = (
                col as f64 * insert.column_spacing,
                row as f64 * insert.row_spacing,
            );
            let local = Affine {
                a: c * xs,
                b: -s * ys,
                c: s * xs,
                d: c * ys,
                e: insert.location.x + c * dx - s * dy,
                f: insert.location.y + s * dx + c * dy,
            };
            let local = local.then_inner(&Affine {
                a: 1.0,
                b: 0.0,
                c: 0.0,
                d: 1.0,
                e: -base[0],
                f: -base[1],
            });
            let inner = Context {
                to_mm: ctx.to_mm.then_inner(&ocs).then_inner(&local),
                layer: Some(layer.to_string()),
                via: format!(
                    "{} in block {} ({})",
                    ctx.via,
                    block.name,
                    source.entity.split(" in block").next().unwrap_or_default()
                ),
                depth: ctx.depth + 1,
            };
            for entity in &block.entities {
                read_entity(drawing, entity, &inner, globs, tol_mm, out)?;
            }
        }
    }
    Ok(())
}

fn not_flat(normal: &dxf::Vector) -> String {
    format!(
        "it is not drawn in the XY plane (its normal is ({}, {}, {})); a product is a plane \
         drawing seen from +Z",
        normal.x, normal.y, normal.z
    )
}

/// The object coordinate system of an entity drawn in the XY plane: the
/// identity for normal +Z, a mirror in x for −Z (DXF's arbitrary-axis rule).
fn plane(normal: &dxf::Vector) -> Option<Affine> {
    let len = (normal.x * normal.x + normal.y * normal.y + normal.z * normal.z).sqrt();
    if len == 0.0 || normal.x.hypot(normal.y) > 1e-9 * len {
        return None;
    }
    Some(Affine {
        a: normal.z.signum(),
        b: 0.0,
        c: 0.0,
        d: 1.0,
        e: 0.0,
        f: 0.0,
    })
}

fn map_all(t: &Affine, pts: Vec<Point>) -> Vec<Point> {
    pts.into_iter().map(|p| t.apply(p)).collect()
}

fn on_circle(c: Point, r: f64, angle: f64) -> Point {
    [c[0] + r * angle.cos(), c[1] + r * angle.sin()]
}

/// Pieces for an arc of radius `r` and `sweep` (radians, either sign) so
/// that the chord error `r·(1 − cos(θ/2))` is at most `tol`.
pub fn arc_pieces(r: f64, sweep: f64, tol: f64) -> usize {
    let max_step = if tol >= r {
        PI
    } else {
        2.0 * (1.0 - tol / r).acos()
    };
    ((sweep.abs() / max_step).ceil() as usize).clamp(1, MAX_CURVE_PIECES)
}

/// Pushes the arc's vertices after its start; the end vertex too when
/// `with_end`.
fn push_arc(
    out: &mut Vec<Point>,
    c: Point,
    r: f64,
    start: f64,
    sweep: f64,
    tol: f64,
    with_end: bool,
) {
    let n = arc_pieces(r, sweep, tol);
    for k in 1..n {
        out.push(on_circle(c, r, start + sweep * k as f64 / n as f64));
    }
    if with_end {
        out.push(on_circle(c, r, start + sweep));
    }
}

/// A polyline's vertices with bulges (`tan(sweep/4)`, positive CCW) as
/// flattened points; a bulge arc ends exactly on the next vertex.
fn polyline_geometry(vertices: &[(Point, f64)], closed: bool, t: &Affine, tol: f64) -> Geometry {
    let mut pts = Vec::with_capacity(vertices.len());
    let n = vertices.len();
    let edges = if closed { n } else { n.saturating_sub(1) };
    for i in 0..n {
        let (p, bulge) = vertices[i];
        pts.push(p);
        if i < edges && bulge != 0.0 {
            let q = vertices[(i + 1) % n].0;
            push_bulge(&mut pts, p, q, bulge, tol);
        }
    }
    let pts = map_all(t, pts);
    if closed {
        Geometry::Ring(pts)
    } else {
        Geometry::Open(pts)
    }
}

/// The interior vertices of the bulge arc from `p` to `q`.
fn push_bulge(out: &mut Vec<Point>, p: Point, q: Point, bulge: f64, tol: f64) {
    let chord = (q[0] - p[0]).hypot(q[1] - p[1]);
    if chord == 0.0 {
        return;
    }
    let sweep = 4.0 * bulge.atan();
    let r = chord / (2.0 * (sweep / 2.0).sin().abs());
    // The centre lies on the chord's perpendicular bisector, on the left of
    // p→q for a CCW (positive) bulge of less than a half turn.
    let (mx, my) = ((p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0);
    let (ux, uy) = ((q[0] - p[0]) / chord, (q[1] - p[1]) / chord);
    let h = r * (sweep / 2.0).cos() * sweep.signum();
    let c = [mx - uy * h, my + ux * h];
    let start = (p[1] - c[1]).atan2(p[0] - c[0]);
    push_arc(out, c, r, start, sweep, tol, false);
}

/// The ellipse as points on it, and whether it is a full ellipse. The
/// chord error of a parameter step `dt` is at most `dt²/8 · |P''| ≤
/// dt²/8 · a` (a: the major semi-axis).
fn ellipse_points(e: &dxf::entities::Ellipse, tol: f64) -> (Vec<Point>, bool) {
    let (mx, my) = (e.major_axis.x, e.major_axis.y);
    let a = mx.hypot(my);
    let (nx, ny) = (-my * e.minor_axis_ratio, mx * e.minor_axis_ratio);
    let c = [e.center.x, e.center.y];
    let at = |t: f64| {
        let (s, co) = t.sin_cos();
        [c[0] + co * mx + s * nx, c[1] + co * my + s * ny]
    };
    let mut sweep = (e.end_parameter - e.start_parameter).rem_euclid(2.0 * PI);
    let full = sweep == 0.0 || (sweep - 2.0 * PI).abs() < 1e-12;
    if full {
        sweep = 2.0 * PI;
    }
    let dt = (8.0 * tol / a).sqrt();
    let n = ((sweep / dt).ceil() as usize).clamp(if full { 3 } else { 1 }, MAX_CURVE_PIECES);
    let last = if full { n - 1 } else { n };
    let pts = (0..=last)
        .map(|k| at(e.start_parameter + sweep * k as f64 / n as f64))
        .collect();
    (pts, full)
}

/// The DXF name of an entity type, for messages and the ignored count.
fn type_name(entity: &EntityType) -> &'static str {
    match entity {
        EntityType::Line(_) => "LINE",
        EntityType::Arc(_) => "ARC",
        EntityType::Circle(_) => "CIRCLE",
        EntityType::Ellipse(_) => "ELLIPSE",
        EntityType::LwPolyline(_) => "LWPOLYLINE",
        EntityType::Polyline(_) => "POLYLINE",
        EntityType::Spline(_) => "SPLINE",
        EntityType::ModelPoint(_) => "POINT",
        EntityType::Insert(_) => "INSERT",
        EntityType::Text(_) => "TEXT",
        EntityType::MText(_) => "MTEXT",
        EntityType::RotatedDimension(_)
        | EntityType::RadialDimension(_)
        | EntityType::DiameterDimension(_)
        | EntityType::AngularThreePointDimension(_)
        | EntityType::OrdinateDimension(_) => "DIMENSION",
        EntityType::Solid(_) => "SOLID",
        EntityType::Leader(_) => "LEADER",
        EntityType::Region(_) => "REGION",
        EntityType::Image(_) => "IMAGE",
        EntityType::Attribute(_) => "ATTRIB",
        EntityType::AttributeDefinition(_) => "ATTDEF",
        _ => "other entity",
    }
}
