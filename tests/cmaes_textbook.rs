//! CMA-ES behaves as the textbook says (`docs/optimizer.md`, "CMA-ES"): the
//! reference figures on sphere, ellipsoid and Rosenbrock, determinism,
//! bounds, exact budgets, IPOP restarts, and configuration errors.

use timplan::optimize::cmaes::{
    Cmaes, CmaesConfig, CmaesError, Restarts, Stagnation, minimize, minimize_batch,
};

const N: usize = 10;
const SEEDS: u64 = 21;
const TARGET: f64 = 1e-8;
const CAP: usize = 100_000;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn ellipsoid(x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / 9.0) * v * v)
        .sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Evaluations until the best value is below 1e-8 (the spec's set-up:
/// unbounded, 10-D, mean 3·1, σ0 = 1, default population), or the cap.
fn evaluations_to_target(f: fn(&[f64]) -> f64, seed: u64) -> usize {
    let cfg = CmaesConfig {
        mean0: vec![3.0; N],
        sigma0: 1.0,
        population: None,
        bounds: None,
        seed,
    };
    let mut es = Cmaes::new(&cfg).unwrap();
    assert_eq!(es.population(), 10);
    let mut evaluations = 0;
    loop {
        let mut evaluated = Vec::new();
        for x in es.ask() {
            let value = f(&x);
            evaluations += 1;
            if value < TARGET {
                return evaluations;
            }
            if evaluations == CAP {
                return CAP;
            }
            evaluated.push((x, value));
        }
        es.tell(&evaluated).unwrap();
    }
}

fn median_over_seeds(name: &str, f: fn(&[f64]) -> f64) -> usize {
    let mut counts: Vec<usize> = (0..SEEDS)
        .map(|seed| evaluations_to_target(f, seed))
        .collect();
    counts.sort();
    let median = counts[counts.len() / 2];
    eprintln!("{name}: median {median} evaluations to 1e-8 over {SEEDS} seeds; all: {counts:?}");
    median
}

fn assert_within_reference(median: usize, reference: usize) {
    let limit = 1.15 * reference as f64;
    assert!(
        median as f64 <= limit,
        "median {median} > 1.15 × {reference} = {limit}"
    );
}

#[test]
fn sphere_median_is_within_115_percent_of_1490() {
    assert_within_reference(median_over_seeds("sphere", sphere), 1490);
}

#[test]
fn ellipsoid_median_is_within_115_percent_of_4300() {
    assert_within_reference(median_over_seeds("ellipsoid", ellipsoid), 4300);
}

#[test]
fn rosenbrock_median_is_within_115_percent_of_5540() {
    assert_within_reference(median_over_seeds("rosenbrock", rosenbrock), 5540);
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn same_seed_gives_bit_identical_history_on_any_thread() {
    let cfg = CmaesConfig {
        mean0: vec![0.3; 6],
        seed: 42,
        ..CmaesConfig::unit_box(6, 42)
    };
    let run = move || minimize(rosenbrock, &cfg, 3000, Restarts::Ipop).unwrap();
    let here = run.clone()();
    let there = std::thread::spawn(run).join().unwrap();
    assert_eq!(bits(&here.best_so_far), bits(&there.best_so_far));
    assert_eq!(bits(&here.best_x), bits(&there.best_x));
    assert_eq!(here.runs, there.runs);

    let other_seed = CmaesConfig {
        seed: 43,
        ..CmaesConfig::unit_box(6, 0)
    };
    let other = minimize(rosenbrock, &other_seed, 3000, Restarts::Ipop).unwrap();
    assert_ne!(bits(&here.best_so_far), bits(&other.best_so_far));
}

#[test]
fn every_asked_candidate_lies_in_the_box() {
    // σ0 = 1 on a [0, 1] box with the mean near a corner: many samples fall
    // outside and are resampled.
    let cfg = CmaesConfig {
        mean0: vec![0.05; 5],
        sigma0: 1.0,
        population: None,
        bounds: Some((0.0, 1.0)),
        seed: 9,
    };
    let mut seen = 0;
    minimize(
        |x| {
            seen += 1;
            assert!(x.iter().all(|v| (0.0..=1.0).contains(v)), "{x:?}");
            sphere(x)
        },
        &cfg,
        2000,
        Restarts::Ipop,
    )
    .unwrap();
    assert_eq!(seen, 2000);
}

#[test]
fn feasible_samples_are_resampled_not_clipped() {
    // Each coordinate falls outside with probability ≈ 0.31, a whole
    // 2-D candidate is feasible with ≈ 0.48: 101 draws always find one, so
    // no coordinate is ever clipped onto a bound.
    let cfg = CmaesConfig {
        mean0: vec![0.05; 2],
        sigma0: 0.1,
        population: Some(10),
        bounds: Some((0.0, 1.0)),
        seed: 4,
    };
    let mut es = Cmaes::new(&cfg).unwrap();
    let candidates = es.ask();
    assert!(
        candidates.iter().flatten().all(|v| *v > 0.0 && *v < 1.0),
        "{candidates:?}"
    );
}

#[test]
fn hopeless_samples_are_clipped_onto_the_box() {
    // σ0 = 1000 on a [0, 1] box: a coordinate lands inside with probability
    // ≈ 4e-4, so all 101 draws fail and the last one is clipped.
    let cfg = CmaesConfig {
        mean0: vec![0.5; 5],
        sigma0: 1000.0,
        population: Some(20),
        bounds: Some((0.0, 1.0)),
        seed: 4,
    };
    let mut es = Cmaes::new(&cfg).unwrap();
    let coordinates: Vec<f64> = es.ask().into_iter().flatten().collect();
    let on_bound = coordinates
        .iter()
        .filter(|v| **v == 0.0 || **v == 1.0)
        .count();
    assert!(coordinates.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(on_bound >= 95, "{on_bound} of 100 coordinates on a bound");
}

#[test]
fn budget_is_spent_exactly_with_a_partial_last_generation() {
    // λ = 10: 100 told generations, then 3 candidates evaluated but not told.
    let cfg = CmaesConfig {
        mean0: vec![3.0; N],
        sigma0: 1.0,
        population: None,
        bounds: None,
        seed: 1,
    };
    let mut values = Vec::new();
    let result = minimize(
        |x| {
            let v = rosenbrock(x);
            values.push(v);
            v
        },
        &cfg,
        1003,
        Restarts::None,
    )
    .unwrap();
    assert_eq!(values.len(), 1003);
    assert_eq!(result.evaluations, 1003);
    assert_eq!(result.best_so_far.len(), 1003);
    assert_eq!(result.runs.len(), 1);
    assert_eq!(result.runs[0].generations, 100);
    assert_eq!(result.runs[0].evaluations, 1003);
    // best_so_far is the running minimum of what was evaluated.
    let mut running = f64::INFINITY;
    for (v, best) in values.iter().zip(&result.best_so_far) {
        running = running.min(*v);
        assert_eq!(*best, running);
    }
    assert_eq!(result.best_value, running);
    assert_eq!(rosenbrock(&result.best_x), running);
}

#[test]
fn ipop_restarts_a_flat_run_with_double_population() {
    // f ≡ 1: the best never improves, so every run stagnates after its flat
    // window (n = 4: 10 + ⌈120/λ⌉ generations) and IPOP doubles λ: 8, 16, 32…
    let cfg = CmaesConfig {
        mean0: vec![0.5; 4],
        sigma0: 0.2,
        population: None,
        bounds: Some((0.0, 1.0)),
        seed: 0,
    };
    let result = minimize(|_| 1.0, &cfg, 3000, Restarts::Ipop).unwrap();
    assert_eq!(result.evaluations, 3000);
    assert!(result.restarts >= 2, "{:?}", result.runs);
    assert_eq!(result.restarts, result.runs.len() - 1);
    for (k, run) in result.runs.iter().enumerate() {
        assert_eq!(run.population, 8 << k);
    }
    for run in &result.runs[..result.restarts] {
        let window = 10 + (120usize).div_ceil(run.population);
        assert_eq!(
            run.stagnation,
            Some(Stagnation::FlatBest {
                generations: window
            })
        );
        assert_eq!(run.generations, window + 1);
    }
    assert_eq!(
        result.runs.iter().map(|r| r.evaluations).sum::<usize>(),
        3000
    );
}

#[test]
fn without_restarts_a_flat_run_continues_to_the_budget() {
    let cfg = CmaesConfig::unit_box(4, 0);
    let result = minimize(|_| 1.0, &cfg, 3000, Restarts::None).unwrap();
    assert_eq!(result.restarts, 0);
    assert_eq!(result.runs[0].evaluations, 3000);
}

#[test]
fn batch_and_single_evaluation_give_the_same_run() {
    let cfg = CmaesConfig::unit_box(6, 17);
    let single = minimize(rosenbrock, &cfg, 1500, Restarts::Ipop).unwrap();
    let batch = minimize_batch(
        |xs| xs.iter().map(|x| rosenbrock(x)).collect(),
        &cfg,
        1500,
        Restarts::Ipop,
    )
    .unwrap();
    assert_eq!(bits(&single.best_so_far), bits(&batch.best_so_far));
}

#[test]
fn invalid_configurations_are_errors() {
    let good = CmaesConfig {
        mean0: vec![0.5; 3],
        sigma0: 0.2,
        population: None,
        bounds: Some((0.0, 1.0)),
        seed: 0,
    };
    let err = |cfg: CmaesConfig| Cmaes::new(&cfg).unwrap_err();

    assert_eq!(
        err(CmaesConfig {
            sigma0: 0.0,
            ..good.clone()
        }),
        CmaesError::Sigma { sigma0: 0.0 }
    );
    assert_eq!(
        err(CmaesConfig {
            sigma0: -1.0,
            ..good.clone()
        }),
        CmaesError::Sigma { sigma0: -1.0 }
    );
    assert!(matches!(
        err(CmaesConfig {
            sigma0: f64::NAN,
            ..good.clone()
        }),
        CmaesError::Sigma { .. }
    ));
    assert_eq!(
        err(CmaesConfig {
            mean0: vec![],
            ..good.clone()
        }),
        CmaesError::EmptyMean
    );
    assert_eq!(
        err(CmaesConfig {
            mean0: vec![0.5, 1.5, 0.5],
            ..good.clone()
        }),
        CmaesError::MeanOutsideBounds {
            index: 1,
            value: 1.5,
            low: 0.0,
            high: 1.0
        }
    );
    assert!(matches!(
        err(CmaesConfig {
            mean0: vec![0.5, f64::NAN, 0.5],
            bounds: None,
            ..good.clone()
        }),
        CmaesError::NonFiniteMean { index: 1, .. }
    ));
    assert_eq!(
        err(CmaesConfig {
            bounds: Some((1.0, 0.0)),
            ..good.clone()
        }),
        CmaesError::Bounds {
            low: 1.0,
            high: 0.0
        }
    );
    assert_eq!(
        err(CmaesConfig {
            population: Some(1),
            ..good.clone()
        }),
        CmaesError::Population { population: 1 }
    );
    // The same errors come out of the driver, before any evaluation.
    let mut called = false;
    let result = minimize(
        |_| {
            called = true;
            0.0
        },
        &CmaesConfig {
            sigma0: 0.0,
            ..good
        },
        100,
        Restarts::None,
    );
    assert!(result.is_err() && !called);
    assert_eq!(
        err(CmaesConfig {
            mean0: vec![2.0],
            bounds: Some((0.0, 1.0)),
            sigma0: 1.0,
            population: None,
            seed: 0
        })
        .to_string(),
        "CMA-ES: mean0[0] = 2 lies outside the bounds [0, 1]"
    );
}
