//! The study's figures per configuration (`docs/optimizer.md`, "Study"):
//! mean coverage, convergence ratio (share of converged runs) and their
//! average, the "average performance". Aggregated in (configuration, run)
//! order, never in the order runs finished, so that one machine and a merge
//! of shards give the same bits.

use super::grid::StudyConfig;
use super::journal::{RunCrosscheck, RunRecord};

/// The figures of one configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConfigSummary {
    /// Index in the grid, from 0.
    pub config: usize,
    pub name: String,
    pub runs: usize,
    pub converged_runs: usize,
    pub mean_coverage: f64,
    pub convergence_ratio: f64,
    /// `(mean_coverage + convergence_ratio) / 2`.
    pub average_performance: f64,
    /// Mean over the runs whose best path lays anything inside the cooling
    /// surface; `None` when none does.
    pub mean_overflow_ratio: Option<f64>,
    pub mean_void: f64,
    pub mean_taboo: f64,
    /// The configuration's best run and its cross-check; `None` when no
    /// run found a path.
    pub best: Option<BestRun>,
}

/// A configuration's best run by the optimizer's selection rule
/// (`docs/optimizer.md`, "Runs": the lowest objective among converged runs,
/// else the lowest overall; ties by run index), with its heuristic figures
/// and its Hele-Shaw cross-check (`docs/hele-shaw.md`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BestRun {
    pub run: usize,
    pub objective: f64,
    pub coverage: f64,
    pub converged: bool,
    pub crosscheck: Option<RunCrosscheck>,
}

/// One summary per configuration. `records` must hold each (configuration,
/// run) once, sorted by (configuration, run) — the callers check that.
pub fn summarize(configs: &[StudyConfig], records: &[&RunRecord]) -> Vec<ConfigSummary> {
    configs
        .iter()
        .enumerate()
        .map(|(c, config)| {
            let runs: Vec<&RunRecord> = records.iter().copied().filter(|r| r.config == c).collect();
            summarize_config(c, config.name(c), &runs)
        })
        .collect()
}

fn summarize_config(config: usize, name: String, runs: &[&RunRecord]) -> ConfigSummary {
    let n = runs.len().max(1) as f64;
    let mean = |f: &dyn Fn(&RunRecord) -> f64| runs.iter().map(|r| f(r)).sum::<f64>() / n;
    let converged_runs = runs.iter().filter(|r| r.converged).count();
    let mean_coverage = mean(&|r| r.coverage);
    let convergence_ratio = converged_runs as f64 / n;
    let overflow: Vec<f64> = runs.iter().filter_map(|r| r.overflow_ratio).collect();
    ConfigSummary {
        config,
        name,
        runs: runs.len(),
        converged_runs,
        mean_coverage,
        convergence_ratio,
        average_performance: (mean_coverage + convergence_ratio) / 2.0,
        mean_overflow_ratio: (!overflow.is_empty())
            .then(|| overflow.iter().sum::<f64>() / overflow.len() as f64),
        mean_void: mean(&|r| r.void),
        mean_taboo: mean(&|r| r.taboo),
        best: best_run(runs),
    }
}

/// The selection rule of `optimize::runs::select`, on journal records.
fn best_run(runs: &[&RunRecord]) -> Option<BestRun> {
    let lowest = |converged_only: bool| {
        runs.iter()
            .filter_map(|r| Some((r, r.objective?)))
            .filter(|(r, _)| !converged_only || r.converged)
            .min_by(|(a, x), (b, y)| x.total_cmp(y).then(a.run.cmp(&b.run)))
    };
    let (r, objective) = lowest(true).or_else(|| lowest(false))?;
    Some(BestRun {
        run: r.run,
        objective,
        coverage: r.coverage,
        converged: r.converged,
        crosscheck: r.crosscheck.clone(),
    })
}

/// The indices of the summaries with the highest average performance (all
/// of them when tied).
pub fn best_configs(summaries: &[ConfigSummary]) -> Vec<usize> {
    let top = summaries
        .iter()
        .map(|s| s.average_performance)
        .fold(f64::NEG_INFINITY, f64::max);
    summaries
        .iter()
        .filter(|s| s.average_performance == top)
        .map(|s| s.config)
        .collect()
}
