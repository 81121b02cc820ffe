//! Vents (`docs/model.md §1`, Vents): a through-hole lets air out. A bead
//! laid all round a vented boss traps nothing, under either model; round
//! the same boss without the vent it traps the air inside. A vent's cells
//! are those where its own area fraction is at least 0.5, and the keys
//! are read strictly.

mod common;

use timplan::model::{Model, ModelOptions, Routing};
use timplan::path::Path;
use timplan::product::{Masks, Product};

/// A ring pad round a bolt boss: the boss a taboo circle inside the
/// ring's hole, vented or not.
fn ring(vent: bool) -> Product {
    let circle = |r: f64| common::circle_ring([20.0, 20.0], r, 32);
    let text = format!(
        "name = \"ring\"\n[domain]\nwidth = 40.0\nheight = 40.0\n[process]\ngap = 0.25\n\
         bead_width = 1.6\n[[cooling]]\nouter = {}\nholes = [{}]\n[[taboo]]\n\
         circle = {{ center = [20.0, 20.0], radius = 3.0 }}\nvent = {vent}\n",
        circle(16.0),
        circle(5.0)
    );
    Product::from_toml_str(&text, "ring.toml").unwrap()
}

/// A closed square loop round the boss, on the ring.
fn loop_round_the_boss() -> Path {
    Path::from_strokes(vec![vec![
        [20.0, 9.5],
        [30.5, 20.0],
        [20.0, 30.5],
        [9.5, 20.0],
        [20.0, 9.5],
    ]])
}

fn voids(product: &Product, routing: Routing) -> (f64, f64) {
    let model = Model::new(
        product,
        ModelOptions {
            routing,
            ..ModelOptions::default()
        },
    );
    let e = model
        .evaluate(&loop_round_the_boss(), &mut model.workspace())
        .unwrap();
    (e.metrics.void_init, e.metrics.void)
}

#[test]
fn a_loop_round_a_vented_boss_traps_no_air_under_either_model() {
    for routing in [Routing::Heuristic, Routing::HeleShaw] {
        let (init, void) = voids(&ring(true), routing);
        assert_eq!((init, void), (0.0, 0.0), "{routing:?}");
    }
}

#[test]
fn the_same_loop_round_a_boss_without_a_vent_traps_the_air_inside() {
    for routing in [Routing::Heuristic, Routing::HeleShaw] {
        let (init, void) = voids(&ring(false), routing);
        // The loop encloses the hole round the boss: over a fifth of the
        // cooling area at deposit, and still trapped after the squeeze.
        assert!(init > 0.2, "{routing:?}: initial voids {init}");
        assert!(void > 0.2, "{routing:?}: voids {void}");
    }
}

#[test]
fn a_vents_cells_are_those_it_covers_at_least_half() {
    // Cells of 1 mm; the zone covers x 2..4 fully, x 4..4.5 half, and
    // x 1.6..2 less than half, on rows y 2..4.
    let text = "name = \"v\"\n[domain]\nwidth = 10.0\nheight = 10.0\ncell = 1.0\n\
                [process]\ngap = 0.5\nbead_width = 1.0\n[[cooling]]\n\
                outer = [[6.0, 6.0], [9.0, 6.0], [9.0, 9.0], [6.0, 9.0]]\n[[taboo]]\n\
                outer = [[1.6, 2.0], [4.5, 2.0], [4.5, 4.0], [1.6, 4.0]]\nvent = true\n";
    let masks = Masks::new(&Product::from_toml_str(text, "v.toml").unwrap());
    let vented: Vec<(usize, usize)> = (0..masks.vent.len())
        .filter(|&i| masks.vent[i])
        .map(|i| (i % 10, i / 10))
        .collect();
    assert_eq!(vented, vec![(2, 2), (3, 2), (4, 2), (2, 3), (3, 3), (4, 3)]);
}

#[test]
fn a_cooling_regions_holes_vent_with_vent_holes() {
    let text = "name = \"h\"\n[domain]\nwidth = 10.0\nheight = 10.0\ncell = 1.0\n\
                [process]\ngap = 0.5\nbead_width = 1.0\n[[cooling]]\n\
                outer = [[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]]\n\
                holes = [[[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]]\nvent_holes = true\n";
    let masks = Masks::new(&Product::from_toml_str(text, "h.toml").unwrap());
    assert_eq!(masks.vent.iter().filter(|&&v| v).count(), 4);
    assert!(masks.vent[4 * 10 + 4] && masks.vent[5 * 10 + 5]);
}

#[test]
fn a_vent_flag_that_is_not_a_boolean_is_refused_with_its_place() {
    let text = "name = \"v\"\n[domain]\nwidth = 10.0\nheight = 10.0\n\
                [process]\ngap = 0.5\nbead_width = 1.0\n[[cooling]]\n\
                outer = [[6.0, 6.0], [9.0, 6.0], [9.0, 9.0], [6.0, 9.0]]\n[[taboo]]\n\
                circle = { center = [2.0, 2.0], radius = 1.0 }\nvent = \"yes\"\n";
    let e = Product::from_toml_str(text, "v.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("v.toml:12") && e.contains("true or false"),
        "{e}"
    );
    // On a cooling region the key is `vent_holes`: `vent` is unknown there.
    let text = text.replace(
        "[[taboo]]\ncircle = { center = [2.0, 2.0], radius = 1.0 }\nvent = \"yes\"\n",
        "vent = true\n",
    );
    let e = Product::from_toml_str(&text, "v.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("vent"), "{e}");
}
