//! Spec §4.1 (model version 2): material that has left the grid is
//! overflow. With the amount fixed, every mm³ lies in exactly one of three
//! places (the cooling surface, the overflow area, beyond the grid), and
//! moving material from the overflow area to beyond the grid never makes
//! `cover_over` fall.
//!
//! `lost_h` is taken here as the amount less what the grid holds at `h`,
//! not as the model's own sum of its deposit and sink losses, and the S-con
//! term is written out from the spec's formula.

use super::support::*;
use proptest::prelude::*;
use timplan::geom::Point;
use timplan::model::objective::{Weights, coverage_terms};
use timplan::path::Path;

/// Points over the 30 × 20 mm domain and 8 mm beyond it on every side, so
/// that many strokes lay paste off the grid.
fn point() -> impl Strategy<Value = Point> {
    (-8.0..38.0f64, -8.0..28.0f64).prop_map(|(x, y)| [x, y])
}

fn strokes() -> impl Strategy<Value = Vec<Vec<Point>>> {
    prop::collection::vec(prop::collection::vec(point(), 2..=7), 1..=3)
}

/// A cooling rectangle somewhere in the domain, at least 4 × 4 mm.
fn cooling() -> impl Strategy<Value = Vec<Point>> {
    (0.0..20.0f64, 0.0..12.0f64, 4.0..10.0f64, 4.0..8.0f64)
        .prop_map(|(x, y, w, h)| rect(x, y, x + w, y + h))
}

fn product(cool: Vec<Point>, cell_mm: f64, tolerances: bool, f_area: Option<&str>) -> ProductText {
    let mut p = ProductText::cooled_all_over(30.0, 20.0, cell_mm);
    p.cooling = vec![(cool, vec![])];
    p.tolerances_mm = tolerances.then_some((0.4, 0.6));
    if let Some(f) = f_area {
        p.objective = vec![format!("f_area = {f:?}")];
    }
    p
}

proptest! {
    #![proptest_config(config(40))]

    #[test]
    fn every_mm3_is_inside_outside_or_lost_and_lost_paste_is_overflow(
        strokes in strokes(),
        cool in cooling(),
        cell_mm in prop::sample::select(vec![0.8, 1.0, 1.25]),
        tolerances in any::<bool>(),
        amount_factor in 0.2..3.0f64,
    ) {
        let text = product(cool, cell_mm, tolerances, None);
        let model = text.model();
        let amount = amount_factor * model.default_amount_mm3;
        let (eval, ws) = evaluate(&model, &Path::from_strokes(strokes), Some(amount));
        let m = &eval.metrics;
        let cell2 = model.grid.cell * model.grid.cell;

        // §5 at the narrowest checkpoint: inside + outside = amount, where
        // outside holds the in-grid overflow and everything lost.
        let narrowest = ws.squeeze.checkpoints.last().unwrap();
        let inside: f64 = narrowest.v.iter().zip(&model.masks.cool).map(|(v, c)| v * c).sum();
        let outside_in_grid: f64 = narrowest.v.iter().zip(&model.masks.over).map(|(v, o)| v * o).sum();
        let lost = amount - sum(&narrowest.v);
        prop_assert!(close(inside + outside_in_grid + lost, amount, 1e-9, 0.0));
        prop_assert!(close(m.lost_mm3, lost, 1e-9, 1e-9 * amount), "lost {} vs {lost}", m.lost_mm3);
        if let Some(ratio) = m.overflow_ratio {
            prop_assert!(
                close(inside + ratio * inside, amount, 1e-9, 0.0),
                "inside {inside} · (1 + overflow ratio {ratio}) ≠ amount {amount}"
            );
        }

        // §4.1, S-con with f_con = log: the lost paste wets n_lost cells.
        let cool_sum = sum(&model.masks.cool);
        let log = |x: f64| -(1.0 - x.min(1.0 - 1e-6)).ln();
        let mut comp_over = 0.0;
        for cp in &ws.squeeze.checkpoints {
            let n_lost = (amount - sum(&cp.v)) / (cp.gap_mm * cell2);
            let over: f64 = cp.m_comp.iter().zip(&model.masks.over).map(|(m, o)| m * o).sum();
            comp_over += log(((over + n_lost) / cool_sum).min(1.0));
        }
        prop_assert!(
            close(eval.terms.comp_over, comp_over, 1e-9, 1e-12),
            "comp_over {} vs the spec's {comp_over}", eval.terms.comp_over
        );
    }

    #[test]
    fn moving_paste_from_the_overflow_area_off_the_grid_never_lowers_cover_over(
        strokes in strokes(),
        cool in cooling(),
        f_area in prop::sample::select(vec![None, Some("lin"), Some("squ"), Some("log")]),
        moves in prop::collection::vec((any::<prop::sample::Index>(), 0.0..=1.0f64), 1..20),
    ) {
        let text = product(cool, 1.0, false, f_area);
        let model = text.model();
        let config = text.product().objective;
        let weights = Weights::new(&model.masks, &config);
        let (_, ws) = evaluate(&model, &Path::from_strokes(strokes), None);
        let cp = &ws.squeeze.checkpoints[0];
        let capacity = cp.gap_mm * model.grid.cell * model.grid.cell;
        let mut m_comp = cp.m_comp.clone();
        let mut lost_cells = (ws.layout.amount_mm3 - sum(&cp.v)) / capacity;
        let over_cells: Vec<usize> = (0..m_comp.len())
            .filter(|&c| model.masks.over[c] > 0.0 && m_comp[c] > 0.0)
            .collect();
        prop_assume!(!over_cells.is_empty());
        let mut before = coverage_terms(&m_comp, lost_cells, &model.masks, &weights, &config)[1];
        for (index, share) in moves {
            // Take a share of what the cell holds off the grid (all of it at 1).
            let c = over_cells[index.index(over_cells.len())];
            let moved = m_comp[c] * share;
            m_comp[c] -= moved;
            if share == 1.0 {
                m_comp[c] = 0.0;
            }
            lost_cells += moved;
            let after = coverage_terms(&m_comp, lost_cells, &model.masks, &weights, &config)[1];
            prop_assert!(
                after >= before - 1e-12,
                "cover_over fell from {before} to {after} when {moved} cells' worth left the grid from cell {c}"
            );
            before = after;
        }
    }
}

/// A path that lays nothing loses all of the amount: its coverage is 0 and
/// `cover_over` is 1, the worst overflow term there is (spec §2, §4.1).
#[test]
fn a_path_that_lays_nothing_scores_the_worst_overflow_not_zero() {
    let model = product(rect(5.0, 5.0, 25.0, 15.0), 1.0, false, None).model();
    let empty = Path::default();
    assert!(empty.lays_nothing());
    let (eval, _) = evaluate(&model, &empty, None);
    let worst = -(1.0 - (1.0 - 1e-6f64)).ln(); // log(1), spec §4
    assert_eq!(eval.metrics.coverage, 0.0);
    assert!(close(
        eval.metrics.lost_mm3,
        model.default_amount_mm3,
        1e-12,
        0.0
    ));
    assert!(
        close(eval.terms.comp_over, worst, 1e-12, 0.0),
        "{}",
        eval.terms.comp_over
    );
    assert!(eval.objective >= worst);
    assert!(!eval.metrics.converged);
}
