//! Surfaces with arms (`src/optimize/skeleton.rs`): the runs start from a
//! walk along the arms and converge, where from the tour of the surface
//! none did (an E and a comb of our own, 0 of 16 runs at the default
//! budget).

use timplan::model::{Model, ModelOptions};
use timplan::optimize::runs::{Problem, Progress, RunsConfig, SegmentRange, Strategy, optimize};
use timplan::product::Product;

/// A spine with three 8 mm fingers and 4 mm slots, a 0.4–0.6 mm band.
const E: &str = r#"
name = "E"
[domain]
width = 55.0
height = 52.0
cell = 1.0
[process]
gap = 0.5
gap_min = 0.4
gap_max = 0.6
bead_width = 2.5
[[cooling]]
outer = [[10, 10], [45, 10], [45, 18], [18, 18], [18, 22], [45, 22], [45, 30], [18, 30],
         [18, 34], [45, 34], [45, 42], [10, 42]]
"#;

fn runs(strategy: Strategy) -> timplan::optimize::runs::Runs {
    let product = Product::from_toml_str(E, "e.toml").unwrap();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 55.0, 52.0);
    let config = RunsConfig {
        runs: 4,
        evaluations: 300,
        segments: SegmentRange { min: 5, max: 8 },
        seed: 0,
        strategy,
        ..RunsConfig::default()
    };
    optimize(&problem, &config, Some(2), &Progress::default()).unwrap()
}

#[test]
fn every_run_on_an_e_starts_along_its_arms_and_converges() {
    let walked = runs(Strategy::TOUR);
    for r in &walked.runs {
        assert!(
            r.arms_walk,
            "run {} did not start from the arms' walk",
            r.run
        );
        // The walk has 7 segments: a run has at least as many.
        assert!(r.segments >= 7, "run {}: K = {}", r.run, r.segments);
        assert!(
            r.converged(),
            "run {}: objective {}",
            r.run,
            r.best_objective()
        );
    }
    // From the centre, the same budget converges no run: the walk is what
    // does it, not the budget.
    let centre = runs(Strategy::COARSE_TO_FINE);
    assert!(centre.runs.iter().all(|r| !r.arms_walk));
    let converged = centre.runs.iter().filter(|r| r.converged()).count();
    assert!(
        converged < walked.runs.len(),
        "{converged} of the centre's runs converged"
    );
}
