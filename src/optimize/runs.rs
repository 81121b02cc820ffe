//! Independent optimization runs (`docs/optimizer.md`, "Runs"): `R` CMA-ES
//! runs of one problem, in parallel over a local thread pool, each fully
//! determined by (configuration, seed, run index), and the selection of the
//! result.
//!
//! Promises:
//! - run `i` uses `K = K_min + (i mod (K_max − K_min + 1))` segments and the
//!   CMA-ES seed [`run_seed`]`(seed, i)`; nothing depends on which thread
//!   runs it or when, so 1 thread and 16 give the same bits;
//! - a run evaluates exactly its budget; a candidate whose squeeze does not
//!   settle scores `+inf` and is counted, it never aborts the run;
//! - the result is the best objective among converged runs (`docs/model.md
//!   §5`), else the best overall, marked as not converged.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use rayon::prelude::*;

use super::cmaes::{CmaesError, Restarts};
pub use super::deliver::Selection;
use super::deliver::{Delivered, deliver};
use super::machine::{MachineAware, MachineScore};
use super::search::{SearchSpace, SearchSpaceError};
use crate::geom::Point;
use crate::model::{Evaluation, Model, Workspace};
use crate::path::Path;

pub mod finalists;
mod run;
mod segments;
pub use run::{arms_start, coarse_model, run_one};
pub use segments::SegmentRange;

/// What every run of a set shares.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsConfig {
    /// `R`, at least 1.
    pub runs: usize,
    /// Evaluations per run, at least 1.
    pub evaluations: usize,
    pub segments: SegmentRange,
    pub seed: u64,
    pub restarts: Restarts,
    /// λ; `None`: the default `4 + ⌊3 ln n⌋` (spec).
    pub population: Option<usize>,
    /// σ0 in normalised window units (spec default 1/6).
    pub sigma0: f64,
    pub strategy: Strategy,
    /// How the result is chosen: by the heuristic alone (the spec's rule
    /// of "Runs"), or the delivered path under both models
    /// ([`super::deliver`]).
    pub selection: Selection,
}

/// How a run spends its budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Strategy {
    /// The spec's set-up (the paper's Optuna CmaEsSampler): one CMA-ES over
    /// the `K`-segment stroke from the window centre.
    Direct,
    /// The first `coarse_share` of the budget searches strokes of
    /// `⌈K/2⌉` segments cut into `K` ([`subdivide`](super::search::subdivide):
    /// still `K`-segment strokes, their points tied to a coarser polyline)
    /// from the window centre with σ0; the rest searches all `K + 1` points
    /// from the best of those with `σ = refine_sigma`. With `coarse_cells`
    /// above 1 the first phase scores its strokes on the product's model
    /// with cells that many times as wide ([`Model::coarsened`]), and the
    /// second phase begins by scoring its start on the product's own model
    /// (one evaluation of its budget). The module docs of `runs/run.rs` say
    /// why and give the figures.
    CoarseToFine {
        coarse_share: f64,
        refine_sigma: f64,
        start: Start,
        coarse_cells: usize,
    },
    /// `optimize --from PATH`: every run refines the strokes of
    /// [`Problem::from`], each cut into `⌈K/M⌉` segments of `M` strokes or
    /// kept at its own if it has more. It scores them first (one evaluation
    /// of its budget), so that it never ends worse than they are as cut
    /// (cutting a straight segment moves the model's result by about 1e-5
    /// relative), then runs one CMA-ES from them with `sigma0` over the
    /// rest. Without `from`, as [`Strategy::Direct`].
    FromPath { sigma0: f64 },
}

/// Where the first phase of a run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Every free point at the window centre with the run's `σ0` (the
    /// spec's, the paper's).
    Centre,
    /// A stroke through cluster centres of the cooling surface, clustered
    /// per run ([`super::start::tour`]), with step size `sigma0`: the start
    /// already spans the surface, so the first steps refine it rather than
    /// search the whole window. The centre and the run's `σ0` where the
    /// window holds too little of the surface.
    Tour { sigma0: f64 },
}

impl Strategy {
    /// Half the budget coarse from the window centre, then σ = 0.03
    /// (measured on the serpentine fixture; see the module docs of `run`).
    /// The default before [`Strategy::TOUR`], and the study's.
    pub const COARSE_TO_FINE: Strategy = Strategy::CoarseToFine {
        coarse_share: 0.5,
        refine_sigma: 0.03,
        start: Start::Centre,
        coarse_cells: 1,
    };

    /// The default of `timplan optimize`: a coarse phase of 35 % of the
    /// budget from a tour of the cooling surface ([`Start::Tour`]) with
    /// σ0 = 0.05, scored on cells twice as wide, then σ = 0.03 on the
    /// product's model (the module docs of `run` give the figures).
    pub const TOUR: Strategy = Strategy::CoarseToFine {
        coarse_share: 0.35,
        refine_sigma: 0.03,
        start: Start::Tour { sigma0: 0.05 },
        coarse_cells: 2,
    };

    /// `optimize --from`: the tour start's step size around the given path.
    pub const FROM_PATH: Strategy = Strategy::FromPath { sigma0: 0.05 };
}

impl Default for RunsConfig {
    /// The defaults of `timplan optimize`: the spec's ("CMA-ES" and "Runs"),
    /// but [`Strategy::TOUR`].
    fn default() -> Self {
        RunsConfig {
            runs: 16,
            evaluations: 1000,
            segments: SegmentRange { min: 5, max: 10 },
            seed: 0,
            restarts: Restarts::None,
            population: None,
            sigma0: 1.0 / 6.0,
            strategy: Strategy::TOUR,
            selection: Selection::Heuristic,
        }
    }
}

/// What is optimized: a model, the window the stroke lives in (in the
/// model's coordinates), and the stroke's fixed points.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    pub model: &'a Model,
    pub window: [f64; 4],
    pub start: Option<Point>,
    pub end: Option<Point>,
    /// `optimize --machine`: candidates are scored as this machine lays
    /// them; `None`, by the model on the polyline.
    pub machine: Option<&'a MachineAware<'a>>,
    /// `optimize --from`: the strokes every run starts from
    /// ([`Strategy::FromPath`]); then there are no fixed points.
    pub from: Option<&'a [Vec<Point>]>,
}

impl<'a> Problem<'a> {
    /// The whole domain `[0, width] × [0, height]` of a product, no fixed points.
    pub fn whole(model: &'a Model, width_mm: f64, height_mm: f64) -> Problem<'a> {
        Problem {
            model,
            window: [0.0, 0.0, width_mm, height_mm],
            start: None,
            end: None,
            machine: None,
            from: None,
        }
    }

    /// The model's evaluation of a candidate, as the machine lays it when
    /// there is one.
    pub fn evaluate(
        &self,
        path: &Path,
        ws: &mut Workspace,
    ) -> Option<(Evaluation, Option<MachineScore>)> {
        match self.machine {
            None => self.model.evaluate(path, ws).ok().map(|e| (e, None)),
            Some(machine) => machine
                .evaluate(self.model, path, ws)
                .map(|(e, m)| (e, Some(m))),
        }
    }

    /// The search space of a run of `K = segments`: one stroke, or with
    /// [`Problem::from`] its `M` strokes, each of its own segments or
    /// `⌈K/M⌉`, whichever is more.
    pub fn space(&self, segments: usize) -> Result<SearchSpace, SearchSpaceError> {
        match self.from {
            None => SearchSpace::new(self.window, segments, self.start, self.end),
            Some(strokes) => {
                let each = segments.div_ceil(strokes.len().max(1));
                let counts: Vec<usize> = strokes
                    .iter()
                    .map(|s| s.len().saturating_sub(1).max(each))
                    .collect();
                SearchSpace::strokes(self.window, &counts)
            }
        }
    }
}

/// Why a set of runs could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RunsError {
    #[error("the number of runs is 0; give at least 1")]
    NoRuns,
    #[error("the evaluation budget is 0; give at least 1 evaluation per run")]
    NoEvaluations,
    #[error(transparent)]
    Space(#[from] SearchSpaceError),
    #[error(transparent)]
    Cmaes(#[from] CmaesError),
    #[error("could not start {threads} worker threads: {message}")]
    ThreadPool { threads: usize, message: String },
    #[error(
        "no candidate of any run could be evaluated: the squeeze never settled \
         ({evaluations} evaluations)"
    )]
    NothingSettled { evaluations: usize },
}

/// The best path of a run with everything the model said about it.
#[derive(Debug, Clone, PartialEq)]
pub struct BestPath {
    /// The normalised candidate.
    pub x: Vec<f64>,
    pub path: Path,
    /// Of the path, or with a machine of its as-run path (then the
    /// objective is `L + w_machine · L_machine`).
    pub evaluation: Evaluation,
    /// What the machine made of the path, with `--machine`.
    pub machine: Option<MachineScore>,
}

/// One run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The run index `i`, from 0.
    pub run: usize,
    /// The CMA-ES seed, [`run_seed`]`(config.seed, run)`.
    pub seed: u64,
    /// `K`.
    pub segments: usize,
    /// The run started from the walk along the cooling surface's arms
    /// ([`crate::optimize::skeleton`]) instead of its tour.
    pub arms_walk: bool,
    pub evaluations: usize,
    /// Candidates whose squeeze did not settle (scored `+inf`).
    pub not_settled: usize,
    /// IPOP restarts taken.
    pub restarts: usize,
    /// `None` when no candidate of this run settled.
    pub best: Option<BestPath>,
    /// The run's best few distinct paths on the product's model, best
    /// first ([`finalists::Finalists`]); the delivered-path selection
    /// scores them under both models. Empty when nothing settled.
    pub finalists: Vec<BestPath>,
    /// The best-so-far objective after every evaluation (`+inf` until a
    /// candidate settles).
    pub history: Vec<f64>,
}

impl RunResult {
    /// The run's best objective, `+inf` when nothing settled.
    pub fn best_objective(&self) -> f64 {
        self.best
            .as_ref()
            .map_or(f64::INFINITY, |b| b.evaluation.objective)
    }

    pub fn converged(&self) -> bool {
        self.best
            .as_ref()
            .is_some_and(|b| b.evaluation.metrics.converged)
    }
}

/// All runs and the one selected.
#[derive(Debug, Clone, PartialEq)]
pub struct Runs {
    /// In run order.
    pub runs: Vec<RunResult>,
    /// Index into `runs` of the selected run.
    pub best_run: usize,
    /// Whether the selected run's best path converged; `false` means no run
    /// converged and the result is only the best there was. With the
    /// robust selection: whether the delivered path is usable under both
    /// models.
    pub converged: bool,
    /// The delivered path under both models, with [`Selection::Robust`]
    /// (it may be a polished path that no run found itself).
    pub delivered: Option<Box<Delivered>>,
}

impl Runs {
    pub fn best(&self) -> &RunResult {
        &self.runs[self.best_run]
    }

    /// The result's path: the delivered one with the robust selection,
    /// else the best path of the selected run.
    pub fn best_path(&self) -> &BestPath {
        if let Some(d) = &self.delivered {
            return &d.judged.best;
        }
        self.runs[self.best_run]
            .best
            .as_ref()
            .expect("the selected run has a best path (checked by select)")
    }

    /// Takes the delivered path back: the result is the heuristic
    /// selection again (a joined product whose parts' delivered paths do
    /// worse on the whole than their heuristic choices; `super::split`).
    pub fn undeliver(&mut self) -> Option<Box<Delivered>> {
        let d = self.delivered.take()?;
        self.best_run = d.heuristic_run;
        self.converged = d.heuristic_converged;
        Some(d)
    }

    /// Makes `d` (taken by [`Runs::undeliver`]) the result again.
    pub fn redeliver(&mut self, d: Box<Delivered>) {
        self.best_run = d.judged.run;
        self.converged = d.judged.usable;
        self.delivered = Some(d);
    }

    /// The runs with a best path in the order of the spec's selection rule
    /// (converged first, then by objective, ties by run index).
    pub fn ranked(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.runs.len())
            .filter(|&i| self.runs[i].best.is_some())
            .collect();
        order.sort_by(|&a, &b| {
            let (ra, rb) = (&self.runs[a], &self.runs[b]);
            rb.converged()
                .cmp(&ra.converged())
                .then(ra.best_objective().total_cmp(&rb.best_objective()))
                .then(a.cmp(&b))
        });
        order
    }

    /// Selects again among the first `top` runs of [`Runs::ranked`], by
    /// `score` of their best paths (lowest wins, ties by rank): a second
    /// opinion, such as the Hele-Shaw objective, picks among the paths the
    /// optimizer found best. Returns `(run, score)` of those scored, in rank
    /// order.
    pub fn reselect<E>(
        &mut self,
        top: usize,
        mut score: impl FnMut(&BestPath) -> Result<f64, E>,
    ) -> Result<Vec<(usize, f64)>, E> {
        let mut scored = Vec::new();
        for i in self.ranked().into_iter().take(top.max(1)) {
            let best = self.runs[i]
                .best
                .as_ref()
                .expect("ranked runs have a best path");
            scored.push((i, score(best)?));
        }
        if let Some(&(i, _)) = scored.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
            self.best_run = i;
            self.converged = self.runs[i].converged();
            self.delivered = None;
        }
        Ok(scored)
    }

    /// Selects the best objective among the runs marked in `qualified`
    /// (ties by run index): `optimize --machine` takes only a path whose
    /// program passes every check. Returns `false`, and leaves the
    /// selection as it was, when no run qualifies.
    pub fn select_qualified(&mut self, qualified: &[bool]) -> bool {
        let best = (0..self.runs.len())
            .filter(|&i| qualified.get(i).copied().unwrap_or(false) && self.runs[i].best.is_some())
            .min_by(|&a, &b| {
                self.runs[a]
                    .best_objective()
                    .total_cmp(&self.runs[b].best_objective())
                    .then(a.cmp(&b))
            });
        match best {
            Some(i) => {
                self.best_run = i;
                self.converged = self.runs[i].converged();
                self.delivered = None;
                true
            }
            None => false,
        }
    }

    /// The median over runs of each run's best objective (the quality
    /// figure); the mean of the middle two for an even count.
    pub fn median_best_objective(&self) -> f64 {
        let mut values: Vec<f64> = self.runs.iter().map(RunResult::best_objective).collect();
        values.sort_by(f64::total_cmp);
        let n = values.len();
        if n % 2 == 1 {
            values[n / 2]
        } else {
            0.5 * (values[n / 2 - 1] + values[n / 2])
        }
    }
}

/// Evaluations done and the best objective seen so far, over all runs, for
/// a progress display. Updated as runs go; reading it never changes a result.
#[derive(Debug)]
pub struct Progress {
    evaluations: AtomicUsize,
    best_bits: AtomicU64,
}

impl Default for Progress {
    fn default() -> Self {
        Progress {
            evaluations: AtomicUsize::new(0),
            best_bits: AtomicU64::new(f64::INFINITY.to_bits()),
        }
    }
}

impl Progress {
    pub fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// `+inf` until a candidate settles.
    pub fn best_objective(&self) -> f64 {
        f64::from_bits(self.best_bits.load(Ordering::Relaxed))
    }

    /// Counts evaluations that have no heuristic objective to show (the
    /// delivered path's polish).
    pub(super) fn record_only(&self, evaluations: usize) {
        self.evaluations.fetch_add(evaluations, Ordering::Relaxed);
    }

    fn record(&self, evaluations: usize, best: f64) {
        self.evaluations.fetch_add(evaluations, Ordering::Relaxed);
        let _ = self
            .best_bits
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |bits| {
                (best < f64::from_bits(bits)).then_some(best.to_bits())
            });
    }
}

/// The CMA-ES seed of run `i`: output `i + 1` of a SplitMix64 generator
/// seeded with `seed` (Steele, Lea, Flood 2014). A fixed mixing function, so
/// the run's randomness depends on `(seed, i)` alone, and neighbouring
/// indices get unrelated streams.
pub fn run_seed(seed: u64, run: usize) -> u64 {
    let mut z = seed.wrapping_add(
        (run as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Runs `config.runs` independent runs of `problem` on `threads` worker
/// threads (`None`: one per core) and selects the result.
pub fn optimize(
    problem: &Problem,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
) -> Result<Runs, RunsError> {
    if config.runs == 0 {
        return Err(RunsError::NoRuns);
    }
    if config.evaluations == 0 {
        return Err(RunsError::NoEvaluations);
    }
    // Check every K before any work, so a bad range fails at once.
    for k in config.segments.min..=config.segments.max {
        problem.space(k)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| RunsError::ThreadPool {
            threads: threads.unwrap_or(0),
            message: e.to_string(),
        })?;
    // Built once: every run's first phase shares it.
    let coarse = run::coarse_model(problem.model, config.strategy);
    let arms = run::arms_start(problem, config.strategy);
    pool.install(|| {
        let runs = (0..config.runs)
            .into_par_iter()
            .map(|i| run_one(problem, config, i, progress, coarse.as_ref(), arms.as_ref()))
            .collect::<Result<Vec<RunResult>, RunsError>>()?;
        let mut runs = select(runs)?;
        if let Selection::Robust { polish_share } = config.selection {
            deliver(problem, config, &mut runs, polish_share, progress)?;
        }
        Ok(runs)
    })
}

/// The spec's selection rule: the lowest objective among converged runs,
/// else the lowest overall (ties: the lower run index).
pub fn select(runs: Vec<RunResult>) -> Result<Runs, RunsError> {
    let lowest = |converged_only: bool| {
        runs.iter()
            .enumerate()
            .filter(|(_, r)| r.best.is_some() && (!converged_only || r.converged()))
            .min_by(|(a, ra), (b, rb)| {
                ra.best_objective()
                    .total_cmp(&rb.best_objective())
                    .then(a.cmp(b))
            })
            .map(|(i, _)| i)
    };
    let Some(best_run) = lowest(true).or_else(|| lowest(false)) else {
        return Err(RunsError::NothingSettled {
            evaluations: runs.iter().map(|r| r.evaluations).sum(),
        });
    };
    let converged = runs[best_run].converged();
    Ok(Runs {
        runs,
        best_run,
        converged,
        delivered: None,
    })
}
