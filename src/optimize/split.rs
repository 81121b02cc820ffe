//! Split products (`docs/optimizer.md`, "Split products"): each sub-area
//! is optimized as a product of its own, with its fixed points (a fixed
//! start or end, stitch points) not searched; the best sub-paths are joined
//! in order through the stitch points into one stroke, which is then
//! evaluated on the whole product with the whole product's amount (so `λ`
//! is recomputed for the joined length).
//!
//! A product whose cooling surface falls into separate groups is optimized
//! in parts the same way (`super::groups`), only joined differently; the
//! parts, their runs and the result ([`SubArea`], [`SplitResult`]) are this
//! module's for both.
//!
//! The rules of the `[[split]]` tables (windows that do not overlap, a
//! stitch point that is one point) are checked when the product is read
//! (`crate::product`); here they are relied on.

use super::machine::{MachineAware, MachineLimits, MachineScore};
use super::runs::{BestPath, Problem, Progress, Runs, RunsConfig, RunsError, optimize};
use crate::geom::{Point, dist};
use crate::machine::Profile;
use crate::model::{Evaluation, Model, ModelOptions, NotSettled};
use crate::path::{Path, Stroke};
use crate::product::{CoolingGroup, Product, ProductError, STITCH_TOL_MM, Split};

/// Why a product could not be optimized in parts.
#[derive(Debug, thiserror::Error)]
pub enum SplitError {
    #[error("the product has no [[split]] tables; optimize it as one area")]
    NotSplit,
    #[error(transparent)]
    Product(#[from] ProductError),
    /// `part` is `split[i]` or `group[i]`.
    #[error("{part}: {source}")]
    Runs {
        part: String,
        #[source]
        source: RunsError,
    },
    #[error("the joined path, evaluated on the whole product: {0}")]
    Joined(NotSettled),
    #[error(
        "the joined path cannot be planned on the machine, or its as-run squeeze does not settle"
    )]
    JoinedOnMachine,
    /// `part` is `split[i]` or `group[i]`.
    #[error("{part}, scoring a run's best path: {source}")]
    Scored {
        part: String,
        #[source]
        source: NotSettled,
    },
}

/// One part of the product optimized on its own (a sub-area, or a group
/// of cooling regions: `super::groups`) and its runs; paths in the part's
/// own coordinates.
#[derive(Debug, Clone)]
pub struct SubArea {
    pub index: usize,
    pub product: Product,
    /// The window in product coordinates.
    pub window: [f64; 4],
    /// The window's lower-left corner in product coordinates: a sub-product
    /// point plus `origin` is a product point.
    pub origin: Point,
    pub runs: Runs,
}

/// How the parts' best paths became one path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joined {
    /// One stroke through the stitch points (`[[split]]` tables).
    Stitched,
    /// One stroke per group, in a travel order, the nozzle off between them
    /// (`super::groups`).
    Travel,
}

/// The parts and their joined path.
#[derive(Debug, Clone)]
pub struct SplitResult {
    pub areas: Vec<SubArea>,
    pub joined: Joined,
    /// With [`Joined::Travel`], the group of each part (in part order);
    /// empty for a split product.
    pub groups: Vec<CoolingGroup>,
    /// In product coordinates: one stroke through every stitch point, or
    /// one stroke per group in travel order.
    pub path: Path,
    /// The joined path on the whole product, with its default amount (as
    /// the machine lays it, with a machine).
    pub evaluation: Evaluation,
    /// With a machine: what it made of the joined path.
    pub machine: Option<MachineScore>,
    /// With the robust selection: the joined path's `R` on the whole
    /// product and whether it is usable there, and the same for the join
    /// of the parts' heuristic choices when the delivered parts were
    /// compared with it ([`join_delivered`]).
    pub whole: Option<WholeVerdict>,
}

/// The delivered join against the heuristic one, on the whole product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WholeVerdict {
    /// `(R, usable)` of the join delivered.
    pub delivered: (f64, bool),
    /// `(R, usable)` of the parts' own delivered paths joined, before the
    /// join was chosen on the whole product.
    pub parts_alone: (f64, bool),
    /// `(R, usable)` of the parts' heuristic choices joined.
    pub heuristic: (f64, bool),
    /// Whether every part's own delivered path was kept.
    pub delivered_kept: bool,
    /// Joins scored on the whole product.
    pub joins_tried: usize,
}

impl Joined {
    /// What the parts are called: `split` or `group`.
    pub fn table(self) -> &'static str {
        match self {
            Joined::Stitched => "split",
            Joined::Travel => "group",
        }
    }
}

impl SplitResult {
    /// How outputs name part `i`: `split[i]` or `group[i]`.
    pub fn label(&self, i: usize) -> String {
        format!("{}[{i}]", self.joined.table())
    }
}

/// Optimizes every sub-area of `product` with `config` (the same seed for
/// each: their problems differ), one after the other, each over the thread
/// pool, and joins the best sub-paths.
pub fn optimize_split(
    product: &Product,
    options: ModelOptions,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<SplitResult, SplitError> {
    if product.splits.is_empty() {
        return Err(SplitError::NotSplit);
    }
    let mut areas = Vec::with_capacity(product.splits.len());
    for (index, split) in product.splits.iter().enumerate() {
        let (sub, origin) = product.sub_product(index)?;
        let local = |p: Point| [p[0] - origin[0], p[1] - origin[1]];
        let fixed = (split.start.map(local), split.end.map(local));
        areas.push(optimize_area(
            (index, Joined::Stitched),
            (sub, origin, split.window),
            fixed,
            options,
            (config, threads, progress),
            machine,
        )?);
    }
    let (path, evaluation, machine, whole) =
        join_delivered(product, options, Joined::Stitched, &mut areas, machine)?;
    Ok(SplitResult {
        areas,
        joined: Joined::Stitched,
        groups: Vec::new(),
        path,
        evaluation,
        machine,
        whole,
    })
}

impl SplitResult {
    /// Selects again in every part, among its first `top` runs, by
    /// `score(part, best path)` (lowest wins; see `Runs::reselect`), and
    /// joins the chosen paths anew as they were joined (on `machine`, as
    /// they were optimized). Each part is scored on its own, as it was
    /// optimized. Returns each part's `(run, score)` scored.
    pub fn reselect(
        &mut self,
        product: &Product,
        options: ModelOptions,
        top: usize,
        machine: Option<(&Profile, MachineLimits)>,
        mut score: impl FnMut(usize, &BestPath) -> Result<f64, NotSettled>,
    ) -> Result<Vec<Vec<(usize, f64)>>, SplitError> {
        let mut scored = Vec::with_capacity(self.areas.len());
        for area in &mut self.areas {
            let index = area.index;
            let list = area.runs.reselect(top, |best| score(index, best));
            scored.push(list.map_err(|source| SplitError::Scored {
                part: format!("{}[{index}]", self.joined.table()),
                source,
            })?);
        }
        (self.path, self.evaluation, self.machine) =
            join_parts(product, options, self.joined, &self.areas, machine)?;
        self.whole = None;
        Ok(scored)
    }
}

/// The parts' results joined ([`join_parts`]); where the parts carry
/// delivered paths (`super::deliver`), the join is chosen on the whole
/// product, under both models: each part was judged on its own window,
/// which does not see what lies outside it (the other part's front that
/// meets its own at a stitch point, a taboo zone its squeezed-out paste
/// reaches), so the parts' delivered paths can do worse together than
/// other choices. Starting from the delivered paths, each part in turn
/// tries its alternatives (`Delivered::alternatives`, the heuristic's
/// choice among them) with the others fixed, keeping a change that is
/// better by (usable, `R`) on the whole product; two sweeps.
pub(super) fn join_delivered(
    product: &Product,
    options: ModelOptions,
    joined: Joined,
    areas: &mut [SubArea],
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<(Path, Evaluation, Option<MachineScore>, Option<WholeVerdict>), SplitError> {
    let (path, evaluation, score) = join_parts(product, options, joined, areas, machine)?;
    if areas.iter().all(|a| a.runs.delivered.is_none()) {
        return Ok((path, evaluation, score, None));
    }
    let whole = Model::new(product, options);
    let hele_shaw = crate::model::crosscheck::hele_shaw_of(&whole);
    // Choice 0 is the part's delivered path, k its alternative k − 1.
    let options_of = |a: &SubArea| {
        1 + a
            .runs
            .delivered
            .as_ref()
            .map_or(0, |d| d.alternatives.len())
    };
    let chosen = |choice: &[usize]| -> Vec<&BestPath> {
        areas
            .iter()
            .zip(choice)
            .map(|(a, &k)| match (k, &a.runs.delivered) {
                (k, Some(d)) if k > 0 => &d.alternatives[k - 1].best,
                _ => a.runs.best_path(),
            })
            .collect()
    };
    let mut choice = vec![0; areas.len()];
    let mut best = (path, evaluation, score);
    let mut best_r = whole_r(product, &hele_shaw, &best.0, &best.1, machine)?;
    let delivered = best_r;
    let better = |a: (f64, bool), b: (f64, bool)| (a.1 && !b.1) || (a.1 == b.1 && a.0 < b.0);
    let mut tried = 1;
    for _sweep in 0..2 {
        let mut changed = false;
        for i in 0..areas.len() {
            for k in 0..options_of(&areas[i]) {
                if k == choice[i] {
                    continue;
                }
                let mut trial = choice.clone();
                trial[i] = k;
                let picked = chosen(&trial);
                let joined_trial = join_picked(product, options, joined, areas, &picked, machine)?;
                let r = whole_r(
                    product,
                    &hele_shaw,
                    &joined_trial.0,
                    &joined_trial.1,
                    machine,
                )?;
                tried += 1;
                if better(r, best_r) {
                    (choice, best, best_r, changed) = (trial, joined_trial, r, true);
                }
            }
        }
        if !changed {
            break;
        }
    }
    // The heuristic choices joined, for the report.
    let heuristic_picked: Vec<&BestPath> = areas
        .iter()
        .map(|a| match &a.runs.delivered {
            Some(d) => a.runs.runs[d.heuristic_run]
                .best
                .as_ref()
                .expect("the heuristic's run has a best path"),
            None => a.runs.best_path(),
        })
        .collect();
    let h = join_picked(product, options, joined, areas, &heuristic_picked, machine)?;
    let heuristic = whole_r(product, &hele_shaw, &h.0, &h.1, machine)?;
    // The parts' results are the paths the join took.
    for (area, &k) in areas.iter_mut().zip(&choice) {
        if k == 0 {
            continue;
        }
        if let Some(d) = area.runs.delivered.as_mut() {
            let taken = d.alternatives.remove(k - 1);
            let old = std::mem::replace(&mut d.judged, taken);
            d.alternatives.insert(0, old);
            let (run, usable) = (d.judged.run, d.judged.usable);
            area.runs.best_run = run;
            area.runs.converged = usable;
        }
    }
    let (path, evaluation, score) = best;
    Ok((
        path,
        evaluation,
        score,
        Some(WholeVerdict {
            delivered: best_r,
            parts_alone: delivered,
            heuristic,
            delivered_kept: choice.iter().all(|&k| k == 0),
            joins_tried: tried,
        }),
    ))
}

/// `(R, usable)` of a joined path on the whole product: its heuristic
/// evaluation `e` (as the machine lays it, with one) beside the same under
/// the Hele-Shaw model `hele_shaw` of the whole product.
fn whole_r(
    product: &Product,
    hele_shaw: &Model,
    path: &Path,
    e: &Evaluation,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<(f64, bool), SplitError> {
    let (s, score) = evaluate_whole(product, hele_shaw, path, machine)?;
    let free = score.as_ref().is_none_or(|m| m.cost.is_free());
    Ok((
        e.objective.max(s.objective),
        e.metrics.converged && s.metrics.converged && free,
    ))
}

/// The parts' best paths joined as `joined` says (through the stitch
/// points, or in travel order with each group's own amount:
/// `super::groups::travel_path`), and the joined path evaluated on the
/// whole product with its default amount (as the machine lays it, with a
/// machine).
pub(super) fn join_parts(
    product: &Product,
    options: ModelOptions,
    joined: Joined,
    areas: &[SubArea],
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<(Path, Evaluation, Option<MachineScore>), SplitError> {
    let picked: Vec<&BestPath> = areas.iter().map(|a| a.runs.best_path()).collect();
    join_picked(product, options, joined, areas, &picked, machine)
}

/// [`join_parts`] of `picked[i]`, the path taken from part `i`.
fn join_picked(
    product: &Product,
    options: ModelOptions,
    joined: Joined,
    areas: &[SubArea],
    picked: &[&BestPath],
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<(Path, Evaluation, Option<MachineScore>), SplitError> {
    let whole = Model::new(product, options);
    let path = match joined {
        Joined::Stitched => {
            let strokes: Vec<Stroke> = areas
                .iter()
                .zip(&product.splits)
                .enumerate()
                .map(|(i, (area, split))| to_product(area, picked[i], split))
                .collect();
            Path::from_strokes(vec![join(strokes)])
        }
        Joined::Travel => super::groups::travel_path(&whole, areas, picked),
    };
    let (evaluation, machine) = evaluate_whole(product, &whole, &path, machine)?;
    Ok((path, evaluation, machine))
}

/// One part `(product, origin, window)` optimized as a product of its own,
/// with its fixed `(start, end)` in the part's coordinates. With a machine,
/// the part's stroke is planned on it on its own; the joined path is
/// planned and checked as one by [`evaluate_whole`].
pub(super) fn optimize_area(
    (index, joined): (usize, Joined),
    (product, origin, window): (Product, Point, [f64; 4]),
    (start, end): (Option<Point>, Option<Point>),
    options: ModelOptions,
    (config, threads, progress): (&RunsConfig, Option<usize>, &Progress),
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<SubArea, SplitError> {
    let model = Model::new(&product, options);
    let aware = machine.map(|(profile, limits)| {
        MachineAware::new(&product, profile, model.default_amount_mm3, limits)
    });
    let problem = Problem {
        model: &model,
        window: [0.0, 0.0, product.domain.width, product.domain.height],
        start,
        end,
        machine: aware.as_ref(),
        from: None,
    };
    let runs =
        optimize(&problem, config, threads, progress).map_err(|source| SplitError::Runs {
            part: format!("{}[{index}]", joined.table()),
            source,
        })?;
    Ok(SubArea {
        index,
        product,
        window,
        origin,
        runs,
    })
}

/// The joined path on the whole product's model; with a machine, as the
/// machine lays it: a travel-joined path carries each group's own amount
/// per stroke, and the machine runs each stroke at its own feed laying
/// that amount (docs/programs.md, Dispenser kinds: per-stroke amounts), as
/// each group was scored on its own.
pub(super) fn evaluate_whole(
    product: &Product,
    whole: &Model,
    path: &Path,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<(Evaluation, Option<MachineScore>), SplitError> {
    let mut ws = whole.workspace();
    match machine {
        None => Ok((
            whole.evaluate(path, &mut ws).map_err(SplitError::Joined)?,
            None,
        )),
        Some((profile, limits)) => {
            let aware = MachineAware::new(product, profile, whole.default_amount_mm3, limits);
            let (e, m) = aware
                .evaluate(whole, path, &mut ws)
                .ok_or(SplitError::JoinedOnMachine)?;
            Ok((e, Some(m)))
        }
    }
}

/// The best sub-path of `area` in product coordinates. Its fixed points are
/// the split's own, bit for bit: shifting there and back could move a
/// stitch point by a rounding error.
fn to_product(area: &SubArea, best: &BestPath, split: &Split) -> Stroke {
    let origin = area.origin;
    let best = &best.path;
    let mut stroke: Stroke = best.strokes[0]
        .iter()
        .map(|p| [p[0] + origin[0], p[1] + origin[1]])
        .collect();
    if let (Some(start), Some(first)) = (split.start, stroke.first_mut()) {
        *first = start;
    }
    if let (Some(end), Some(last)) = (split.end, stroke.last_mut()) {
        *last = end;
    }
    stroke
}

/// The sub-strokes in order as one stroke: where one ends at the stitch
/// point the next starts from, the point is kept once (the earlier
/// sub-area's copy); between sub-areas without a stitch point the stroke
/// runs straight from one's last point to the next one's first.
pub fn join(strokes: Vec<Stroke>) -> Stroke {
    let mut joined: Stroke = Vec::new();
    for stroke in strokes {
        let mut points = stroke.into_iter();
        if let (Some(&last), Some(first)) = (joined.last(), points.as_slice().first())
            && dist(last, *first) <= STITCH_TOL_MM
        {
            points.next();
        }
        joined.extend(points);
    }
    joined
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stitch_point_is_kept_once_and_other_joins_are_straight() {
        let joined = join(vec![
            vec![[0.0, 0.0], [5.0, 5.0]],
            vec![[5.0, 5.0 + 1e-10], [9.0, 1.0]],
            vec![[12.0, 0.0], [14.0, 3.0]],
        ]);
        assert_eq!(
            joined,
            vec![[0.0, 0.0], [5.0, 5.0], [9.0, 1.0], [12.0, 0.0], [14.0, 3.0]]
        );
    }
}
