//! The quality figure against the paper's own stack: on the
//! serpentine fixture's product, Optuna's CmaEsSampler (8 runs × 1 000
//! evaluations, `K = 5 + (i mod 6)`) reaches a median of the runs' best
//! objectives of 0.0667 on model version 2 (`tests/data/fixtures/README.md`, "Optimizer
//! anchor"); ours, with the same budget and the default settings, must be
//! at least as low.
//!
//! The anchor's own budget, 8 000 evaluations, takes a few seconds of CPU
//! in the test profile: the suite and CI run it.

mod common;

use timplan::model::{Model, ModelOptions};
use timplan::optimize::runs::{Problem, Progress, RunsConfig, optimize};
use timplan::product::Product;

const OPTUNA_MEDIAN: f64 = 0.0667;

#[test]
fn median_best_objective_on_the_serpentine_fixture_is_at_most_optunas() {
    let file = common::fixtures_dir().join("02-serpentine-screw-holes/product.toml");
    let product = Product::load(&file).unwrap();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, product.domain.width, product.domain.height);
    let config = RunsConfig {
        runs: 8,
        evaluations: 1000,
        ..RunsConfig::default()
    };
    let runs = optimize(&problem, &config, None, &Progress::default()).unwrap();
    let median = runs.median_best_objective();
    let bests: Vec<f64> = runs.runs.iter().map(|r| r.best_objective()).collect();
    assert!(
        median <= OPTUNA_MEDIAN,
        "median {median} > Optuna's {OPTUNA_MEDIAN}; runs' bests {bests:?}"
    );
    assert!(runs.runs.iter().all(|r| r.converged()), "{bests:?}");
}
