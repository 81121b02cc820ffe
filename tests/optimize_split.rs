//! Split products (`docs/optimizer.md`, "Split products"): each sub-area
//! optimized on its own with its fixed points kept, the sub-paths joined
//! into one stroke through the stitch point, and the joined path evaluated
//! on the whole product with the whole product's amount.

use timplan::model::{Model, ModelOptions};
use timplan::optimize::runs::{Progress, RunsConfig, SegmentRange};
use timplan::optimize::split::optimize_split;
use timplan::product::Product;

mod common;
use common::TWO_HALVES;

fn config() -> RunsConfig {
    RunsConfig {
        runs: 2,
        evaluations: 40,
        segments: SegmentRange { min: 3, max: 3 },
        seed: 11,
        ..RunsConfig::default()
    }
}

#[test]
fn joined_path_is_one_stroke_through_the_stitch_point() {
    let product = Product::from_toml_str(TWO_HALVES, "two halves").unwrap();
    let progress = Progress::default();
    let result = optimize_split(
        &product,
        ModelOptions::default(),
        &config(),
        Some(2),
        &progress,
        None,
    )
    .unwrap();
    assert_eq!(progress.evaluations(), 2 * 2 * 40);
    assert_eq!(result.areas.len(), 2);
    assert_eq!(result.path.strokes.len(), 1);
    let stroke = &result.path.strokes[0];
    // K = 3 in each: 4 + 4 points, the stitch point once.
    assert_eq!(stroke.len(), 7);
    assert_eq!(stroke[0], [2.0, 8.0]);
    assert_eq!(stroke[3], [16.0, 8.0]);
    assert_eq!(stroke.iter().filter(|p| **p == [16.0, 8.0]).count(), 1);
    // The first sub-area's points lie in its window, the second's in its own.
    assert!(stroke[..4].iter().all(|p| p[0] <= 16.0));
    assert!(stroke[3..].iter().all(|p| p[0] >= 16.0));

    // Each sub-path, shifted back by its origin, is its area's best path.
    let first = &result.areas[0].runs.best_path().path.strokes[0];
    assert_eq!(result.areas[1].origin, [16.0, 0.0]);
    let second = &result.areas[1].runs.best_path().path.strokes[0];
    assert_eq!(first[0], [2.0, 8.0]);
    assert_eq!(second[0], [0.0, 8.0]);
    for (p, q) in stroke[4..].iter().zip(&second[1..]) {
        assert_eq!(*p, [q[0] + 16.0, q[1]]);
    }
}

#[test]
fn joined_path_is_evaluated_on_the_whole_product_with_its_amount() {
    let product = Product::from_toml_str(TWO_HALVES, "two halves").unwrap();
    let result = optimize_split(
        &product,
        ModelOptions::default(),
        &config(),
        Some(1),
        &Progress::default(),
        None,
    )
    .unwrap();
    let whole = Model::new(&product, ModelOptions::default());
    // Cooling 26 × 10 mm at a gap of 0.5 mm: 130 mm³ over the whole product,
    // 13 × 10 × 0.5 = 65 mm³ in each half.
    assert!((whole.default_amount_mm3 - 130.0).abs() < 1e-9);
    assert!((result.evaluation.metrics.amount_mm3 - 130.0).abs() < 1e-9);
    for area in &result.areas {
        let amount = area.runs.best_path().evaluation.metrics.amount_mm3;
        assert!((amount - 65.0).abs() < 1e-9, "{amount}");
    }
    let again = whole
        .evaluate(&result.path, &mut whole.workspace())
        .unwrap();
    assert_eq!(again, result.evaluation);
}

/// `--select crosscheck` on a split product: each sub-area selects again
/// among its own top runs by the score given, and the sub-paths are joined
/// and evaluated anew.
#[test]
fn reselecting_joins_each_areas_new_choice_and_evaluates_it_again() {
    let product = Product::from_toml_str(TWO_HALVES, "two halves").unwrap();
    let config = RunsConfig {
        runs: 3,
        ..config()
    };
    let mut result = optimize_split(
        &product,
        ModelOptions::default(),
        &config,
        Some(1),
        &Progress::default(),
        None,
    )
    .unwrap();
    // A score that prefers the worst of the runs ranked: the choice moves
    // in every area whose runs differ.
    let ranked: Vec<Vec<usize>> = result.areas.iter().map(|a| a.runs.ranked()).collect();
    let scored = result
        .reselect(&product, ModelOptions::default(), 3, None, |_, best| {
            Ok(-best.evaluation.objective)
        })
        .unwrap();
    for ((area, ranked), scored) in result.areas.iter().zip(&ranked).zip(&scored) {
        let runs: Vec<usize> = scored.iter().map(|(run, _)| *run).collect();
        assert_eq!(
            runs,
            ranked[..ranked.len().min(3)],
            "the top runs, in rank order"
        );
        for (run, score) in scored {
            assert_eq!(*score, -area.runs.runs[*run].best_objective());
        }
        // The highest objective among them (the first of equals).
        let worst = scored
            .iter()
            .fold(None::<(usize, f64)>, |best, &(run, score)| match best {
                Some((_, s)) if s <= score => best,
                _ => Some((run, score)),
            })
            .unwrap()
            .0;
        assert_eq!(area.runs.best_run, worst);
    }
    let stroke = &result.path.strokes[0];
    let second = &result.areas[1].runs.best_path().path.strokes[0];
    for (p, q) in stroke[4..].iter().zip(&second[1..]) {
        assert_eq!(*p, [q[0] + 16.0, q[1]]);
    }
    let whole = Model::new(&product, ModelOptions::default());
    let again = whole
        .evaluate(&result.path, &mut whole.workspace())
        .unwrap();
    assert_eq!(again, result.evaluation);
}
