//! The process model (`docs/model.md`, model version 2): a path is laid on
//! the product's grid (deposit, §2), squeezed through the gap schedule (§3)
//! and scored (§4, §5).
//!
//! [`Model`] holds what depends only on the product (masks, weights) and is
//! shared read-only between threads; [`Workspace`] holds the buffers of one
//! evaluation and is reused, so the evaluation loop allocates nothing. The
//! model never reads files and never prints.

pub mod candidates;
pub mod crosscheck;
pub mod deposit;
pub mod edt;
pub mod hele_shaw;
pub mod objective;
pub mod squeeze;
pub mod voids;
pub mod warnings;

/// The version of `docs/model.md` this model implements. It is written into
/// every output that carries results, so that results of different model
/// versions are never compared or resumed as one.
pub const MODEL_VERSION: u32 = 2;

/// The limits of a usable (converged) path, model §5.
pub const COVERAGE_MIN: f64 = 0.80;
pub const TABOO_MAX: f64 = 0.01;
pub const VOID_MAX: f64 = 0.05;

use crate::path::Path;
use crate::product::{Grid, Masks, ObjectiveConfig, Process, Product};
pub use deposit::Layout;
pub use objective::Terms;
pub use squeeze::{Checkpoint, NotSettled, Routing};

/// Settings of the discretisation that a run may change (spec defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    /// Geometric gap steps per checkpoint (§3).
    pub steps: usize,
    /// Raster refinement for initial voids (§4.3).
    pub refine: usize,
    /// The squeeze's routing step: the heuristic (§3) or the Hele-Shaw
    /// cross-check (`docs/hele-shaw.md`).
    pub routing: Routing,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            steps: 32,
            refine: 20,
            routing: Routing::Heuristic,
        }
    }
}

/// The reported metrics (§5).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Metrics {
    pub coverage: f64,
    pub taboo: f64,
    pub void: f64,
    pub void_init: f64,
    pub void_med: f64,
    /// `None` when nothing lies inside the cooling surface.
    pub overflow_ratio: Option<f64>,
    pub converged: bool,
    pub amount_mm3: f64,
    pub lost_mm3: f64,
    /// Cooling regions below their floor (`docs/model.md §4.5`); a path
    /// that misses any is not converged. 0 without floors.
    pub floors_missed: usize,
}

/// The result of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Evaluation {
    pub objective: f64,
    pub metrics: Metrics,
    pub terms: Terms,
    pub initial_void_area_mm2: f64,
    pub sealed_cells: usize,
}

/// The model of one product.
#[derive(Debug, Clone)]
pub struct Model {
    pub grid: Grid,
    pub masks: Masks,
    pub process: Process,
    pub objective: ObjectiveConfig,
    pub options: ModelOptions,
    /// Checkpoint gaps in decreasing order.
    pub checkpoints: Vec<f64>,
    /// `A_cool` (mm²).
    pub cooling_area_mm2: f64,
    /// `A_cool · h_design · amount_factor` (§2).
    pub default_amount_mm3: f64,
    weights: objective::Weights,
    cool_sum: f64,
    /// The squeeze's candidate tables, built once and shared by every
    /// workspace.
    tables: std::sync::Arc<candidates::Tables>,
}

/// Buffers of one evaluation; after [`Model::evaluate_into`] they hold the
/// evaluation's grids (`v0`, the squeeze checkpoints).
#[derive(Debug, Clone)]
pub struct Workspace {
    pub layout: Layout,
    pub v0: Vec<f64>,
    footprint: deposit::Footprint,
    pub squeeze: squeeze::Squeeze,
    voids: voids::InitialVoids,
}

impl Model {
    pub fn new(product: &Product, options: ModelOptions) -> Model {
        let masks = Masks::new(product);
        Model::from_masks(masks, product.process, product.objective, options)
    }

    /// The model of given masks (tests feed masks from elsewhere).
    pub fn from_masks(
        masks: Masks,
        process: Process,
        objective: ObjectiveConfig,
        options: ModelOptions,
    ) -> Model {
        let grid = masks.grid;
        let cool_sum: f64 = masks.cool.iter().sum();
        let cooling_area_mm2 = cool_sum * grid.cell * grid.cell;
        let default_amount_mm3 = cooling_area_mm2 * process.design_gap_mm() * process.amount_factor;
        let weights = objective::Weights::new(&masks, &objective);
        Model {
            grid,
            process,
            objective,
            options,
            checkpoints: process.checkpoints(),
            cooling_area_mm2,
            default_amount_mm3,
            weights,
            cool_sum,
            tables: squeeze::Squeeze::tables(grid),
            masks,
        }
    }

    /// The same product and process on cells `factor` times as wide
    /// ([`Masks::coarsened`]): a cheaper model for the first phase of a run.
    pub fn coarsened(&self, factor: usize) -> Model {
        Model::from_masks(
            self.masks.coarsened(factor),
            self.process,
            self.objective,
            self.options,
        )
    }

    /// A fresh set of buffers for this model.
    pub fn workspace(&self) -> Workspace {
        let mut squeeze =
            squeeze::Squeeze::with_routing(self.grid, self.tables.clone(), self.options.routing);
        squeeze.set_vents(&self.masks.vent);
        Workspace {
            layout: Layout::default(),
            v0: vec![0.0; self.grid.nx * self.grid.ny],
            footprint: Default::default(),
            squeeze,
            voids: Default::default(),
        }
    }

    /// Evaluates `path` with its own or the default amount.
    pub fn evaluate(&self, path: &Path, ws: &mut Workspace) -> Result<Evaluation, NotSettled> {
        self.evaluate_into(path, None, ws)
    }

    /// Evaluates `path`, its amount rescaled to `amount_mm3` when given.
    /// `ws` keeps the grids of this evaluation.
    pub fn evaluate_into(
        &self,
        path: &Path,
        amount_mm3: Option<f64>,
        ws: &mut Workspace,
    ) -> Result<Evaluation, NotSettled> {
        ws.layout.fill(path, self.default_amount_mm3, amount_mm3);
        self.evaluate_layout(ws)
    }

    /// Evaluates what `ws.layout` holds.
    pub fn evaluate_layout(&self, ws: &mut Workspace) -> Result<Evaluation, NotSettled> {
        let (grid, process) = (self.grid, self.process);
        deposit::deposit(
            &ws.layout,
            grid,
            process.bead_width_mm,
            &mut ws.v0,
            &mut ws.footprint,
        );
        ws.squeeze
            .run(&ws.v0, &self.checkpoints, self.options.steps)?;
        let vents = self.masks.has_vents().then_some(&self.masks.vent[..]);
        let area_init = ws.voids.area_mm2_vented(
            &ws.layout,
            grid,
            process.bead_width_mm,
            self.options.refine,
            vents,
        );
        Ok(self.score(ws, area_init))
    }

    fn score(&self, ws: &Workspace, area_init_mm2: f64) -> Evaluation {
        let (cell2, config) = (self.grid.cell * self.grid.cell, &self.objective);
        let amount = ws.layout.amount_mm3;
        let lost_in_deposit = amount - ws.v0.iter().sum::<f64>();
        let mut terms = Terms::default();
        for cp in &ws.squeeze.checkpoints {
            // §4.1 (version 2): all that has left the grid by this checkpoint.
            let lost_h = lost_in_deposit + cp.lost_in_squeeze_mm3;
            let lost_cells = lost_h / (cp.gap_mm * cell2);
            let [cool, over, tab] = objective::coverage_terms(
                &cp.m_comp,
                lost_cells,
                &self.masks,
                &self.weights,
                config,
            );
            terms.comp_cool += cool;
            terms.comp_over += over;
            terms.comp_tab += tab;
        }
        let widest = &ws.squeeze.checkpoints[0];
        // §4.5: the floors, at the widest checkpoint, where coverage is read.
        let (floor, floors_missed) = objective::floor_shortfall(&widest.m_comp, &self.masks.floors);
        terms.floor = (!self.masks.floors.is_empty()).then_some(floor);
        terms.init_over = objective::initial_overflow(&ws.v0, &self.weights);
        let area_med_mm2 = ws.squeeze.sealed_cells as f64 * cell2;
        let void_init = (area_init_mm2 / self.cooling_area_mm2).min(1.0);
        let void_med = (area_med_mm2 / self.cooling_area_mm2).min(1.0);
        terms.void_area_init = config.f_con.apply(void_init);
        terms.void_area_med = config.f_con.apply(void_med);
        terms.void_bin_init = if area_init_mm2 > 0.0 { 1.0 } else { 0.0 };
        terms.void_bin_med = if area_med_mm2 > 0.0 { 1.0 } else { 0.0 };

        let narrowest = ws.squeeze.checkpoints.last().unwrap_or(widest);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let coverage = dot(&widest.m_comp, &self.masks.cool) / self.cool_sum;
        let taboo = dot(&narrowest.m_comp, &self.masks.tab) / self.cool_sum;
        let total: f64 = narrowest.v.iter().sum();
        let inside = dot(&narrowest.v, &self.masks.cool);
        let lost = amount - total;
        let outside = dot(&narrowest.v, &self.masks.over) + lost;
        let void = void_init.max(void_med);
        let metrics = Metrics {
            coverage,
            taboo,
            void,
            void_init,
            void_med,
            overflow_ratio: (inside > 0.0).then(|| outside / inside),
            converged: coverage >= COVERAGE_MIN
                && taboo <= TABOO_MAX
                && void <= VOID_MAX
                && floors_missed == 0,
            amount_mm3: amount,
            lost_mm3: lost,
            floors_missed,
        };
        Evaluation {
            objective: terms.objective(config),
            metrics,
            terms,
            initial_void_area_mm2: area_init_mm2,
            sealed_cells: ws.squeeze.sealed_cells,
        }
    }
}
