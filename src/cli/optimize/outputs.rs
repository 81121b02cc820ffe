//! What `timplan optimize` writes and prints: `best.json`, `runs.csv`, the
//! pictures and report (`report`), the `--json` summary and the text one.

use super::machine::MachineOutcome;
use super::{OUTPUT_FILES, Optimized};
use crate::cli::evaluate::{evaluation_json, fixed, regions_json};
use anyhow::Result;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path as FsPath;
use timplan::fsio::write_atomic;
use timplan::model::{Evaluation, MODEL_VERSION};
use timplan::optimize::cmaes::Restarts;
use timplan::optimize::groups::{Strokes, travel_mm};
use timplan::optimize::machine::MachineScore;
use timplan::optimize::runs::{RunResult, Runs, RunsConfig, Start, Strategy};
use timplan::optimize::split::Joined;
use timplan::path::Path;
use timplan::product::{Product, RegionCoverage};

/// The facts of one `optimize` call that every output repeats.
pub struct RunInfo<'a> {
    pub product_file: &'a FsPath,
    pub product: &'a Product,
    pub config: &'a RunsConfig,
    pub seconds: f64,
    /// All evaluations, over all runs (and sub-areas).
    pub evaluations: usize,
    /// The best path's cross-check against the Hele-Shaw model, in words
    /// (`docs/hele-shaw.md`), for the report.
    pub crosscheck: Option<String>,
    /// `--machine`: what the machine made of the result.
    pub machine: Option<&'a MachineOutcome>,
    /// `--strokes`, when the product has separate groups of cooling regions
    /// (else it chose nothing, and the outputs do not name it).
    pub strokes: Option<Strokes>,
    /// `--from`: the path every run started from, as given.
    pub from: Option<&'a FsPath>,
    /// The delivered path under both models (docs/optimizer.md, "Paths
    /// that hold under physics").
    pub delivery: Option<&'a super::delivered::Delivery>,
}

impl RunInfo<'_> {
    /// Whether the result is usable: converged under both models with the
    /// robust selection, under the heuristic with the others.
    fn converged(&self, evaluation: &Evaluation) -> bool {
        match self.delivery {
            Some(d) if d.selection == "robust" => d.usable(),
            _ => evaluation.metrics.converged,
        }
    }
}

impl RunInfo<'_> {
    /// [`strategy_text`] of the runs, naming the `--from` file.
    pub fn strategy(&self) -> String {
        match self.from {
            Some(file) => format!(
                "{} {}",
                strategy_text(self.config.strategy, self.config.sigma0),
                file.display()
            ),
            None => strategy_text(self.config.strategy, self.config.sigma0),
        }
    }
}

/// Writes every file of [`OUTPUT_FILES`] into `dir`, each atomically.
pub fn write_all(dir: &FsPath, run: &RunInfo, optimized: &Optimized, force: bool) -> Result<()> {
    let report = super::report::render(run, optimized)?;
    let best = serde_json::to_string_pretty(&best_json(run, optimized, &report.regions))? + "\n";
    write_atomic(&dir.join(OUTPUT_FILES[0]), best.as_bytes(), force)?;
    write_atomic(
        &dir.join(OUTPUT_FILES[1]),
        runs_csv(optimized).as_bytes(),
        force,
    )?;
    write_atomic(&dir.join(OUTPUT_FILES[2]), report.svg.as_bytes(), force)?;
    write_atomic(&dir.join(OUTPUT_FILES[3]), report.html.as_bytes(), force)?;
    Ok(())
}

/// What the machine made of the selected path, with `--machine`.
pub fn best_machine(optimized: &Optimized) -> Option<&MachineScore> {
    match optimized {
        Optimized::Whole(runs) => runs.best_path().machine.as_ref(),
        Optimized::Split(split) => split.machine.as_ref(),
    }
}

/// The path the model scored for the selected result: the as-run path with
/// a machine, else the path itself.
pub fn best_scored_path(optimized: &Optimized) -> &Path {
    best_machine(optimized).map_or_else(|| best_path(optimized).0, |m| &m.as_run)
}

/// The selected path, its metrics, and where it came from.
pub fn best_path(optimized: &Optimized) -> (&Path, &Evaluation) {
    match optimized {
        Optimized::Whole(runs) => {
            let best = runs.best_path();
            (&best.path, &best.evaluation)
        }
        Optimized::Split(split) => (&split.path, &split.evaluation),
    }
}

pub fn restarts_name(r: Restarts) -> &'static str {
    match r {
        Restarts::None => "none",
        Restarts::Ipop => "ipop",
    }
}

/// The strategy as `--strategy` names it, with its parameters (issue 28:
/// the default printed as "coarse-to-fine"). `sigma0` is the
/// configuration's, which only a start from the window centre uses.
pub fn strategy_text(s: Strategy, sigma0: f64) -> String {
    match s {
        Strategy::Direct => format!("direct (one CMA-ES from the window centre, σ0 = {sigma0:.4})"),
        Strategy::FromPath { sigma0 } => {
            format!("from a given path's strokes with σ0 = {sigma0}:")
        }
        Strategy::CoarseToFine {
            coarse_share,
            refine_sigma,
            start,
            coarse_cells,
        } => {
            let (name, from) = match start {
                Start::Centre => (
                    "coarse-to-fine",
                    format!("from the window centre with σ0 = {sigma0:.4}"),
                ),
                Start::Tour { sigma0 } => (
                    "tour",
                    format!("from a tour of the cooling surface with σ0 = {sigma0}"),
                ),
            };
            let on = if coarse_cells > 1 {
                format!(", scored on cells {coarse_cells}× as wide")
            } else {
                String::new()
            };
            format!(
                "{name} (the first {:.0} % of the budget on strokes of ⌈K/2⌉ segments{on}, {from}; then all K + 1 points with σ = {refine_sigma})",
                100.0 * coarse_share
            )
        }
    }
}

/// The σ0 the runs start with: the tour's or the given path's, else the
/// configuration's (from the window centre).
pub fn start_sigma0(s: Strategy, centre_sigma0: f64) -> f64 {
    match s {
        Strategy::FromPath { sigma0 }
        | Strategy::CoarseToFine {
            start: Start::Tour { sigma0 },
            ..
        } => sigma0,
        _ => centre_sigma0,
    }
}

fn config_json(run: &RunInfo) -> Value {
    let c = run.config;
    let mut config = json!({
        "runs": c.runs,
        "evals": c.evaluations,
        "segments": c.segments.to_string(),
        "seed": c.seed,
        "restarts": restarts_name(c.restarts),
        "strategy": run.strategy(),
        "population": c.population,
        "sigma0": start_sigma0(c.strategy, c.sigma0),
    });
    if let (Some(strokes), Some(map)) = (run.strokes, config.as_object_mut()) {
        map.insert("strokes".into(), json!(strokes.name()));
    }
    config
}

/// A run without its path and history.
fn run_json(r: &RunResult) -> Value {
    json!({
        "run": r.run,
        "seed": r.seed,
        "segments": r.segments,
        "evaluations": r.evaluations,
        "not_settled": r.not_settled,
        "restarts": r.restarts,
        "best_objective": finite_or_null(r.best_objective()),
        "converged": r.converged(),
    })
}

/// A run with its best path's metrics and the path.
fn run_entry_json(r: &RunResult) -> Value {
    let mut entry = run_json(r);
    if let Some(map) = entry.as_object_mut() {
        map.insert(
            "metrics".into(),
            r.best
                .as_ref()
                .map_or(Value::Null, |b| evaluation_json(&b.evaluation)),
        );
        map.insert(
            "path".into(),
            r.best
                .as_ref()
                .map_or(Value::Null, |b| strokes_json(&b.path)),
        );
    }
    entry
}

/// The strokes, and their amounts when the path carries its own (one λ
/// per group's stroke), so that `evaluate` of best.json scores what
/// optimize did.
fn strokes_json(path: &Path) -> Value {
    Path {
        lambda_mm3_per_mm: path.lambda_mm3_per_mm.clone(),
        ..Path::from_strokes(path.strokes.clone())
    }
    .to_json_value()
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// Per sub-area (or group): its window (a sub-area's fixed points, a
/// group's cooling regions), the selected run and its metrics on the part.
fn areas_json(optimized: &Optimized, product: &Product) -> Option<Value> {
    let Optimized::Split(split) = optimized else {
        return None;
    };
    let areas = split
        .areas
        .iter()
        .map(|area| {
            let best = area.runs.best();
            let mut entry = json!({
                "window": area.window,
                "converged": area.runs.converged,
                "run": run_json(best),
                "metrics": evaluation_json(&area.runs.best_path().evaluation),
                "median_best_objective": area.runs.median_best_objective(),
            });
            if let Some(map) = entry.as_object_mut() {
                match split.joined {
                    Joined::Stitched => {
                        let s = &product.splits[area.index];
                        map.insert("area".into(), json!(area.index));
                        map.insert("start".into(), json!(s.start));
                        map.insert("end".into(), json!(s.end));
                    }
                    Joined::Travel => {
                        let names: Vec<String> = split.groups[area.index]
                            .regions
                            .iter()
                            .map(|&i| product.cooling[i].display_name())
                            .collect();
                        map.insert("group".into(), json!(area.index));
                        map.insert("cooling".into(), json!(names));
                    }
                }
            }
            entry
        })
        .collect();
    Some(Value::Array(areas))
}

/// `best.json`: a `path.json` (readable by `timplan evaluate`) with the
/// metrics, the coverage per cooling region (as `evaluate --json` gives
/// it), the run that produced it and the configuration as extra keys.
pub fn best_json(run: &RunInfo, optimized: &Optimized, regions: &[RegionCoverage]) -> Value {
    let (path, evaluation) = best_path(optimized);
    let mut value = strokes_json(path);
    let Some(map) = value.as_object_mut() else {
        return value;
    };
    map.insert("product".into(), json!(run.product.name));
    map.insert("model_version".into(), json!(MODEL_VERSION));
    map.insert("converged".into(), json!(run.converged(evaluation)));
    map.insert("metrics".into(), evaluation_json(evaluation));
    if let Some(d) = run.delivery {
        map.insert("delivered".into(), d.json());
    }
    map.insert("regions".into(), regions_json(regions));
    match optimized {
        Optimized::Whole(runs) => {
            map.insert("run".into(), run_json(runs.best()));
        }
        Optimized::Split(split) => {
            map.insert(
                "areas".into(),
                areas_json(optimized, run.product).unwrap_or(Value::Null),
            );
            if split.joined == Joined::Travel {
                map.insert("travel_mm".into(), json!(travel_mm(&path.strokes)));
            }
        }
    }
    map.insert("config".into(), config_json(run));
    if let Some(machine) = run.machine {
        map.insert("machine".into(), machine.json());
    }
    value
}

fn each_area(optimized: &Optimized) -> Vec<(Option<usize>, &Runs)> {
    match optimized {
        Optimized::Whole(runs) => vec![(None, runs)],
        Optimized::Split(split) => split
            .areas
            .iter()
            .map(|a| (Some(a.index), &a.runs))
            .collect(),
    }
}

/// `runs.csv`: one row per run (per sub-area and run for a split product).
pub fn runs_csv(optimized: &Optimized) -> String {
    let mut out = String::new();
    match optimized {
        Optimized::Split(split) if split.joined == Joined::Travel => out += "group,",
        Optimized::Split(_) => out += "area,",
        Optimized::Whole(_) => {}
    }
    out += "run,seed,segments,evaluations,best_objective,coverage,overflow_ratio,void,taboo,converged,not_settled,restarts\n";
    for (area, runs) in each_area(optimized) {
        for r in &runs.runs {
            if let Some(a) = area {
                let _ = write!(out, "{a},");
            }
            let _ = write!(
                out,
                "{},{},{},{},",
                r.run, r.seed, r.segments, r.evaluations
            );
            match &r.best {
                Some(b) => {
                    let m = &b.evaluation.metrics;
                    let overflow = m.overflow_ratio.map(|x| x.to_string()).unwrap_or_default();
                    let _ = write!(
                        out,
                        "{},{},{},{},{},{},",
                        b.evaluation.objective, m.coverage, overflow, m.void, m.taboo, m.converged
                    );
                }
                None => out += ",,,,,false,",
            }
            let _ = writeln!(out, "{},{}", r.not_settled, r.restarts);
        }
    }
    out
}

/// The `--json` summary: the best path's metrics and `path`, one entry per
/// run, total `seconds` and `evals`.
pub fn summary_json(run: &RunInfo, optimized: &Optimized, out_dir: &FsPath) -> Value {
    let (path, evaluation) = best_path(optimized);
    let mut summary = json!({
        "product": run.product.name,
        "model_version": MODEL_VERSION,
        "product_file": run.product_file.display().to_string(),
        "out": out_dir.display().to_string(),
        "converged": run.converged(evaluation),
        "metrics": evaluation_json(evaluation),
        "delivered": run.delivery.map(super::delivered::Delivery::json),
        "regions": run.delivery.map(|d| regions_json(&d.regions[0])),
        "path": strokes_json(path),
        "config": config_json(run),
        "seconds": run.seconds,
        "evals": run.evaluations,
    });
    if let (Some(machine), Some(map)) = (run.machine, summary.as_object_mut()) {
        map.insert("machine".into(), machine.json());
    }
    let Some(map) = summary.as_object_mut() else {
        return summary;
    };
    match optimized {
        Optimized::Whole(runs) => {
            map.insert("best_run".into(), json!(runs.best_run));
            map.insert(
                "median_best_objective".into(),
                json!(runs.median_best_objective()),
            );
            map.insert(
                "runs".into(),
                Value::Array(runs.runs.iter().map(run_entry_json).collect()),
            );
        }
        Optimized::Split(split) => {
            let mut areas = areas_json(optimized, run.product).unwrap_or(Value::Null);
            if let Value::Array(list) = &mut areas {
                for (entry, area) in list.iter_mut().zip(&split.areas) {
                    if let Some(m) = entry.as_object_mut() {
                        m.insert(
                            "runs".into(),
                            Value::Array(area.runs.runs.iter().map(run_entry_json).collect()),
                        );
                    }
                }
            }
            map.insert("areas".into(), areas);
        }
    }
    summary
}

pub fn summary_text(run: &RunInfo, optimized: &Optimized, out_dir: &FsPath) -> String {
    let c = run.config;
    let (_, evaluation) = best_path(optimized);
    let m = &evaluation.metrics;
    let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} (model version {MODEL_VERSION}): {} runs × {} evaluations, segments {}, seed {}, {}, restarts {}: {:.2} s ({:.0} evaluations/s)",
        run.product.name,
        c.runs,
        c.evaluations,
        c.segments,
        c.seed,
        run.strategy(),
        restarts_name(c.restarts),
        run.seconds,
        run.evaluations as f64 / run.seconds.max(1e-9)
    );
    for (area, runs) in each_area(optimized) {
        // The runs' own best by the heuristic (the delivered path may come
        // from another run, or from the polish: the delivered line says).
        let best = match (&runs.delivered, runs.ranked().first()) {
            (Some(_), Some(&i)) => &runs.runs[i],
            _ => runs.best(),
        };
        let converged = runs.runs.iter().filter(|r| r.converged()).count();
        let label = match optimized {
            Optimized::Split(split) => area.map_or_else(String::new, |a| split.label(a) + ": "),
            Optimized::Whole(_) => String::new(),
        };
        let _ = writeln!(
            out,
            "  {label}best run {} (K = {}), objective {}; median of the runs' bests {}; {converged}/{} runs converged",
            best.run,
            best.segments,
            fixed(best.best_objective(), 6),
            fixed(runs.median_best_objective(), 6),
            runs.runs.len()
        );
        // A surface with arms: the tour label above is not what these
        // runs started from (`timplan::optimize::skeleton`).
        let walked: Vec<&timplan::optimize::runs::RunResult> =
            runs.runs.iter().filter(|r| r.arms_walk).collect();
        if let Some(k) = walked.iter().map(|r| r.segments).min() {
            let _ = writeln!(
                out,
                "  {label}the cooling surface has arms: {}/{} runs started from a walk along them, in one phase on the product's cells, with K ≥ {k}",
                walked.len(),
                runs.runs.len()
            );
        }
        // `--from`: each run scored the given strokes (cut into its
        // segments) first; say whether the search found anything better.
        if let (Some(file), Some(&given)) = (run.from, best.history.first()) {
            let improved = runs
                .runs
                .iter()
                .filter(|r| r.history.first().is_some_and(|&g| r.best_objective() < g))
                .count();
            let _ = if best.best_objective() < given {
                writeln!(
                    out,
                    "  {}: objective {} as the best run cut it; {improved}/{} runs improved on it",
                    file.display(),
                    fixed(given, 6),
                    runs.runs.len()
                )
            } else {
                writeln!(
                    out,
                    "  {}: objective {}; no run improved on it, so the result is that path",
                    file.display(),
                    fixed(given, 6)
                )
            };
        }
    }
    match optimized {
        Optimized::Split(split) if split.joined == Joined::Travel => {
            let path = &split.path;
            let _ = writeln!(
                out,
                "  {} strokes, one per group, joined by {} mm of travel with the nozzle off; on the whole product: objective {}",
                path.strokes.len(),
                fixed(travel_mm(&path.strokes), 1),
                fixed(evaluation.objective, 6)
            );
        }
        Optimized::Split(_) => {
            let _ = writeln!(
                out,
                "  joined path on the whole product: objective {}",
                fixed(evaluation.objective, 6)
            );
        }
        Optimized::Whole(_) => {}
    }
    let overflow = m
        .overflow_ratio
        .map_or_else(|| "n/a".into(), |r| fixed(r, 4));
    let _ = writeln!(
        out,
        "  coverage {}, overflow ratio {overflow} (lost off the grid {} mm³ of {} mm³), voids {}, taboo {}",
        pct(m.coverage),
        fixed(m.lost_mm3, 1),
        fixed(m.amount_mm3, 1),
        pct(m.void),
        pct(m.taboo)
    );
    if let Some(d) = run.delivery {
        out += &d.text();
        out += &d.regions_text();
    }
    let rule = crate::cli::evaluate::converged_rule(evaluation);
    if run.converged(evaluation) {
        let both = if run.delivery.is_some_and(|d| d.selection == "robust") {
            " under both models"
        } else {
            ""
        };
        let _ = writeln!(out, "  converged{both} ({rule})");
    } else if run.delivery.is_some_and(|d| d.selection == "robust") {
        let _ = writeln!(
            out,
            "  NOT CONVERGED: no path is usable under both models (needs {rule} under each); this is the best there was by R"
        );
    } else {
        let _ = writeln!(
            out,
            "  NOT CONVERGED: no usable path (needs {rule}); this is only the best there was"
        );
    }
    let _ = writeln!(
        out,
        "  wrote {}: {}",
        out_dir.display(),
        OUTPUT_FILES.join(", ")
    );
    out
}
