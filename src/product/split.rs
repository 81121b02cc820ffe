//! Split products (`docs/optimizer.md`, "Split products"): the rules of the
//! `[[split]]` tables, and each sub-area as a product of its own.
//!
//! Windows, `start` and `end` are in the whole product's coordinates; a
//! sub-product is shifted so that its window's lower-left corner is its
//! origin, and `sub_product` returns that offset to map paths back.

use geo::{Area, BooleanOps};

use super::geometry::{
    AREA_REL_TOL, from_line_string, perimeter_mm, rect_polygon, rounding_area_mm2,
};
use super::{CoolingGroup, Domain, Product, ProductError, Region, Split};
use crate::geom::{Point, dist, ring_signed_area};

/// How far apart `end` of one sub-area and `start` of the next may be and
/// still be one stitch point, and how far a point may sit outside a window
/// edge and still count as on it (mm).
pub const STITCH_TOL_MM: f64 = 1e-9;

fn fmt_window(w: [f64; 4]) -> String {
    format!("[{}, {}, {}, {}]", w[0], w[1], w[2], w[3])
}

fn fmt_point(p: Point) -> String {
    format!("[{}, {}]", p[0], p[1])
}

fn in_window(p: Point, w: [f64; 4]) -> bool {
    let t = STITCH_TOL_MM;
    p[0] >= w[0] - t && p[0] <= w[2] + t && p[1] >= w[1] - t && p[1] <= w[3] + t
}

fn window_area(w: [f64; 4]) -> f64 {
    (w[2] - w[0]) * (w[3] - w[1])
}

/// Checks every rule of the split tables; on failure, the index of the
/// `[[split]]` table to point at and what is wrong.
pub(super) fn check_splits(product: &Product) -> Result<(), (usize, String)> {
    let (width, height) = (product.domain.width, product.domain.height);
    for (i, split) in product.splits.iter().enumerate() {
        let w = split.window;
        let name = format!("split[{i}].window {}", fmt_window(w));
        if !(w[2] > w[0] && w[3] > w[1]) {
            return Err((
                i,
                format!("{name} has no positive size: need x0 < x1 and y0 < y1"),
            ));
        }
        let t = STITCH_TOL_MM;
        if w[0] < -t || w[1] < -t || w[2] > width + t || w[3] > height + t {
            return Err((
                i,
                format!("{name} reaches outside the domain [0, {width}] × [0, {height}] mm"),
            ));
        }
        for (j, other) in product.splits[..i].iter().enumerate() {
            let o = other.window;
            let common = (w[2].min(o[2]) - w[0].max(o[0])).max(0.0)
                * (w[3].min(o[3]) - w[1].max(o[1])).max(0.0);
            if common > AREA_REL_TOL * window_area(w).min(window_area(o)) {
                return Err((
                    i,
                    format!(
                        "{name} overlaps split[{j}].window {} ({common} mm² in common); \
                         sub-area windows may touch but not overlap",
                        fmt_window(o)
                    ),
                ));
            }
        }
        check_points(product, i)?;
        if clipped_regions(&product.cooling, w).is_empty() {
            return Err((
                i,
                format!(
                    "{name} holds no cooling surface; each sub-area is optimized as a \
                     product of its own and needs some"
                ),
            ));
        }
    }
    Ok(())
}

/// Fixed points lie in their window; `end` of sub-area `i − 1` and `start`
/// of sub-area `i`, when both are given, are one stitch point, which then
/// lies inside or on both windows.
fn check_points(product: &Product, i: usize) -> Result<(), (usize, String)> {
    let split = &product.splits[i];
    let previous = i.checked_sub(1).map(|j| &product.splits[j]);
    if let (Some(prev), Some(start)) = (previous, split.start)
        && let Some(end) = prev.end
    {
        let gap = dist(end, start);
        if gap > STITCH_TOL_MM {
            return Err((
                i,
                format!(
                    "split[{}].end {} and split[{i}].start {} are {gap} mm apart; a stitch \
                     point must be one point (to 1e-9 mm)",
                    i - 1,
                    fmt_point(end),
                    fmt_point(start)
                ),
            ));
        }
        for (k, s) in [(i - 1, prev), (i, split)] {
            if !in_window(start, s.window) {
                return Err((
                    i,
                    format!(
                        "stitch point split[{}].end = split[{i}].start {} lies outside \
                         split[{k}].window {}; it must lie inside or on both windows",
                        i - 1,
                        fmt_point(start),
                        fmt_window(s.window)
                    ),
                ));
            }
        }
    }
    for (key, point) in [("start", split.start), ("end", split.end)] {
        if let Some(p) = point
            && !in_window(p, split.window)
        {
            return Err((
                i,
                format!(
                    "split[{i}].{key} {} lies outside split[{i}].window {}",
                    fmt_point(p),
                    fmt_window(split.window)
                ),
            ));
        }
    }
    Ok(())
}

/// The parts of `regions` inside `window`, in product coordinates, each a
/// polygon of its own (a region may fall apart into several), numbered
/// afresh per kind. Slivers below the area tolerance are dropped.
fn clipped_regions(regions: &[Region], window: [f64; 4]) -> Vec<Region> {
    let mut out: Vec<Region> = Vec::new();
    for region in regions {
        for piece in pieces_in(region, window) {
            out.push(Region {
                index: out.len(),
                ..piece
            });
        }
    }
    out
}

/// The parts of `region` inside `window`: the region itself when it lies
/// inside, else each piece of the intersection as a polygon (its circle
/// forgotten, its name kept, `(part k)` added when it falls apart).
/// Slivers below the area tolerance are dropped.
pub(super) fn pieces_in(region: &Region, window: [f64; 4]) -> Vec<Region> {
    let b = region.bounds();
    if b[0] >= window[0] && b[1] >= window[1] && b[2] <= window[2] && b[3] <= window[3] {
        return vec![region.clone()];
    }
    if !(b[0] < window[2] && window[0] < b[2] && b[1] < window[3] && window[1] < b[3]) {
        return Vec::new();
    }
    let tol = AREA_REL_TOL * region.area_mm2()
        + rounding_area_mm2(
            b,
            window,
            perimeter_mm(region) + 2.0 * (window[2] - window[0] + window[3] - window[1]),
        );
    let pieces: Vec<_> = region
        .to_geo()
        .intersection(&rect_polygon(window))
        .into_iter()
        .filter(|piece| piece.unsigned_area() > tol)
        .collect();
    let count = pieces.len();
    pieces
        .into_iter()
        .enumerate()
        .map(|(k, piece)| {
            let mut outer = from_line_string(piece.exterior());
            if ring_signed_area(&outer) < 0.0 {
                outer.reverse();
            }
            let holes = piece
                .interiors()
                .iter()
                .map(|ring| {
                    let mut hole = from_line_string(ring);
                    if ring_signed_area(&hole) > 0.0 {
                        hole.reverse();
                    }
                    hole
                })
                .collect();
            let name = match (&region.name, count) {
                (name, 1) => name.clone(),
                (Some(name), _) => Some(format!("{name} (part {})", k + 1)),
                (None, _) => None,
            };
            Region {
                kind: region.kind,
                index: region.index,
                outer,
                holes,
                circle: None,
                name,
                vent: region.vent,
                // Each piece keeps the floor: in a window, the floor is on
                // the region's part there.
                min_coverage: region.min_coverage,
            }
        })
        .collect()
}

fn shifted(mut region: Region, origin: Point) -> Region {
    let shift = |p: &mut Point| {
        p[0] -= origin[0];
        p[1] -= origin[1];
    };
    region.outer.iter_mut().for_each(shift);
    region.holes.iter_mut().flatten().for_each(shift);
    if let Some(circle) = region.circle.as_mut() {
        shift(&mut circle.center);
    }
    region
}

impl Product {
    /// Sub-area `i` as a product of its own (`docs/optimizer.md`, "Split
    /// products"): its window is the domain, shifted so that the window's
    /// lower-left corner is the origin; the cell is the whole product's; the
    /// regions are clipped to the window (a region cut in pieces gives one
    /// region per piece); process and objective are the same; no splits.
    ///
    /// Returns the window's lower-left corner in product coordinates: add it
    /// to a sub-product point to get the product point. The split's `start`
    /// and `end` stay in product coordinates.
    pub fn sub_product(&self, i: usize) -> Result<(Product, Point), ProductError> {
        let Some(Split { window, .. }) = self.splits.get(i).copied() else {
            return Err(ProductError::Invalid {
                file: self.name.clone(),
                message: format!(
                    "split[{i}] does not exist: the product has {} [[split]] tables",
                    self.splits.len()
                ),
            });
        };
        let (product, origin) =
            self.windowed(window, &self.cooling, format!("{} split[{i}]", self.name));
        if product.cooling.is_empty() {
            return Err(ProductError::Invalid {
                file: self.name.clone(),
                message: format!(
                    "split[{i}].window {} holds no cooling surface",
                    fmt_window(window)
                ),
            });
        }
        Ok((product, origin))
    }

    /// A group of cooling regions as a product of its own (`docs/optimizer.md`,
    /// "Products with separate cooling regions"), as a sub-area is: the
    /// group's window is the domain, and only the group's own regions are
    /// cooling surface, so that its amount is its own area × the design gap
    /// (another group's pad inside the window is overflow area here, which
    /// keeps the stroke off it). Returns the window's lower-left corner, as
    /// [`Product::sub_product`] does.
    pub fn group_product(&self, index: usize, group: &CoolingGroup) -> (Product, Point) {
        let cooling: Vec<Region> = group
            .regions
            .iter()
            .map(|&i| self.cooling[i].clone())
            .collect();
        self.windowed(
            group.window,
            &cooling,
            format!("{} group[{index}]", self.name),
        )
    }

    /// `cooling` and the taboo zones clipped to `window`, shifted so that
    /// its lower-left corner is the origin, with the whole product's cell,
    /// process and objective, and no splits.
    fn windowed(&self, window: [f64; 4], cooling: &[Region], name: String) -> (Product, Point) {
        let origin = [window[0], window[1]];
        let clip = |regions: &[Region]| -> Vec<Region> {
            clipped_regions(regions, window)
                .into_iter()
                .map(|r| shifted(r, origin))
                .collect()
        };
        let product = Product {
            name,
            domain: Domain {
                width: window[2] - window[0],
                height: window[3] - window[1],
                cell: self.domain.cell,
            },
            process: self.process,
            cooling: clip(cooling),
            taboo: clip(&self.taboo),
            objective: self.objective,
            splits: Vec::new(),
        };
        (product, origin)
    }
}
