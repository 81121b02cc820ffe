//! Machine-aware scoring (issue 14; `docs/programs.md`, "Dispenser kinds
//! and the as-run path": "`optimize --machine` scores every candidate by
//! them"): a candidate is planned as the machine will run it (feed, corners
//! rounded where they can be, the planned speed, `λ_k` per piece, the dwell
//! dots), the model evaluates that as-run path, and what the machine cannot
//! do enters as `w_machine · L_machine` (`machine::penalty`).
//!
//! Cost (issue 14 asks for at most 1.3× the plain evaluation; `timplan
//! bench --machine M`, CPU time, one thread, 2 000 evaluations, interleaved
//! with the plain one). The planning's amount search tries each feed on the
//! moves' volumes taken whole (`as_run::laid_mm3`) and lays the as-run path
//! piece by piece once, for the feed it keeps; keep-out skips a zone whose
//! box lies farther than any part of the move reaches. On fixture 02 and
//! sample B's best path that took the planning from 286–432 µs to 87–210 µs
//! a candidate on the three profiles measured before and after in one run
//! (linuxcnc-analog, linuxcnc-gantry, marlin-syringe), and the whole from
//! 1.30–1.46× the plain evaluation to 0.97–1.25×. On all nine shipped
//! profiles the planning is 89–162 µs (0.09–0.19× the plain evaluation) and
//! the whole 1.01–1.27×, except grbl-laser-pump (1.41× and 1.34×): there
//! the model itself works harder, since the as-run path (rounded corners,
//! a constant bead) seals voids that the polyline does not, and the plain
//! model on that as-run path costs 1.21× the polyline.

use crate::machine::as_run::RunSample;
use crate::machine::export::{ExportOptions, Planner};
use crate::machine::penalty::{MachineCost, machine_cost};
use crate::machine::{Profile, cycle::CycleTime, feed::Feed};
use crate::model::{Evaluation, Model, Workspace};
use crate::path::Path;
use crate::product::Product;

/// What a machine-aware evaluation adds to the model's.
#[derive(Debug, Clone, PartialEq)]
pub struct MachineScore {
    /// The model's objective `L` of the as-run path (the evaluation's
    /// `objective` adds `w_machine · L_machine` to it).
    pub model_objective: f64,
    pub cost: MachineCost,
    /// The as-run path the model scored, product coordinates.
    pub as_run: Path,
    /// The first stroke's feed (the path's when its strokes share one).
    pub feed: Feed,
    /// One per stroke: a path whose strokes lay their own amounts (the
    /// groups of `super::groups`) runs each at its own feed.
    pub feeds: Vec<Feed>,
    pub cycle: CycleTime,
    pub rounded_corners: usize,
}

impl MachineScore {
    /// Each stroke's F (mm/min) when the strokes run at feeds of their own
    /// (docs/programs.md, Dispenser kinds: per-stroke amounts); `None`
    /// when one feed runs the whole path.
    pub fn stroke_feeds_mm_per_min(&self) -> Option<Vec<f64>> {
        crate::machine::feed::per_stroke(&self.feeds)
            .then(|| self.feeds.iter().map(|f| f.feed_mm_per_min).collect())
    }

    /// The feed as the reports print it: `F1200`, or each stroke's,
    /// `F1200 / F850`.
    pub fn feed_text(&self) -> String {
        match self.stroke_feeds_mm_per_min() {
            Some(feeds) => feeds
                .iter()
                .map(|f| format!("F{f}"))
                .collect::<Vec<_>>()
                .join(" / "),
            None => format!("F{}", self.feed.feed_mm_per_min),
        }
    }
}

/// A product on a machine, as the optimizer scores it.
pub struct MachineAware<'a> {
    planner: Planner<'a>,
    amount_mm3: f64,
    w_machine: f64,
    max_cycle_time_s: Option<f64>,
}

/// What `optimize --machine` may fix beyond the profile.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MachineLimits {
    /// `--feed`, mm/min (analog and axis kinds).
    pub feed_mm_per_min: Option<f64>,
    /// `--max-cycle-time`, s.
    pub max_cycle_time_s: Option<f64>,
}

impl<'a> MachineAware<'a> {
    /// `amount_mm3`: what every candidate lays (the model's default
    /// amount of the product).
    pub fn new(
        product: &'a Product,
        profile: &'a Profile,
        amount_mm3: f64,
        limits: MachineLimits,
    ) -> Self {
        MachineAware {
            planner: Planner::new(product, profile, Self::export_options(limits)),
            amount_mm3,
            w_machine: product.objective.w_machine,
            max_cycle_time_s: limits.max_cycle_time_s,
        }
    }

    /// The export options the optimizer plans with, and the program is
    /// written with: corners rounded wherever they can be.
    pub fn export_options(limits: MachineLimits) -> ExportOptions {
        ExportOptions {
            round_corners: true,
            feed_mm_per_min: limits.feed_mm_per_min,
            max_cycle_time_s: limits.max_cycle_time_s,
            ..ExportOptions::default()
        }
    }

    pub fn profile(&self) -> &Profile {
        self.planner.profile
    }

    pub fn amount_mm3(&self) -> f64 {
        self.amount_mm3
    }

    /// The model's evaluation of `path` as the machine lays it, its
    /// objective `L + w_machine · L_machine`; `None` when the machine
    /// cannot plan the path at all or its squeeze does not settle.
    pub fn evaluate(
        &self,
        model: &Model,
        path: &Path,
        ws: &mut Workspace,
    ) -> Option<(Evaluation, MachineScore)> {
        let plan = self.planner.plan_moves(path, self.amount_mm3).ok()?;
        let measured = self.planner.measure(&plan, self.amount_mm3);
        let cost = machine_cost(&plan, &measured, self.profile(), self.max_cycle_time_s);
        let mut evaluation = model.evaluate(&plan.as_run.path, ws).ok()?;
        let model_objective = evaluation.objective;
        let feed = plan.feed();
        evaluation.objective = model_objective + self.w_machine * cost.total;
        Some((
            evaluation,
            MachineScore {
                model_objective,
                cost,
                as_run: plan.as_run.path,
                feed,
                feeds: plan.feeds,
                cycle: measured.cycle,
                rounded_corners: plan.rounded.len(),
            },
        ))
    }

    /// The pieces of `path`'s as-run path with their planned speeds, for
    /// the report: made once for the selected path, never per evaluation.
    /// `None` when the machine cannot plan the path.
    pub fn speed_profile(&self, path: &Path) -> Option<Vec<RunSample>> {
        let plan = self.planner.plan_moves(path, self.amount_mm3).ok()?;
        self.planner.speed_profile(&plan).ok()
    }
}

impl std::fmt::Debug for MachineAware<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MachineAware")
            .field("machine", &self.planner.profile.name)
            .field("amount_mm3", &self.amount_mm3)
            .field("w_machine", &self.w_machine)
            .field("max_cycle_time_s", &self.max_cycle_time_s)
            .finish()
    }
}
