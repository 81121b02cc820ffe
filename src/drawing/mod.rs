//! CAD drawings (DXF) as regions and paths (`docs/cad.md`).
//!
//! Engineers have the part in CAD; this module reads the drawing through the
//! `dxf` crate and turns the entities of chosen layers into plane shapes in
//! millimetres: curves flattened to the chord-error rule, block inserts
//! resolved, loose `LINE`/`ARC` chains joined into rings (`rings.rs`), and
//! rings nested into regions with holes. It knows nothing of products: the
//! product reader maps layers to cooling and taboo regions, the importer
//! maps a layer to strokes and dots.
//!
//! Every shape keeps its source (layer, entity type and handle, and the
//! insert it came through), so that each error names where to look.

mod expert;
mod flatten;
pub mod glob;
mod rings;
mod spline;

pub use expert::{ExpertLayers, PATH_CHORD_TOL_MM, StrokeOrder, expert_path};
pub use flatten::arc_pieces;
pub use glob::layer_matches;
pub use rings::{DrawnRegion, DrawnStroke, join_tolerance_mm, regions, strokes};

use std::collections::BTreeMap;

use crate::geom::Point;

/// Why a drawing, or a layer of it, was refused.
#[derive(Debug, thiserror::Error)]
pub enum DrawingError {
    #[error("{file}: cannot read the drawing: {message}")]
    Read { file: String, message: String },
    /// A rule broken by one entity (or a chain of them).
    #[error("{file}: layer {layer}, {source_name}: {message}")]
    Entity {
        file: String,
        layer: String,
        source_name: String,
        message: String,
    },
    /// A rule about the drawing or a layer as a whole.
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
}

/// Drawing units (`$INSUNITS`) that a product can be drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    Inch,
    Millimetre,
    Centimetre,
    Metre,
    Micrometre,
}

impl Units {
    pub const NAMES: &'static str = "mm, cm, m, um, inch";

    /// Millimetres per drawing unit.
    pub fn mm(self) -> f64 {
        match self {
            Units::Inch => 25.4,
            Units::Millimetre => 1.0,
            Units::Centimetre => 10.0,
            Units::Metre => 1000.0,
            Units::Micrometre => 1e-3,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Inch => "inch",
            Units::Millimetre => "mm",
            Units::Centimetre => "cm",
            Units::Metre => "m",
            Units::Micrometre => "um",
        }
    }

    /// `mm`, `cm`, `m`, `um` (or `µm`), `inch` (or `in`).
    pub fn from_name(name: &str) -> Option<Units> {
        Some(match name.to_ascii_lowercase().as_str() {
            "inch" | "in" | "inches" => Units::Inch,
            "mm" => Units::Millimetre,
            "cm" => Units::Centimetre,
            "m" => Units::Metre,
            "um" | "µm" | "micron" => Units::Micrometre,
            _ => return None,
        })
    }
}

/// Where a shape came from, for messages: `LWPOLYLINE #2F` or
/// `CIRCLE #31 in block SCREW (INSERT #40)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeSource {
    pub layer: String,
    pub entity: String,
}

/// One entity of the drawing as plane geometry in mm, in the drawing's
/// coordinates (not yet moved to the product's origin).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    pub source: ShapeSource,
    pub geometry: Geometry,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A closed polyline, spline or ellipse, flattened; no closing vertex.
    Ring(Vec<Point>),
    /// A `CIRCLE` entity, kept as a circle (spec: a drawn screw hole is the
    /// typed one).
    Circle { center: Point, radius: f64 },
    /// A piece of a chain: `LINE`, `ARC`, open polyline, open curve.
    Open(Vec<Point>),
    /// A `POINT` entity.
    Dot(Point),
}

/// The entities of the mapped layers, and what was not used.
#[derive(Debug, Clone, Default)]
pub struct Shapes {
    pub shapes: Vec<Shape>,
    /// Entities on those layers that the spec ignores, by type.
    pub ignored: BTreeMap<String, usize>,
}

impl Shapes {
    /// `[xmin, ymin, xmax, ymax]` of every shape (mm).
    pub fn bounds(&self) -> [f64; 4] {
        let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
        let mut add = |p: Point| {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        };
        for shape in &self.shapes {
            match &shape.geometry {
                Geometry::Ring(pts) | Geometry::Open(pts) => pts.iter().for_each(|&p| add(p)),
                Geometry::Circle { center, radius } => {
                    add([center[0] - radius, center[1] - radius]);
                    add([center[0] + radius, center[1] + radius]);
                }
                Geometry::Dot(p) => add(*p),
            }
        }
        b
    }

    /// The larger side of `bounds` (mm): the drawing's extent for the join
    /// tolerance.
    pub fn extent_mm(&self) -> f64 {
        let b = self.bounds();
        (b[2] - b[0]).max(b[3] - b[1]).max(0.0)
    }
}

/// A circle as a polygon with chord error at most `tol_mm`, vertices on it
/// (at least 8).
pub fn circle_polygon(center: Point, radius: f64, tol_mm: f64) -> Vec<Point> {
    let n = arc_pieces(radius, 2.0 * std::f64::consts::PI, tol_mm).max(8);
    (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect()
}

/// A loaded drawing and its units.
pub struct Drawing {
    pub file: String,
    dxf: dxf::Drawing,
    pub units: Units,
    /// True when the drawing gave no units and mm was assumed (the report
    /// says so).
    pub units_assumed: bool,
}

impl Drawing {
    /// Reads an ASCII or binary DXF file. `units` overrides `$INSUNITS`.
    pub fn load(path: &std::path::Path, units: Option<Units>) -> Result<Drawing, DrawingError> {
        let file = path.display().to_string();
        let dxf = dxf::Drawing::load_file(path).map_err(|e| DrawingError::Read {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Drawing::from_dxf(dxf, &file, units)
    }

    /// A drawing already parsed (tests write one with the `dxf` crate).
    pub fn from_dxf(
        dxf: dxf::Drawing,
        file: &str,
        units: Option<Units>,
    ) -> Result<Drawing, DrawingError> {
        use dxf::enums::Units as U;
        let (units, units_assumed) = match (units, dxf.header.default_drawing_units) {
            (Some(u), _) => (u, false),
            (None, U::Unitless) => (Units::Millimetre, true),
            (None, U::Inches) => (Units::Inch, false),
            (None, U::Millimeters) => (Units::Millimetre, false),
            (None, U::Centimeters) => (Units::Centimetre, false),
            (None, U::Meters) => (Units::Metre, false),
            (None, U::Microns) => (Units::Micrometre, false),
            (None, other) => {
                return Err(DrawingError::Invalid {
                    file: file.to_string(),
                    message: format!(
                        "the drawing's units ($INSUNITS) are {other:?}, which a product is not \
                         drawn in; accepted: {} (override with `units = \"mm\"` in [drawing] \
                         or --units)",
                        Units::NAMES
                    ),
                });
            }
        };
        Ok(Drawing {
            file: file.to_string(),
            dxf,
            units,
            units_assumed,
        })
    }

    /// The layer names of the drawing: its layer table and every layer an
    /// entity is on, sorted, each once.
    pub fn layer_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .dxf
            .layers()
            .map(|l| l.name.clone())
            .chain(self.dxf.entities().map(|e| e.common.layer.clone()))
            .collect();
        names.sort_by_key(|n| n.to_ascii_lowercase());
        names.dedup_by(|a, b| a.eq_ignore_ascii_case(b));
        names
    }

    /// The model-space entities on layers matching `globs` (case-insensitive),
    /// in mm, curves flattened to a chord error of at most `chord_tol_mm`.
    /// A glob that matches no layer of the drawing is an error, and so is a
    /// layer with nothing usable on it.
    pub fn shapes(&self, globs: &[String], chord_tol_mm: f64) -> Result<Shapes, DrawingError> {
        let names = self.layer_names();
        for glob in globs {
            if !names.iter().any(|n| layer_matches(glob, n)) {
                return Err(self.invalid(format!(
                    "no layer matches \"{glob}\"; the drawing's layers are: {}",
                    names.join(", ")
                )));
            }
        }
        let mut out = Shapes::default();
        flatten::collect(self, globs, chord_tol_mm, &mut out)?;
        for glob in globs {
            let used = out
                .shapes
                .iter()
                .any(|s| layer_matches(glob, &s.source.layer));
            if !used {
                let ignored = if out.ignored.is_empty() {
                    String::new()
                } else {
                    format!(" (ignored there: {})", ignored_text(&out.ignored))
                };
                return Err(self.invalid(format!(
                    "layer \"{glob}\" is empty: it has no polyline, line, arc, circle, ellipse, \
                     spline or point in model space{ignored}"
                )));
            }
        }
        Ok(out)
    }

    fn invalid(&self, message: String) -> DrawingError {
        DrawingError::Invalid {
            file: self.file.clone(),
            message,
        }
    }

    fn entity_error(&self, source: &ShapeSource, message: String) -> DrawingError {
        DrawingError::Entity {
            file: self.file.clone(),
            layer: source.layer.clone(),
            source_name: source.entity.clone(),
            message,
        }
    }
}

/// `TEXT ×2, DIMENSION ×1`: the ignored entities as a report line.
pub fn ignored_text(ignored: &BTreeMap<String, usize>) -> String {
    ignored
        .iter()
        .map(|(k, n)| format!("{k} ×{n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A point as messages show it.
fn fmt_point(p: Point) -> String {
    format!("({:.6}, {:.6})", p[0], p[1])
}
