//! Glue between the model's grids and the report's pictures: the report
//! takes plain data and never sees model types, so the commands that draw
//! (render, evaluate, optimize, compare) build their scenes here.

use timplan::model::{Evaluation, Model, Workspace};
use timplan::path::Path;
use timplan::product::{Product, RegionCoverage, RegionMasks};
use timplan::report::{self, CheckpointView, Scene};

/// The report's view of an evaluation's metrics and terms.
pub fn metrics(eval: &Evaluation) -> report::Metrics {
    let m = &eval.metrics;
    let t = &eval.terms;
    report::Metrics {
        coverage: m.coverage,
        overflow_ratio: m.overflow_ratio,
        void: m.void,
        taboo: m.taboo,
        converged: m.converged,
        amount_mm3: m.amount_mm3,
        lost_mm3: m.lost_mm3,
        objective: eval.objective,
        // The floor term only for a product with floors (docs/model.md §4.5).
        terms: t
            .entries()
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .chain(t.floor.map(|f| ("floor".to_string(), f)))
            .collect(),
        floors_missed: t.floor.map(|_| m.floors_missed),
    }
}

/// The scene of `path` as evaluated into `ws` (its grids must be that
/// evaluation's), or of the bare product when `evaluated` is `None`.
pub fn scene<'a>(
    product: &'a Product,
    model: &'a Model,
    evaluated: Option<(&'a Path, &'a Workspace, &Evaluation)>,
) -> Scene<'a> {
    let (path, deposit, checkpoints, legend) = match evaluated {
        Some((path, ws, eval)) => (
            Some(path),
            Some(ws.v0.as_slice()),
            ws.squeeze
                .checkpoints
                .iter()
                .map(|cp| CheckpointView {
                    gap_mm: cp.gap_mm,
                    coverage: &cp.m_comp,
                    voids: &cp.voids,
                })
                .collect(),
            metrics(eval).legend(),
        ),
        None => (None, None, Vec::new(), product_legend(model)),
    };
    Scene {
        title: &product.name,
        grid: model.grid,
        domain: product.domain,
        cool: &model.masks.cool,
        tab: &model.masks.tab,
        cooling_regions: &product.cooling,
        taboo_regions: &product.taboo,
        path,
        bead_width_mm: product.process.bead_width_mm,
        deposit,
        checkpoints,
        initial_voids: None,
        legend,
        regions: Vec::new(),
        as_run: false,
    }
}

/// Coverage per cooling region of the evaluation in `ws`, at the widest
/// checkpoint, where `docs/model.md §5` reads the total coverage
/// (`docs/cad.md`, "Reporting").
pub fn region_cover(masks: &RegionMasks, ws: &Workspace) -> Vec<RegionCoverage> {
    masks.coverage(&ws.squeeze.checkpoints[0].m_comp)
}

fn product_legend(model: &Model) -> Vec<(String, String)> {
    let gaps: Vec<String> = model
        .checkpoints
        .iter()
        .map(|g| format!("{g} mm"))
        .collect();
    vec![
        (
            "cooling area".into(),
            format!("{:.1} mm²", model.cooling_area_mm2),
        ),
        (
            "grid".into(),
            format!(
                "{} × {} cells of {} mm",
                model.grid.nx, model.grid.ny, model.grid.cell
            ),
        ),
        ("gap".into(), gaps.join(" → ")),
        (
            "default amount".into(),
            format!("{:.1} mm³", model.default_amount_mm3),
        ),
    ]
}
