//! The Hele-Shaw model's physics as properties (`docs/hele-shaw.md`, and
//! issue 19's "Tests"): volume is conserved, a dot spreads round, mirrored
//! inputs give mirrored outputs, a closed ring seals a void, the
//! discretisation converges, and on a straight bead it agrees with the
//! heuristic to the tolerance measured here. (That the flux sent equals
//! the excess in every round is a unit test of `model::hele_shaw`.)

#[path = "model_properties/support.rs"]
mod support;

use proptest::prelude::*;
use std::f64::consts::PI;
use support::*;
use timplan::geom::{Point, dist};
use timplan::model::{Model, ModelOptions, Routing};
use timplan::path::{Dot, Path};

fn hele_shaw() -> ModelOptions {
    ModelOptions {
        routing: Routing::HeleShaw,
        ..ModelOptions::default()
    }
}

fn model(product: &ProductText) -> Model {
    product.model_with(hele_shaw())
}

/// Up to three strokes of two to four points anywhere on a 30 × 20 mm domain.
fn strokes() -> impl Strategy<Value = Vec<Vec<Point>>> {
    let point = (1.0..29.0f64, 1.0..19.0f64).prop_map(|(x, y)| [x, y]);
    prop::collection::vec(prop::collection::vec(point, 2..5), 1..4)
}

proptest! {
    #![proptest_config(config(16))]

    /// `Σ V + lost in squeezing = Σ V0` at every checkpoint (docs/model.md
    /// §3, which the Hele-Shaw routing keeps by the discrete divergence
    /// theorem), with tolerances on (two checkpoints) and paths that push
    /// paste off the grid.
    #[test]
    fn volume_is_conserved_at_every_checkpoint(strokes in strokes(), factor in 0.5..2.0f64) {
        let mut product = ProductText::cooled_all_over(30.0, 20.0, 0.5);
        product.cooling = vec![(rect(3.0, 3.0, 27.0, 17.0), vec![])];
        product.tolerances_mm = Some((0.4, 0.6));
        let model = model(&product);
        let path = Path::from_strokes(strokes);
        let amount = model.default_amount_mm3 * factor;
        let (eval, ws) = evaluate(&model, &path, Some(amount));
        let v0 = sum(&ws.v0);
        for cp in &ws.squeeze.checkpoints {
            let held = sum(&cp.v) + cp.lost_in_squeeze_mm3;
            prop_assert!(close(held, v0, 1e-11, 0.0), "gap {}: Σ V + lost {held}, Σ V0 {v0}", cp.gap_mm);
            prop_assert!(cp.m_comp.iter().all(|m| (0.0..=1.0).contains(m)));
        }
        prop_assert!(close(eval.metrics.amount_mm3, amount, 1e-12, 0.0));
    }
}

proptest! {
    #![proptest_config(config(8))]

    /// A dot spreads to a round disc: IoU ≥ 0.95 of the wetted cells with
    /// the disc of area V/gap about the dot, and the wetted area is V/gap.
    #[test]
    fn a_dot_spreads_to_a_round_disc_of_area_volume_over_gap(
        volume_mm3 in 30.0..80.0f64,
        gap_mm in 0.3..0.6f64,
        offset in (-0.5..0.5f64, -0.5..0.5f64),
    ) {
        let mut product = ProductText::cooled_all_over(40.0, 40.0, 0.5);
        product.gap_mm = gap_mm;
        let model = model(&product);
        let at = [20.0 + offset.0, 20.0 + offset.1];
        let path = Path { dots: vec![Dot { at, volume_mm3 }], ..Path::default() };
        let (_, ws) = evaluate(&model, &path, None);
        let cp = &ws.squeeze.checkpoints[0];
        prop_assert!(cp.lost_in_squeeze_mm3 == 0.0, "the dot reached the grid edge");
        let grid = model.grid;
        let want_area = volume_mm3 / gap_mm;
        let area = sum(&cp.m_comp) * grid.cell * grid.cell;
        prop_assert!(close(area, want_area, 0.01, 0.0), "wetted area {area} mm², V/gap {want_area} mm²");
        let r2 = want_area / PI;
        let disc: Vec<bool> = (0..grid.len())
            .map(|i| dist(cell_centre(grid, i % grid.nx, i / grid.nx), at).powi(2) <= r2)
            .collect();
        let overlap = iou(&wetted(&cp.m_comp), &disc);
        prop_assert!(overlap >= 0.95, "IoU with the disc of area V/gap: {overlap}");
    }

    /// Mirroring product and path (x → W − x) mirrors every grid and keeps
    /// every metric: the pressure has no preferred direction. The solver's
    /// sums run in another order on the mirror, so grids agree to 1e-9.
    #[test]
    fn mirrored_inputs_give_mirrored_outputs(strokes in strokes(), dot in (2.0..28.0f64, 2.0..18.0f64)) {
        let mut product = ProductText::cooled_all_over(30.0, 20.0, 0.5);
        product.cooling = vec![(vec![[2.0, 2.0], [26.0, 2.0], [26.0, 18.0], [10.0, 18.0], [10.0, 12.0], [2.0, 12.0]], vec![rect(15.0, 5.0, 22.0, 12.5)])];
        product.taboo_circles = vec![([18.5, 8.75], 2.5)];
        let flip = |p: Point| [30.0 - p[0], p[1]];
        let path = Path {
            dots: vec![Dot { at: [dot.0, dot.1], volume_mm3: 5.0 }],
            ..Path::from_strokes(strokes.clone())
        };
        let mirrored = Path {
            dots: vec![Dot { at: flip([dot.0, dot.1]), volume_mm3: 5.0 }],
            ..Path::from_strokes(strokes.iter().map(|s| s.iter().map(|&p| flip(p)).collect()).collect())
        };
        let (a, wa) = evaluate(&model(&product), &path, None);
        let (b, wb) = evaluate(&model(&product.map_points(flip)), &mirrored, None);
        let nx = 60;
        for (ca, cb) in wa.squeeze.checkpoints.iter().zip(&wb.squeeze.checkpoints) {
            for c in 0..ca.m_comp.len() {
                let (ix, iy) = (c % nx, c / nx);
                let m = cb.m_comp[iy * nx + nx - 1 - ix];
                prop_assert!(close(ca.m_comp[c], m, 1e-9, 1e-12), "cell ({ix}, {iy}): {} against {m}", ca.m_comp[c]);
            }
        }
        prop_assert!(close(a.objective, b.objective, 1e-9, 1e-12), "objective {} against {}", a.objective, b.objective);
        prop_assert!(close(a.metrics.coverage, b.metrics.coverage, 1e-9, 1e-12));
        prop_assert_eq!(a.sealed_cells, b.sealed_cells);
    }

    /// A closed ring of bead traps the air inside it: voids appear while
    /// squeezing, and every void cell lies inside the ring.
    #[test]
    fn a_closed_ring_seals_a_void(radius_mm in 8.0..11.0f64, spread in 1.5..3.0f64) {
        let mut product = ProductText::cooled_all_over(40.0, 40.0, 0.5);
        product.cooling = vec![(rect(5.0, 5.0, 35.0, 35.0), vec![])];
        let model = model(&product);
        let centre = [20.0, 20.0];
        let ring = arc(centre, radius_mm, 0.0, 2.0 * PI, 96);
        let amount = spread * 2.0 * 0.5 * timplan::geom::polyline_length(&ring);
        let (eval, ws) = evaluate(&model, &Path::from_strokes(vec![ring]), Some(amount));
        prop_assert!(eval.sealed_cells > 0 && eval.metrics.void_med > 0.0);
        let grid = model.grid;
        let last = ws.squeeze.checkpoints.last().unwrap();
        let voids: Vec<usize> = (0..grid.len()).filter(|&c| last.voids[c]).collect();
        prop_assert!(!voids.is_empty());
        for c in voids {
            let at = cell_centre(grid, c % grid.nx, c / grid.nx);
            prop_assert!(dist(at, centre) < radius_mm, "void cell at {at:?} outside the ring");
        }
    }
}

/// A 24 × 24 mm domain cooled on [1.6, 22.4]², gap 0.5 mm, bead 2 mm, and a
/// four-leg serpentine with the amount that covers the surface.
fn serpentine_coverage(cell_mm: f64, steps: usize) -> f64 {
    let mut product = ProductText::cooled_all_over(24.0, 24.0, cell_mm);
    product.cooling = vec![(rect(1.6, 1.6, 22.4, 22.4), vec![])];
    let model = product.model_with(ModelOptions {
        steps,
        ..hele_shaw()
    });
    let mut points = Vec::new();
    for (k, y) in [3.5, 9.0, 14.5, 20.0].into_iter().enumerate() {
        let (a, b) = if k % 2 == 0 { (3.0, 21.0) } else { (21.0, 3.0) };
        points.push([a, y]);
        points.push([b, y]);
    }
    let path = Path::from_strokes(vec![points]);
    evaluate(&model, &path, Some(20.8 * 20.8 * 0.5))
        .0
        .metrics
        .coverage
}

#[test]
fn more_squeeze_steps_and_finer_cells_move_coverage_by_less_than_a_point() {
    let [s32, s64, s128] = [32, 64, 128].map(|steps| serpentine_coverage(0.4, steps));
    assert!((s64 - s32).abs() < 0.01, "{s32} at 32 steps, {s64} at 64");
    assert!(
        (s128 - s64).abs() < 0.01,
        "{s64} at 64 steps, {s128} at 128"
    );
    let [c08, c04, c02] = [0.8, 0.4, 0.2].map(|cell| serpentine_coverage(cell, 32));
    assert!((c04 - c08).abs() < 0.01, "{c08} at 0.8 mm, {c04} at 0.4 mm");
    assert!((c02 - c04).abs() < 0.01, "{c04} at 0.4 mm, {c02} at 0.2 mm");
}

/// The two models on a straight bead across a cooling pad (fixture 01's
/// product and bead, and the same bead at other amounts and angles): the
/// wetted cells agree to an IoU of at least `BEAD_IOU` and coverage to
/// `BEAD_COVERAGE` points, the figures measured (see the issue 19 note).
#[test]
fn on_a_straight_bead_the_two_models_agree_to_the_measured_tolerance() {
    // Measured: IoU 0.918 to 0.958, coverage within 2.7 points; the
    // fixtures' own implementations give 0.926 on fixture 01's bead (the
    // heuristic's fronts are squarer at the bead's ends).
    const BEAD_IOU: f64 = 0.91;
    const BEAD_COVERAGE: f64 = 0.03;
    let mut product = ProductText::cooled_all_over(40.0, 30.0, 0.8);
    product.cooling = vec![(rect(5.0, 5.0, 35.0, 25.0), vec![])];
    let heuristic = product.model();
    let hele_shaw = model(&product);
    let mut worst = (1.0f64, 0.0f64);
    for (angle, factor) in [
        (0.0, 1.0),
        (0.0, 0.8),
        (0.0, 0.6),
        (30.0, 1.0),
        (90.0, 0.8),
        (45.0, 0.5),
    ] {
        let (s, c) = f64::to_radians(angle).sin_cos();
        let half = 12.0;
        let bead = vec![
            [20.0 - half * c, 15.0 - half * s],
            [20.0 + half * c, 15.0 + half * s],
        ];
        let path = Path::from_strokes(vec![bead]);
        let amount = heuristic.default_amount_mm3 * factor;
        let (a, wa) = evaluate(&heuristic, &path, Some(amount));
        let (b, wb) = evaluate(&hele_shaw, &path, Some(amount));
        let overlap = iou(
            &wetted(&wa.squeeze.checkpoints[0].m_comp),
            &wetted(&wb.squeeze.checkpoints[0].m_comp),
        );
        let dc = (a.metrics.coverage - b.metrics.coverage).abs();
        eprintln!(
            "bead {angle}°, amount ×{factor}: IoU {overlap:.4}, coverage {:.4} against {:.4}",
            a.metrics.coverage, b.metrics.coverage
        );
        worst = (worst.0.min(overlap), worst.1.max(dc));
    }
    assert!(worst.0 >= BEAD_IOU, "lowest IoU {}", worst.0);
    assert!(
        worst.1 <= BEAD_COVERAGE,
        "largest coverage difference {}",
        worst.1
    );
}
