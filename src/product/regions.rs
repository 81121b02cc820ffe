//! The `[[cooling]]` and `[[taboo]]` tables (`docs/model.md §1`): each
//! region read and checked on its own, then the rules between regions.

use std::ops::Range;

use super::geometry::{self, AREA_REL_TOL, normalize_ring};
use super::toml_read::{Field, Source, Table, fmt_num};
use super::{Circle, Domain, ProductError, Region, RegionKind};

/// A region and the span of the table it came from, for messages.
pub(super) type PlacedRegion = (Region, Range<usize>);

/// All `[[cooling]]` or `[[taboo]]` tables, each with its span.
pub(super) fn read_regions(
    top: &Table<'_, '_>,
    kind: RegionKind,
) -> Result<Vec<(Region, Range<usize>)>, ProductError> {
    top.tables(kind.table())?
        .iter()
        .enumerate()
        .map(|(index, t)| Ok((read_region(t, kind, index)?, t.span.clone())))
        .collect()
}

fn read_region(t: &Table<'_, '_>, kind: RegionKind, index: usize) -> Result<Region, ProductError> {
    let src = t.src;
    let vent_key = match kind {
        RegionKind::Taboo => "vent",
        RegionKind::Cooling => "vent_holes",
    };
    // A floor on a taboo zone is refused as such, not as an unknown key.
    if kind == RegionKind::Taboo
        && let Some(field) = t.get("min_coverage")
    {
        return Err(src.error(
            &field.span,
            format!(
                "{}: a floor is the share of a cooling region that must be covered; a taboo \
                 zone has none (it is kept clean by w_comp_tab): move min_coverage to a \
                 [[cooling]] table or remove it",
                field.name
            ),
        ));
    }
    match kind {
        RegionKind::Cooling => {
            t.check_keys(&["name", "outer", "holes", "circle", vent_key, "min_coverage"])?
        }
        RegionKind::Taboo => t.check_keys(&["name", "outer", "holes", "circle", vent_key])?,
    }
    let vent = match t.get(vent_key) {
        None => false,
        Some(field) => field.boolean(src)?,
    };
    let name = match t.get("name") {
        None => None,
        Some(field) => {
            let text = field.string(src)?.trim();
            if text.is_empty() {
                return Err(src.error(
                    &field.span,
                    format!("{} must not be empty (or leave it out)", field.name),
                ));
            }
            Some(text.to_string())
        }
    };
    let min_coverage = t
        .get("min_coverage")
        .map(|field| read_floor(src, &field, name.as_deref()))
        .transpose()?;
    let polygon_label = match &name {
        None => format!("{}[{index}] (polygon)", kind.table()),
        Some(name) => format!("{}[{index}] \"{name}\" (polygon)", kind.table()),
    };
    match (t.get("outer"), t.get("circle")) {
        (Some(_), Some(circle)) => Err(src.error(
            &circle.span,
            format!(
                "{}: give either `outer` (a polygon) or `circle`, not both",
                t.name
            ),
        )),
        (None, None) => Err(src.error(
            &t.span,
            format!(
                "{} needs `outer = [[x, y], ...]` (a polygon) or \
                 `circle = {{ center = [x, y], radius = r }}`",
                t.name
            ),
        )),
        (Some(outer_field), None) => {
            let outer = normalize_ring(outer_field.points(src)?, "the outer ring")
                .map_err(|m| src.error(&outer_field.span, format!("{polygon_label}: {m}")))?;
            let mut holes = Vec::new();
            if let Some(holes_field) = t.get("holes") {
                for (i, item) in holes_field.items(src)?.into_iter().enumerate() {
                    let mut hole = normalize_ring(item.points(src)?, &format!("hole {i}"))
                        .map_err(|m| src.error(&item.span, format!("{polygon_label}: {m}")))?;
                    hole.reverse();
                    holes.push(hole);
                }
                geometry::check_holes(&outer, &holes)
                    .map_err(|m| src.error(&holes_field.span, format!("{polygon_label}: {m}")))?;
            }
            Ok(Region {
                kind,
                index,
                outer,
                holes,
                circle: None,
                name,
                vent,
                min_coverage,
            })
        }
        (None, Some(circle_field)) => {
            if let Some(holes) = t.get("holes") {
                return Err(src.error(
                    &holes.span,
                    format!(
                        "{}[{index}] (circle): `holes` belong to polygons; \
                         a circle has none (use `outer` with `holes`)",
                        kind.table()
                    ),
                ));
            }
            let c = circle_field.table(src)?;
            c.check_keys(&["center", "radius"])?;
            let circle = Circle {
                center: c.require("center")?.point(src)?,
                radius: c.positive("radius", " mm")?,
            };
            // A radius too small for f64 collapses the 64-gon's vertices.
            let outer = normalize_ring(circle.polygon(), "its 64-gon").map_err(|m| {
                src.error(
                    &circle_field.span,
                    format!(
                        "{}[{index}] (circle): radius {} mm is too small: {m}",
                        kind.table(),
                        fmt_num(circle.radius)
                    ),
                )
            })?;
            Ok(Region {
                kind,
                index,
                outer,
                holes: Vec::new(),
                circle: Some(circle),
                name,
                vent,
                min_coverage,
            })
        }
    }
}

/// A cooling region's floor, `min_coverage` (`docs/model.md §4.5`): a
/// share of the region in (0, 1]. `name` is the region's, for the message.
fn read_floor(
    src: &Source<'_>,
    field: &Field<'_, '_>,
    name: Option<&str>,
) -> Result<f64, ProductError> {
    let m = field.number(src)?;
    if m > 0.0 && m <= 1.0 {
        return Ok(m);
    }
    let hint = if m > 1.0 && m <= 100.0 {
        format!(
            " (a share, not a percentage: {} for {} %)",
            fmt_num(m / 100.0),
            fmt_num(m)
        )
    } else {
        String::new()
    };
    Err(src.error(
        &field.span,
        format!(
            "{}{} must be a share of the region in (0, 1], found {}{hint}",
            field.name,
            name.map_or_else(String::new, |n| format!(" (\"{n}\")")),
            fmt_num(m)
        ),
    ))
}

/// Spec §1, between regions: inside the domain, no overlap within a kind,
/// no taboo zone over the cooling surface. Touching is allowed. A taboo
/// zone that sticks out of the domain is clipped to it (`docs/cad.md`,
/// "Taboo zones at the part's edge"): the zones are returned so, with a
/// note for each one clipped.
pub(super) fn check_regions(
    top: &Table<'_, '_>,
    domain: &Domain,
    cooling: &[(Region, Range<usize>)],
    taboo: Vec<(Region, Range<usize>)>,
) -> Result<(Vec<PlacedRegion>, Vec<String>), ProductError> {
    let src = top.src;
    let rect = [0.0, 0.0, domain.width, domain.height];
    let mut notes = Vec::new();
    let mut clipped = Vec::with_capacity(taboo.len());
    for (region, span) in taboo {
        let outside = geometry::area_outside(&region, rect);
        if outside <= AREA_REL_TOL * region.area_mm2() {
            clipped.push((region, span));
            continue;
        }
        let pieces = match geometry::convex_in_box(&region, rect) {
            Some(piece) => vec![piece],
            None => super::split::pieces_in(&region, rect),
        };
        notes.push(format!(
            "{} sticks out of the domain [0, {}] × [0, {}] mm: clipped to it ({:.6} mm² of its \
             {:.6} mm² lay outside{})",
            region.label(),
            domain.width,
            domain.height,
            outside,
            region.area_mm2(),
            match pieces.len() {
                0 => ", none inside: dropped".to_string(),
                1 => String::new(),
                n => format!(", {n} pieces inside"),
            }
        ));
        clipped.extend(pieces.into_iter().map(|piece| (piece, span.clone())));
    }
    let taboo = clipped;
    for (region, span) in cooling {
        let outside = geometry::area_outside(region, rect);
        if outside > AREA_REL_TOL * region.area_mm2() {
            let how = if outside >= (1.0 - AREA_REL_TOL) * region.area_mm2() {
                "wholly"
            } else {
                "partly"
            };
            return Err(src.error(
                span,
                format!(
                    "{} lies {how} outside the domain [0, {}] × [0, {}] mm: {outside:.6} mm² \
                     of its {:.6} mm²",
                    region.label(),
                    domain.width,
                    domain.height,
                    region.area_mm2()
                ),
            ));
        }
    }
    for regions in [cooling, &taboo[..]] {
        for (j, (b, span)) in regions.iter().enumerate() {
            for (a, _) in &regions[..j] {
                if geometry::overlaps(a, b) {
                    return Err(src.error(
                        span,
                        format!(
                            "{} overlaps {} ({:.6} mm² in common); regions of one kind may \
                             touch but not overlap",
                            b.label(),
                            a.label(),
                            geometry::overlap_area(a, b)
                        ),
                    ));
                }
            }
        }
    }
    for (t, span) in &taboo {
        for (c, _) in cooling {
            if geometry::overlaps(t, c) {
                return Err(src.error(
                    span,
                    format!(
                        "{} overlaps the cooling surface {} ({:.6} mm² in common); a taboo \
                         zone may touch the cooling surface but not overlap it",
                        t.label(),
                        c.label(),
                        geometry::overlap_area(t, c)
                    ),
                ));
            }
        }
    }
    Ok((taboo, notes))
}
