//! `best.svg` and `report.html` of `timplan optimize`: the selected path and
//! every run's best path are evaluated once more, so that their pictures
//! show the model's own grids (deposit, squeezed checkpoints, voids).

use super::Optimized;
use super::machine::MachineOutcome;
use super::outputs::{RunInfo, best_scored_path, restarts_name};
use crate::cli::picture::{metrics, region_cover};
use anyhow::Result;
use timplan::model::{Evaluation, Model, ModelOptions, Workspace};
use timplan::optimize::groups::travel_mm;
use timplan::optimize::runs::{RunResult, Runs};
use timplan::optimize::split::Joined;
use timplan::path::Path;
use timplan::product::{Product, RegionCoverage, RegionMasks};
use timplan::report::{
    self, MachineCost, MachineSection, ReportPage, RunEntry, Scene, SpeedChart, SpeedPiece,
};

/// A path evaluated on a product, with the grids kept for its picture.
struct Picture<'a> {
    product: &'a Product,
    model: Model,
    ws: Workspace,
    path: &'a Path,
    evaluation: Evaluation,
}

impl<'a> Picture<'a> {
    fn new(product: &'a Product, path: &'a Path) -> Result<Picture<'a>> {
        let model = Model::new(product, ModelOptions::default());
        let mut ws = model.workspace();
        let evaluation = model.evaluate(path, &mut ws)?;
        Ok(Picture {
            product,
            model,
            ws,
            path,
            evaluation,
        })
    }

    fn scene(&self, title: &'a str) -> Scene<'_> {
        let evaluated = Some((self.path, &self.ws, &self.evaluation));
        let mut scene = crate::cli::picture::scene(self.product, &self.model, evaluated);
        scene.title = title;
        scene
    }
}

/// The runs of one area with the product they ran on; `first_label` numbers
/// the runs of a split product one after another over the areas.
struct AreaRuns<'a> {
    product: &'a Product,
    runs: &'a Runs,
    first_label: usize,
}

fn areas<'a>(run: &RunInfo<'a>, optimized: &'a Optimized) -> Vec<AreaRuns<'a>> {
    match optimized {
        Optimized::Whole(runs) => vec![AreaRuns {
            product: run.product,
            runs,
            first_label: 0,
        }],
        Optimized::Split(split) => split
            .areas
            .iter()
            .map(|a| AreaRuns {
                product: &a.product,
                runs: &a.runs,
                first_label: a.index * a.runs.runs.len(),
            })
            .collect(),
    }
}

/// What the report shows, as text, and the selected path's coverage per
/// cooling region (for `best.json`).
pub struct Rendered {
    pub svg: String,
    pub html: String,
    pub regions: Vec<RegionCoverage>,
}

/// `best.svg` and `report.html`: the selected path's picture, with its
/// cooling cells left dry per region (`docs/cad.md`, "Reporting").
pub fn render(run: &RunInfo, optimized: &Optimized) -> Result<Rendered> {
    // With a machine, the pictures show the as-run path: what it lays.
    let best = Picture::new(run.product, best_scored_path(optimized))?;
    let title = run.product.name.as_str();
    let regions = region_cover(&RegionMasks::new(run.product), &best.ws);
    let best_scene = || {
        let mut scene = best.scene(title);
        scene.regions = regions.clone();
        scene.as_run = run.machine.is_some();
        scene
    };
    let svg = report::render_svg(&best_scene())?;

    let speed: Vec<SpeedPiece> = run.machine.map_or_else(Vec::new, |m| {
        m.speed
            .iter()
            .map(|p| SpeedPiece {
                start_mm: p.start_mm,
                length_mm: p.length_mm,
                speed_mm_per_s: p.speed_mm_per_s,
                lambda_mm3_per_mm: p.lambda_mm3_per_mm,
                stroke: p.stroke,
            })
            .collect()
    });
    let areas = areas(run, optimized);
    // Every run's best path, evaluated again for its thumbnail.
    let mut pictures: Vec<(usize, &RunResult, bool, Picture)> = Vec::new();
    for area in &areas {
        for r in &area.runs.runs {
            if let Some(b) = &r.best {
                let selected = r.run == area.runs.best_run;
                pictures.push((
                    area.first_label + r.run,
                    r,
                    selected,
                    Picture::new(
                        area.product,
                        b.machine.as_ref().map_or(&b.path, |m| &m.as_run),
                    )?,
                ));
            }
        }
    }
    // Ranked: converged first, then by objective, within each area.
    pictures.sort_by(|a, b| {
        let area = |label: usize| areas.iter().rposition(|x| x.first_label <= label);
        area(a.0)
            .cmp(&area(b.0))
            .then(b.1.converged().cmp(&a.1.converged()))
            .then(a.1.best_objective().total_cmp(&b.1.best_objective()))
            .then(a.0.cmp(&b.0))
    });
    let titles: Vec<String> = pictures
        .iter()
        .map(|(label, ..)| format!("run {label}"))
        .collect();
    let entries: Vec<RunEntry> = pictures
        .iter()
        .zip(&titles)
        .map(|((label, r, selected, picture), title)| RunEntry {
            run: *label,
            segments: r.segments,
            seed: r.seed,
            evaluations: r.evaluations,
            metrics: metrics(&picture.evaluation),
            scene: picture.scene(title),
            history: &r.history,
            selected: *selected,
        })
        .collect();
    let page = ReportPage {
        product: title,
        model_version: timplan::model::MODEL_VERSION,
        summary: summary(run, optimized),
        best: best_scene(),
        best_metrics: metrics(&best.evaluation),
        runs: entries,
        machine: run.machine.and_then(|m| machine_section(run, m, &speed)),
    };
    let html = report::report_html(&page)?;
    Ok(Rendered { svg, html, regions })
}

/// The report's machine section: the speed and `λ` chart of the selected
/// path, and the baseline (or how to give one).
fn machine_section<'a>(
    run: &RunInfo,
    machine: &MachineOutcome,
    speed: &'a [SpeedPiece],
) -> Option<MachineSection<'a>> {
    let feed = machine.score.as_ref()?.feed;
    let cost = match &machine.baseline {
        Some(b) => MachineCost::Baseline(b.report(run.config)),
        None => MachineCost::NotCompared(super::baseline::how_to_compare(
            run.product_file,
            run.config,
        )),
    };
    Some(MachineSection {
        speed: SpeedChart {
            pieces: speed,
            feed_mm_per_s: feed.speed_mm_per_s,
            planned_lambda_mm3_per_mm: feed.lambda_mm3_per_mm,
        },
        cost,
    })
}

fn summary(run: &RunInfo, optimized: &Optimized) -> Vec<(String, String)> {
    let c = run.config;
    let mut lines = vec![
        (
            "product file".to_string(),
            run.product_file.display().to_string(),
        ),
        (
            "runs × evaluations".to_string(),
            format!("{} × {}", c.runs, c.evaluations),
        ),
        (
            "segments K".to_string(),
            format!(
                "{} (run i: K = {} + i mod {})",
                c.segments,
                c.segments.min,
                c.segments.max - c.segments.min + 1
            ),
        ),
        ("seed".to_string(), c.seed.to_string()),
        (
            "model".to_string(),
            format!(
                "docs/model.md version {} (paste that leaves the grid counts as overflow)",
                timplan::model::MODEL_VERSION
            ),
        ),
        (
            "CMA-ES".to_string(),
            format!("{}; restarts {}", run.strategy(), restarts_name(c.restarts)),
        ),
        (
            "time".to_string(),
            format!(
                "{:.2} s, {} evaluations ({:.0} per second)",
                run.seconds,
                run.evaluations,
                run.evaluations as f64 / run.seconds.max(1e-9)
            ),
        ),
    ];
    if let Some(line) = &run.crosscheck {
        lines.push(("cross-check (Hele-Shaw model)".into(), line.clone()));
    }
    if let Some(d) = run.delivery {
        lines.push(("delivered path, both models".into(), d.report_line()));
    }
    if let Some(machine) = run.machine {
        lines.extend(machine.report_lines());
    }
    match optimized {
        Optimized::Whole(runs) => {
            let converged = runs.runs.iter().filter(|r| r.converged()).count();
            lines.push((
                "converged runs".into(),
                format!("{converged} of {}", runs.runs.len()),
            ));
            lines.push((
                "median of the runs' best objectives".into(),
                format!("{:.6}", runs.median_best_objective()),
            ));
        }
        Optimized::Split(split) => {
            for area in &split.areas {
                let e = &area.runs.best_path().evaluation;
                let first = area.index * area.runs.runs.len();
                lines.push((
                    format!("{} {:?}", split.label(area.index), area.window),
                    format!(
                        "runs {}–{}; best run {}: objective {:.6}, coverage {:.2} %, converged {}",
                        first,
                        first + area.runs.runs.len() - 1,
                        first + area.runs.best_run,
                        e.objective,
                        100.0 * e.metrics.coverage,
                        if e.metrics.converged { "yes" } else { "no" }
                    ),
                ));
            }
            let joined = match split.joined {
                Joined::Stitched => "the joined path".to_string(),
                Joined::Travel => format!(
                    "{} strokes, one per group, joined by {:.1} mm of travel with the nozzle off \
                     (dashed)",
                    split.path.strokes.len(),
                    travel_mm(&split.path.strokes)
                ),
            };
            lines.push((
                "whole product".into(),
                format!("{joined}, evaluated with the whole product's amount (shown above)"),
            ));
        }
    }
    lines
}
