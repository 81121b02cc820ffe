//! The comparison picture: the expert's and the optimized path's scenes
//! side by side (two panels a row each), each evaluated at the amount that reaches the target
//! coverage (at its own amount when it cannot), each with its cooling
//! cells left dry per region, and both coverage curves below them with the
//! target and the amounts that reach it.

use super::Input;
use anyhow::Result;
use svg::node::element::{Circle, Group, Line, Polyline, Rectangle, Text};
use timplan::model::Model;
use timplan::optimize::compare::{CURVE_END, CURVE_START, Comparison, Side};
use timplan::product::{Product, RegionMasks};
use timplan::report::render_svg_in_rows;
use timplan::report::style::{FONT, FRAME, GRID_LINE, INK, MUTED, PALETTE, num};

const GAP_PX: f64 = 16.0;
const CHART_LEFT_PX: f64 = 70.0;
const CHART_TOP_PX: f64 = 40.0;
/// The narrowest the chart's plot gets, px.
const CHART_W_PX: f64 = 560.0;
/// Room right of the chart's plot for its legend, px.
const CHART_LEGEND_PX: f64 = 420.0;
/// Panels per row of each path's picture: two rows of two, so that the two
/// pictures side by side are four panels wide and the chart below them
/// reads at full width.
const PANELS_PER_ROW: usize = 2;
const CHART_H_PX: f64 = 240.0;
const CHART_BOTTOM_PX: f64 = 56.0;
const FONT_PX: f64 = 11.0;

/// One SVG: both scenes next to each other, the coverage curves below.
pub fn comparison_svg(
    product: &Product,
    model: &Model,
    c: &Comparison,
    inputs: [&Input; 2],
) -> Result<String> {
    let mut scenes = Vec::new();
    for (side, input, name) in [
        (&c.expert, inputs[0], "Expert"),
        (&c.optimized, inputs[1], "Optimized"),
    ] {
        scenes.push(side_svg(product, model, side, input, name)?);
    }
    let sizes: Vec<[f64; 2]> = scenes.iter().map(|s| svg_size(s)).collect();
    let width =
        (sizes[0][0] + GAP_PX + sizes[1][0]).max(CHART_LEFT_PX + CHART_W_PX + CHART_LEGEND_PX);
    let chart_w = width - CHART_LEFT_PX - CHART_LEGEND_PX;
    let scenes_h = sizes[0][1].max(sizes[1][1]);
    let chart_h = CHART_TOP_PX + CHART_H_PX + CHART_BOTTOM_PX;
    let height = scenes_h + chart_h;

    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"{FONT}\" fill=\"{ink}\">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n",
        w = num(width, 1),
        h = num(height, 1),
        ink = INK.hex()
    );
    out += &placed(&scenes[0], 0.0, 0.0);
    out += &placed(&scenes[1], sizes[0][0] + GAP_PX, 0.0);
    out += &curves_chart(c, chart_w)
        .set("transform", format!("translate(0 {})", num(scenes_h, 1)))
        .to_string();
    out += "\n</svg>\n";
    Ok(out)
}

fn side_svg(
    product: &Product,
    model: &Model,
    side: &Side,
    input: &Input,
    name: &str,
) -> Result<String> {
    let mut ws = model.workspace();
    let file = input
        .file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (amount, when) = match side.amount_mm3() {
        Some(a) => (Some(a), "at the target coverage".to_string()),
        None => (None, "target not reached: at its own amount".to_string()),
    };
    let eval = model.evaluate_into(&input.path, amount, &mut ws)?;
    let title = format!("{name}: {file}, {when}");
    let mut scene = crate::cli::picture::scene(product, model, Some((&input.path, &ws, &eval)));
    scene.title = &title;
    scene.regions = crate::cli::picture::region_cover(&RegionMasks::new(product), &ws);
    Ok(render_svg_in_rows(&scene, PANELS_PER_ROW)?)
}

/// The `width` and `height` attributes of an SVG's root element.
fn svg_size(svg: &str) -> [f64; 2] {
    let root = svg.split('>').next().unwrap_or("");
    let attr = |name: &str| {
        root.split(&format!(" {name}=\""))
            .nth(1)
            .and_then(|rest| rest.split('"').next())
            .and_then(|v| v.trim_end_matches("px").parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    [attr("width"), attr("height")]
}

/// An SVG document nested at `(x, y)`.
fn placed(svg: &str, x: f64, y: f64) -> String {
    let body = match svg.find("<svg") {
        Some(i) => &svg[i + 4..],
        None => svg,
    };
    format!("<svg x=\"{}\" y=\"{}\"{body}\n", num(x, 1), num(y, 1))
}

/// Coverage against amount (in `A0`) for both paths.
fn curves_chart(c: &Comparison, chart_w: f64) -> Group {
    let a0 = c.nominal_amount_mm3;
    let lowest = c
        .expert
        .curve
        .iter()
        .chain(&c.optimized.curve)
        .map(|p| p.coverage)
        .fold(c.coverage, f64::min);
    let y_lo = ((lowest * 10.0).floor() / 10.0).clamp(0.0, 0.9);
    let x =
        |share: f64| CHART_LEFT_PX + (share - CURVE_START) / (CURVE_END - CURVE_START) * chart_w;
    let y = |cov: f64| CHART_TOP_PX + (1.0 - (cov - y_lo) / (1.0 - y_lo)) * CHART_H_PX;
    let text = |x: f64, y: f64, s: &str, anchor: &str| {
        Text::new(s)
            .set("x", num(x, 1))
            .set("y", num(y, 1))
            .set("font-size", num(FONT_PX, 0))
            .set("text-anchor", anchor)
    };
    let mut g = Group::new().add(
        text(
            CHART_LEFT_PX,
            CHART_TOP_PX - 18.0,
            "Coverage at the widest gap against the amount laid",
            "start",
        )
        .set("font-size", "13")
        .set("font-weight", "bold"),
    );
    let mut tick = y_lo;
    while tick <= 1.0 + 1e-9 {
        g = g
            .add(
                Line::new()
                    .set("x1", num(x(CURVE_START), 1))
                    .set("x2", num(x(CURVE_END), 1))
                    .set("y1", num(y(tick), 1))
                    .set("y2", num(y(tick), 1))
                    .set("stroke", GRID_LINE.hex()),
            )
            .add(text(
                x(CURVE_START) - 6.0,
                y(tick) + 4.0,
                &format!("{:.0} %", 100.0 * tick),
                "end",
            ));
        tick += 0.1;
    }
    for k in 1..=6 {
        let share = 0.5 * k as f64;
        g = g.add(text(
            x(share),
            y(y_lo) + 16.0,
            &format!("{}·A0", num(share, 1)),
            "middle",
        ));
    }
    g = g
        .add(text(
            x(0.5 * (CURVE_START + CURVE_END)),
            y(y_lo) + 34.0,
            &format!("amount (A0 = {} mm³)", num(a0, 2)),
            "middle",
        ))
        .add(
            Rectangle::new()
                .set("x", num(x(CURVE_START), 1))
                .set("y", num(CHART_TOP_PX, 1))
                .set("width", num(chart_w, 1))
                .set("height", num(CHART_H_PX, 1))
                .set("fill", "none")
                .set("stroke", FRAME.hex()),
        )
        .add(
            Line::new()
                .set("x1", num(x(CURVE_START), 1))
                .set("x2", num(x(CURVE_END), 1))
                .set("y1", num(y(c.coverage), 1))
                .set("y2", num(y(c.coverage), 1))
                .set("stroke", MUTED.hex())
                .set("stroke-dasharray", "5 4"),
        )
        .add(
            text(
                x(CURVE_END) - 6.0,
                y(c.coverage) + 14.0,
                &format!("C* = {:.2} %", 100.0 * c.coverage),
                "end",
            )
            .set("fill", MUTED.hex()),
        );
    for (k, (side, name)) in [(&c.expert, "expert"), (&c.optimized, "optimized")]
        .into_iter()
        .enumerate()
    {
        let colour = PALETTE[k].hex();
        let points: Vec<String> = side
            .curve
            .iter()
            .map(|p| {
                format!(
                    "{},{}",
                    num(x(p.amount_mm3 / a0), 1),
                    num(y(p.coverage.max(y_lo)), 1)
                )
            })
            .collect();
        g = g.add(
            Polyline::new()
                .set("points", points.join(" "))
                .set("fill", "none")
                .set("stroke", colour.clone())
                .set("stroke-width", "2"),
        );
        let legend_y = CHART_TOP_PX + 0.5 * CHART_H_PX + 18.0 * k as f64;
        let label = match (side.amount_mm3(), side.overflow_ratio()) {
            (Some(a), Some(r)) => format!(
                "{name}: C* at {}·A0, overflow ratio {}",
                num(a / a0, 3),
                num(r, 4)
            ),
            (Some(a), None) => format!("{name}: C* at {}·A0", num(a / a0, 3)),
            (None, _) => format!("{name}: C* not reached by 3·A0"),
        };
        g = g
            .add(
                Line::new()
                    .set("x1", num(x(CURVE_END) + 6.0, 1))
                    .set("x2", num(x(CURVE_END) + 26.0, 1))
                    .set("y1", num(legend_y, 1))
                    .set("y2", num(legend_y, 1))
                    .set("stroke", colour.clone())
                    .set("stroke-width", "2"),
            )
            .add(text(x(CURVE_END) + 30.0, legend_y + 4.0, &label, "start"));
        if let Some(a) = side.amount_mm3() {
            g = g.add(
                Circle::new()
                    .set("cx", num(x((a / a0).clamp(CURVE_START, CURVE_END)), 1))
                    .set("cy", num(y(c.coverage), 1))
                    .set("r", "4")
                    .set("fill", colour),
            );
        }
    }
    g
}
