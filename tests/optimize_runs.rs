//! Runs of the optimizer (`docs/optimizer.md`, "Runs"): determinism across
//! thread counts, `K` per run index, the evaluation budget, the best-so-far
//! history, and the selection rule.

use timplan::model::{Evaluation, Metrics, Model, ModelOptions, Terms};
use timplan::optimize::cmaes::Restarts;
use timplan::optimize::runs::{
    BestPath, Problem, Progress, RunResult, RunsConfig, RunsError, SegmentRange, Start, Strategy,
    coarse_model, optimize, run_seed, select,
};
use timplan::path::Path;
use timplan::product::Product;

/// A 20 × 16 mm pad on a 25 × 20 grid: small enough for many evaluations.
const SMALL_PAD: &str = r#"
name = "small pad"
[domain]
width = 20.0
height = 16.0
cell = 0.8
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[3.0, 3.0], [17.0, 3.0], [17.0, 13.0], [3.0, 13.0]]
[[taboo]]
circle = { center = [1.5, 1.5], radius = 1.0 }
"#;

fn small_pad() -> Product {
    Product::from_toml_str(SMALL_PAD, "small pad").unwrap()
}

fn config(runs: usize, evaluations: usize, segments: (usize, usize), seed: u64) -> RunsConfig {
    RunsConfig {
        runs,
        evaluations,
        segments: SegmentRange {
            min: segments.0,
            max: segments.1,
        },
        seed,
        ..RunsConfig::default()
    }
}

#[test]
fn same_seed_gives_the_same_bits_on_one_and_two_threads() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    let settings = [
        (Strategy::COARSE_TO_FINE, Restarts::None),
        (Strategy::COARSE_TO_FINE, Restarts::Ipop),
        (Strategy::TOUR, Restarts::None),
        (Strategy::TOUR, Restarts::Ipop),
        (Strategy::Direct, Restarts::None),
    ];
    for (strategy, restarts) in settings {
        let cfg = RunsConfig {
            strategy,
            restarts,
            ..config(4, 60, (2, 4), 7)
        };
        let one = optimize(&problem, &cfg, Some(1), &Progress::default()).unwrap();
        let two = optimize(&problem, &cfg, Some(2), &Progress::default()).unwrap();
        assert_eq!(one.best_run, two.best_run);
        for (a, b) in one.runs.iter().zip(&two.runs) {
            assert_eq!(a.seed, b.seed);
            let (pa, pb) = (a.best.as_ref().unwrap(), b.best.as_ref().unwrap());
            assert_eq!(
                pa.evaluation.objective.to_bits(),
                pb.evaluation.objective.to_bits()
            );
            let bits = |p: &Path| -> Vec<u64> {
                p.strokes
                    .iter()
                    .flatten()
                    .flat_map(|q| [q[0].to_bits(), q[1].to_bits()])
                    .collect()
            };
            assert_eq!(bits(&pa.path), bits(&pb.path));
            let history_bits = |h: &[f64]| h.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(history_bits(&a.history), history_bits(&b.history));
        }
    }
}

#[test]
fn another_seed_gives_other_paths() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    let a = optimize(
        &problem,
        &config(1, 30, (3, 3), 1),
        Some(1),
        &Progress::default(),
    )
    .unwrap();
    let b = optimize(
        &problem,
        &config(1, 30, (3, 3), 2),
        Some(1),
        &Progress::default(),
    )
    .unwrap();
    assert_ne!(a.best_path().path, b.best_path().path);
}

#[test]
fn run_seed_is_splitmix64_of_the_seed_and_the_run_index() {
    // SplitMix64 seeded with 0: its first outputs (Steele et al. 2014).
    assert_eq!(run_seed(0, 0), 0xE220_A839_7B1D_CDAF);
    assert_eq!(run_seed(0, 1), 0x6E78_9E6A_A1B9_65F4);
    assert_ne!(run_seed(1, 0), run_seed(0, 0));
}

#[test]
fn run_i_uses_k_min_plus_i_mod_the_range_and_a_stroke_of_k_plus_1_points() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    let result = optimize(
        &problem,
        &config(5, 12, (2, 4), 0),
        None,
        &Progress::default(),
    )
    .unwrap();
    let ks: Vec<usize> = result.runs.iter().map(|r| r.segments).collect();
    assert_eq!(ks, vec![2, 3, 4, 2, 3]);
    for r in &result.runs {
        let path = &r.best.as_ref().unwrap().path;
        assert_eq!(path.strokes.len(), 1);
        assert_eq!(path.strokes[0].len(), r.segments + 1);
        for p in &path.strokes[0] {
            assert!(
                (0.0..=20.0).contains(&p[0]) && (0.0..=16.0).contains(&p[1]),
                "{p:?}"
            );
        }
    }
}

#[test]
fn a_run_evaluates_exactly_its_budget_and_its_history_never_rises() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    // K = 3: n = 8, λ = 10; 47 is four generations and a partial one of 7.
    let progress = Progress::default();
    let result = optimize(&problem, &config(2, 47, (3, 3), 5), Some(2), &progress).unwrap();
    assert_eq!(progress.evaluations(), 2 * 47);
    for r in &result.runs {
        assert_eq!(r.evaluations, 47);
        assert_eq!(r.history.len(), 47);
        assert!(
            r.history.windows(2).all(|w| w[1] <= w[0]),
            "{:?}",
            r.history
        );
        assert_eq!(r.history[46].to_bits(), r.best_objective().to_bits());
        // The kept metrics are those of the kept path.
        let best = r.best.as_ref().unwrap();
        let again = model.evaluate(&best.path, &mut model.workspace()).unwrap();
        assert_eq!(again, best.evaluation);
    }
    assert_eq!(
        progress.best_objective(),
        result
            .runs
            .iter()
            .map(RunResult::best_objective)
            .fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn both_strategies_spend_exactly_the_budget_on_k_segment_strokes() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    for strategy in [Strategy::Direct, Strategy::COARSE_TO_FINE, Strategy::TOUR] {
        // K = 5 (coarse: 3 segments cut into 2, 2, 1 pieces), 41 evaluations.
        let cfg = RunsConfig {
            strategy,
            ..config(1, 41, (5, 5), 3)
        };
        let progress = Progress::default();
        let r = &optimize(&problem, &cfg, Some(1), &progress).unwrap().runs[0];
        assert_eq!(progress.evaluations(), 41);
        assert_eq!(r.history.len(), 41);
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(r.best.as_ref().unwrap().path.strokes[0].len(), 6);
    }
}

#[test]
fn zero_runs_or_zero_evaluations_are_errors() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 20.0, 16.0);
    let p = Progress::default();
    assert!(matches!(
        optimize(&problem, &config(0, 10, (2, 3), 0), None, &p),
        Err(RunsError::NoRuns)
    ));
    assert!(matches!(
        optimize(&problem, &config(2, 0, (2, 3), 0), None, &p),
        Err(RunsError::NoEvaluations)
    ));
}

fn fake_run(run: usize, objective: f64, converged: bool) -> RunResult {
    let metrics = Metrics {
        coverage: if converged { 0.9 } else { 0.5 },
        taboo: 0.0,
        void: 0.0,
        void_init: 0.0,
        void_med: 0.0,
        overflow_ratio: Some(0.1),
        converged,
        amount_mm3: 100.0,
        lost_mm3: 0.0,
        floors_missed: 0,
    };
    let evaluation = Evaluation {
        objective,
        metrics,
        terms: Terms::default(),
        initial_void_area_mm2: 0.0,
        sealed_cells: 0,
    };
    RunResult {
        run,
        seed: run as u64,
        segments: 5,
        arms_walk: false,
        evaluations: 1,
        not_settled: 0,
        restarts: 0,
        best: Some(BestPath {
            x: vec![0.5, 0.5],
            path: Path::from_strokes(vec![vec![[0.0, 0.0], [1.0, 1.0]]]),
            evaluation,
            machine: None,
        }),
        finalists: Vec::new(),
        history: vec![objective],
    }
}

#[test]
fn selection_takes_the_best_converged_run_over_a_lower_unconverged_one() {
    let runs = vec![
        fake_run(0, 0.30, true),
        fake_run(1, 0.05, false),
        fake_run(2, 0.20, true),
        fake_run(3, 0.25, true),
    ];
    let selected = select(runs).unwrap();
    assert_eq!(selected.best_run, 2);
    assert!(selected.converged);
}

#[test]
fn without_converged_runs_the_lowest_is_taken_and_marked_not_converged() {
    let mut nothing = fake_run(2, 0.0, false);
    nothing.best = None; // no candidate settled: never selected
    let runs = vec![fake_run(0, 0.4, false), fake_run(1, 0.3, false), nothing];
    let selected = select(runs).unwrap();
    assert_eq!(selected.best_run, 1);
    assert!(!selected.converged);
}

#[test]
fn equal_objectives_go_to_the_lower_run_index() {
    let runs = vec![
        fake_run(0, 0.3, true),
        fake_run(1, 0.2, true),
        fake_run(2, 0.2, true),
    ];
    assert_eq!(select(runs).unwrap().best_run, 1);
}

#[test]
fn median_of_an_even_count_is_the_mean_of_the_middle_two() {
    let runs = vec![
        fake_run(0, 0.4, true),
        fake_run(1, 0.1, true),
        fake_run(2, 0.3, true),
        fake_run(3, 0.2, true),
    ];
    assert!((select(runs).unwrap().median_best_objective() - 0.25).abs() < 1e-15);
}

/// A U of three 6 mm bars around a notch (issue 15: on sample C, a U,
/// most runs from the window centre settled on one arm and the base).
const U_PAD: &str = r#"
name = "U pad"
[domain]
width = 30.0
height = 26.0
cell = 1.0
[process]
gap = 0.4
bead_width = 2.0
[[cooling]]
outer = [[3.0, 3.0], [27.0, 3.0], [27.0, 23.0], [21.0, 23.0], [21.0, 9.0], [9.0, 9.0], [9.0, 23.0], [3.0, 23.0]]
"#;

/// The tour start puts every run's first stroke over the whole U, so that
/// the runs converge where those from the window centre mostly do not:
/// the runs' first candidates already reach both arms, and, on the same
/// seed and budget, more runs converge and their median is lower.
#[test]
fn tour_starts_reach_both_arms_of_a_u_and_converge_more_often_than_the_centre() {
    let product = Product::from_toml_str(U_PAD, "U pad").unwrap();
    let model = Model::new(&product, ModelOptions::default());
    let problem = Problem::whole(&model, 30.0, 26.0);
    let run = |strategy| {
        let cfg = RunsConfig {
            strategy,
            ..config(8, 240, (5, 10), 11)
        };
        optimize(&problem, &cfg, None, &Progress::default()).unwrap()
    };
    let (tour, centre) = (run(Strategy::TOUR), run(Strategy::COARSE_TO_FINE));
    let converged =
        |r: &timplan::optimize::runs::Runs| r.runs.iter().filter(|r| r.converged()).count();
    // The first candidate of a run is its start mean: the first point of
    // its history when the first phase is scored on the product's model.
    // From a tour, every run's first stroke covers more than any from the
    // centre.
    let tour_on_the_product = Strategy::CoarseToFine {
        coarse_share: 0.5,
        refine_sigma: 0.03,
        start: Start::Tour { sigma0: 0.05 },
        coarse_cells: 1,
    };
    let first = |r: &timplan::optimize::runs::Runs| -> Vec<f64> {
        r.runs.iter().map(|r| r.history[0]).collect()
    };
    let (tf, cf) = (first(&run(tour_on_the_product)), first(&centre));
    assert!(
        tf.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
            < cf.iter().fold(f64::INFINITY, |a, &b| a.min(b)),
        "first objectives from a tour {tf:?}, from the centre {cf:?}"
    );
    assert!(
        converged(&tour) > converged(&centre),
        "converged: tour {}, centre {}",
        converged(&tour),
        converged(&centre)
    );
    assert!(
        converged(&tour) >= 7,
        "tour: {} of 8 converged",
        converged(&tour)
    );
    assert!(tour.median_best_objective() < centre.median_best_objective());
}

/// The default's first phase scores on cells twice as wide, and only the
/// product's own model picks the run's best: the history holds no value
/// until the first phase is over, then the product model's value of the
/// second phase's start, and never rises after it; the kept path is the
/// product model's best.
#[test]
fn a_coarse_first_phase_never_gives_the_run_its_best() {
    let product = small_pad();
    let model = Model::new(&product, ModelOptions::default());
    let coarse = coarse_model(&model, Strategy::TOUR).expect("13 × 10 cells: coarse enough");
    assert_eq!((coarse.grid.nx, coarse.grid.ny), (13, 10));
    assert_eq!(coarse.grid.cell, 1.6);
    assert!((coarse.cooling_area_mm2 - model.cooling_area_mm2).abs() < 1e-9);
    // Not for the study's strategy, nor for a grid the halving would blur.
    assert!(coarse_model(&model, Strategy::COARSE_TO_FINE).is_none());
    assert!(coarse_model(&coarse.coarsened(2), Strategy::TOUR).is_none());

    let problem = Problem::whole(&model, 20.0, 16.0);
    // K = 6: 35 % of 60 is 21 evaluations on the coarse model.
    let result = optimize(
        &problem,
        &config(2, 60, (6, 6), 3),
        Some(2),
        &Progress::default(),
    )
    .unwrap();
    for r in &result.runs {
        assert_eq!(r.history.len(), 60);
        assert!(
            r.history[..21].iter().all(|v| v.is_infinite()),
            "{:?}",
            r.history
        );
        assert!(
            r.history[21..].iter().all(|v| v.is_finite()),
            "{:?}",
            r.history
        );
        assert!(r.history.windows(2).all(|w| w[1] <= w[0]));
        let best = r.best.as_ref().unwrap();
        assert_eq!(r.history[59].to_bits(), best.evaluation.objective.to_bits());
        let again = model.evaluate(&best.path, &mut model.workspace()).unwrap();
        assert_eq!(again, best.evaluation);
    }
}
