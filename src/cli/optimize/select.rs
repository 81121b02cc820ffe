//! `optimize --select crosscheck [--top N]` (`docs/hele-shaw.md`, "What the
//! project offers with it"): the result is the best, by the Hele-Shaw
//! objective, of the top runs, so that a path which wins only on the
//! heuristic's bias is not chosen. A split product is selected again in
//! each sub-area, scored on its sub-product as it was optimized, and the
//! chosen sub-paths are joined anew. With a machine, each run's best is
//! scored as the machine lays it (its as-run path), as it was optimized.

use super::Optimized;
use anyhow::Result;
use timplan::machine::Profile;
use timplan::model::{Model, crosscheck};
use timplan::optimize::machine::MachineLimits;
use timplan::optimize::runs::{BestPath, Runs};
use timplan::path::Path;
use timplan::product::Product;

/// The path a run's best was scored by: its as-run path with a machine.
fn scored_path(best: &BestPath) -> &Path {
    best.machine.as_ref().map_or(&best.path, |m| &m.as_run)
}

/// Selects `optimized`'s result again by the Hele-Shaw objective of the
/// first `top` runs of each set of runs; lists the runs scored on stderr
/// unless `quiet`.
pub fn by_crosscheck(
    product: &Product,
    model: &Model,
    optimized: &mut Optimized,
    top: usize,
    quiet: bool,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<()> {
    match optimized {
        Optimized::Whole(runs) => {
            let hele_shaw = crosscheck::hele_shaw_of(model);
            let mut ws = hele_shaw.workspace();
            let default_run = runs.best_run;
            let scored = runs.reselect(top, |best| {
                hele_shaw
                    .evaluate(scored_path(best), &mut ws)
                    .map(|e| e.objective)
            })?;
            if !quiet {
                list(runs, default_run, &scored, "");
            }
        }
        Optimized::Split(split) => {
            let models: Vec<Model> = split
                .areas
                .iter()
                .map(|a| crosscheck::hele_shaw_of(&Model::new(&a.product, model.options)))
                .collect();
            let defaults: Vec<usize> = split.areas.iter().map(|a| a.runs.best_run).collect();
            let scored = split.reselect(product, model.options, top, machine, |area, best| {
                let m = &models[area];
                m.evaluate(scored_path(best), &mut m.workspace())
                    .map(|e| e.objective)
            })?;
            if !quiet {
                for ((area, default_run), scored) in split.areas.iter().zip(defaults).zip(&scored) {
                    list(
                        &area.runs,
                        default_run,
                        scored,
                        &format!("{} ", split.label(area.index)),
                    );
                }
            }
        }
    }
    Ok(())
}

fn list(runs: &Runs, default_run: usize, scored: &[(usize, f64)], area: &str) {
    for (run, hs) in scored {
        let heuristic = runs.runs[*run].best_objective();
        let mark = if *run == runs.best_run {
            "  <- chosen"
        } else if *run == default_run {
            "  (default selection)"
        } else {
            ""
        };
        eprintln!("  {area}run {run}: objective {heuristic:.6} heuristic, {hs:.6} Hele-Shaw{mark}");
    }
}
