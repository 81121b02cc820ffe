//! One run from start to end, on the calling thread: its `K`, its seed, its
//! CMA-ES phases, and what it keeps (`docs/optimizer.md`, "Runs").
//!
//! Every candidate any phase evaluates is a stroke of exactly `K` segments
//! in the window (spec, "Search space"), so the history, the budget and the
//! best path mean the same under every [`Strategy`].
//!
//! Why coarse-to-fine is the default: with 1 000 evaluations a CMA-ES over
//! `2(K + 1)` = 12 to 22 coordinates from the window centre (the paper's
//! set-up) is still far from converged for the larger `K`; on the
//! serpentine fixture its runs with `K = 9, 10` end near 0.10 where `K = 5`
//! reaches 0.06, although every 5-segment stroke is also a 10-segment one.
//! Searching the `⌈K/2⌉`-segment strokes first (6 to 12 coordinates), then
//! all points from the best of them with a small step, keeps the large `K`
//! from falling behind. Median of the runs' bests on that product (8 runs ×
//! 1 000, `K` = 5..10), per seed 0, 1, 2, 3:
//! - direct: 0.0677, 0.0637, 0.0681 (mean 0.0665, as Optuna's own figure);
//! - coarse-to-fine, half the budget coarse, then σ = 0.03: 0.0616, 0.0656,
//!   0.0602, 0.0575 (mean 0.0612); σ = 0.02 or 0.05, or a 40 % or 60 %
//!   coarse share, give means of 0.061 to 0.0625: the choice is not sharp.
//!   A larger population (2×) or a serpentine start mean did worse than
//!   direct; IPOP rarely triggers within 1 000 evaluations.
//!
//! On two products it was not tuned on, the same comparison (mean over
//! seeds of the median of 8 runs' bests): fixture 03 (S-area objective),
//! 0.0491 direct against 0.0447 coarse-to-fine over 8 seeds; fixture 05
//! (tolerance band; no run converges either way), 0.621 against 0.591
//! over 6 seeds.
//!
//! Why the coarse phase starts from a tour of the cooling surface
//! ([`Strategy::TOUR`], the default since issue 15): from the window centre
//! most runs on a product that is not a blob around the centre settle next
//! to their start. On sample C (a U) 7, 6 and 3 of 16 runs converged at
//! seeds 0, 1, 2; on sample B, 9 of 16 runs ended as a disc at the centre
//! (objective 0.095 against 0.03 for a good run). From a tour (release
//! build, defaults 16 × 1 000, seeds 0, 1, 2; medians of the runs' bests):
//! - C: 16/16 converged at every seed (median 0.066, 0.064, 0.065, against
//!   0.320, 0.262, 0.407 from the centre); B: median 0.044, 0.042, 0.044
//!   (against 0.095); G: 0.051, 0.052, 0.049 (against 0.098, 0.070, 0.068);
//!   A, E, F a little lower; D 0.757–0.764 against 0.766–0.774. Every run
//!   of every sample converged.
//! - σ0 of the tour start, on B (seeds 0, 1), C (seed 1) and an unseen
//!   frame: 0.03, 0.05, 0.08 and 0.1 gave B medians of 0.042–0.044,
//!   0.044/0.042, 0.047/0.048, 0.047/0.045; 0.05 converged the most frame
//!   runs (5/8, against 2–3/8). The choice is not sharp below 0.08; with
//!   1/6 half of B's runs still fell into the disc.
//! - At Optuna's budget (8 × 1 000, `K` 5..10), medians at seeds 0, 1, 2:
//!   the serpentine fixture 0.049, 0.057, 0.053 (coarse-to-fine from the
//!   centre 0.062, 0.061, 0.064; Optuna's CmaEsSampler on this model
//!   0.086). On an unseen T-shaped pad the tour did worse than
//!   coarse-to-fine at two seeds of three (0.134, 0.126 against 0.097,
//!   0.099; Optuna 0.141): the start is not better everywhere.
//!
//! Why the default's first phase is 35 % of the budget, scored on cells
//! twice as wide ([`coarse_model`], since issue 15's speed figure): a
//! coarse evaluation of sample B costs 323 µs against 1 353 µs, and the
//! first phase only has to find the shape of the stroke. Release build,
//! 16 × 1 000, seeds 0, 1, 2, medians of the runs' bests (the tour start
//! scored on the product's model with half the budget coarse, against this):
//! - A 0.049, 0.045, 0.047 against 0.042, 0.044, 0.042; B 0.044, 0.042,
//!   0.044 against 0.041, 0.042, 0.042; C 0.066, 0.064, 0.065 against
//!   0.062 at every seed; D 0.757, 0.761, 0.764 against 0.759, 0.751,
//!   0.752; F 0.040 against 0.039, 0.039, 0.037; G 0.051, 0.052 against
//!   0.045, 0.046; an unseen frame 0.456, 0.452, 0.441 against 0.431,
//!   0.419, 0.410; an unseen T pad 0.140, 0.137, 0.141 against 0.135,
//!   0.138, 0.139. Every run of every one converged, either way.
//! - B's wall time 13.7 s (12.4 s quiet) against 8.37 s quiet (8.4–10.1 s
//!   with the machine shared); `optimize --machine linuxcnc-analog` 10.5 s.
//! - The 35 % matters more than the cells: on the product's model it gave
//!   A and B medians within 0.002 of these; with half the budget on the
//!   coarse cells the medians were as before and the best runs up to 10 %
//!   worse; σ = 0.05 after the coarse phase was worse on both.
//!
//! `--strategy direct` is the paper's set-up; `--strategy coarse-to-fine`
//! the default before the tour, and the study's.

use super::finalists::Finalists;
use super::{
    BestPath, Problem, Progress, RunResult, RunsConfig, RunsError, Start, Strategy, run_seed,
};
use crate::geom::Point;
use crate::model::{Evaluation, Model, Workspace};
use crate::optimize::cmaes::{CmaesConfig, Minimized, minimize_batch};
use crate::optimize::machine::MachineScore;
use crate::optimize::search::{SearchSpace, subdivide};
use crate::optimize::skeleton::arms_walk;
use crate::optimize::start::tour;
use crate::path::Path;
use rayon::prelude::*;
use std::sync::Mutex;

/// Evaluates candidates of one run and keeps its best path.
struct Evaluator<'a> {
    problem: &'a Problem<'a>,
    /// Workspaces for the candidates of a generation, which are evaluated
    /// in parallel (see [`Evaluator::score_all`]).
    spare: Mutex<Vec<Workspace>>,
    best: Option<BestPath>,
    /// The run's best few distinct paths, best first: the candidates that
    /// the delivered-path selection scores under both models
    /// (`super::finalists`).
    finalists: Finalists,
    not_settled: usize,
    progress: &'a Progress,
}

impl<'a> Evaluator<'a> {
    fn new(problem: &'a Problem<'a>, progress: &'a Progress) -> Self {
        Evaluator {
            problem,
            spare: Mutex::new(vec![problem.model.workspace()]),
            best: None,
            finalists: Finalists::default(),
            not_settled: 0,
            progress,
        }
    }

    /// Scores `K`-segment strokes given as their free coordinates in
    /// `space`; a squeeze that does not settle scores `+inf` and is counted.
    ///
    /// The strokes are evaluated in parallel, so that a core whose runs are
    /// done helps with the last runs' generations; an evaluation depends on
    /// its path alone, whatever workspace it uses. The best path is then
    /// kept in candidate order, as one at a time would.
    fn score_all(&mut self, space: &SearchSpace, strokes: Vec<Vec<f64>>) -> Vec<f64> {
        let problem = self.problem;
        let spare = &self.spare;
        type Scored = (Vec<f64>, Path, Option<(Evaluation, Option<MachineScore>)>);
        let scored: Vec<Scored> = strokes
            .into_par_iter()
            .with_max_len(1)
            .map(|x| {
                let path = space.path(&x);
                let taken = spare.lock().ok().and_then(|mut s| s.pop());
                let mut ws = taken.unwrap_or_else(|| problem.model.workspace());
                let evaluation = problem.evaluate(&path, &mut ws);
                if let Ok(mut s) = spare.lock() {
                    s.push(ws);
                }
                (x, path, evaluation)
            })
            .collect();
        let mut values = Vec::with_capacity(scored.len());
        for (x, path, evaluation) in scored {
            let Some((evaluation, machine)) = evaluation else {
                self.not_settled += 1;
                values.push(f64::INFINITY);
                continue;
            };
            let value = evaluation.objective;
            // Strictly lower, in evaluation order: the CMA-ES driver's rule.
            // A path that lays nothing keeps the objective the model gives
            // it (all of the amount lost: cover_over = 1), but it is never
            // a best path.
            if path.lays_nothing() {
                values.push(value);
                continue;
            }
            let candidate = BestPath {
                x,
                path,
                evaluation,
                machine,
            };
            self.finalists.offer(&candidate);
            if self
                .best
                .as_ref()
                .is_none_or(|b| value < b.evaluation.objective)
            {
                self.best = Some(candidate);
            }
            values.push(value);
        }
        values
    }

    fn best_value(&self) -> f64 {
        self.best
            .as_ref()
            .map_or(f64::INFINITY, |b| b.evaluation.objective)
    }

    /// One CMA-ES phase over `searched` coordinates; `to_stroke` turns a
    /// searched candidate into the free coordinates of the `K`-stroke.
    fn phase(
        &mut self,
        cmaes: &CmaesConfig,
        budget: usize,
        config: &RunsConfig,
        space: &SearchSpace,
        to_stroke: impl Fn(&[f64]) -> Vec<f64>,
    ) -> Result<Minimized, RunsError> {
        let minimized = minimize_batch(
            |candidates| {
                let strokes = candidates.iter().map(|c| to_stroke(c)).collect();
                let values = self.score_all(space, strokes);
                self.progress.record(values.len(), self.best_value());
                values
            },
            cmaes,
            budget,
            config.restarts,
        )?;
        Ok(minimized)
    }
}

/// Cells of the coarse model along each side, at the least: a coarser grid
/// than this would not resolve a product's shape.
const COARSE_MIN_CELLS: usize = 8;

/// The model the first phase of `strategy` scores on, when it is not the
/// product's own: `model` on cells `coarse_cells` times as wide, if that
/// grid still has [`COARSE_MIN_CELLS`] along each side.
pub fn coarse_model(model: &Model, strategy: Strategy) -> Option<Model> {
    let Strategy::CoarseToFine { coarse_cells, .. } = strategy else {
        return None;
    };
    let g = model.grid;
    (coarse_cells > 1
        && g.nx.div_ceil(coarse_cells) >= COARSE_MIN_CELLS
        && g.ny.div_ceil(coarse_cells) >= COARSE_MIN_CELLS)
        .then(|| model.coarsened(coarse_cells))
}

/// The walk a run on a surface with arms (an E, a comb) starts from, with
/// its σ0 (`super::super::skeleton`): under the tour start only, on a
/// window without fixed points or given strokes. Found once for all runs.
pub fn arms_start(problem: &Problem, strategy: Strategy) -> Option<(Vec<Point>, f64)> {
    match strategy {
        Strategy::CoarseToFine {
            start: Start::Tour { sigma0 },
            ..
        } if problem.from.is_none() && problem.start.is_none() && problem.end.is_none() => {
            arms_walk(problem.model, problem.window).map(|walk| (walk, sigma0))
        }
        _ => None,
    }
}

/// Run `i` of `config` on `problem`; `coarse_model` is [`coarse_model`] and
/// `arms` is [`arms_start`] of the problem and `config.strategy`, built
/// once for all runs.
pub fn run_one(
    problem: &Problem,
    config: &RunsConfig,
    i: usize,
    progress: &Progress,
    coarse_model: Option<&Model>,
    arms: Option<&(Vec<Point>, f64)>,
) -> Result<RunResult, RunsError> {
    // A surface with arms: the run starts from the walk along them, with at
    // least its segments.
    let segments = config
        .segments
        .for_run(i)
        .max(arms.map_or(0, |(w, _)| w.len() - 1));
    let space = problem.space(segments)?;
    let seed = run_seed(config.seed, i);
    let mut evaluator = Evaluator::new(problem, progress);
    let cmaes = |mean0: Vec<f64>, sigma0: f64, seed: u64| CmaesConfig {
        mean0,
        sigma0,
        population: config.population,
        bounds: Some((0.0, 1.0)),
        seed,
    };
    let budget = config.evaluations;
    let coarse_segments = segments.div_ceil(2);
    let (history, restarts) = match (config.strategy, problem.from, arms) {
        // One phase on the product's model from the walk, cut into K
        // segments: halving them, as the coarse phase does, would lose arms.
        (_, _, Some((walk, sigma0))) => {
            let mean0 = space.encode(&subdivide(walk, segments));
            let only =
                evaluator.phase(&cmaes(mean0, *sigma0, seed), budget, config, &space, |x| {
                    x.to_vec()
                })?;
            (only.best_so_far, only.restarts)
        }
        (Strategy::FromPath { sigma0 }, Some(from), _) => {
            // The given strokes first, so that no run ends worse than them.
            let cut: Vec<Vec<_>> = from
                .iter()
                .zip(space.stroke_segments())
                .map(|(stroke, k)| subdivide(stroke, k))
                .collect();
            let mean0 = space.encode_strokes(&cut);
            let mut history = evaluator.score_all(&space, vec![mean0.clone()]);
            progress.record(1, evaluator.best_value());
            let so_far = history[0];
            let mut restarts = 0;
            if budget > 1 {
                let rest = evaluator.phase(
                    &cmaes(mean0, sigma0, seed),
                    budget - 1,
                    config,
                    &space,
                    |x| x.to_vec(),
                )?;
                history.extend(rest.best_so_far.iter().map(|v| v.min(so_far)));
                restarts = rest.restarts;
            }
            (history, restarts)
        }
        (
            Strategy::CoarseToFine {
                coarse_share,
                refine_sigma,
                start,
                ..
            },
            _,
            _,
        ) if coarse_segments < segments
            && (1..budget).contains(&((coarse_share * budget as f64) as usize)) =>
        {
            let coarse_budget = (coarse_share * budget as f64) as usize;
            let coarse = problem.space(coarse_segments)?;
            let to_fine = |c: &[f64]| space.encode(&subdivide(&coarse.points(c), segments));
            let tour = match start {
                Start::Centre => None,
                // Its own stream: the clusters do not shift the CMA-ES's.
                Start::Tour { sigma0 } => {
                    tour(problem.model, &coarse, run_seed(seed, 2)).map(|mean0| (mean0, sigma0))
                }
            };
            let (mean0, sigma0) = tour.unwrap_or_else(|| (coarse.centre(), config.sigma0));
            let first_cmaes = cmaes(mean0, sigma0, seed);
            let first = match coarse_model {
                None => evaluator.phase(&first_cmaes, coarse_budget, config, &space, to_fine)?,
                // On the coarse model (planned on the machine too, with
                // one): its values rank its own candidates only, and none of
                // them is a best path of the run.
                Some(model) => {
                    let coarse_problem = Problem {
                        model,
                        ..problem.clone()
                    };
                    let mut on_coarse = Evaluator::new(&coarse_problem, progress);
                    let first =
                        on_coarse.phase(&first_cmaes, coarse_budget, config, &space, to_fine)?;
                    evaluator.not_settled += on_coarse.not_settled;
                    first
                }
            };
            let from = to_fine(&first.best_x);
            let mut history = first.best_so_far;
            if coarse_model.is_some() {
                // The history is the best on the product's model so far:
                // none during the first phase. The second phase starts by
                // scoring its mean on the product's model, so that the run's
                // best is never worse than the first phase's result there.
                history.fill(f64::INFINITY);
                history.push(evaluator.score_all(&space, vec![from.clone()])[0]);
                progress.record(1, evaluator.best_value());
            }
            let so_far = history.last().copied().unwrap_or(f64::INFINITY);
            let mut restarts = first.restarts;
            let rest = budget - history.len();
            if rest > 0 {
                // The second phase's stream: the same mixing, one level down.
                let second = evaluator.phase(
                    &cmaes(from, refine_sigma, run_seed(seed, 1)),
                    rest,
                    config,
                    &space,
                    |x| x.to_vec(),
                )?;
                history.extend(second.best_so_far.iter().map(|v| v.min(so_far)));
                restarts += second.restarts;
            }
            (history, restarts)
        }
        _ => {
            let only = evaluator.phase(
                &cmaes(space.centre(), config.sigma0, seed),
                budget,
                config,
                &space,
                |x| x.to_vec(),
            )?;
            (only.best_so_far, only.restarts)
        }
    };
    Ok(RunResult {
        run: i,
        seed,
        segments,
        arms_walk: arms.is_some(),
        evaluations: history.len(),
        not_settled: evaluator.not_settled,
        restarts,
        best: evaluator.best,
        finalists: evaluator.finalists.into_paths(),
        history,
    })
}
