//! The convergence chart: best-so-far objective against evaluations for
//! every run of an optimization (`docs/optimizer.md`, "Runs"), the selected
//! run highlighted. A log scale is used when the values span two decades or
//! more; values that are infinite or far above the rest (penalties at the
//! start of a run) are drawn at the top edge, and the chart says so.

use super::axis::{YAxis, nice_ticks};
use super::frame::{label, px};
use super::render::page;
use super::style::{FRAME, GRID_LINE, INK, MUTED, PALETTE, num, sig};
use svg::node::element::{Group, Line, Polyline, Rectangle, Text};

/// One run's trace.
#[derive(Debug, Clone, Copy)]
pub struct RunHistory<'a> {
    /// The run's index (from 0).
    pub run: usize,
    /// Its number of segments `K`.
    pub segments: usize,
    /// Objective after each evaluation, first evaluation first. Taken as
    /// best-so-far; a raw trace is turned into one (running minimum, NaN
    /// skipped).
    pub best_so_far: &'a [f64],
    pub converged: bool,
    /// The run whose path was selected.
    pub selected: bool,
}

const WIDTH_PX: f64 = 760.0;
const PLOT_LEFT_PX: f64 = 74.0;
const PLOT_TOP_PX: f64 = 44.0;
const PLOT_W_PX: f64 = 480.0;
const PLOT_H_PX: f64 = 280.0;
const FONT_PX: f64 = 11.0;
/// Legend entries before "… and n more".
const LEGEND_MAX: usize = 22;

/// Running minimum; NaN does not count, +inf until the first number.
fn best_so_far(trace: &[f64]) -> Vec<f64> {
    let mut best = f64::INFINITY;
    trace
        .iter()
        .map(|v| {
            if *v < best {
                best = *v;
            }
            best
        })
        .collect()
}

/// Best-so-far objective against evaluations for every run, with axis
/// labels and a legend (run, K); the selected run drawn bold and black, runs
/// that did not converge dashed.
pub fn convergence_chart_svg(runs: &[RunHistory]) -> String {
    let traces: Vec<Vec<f64>> = runs.iter().map(|r| best_so_far(r.best_so_far)).collect();
    let evaluations = traces.iter().map(Vec::len).max().unwrap_or(0);
    // A run's evaluations before its first finite value (a first phase
    // scored on a coarser model, `optimize/runs/run.rs`) are not drawn: its
    // line starts at that value.
    let leads: Vec<usize> = traces
        .iter()
        .map(|t| match t.iter().take_while(|v| v.is_infinite()).count() {
            // A run with no value at all is drawn at the top edge.
            n if n == t.len() => 0,
            n => n,
        })
        .collect();
    let all: Vec<f64> = traces
        .iter()
        .zip(&leads)
        .flat_map(|(t, &lead)| t[lead..].iter().copied())
        .collect();
    let height = PLOT_TOP_PX + PLOT_H_PX + 64.0;
    let mut doc = page(WIDTH_PX, height).add(
        label(
            PLOT_LEFT_PX,
            22.0,
            "Convergence: best objective so far",
            14.0,
            "start",
        )
        .set("font-weight", "bold"),
    );
    let plot_box = plot_frame(PLOT_LEFT_PX, PLOT_TOP_PX, PLOT_W_PX, PLOT_H_PX);
    let Some(y) = YAxis::fit(&all) else {
        let message = if runs.is_empty() {
            "no runs"
        } else {
            "no finite objective values"
        };
        return doc
            .add(plot_box)
            .add(
                label(
                    PLOT_LEFT_PX + PLOT_W_PX / 2.0,
                    PLOT_TOP_PX + PLOT_H_PX / 2.0,
                    message,
                    13.0,
                    "middle",
                )
                .set("fill", MUTED.hex()),
            )
            .to_string();
    };
    let x_max = evaluations.max(1) as f64;
    let x_px = |e: f64| PLOT_LEFT_PX + PLOT_W_PX * e / x_max;
    let y_px = |v: f64| PLOT_TOP_PX + PLOT_H_PX * (1.0 - y.frac(v));

    let mut axes = Group::new().set("font-size", num(FONT_PX, 1));
    let mut grid = Group::new()
        .set("stroke", GRID_LINE.hex())
        .set("stroke-width", 1);
    for (v, text) in y.ticks() {
        let yp = y_px(v);
        grid = grid.add(hline(PLOT_LEFT_PX, PLOT_LEFT_PX + PLOT_W_PX, yp));
        axes = axes.add(label(PLOT_LEFT_PX - 6.0, yp + 4.0, &text, FONT_PX, "end"));
    }
    let (xt, xd) = nice_ticks(0.0, x_max, 6);
    for e in xt {
        let xp = x_px(e);
        grid = grid.add(vline(xp, PLOT_TOP_PX, PLOT_TOP_PX + PLOT_H_PX));
        axes = axes.add(label(
            xp,
            PLOT_TOP_PX + PLOT_H_PX + 16.0,
            &num(e, xd),
            FONT_PX,
            "middle",
        ));
    }
    axes = axes.add(label(
        PLOT_LEFT_PX + PLOT_W_PX / 2.0,
        PLOT_TOP_PX + PLOT_H_PX + 36.0,
        "evaluations",
        12.0,
        "middle",
    ));
    let y_title = if y.log {
        "best objective (log scale)"
    } else {
        "best objective"
    };
    let (yx, yy) = (20.0, PLOT_TOP_PX + PLOT_H_PX / 2.0);
    axes = axes.add(
        label(yx, yy, y_title, 12.0, "middle")
            .set("transform", format!("rotate(-90 {} {})", px(yx), px(yy))),
    );
    let mut note = match (y.clipped_above, y.infinite) {
        (true, true) => format!(
            "values above {} and infinite ones are drawn at the top edge",
            sig(y.hi)
        ),
        (true, false) => format!("values above {} are drawn at the top edge", sig(y.hi)),
        (false, true) => "infinite values are drawn at the top edge".to_string(),
        (false, false) => String::new(),
    };
    if leads.iter().any(|&lead| lead > 0) {
        let late = "a line starts at its run's first value: a first phase scored on coarser cells is not drawn";
        note = if note.is_empty() {
            late.to_string()
        } else {
            format!("{note}; {late}")
        };
    }
    if !note.is_empty() {
        axes = axes.add(
            label(
                PLOT_LEFT_PX,
                PLOT_TOP_PX + PLOT_H_PX + 54.0,
                &note,
                10.0,
                "start",
            )
            .set("fill", MUTED.hex()),
        );
    }

    let mut lines = Group::new()
        .set("fill", "none")
        .set("stroke-linejoin", "round");
    let mut selected_line = None;
    for (k, ((run, trace), &lead)) in runs.iter().zip(&traces).zip(&leads).enumerate() {
        let points = step_points(trace, lead, &x_px, &y_px);
        if points.is_empty() {
            continue;
        }
        let mut line = Polyline::new().set("points", points);
        if !run.converged {
            line = line.set("stroke-dasharray", "5 3");
        }
        if run.selected {
            selected_line = Some(line.set("stroke", INK.hex()).set("stroke-width", 2.6));
        } else {
            lines = lines.add(
                line.set("stroke", PALETTE[k % PALETTE.len()].hex())
                    .set("stroke-width", 1.4)
                    .set("stroke-opacity", 0.8),
            );
        }
    }
    if let Some(line) = selected_line {
        lines = lines.add(line);
    }
    doc = doc.add(grid).add(lines).add(plot_box).add(axes);
    doc.add(legend(runs)).to_string()
}

/// The step function of a best-so-far trace as `points`: evaluation `k`
/// (from 0) is at x = `k + 1`.
/// The step line of `trace` from its entry `from` on.
fn step_points(
    trace: &[f64],
    from: usize,
    x_px: &impl Fn(f64) -> f64,
    y_px: &impl Fn(f64) -> f64,
) -> String {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for (k, v) in trace.iter().enumerate().skip(from) {
        let x = (k + 1) as f64;
        match pts.last() {
            None => pts.push([x_px(x), y_px(*v)]),
            Some(last) if (last[1] - y_px(*v)).abs() > 1e-9 => {
                let prev_y = last[1];
                pts.push([x_px(x), prev_y]);
                pts.push([x_px(x), y_px(*v)]);
            }
            _ => {}
        }
    }
    if let (Some(last), Some(_)) = (pts.last().copied(), trace.last()) {
        let end = x_px(trace.len() as f64);
        if last[0] < end {
            pts.push([end, last[1]]);
        }
    }
    pts.iter()
        .map(|p| format!("{},{}", px(p[0]), px(p[1])))
        .collect::<Vec<_>>()
        .join(" ")
}

fn legend(runs: &[RunHistory]) -> Group {
    let x = PLOT_LEFT_PX + PLOT_W_PX + 20.0;
    let mut g = Group::new().set("font-size", num(FONT_PX, 1));
    let mut y = PLOT_TOP_PX + 8.0;
    // The selected run first, then the others in their given order.
    let mut order: Vec<usize> = (0..runs.len()).filter(|k| runs[*k].selected).collect();
    order.extend((0..runs.len()).filter(|k| !runs[*k].selected));
    for (shown, k) in order.iter().enumerate() {
        if shown == LEGEND_MAX {
            let more = order.len() - LEGEND_MAX;
            g = g.add(
                label(x, y + 4.0, &format!("… and {more} more"), FONT_PX, "start")
                    .set("fill", MUTED.hex()),
            );
            y += 16.0;
            break;
        }
        let run = &runs[*k];
        let (colour, width) = if run.selected {
            (INK, 2.6)
        } else {
            (PALETTE[k % PALETTE.len()], 1.4)
        };
        let mut sample = Line::new()
            .set("x1", px(x))
            .set("y1", px(y))
            .set("x2", px(x + 22.0))
            .set("y2", px(y))
            .set("stroke", colour.hex())
            .set("stroke-width", width);
        if !run.converged {
            sample = sample.set("stroke-dasharray", "5 3");
        }
        let text = if run.selected {
            format!("run {} · K = {} (selected)", run.run, run.segments)
        } else {
            format!("run {} · K = {}", run.run, run.segments)
        };
        let mut entry = Text::new(text).set("x", px(x + 28.0)).set("y", px(y + 4.0));
        if run.selected {
            entry = entry.set("font-weight", "bold");
        }
        g = g.add(sample).add(entry);
        y += 16.0;
    }
    if runs.iter().any(|r| !r.converged) {
        let note = "dashed: not converged";
        g = g.add(label(x, y + 8.0, note, 10.0, "start").set("fill", MUTED.hex()));
    }
    g
}

/// A plot's frame, `(x, y)` its top left corner, px.
pub(super) fn plot_frame(x: f64, y: f64, width: f64, height: f64) -> Rectangle {
    Rectangle::new()
        .set("class", "plot")
        .set("x", px(x))
        .set("y", px(y))
        .set("width", px(width))
        .set("height", px(height))
        .set("fill", "none")
        .set("stroke", FRAME.hex())
}

pub(super) fn hline(x1: f64, x2: f64, y: f64) -> Line {
    Line::new()
        .set("x1", px(x1))
        .set("y1", px(y))
        .set("x2", px(x2))
        .set("y2", px(y))
}

pub(super) fn vline(x: f64, y1: f64, y2: f64) -> Line {
    Line::new()
        .set("x1", px(x))
        .set("y1", px(y1))
        .set("x2", px(x))
        .set("y2", px(y2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raw_trace_becomes_its_running_minimum() {
        let inf = f64::INFINITY;
        assert_eq!(
            best_so_far(&[inf, 5.0, 7.0, f64::NAN, 2.0, 3.0]),
            vec![inf, 5.0, 5.0, 5.0, 2.0, 2.0]
        );
    }
}
