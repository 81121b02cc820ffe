//! The speed and bead chart (issue 14, Report): the planned speed and the
//! bead `λ` of each piece of the as-run path against the length along it
//! (`docs/programs.md`, "The as-run path", steps 2 and 3), two plots over
//! one x axis, so that a slow-down and the extra material it lays line up.

use super::axis::nice_ticks;
use super::chart::{hline, plot_frame, vline};
use super::frame::{label, px};
use super::render::page;
use super::style::{GRID_LINE, INK, MUTED, PALETTE, Rgb, num, sig};
use svg::node::element::{Group, Polyline};

/// One piece of an as-run path: where it starts along the path, its
/// length, the planned speed over it and the bead it lays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPiece {
    pub start_mm: f64,
    pub length_mm: f64,
    pub speed_mm_per_s: f64,
    pub lambda_mm3_per_mm: f64,
    /// The stroke it belongs to (from 0).
    pub stroke: usize,
}

/// What the chart shows.
#[derive(Debug, Clone, Copy)]
pub struct SpeedChart<'a> {
    /// In path order.
    pub pieces: &'a [SpeedPiece],
    /// The program's feed, mm/s, drawn as a reference line.
    pub feed_mm_per_s: f64,
    /// The bead the program was planned for, mm³/mm, a reference line.
    pub planned_lambda_mm3_per_mm: f64,
}

/// The chart's title, which the report shows it by.
pub const SPEED_CHART_TITLE: &str = "Planned speed and λ along the path";

const WIDTH_PX: f64 = 760.0;
const PLOT_LEFT_PX: f64 = 74.0;
const PLOT_TOP_PX: f64 = 44.0;
const PLOT_W_PX: f64 = 540.0;
const PLOT_H_PX: f64 = 130.0;
const PLOT_GAP_PX: f64 = 18.0;
const FONT_PX: f64 = 11.0;
const SPEED: Rgb = PALETTE[0];
const LAMBDA: Rgb = PALETTE[1];

/// One of the two plots: which value, its colour, axis title, reference.
struct Series {
    value: fn(&SpeedPiece) -> f64,
    colour: Rgb,
    title: &'static str,
    reference: f64,
    reference_label: String,
}

/// The chart as SVG: speed above, `λ` below, step lines per
/// piece, a dashed reference (the feed, the planned bead), a dotted line
/// where a new stroke starts.
pub fn speed_chart_svg(chart: &SpeedChart) -> String {
    let pieces: Vec<&SpeedPiece> = chart
        .pieces
        .iter()
        .filter(|p| {
            [
                p.start_mm,
                p.length_mm,
                p.speed_mm_per_s,
                p.lambda_mm3_per_mm,
            ]
            .iter()
            .all(|x| x.is_finite())
        })
        .collect();
    let length = pieces
        .iter()
        .map(|p| p.start_mm + p.length_mm)
        .fold(0.0, f64::max);
    let height = PLOT_TOP_PX + 2.0 * PLOT_H_PX + PLOT_GAP_PX + 58.0;
    let doc = page(WIDTH_PX, height).add(
        label(PLOT_LEFT_PX, 22.0, SPEED_CHART_TITLE, 14.0, "start").set("font-weight", "bold"),
    );
    if pieces.is_empty() || length <= 0.0 {
        return doc
            .add(
                label(
                    PLOT_LEFT_PX + PLOT_W_PX / 2.0,
                    PLOT_TOP_PX + PLOT_H_PX,
                    "no pieces laid",
                    13.0,
                    "middle",
                )
                .set("fill", MUTED.hex()),
            )
            .to_string();
    }
    let x_px = |s: f64| PLOT_LEFT_PX + PLOT_W_PX * s / length;
    let series = [
        Series {
            value: |p| p.speed_mm_per_s,
            colour: SPEED,
            title: "speed, mm/s",
            reference: chart.feed_mm_per_s,
            reference_label: format!("feed {}", sig(chart.feed_mm_per_s)),
        },
        Series {
            value: |p| p.lambda_mm3_per_mm,
            colour: LAMBDA,
            title: "λ, mm³/mm",
            reference: chart.planned_lambda_mm3_per_mm,
            reference_label: format!("planned {}", sig(chart.planned_lambda_mm3_per_mm)),
        },
    ];
    let mut doc = doc;
    for (k, s) in series.iter().enumerate() {
        let top = PLOT_TOP_PX + k as f64 * (PLOT_H_PX + PLOT_GAP_PX);
        doc = doc.add(plot(&pieces, s, top, length, &x_px));
    }
    // The shared x axis, under the lower plot.
    let bottom = PLOT_TOP_PX + 2.0 * PLOT_H_PX + PLOT_GAP_PX;
    let mut axis = Group::new().set("font-size", num(FONT_PX, 1));
    let (ticks, decimals) = nice_ticks(0.0, length, 8);
    for s in ticks {
        axis = axis.add(label(
            x_px(s),
            bottom + 16.0,
            &num(s, decimals),
            FONT_PX,
            "middle",
        ));
    }
    axis = axis.add(label(
        PLOT_LEFT_PX + PLOT_W_PX / 2.0,
        bottom + 34.0,
        "mm along the path (the strokes' length; travel left out)",
        12.0,
        "middle",
    ));
    if pieces.iter().any(|p| p.stroke != pieces[0].stroke) {
        axis = axis.add(
            label(
                PLOT_LEFT_PX,
                bottom + 52.0,
                "dotted: a new stroke starts",
                10.0,
                "start",
            )
            .set("fill", MUTED.hex()),
        );
    }
    doc.add(axis).to_string()
}

/// One plot at `top` px: grid, stroke starts, the step line, the reference
/// line and its label, the frame and the y axis.
fn plot(
    pieces: &[&SpeedPiece],
    series: &Series,
    top: f64,
    length: f64,
    x_px: &impl Fn(f64) -> f64,
) -> Group {
    let [lo, hi] = value_range(pieces.iter().map(|p| (series.value)(p)), series.reference);
    let y_px = |v: f64| top + PLOT_H_PX * (1.0 - ((v - lo) / (hi - lo)).clamp(0.0, 1.0));
    let (right, bottom) = (PLOT_LEFT_PX + PLOT_W_PX, top + PLOT_H_PX);
    let mut grid = Group::new()
        .set("stroke", GRID_LINE.hex())
        .set("stroke-width", 1);
    let mut axis = Group::new().set("font-size", num(FONT_PX, 1));
    let (yt, yd) = nice_ticks(lo, hi, 4);
    for v in yt {
        grid = grid.add(hline(PLOT_LEFT_PX, right, y_px(v)));
        axis = axis.add(label(
            PLOT_LEFT_PX - 6.0,
            y_px(v) + 4.0,
            &num(v, yd),
            FONT_PX,
            "end",
        ));
    }
    for s in nice_ticks(0.0, length, 8).0 {
        grid = grid.add(vline(x_px(s), top, bottom));
    }
    let mut starts = Group::new()
        .set("stroke", MUTED.hex())
        .set("stroke-width", 1)
        .set("stroke-dasharray", "1 3");
    for w in pieces.windows(2).filter(|w| w[0].stroke != w[1].stroke) {
        starts = starts.add(vline(x_px(w[1].start_mm), top, bottom));
    }
    let mut line = Group::new()
        .set("fill", "none")
        .set("stroke", series.colour.hex())
        .set("stroke-width", 1.6)
        .set("stroke-linejoin", "round");
    for points in steps(pieces, series.value, x_px, &y_px) {
        line = line.add(Polyline::new().set("points", points));
    }
    let (yx, yy) = (22.0, top + PLOT_H_PX / 2.0);
    let mut g = Group::new().add(grid).add(starts).add(line);
    if series.reference.is_finite() && series.reference > 0.0 {
        let yr = y_px(series.reference);
        g = g
            .add(
                hline(PLOT_LEFT_PX, right, yr)
                    .set("stroke", INK.hex())
                    .set("stroke-width", 1)
                    .set("stroke-dasharray", "5 3"),
            )
            .add(
                label(
                    right + 6.0,
                    yr + 4.0,
                    &series.reference_label,
                    FONT_PX,
                    "start",
                )
                .set("fill", MUTED.hex()),
            );
    }
    g.add(plot_frame(PLOT_LEFT_PX, top, PLOT_W_PX, PLOT_H_PX))
        .add(axis)
        .add(
            label(yx, yy, series.title, 12.0, "middle")
                .set("fill", series.colour.hex())
                .set("transform", format!("rotate(-90 {} {})", px(yx), px(yy))),
        )
}

/// The values shown, `[lo, hi]`: the values and the reference with a
/// margin of 5 %, reaching at least 10 % below the most, so that a
/// change of a few per mille does not fill the plot like a slow-down.
fn value_range(values: impl Iterator<Item = f64>, reference: f64) -> [f64; 2] {
    let (lo, hi) = values
        .chain([reference].into_iter().filter(|r| r.is_finite()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return [0.0, 1.0];
    }
    let lo = lo.min(hi - 0.1 * hi.abs());
    if hi <= lo {
        return [lo - 1.0, hi + 1.0];
    }
    let margin = 0.05 * (hi - lo);
    [lo - margin, hi + margin]
}

/// Each stroke's pieces as a step line (`points` attributes): a level
/// from each piece's start to its end, runs of one value as one step.
fn steps(
    pieces: &[&SpeedPiece],
    value: fn(&SpeedPiece) -> f64,
    x_px: &impl Fn(f64) -> f64,
    y_px: &impl Fn(f64) -> f64,
) -> Vec<String> {
    let mut lines: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut stroke = None;
    for p in pieces {
        let (x0, x1, y) = (
            x_px(p.start_mm),
            x_px(p.start_mm + p.length_mm),
            y_px(value(p)),
        );
        if stroke != Some(p.stroke) {
            stroke = Some(p.stroke);
            lines.push(Vec::new());
        }
        let Some(line) = lines.last_mut() else {
            continue;
        };
        match line.as_mut_slice() {
            [.., a, b] if a[1] == y && b[1] == y => b[0] = x1,
            [.., b] => {
                if b[1] != y {
                    line.push([x0, y]);
                }
                line.push([x1, y]);
            }
            [] => line.extend([[x0, y], [x1, y]]),
        }
    }
    lines
        .iter()
        .map(|l| {
            l.iter()
                .map(|p| format!("{},{}", px(p[0]), px(p[1])))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(start_mm: f64, value: f64, stroke: usize) -> SpeedPiece {
        SpeedPiece {
            start_mm,
            length_mm: 1.0,
            speed_mm_per_s: value,
            lambda_mm3_per_mm: value,
            stroke,
        }
    }

    #[test]
    fn the_range_shows_at_least_the_top_tenth_and_keeps_the_reference() {
        let [lo, hi] = value_range([9.9, 10.0].into_iter(), 10.0);
        assert!((lo - (9.0 - 0.05)).abs() < 1e-12 && (hi - 10.05).abs() < 1e-12);
        let [lo, hi] = value_range([2.0, 10.0].into_iter(), 12.0);
        assert!((lo - 1.5).abs() < 1e-12 && (hi - 12.5).abs() < 1e-12);
        assert_eq!(value_range(std::iter::empty(), f64::NAN), [0.0, 1.0]);
    }

    #[test]
    fn equal_neighbours_make_one_step_and_a_new_stroke_a_new_line() {
        let pieces = [
            piece(0.0, 2.0, 0),
            piece(1.0, 2.0, 0),
            piece(2.0, 1.0, 0),
            piece(3.0, 1.0, 1),
        ];
        let refs: Vec<&SpeedPiece> = pieces.iter().collect();
        let lines = steps(&refs, |p| p.speed_mm_per_s, &|s| 10.0 * s, &|v| v);
        assert_eq!(lines, ["0,2 20,2 20,1 30,1", "30,1 40,1"]);
    }
}
