//! Region floors (`docs/model.md §4.5`): a cooling region given
//! `min_coverage = m_r` adds `L_floor = 100 · Σ_r max(0, m_r − cov_r)` to
//! `L`, `cov_r` read at the widest checkpoint on the region's own mask, and
//! a path that leaves any such region below its floor is not converged,
//! under both models. A product without floors scores as before.

use timplan::model::{Evaluation, Model, ModelOptions, Routing, Workspace};
use timplan::path::Path;
use timplan::product::Product;

/// Two pads on 1 mm cells, their edges on cell lines, so that each pad's
/// mask is 1 on its cells and 0 elsewhere: A is 16 × 8 mm at (1, 1), B is
/// 4 × 4 mm at (19, 3). `floors` are the pads' `min_coverage` lines.
fn two_pads(floors: [Option<f64>; 2]) -> Product {
    let floor = |m: Option<f64>| m.map_or_else(String::new, |m| format!("min_coverage = {m:?}\n"));
    let text = format!(
        "name = \"two pads\"\n[domain]\nwidth = 24.0\nheight = 10.0\ncell = 1.0\n\
         [process]\ngap = 0.5\nbead_width = 2.0\n\
         [[cooling]]\nname = \"A\"\nouter = [[1, 1], [17, 1], [17, 9], [1, 9]]\n{}\
         [[cooling]]\nname = \"B\"\nouter = [[19, 3], [23, 3], [23, 7], [19, 7]]\n{}",
        floor(floors[0]),
        floor(floors[1])
    );
    Product::from_toml_str(&text, "two-pads.toml").unwrap()
}

/// Pad A's cells and pad B's, as (ix, iy) ranges.
const PADS: [([usize; 2], [usize; 2]); 2] = [([1, 17], [1, 9]), ([19, 23], [3, 7])];

/// A serpentine over pad A alone, at the amount that fills A: B is left
/// nearly dry, while the total coverage (A is 8/9 of the surface) stays
/// above 80 %.
fn over_pad_a() -> Path {
    let mut path = Path::from_strokes(vec![vec![
        [2.5, 2.0],
        [15.5, 2.0],
        [15.5, 4.0],
        [2.5, 4.0],
        [2.5, 6.0],
        [15.5, 6.0],
        [15.5, 8.0],
        [2.5, 8.0],
    ]]);
    path.amount_mm3 = Some(128.0 * 0.5);
    path
}

fn evaluate(product: &Product, routing: Routing) -> (Evaluation, Workspace) {
    let model = Model::new(
        product,
        ModelOptions {
            routing,
            ..ModelOptions::default()
        },
    );
    let mut ws = model.workspace();
    let e = model.evaluate(&over_pad_a(), &mut ws).unwrap();
    (e, ws)
}

/// `cov_r` by hand: the mean of the widest checkpoint's `M_comp` over the
/// pad's cells (the pad's mask is 1 there and 0 elsewhere).
fn cov_by_hand(ws: &Workspace, pad: usize) -> f64 {
    let nx = 24;
    let m = &ws.squeeze.checkpoints[0].m_comp;
    let ([x0, x1], [y0, y1]) = PADS[pad];
    let mut sum = 0.0;
    for iy in y0..y1 {
        for ix in x0..x1 {
            sum += m[iy * nx + ix];
        }
    }
    sum / ((x1 - x0) * (y1 - y0)) as f64
}

#[test]
fn the_floor_term_is_the_shortfall_below_each_floor_times_100() {
    for routing in [Routing::Heuristic, Routing::HeleShaw] {
        let (plain, _) = evaluate(&two_pads([None, None]), routing);
        let floors = [Some(0.95), Some(0.9)];
        let (e, ws) = evaluate(&two_pads(floors), routing);
        let cov = [cov_by_hand(&ws, 0), cov_by_hand(&ws, 1)];
        // The case is one that tests something: B is short of its floor.
        assert!(cov[1] < 0.5, "{routing:?}: B at {}", cov[1]);
        let shortfall: f64 = (0..2).map(|r| (floors[r].unwrap() - cov[r]).max(0.0)).sum();
        let floor = e.terms.floor.expect("a product with floors has the term");
        assert!(
            (floor - shortfall).abs() < 1e-12,
            "{routing:?}: {floor} against {shortfall}"
        );
        // Every other term is the product's without floors, and L adds
        // w_floor · floor to its L.
        assert_eq!(plain.terms.floor, None);
        assert_eq!(e.terms.entries(), plain.terms.entries(), "{routing:?}");
        assert_eq!(e.objective, plain.objective + 100.0 * floor, "{routing:?}");
        let missed = (0..2).filter(|&r| cov[r] < floors[r].unwrap()).count();
        assert_eq!(e.metrics.floors_missed, missed, "{routing:?}");
    }
}

#[test]
fn a_missed_floor_makes_a_path_unconverged() {
    for routing in [Routing::Heuristic, Routing::HeleShaw] {
        // Without floors the path is usable: 80 % of the total is covered.
        let (plain, _) = evaluate(&two_pads([None, None]), routing);
        assert!(
            plain.metrics.coverage >= 0.8,
            "{routing:?}: {:?}",
            plain.metrics
        );
        assert!(plain.metrics.converged, "{routing:?}: {:?}", plain.metrics);
        // A floor on B, which the path leaves dry, refuses it; the metrics
        // of §5 are unchanged.
        let (e, _) = evaluate(&two_pads([None, Some(0.5)]), routing);
        assert!(!e.metrics.converged, "{routing:?}");
        assert_eq!(e.metrics.floors_missed, 1);
        assert_eq!(e.metrics.coverage, plain.metrics.coverage);
        assert_eq!(
            (e.metrics.taboo, e.metrics.void),
            (plain.metrics.taboo, plain.metrics.void)
        );
        // A floor on A, which the path covers, changes nothing but the term.
        let (a, ws) = evaluate(&two_pads([Some(0.9), None]), routing);
        assert!(cov_by_hand(&ws, 0) >= 0.9);
        assert_eq!(a.terms.floor, Some(0.0));
        assert_eq!(a.metrics, plain.metrics, "{routing:?}");
        assert_eq!(a.objective, plain.objective, "{routing:?}");
    }
}

#[test]
fn the_coarse_model_carries_the_floors_on_its_wider_cells() {
    let product = two_pads([Some(0.95), Some(0.9)]);
    let model = Model::new(&product, ModelOptions::default());
    let coarse = model.coarsened(2);
    let floors = &coarse.masks.floors;
    assert_eq!(floors.len(), 2);
    assert_eq!((floors[0].region, floors[1].region), (0, 1));
    // The same areas on cells twice as wide: 128 and 16 mm².
    assert!((floors[0].mask.sum() * 4.0 - 128.0).abs() < 1e-9);
    assert!((floors[1].mask.sum() * 4.0 - 16.0).abs() < 1e-9);
    let e = coarse
        .evaluate(&over_pad_a(), &mut coarse.workspace())
        .unwrap();
    assert!(e.terms.floor.unwrap() > 0.0);
}
