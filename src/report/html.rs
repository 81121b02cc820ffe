//! The report page after an optimization: one self-contained HTML file
//! (inline CSS and SVG, no scripts, nothing fetched) that an engineer opens
//! to see what was chosen and why: the best path's picture, its metrics
//! against the convergence criteria (`docs/model.md §5`), the convergence
//! chart and every run, ranked, with a thumbnail (`docs/optimizer.md`).

use super::chart::{RunHistory, convergence_chart_svg};
use super::machine_html::{MachineSection, machine_html};
use super::render::{render_svg, thumbnail_svg};
use super::scene::{Scene, SceneError};
use super::style::{html_escape, num, percent, sig};
use super::table::Table;
use crate::product::RegionCoverage;

/// Criteria of a usable path (`docs/model.md §5`), shown beside the
/// metrics. The model decides `converged`; these only label the table.
pub const COVERAGE_MIN: f64 = 0.80;
pub const TABOO_MAX: f64 = 0.01;
pub const VOID_MAX: f64 = 0.05;

/// The metrics of one evaluated path (`docs/model.md §4–§5`).
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    pub coverage: f64,
    /// `None` when nothing lies inside the cooling surface.
    pub overflow_ratio: Option<f64>,
    pub void: f64,
    pub taboo: f64,
    pub converged: bool,
    pub amount_mm3: f64,
    /// Material that left the grid (overflow since model version 2).
    pub lost_mm3: f64,
    pub objective: f64,
    /// The objective's unweighted terms, `(name, value)`, e.g. `comp_over`.
    pub terms: Vec<(String, f64)>,
    /// The cooling regions below their floor (`docs/model.md §4.5`);
    /// `None` for a product without floors.
    pub floors_missed: Option<usize>,
}

impl Metrics {
    /// The key metrics for a picture's legend (`Scene::legend`).
    pub fn legend(&self) -> Vec<(String, String)> {
        vec![
            ("coverage".into(), percent(self.coverage)),
            ("overflow ratio".into(), overflow(self.overflow_ratio)),
            ("lost off the grid".into(), mm3(self.lost_mm3)),
            ("void".into(), percent(self.void)),
            ("taboo".into(), percent(self.taboo)),
            ("converged".into(), yes_no(self.converged).into()),
            ("amount".into(), mm3(self.amount_mm3)),
            ("objective".into(), sig(self.objective)),
        ]
    }

    /// Metric, value, criterion, and whether it is met.
    pub fn table(&self) -> Table {
        let mut t = Table::new(&["metric", "value", "criterion", "met"]).numbers_from(1);
        let met = |ok: bool| if ok { "yes" } else { "no" };
        t.push([
            "coverage".to_string(),
            percent(self.coverage),
            format!("≥ {}", percent(COVERAGE_MIN)),
            met(self.coverage >= COVERAGE_MIN).into(),
        ]);
        t.push([
            "taboo".to_string(),
            percent(self.taboo),
            format!("≤ {}", percent(TABOO_MAX)),
            met(self.taboo <= TABOO_MAX).into(),
        ]);
        t.push([
            "void".to_string(),
            percent(self.void),
            format!("≤ {}", percent(VOID_MAX)),
            met(self.void <= VOID_MAX).into(),
        ]);
        if let Some(missed) = self.floors_missed {
            t.push([
                "region floors".to_string(),
                match missed {
                    0 => "all met".to_string(),
                    n => format!("{n} missed"),
                },
                "every region at its floor".to_string(),
                met(missed == 0).into(),
            ]);
        }
        t.push([
            "overflow ratio".to_string(),
            overflow(self.overflow_ratio),
            String::new(),
            String::new(),
        ]);
        t.push([
            "lost off the grid".to_string(),
            mm3(self.lost_mm3),
            "counted as overflow".to_string(),
            String::new(),
        ]);
        t.push([
            "converged".to_string(),
            yes_no(self.converged).into(),
            String::new(),
            String::new(),
        ]);
        t.push([
            "amount".to_string(),
            mm3(self.amount_mm3),
            String::new(),
            String::new(),
        ]);
        t.push([
            "objective".to_string(),
            sig(self.objective),
            String::new(),
            String::new(),
        ]);
        for (name, value) in &self.terms {
            t.push([
                format!("term {name}"),
                sig(*value),
                String::new(),
                String::new(),
            ]);
        }
        t
    }
}

pub(super) fn overflow(ratio: Option<f64>) -> String {
    ratio.map_or_else(|| "none inside".into(), |r| format!("{r:.3}"))
}

fn mm3(x: f64) -> String {
    format!("{} mm³", num(x, 2))
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// One run of an optimization, as the report lists it.
#[derive(Debug, Clone)]
pub struct RunEntry<'a> {
    pub run: usize,
    /// Its number of segments `K`.
    pub segments: usize,
    pub seed: u64,
    pub evaluations: usize,
    pub metrics: Metrics,
    /// Its best path on the product (for the thumbnail; the first
    /// checkpoint, if any, is drawn beside the path).
    pub scene: Scene<'a>,
    /// Objective after each evaluation (best-so-far or raw).
    pub history: &'a [f64],
    /// The run whose path was selected.
    pub selected: bool,
}

/// Everything the report page shows.
#[derive(Debug, Clone)]
pub struct ReportPage<'a> {
    pub product: &'a str,
    /// The `docs/model.md` version the numbers were computed with.
    pub model_version: u32,
    /// `(name, value)` lines: machine, runs, evaluations, seed, K range,
    /// model and program version, …
    pub summary: Vec<(String, String)>,
    pub best: Scene<'a>,
    pub best_metrics: Metrics,
    /// Ranked, best first.
    pub runs: Vec<RunEntry<'a>>,
    /// With a machine: the speed and `λ` chart and what the machine cost.
    pub machine: Option<MachineSection<'a>>,
}

const CSS: &str = "\
body{font-family:\"DejaVu Sans\",Helvetica,Arial,sans-serif;color:#212121;margin:24px auto;max-width:1680px;padding:0 16px;line-height:1.4}\
h1{font-size:24px;margin:0 0 4px}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #e0e0e0;padding-bottom:4px}\
.sub{color:#616161;margin:0}\
.banner{background:#fdecea;border:1px solid #d32f2f;color:#7f0000;padding:10px 14px;border-radius:4px;margin:16px 0;font-weight:bold}\
.ok{color:#1b5e20}.bad{color:#b71c1c;font-weight:bold}\
.figure{overflow-x:auto}.row{display:flex;flex-wrap:wrap;gap:0 48px;align-items:flex-start}.row section{min-width:0}svg{max-width:100%;height:auto}\
table{border-collapse:collapse;font-size:14px}th,td{padding:4px 10px;border-bottom:1px solid #eeeeee;text-align:left;vertical-align:middle}\
th{background:#f5f5f5}td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}\
tr.selected td{background:#fffde7;font-weight:bold}\
.runs td.pic{padding:2px 6px;font-weight:normal}.runs td.pic svg{max-width:none}\
footer{color:#9e9e9e;font-size:12px;margin-top:32px}\
";

/// The report page as one self-contained HTML document. All text given is
/// escaped. Fails only when a scene does not fit its grid.
pub fn report_html(page: &ReportPage) -> Result<String, SceneError> {
    let title = html_escape(page.product);
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n");
    out.push_str(&format!(
        "<title>timplan report: {title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
    ));
    out.push_str(&format!("<header>\n<h1>{title}</h1>\n"));
    let selected = page.runs.iter().find(|r| r.selected);
    let headline = match selected {
        Some(r) => format!(
            "Selected run {} (K = {}) of {}: coverage {}, overflow ratio {}, objective {}.",
            r.run,
            r.segments,
            page.runs.len(),
            percent(page.best_metrics.coverage),
            overflow(page.best_metrics.overflow_ratio),
            sig(page.best_metrics.objective)
        ),
        None => format!(
            "Coverage {}, overflow ratio {}, objective {}.",
            percent(page.best_metrics.coverage),
            overflow(page.best_metrics.overflow_ratio),
            sig(page.best_metrics.objective)
        ),
    };
    out.push_str(&format!(
        "<p class=\"sub\">{}</p>\n</header>\n",
        html_escape(&headline)
    ));
    if !page.best_metrics.converged {
        out.push_str(&format!(
            "<div class=\"banner\">Not converged: no run met all criteria (coverage ≥ {}, taboo ≤ {}, void ≤ {}{}). \
             The path shown has the best objective overall and is not a usable result as it is.</div>\n",
            percent(COVERAGE_MIN),
            percent(TABOO_MAX),
            percent(VOID_MAX),
            if page.best_metrics.floors_missed.is_some() {
                ", every region at its floor"
            } else {
                ""
            }
        ));
    }
    if !page.summary.is_empty() {
        out.push_str("<h2>Summary</h2>\n");
        out.push_str("<table class=\"summary\">\n");
        for (k, v) in &page.summary {
            out.push_str(&format!(
                "<tr><th>{}</th><td>{}</td></tr>\n",
                html_escape(k),
                html_escape(v)
            ));
        }
        out.push_str("</table>\n");
    }
    out.push_str("<h2>Best path</h2>\n<div class=\"figure\">\n");
    out.push_str(&render_svg(&page.best)?);
    out.push_str("\n</div>\n<div class=\"row\">\n<section>\n<h2>Metrics</h2>\n");
    out.push_str(&metrics_html(&page.best_metrics));
    out.push_str("</section>\n");
    if let (false, Some(widest)) = (page.best.regions.is_empty(), page.best.checkpoints.first()) {
        out.push_str("<section>\n<h2>Coverage per cooling region</h2>\n");
        out.push_str(&format!(
            "<p>At gap {} mm, where coverage is read; the picture's last panel marks the cells left dry.</p>\n",
            num(widest.gap_mm, 3)
        ));
        out.push_str(&regions_table(&page.best.regions).to_html());
        out.push_str("</section>\n");
    }
    if !page.runs.is_empty() {
        let histories: Vec<RunHistory> = page
            .runs
            .iter()
            .map(|r| RunHistory {
                run: r.run,
                segments: r.segments,
                best_so_far: r.history,
                converged: r.metrics.converged,
                selected: r.selected,
            })
            .collect();
        out.push_str("<section>\n<h2>Convergence</h2>\n<div class=\"figure\">\n");
        out.push_str(&convergence_chart_svg(&histories));
        out.push_str("\n</div>\n</section>\n</div>\n");
    } else {
        out.push_str("</div>\n");
    }
    if let Some(machine) = &page.machine {
        out.push_str(&machine_html(machine, &page.best_metrics));
    }
    if !page.runs.is_empty() {
        out.push_str(&format!(
            "<h2>Runs, best first: converged runs first</h2>\n<p>Converged \
             runs come first, each group by objective: a path that is not converged \
             (coverage &lt; 80 %, taboo &gt; 1 %{} voids &gt; 5 %{}) is not usable, whatever \
             its objective.</p>\n",
            if page.best_metrics.floors_missed.is_some() {
                ","
            } else {
                " or"
            },
            if page.best_metrics.floors_missed.is_some() {
                " or a region below its floor"
            } else {
                ""
            }
        ));
        out.push_str(&runs_html(&page.runs)?);
    }
    out.push_str(&format!(
        "<footer>Written by timplan {}. Model: docs/model.md, version {}.</footer>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION"),
        page.model_version
    ));
    Ok(out)
}

/// One row per cooling region: its area, coverage, and the cells (and the
/// region's area in them) that no material reached (`docs/cad.md`); when
/// any region has a floor (`docs/model.md §4.5`), a column of floors.
pub fn regions_table(regions: &[RegionCoverage]) -> Table {
    let floors = regions.iter().any(|r| r.min_coverage.is_some());
    let mut headers = vec![
        "cooling region",
        "area",
        "coverage",
        "cells dry",
        "area dry",
    ];
    if floors {
        headers.push("floor");
    }
    let mut t = Table::new(&headers).numbers_from(1);
    for r in regions {
        let mut row = vec![
            r.name.clone(),
            format!("{} mm²", num(r.area_mm2, 2)),
            percent(r.coverage),
            r.uncovered_cells.len().to_string(),
            format!("{} mm²", num(r.uncovered_mm2, 2)),
        ];
        if floors {
            row.push(floor_cell(r));
        }
        t.push(row);
    }
    t
}

/// `90.0 %, met`, `90.0 %, MISSED`, or `none`.
pub fn floor_cell(r: &RegionCoverage) -> String {
    match r.min_coverage {
        None => "none".into(),
        Some(m) => format!(
            "{}, {}",
            percent(m),
            if r.below_floor() { "MISSED" } else { "met" }
        ),
    }
}

/// The metrics table with met and unmet criteria coloured.
fn metrics_html(m: &Metrics) -> String {
    m.table()
        .to_html_with(|_, column, text| match (column, text) {
            (3, "yes") => Some("ok"),
            (3, "no") => Some("bad"),
            _ => None,
        })
}

fn runs_html(runs: &[RunEntry]) -> Result<String, SceneError> {
    let headers = [
        "rank",
        "run",
        "K",
        "seed",
        "evaluations",
        "objective",
        "coverage",
        "overflow ratio",
        "void",
        "taboo",
        "converged",
    ];
    let mut out = String::from("<table class=\"runs\">\n<thead><tr>");
    for h in headers {
        out.push_str(&format!("<th class=\"num\">{h}</th>"));
    }
    out.push_str("<th>path and squeeze</th></tr></thead>\n<tbody>\n");
    for (rank, r) in runs.iter().enumerate() {
        let m = &r.metrics;
        let cells = [
            (rank + 1).to_string(),
            r.run.to_string(),
            r.segments.to_string(),
            r.seed.to_string(),
            r.evaluations.to_string(),
            sig(m.objective),
            percent(m.coverage),
            overflow(m.overflow_ratio),
            percent(m.void),
            percent(m.taboo),
        ];
        out.push_str(if r.selected {
            "<tr class=\"selected\">"
        } else {
            "<tr>"
        });
        for c in cells {
            out.push_str(&format!("<td class=\"num\">{}</td>", html_escape(&c)));
        }
        let converged = if m.converged {
            "<td class=\"num ok\">yes</td>"
        } else {
            "<td class=\"num bad\">no</td>"
        };
        out.push_str(converged);
        out.push_str("<td class=\"pic\">");
        out.push_str(&thumbnail_svg(&r.scene)?);
        out.push_str("</td></tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    Ok(out)
}
