//! The content of each panel, drawn in millimetres inside a plot frame:
//! target areas, the path, the initial deposit and the squeezed state at a
//! checkpoint (`docs/model.md §1–§3`).

use super::frame::{Frame, cell_layer, mm, outline_layer};
use super::scene::{CheckpointView, Scene};
use super::style::{
    BEAD, BEAD_EDGE, COOLING, COOLING_EDGE, INITIAL_VOID, MATERIAL, MATERIAL_MAX_OPACITY,
    OUTSIDE_GRID, PATH_INK, Rgb, TABOO, TABOO_EDGE, VOID, sequential, unit,
};
use crate::geom::{Point, dist};
use svg::node::element::{Circle, Group, Polygon, Polyline, Rectangle};

/// How far the target areas fade towards white under the path, so that the
/// bead stands out while the areas stay recognisable.
const FADE_UNDER_PATH: f64 = 0.55;
/// Levels of the deposit's colour scale: fine enough to read as continuous,
/// coarse enough that neighbouring cells merge into one rect.
pub const DEPOSIT_LEVELS: usize = 48;

/// The colour of a cell with cooling fraction `cool` and taboo fraction
/// `tab`: white (non-cooling area) blended with green and red by area, so a
/// half-covered cell is half-saturated.
pub fn target_colour(cool: f64, tab: f64) -> Rgb {
    let c = unit(cool);
    let t = unit(tab).min(1.0 - c);
    let mix = |w: u8, g: u8, r: u8| {
        (f64::from(w) * (1.0 - c - t) + f64::from(g) * c + f64::from(r) * t).round() as u8
    };
    Rgb(
        mix(255, COOLING.0, TABOO.0),
        mix(255, COOLING.1, TABOO.1),
        mix(255, COOLING.2, TABOO.2),
    )
}

/// The colour of a squeezed cell: its target colour under grey material of
/// opacity `MATERIAL_MAX_OPACITY · M_comp`.
pub fn squeezed_colour(cool: f64, tab: f64, coverage: f64) -> Rgb {
    target_colour(cool, tab).towards(MATERIAL, MATERIAL_MAX_OPACITY * unit(coverage))
}

/// The deposit's colour for `v0` on a scale up to `max`, `None` for no
/// material (the white background shows).
pub fn deposit_colour(v0: f64, max: f64) -> Option<Rgb> {
    if !(v0 > 0.0 && max > 0.0) {
        return None;
    }
    let level = ((v0 / max).min(1.0) * (DEPOSIT_LEVELS - 1) as f64).round();
    Some(sequential(level / (DEPOSIT_LEVELS - 1) as f64))
}

fn cell_colour(colour: Rgb) -> Option<Rgb> {
    (colour != Rgb::WHITE).then_some(colour)
}

/// The plot's ground: light grey where the view reaches past the grid (not
/// modelled), white over the grid.
pub fn background(scene: &Scene) -> Group {
    let [x0, y0, x1, y1] = scene.view_mm();
    let [w, h] = scene.grid_extent_mm();
    let rect = |x: f64, y: f64, w: f64, h: f64, fill: &str| {
        Rectangle::new()
            .set("x", mm(x))
            .set("y", mm(y))
            .set("width", mm(w))
            .set("height", mm(h))
            .set("fill", fill)
    };
    let mut ground = Group::new();
    if x0 < 0.0 || y0 < 0.0 || x1 > w || y1 > h {
        ground = ground.add(rect(x0, y0, x1 - x0, y1 - y0, &OUTSIDE_GRID.hex()));
    }
    ground.add(rect(0.0, 0.0, w, h, "#ffffff"))
}

/// Both kinds of region outline, `px_wide` page pixels wide.
fn outlines(scene: &Scene, frame: &Frame, px_wide: f64) -> Group {
    let w = px_wide * frame.mm_per_px();
    let outlines = Group::new()
        .add(outline_layer(scene.cooling_regions, COOLING_EDGE, w))
        .add(outline_layer(scene.taboo_regions, TABOO_EDGE, w));
    let regions = || scene.cooling_regions.iter().chain(scene.taboo_regions);
    if !regions().any(|r| r.vent) {
        // A product without vents draws as before, byte for byte.
        return outlines;
    }
    outlines
        .add(super::frame::vent_layer(scene.cooling_regions, w))
        .add(super::frame::vent_layer(scene.taboo_regions, w))
}

/// The domain's edge, dashed, where the grid sticks out past it.
pub fn domain_edge(scene: &Scene, frame: &Frame) -> Option<Rectangle> {
    let [w, h] = scene.grid_extent_mm();
    let d = scene.domain;
    if d.width >= w - 1e-9 && d.height >= h - 1e-9 {
        return None;
    }
    let px = frame.mm_per_px();
    Some(
        Rectangle::new()
            .set("x", 0)
            .set("y", 0)
            .set("width", mm(d.width))
            .set("height", mm(d.height))
            .set("fill", "none")
            .set("stroke", "#757575")
            .set("stroke-width", mm(px))
            .set(
                "stroke-dasharray",
                format!("{} {}", mm(4.0 * px), mm(3.0 * px)),
            ),
    )
}

/// Panel "Target areas": cooling green, non-cooling white, taboo red.
pub fn targets(scene: &Scene, frame: &Frame) -> Group {
    let layer = cell_layer(scene.grid, |c| {
        cell_colour(target_colour(scene.cool[c], scene.tab[c]))
    });
    let mut g = Group::new().add(background(scene)).add(layer);
    if let Some(edge) = domain_edge(scene, frame) {
        g = g.add(edge);
    }
    g.add(outlines(scene, frame, 1.2))
}

/// Panel "Path": faded target areas, initial voids, the bead as laid, its
/// centre line with direction arrows, start and end markers, dots.
pub fn path(scene: &Scene, frame: &Frame) -> Group {
    let g = faded_targets(scene, frame);
    match scene.path {
        Some(p) => g.add(bead(&p.strokes, &p.dots, scene.bead_width_mm, frame)),
        None => g,
    }
}

/// The ground under a path: the target areas faded, initial voids, the
/// domain's edge and the region outlines.
pub fn faded_targets(scene: &Scene, frame: &Frame) -> Group {
    let voids = scene.initial_voids;
    let layer = cell_layer(scene.grid, |c| {
        if voids.is_some_and(|v| v[c]) {
            return Some(INITIAL_VOID);
        }
        let faded = target_colour(scene.cool[c], scene.tab[c]).towards(Rgb::WHITE, FADE_UNDER_PATH);
        cell_colour(faded)
    });
    let mut g = Group::new().add(background(scene)).add(layer);
    if let Some(edge) = domain_edge(scene, frame) {
        g = g.add(edge);
    }
    g.add(outlines(scene, frame, 1.0))
}

/// The strokes' finite points, strokes without any left out.
fn drawable(strokes: &[Vec<Point>]) -> Vec<Vec<Point>> {
    strokes
        .iter()
        .map(|s| {
            s.iter()
                .copied()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .collect::<Vec<_>>()
        })
        .filter(|s| !s.is_empty())
        .collect()
}

/// `points` attribute of a polyline in mm.
pub fn points_attr(points: &[Point]) -> String {
    let mut out = String::new();
    for p in points {
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(&mm(p[0]));
        out.push(',');
        out.push_str(&mm(p[1]));
    }
    out
}

fn line_style(line: Polyline, colour: Rgb, width_mm: f64) -> Polyline {
    line.set("fill", "none")
        .set("stroke", colour.hex())
        .set("stroke-width", mm(width_mm))
        .set("stroke-linecap", "round")
        .set("stroke-linejoin", "round")
}

/// The bead (stroke width = bead width, round caps and joins) over a thin
/// darker rim, the travel between strokes dashed, the centre line, arrows,
/// markers and dots.
pub fn bead(
    strokes: &[Vec<Point>],
    dots: &[crate::path::Dot],
    bead_mm: f64,
    frame: &Frame,
) -> Group {
    let px = frame.mm_per_px();
    let strokes = drawable(strokes);
    let mut rim = Group::new().set("class", "bead-rim");
    let mut body = Group::new().set("class", "bead");
    let mut centre = Group::new().set("class", "centre-line");
    for s in &strokes {
        let pts = points_attr(s);
        rim = rim.add(line_style(
            Polyline::new().set("points", pts.clone()),
            BEAD_EDGE,
            bead_mm + 1.5 * px,
        ));
        body = body.add(line_style(
            Polyline::new().set("points", pts.clone()),
            BEAD,
            bead_mm,
        ));
        centre = centre.add(
            line_style(Polyline::new().set("points", pts), PATH_INK, 0.8 * px)
                .set("stroke-opacity", 0.7),
        );
    }
    let mut g = Group::new();
    let mut discs = Group::new()
        .set("fill", BEAD.hex())
        .set("stroke", BEAD_EDGE.hex())
        .set("stroke-width", mm(0.75 * px));
    for d in dots
        .iter()
        .filter(|d| d.at[0].is_finite() && d.at[1].is_finite())
    {
        discs = discs.add(circle(d.at, bead_mm / 2.0));
    }
    g = g.add(rim).add(body).add(discs);
    if strokes.len() > 1 {
        g = g.add(travel(&strokes, frame));
    }
    g = g.add(centre);
    g = g.add(arrows(&strokes, frame));
    g.add(markers(&strokes, frame))
}

/// The travel between strokes, nozzle off (`docs/optimizer.md`, "Products
/// with separate cooling regions"): a thin dashed line from each stroke's
/// end to the next one's start, the way the head moves.
fn travel(strokes: &[Vec<Point>], frame: &Frame) -> Group {
    let px = frame.mm_per_px();
    let mut g = Group::new()
        .set("class", "travel")
        .set("fill", "none")
        .set("stroke", PATH_INK.hex())
        .set("stroke-width", mm(1.0 * px))
        .set(
            "stroke-dasharray",
            format!("{} {}", mm(4.0 * px), mm(3.0 * px)),
        );
    for w in strokes.windows(2) {
        if let (Some(&from), Some(&to)) = (w[0].last(), w[1].first()) {
            g = g.add(Polyline::new().set("points", points_attr(&[from, to])));
        }
    }
    g
}

fn circle(at: Point, r_mm: f64) -> Circle {
    Circle::new()
        .set("cx", mm(at[0]))
        .set("cy", mm(at[1]))
        .set("r", mm(r_mm))
}

/// Page pixels between arrowheads along a stroke.
const ARROW_SPACING_PX: f64 = 56.0;

/// Arrowheads along each stroke every `ARROW_SPACING_PX` of its length (the
/// first half a spacing from the start), pointing the way the head moves.
fn arrows(strokes: &[Vec<Point>], frame: &Frame) -> Group {
    let px = frame.mm_per_px();
    let (len, half_width) = (7.0 * px, 3.5 * px);
    let spacing = ARROW_SPACING_PX * px;
    let mut g = Group::new()
        .set("class", "arrows")
        .set("fill", PATH_INK.hex());
    for s in strokes {
        let mut next = spacing / 2.0;
        let mut walked = 0.0;
        for w in s.windows(2) {
            let l = dist(w[0], w[1]);
            if l <= 0.0 {
                continue;
            }
            let (ux, uy) = ((w[1][0] - w[0][0]) / l, (w[1][1] - w[0][1]) / l);
            while next <= walked + l {
                let t = next - walked;
                let m = [w[0][0] + ux * t, w[0][1] + uy * t];
                let tip = [m[0] + ux * len / 2.0, m[1] + uy * len / 2.0];
                let back = [m[0] - ux * len / 2.0, m[1] - uy * len / 2.0];
                let left = [back[0] - uy * half_width, back[1] + ux * half_width];
                let right = [back[0] + uy * half_width, back[1] - ux * half_width];
                g = g.add(Polygon::new().set("points", points_attr(&[tip, left, right])));
                next += spacing;
            }
            walked += l;
        }
    }
    g
}

/// A ring at the path's end, under a filled disc at each stroke's start (so
/// a closed stroke shows both).
fn markers(strokes: &[Vec<Point>], frame: &Frame) -> Group {
    let px = frame.mm_per_px();
    let mut g = Group::new().set("class", "markers");
    if let Some(end) = strokes.last().and_then(|s| s.last()) {
        g = g.add(
            circle(*end, 5.0 * px)
                .set("fill", "#ffffff")
                .set("stroke", PATH_INK.hex())
                .set("stroke-width", mm(1.5 * px)),
        );
    }
    for s in strokes {
        g = g.add(
            circle(s[0], 3.5 * px)
                .set("fill", PATH_INK.hex())
                .set("stroke", "#ffffff")
                .set("stroke-width", mm(1.0 * px)),
        );
    }
    g
}

/// Panel "Initial deposit": `V0` on the sequential scale up to `max_v0`.
pub fn deposit(scene: &Scene, v0: &[f64], max_v0: f64, frame: &Frame) -> Group {
    let layer = cell_layer(scene.grid, |c| deposit_colour(v0[c], max_v0));
    let mut g = Group::new().add(background(scene)).add(layer);
    if let Some(edge) = domain_edge(scene, frame) {
        g = g.add(edge);
    }
    g.add(outlines(scene, frame, 1.0))
}

/// Panel for one checkpoint: the squeezed material as grey over the target
/// areas, voids in yellow.
pub fn checkpoint(scene: &Scene, cp: &CheckpointView, frame: &Frame) -> Group {
    let layer = cell_layer(scene.grid, |c| {
        if cp.voids[c] {
            return Some(VOID);
        }
        cell_colour(squeezed_colour(scene.cool[c], scene.tab[c], cp.coverage[c]))
    });
    let mut g = Group::new().add(background(scene)).add(layer);
    if let Some(edge) = domain_edge(scene, frame) {
        g = g.add(edge);
    }
    g.add(outlines(scene, frame, 1.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_colour_ends_are_white_green_red() {
        assert_eq!(target_colour(0.0, 0.0), Rgb::WHITE);
        assert_eq!(target_colour(1.0, 0.0), COOLING);
        assert_eq!(target_colour(0.0, 1.0), TABOO);
        assert_eq!(target_colour(f64::NAN, 2.0), TABOO);
    }

    #[test]
    fn deposit_colour_is_none_without_material_and_quantised_otherwise() {
        assert_eq!(deposit_colour(0.0, 1.0), None);
        assert_eq!(deposit_colour(0.5, 0.0), None);
        assert_eq!(deposit_colour(1.0, 1.0), Some(sequential(1.0)));
        assert_eq!(deposit_colour(0.5, 1.0), deposit_colour(0.505, 1.0));
    }
}
