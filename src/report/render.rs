//! The scene picture: side-by-side panels (target areas, path, initial
//! deposit, one per checkpoint) with mm ticks, a colour key and the key
//! metrics; and a small thumbnail of the same scene for tables.

use super::dry;
use super::frame::{Frame, label, mm_axes, px};
use super::lambda;
use super::panels::{self, DEPOSIT_LEVELS};
use super::scene::{CheckpointTitle, Scene, SceneError};
use super::style::{
    BEAD, COOLING, DRY, FONT, FRAME, INITIAL_VOID, INK, MATERIAL, MATERIAL_MAX_OPACITY, MUTED,
    OUTSIDE_GRID, Rgb, TABOO, VOID, num, sequential, sig, text_width_px,
};
use svg::Document;
use svg::node::element::{Group, Rectangle, TSpan, Text};

/// The longest side of a panel's plot, px.
pub const PLOT_SIDE_PX: f64 = 240.0;
/// Space left of a plot (y tick labels), px.
pub const PANEL_LEFT_PX: f64 = 40.0;
/// Space right of a plot (the "mm" unit), px.
pub const PANEL_RIGHT_PX: f64 = 24.0;
/// Space above a plot (the panel title), px.
pub const PANEL_TITLE_PX: f64 = 38.0;
/// Space below a plot (x tick labels), px.
pub const PANEL_AXIS_PX: f64 = 28.0;
/// Extra space right of the deposit plot for its colour scale, px.
pub const SCALE_BAR_PX: f64 = 62.0;
/// Page padding, px.
pub const PAD_PX: f64 = 14.0;
/// Height of the page header (product name and grid line), px.
pub const HEADER_PX: f64 = 48.0;
/// Panels per row before wrapping.
pub const PANELS_PER_ROW: usize = 5;

/// The title of the panel of the path as a machine lays it.
pub const AS_RUN_TITLE: &str = "As the machine runs it: λ";

const TICK_FONT_PX: f64 = 10.0;
const TITLE_FONT_PX: f64 = 13.0;
const TEXT_FONT_PX: f64 = 12.0;

enum Content<'s> {
    Targets,
    Path,
    Deposit {
        v0: &'s [f64],
        max_v0: f64,
    },
    Checkpoint(usize),
    Dry,
    /// The as-run path coloured by `λ` over `range`, mm³/mm.
    AsRun {
        range: [f64; 2],
    },
}

struct Panel<'s> {
    title: String,
    note: String,
    content: Content<'s>,
}

impl Panel<'_> {
    fn extra_right_px(&self) -> f64 {
        match self.content {
            Content::Deposit { .. } | Content::AsRun { .. } => SCALE_BAR_PX,
            _ => 0.0,
        }
    }
}

/// The panels; checkpoint `k` is titled by `titles[k]` where given.
fn panels_of<'s>(scene: &Scene<'s>, titles: &[CheckpointTitle]) -> Vec<Panel<'s>> {
    let mut out = vec![Panel {
        title: "Target areas".into(),
        note: String::new(),
        content: Content::Targets,
    }];
    if let Some(p) = scene.path {
        let count =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut note = count(p.strokes.len(), "stroke", "strokes");
        if !p.dots.is_empty() {
            note = format!("{note}, {}", count(p.dots.len(), "dot", "dots"));
        }
        out.push(Panel {
            title: "Path".into(),
            note,
            content: Content::Path,
        });
        if let (true, Some(range)) = (scene.as_run, lambda::range(p)) {
            out.push(Panel {
                title: AS_RUN_TITLE.into(),
                note: lambda::note(p, range),
                content: Content::AsRun {
                    range: lambda::scale(range),
                },
            });
        }
    }
    if let Some(v0) = scene.deposit {
        let max_v0 = v0
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        out.push(Panel {
            title: "Initial deposit".into(),
            note: String::new(),
            content: Content::Deposit { v0, max_v0 },
        });
    }
    for (k, cp) in scene.checkpoints.iter().enumerate() {
        let given = titles.get(k);
        let [one, several] = given.map_or(["void cell", "void cells"], |t| t.marked);
        let note = match cp.voids.iter().filter(|v| **v).count() {
            0 => String::new(),
            1 => format!("1 {one}"),
            n => format!("{n} {several}"),
        };
        out.push(Panel {
            title: given.map_or_else(
                || format!("Squeezed to gap {} mm", num(cp.gap_mm, 3)),
                |t| t.title.clone(),
            ),
            note,
            content: Content::Checkpoint(k),
        });
    }
    if let (false, Some(widest)) = (scene.regions.is_empty(), scene.checkpoints.first()) {
        out.push(Panel {
            title: format!("Left dry at gap {} mm", num(widest.gap_mm, 3)),
            note: dry::note(&scene.regions),
            content: Content::Dry,
        });
    }
    out
}

/// The scale so that the scene's longest side spans `side_px`.
fn px_per_mm(scene: &Scene, side_px: f64) -> f64 {
    let [x0, y0, x1, y1] = scene.view_mm();
    side_px / (x1 - x0).max(y1 - y0)
}

/// The picture of one evaluated path: one SVG, panels side by side (wrapping
/// after `PANELS_PER_ROW`), the colour key and `scene.legend` below. The same
/// scene always gives the same bytes.
pub fn render_svg(scene: &Scene) -> Result<String, SceneError> {
    render_svg_in_rows(scene, PANELS_PER_ROW)
}

/// [`render_svg`] with `per_row` panels a row (at least one).
pub fn render_svg_in_rows(scene: &Scene, per_row: usize) -> Result<String, SceneError> {
    render_titled(scene, per_row, &[])
}

/// [`render_svg`] with checkpoint panel `k` titled by `titles[k]` (the rest
/// keep the squeeze's titles).
pub fn render_svg_titled(scene: &Scene, titles: &[CheckpointTitle]) -> Result<String, SceneError> {
    render_titled(scene, PANELS_PER_ROW, titles)
}

fn render_titled(
    scene: &Scene,
    per_row: usize,
    titles: &[CheckpointTitle],
) -> Result<String, SceneError> {
    let per_row = per_row.max(1);
    scene.check()?;
    let s = px_per_mm(scene, PLOT_SIDE_PX);
    let view_mm = scene.view_mm();
    let (plot_w, plot_h) = ((view_mm[2] - view_mm[0]) * s, (view_mm[3] - view_mm[1]) * s);
    let panels = panels_of(scene, titles);
    let row_h = PANEL_TITLE_PX + plot_h + PANEL_AXIS_PX;

    let mut body = Group::new();
    let mut row_widths = Vec::new();
    let (mut x, mut row) = (PAD_PX, 0usize);
    for (k, panel) in panels.iter().enumerate() {
        if k > 0 && k % per_row == 0 {
            row_widths.push(x);
            x = PAD_PX;
            row += 1;
        }
        let frame = Frame {
            left_px: x + PANEL_LEFT_PX,
            top_px: PAD_PX + HEADER_PX + row as f64 * row_h + PANEL_TITLE_PX,
            px_per_mm: s,
            view_mm,
        };
        body = body.add(draw_panel(scene, panel, &frame));
        x += PANEL_LEFT_PX + plot_w + PANEL_RIGHT_PX + panel.extra_right_px();
    }
    row_widths.push(x);
    // The page is as wide as its widest line: the panels, the title, the
    // grid line, the colour key, or one metric of the legend.
    let subtitle = grid_line(scene);
    let width = row_widths
        .iter()
        .copied()
        .chain([
            text_width_px(scene.title, 18.0) + PAD_PX,
            text_width_px(&subtitle, TEXT_FONT_PX) + PAD_PX,
            legend_keys_width(scene),
            legend_cell_width(scene),
        ])
        .fold(0.0, f64::max)
        + PAD_PX;
    let rows = row + 1;
    let legend_top = PAD_PX + HEADER_PX + rows as f64 * row_h + 6.0;
    let (legend, legend_h) = legend(scene, legend_top, width);
    let height = legend_top + legend_h + PAD_PX;

    let header = Group::new()
        .add(label(PAD_PX, PAD_PX + 18.0, scene.title, 18.0, "start").set("font-weight", "bold"))
        .add(
            label(PAD_PX, PAD_PX + 36.0, &subtitle, TEXT_FONT_PX, "start").set("fill", MUTED.hex()),
        );
    let doc = page(width, height).add(header).add(body).add(legend);
    Ok(doc.to_string())
}

/// An empty page of the given size with a white background and the font set.
pub fn page(width: f64, height: f64) -> Document {
    Document::new()
        .set("width", px(width))
        .set("height", px(height))
        .set("viewBox", format!("0 0 {} {}", px(width), px(height)))
        .set("font-family", FONT)
        .set("fill", INK.hex())
        .add(
            Rectangle::new()
                .set("width", "100%")
                .set("height", "100%")
                .set("fill", "#ffffff"),
        )
}

fn grid_line(scene: &Scene) -> String {
    let g = scene.grid;
    format!(
        "domain {} × {} mm · grid {} × {} cells of {} mm · bead {} mm",
        num(scene.domain.width, 3),
        num(scene.domain.height, 3),
        g.nx,
        g.ny,
        num(g.cell, 4),
        num(scene.bead_width_mm, 3)
    )
}

fn draw_panel(scene: &Scene, panel: &Panel, frame: &Frame) -> Group {
    let title_y = frame.top_px - 22.0;
    let mut g = Group::new().set("class", "panel").add(
        label(frame.left_px, title_y, &panel.title, TITLE_FONT_PX, "start")
            .set("font-weight", "bold"),
    );
    if !panel.note.is_empty() {
        g = g.add(
            label(
                frame.left_px,
                title_y + 14.0,
                &panel.note,
                TICK_FONT_PX,
                "start",
            )
            .set("fill", MUTED.hex()),
        );
    }
    // Labels go over the plot, in page px, so that they are not mirrored.
    let mut over_plot = None;
    let plot = match panel.content {
        Content::Targets => panels::targets(scene, frame),
        Content::Path => panels::path(scene, frame),
        Content::Deposit { v0, max_v0 } => {
            g = g.add(scale_bar(frame, [0.0, max_v0], "mm³/cell"));
            panels::deposit(scene, v0, max_v0, frame)
        }
        Content::AsRun { range } => {
            g = g.add(scale_bar(frame, range, "mm³/mm").set("class", "lambda-scale"));
            match scene.path {
                Some(p) => lambda::plot(scene, p, range, frame),
                None => Group::new(),
            }
        }
        Content::Checkpoint(k) => panels::checkpoint(scene, &scene.checkpoints[k], frame),
        Content::Dry => {
            over_plot = Some(dry::labels(scene, frame));
            dry::plot(scene, frame)
        }
    };
    g = g.add(frame.plot(plot)).add(mm_axes(frame, TICK_FONT_PX));
    match over_plot {
        Some(labels) => g.add(labels),
        None => g,
    }
}

/// A colour scale beside a plot: `lo` at the bottom, `hi` at the top, in
/// `unit` (the deposit's mm³ per cell from 0, the as-run bead's mm³/mm).
fn scale_bar(frame: &Frame, [lo, hi]: [f64; 2], unit: &str) -> Group {
    let (x, w) = (frame.right_px() + 30.0, 12.0);
    let (top, h) = (frame.top_px + 14.0, frame.height_px() - 14.0);
    let step = h / DEPOSIT_LEVELS as f64;
    let mut g = Group::new()
        .set("class", "scale")
        .set("shape-rendering", "crispEdges");
    for k in 0..DEPOSIT_LEVELS {
        let t = k as f64 / (DEPOSIT_LEVELS - 1) as f64;
        g = g.add(
            Rectangle::new()
                .set("x", px(x))
                .set("y", px(top + h - (k + 1) as f64 * step))
                .set("width", px(w))
                .set("height", px(step + 0.01))
                .set("fill", sequential(t).hex()),
        );
    }
    let mut labels = Group::new().add(
        label(
            x + w / 2.0,
            frame.top_px + 4.0,
            unit,
            TICK_FONT_PX,
            "middle",
        )
        .set("fill", MUTED.hex()),
    );
    for (frac, y) in [(1.0, top), (0.5, top + h / 2.0), (0.0, top + h)] {
        labels = labels.add(label(
            x + w + 4.0,
            y + 3.5,
            &sig(lo + frac * (hi - lo)),
            TICK_FONT_PX,
            "start",
        ));
    }
    g.add(
        Rectangle::new()
            .set("x", px(x))
            .set("y", px(top))
            .set("width", px(w))
            .set("height", px(h))
            .set("fill", "none")
            .set("stroke", FRAME.hex()),
    )
    .add(labels)
}

/// The colour key's entries: what the pictures' colours mean.
fn legend_keys(scene: &Scene) -> Vec<(Rgb, &'static str)> {
    let mut keys: Vec<(Rgb, &str)> = vec![
        (COOLING, "cooling surface"),
        (Rgb::WHITE, "non-cooling area"),
    ];
    if !scene.taboo_regions.is_empty() || scene.tab.iter().any(|t| *t > 0.0) {
        keys.push((TABOO, "taboo zone"));
    }
    if scene
        .taboo_regions
        .iter()
        .chain(scene.cooling_regions)
        .any(|r| r.vent)
    {
        keys.push((super::style::VENT_EDGE, "vent (dashed: air escapes)"));
    }
    let [x0, y0, x1, y1] = scene.view_mm();
    let [w, h] = scene.grid_extent_mm();
    if x0 < 0.0 || y0 < 0.0 || x1 > w || y1 > h {
        keys.push((OUTSIDE_GRID, "outside the grid"));
    }
    if scene.path.is_some() {
        keys.push((BEAD, "bead as laid"));
    }
    if scene.initial_voids.is_some_and(|v| v.iter().any(|x| *x)) {
        keys.push((INITIAL_VOID, "initial void"));
    }
    if !scene.checkpoints.is_empty() {
        keys.push((
            Rgb::WHITE.towards(MATERIAL, MATERIAL_MAX_OPACITY),
            "squeezed material",
        ));
        keys.push((VOID, "void (trapped air)"));
    }
    if !scene.regions.is_empty() {
        keys.push((DRY, "cooling cell left dry"));
    }
    keys
}

/// Width of one colour key entry: swatch, name and the space after it.
fn key_width(name: &str) -> f64 {
    17.0 + text_width_px(name, TEXT_FONT_PX) + 18.0
}

/// The colour key's row, from the page's left edge.
fn legend_keys_width(scene: &Scene) -> f64 {
    PAD_PX
        + legend_keys(scene)
            .iter()
            .map(|(_, name)| key_width(name))
            .sum::<f64>()
}

/// Width of one metric of the legend (every metric gets the widest's).
fn legend_cell_width(scene: &Scene) -> f64 {
    scene
        .legend
        .iter()
        .map(|(k, v)| text_width_px(&format!("{k}: {v}"), TEXT_FONT_PX) + 28.0)
        .fold(120.0, f64::max)
}

/// The colour key and the metrics, laid out from `top` across `width` px;
/// returns the group and its height.
fn legend(scene: &Scene, top: f64, width: f64) -> (Group, f64) {
    let mut g = Group::new().set("class", "legend");
    let mut x = PAD_PX;
    let y = top + 12.0;
    for (colour, name) in legend_keys(scene) {
        g = g
            .add(
                Rectangle::new()
                    .set("x", px(x))
                    .set("y", px(y - 10.0))
                    .set("width", 12)
                    .set("height", 12)
                    .set("fill", colour.hex())
                    .set("stroke", FRAME.hex()),
            )
            .add(label(x + 17.0, y, name, TEXT_FONT_PX, "start"));
        x += key_width(name);
    }
    let mut height = 20.0;
    if scene.legend.is_empty() {
        return (g, height);
    }
    let cell_w = legend_cell_width(scene);
    let cols = (((width - 2.0 * PAD_PX) / cell_w).floor() as usize).max(1);
    let line_h = 18.0;
    let metrics_top = top + height + 10.0;
    for (k, (name, value)) in scene.legend.iter().enumerate() {
        let (col, row) = (k % cols, k / cols);
        let (x, y) = (
            PAD_PX + col as f64 * cell_w,
            metrics_top + row as f64 * line_h + 12.0,
        );
        let entry = Text::new(format!("{name}: "))
            .set("x", px(x))
            .set("y", px(y))
            .set("font-size", num(TEXT_FONT_PX, 1))
            .set("fill", MUTED.hex())
            .add(
                TSpan::new(value.as_str())
                    .set("font-weight", "bold")
                    .set("fill", INK.hex()),
            );
        g = g.add(entry);
    }
    let rows = scene.legend.len().div_ceil(cols);
    height += 10.0 + rows as f64 * line_h;
    (g, height)
}

/// Longest side of each thumbnail plot, px.
pub const THUMB_SIDE_PX: f64 = 110.0;

/// A small picture for tables: the path over the target areas and, beside
/// it, the squeezed state at the widest checkpoint. No ticks, short captions.
pub fn thumbnail_svg(scene: &Scene) -> Result<String, SceneError> {
    scene.check()?;
    let s = px_per_mm(scene, THUMB_SIDE_PX);
    let view_mm = scene.view_mm();
    let (gap, caption_px) = (6.0, 9.0);
    let frame_at = |k: usize| Frame {
        left_px: 1.0 + k as f64 * ((view_mm[2] - view_mm[0]) * s + gap),
        top_px: 1.0,
        px_per_mm: s,
        view_mm,
    };
    let mut plots = vec![(
        frame_at(0),
        panels::path(scene, &frame_at(0)),
        "path".to_string(),
    )];
    if let Some(cp) = scene.checkpoints.first() {
        let caption = format!("gap {} mm", num(cp.gap_mm, 3));
        plots.push((
            frame_at(1),
            panels::checkpoint(scene, cp, &frame_at(1)),
            caption,
        ));
    }
    let mut g = Group::new();
    for (f, plot, caption) in &plots {
        g = g
            .add(f.plot(plot.clone()))
            .add(
                Rectangle::new()
                    .set("x", px(f.left_px))
                    .set("y", px(f.top_px))
                    .set("width", px(f.width_px()))
                    .set("height", px(f.height_px()))
                    .set("fill", "none")
                    .set("stroke", FRAME.hex()),
            )
            .add(
                label(
                    f.left_px,
                    f.bottom_px() + caption_px + 2.0,
                    caption,
                    caption_px,
                    "start",
                )
                .set("fill", MUTED.hex()),
            );
    }
    let last = plots[plots.len() - 1].0;
    let (width, height) = (last.right_px() + 1.0, last.bottom_px() + caption_px + 5.0);
    Ok(page(width, height).add(g).to_string())
}
