//! The `[drawing]` table (`docs/cad.md`, "Mapping layers to regions"): a
//! product's regions read from a DXF drawing's layers, moved so that the
//! drawing's `origin` is the domain's, and, without a `[domain]`, the
//! domain grown around them by `margin`.
//!
//! Drawn regions then pass every rule of `docs/model.md §1` like typed
//! ones; their name is `LAYER: ENTITY #HANDLE`, so that every message
//! says where in the drawing to look.

use std::ops::Range;
use std::path::Path as FsPath;

use super::geometry::{self, normalize_ring};
use super::toml_read::{Table, fmt_num};
use super::{Circle, Domain, ProductError, Region, RegionKind};
use crate::drawing::{self, Drawing, DrawnRegion, Units};
use crate::geom::Point;

/// Default growth of the drawn extent into a domain (mm).
pub const DEFAULT_MARGIN_MM: f64 = 5.0;

/// The chord error of drawn curves is at most `cell / CHORD_CELL_FRACTION`.
pub const CHORD_CELL_FRACTION: f64 = 20.0;

/// Chord error of the first pass that finds the extent before the cell is
/// known (mm): far below any cell's twentieth.
const EXTENT_CHORD_TOL_MM: f64 = 1e-4;

/// What a `[drawing]` table gives the product.
pub(super) struct Drawn {
    pub domain: Domain,
    pub cooling: Vec<(Region, Range<usize>)>,
    pub taboo: Vec<(Region, Range<usize>)>,
    /// Said on load: assumed units, ignored entities.
    pub notes: Vec<String>,
}

/// The layers, origin and units of a `[drawing]` table, for the drawing
/// read on its own (`product from-dxf`).
pub struct DrawingMap {
    pub cooling: Vec<String>,
    pub taboo: Vec<String>,
    /// Layers whose regions are vents (`docs/model.md §1`): their taboo
    /// zones let air out, and so do their cooling regions' holes.
    pub vent: Vec<String>,
    /// Drawing coordinates (drawing units) of the domain's origin.
    pub origin: Option<Point>,
    pub margin_mm: f64,
}

/// Regions drawn for a product, before the rules between regions.
pub struct DrawnRegions {
    pub domain: Domain,
    pub cooling: Vec<Region>,
    pub taboo: Vec<Region>,
    pub notes: Vec<String>,
    /// The layer of each cooling region, in `cooling` order (`product
    /// from-dxf --min-coverage LAYER=SHARE` sets floors by layer).
    pub cooling_layers: Vec<String>,
}

pub(super) fn read(
    t: &Table<'_, '_>,
    domain: Option<Domain>,
    first_index: [usize; 2],
) -> Result<Drawn, ProductError> {
    let src = t.src;
    t.check_keys(&[
        "file", "cooling", "taboo", "vent", "origin", "units", "margin",
    ])?;
    let file_field = t.require("file")?;
    let file = file_field.string(src)?;
    let path = FsPath::new(src.file)
        .parent()
        .unwrap_or(FsPath::new(""))
        .join(file);
    let layers = |key: &str| -> Result<Vec<String>, ProductError> {
        let Some(field) = t.get(key) else {
            return Ok(Vec::new());
        };
        field
            .items(src)?
            .iter()
            .map(|item| item.string(src).map(String::from))
            .collect()
    };
    let units = match t.get("units") {
        None => None,
        Some(field) => {
            let name = field.string(src)?;
            Some(Units::from_name(name).ok_or_else(|| {
                src.error(
                    &field.span,
                    format!(
                        "{} = \"{name}\" is not a unit; accepted: {}",
                        field.name,
                        Units::NAMES
                    ),
                )
            })?)
        }
    };
    let map = DrawingMap {
        cooling: layers("cooling")?,
        taboo: layers("taboo")?,
        vent: layers("vent")?,
        origin: t.get("origin").map(|f| f.point(src)).transpose()?,
        margin_mm: match t.get("margin") {
            Some(field) => {
                let m = field.number(src)?;
                if m < 0.0 {
                    return Err(src.error(
                        &field.span,
                        format!("{} must be ≥ 0 mm, found {}", field.name, fmt_num(m)),
                    ));
                }
                m
            }
            None => DEFAULT_MARGIN_MM,
        },
    };
    if map.cooling.is_empty() && map.taboo.is_empty() {
        return Err(src.error(
            &t.span,
            "[drawing] maps no layer: give `cooling = [\"LAYER\", ...]` and/or \
             `taboo = [\"LAYER\", ...]`",
        ));
    }
    let at_file = |e: drawing::DrawingError| src.error(&file_field.span, e.to_string());
    let drawing = Drawing::load(&path, units).map_err(at_file)?;
    let drawn = regions_of(&drawing, &map, domain, first_index).map_err(|e| match e {
        RegionError::Drawing(e) => at_file(e),
        RegionError::Rule(m) => src.error(&t.span, m),
    })?;
    let span = t.span.clone();
    let with_span = |regions: Vec<Region>| regions.into_iter().map(|r| (r, span.clone())).collect();
    Ok(Drawn {
        domain: drawn.domain,
        cooling: with_span(drawn.cooling),
        taboo: with_span(drawn.taboo),
        notes: drawn.notes,
    })
}

/// Why a drawing's layers do not make regions.
pub enum RegionError {
    Drawing(drawing::DrawingError),
    /// A rule of spec §1 broken by one drawn ring (the message names it).
    Rule(String),
}

/// The regions of the mapped layers, in product coordinates. `domain`, when
/// given, fixes the cell (and so the chord error); otherwise the domain is
/// the drawn extent grown by the margin. `first_index`: how many cooling and
/// taboo regions were typed before.
pub fn regions_of(
    drawing: &Drawing,
    map: &DrawingMap,
    domain: Option<Domain>,
    first_index: [usize; 2],
) -> Result<DrawnRegions, RegionError> {
    let scale = drawing.units.mm();
    let all: Vec<String> = map.cooling.iter().chain(&map.taboo).cloned().collect();
    let domain = match domain {
        Some(d) => d,
        None => {
            let shapes = drawing
                .shapes(&all, EXTENT_CHORD_TOL_MM)
                .map_err(RegionError::Drawing)?;
            let [x0, y0, x1, y1] = shapes.bounds();
            let origin = map
                .origin
                .map_or([x0 - map.margin_mm, y0 - map.margin_mm], |o| {
                    [o[0] * scale, o[1] * scale]
                });
            let width = x1 + map.margin_mm - origin[0];
            let height = y1 + map.margin_mm - origin[1];
            if !(width > 0.0 && height > 0.0) {
                return Err(RegionError::Rule(format!(
                    "the drawn regions end left of or below the origin ({}, {}): the domain \
                     would be {} × {} mm; move `origin` to the part's lower-left corner",
                    origin[0] / scale,
                    origin[1] / scale,
                    fmt_num(width),
                    fmt_num(height)
                )));
            }
            let domain = Domain {
                width,
                height,
                cell: width.max(height) / 50.0,
            };
            return regions_in(drawing, map, domain, origin)
                .map(|mut d| {
                    d.notes.push(format!(
                        "the domain is the drawn extent grown by {} mm: {} × {} mm, origin at \
                         drawing point ({}, {})",
                        map.margin_mm,
                        fmt_num(width),
                        fmt_num(height),
                        origin[0] / scale,
                        origin[1] / scale
                    ));
                    d
                })
                .and_then(|d| renumber(d, first_index));
        }
    };
    let origin = map
        .origin
        .map_or([0.0, 0.0], |o| [o[0] * scale, o[1] * scale]);
    regions_in(drawing, map, domain, origin).and_then(|d| renumber(d, first_index))
}

fn renumber(mut d: DrawnRegions, first_index: [usize; 2]) -> Result<DrawnRegions, RegionError> {
    for (regions, first) in [
        (&mut d.cooling, first_index[0]),
        (&mut d.taboo, first_index[1]),
    ] {
        for (i, r) in regions.iter_mut().enumerate() {
            r.index = first + i;
        }
    }
    Ok(d)
}

fn regions_in(
    drawing: &Drawing,
    map: &DrawingMap,
    domain: Domain,
    origin_mm: Point,
) -> Result<DrawnRegions, RegionError> {
    let tol = domain.cell / CHORD_CELL_FRACTION;
    let mut notes = Vec::new();
    if drawing.units_assumed {
        notes.push(format!(
            "{}: the drawing gives no units ($INSUNITS): assumed mm (say `units = \"inch\"` in \
             [drawing], or --units, if it is not)",
            drawing.file
        ));
    }
    let mut out = [Vec::new(), Vec::new()];
    let mut cooling_layers = Vec::new();
    for (k, (kind, globs)) in [
        (RegionKind::Cooling, &map.cooling),
        (RegionKind::Taboo, &map.taboo),
    ]
    .into_iter()
    .enumerate()
    {
        if globs.is_empty() {
            continue;
        }
        let shapes = drawing.shapes(globs, tol).map_err(RegionError::Drawing)?;
        if !shapes.ignored.is_empty() {
            notes.push(format!(
                "{}: {} layers: ignored {}",
                drawing.file,
                kind.table(),
                drawing::ignored_text(&shapes.ignored)
            ));
        }
        let extent_mm = shapes.extent_mm();
        // Spec: a taboo CIRCLE is model.md's 64-gon, so that a drawn screw
        // hole and a typed one are one region; other circles keep the
        // chord-error rule.
        let circle_ring = |center: Point, radius: f64| match kind {
            RegionKind::Taboo => Circle { center, radius }.polygon(),
            RegionKind::Cooling => drawing::circle_polygon(center, radius, tol),
        };
        let drawn = drawing::regions(
            drawing,
            &shapes.shapes,
            drawing::join_tolerance_mm(extent_mm),
            &circle_ring,
        )
        .map_err(RegionError::Drawing)?;
        for (i, d) in drawn.into_iter().enumerate() {
            let vent = map
                .vent
                .iter()
                .any(|g| crate::drawing::glob::layer_matches(g, &d.source.layer));
            if kind == RegionKind::Cooling {
                cooling_layers.push(d.source.layer.clone());
            }
            let region = to_region(drawing, d, kind, i, origin_mm)?;
            out[k].push(Region { vent, ..region });
        }
    }
    let [cooling, taboo] = out;
    Ok(DrawnRegions {
        domain,
        cooling,
        taboo,
        notes,
        cooling_layers,
    })
}

fn to_region(
    drawing: &Drawing,
    d: DrawnRegion,
    kind: RegionKind,
    index: usize,
    origin: Point,
) -> Result<Region, RegionError> {
    let shift = |p: Point| [p[0] - origin[0], p[1] - origin[1]];
    let at = |source: &drawing::ShapeSource, m: String| {
        RegionError::Rule(format!(
            "{}: layer {}, {}: {m}",
            drawing.file, source.layer, source.entity
        ))
    };
    let outer = normalize_ring(d.outer.into_iter().map(shift).collect(), "the ring")
        .map_err(|m| at(&d.source, m))?;
    let mut holes = Vec::new();
    for (source, ring) in &d.holes {
        let mut hole = normalize_ring(ring.iter().copied().map(shift).collect(), "the ring")
            .map_err(|m| at(source, format!("(a hole) {m}")))?;
        hole.reverse();
        holes.push(hole);
    }
    geometry::check_holes(&outer, &holes).map_err(|m| at(&d.source, m))?;
    // Only a taboo circle stays a circle: a cooling one is its chord-rule
    // polygon, and a circle would say the 64-gon.
    let circle = d
        .circle
        .filter(|_| kind == RegionKind::Taboo)
        .map(|(center, radius)| Circle {
            center: shift(center),
            radius,
        });
    // A taboo circle is the 64-gon of its centre in product coordinates,
    // exactly as a typed one.
    let outer = match (kind, &circle) {
        (RegionKind::Taboo, Some(c)) => c.polygon(),
        _ => outer,
    };
    Ok(Region {
        kind,
        index,
        outer,
        holes,
        circle,
        name: Some(format!("{}: {}", d.source.layer, d.source.entity)),
        vent: false,
        min_coverage: None,
    })
}
