//! A grouped bar chart: one group per category (e.g. a study's weight
//! configuration), one bar per series (e.g. mean coverage, convergence
//! ratio, average performance, ours and the paper's; `docs/optimizer.md`,
//! "Study").

use super::axis::nice_ticks;
use super::chart::plot_frame;
use super::frame::{label, line, px};
use super::render::page;
use super::style::{GRID_LINE, MUTED, Rgb, num, text_width_px};
use svg::node::element::{Group, Rectangle, Title};

/// One series: a value per category, `None` where there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    pub label: String,
    pub values: Vec<Option<f64>>,
}

/// A grouped bar chart's data.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    pub title: String,
    pub y_label: String,
    pub categories: Vec<String>,
    /// Series `2k` and `2k + 1` get a dark and a light shade of one hue: put
    /// a figure of ours first and the paper's same figure after it.
    pub series: Vec<BarSeries>,
    /// The value axis; `None` fits the values (always including 0).
    pub y_range: Option<[f64; 2]>,
}

/// Dark and light shades of six hues (ColorBrewer "Paired", reordered).
const PAIRED: [Rgb; 12] = [
    Rgb(31, 120, 180),
    Rgb(166, 206, 227),
    Rgb(51, 160, 44),
    Rgb(178, 223, 138),
    Rgb(255, 127, 0),
    Rgb(253, 191, 111),
    Rgb(227, 26, 28),
    Rgb(251, 154, 153),
    Rgb(106, 61, 154),
    Rgb(202, 178, 214),
    Rgb(177, 89, 40),
    Rgb(255, 255, 153),
];

const FONT_PX: f64 = 11.0;
const PLOT_LEFT_PX: f64 = 64.0;
const PLOT_H_PX: f64 = 260.0;
/// Bars at least this wide carry their value on top.
const VALUE_LABEL_MIN_BAR_PX: f64 = 20.0;

/// The bar chart as SVG: bars grouped per category, a legend of series,
/// category labels (slanted when they do not fit), a value axis with grid
/// lines. Each bar carries its exact value as a tooltip (`<title>`).
pub fn bar_chart_svg(chart: &BarChart) -> String {
    let n_series = chart.series.len().max(1);
    let n_cat = chart.categories.len().max(1);
    let bar_w = (360.0 / (n_cat * n_series) as f64).clamp(6.0, 26.0);
    let group_gap = (bar_w * 1.2).max(8.0);
    let group_w = n_series as f64 * bar_w + group_gap;
    let plot_w = (n_cat as f64 * group_w).max(240.0);

    let widest_label = chart
        .categories
        .iter()
        .map(|c| text_width_px(c, FONT_PX))
        .fold(0.0, f64::max);
    let slanted = widest_label > group_w - 4.0;
    let label_h = if slanted {
        widest_label * 0.71 + 14.0
    } else {
        20.0
    };
    // A slanted first label reaches left of its group: keep it on the page.
    let left = if slanted {
        PLOT_LEFT_PX.max(widest_label * 0.71 - group_w / 2.0 + 10.0)
    } else {
        PLOT_LEFT_PX
    };

    // Legend rows above the plot.
    let mut legend = Group::new().set("font-size", num(FONT_PX, 1));
    let (mut lx, mut ly) = (left, 46.0);
    let legend_right = left + plot_w.max(420.0);
    for (k, s) in chart.series.iter().enumerate() {
        let w = 18.0 + text_width_px(&s.label, FONT_PX) + 16.0;
        if lx + w > legend_right && lx > left {
            lx = left;
            ly += 18.0;
        }
        legend = legend
            .add(swatch(lx, ly - 9.0, PAIRED[k % PAIRED.len()]))
            .add(label(lx + 16.0, ly, &s.label, FONT_PX, "start"));
        lx += w;
    }
    let plot_top = ly + 16.0;
    let plot_bottom = plot_top + PLOT_H_PX;
    // As wide as the plot, or as the title where that is wider.
    let width = (left + plot_w.max(420.0)).max(left + text_width_px(&chart.title, 14.0)) + 16.0;
    let height = plot_bottom + label_h + 12.0;

    let values = chart
        .series
        .iter()
        .flat_map(|s| s.values.iter().flatten().copied());
    let [lo, hi] = chart.y_range.unwrap_or_else(|| fit(values));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let y_px = |v: f64| plot_bottom - PLOT_H_PX * ((v - lo) / span).clamp(0.0, 1.0);

    let mut axis = Group::new().set("font-size", num(FONT_PX, 1));
    let mut grid = Group::new()
        .set("stroke", GRID_LINE.hex())
        .set("stroke-width", 1);
    let (ticks, decimals) = nice_ticks(lo, lo + span, 5);
    for t in ticks {
        let y = y_px(t);
        grid = grid.add(line(left, y, left + plot_w, y));
        axis = axis.add(label(
            left - 6.0,
            y + 4.0,
            &num(t, decimals),
            FONT_PX,
            "end",
        ));
    }
    let (yx, yy) = (18.0, plot_top + PLOT_H_PX / 2.0);
    axis = axis.add(
        label(yx, yy, &chart.y_label, 12.0, "middle")
            .set("transform", format!("rotate(-90 {} {})", px(yx), px(yy))),
    );

    let zero = y_px(0.0_f64.clamp(lo, lo + span));
    let mut bars = Group::new()
        .set("class", "bars")
        .set("shape-rendering", "crispEdges");
    let mut value_labels = Group::new().set("font-size", "9").set("fill", MUTED.hex());
    for (c, category) in chart.categories.iter().enumerate() {
        let gx = left + c as f64 * group_w + group_gap / 2.0;
        for (k, s) in chart.series.iter().enumerate() {
            let Some(v) = s.values.get(c).copied().flatten().filter(|v| v.is_finite()) else {
                continue;
            };
            let x = gx + k as f64 * bar_w;
            let (top, bottom) = (y_px(v).min(zero), y_px(v).max(zero));
            bars = bars.add(
                Rectangle::new()
                    .set("x", px(x))
                    .set("y", px(top))
                    .set("width", px(bar_w - 1.0))
                    .set("height", px((bottom - top).max(0.5)))
                    .set("fill", PAIRED[k % PAIRED.len()].hex())
                    .add(Title::new(format!(
                        "{category} · {}: {}",
                        s.label,
                        num(v, 4)
                    ))),
            );
            if bar_w >= VALUE_LABEL_MIN_BAR_PX {
                value_labels = value_labels.add(label(
                    x + bar_w / 2.0,
                    top - 3.0,
                    &format!("{v:.2}"),
                    9.0,
                    "middle",
                ));
            }
        }
        let cx = gx + (n_series as f64 * bar_w) / 2.0;
        let ty = plot_bottom + 14.0;
        let mut text = label(
            cx,
            ty,
            category,
            FONT_PX,
            if slanted { "end" } else { "middle" },
        );
        if slanted {
            text = text.set("transform", format!("rotate(-45 {} {})", px(cx), px(ty)));
        }
        axis = axis.add(text);
    }
    let frame = plot_frame(left, plot_top, plot_w, PLOT_H_PX);
    page(width, height)
        .add(label(left, 22.0, &chart.title, 14.0, "start").set("font-weight", "bold"))
        .add(legend)
        .add(grid)
        .add(bars)
        .add(value_labels)
        .add(frame)
        .add(axis)
        .to_string()
}

/// `[min(0, lo), max(0, hi)]` of the finite values, the top a little above
/// the highest bar; `[0, 1]` without any.
fn fit(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    let mut any = false;
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
        any = true;
    }
    if !any || hi <= lo {
        return [0.0, 1.0];
    }
    let (ticks, _) = nice_ticks(lo, hi, 5);
    let step = match ticks.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    };
    [lo, (hi * 1.02 / step).ceil() * step]
}

fn swatch(x: f64, y: f64, colour: Rgb) -> Rectangle {
    Rectangle::new()
        .set("x", px(x))
        .set("y", px(y))
        .set("width", 11)
        .set("height", 11)
        .set("fill", colour.hex())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_axis_starts_at_zero_and_tops_the_highest_bar() {
        assert_eq!(fit([0.3, 0.92].into_iter()), [0.0, 1.0]);
        assert_eq!(fit([12.0, 47.0].into_iter()), [0.0, 50.0]);
        assert_eq!(fit([-2.0, 3.0].into_iter())[0], -2.0);
        assert_eq!(fit([f64::NAN].into_iter()), [0.0, 1.0]);
    }
}
