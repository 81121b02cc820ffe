//! The expert comparison protocol (`docs/optimizer.md`, "Expert
//! comparison"): the knee rule, the bisection of the amount, unreachable
//! targets, and that the result does not depend on the thread count.

use timplan::model::{Model, ModelOptions};
use timplan::optimize::compare::{
    CompareError, CurvePoint, KNEE_EFFICIENCY, Role, Target, compare, curve_amounts, efficiencies,
    knee,
};
use timplan::path::Path;
use timplan::product::Product;

/// 40 × 30 mm domain, a 30 × 20 mm cooling surface, gap 0.5 mm: so
/// `A0 = 600 mm² · 0.5 mm = 300 mm³`.
const PRODUCT: &str = r#"
name = "Compare bench"
[domain]
width = 40.0
height = 30.0
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[5.0, 5.0], [35.0, 5.0], [35.0, 25.0], [5.0, 25.0]]
"#;
const A0_MM3: f64 = 300.0;

fn model() -> Model {
    let product = Product::from_toml_str(PRODUCT, "compare-bench.toml").unwrap();
    Model::new(&product, ModelOptions::default())
}

/// Three passes over the cooling surface: coverage grows with the amount
/// until the surface is full, then saturates.
fn serpentine() -> Path {
    Path::from_strokes(vec![vec![
        [8.0, 8.0],
        [32.0, 8.0],
        [32.0, 15.0],
        [8.0, 15.0],
        [8.0, 22.0],
        [32.0, 22.0],
    ]])
}

/// An X to the corners, as two strokes.
fn double_stroke_x() -> Path {
    Path::from_strokes(vec![
        vec![[7.0, 7.0], [33.0, 23.0]],
        vec![[7.0, 23.0], [33.0, 7.0]],
    ])
}

fn coverage_at(model: &Model, path: &Path, amount_mm3: f64) -> f64 {
    let mut ws = model.workspace();
    model
        .evaluate_into(path, Some(amount_mm3), &mut ws)
        .unwrap()
        .metrics
        .coverage
}

#[test]
fn curve_runs_from_half_to_three_times_a0_in_steps_of_two_percent() {
    let model = model();
    assert!((model.default_amount_mm3 - A0_MM3).abs() < 1e-9);
    let amounts = curve_amounts(A0_MM3);
    assert_eq!(amounts.len(), 126);
    assert!((amounts[0] - 150.0).abs() < 1e-9);
    assert!((amounts[1] - 156.0).abs() < 1e-9);
    assert!((amounts[25] - 300.0).abs() < 1e-9);
    assert!((amounts[125] - 900.0).abs() < 1e-9);
}

/// A curve of the given coverages at 50, 52, 54, … mm³.
fn curve_of(coverages: &[f64]) -> Vec<CurvePoint> {
    coverages
        .iter()
        .enumerate()
        .map(|(j, &coverage)| CurvePoint {
            amount_mm3: 50.0 + 2.0 * j as f64,
            coverage,
            overflow_ratio: None,
        })
        .collect()
}

#[test]
fn knee_is_the_first_point_whose_efficiency_falls_below_a_quarter() {
    // A0 = 100: steps of 2 mm³. Coverage gains 0.02, 0.02, 0.01, 0.004, …
    // per step: η = 1, 1, 0.5, 0.2, … so the knee is point 3, at 0.45.
    let curve = curve_of(&[0.40, 0.42, 0.44, 0.45, 0.454, 0.456, 0.457]);
    let eta = efficiencies(&curve, 100.0);
    for (got, want) in eta.iter().zip([1.0, 1.0, 0.5, 0.2, 0.1, 0.05]) {
        assert!((got - want).abs() < 1e-9, "η {got} vs {want}");
    }
    let (index, efficiency) = knee(&curve, 100.0).unwrap();
    assert_eq!(index, 3);
    assert!((efficiency - 0.2).abs() < 1e-9);

    let flat_never: Vec<CurvePoint> = (0..5)
        .map(|j| CurvePoint {
            amount_mm3: 50.0 + 2.0 * j as f64,
            coverage: 0.1 + 0.02 * j as f64,
            overflow_ratio: None,
        })
        .collect();
    assert_eq!(knee(&flat_never, 100.0), None);
}

#[test]
fn knee_reads_the_running_maximum_and_needs_two_slow_steps_in_a_row() {
    // A dip where voids seal (0.42 → 0.41) is not saturation, and one slow
    // step (0.43 → 0.431) before a rise is no knee: the knee is where
    // two steps in a row gain less than a quarter, at cov⁺ = 0.47.
    let curve = curve_of(&[
        0.40, 0.42, 0.41, 0.43, 0.431, 0.45, 0.47, 0.471, 0.4715, 0.472,
    ]);
    let eta = efficiencies(&curve, 100.0);
    for (got, want) in eta
        .iter()
        .zip([1.0, 0.0, 0.5, 0.05, 0.95, 1.0, 0.05, 0.025, 0.025])
    {
        assert!((got - want).abs() < 1e-9, "η {got} vs {want}: {eta:?}");
    }
    assert_eq!(knee(&curve, 100.0).map(|k| k.0), Some(6));
}

#[test]
fn both_paths_are_compared_at_90_95_and_98_percent_with_a_verdict() {
    let model = model();
    let c = compare(&model, &serpentine(), &double_stroke_x(), None).unwrap();
    let targets: Vec<f64> = c.fixed_targets.iter().map(|t| t.coverage).collect();
    assert_eq!(targets, [0.90, 0.95, 0.98]);
    let mut wins = [0, 0];
    let sides = std::iter::once((
        c.expert.at_target,
        c.optimized.at_target,
        c.verdict.at_target,
    ))
    .chain(
        c.fixed_targets
            .iter()
            .map(|t| (t.expert, t.optimized, t.winner)),
    );
    for (expert, optimized, winner) in sides {
        for at in [expert, optimized].into_iter().flatten() {
            // Usable is model §5 at that amount: voids ≤ 5 %, taboo ≤ 1 %.
            assert_eq!(
                at.usable,
                at.metrics.void <= 0.05 && at.metrics.taboo <= 0.01
            );
        }
        let ratio = |at: Option<timplan::optimize::compare::AtTarget>| {
            at.filter(|a| a.usable)
                .and_then(|a| a.metrics.overflow_ratio)
        };
        let want = match (ratio(expert), ratio(optimized)) {
            (Some(e), Some(o)) if e < o => Some(Role::Expert),
            (Some(e), Some(o)) if o < e => Some(Role::Optimized),
            (Some(_), None) => Some(Role::Expert),
            (None, Some(_)) => Some(Role::Optimized),
            _ => None,
        };
        assert_eq!(winner, want);
        match winner {
            Some(Role::Expert) => wins[0] += 1,
            Some(Role::Optimized) => wins[1] += 1,
            None => {}
        }
    }
    assert_eq!([c.verdict.expert_wins, c.verdict.optimized_wins], wins);
    assert_eq!(c.verdict.targets, 4);
}

#[test]
fn target_is_the_knee_of_a_saturating_expert_curve() {
    let model = model();
    let c = compare(&model, &serpentine(), &double_stroke_x(), None).unwrap();
    let Target::Knee { index, efficiency } = c.target else {
        panic!("expected the knee rule, got {:?}", c.target);
    };
    let curve = &c.expert.curve;
    assert_eq!(curve.len(), 126);
    // η recomputed from the curve's numbers: steps are 0.02·A0 = 6 mm³.
    let eta = |j: usize| (curve[j + 1].coverage - curve[j].coverage) * A0_MM3 / 6.0;
    for j in 0..index {
        assert!(
            eta(j) >= KNEE_EFFICIENCY,
            "η_{j} = {} before the knee",
            eta(j)
        );
    }
    assert!(eta(index) < KNEE_EFFICIENCY);
    assert!((efficiency - eta(index)).abs() < 1e-9);
    assert_eq!(c.coverage, curve[index].coverage);
    // The curve saturates: at 3·A0 it covers hardly more than at the knee.
    assert!(c.coverage > 0.8, "C* = {}", c.coverage);
    assert!(curve[125].coverage - c.coverage < 0.1);
    // The expert reaches its own knee by its knee amount at the latest.
    let own = c.expert.at_target.unwrap();
    assert!(own.amount_mm3 <= curve[index].amount_mm3);
}

#[test]
fn bisected_amount_reaches_the_target_and_a_hair_less_does_not() {
    let model = model();
    let target = 0.9;
    let c = compare(&model, &serpentine(), &double_stroke_x(), Some(target)).unwrap();
    assert_eq!(c.target, Target::Given);
    for side in [&c.expert, &c.optimized] {
        let at = side
            .at_target
            .unwrap_or_else(|| panic!("{:?} unreachable", side.role));
        assert!(at.metrics.coverage >= target);
        assert!(coverage_at(&model, &side_path(side.role), at.amount_mm3) >= target);
        let less = at.amount_mm3 * (1.0 - 1e-4);
        assert!(at.below_mm3 >= less, "bracket wider than 1e-4 relative");
        assert!(
            coverage_at(&model, &side_path(side.role), less) < target,
            "{:?}: {less} mm³ still reaches {target}",
            side.role
        );
        // Between 0.5·A0 and 3·A0, on the curve's bracket.
        assert!(at.amount_mm3 > 150.0 && at.amount_mm3 <= 900.0);
    }
}

fn side_path(role: timplan::optimize::compare::Role) -> Path {
    match role {
        timplan::optimize::compare::Role::Expert => serpentine(),
        timplan::optimize::compare::Role::Optimized => double_stroke_x(),
    }
}

#[test]
fn a_path_off_the_product_is_reported_unreachable_not_an_error() {
    let model = model();
    // Written in machine coordinates by mistake: 200 mm off the 40 mm domain.
    let off = serpentine().map_points(|p| [p[0] + 200.0, p[1]]);
    let c = compare(&model, &serpentine(), &off, None).unwrap();
    assert!(c.expert.reachable());
    assert!(!c.optimized.reachable());
    assert_eq!(c.optimized.amount_mm3(), None);
    assert_eq!(c.optimized.overflow_ratio(), None);
    assert_eq!(c.optimized.max_coverage, 0.0);
}

#[test]
fn an_expert_that_covers_nothing_sets_no_target() {
    let model = model();
    let off = serpentine().map_points(|p| [p[0] + 200.0, p[1]]);
    match compare(&model, &off, &serpentine(), None) {
        Err(CompareError::ExpertCoversNothing) => {}
        other => panic!("expected ExpertCoversNothing, got {other:?}"),
    }
    // With a given target, the same expert is just unreachable.
    let c = compare(&model, &off, &serpentine(), Some(0.5)).unwrap();
    assert!(!c.expert.reachable());
    assert!(c.optimized.reachable());
}

#[test]
fn target_coverage_outside_zero_to_one_is_refused() {
    let model = model();
    for bad in [0.0, -0.1, 1.01, f64::NAN] {
        match compare(&model, &serpentine(), &serpentine(), Some(bad)) {
            Err(CompareError::BadCoverage(_)) => {}
            other => panic!("{bad}: expected BadCoverage, got {other:?}"),
        }
    }
}

#[test]
fn own_amount_is_the_programs_when_it_carries_one_else_a0() {
    let model = model();
    let mut program = double_stroke_x();
    // Each stroke is 2·√(13² + 8²) ≈ 30.53 mm; 0.5 mm³/mm and a 3 mm³ dot.
    let len = 2.0 * (13.0f64 * 13.0 + 8.0 * 8.0).sqrt();
    program.lambda_mm3_per_mm = Some(vec![vec![0.5], vec![0.5]]);
    program.dots.push(timplan::path::Dot {
        at: [20.0, 15.0],
        volume_mm3: 3.0,
    });
    let c = compare(&model, &program, &serpentine(), None).unwrap();
    assert!((c.expert.own_amount_mm3 - (len + 3.0)).abs() < 1e-9);
    assert!((c.optimized.own_amount_mm3 - A0_MM3).abs() < 1e-9);
    assert_eq!(
        (c.expert.strokes, c.expert.segments, c.expert.dots),
        (2, 2, 1)
    );
}

#[test]
fn thread_count_does_not_change_the_comparison() {
    let model = model();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| compare(&model, &serpentine(), &double_stroke_x(), None).unwrap())
    };
    assert_eq!(run(1), run(3));
}
