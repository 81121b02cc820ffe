//! Running a study, or one shard of it, into a folder: record the identity,
//! keep the runs already journalled (dropping a torn last line), run the
//! rest in parallel, journal each as it ends, then write the outputs.

use super::StudyError;
use super::folder::{check_lines, config_name, finish};
use super::grid::StudyGrid;
use super::identity::{Shard, StudyHeader, StudyIdentity};
use super::journal::{
    Journal, JournalWriter, RunCrosscheck, RunRecord, cut_torn_tail, journal_path,
};
use super::summary::ConfigSummary;
use crate::clock::thread_cpu_seconds;
use crate::fsio::write_atomic;
use crate::model::{Model, ModelOptions, crosscheck};
use crate::optimize::runs::{self, Problem, RunsConfig, run_one};
use crate::product::{Masks, Product};
use rayon::prelude::*;
use std::collections::HashSet;
use std::path::Path;
use std::time::Instant;

/// What a study runs on. The byte slices are the files as read, for the
/// identity's hashes.
pub struct StudyInputs<'a> {
    pub product: &'a Product,
    pub product_bytes: &'a [u8],
    /// The grid with any command-line overrides (runs, evals) applied.
    pub grid: &'a StudyGrid,
    pub grid_bytes: &'a [u8],
    pub shard: Shard,
    /// Worker threads; `None`: rayon's default (all cores).
    pub threads: Option<usize>,
}

/// Told as the study goes, from any worker thread.
pub trait StudyProgress: Sync {
    /// Before the first run: the shard's runs and how many are already done.
    fn start(&self, _total: usize, _done: usize) {}
    fn run_done(&self, _record: &RunRecord) {}
}

/// Tells nothing.
pub struct NoProgress;
impl StudyProgress for NoProgress {}

/// What a call to [`run_study`] did.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// Runs of this shard in all, run now, and found done.
    pub shard_runs: usize,
    pub ran: usize,
    pub resumed: usize,
    /// The line number of a torn last line that was dropped and redone.
    pub dropped_line: Option<usize>,
    /// The figures, when the folder now holds the whole study.
    pub summaries: Option<Vec<ConfigSummary>>,
}

/// Runs (or resumes) `inputs.shard` of the study into `out`.
pub fn run_study(
    inputs: &StudyInputs<'_>,
    out: &Path,
    progress: &dyn StudyProgress,
) -> Result<StudyOutcome, StudyError> {
    let product = inputs.product;
    if !product.splits.is_empty() {
        return Err(StudyError::SplitProduct {
            name: product.name.clone(),
        });
    }
    let grid = inputs.grid;
    let identity = StudyIdentity::new(&product.name, inputs.product_bytes, grid, inputs.grid_bytes);
    let header = StudyHeader::new(identity, inputs.shard, grid);
    open_folder(out, &header)?;

    let journal_file = journal_path(out);
    let journal = Journal::read(&journal_file)?;
    let dropped_line = journal.torn_tail.map(|(line, _)| line);
    if let Some((_, whole_bytes)) = journal.torn_tail {
        cut_torn_tail(&journal_file, whole_bytes)?;
    }
    check_lines(&header, inputs.shard, &journal_file, &journal.lines)?;
    let done: HashSet<(usize, usize)> = journal
        .lines
        .iter()
        .map(|l| (l.record.config, l.record.run))
        .collect();
    let shard_pairs: Vec<(usize, usize)> = (0..grid.configs.len())
        .flat_map(|c| (0..grid.runs).map(move |r| (c, r)))
        .filter(|&(c, r)| inputs.shard.holds(c * grid.runs + r))
        .collect();
    let pending: Vec<(usize, usize)> = shard_pairs
        .iter()
        .copied()
        .filter(|p| !done.contains(p))
        .collect();
    progress.start(shard_pairs.len(), shard_pairs.len() - pending.len());

    let masks = Masks::new(product);
    let models: Vec<Model> = grid
        .configs
        .iter()
        .map(|c| {
            Model::from_masks(
                masks.clone(),
                product.process,
                c.objective(),
                ModelOptions::default(),
            )
        })
        .collect();
    // Each run's best path is cross-checked (`docs/hele-shaw.md`) under the
    // same configuration's weights, as the run ends: the journal line then
    // carries it, so a merge of shards reports exactly what one machine does.
    let hele_shaw: Vec<Model> = models.iter().map(crosscheck::hele_shaw_of).collect();
    // The spec's defaults (the paper's set-up): centre start, σ0 = 1/6, no
    // restarts; run i of every configuration has the same seed and K. The
    // strategy is pinned to the one the journals so far were written with:
    // the study identity has no strategy field, so a resumed study must not
    // change it under its recorded runs.
    let runs_config = RunsConfig {
        runs: grid.runs,
        evaluations: grid.evals,
        segments: grid.segments,
        seed: grid.seed,
        strategy: runs::Strategy::COARSE_TO_FINE,
        ..RunsConfig::default()
    };
    let unwatched = runs::Progress::default();
    let (width, height) = (product.domain.width, product.domain.height);
    let writer = JournalWriter::open(&journal_file)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(inputs.threads.unwrap_or(0))
        .build()
        .map_err(|e| StudyError::Threads(e.to_string()))?;
    pool.install(|| {
        pending.par_iter().try_for_each(|&(c, r)| {
            let wall = Instant::now();
            let cpu = thread_cpu_seconds();
            let problem = Problem::whole(&models[c], width, height);
            // COARSE_TO_FINE scores every phase on the product's model.
            let arms = runs::arms_start(&problem, runs_config.strategy);
            let run = run_one(&problem, &runs_config, r, &unwatched, None, arms.as_ref()).map_err(
                |source| StudyError::Run {
                    config: config_name(&header, c),
                    run: r,
                    source,
                },
            )?;
            let best = run.best.as_ref();
            let m = best.map(|b| b.evaluation.metrics);
            let objective = run.best_objective();
            let record = RunRecord {
                config: c,
                run: r,
                seed: run.seed,
                segments: run.segments,
                evaluations: run.evaluations,
                objective: objective.is_finite().then_some(objective),
                coverage: m.map_or(0.0, |m| m.coverage),
                taboo: m.map_or(0.0, |m| m.taboo),
                void: m.map_or(1.0, |m| m.void),
                overflow_ratio: m.and_then(|m| m.overflow_ratio),
                converged: m.is_some_and(|m| m.converged),
                path: best.map(|b| b.path.strokes.concat()).unwrap_or_default(),
                seconds: wall.elapsed().as_secs_f64(),
                cpu_seconds: cpu.and_then(|a| thread_cpu_seconds().map(|b| b - a)),
                crosscheck: best.and_then(|b| cross_check(&models[c], &hele_shaw[c], &b.path)),
            };
            writer.append(&record)?;
            progress.run_done(&record);
            Ok::<(), StudyError>(())
        })
    })?;

    let journal = Journal::read(&journal_file)?;
    check_lines(&header, inputs.shard, &journal_file, &journal.lines)?;
    let summaries = finish(out, &header, &journal.lines)?;
    Ok(StudyOutcome {
        shard_runs: shard_pairs.len(),
        ran: pending.len(),
        resumed: shard_pairs.len() - pending.len(),
        dropped_line,
        summaries,
    })
}

/// The journal's cross-check of a best path; `None` when a squeeze does not
/// settle (the heuristic's did, in the run).
fn cross_check(
    heuristic: &Model,
    hele_shaw: &Model,
    path: &crate::path::Path,
) -> Option<RunCrosscheck> {
    let both = crosscheck::Both::evaluate(heuristic, hele_shaw, path).ok()?;
    let m = both.s.metrics;
    Some(RunCrosscheck {
        iou: both.check.min_iou(),
        coverage: m.coverage,
        taboo: m.taboo,
        void: m.void,
        objective: both.s.objective,
        agree: both.check.agree,
        differ_in: both.check.differ_in.iter().map(|d| d.to_string()).collect(),
    })
}

/// Creates the folder and its `study.json`, or checks that the one there
/// records this very study and shard.
fn open_folder(out: &Path, header: &StudyHeader) -> Result<(), StudyError> {
    match StudyHeader::read(out)? {
        Some(recorded) => {
            let differences = recorded.identity.differences(&header.identity);
            if !differences.is_empty() {
                return Err(StudyError::Identity {
                    dir: out.to_path_buf(),
                    differences: format!("recorded vs given: {}", differences.join("; ")),
                });
            }
            if recorded.shard != header.shard {
                return Err(StudyError::ShardMismatch {
                    dir: out.to_path_buf(),
                    recorded: recorded.shard,
                    given: header.shard,
                });
            }
            Ok(())
        }
        None => {
            if journal_path(out).exists() {
                return Err(StudyError::NoHeader {
                    dir: out.to_path_buf(),
                });
            }
            write_atomic(&out.join("study.json"), header.to_json().as_bytes(), false)?;
            Ok(())
        }
    }
}
