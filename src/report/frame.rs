//! Drawing primitives shared by the panels: a plot frame that maps grid
//! millimetres to page pixels (y up), cell rasters with runs of equal colour
//! merged, region outlines, axis ticks and labels.
//!
//! A plot is a nested `<svg>` viewport (it clips what lies outside, with no
//! ids that could clash between pictures on one page) whose `viewBox` is the
//! view in mm with y negated, holding one `<g transform="scale(1 -1)">` in
//! which everything is drawn in millimetres, y up: a point `(x, y)` mm lands
//! at `(left + s·(x − x0), top + s·(y1 − y))` px. Text is drawn outside the
//! plot so that it is not mirrored.

use super::axis::nice_ticks;
use super::style::{FRAME, INK, MUTED, Rgb, num};
use crate::geom::Point;
use crate::product::{Grid, Region};
use svg::Node;
use svg::node::element::{Element, Group, Line, Path as SvgPath, Rectangle, Text};

/// Decimals of every millimetre coordinate written.
pub const MM_DECIMALS: usize = 3;
/// Decimals of every pixel coordinate written.
pub const PX_DECIMALS: usize = 2;

/// Where a plot's view `[x0, y0, x1, y1]` mm lands on the page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub left_px: f64,
    pub top_px: f64,
    pub px_per_mm: f64,
    pub view_mm: [f64; 4],
}

impl Frame {
    pub fn width_px(&self) -> f64 {
        (self.view_mm[2] - self.view_mm[0]) * self.px_per_mm
    }

    pub fn height_px(&self) -> f64 {
        (self.view_mm[3] - self.view_mm[1]) * self.px_per_mm
    }

    pub fn right_px(&self) -> f64 {
        self.left_px + self.width_px()
    }

    pub fn bottom_px(&self) -> f64 {
        self.top_px + self.height_px()
    }

    /// Page position of a point in mm.
    pub fn page_px(self, p: Point) -> [f64; 2] {
        [
            self.left_px + self.px_per_mm * (p[0] - self.view_mm[0]),
            self.top_px + self.px_per_mm * (self.view_mm[3] - p[1]),
        ]
    }

    /// Millimetres that one page pixel spans (for line widths in mm).
    pub fn mm_per_px(&self) -> f64 {
        1.0 / self.px_per_mm
    }

    /// The plot: `content`, drawn in mm with y up, placed and clipped.
    pub fn plot(&self, content: Group) -> Element {
        let [x0, y0, x1, y1] = self.view_mm;
        let mut viewport = Element::new("svg");
        viewport.assign("x", px(self.left_px));
        viewport.assign("y", px(self.top_px));
        viewport.assign("width", px(self.width_px()));
        viewport.assign("height", px(self.height_px()));
        viewport.assign(
            "viewBox",
            format!("{} {} {} {}", mm(x0), mm(-y1), mm(x1 - x0), mm(y1 - y0)),
        );
        viewport.assign("preserveAspectRatio", "none");
        viewport.append(content.set("transform", "scale(1 -1)"));
        viewport
    }
}

/// A pixel coordinate as written.
pub fn px(x: f64) -> String {
    num(x, PX_DECIMALS)
}

/// A millimetre coordinate as written.
pub fn mm(x: f64) -> String {
    num(x, MM_DECIMALS)
}

/// One rect per run of equal colour in each row; cells whose colour is
/// `None` are left out (the background shows).
pub fn cell_layer(grid: Grid, colour: impl Fn(usize) -> Option<Rgb>) -> Group {
    let mut layer = Group::new().set("shape-rendering", "crispEdges");
    for iy in 0..grid.ny {
        let mut ix = 0;
        while ix < grid.nx {
            let c = colour(iy * grid.nx + ix);
            let start = ix;
            ix += 1;
            while ix < grid.nx && colour(iy * grid.nx + ix) == c {
                ix += 1;
            }
            if let Some(c) = c {
                layer = layer.add(
                    Rectangle::new()
                        .set("x", mm(start as f64 * grid.cell))
                        .set("y", mm(iy as f64 * grid.cell))
                        .set("width", mm((ix - start) as f64 * grid.cell))
                        .set("height", mm(grid.cell))
                        .set("fill", c.hex()),
                );
            }
        }
    }
    layer
}

/// Path data (`d`) of closed rings in mm.
pub fn rings_d<'a>(rings: impl IntoIterator<Item = &'a [Point]>) -> String {
    let mut d = String::new();
    for ring in rings {
        for (k, p) in ring.iter().enumerate() {
            if !d.is_empty() {
                d.push(' ');
            }
            d.push(if k == 0 { 'M' } else { 'L' });
            d.push_str(&mm(p[0]));
            d.push(' ');
            d.push_str(&mm(p[1]));
        }
        if !ring.is_empty() {
            d.push_str(" Z");
        }
    }
    d
}

/// Region outlines (outer ring and holes), `width_mm` wide.
pub fn outline_layer(regions: &[Region], colour: Rgb, width_mm: f64) -> Group {
    let mut layer = Group::new()
        .set("fill", "none")
        .set("stroke", colour.hex())
        .set("stroke-width", mm(width_mm))
        .set("stroke-linejoin", "round");
    for region in regions {
        let rings = std::iter::once(region.outer.as_slice())
            .chain(region.holes.iter().map(|h| h.as_slice()));
        layer = layer.add(SvgPath::new().set("d", rings_d(rings)));
    }
    layer
}

/// The vents among `regions` (taboo zones that vent, and the holes of
/// cooling regions whose holes do), outlined dashed in [`VENT_EDGE`].
pub fn vent_layer(regions: &[Region], width_mm: f64) -> Group {
    let mut layer = Group::new()
        .set("fill", "none")
        .set("stroke", super::style::VENT_EDGE.hex())
        .set("stroke-width", mm(2.0 * width_mm))
        .set(
            "stroke-dasharray",
            format!("{} {}", mm(6.0 * width_mm), mm(3.0 * width_mm)),
        )
        .set("stroke-linejoin", "round");
    for region in regions.iter().filter(|r| r.vent) {
        let rings: Vec<&[crate::geom::Point]> = match region.kind {
            crate::product::RegionKind::Taboo => vec![region.outer.as_slice()],
            crate::product::RegionKind::Cooling => {
                region.holes.iter().map(|h| h.as_slice()).collect()
            }
        };
        layer = layer.add(SvgPath::new().set("d", rings_d(rings.into_iter())));
    }
    layer
}

/// A text label at page `(x, y)` px; `anchor` is `start`, `middle` or `end`.
pub fn label(x: f64, y: f64, text: &str, size_px: f64, anchor: &str) -> Text {
    Text::new(text)
        .set("x", px(x))
        .set("y", px(y))
        .set("font-size", num(size_px, 1))
        .set("text-anchor", anchor)
}

/// The plot's frame with mm ticks on the bottom and left edges.
pub fn mm_axes(frame: &Frame, font_px: f64) -> Group {
    let mut axes = Group::new().set("fill", INK.hex());
    axes = axes.add(
        Rectangle::new()
            .set("class", "frame")
            .set("x", px(frame.left_px))
            .set("y", px(frame.top_px))
            .set("width", px(frame.width_px()))
            .set("height", px(frame.height_px()))
            .set("fill", "none")
            .set("stroke", FRAME.hex())
            .set("stroke-width", 1),
    );
    let target = |len_px: f64| ((len_px / 45.0).round() as usize).max(2);
    let [x0, y0, x1, y1] = frame.view_mm;
    let (xt, xd) = nice_ticks(x0, x1, target(frame.width_px()));
    let mut ticks = Group::new()
        .set("stroke", FRAME.hex())
        .set("stroke-width", 1);
    for x in xt {
        let [xp, _] = frame.page_px([x, 0.0]);
        let y0 = frame.bottom_px();
        ticks = ticks.add(line(xp, y0, xp, y0 + 4.0));
        axes = axes.add(label(
            xp,
            y0 + 5.0 + font_px,
            &num(x, xd),
            font_px,
            "middle",
        ));
    }
    let (yt, yd) = nice_ticks(y0, y1, target(frame.height_px()));
    for y in yt {
        let [_, yp] = frame.page_px([0.0, y]);
        let x0 = frame.left_px;
        ticks = ticks.add(line(x0 - 4.0, yp, x0, yp));
        axes = axes.add(label(
            x0 - 6.0,
            yp + font_px * 0.35,
            &num(y, yd),
            font_px,
            "end",
        ));
    }
    // The unit sits in the corner under the y labels, clear of every tick label.
    axes = axes.add(
        label(
            frame.left_px - 8.0,
            frame.bottom_px() + 5.0 + font_px,
            "mm",
            font_px,
            "end",
        )
        .set("fill", MUTED.hex()),
    );
    axes.add(ticks)
}

/// A line from `(x1, y1)` to `(x2, y2)` in px.
pub fn line(x1: f64, y1: f64, x2: f64, y2: f64) -> Line {
    Line::new()
        .set("x1", px(x1))
        .set("y1", px(y1))
        .set("x2", px(x2))
        .set("y2", px(y2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_neighbours_in_a_row_become_one_rect() {
        let grid = Grid {
            nx: 4,
            ny: 2,
            cell: 0.5,
        };
        let red = Rgb(255, 0, 0);
        // row 0: red red none red; row 1: all red
        let layer = cell_layer(grid, |c| if c == 2 { None } else { Some(red) });
        let text = layer.to_string();
        assert_eq!(text.matches("<rect").count(), 3, "{text}");
        assert!(
            text.contains(r##"<rect fill="#ff0000" height="0.5" width="1" x="0" y="0"/>"##),
            "{text}"
        );
        assert!(text.contains(r#"width="2" x="0" y="0.5""#), "{text}");
    }
}
