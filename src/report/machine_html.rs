//! The machine's part of the report page (issue 14, Report): the planned
//! speed and `λ` along the as-run path, and what the machine cost, the
//! best path's metrics against a machine-free optimization of the same
//! product (`optimize --baseline`).

use super::html::{Metrics, overflow};
use super::speed_chart::{SpeedChart, speed_chart_svg};
use super::style::{html_escape, num, percent, sig};
use super::table::Table;

/// What the page adds for a machine-aware optimization (issue 14, Report).
#[derive(Debug, Clone)]
pub struct MachineSection<'a> {
    pub speed: SpeedChart<'a>,
    pub cost: MachineCost,
}

/// What the machine cost: the best path's metrics beside those of the
/// same product optimized without the machine, or how to get those.
#[derive(Debug, Clone, PartialEq)]
pub enum MachineCost {
    Baseline(Baseline),
    /// No baseline was given: one sentence on how to give one.
    NotCompared(String),
}

/// The best path of an optimization without the machine (its best.json).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    pub file: String,
    /// Its configuration, in words (seed, runs × evaluations).
    pub about: String,
    pub objective: f64,
    pub coverage: f64,
    pub overflow_ratio: Option<f64>,
}

/// The heading of the machine's cost, which the page shows it by.
pub const MACHINE_COST_TITLE: &str = "What the machine cost";

/// The speed and `λ` chart, and the machine's cost against the baseline.
pub(super) fn machine_html(machine: &MachineSection, best: &Metrics) -> String {
    let mut out = String::from("<h2>Speed and bead as the machine runs it</h2>\n");
    out.push_str(
        "<p>The planned speed of each piece of the as-run path (junction speeds, \
         acceleration ramps) and the bead it lays; the picture's panel \u{201c}As the \
         machine runs it\u{201d} colours the path by the same λ.</p>\n<div class=\"figure\">\n",
    );
    out.push_str(&speed_chart_svg(&machine.speed));
    out.push_str(&format!("\n</div>\n<h2>{MACHINE_COST_TITLE}</h2>\n"));
    match &machine.cost {
        MachineCost::NotCompared(hint) => {
            out.push_str(&format!("<p>{}</p>\n", html_escape(hint)));
        }
        MachineCost::Baseline(b) => {
            out.push_str(&format!(
                "<p>The best path as the machine lays it, beside the best path of {} ({}), \
                 optimized without the machine.</p>\n",
                html_escape(&b.file),
                html_escape(&b.about)
            ));
            out.push_str(&cost_table(best, b).to_html());
        }
    }
    out
}

/// Objective, coverage and overflow ratio with the machine and without.
fn cost_table(best: &Metrics, b: &Baseline) -> Table {
    let mut t = Table::new(&["", "with the machine", "without", "difference"]).numbers_from(1);
    t.push([
        "objective".to_string(),
        sig(best.objective),
        sig(b.objective),
        signed(best.objective - b.objective, sig),
    ]);
    t.push([
        "coverage".to_string(),
        percent(best.coverage),
        percent(b.coverage),
        format!(
            "{} points",
            signed(100.0 * (best.coverage - b.coverage), |x| num(x, 1))
        ),
    ]);
    let difference = match (best.overflow_ratio, b.overflow_ratio) {
        (Some(x), Some(y)) => signed(x - y, sig),
        _ => String::new(),
    };
    t.push([
        "overflow ratio".to_string(),
        overflow(best.overflow_ratio),
        overflow(b.overflow_ratio),
        difference,
    ]);
    t
}

/// A difference as `format` writes it, with a `+` when it is above 0.
fn signed(x: f64, format: impl Fn(f64) -> String) -> String {
    let text = format(x);
    if x > 0.0 && text != "0" {
        format!("+{text}")
    } else {
        text
    }
}
