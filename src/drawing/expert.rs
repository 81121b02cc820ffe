//! Expert paths from a drawing (`docs/cad.md`, "Expert paths from a
//! drawing"): the paper took its expert paths "directly from the
//! coordinates of the technical drawing"; here a layer's polylines, lines
//! and arcs are the strokes and a dots layer's points the dots.

use super::{Drawing, DrawingError, Geometry, circle_polygon, join_tolerance_mm, strokes};
use crate::geom::{Point, dist};
use crate::path::{Dot, Path};

/// Chord error of drawn path curves (mm): far below any bead width, so a
/// path's arcs are laid as drawn.
pub const PATH_CHORD_TOL_MM: f64 = 0.005;

/// The order strokes are dispensed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StrokeOrder {
    /// As the drawing lists them (the order they were drawn in).
    Drawing,
    /// From the start point, always the stroke whose nearer end is nearest,
    /// run from that end.
    Nearest { start: Point },
}

/// What to read from the drawing, and where its product origin is.
pub struct ExpertLayers {
    pub strokes: Vec<String>,
    pub dots: Vec<String>,
    pub dot_volume_mm3: Option<f64>,
    pub order: StrokeOrder,
    /// Drawing coordinates (drawing units) of the product's origin.
    pub origin: Point,
}

/// The path drawn on the layers, in product coordinates. No amount is set:
/// the product's default applies unless the caller sets one.
pub fn expert_path(drawing: &Drawing, layers: &ExpertLayers) -> Result<Path, DrawingError> {
    let scale = drawing.units.mm();
    let origin = [layers.origin[0] * scale, layers.origin[1] * scale];
    let shift = |p: Point| [p[0] - origin[0], p[1] - origin[1]];
    let mut path = Path::default();
    if !layers.strokes.is_empty() {
        let shapes = drawing.shapes(&layers.strokes, PATH_CHORD_TOL_MM)?;
        let circle = |c: Point, r: f64| circle_polygon(c, r, PATH_CHORD_TOL_MM);
        let tol = join_tolerance_mm(shapes.extent_mm());
        let drawn = strokes(drawing, &shapes.shapes, tol, &circle)?;
        let mut list: Vec<Vec<Point>> = drawn
            .into_iter()
            .map(|s| s.points.into_iter().map(shift).collect())
            .collect();
        if let StrokeOrder::Nearest { start } = layers.order {
            list = nearest_next(list, start);
        }
        path.strokes = list;
    }
    if !layers.dots.is_empty() {
        let Some(volume) = layers.dot_volume_mm3 else {
            return Err(DrawingError::Invalid {
                file: drawing.file.clone(),
                message: "dots need a volume: give the volume of each dot (mm³)".into(),
            });
        };
        let shapes = drawing.shapes(&layers.dots, PATH_CHORD_TOL_MM)?;
        for shape in &shapes.shapes {
            let at = match &shape.geometry {
                Geometry::Dot(p) => *p,
                Geometry::Circle { center, .. } => *center,
                _ => {
                    return Err(drawing.entity_error(
                        &shape.source,
                        "a dots layer holds POINTs or small circles (a dot at each centre); \
                         draw strokes on the path layer"
                            .into(),
                    ));
                }
            };
            path.dots.push(Dot {
                at: shift(at),
                volume_mm3: volume,
            });
        }
    }
    Ok(path)
}

/// Greedy nearest-next order: deterministic, ties broken by drawing order.
fn nearest_next(mut left: Vec<Vec<Point>>, start: Point) -> Vec<Vec<Point>> {
    let mut out = Vec::with_capacity(left.len());
    let mut at = start;
    while !left.is_empty() {
        let mut best = (f64::INFINITY, 0, false);
        for (i, s) in left.iter().enumerate() {
            let (d0, d1) = (dist(at, s[0]), dist(at, s[s.len() - 1]));
            if d0 < best.0 {
                best = (d0, i, false);
            }
            if d1 < best.0 {
                best = (d1, i, true);
            }
        }
        let mut stroke = left.remove(best.1);
        if best.2 {
            stroke.reverse();
        }
        at = stroke[stroke.len() - 1];
        out.push(stroke);
    }
    out
}
