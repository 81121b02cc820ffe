//! The delivered path (`docs/optimizer.md`, "Paths that hold under
//! physics"): the runs search with the heuristic model, which is fast, but
//! what goes to the line must hold under the Hele-Shaw model too.
//!
//! 1. Every run's finalists (its best few distinct paths,
//!    [`super::runs::finalists`]) are scored under both models. A path's
//!    robust score is `R = max(L_heuristic, L_hele-shaw)`; it is *usable*
//!    when it is converged (`docs/model.md §5`) under both, and with a
//!    machine when the machine can run it (`L_machine = 0`).
//! 2. The usable candidate of least `R` is selected (ties: the earlier run,
//!    then the better heuristic rank).
//! 3. A polish, one CMA-ES with a small step from the selected path over
//!    [`POLISH_SHARE`] of the runs' budget, scores `R` directly (an unusable
//!    candidate scores `R + UNUSABLE`); its best is delivered only if it is
//!    lower than the selected path's score, so the polish never makes the
//!    result worse. A candidate whose heuristic score alone is no better
//!    than the best so far cannot win (`R ≥ L_heuristic`): it skips the
//!    Hele-Shaw squeeze and is ranked by that lower bound.
//! 4. If no candidate is usable, the one of least `R` is delivered, with
//!    the model that refuses it and why.
//!
//! Everything here is a function of the runs and the seed: the candidates
//! are scored in parallel and gathered in order, and the polish has a
//! stream of its own.

use rayon::prelude::*;
use std::sync::Mutex;

use super::cmaes::{CmaesConfig, Restarts, minimize_batch};
use super::machine::MachineScore;
use super::runs::{BestPath, Problem, Progress, Runs, RunsConfig, RunsError, run_seed};
use crate::model::{Evaluation, Metrics, Model, Workspace, crosscheck};

/// The share of the runs' evaluation budget that the polish spends, in
/// robust evaluations (each scores a path under both models).
pub const POLISH_SHARE: f64 = 0.05;

/// The polish's start step size, in normalised window units: a short
/// search around the selected path, not a new one.
pub const POLISH_SIGMA: f64 = 0.02;

/// Added to the robust score of a candidate that is not usable, so that
/// the polish prefers any usable path to an unusable one.
pub const UNUSABLE: f64 = 10.0;

/// How the result of a set of runs is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// The spec's rule on the heuristic alone (the paper's set-up): the
    /// lowest objective among converged runs.
    Heuristic,
    /// The delivered path of this module; `polish_share` of the budget is
    /// spent on the polish (0: none).
    Robust { polish_share: f64 },
}

impl Selection {
    /// The default of `timplan optimize`.
    pub const ROBUST: Selection = Selection::Robust {
        polish_share: POLISH_SHARE,
    };
}

/// One path scored under both models.
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    /// The run it came from.
    pub run: usize,
    /// Its place among the run's finalists (0: the run's best); `None` for
    /// the polish's result.
    pub place: Option<usize>,
    /// The path with its heuristic evaluation (as the machine lays it,
    /// with one; the objective then includes `w_machine · L_machine`).
    pub best: BestPath,
    /// The same path under the Hele-Shaw model (likewise).
    pub hele_shaw: Evaluation,
    /// `max(L_heuristic, L_hele-shaw)`.
    pub r: f64,
    pub usable: bool,
}

impl Judged {
    /// What keeps this path from being usable, in words: the model that
    /// refuses it and why (empty when it is usable).
    pub fn refusals(&self) -> Vec<String> {
        let mut why = Vec::new();
        for (name, m) in [
            ("heuristic", &self.best.evaluation.metrics),
            ("Hele-Shaw", &self.hele_shaw.metrics),
        ] {
            let reasons = unconverged_reasons(m);
            if !reasons.is_empty() {
                why.push(format!("the {name} model: {}", reasons.join(", ")));
            }
        }
        if let Some(m) = &self.best.machine
            && !m.cost.is_free()
        {
            why.push(format!(
                "the machine: {}",
                m.cost.failed_checks().join(", ")
            ));
        }
        why
    }

    /// The score the polish minimizes.
    fn polish_score(&self) -> f64 {
        if self.usable {
            self.r
        } else {
            self.r + UNUSABLE
        }
    }
}

/// Why metrics are not converged (`docs/model.md §5`), each with its
/// number and the limit; the floors missed (§4.5) as a count, since the
/// metrics do not name regions.
pub fn unconverged_reasons(m: &Metrics) -> Vec<String> {
    let mut why = limit_reasons(m);
    if m.floors_missed > 0 {
        why.push(match m.floors_missed {
            1 => "a cooling region below its floor (min_coverage)".to_string(),
            n => format!("{n} cooling regions below their floors (min_coverage)"),
        });
    }
    why
}

/// The limits of `docs/model.md §5` that `m` breaks, each with its number
/// and the limit (the floors of §4.5 left out).
pub fn limit_reasons(m: &Metrics) -> Vec<String> {
    use crate::model::{
        COVERAGE_MIN as MIN_COVERAGE, TABOO_MAX as MAX_TABOO, VOID_MAX as MAX_VOID,
    };
    let mut why = Vec::new();
    if m.coverage < MIN_COVERAGE {
        why.push(format!(
            "coverage {:.2} % < {:.0} %",
            100.0 * m.coverage,
            100.0 * MIN_COVERAGE
        ));
    }
    if m.taboo > MAX_TABOO {
        why.push(format!(
            "taboo {:.2} % > {:.0} %",
            100.0 * m.taboo,
            100.0 * MAX_TABOO
        ));
    }
    if m.void > MAX_VOID {
        why.push(format!(
            "voids {:.2} % > {:.0} %",
            100.0 * m.void,
            100.0 * MAX_VOID
        ));
    }
    why
}

/// A polish candidate: scored under both models, or only bounded below by
/// its heuristic score (which cannot win: see [`Judge::evaluate_x`]). The
/// CMA-ES ranks a bounded candidate by its bound: it is at least that bad.
enum Polished {
    Judged(Box<Judged>),
    Bounded(f64),
}

/// What the polish did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polish {
    /// Robust evaluations spent (0 when there was nothing to polish).
    pub evaluations: usize,
    /// Of those, how many went through the Hele-Shaw squeeze (the rest
    /// were bounded by their heuristic score alone).
    pub hele_shaw_evaluations: usize,
    /// The share of the runs' budget it was given.
    pub share: f64,
    /// The selected path's score, and the delivered one's.
    pub from: f64,
    pub to: f64,
}

impl Polish {
    pub fn improved(&self) -> bool {
        self.to < self.from
    }
}

/// The delivered path of a set of runs, and how it was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Delivered {
    pub judged: Judged,
    /// Candidates scored under both models, and how many were usable.
    pub candidates: usize,
    pub usable_candidates: usize,
    /// What the heuristic selection alone would have delivered (the spec's
    /// rule): its path under both models.
    pub heuristic_choice: Option<Judged>,
    /// The heuristic selection's run and verdict, to undo the delivery
    /// ([`Runs::undeliver`]).
    pub heuristic_run: usize,
    pub heuristic_converged: bool,
    pub polish: Polish,
    /// For a product optimized in parts: this part's other choices, best
    /// first by (usable, `R`), the heuristic's choice among them, so that
    /// the join can be chosen on the whole product
    /// (`super::split::join_delivered`). At most [`ALTERNATIVES`].
    pub alternatives: Vec<Judged>,
}

/// How many other choices a part offers its join.
pub const ALTERNATIVES: usize = 3;

impl Delivered {
    /// Whether the delivered path is usable under both models.
    pub fn usable(&self) -> bool {
        self.judged.usable
    }
}

/// Scores paths under both models, as [`Problem::evaluate`] does under the
/// heuristic: the Hele-Shaw model of the same masks, process and objective
/// ([`crosscheck::hele_shaw_of`]), as the machine lays the path when there
/// is one.
pub struct Judge<'a> {
    problem: &'a Problem<'a>,
    hele_shaw: Model,
    spare: Mutex<Vec<(Workspace, Workspace)>>,
}

impl<'a> Judge<'a> {
    pub fn new(problem: &'a Problem<'a>) -> Self {
        Judge {
            problem,
            hele_shaw: crosscheck::hele_shaw_of(problem.model),
            spare: Mutex::new(Vec::new()),
        }
    }

    /// `path` under the Hele-Shaw model (as the machine lays it, with one).
    fn hele_shaw(&self, best: &BestPath, ws: &mut Workspace) -> Option<Evaluation> {
        match (self.problem.machine, &best.machine) {
            (Some(machine), _) => machine
                .evaluate(&self.hele_shaw, &best.path, ws)
                .map(|(e, _)| e),
            (None, _) => self.hele_shaw.evaluate(&best.path, ws).ok(),
        }
    }

    fn judged(
        &self,
        run: usize,
        place: Option<usize>,
        best: BestPath,
        ws: &mut Workspace,
    ) -> Judged {
        let hele_shaw = self.hele_shaw(&best, ws);
        let h = best.evaluation;
        let (hele_shaw, r, usable) = match hele_shaw {
            Some(s) => (
                s,
                h.objective.max(s.objective),
                h.metrics.converged
                    && s.metrics.converged
                    && best.machine.as_ref().is_none_or(|m| m.cost.is_free()),
            ),
            // A squeeze that does not settle under Hele-Shaw: never usable.
            None => (
                Evaluation {
                    objective: f64::INFINITY,
                    ..h
                },
                f64::INFINITY,
                false,
            ),
        };
        Judged {
            run,
            place,
            best,
            hele_shaw,
            r,
            usable,
        }
    }

    /// Scores `items` (run, place, path) in parallel, in their order.
    fn judge_all(&self, items: Vec<(usize, Option<usize>, BestPath)>) -> Vec<Judged> {
        items
            .into_par_iter()
            .with_max_len(1)
            .map(|(run, place, best)| {
                let mut pair = self.take();
                let j = self.judged(run, place, best, &mut pair.1);
                self.give(pair);
                j
            })
            .collect()
    }

    /// A candidate `x` of `space` as a path, under both models; or, when
    /// its heuristic score alone already reaches `bound` (so that its `R`
    /// cannot beat a path of polish score `bound`), that score as a lower
    /// bound of its own, without the Hele-Shaw squeeze.
    fn evaluate_x(
        &self,
        space: &super::search::SearchSpace,
        run: usize,
        x: Vec<f64>,
        bound: f64,
    ) -> Option<Polished> {
        let path = space.path(&x);
        if path.lays_nothing() {
            return None;
        }
        let mut pair = self.take();
        let scored = self.problem.evaluate(&path, &mut pair.0);
        let polished = scored.map(
            |(evaluation, machine): (Evaluation, Option<MachineScore>)| {
                let lower = evaluation.objective
                    + if evaluation.metrics.converged {
                        0.0
                    } else {
                        UNUSABLE
                    };
                if lower >= bound {
                    return Polished::Bounded(lower);
                }
                Polished::Judged(Box::new(self.judged(
                    run,
                    None,
                    BestPath {
                        x,
                        path,
                        evaluation,
                        machine,
                    },
                    &mut pair.1,
                )))
            },
        );
        self.give(pair);
        polished
    }

    fn take(&self) -> (Workspace, Workspace) {
        self.spare
            .lock()
            .ok()
            .and_then(|mut s| s.pop())
            .unwrap_or_else(|| (self.problem.model.workspace(), self.hele_shaw.workspace()))
    }

    fn give(&self, pair: (Workspace, Workspace)) {
        if let Ok(mut s) = self.spare.lock() {
            s.push(pair);
        }
    }
}

/// Chooses the delivered path of `runs` (this module's steps 1–4) and
/// makes it the runs' result: `runs.delivered` holds it, `runs.best_run` is
/// the run it came from, and `runs.converged` says whether it is usable.
/// `runs` were made by [`super::runs::optimize`] of `problem` and `config`.
pub fn deliver(
    problem: &Problem,
    config: &RunsConfig,
    runs: &mut Runs,
    polish_share: f64,
    progress: &Progress,
) -> Result<(), RunsError> {
    let judge = Judge::new(problem);
    let mut items = Vec::new();
    for r in &runs.runs {
        for (place, f) in r.finalists.iter().enumerate() {
            items.push((r.run, Some(place), f.clone()));
        }
    }
    let (heuristic_run, heuristic_converged) = (runs.best_run, runs.converged);
    let judged = judge.judge_all(items);
    let candidates = judged.len();
    let usable_candidates = judged.iter().filter(|j| j.usable).count();
    let heuristic_choice = judged
        .iter()
        .find(|j| j.run == heuristic_run && j.place == Some(0))
        .cloned();
    // Least R among the usable, else among all (ties: the earlier item).
    let pick = |usable_only: bool| {
        judged
            .iter()
            .filter(|j| !usable_only || j.usable)
            .min_by(|a, b| a.r.total_cmp(&b.r))
    };
    let Some(selected) = pick(true).or_else(|| pick(false)).cloned() else {
        // No finalist at all (nothing settled): the heuristic selection stands.
        return Ok(());
    };
    let budget = (polish_share * (config.runs * config.evaluations) as f64).ceil() as usize;
    let from = selected.polish_score();
    let (delivered, spent, squeezed) = if budget > 0 {
        polish(&judge, config, runs, &selected, budget, progress)?
    } else {
        (selected, 0, 0)
    };
    let to = delivered.polish_score();
    let mut others: Vec<&Judged> = judged
        .iter()
        .filter(|j| j.best.path != delivered.best.path)
        .collect();
    others.sort_by(|a, b| b.usable.cmp(&a.usable).then(a.r.total_cmp(&b.r)));
    let mut alternatives: Vec<Judged> = others.into_iter().take(ALTERNATIVES).cloned().collect();
    if let Some(h) = &heuristic_choice
        && h.best.path != delivered.best.path
        && !alternatives.iter().any(|a| a.best.path == h.best.path)
    {
        alternatives.push(h.clone());
    }
    runs.best_run = delivered.run;
    runs.converged = delivered.usable;
    runs.delivered = Some(Box::new(Delivered {
        judged: delivered,
        candidates,
        usable_candidates,
        heuristic_choice,
        heuristic_run,
        heuristic_converged,
        alternatives,
        polish: Polish {
            evaluations: spent,
            hele_shaw_evaluations: squeezed,
            share: polish_share,
            from,
            to,
        },
    }));
    Ok(())
}

/// Step 3: a CMA-ES from `selected` in its run's search space, scoring the
/// polish score; returns the better of `selected` and its best, the
/// evaluations spent, and how many of them went through Hele-Shaw.
fn polish(
    judge: &Judge,
    config: &RunsConfig,
    runs: &Runs,
    selected: &Judged,
    budget: usize,
    progress: &Progress,
) -> Result<(Judged, usize, usize), RunsError> {
    let run = &runs.runs[selected.run];
    let space = judge.problem.space(run.segments)?;
    if selected.best.x.len() != space.dimension() {
        return Ok((selected.clone(), 0, 0));
    }
    let cmaes = CmaesConfig {
        mean0: selected.best.x.clone(),
        sigma0: POLISH_SIGMA,
        population: config.population,
        bounds: Some((0.0, 1.0)),
        // The run's stream, one level down again (phases use 1 and 2).
        seed: run_seed(run.seed, 3),
    };
    let best: Mutex<Option<Judged>> = Mutex::new(None);
    let (mut spent, mut squeezed) = (0, 0);
    minimize_batch(
        |candidates| {
            // The bound of a generation is the best score before it, so
            // that no number depends on the order the tasks finish in.
            let bound = best
                .lock()
                .expect("the polish's best")
                .as_ref()
                .map_or(selected.polish_score(), |k| {
                    k.polish_score().min(selected.polish_score())
                });
            let scored: Vec<Option<Polished>> = candidates
                .to_vec()
                .into_par_iter()
                .with_max_len(1)
                .map(|x| judge.evaluate_x(&space, selected.run, x, bound))
                .collect();
            spent += scored.len();
            let mut values = Vec::with_capacity(scored.len());
            let mut kept = best.lock().expect("the polish's best");
            for j in scored {
                let j = match j {
                    None => {
                        values.push(f64::INFINITY);
                        continue;
                    }
                    Some(Polished::Bounded(lower)) => {
                        values.push(lower);
                        continue;
                    }
                    Some(Polished::Judged(j)) => *j,
                };
                squeezed += 1;
                let v = j.polish_score();
                if kept.as_ref().is_none_or(|k| v < k.polish_score()) {
                    *kept = Some(j);
                }
                values.push(v);
            }
            progress.record_only(values.len());
            values
        },
        &cmaes,
        budget,
        Restarts::None,
    )?;
    let polished = best.into_inner().expect("the polish's best");
    Ok(match polished {
        Some(p) if p.polish_score() < selected.polish_score() => (p, spent, squeezed),
        _ => (selected.clone(), spent, squeezed),
    })
}
