//! A group of cooling regions is optimized on the whole product's cells
//! (`docs/optimizer.md`, "Products with separate cooling regions"): its
//! window starts on a line of the whole grid, so a stroke scored in the
//! group touches the same partial edge cells as on the whole product, and
//! what the initial-overflow term (w 1000) says of it in the group it says
//! on the whole. Before, the windows started a bead width off the pads,
//! between grid lines: a path scored clean in its group could cost 0.74 on
//! the whole product, which is how `--select crosscheck` came to deliver a
//! path worse under both models than the default.

use timplan::model::{Model, ModelOptions};
use timplan::path::Path;
use timplan::product::Product;

/// Two pads whose edges fall between the grid lines (cells of 1.4 mm).
const TWO_PADS: &str = r#"
name = "two pads"
[domain]
width = 70.0
height = 35.0
[process]
gap = 0.4
bead_width = 2.0
[[cooling]]
outer = [[5.0, 5.0], [30.0, 5.0], [30.0, 30.0], [5.0, 30.0]]
[[cooling]]
outer = [[40.0, 8.0], [65.0, 8.0], [65.0, 27.0], [40.0, 27.0]]
"#;

#[test]
fn a_group_is_scored_on_the_whole_products_cells() {
    let product = Product::from_toml_str(TWO_PADS, "two.toml").unwrap();
    let whole = Model::new(&product, ModelOptions::default());
    let cell = product.domain.cell;
    let groups = product.cooling_groups();
    assert_eq!(groups.len(), 2);
    let mut compared = 0;
    for (index, group) in groups.iter().enumerate() {
        let (sub, origin) = product.group_product(index, group);
        let part = Model::new(&sub, ModelOptions::default());
        // Strokes across the pad at many offsets from its edges: their
        // beads touch the partial edge cells or keep clear of them.
        let pad = product.cooling[group.regions[0]].bounds();
        for step in 0..24 {
            let inset = 0.3 + 0.1 * step as f64;
            let y = 0.5 * (pad[1] + pad[3]);
            let stroke = vec![[pad[0] + inset, y], [pad[2] - inset, y]];
            let local: Vec<[f64; 2]> = stroke
                .iter()
                .map(|p| [p[0] - origin[0], p[1] - origin[1]])
                .collect();
            let in_group = part
                .evaluate(&Path::from_strokes(vec![local]), &mut part.workspace())
                .unwrap();
            let on_whole = whole
                .evaluate(&Path::from_strokes(vec![stroke]), &mut whole.workspace())
                .unwrap();
            assert_eq!(
                in_group.terms.init_over == 0.0,
                on_whole.terms.init_over == 0.0,
                "group {index}, inset {inset}: {} in the group, {} on the whole",
                in_group.terms.init_over,
                on_whole.terms.init_over
            );
            compared += (on_whole.terms.init_over > 0.0) as usize;
        }
        for o in origin {
            let k = o / cell;
            assert!(
                (k - k.round()).abs() < 1e-9,
                "origin {origin:?} off the grid"
            );
        }
        for o in origin {
            let k = o / cell;
            assert!(
                (k - k.round()).abs() < 1e-9,
                "origin {origin:?} off the grid"
            );
        }
    }
    // Both kinds of stroke were seen: some touch a partial cell.
    assert!(compared > 0 && compared < 48, "{compared}");
}
