//! Accepted product files: what loading makes of them (`docs/model.md §1`),
//! where the touching-is-allowed boundary lies, and split sub-products
//! (`docs/optimizer.md`, "Split products"). Refusals are in
//! `tests/product_errors.rs`.

use super::*;

const HEAD: &str = "name = \"pad\"\n[domain]\nwidth = 40\nheight = 30\n\
                    [process]\ngap = 0.5\nbead_width = 2.0\n";

fn load(body: &str) -> Product {
    Product::from_toml_str(&format!("{HEAD}{body}"), "t.toml").unwrap()
}

fn refused(body: &str) -> String {
    match Product::from_toml_str(&format!("{HEAD}{body}"), "t.toml") {
        Ok(_) => panic!("accepted:\n{body}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn defaults_are_those_of_the_spec() {
    let p = load("[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n");
    // cell = max(width, height)/50; integers read as numbers.
    assert_eq!(
        p.domain,
        Domain {
            width: 40.0,
            height: 30.0,
            cell: 0.8
        }
    );
    assert_eq!(p.process.amount_factor, 1.0);
    assert!(!p.process.has_tolerances());
    assert_eq!(p.objective, ObjectiveConfig::default());
    assert!(p.taboo.is_empty() && p.splits.is_empty());
    assert_eq!(p.name, "pad");
}

#[test]
fn rings_are_normalised_outer_ccw_holes_cw_without_closing_vertex() {
    // Outer given clockwise and closed, hole given counter-clockwise.
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [5, 25], [35, 25], [35, 5], [5, 5]]\n\
         holes = [[[10, 10], [12, 10], [12, 12], [10, 12]]]\n",
    );
    let region = &p.cooling[0];
    assert_eq!(
        region.outer,
        vec![[35.0, 5.0], [35.0, 25.0], [5.0, 25.0], [5.0, 5.0]]
    );
    assert_eq!(
        region.holes,
        vec![vec![[10.0, 12.0], [12.0, 12.0], [12.0, 10.0], [10.0, 10.0]]]
    );
    assert_eq!(region.area_mm2(), 600.0 - 4.0);
    assert_eq!(
        (region.kind, region.index, region.circle),
        (RegionKind::Cooling, 0, None)
    );
}

#[test]
fn circle_becomes_the_regular_64_gon_and_keeps_its_circle() {
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n\
         [[taboo]]\ncircle = { center = [2.5, 2.5], radius = 1.5 }\n",
    );
    let zone = &p.taboo[0];
    assert_eq!(
        zone.circle,
        Some(Circle {
            center: [2.5, 2.5],
            radius: 1.5
        })
    );
    assert_eq!(zone.outer.len(), 64);
    assert_eq!(zone.outer[0], [4.0, 2.5]);
    let quarter = zone.outer[16];
    assert!((quarter[0] - 2.5).abs() < 1e-15 && quarter[1] == 4.0);
    assert_eq!(zone.label(), "taboo[0] (circle)");
}

#[test]
fn process_objective_and_splits_are_read() {
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n\
         [objective]\nw_void_bin = 10\nf_con = \"con\"\nf_area = \"squ\"\nf_init = \"none\"\n\
         [[split]]\nwindow = [0, 0, 20, 30]\nstart = [5, 5]\nend = [20, 15]\n\
         [[split]]\nwindow = [20, 0, 40, 30]\nstart = [20.0000000000001, 15]\n",
    );
    assert_eq!(p.objective.w_void_bin, 10.0);
    assert_eq!(p.objective.w_comp_tab, 100.0);
    assert_eq!(
        (p.objective.f_con, p.objective.f_area, p.objective.f_init),
        (Weighting::Con, Weighting::Squ, Weighting::None)
    );
    assert_eq!(p.splits.len(), 2);
    assert_eq!(p.splits[0].end, Some([20.0, 15.0]));
    assert_eq!(p.splits[1].end, None);

    let text = format!("{HEAD}[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n")
        .replace(
            "gap = 0.5",
            "gap = 0.5\ngap_min = 0.4\ngap_max = 0.65\namount_factor = 1.2",
        );
    let p = Product::from_toml_str(&text, "t.toml").unwrap();
    assert_eq!(p.process.checkpoints(), vec![0.65, 0.4]);
    assert_eq!(p.process.amount_factor, 1.2);
}

#[test]
fn regions_may_touch_along_an_edge_or_at_a_point() {
    // Two pads share the edge x = 20; a taboo strip touches the pad along
    // x = 35 with a vertex in the middle of the pad's edge; a screw hole
    // sits in a hole of the pad; a region touches the domain's edge.
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [20, 5], [20, 25], [5, 25]]\n\
         [[cooling]]\nouter = [[20, 5], [35, 5], [35, 25], [20, 25]]\n\
         holes = [[[24, 9], [30, 9], [30, 15], [24, 15]]]\n\
         [[taboo]]\nouter = [[35, 10], [40, 10], [40, 20], [35, 20], [35, 15.000000001]]\n\
         [[taboo]]\ncircle = { center = [27, 12], radius = 3 }\n\
         [[taboo]]\nouter = [[0, 0], [5, 0], [5, 5]]\n",
    );
    assert_eq!((p.cooling.len(), p.taboo.len()), (2, 3));
}

#[test]
fn touching_along_a_slanted_edge_with_a_vertex_on_it_is_not_overlap() {
    // The second pad has a vertex on the first pad's slanted edge P–Q.
    // geo's booleans round to a fixed-point grid and report slivers of up to
    // ~2.4e-7 mm² here, above 1e-9 of either pad's area: still touching.
    for k in 1..200 {
        let (t, k) = (k as f64 / 201.0, k as f64);
        let (p, q) = ([10.0 + 0.013 * k, 5.0], [16.37, 23.0 - 0.011 * k]);
        let m = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        let body = format!(
            "[[cooling]]\nouter = [[5, 5], {p:?}, {q:?}, [5, {}]]\n\
             [[cooling]]\nouter = [{p:?}, [30, 5], [30, {}], {q:?}, {m:?}]\n",
            q[1], q[1]
        );
        assert_eq!(load(&body).cooling.len(), 2);
    }
}

#[test]
fn an_overlap_of_a_micrometre_is_still_overlap() {
    let e = refused(
        "[[cooling]]\nouter = [[5, 5], [20.001, 5], [20.001, 25], [5, 25]]\n\
         [[cooling]]\nouter = [[20, 5], [35, 5], [35, 25], [20, 25]]\n",
    );
    assert!(
        e.contains("cooling[1] (polygon) overlaps cooling[0] (polygon)"),
        "{e}"
    );
}

fn split_product() -> Product {
    // A U: bar [5, 35] × [5, 12], arms [5, 15] and [25, 35] × [12, 25]
    // (470 mm²). No explicit cell: the whole product's is 40/50 = 0.8, a
    // window's own default would differ.
    load(
        "[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [25, 25], [25, 12], [15, 12], \
         [15, 25], [5, 25]]\n\
         [[taboo]]\ncircle = { center = [2.5, 2.5], radius = 1.5 }\n\
         [[taboo]]\ncircle = { center = [37.5, 27.5], radius = 1.5 }\n\
         [[split]]\nwindow = [0, 0, 20, 12]\nend = [20, 8]\n\
         [[split]]\nwindow = [20, 0, 40, 12]\nstart = [20, 8]\n\
         [[split]]\nwindow = [0, 12, 40, 30]\n",
    )
}

fn is_ccw(ring: &[Point]) -> bool {
    crate::geom::ring_signed_area(ring) > 0.0
}

#[test]
fn sub_product_is_its_window_shifted_to_the_origin_with_the_whole_cell() {
    let p = split_product();
    let (sub, origin) = p.sub_product(1).unwrap();
    assert_eq!(origin, [20.0, 0.0]);
    assert_eq!(
        sub.domain,
        Domain {
            width: 20.0,
            height: 12.0,
            cell: 0.8
        }
    );
    assert_eq!((sub.process, sub.objective), (p.process, p.objective));
    assert!(sub.splits.is_empty());
    // [20, 35] × [5, 12] of the bar, shifted by (−20, 0).
    assert_eq!(sub.cooling.len(), 1);
    let near = |a: [f64; 4], b: [f64; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
    assert!(near(sub.cooling[0].bounds(), [0.0, 5.0, 15.0, 12.0]));
    assert!((sub.cooling[0].area_mm2() - 105.0).abs() < 1e-6);
    assert!(is_ccw(&sub.cooling[0].outer));
    assert!(sub.taboo.is_empty());
}

#[test]
fn sub_product_keeps_a_whole_circle_and_splits_a_cut_region_into_pieces() {
    let p = split_product();
    let (left, _) = p.sub_product(0).unwrap();
    assert_eq!(left.taboo.len(), 1);
    assert_eq!(left.taboo[0].circle, p.taboo[0].circle);
    assert_eq!(left.taboo[0].outer, p.taboo[0].outer);

    // Above y = 12 the U is two arms: each becomes a region of its own.
    let (top, origin) = p.sub_product(2).unwrap();
    assert_eq!(origin, [0.0, 12.0]);
    assert_eq!(
        top.domain,
        Domain {
            width: 40.0,
            height: 18.0,
            cell: 0.8
        }
    );
    let mut arms: Vec<&Region> = top.cooling.iter().collect();
    arms.sort_by(|a, b| a.bounds()[0].total_cmp(&b.bounds()[0]));
    let near = |a: [f64; 4], b: [f64; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
    assert_eq!(arms.len(), 2);
    assert!(near(arms[0].bounds(), [5.0, 0.0, 15.0, 13.0]));
    assert!(near(arms[1].bounds(), [25.0, 0.0, 35.0, 13.0]));
    let mut indices: Vec<usize> = arms.iter().map(|r| r.index).collect();
    indices.sort();
    assert_eq!(indices, vec![0, 1]);
    assert!(
        arms.iter()
            .all(|r| is_ccw(&r.outer) && (r.area_mm2() - 130.0).abs() < 1e-6)
    );
    assert_eq!(top.taboo.len(), 1);
    assert_eq!(top.taboo[0].circle.unwrap().center, [37.5, 15.5]);
}

#[test]
fn sub_product_clips_a_hole_as_a_hole() {
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n\
         holes = [[[8, 8], [12, 8], [12, 12], [8, 12]]]\n\
         [[split]]\nwindow = [0, 0, 20, 30]\n[[split]]\nwindow = [20, 0, 40, 30]\n",
    );
    let (left, _) = p.sub_product(0).unwrap();
    let pad = &left.cooling[0];
    assert_eq!(pad.holes.len(), 1);
    assert!(is_ccw(&pad.outer) && !is_ccw(&pad.holes[0]));
    assert!((pad.area_mm2() - (15.0 * 20.0 - 16.0)).abs() < 1e-6);
}

#[test]
fn sub_products_cooling_areas_add_up_to_the_whole() {
    let p = split_product();
    let whole = raster::Masks::new(&p).cooling_area_mm2();
    assert!((whole - 470.0).abs() < 1e-9);
    let parts: f64 = (0..3)
        .map(|i| raster::Masks::new(&p.sub_product(i).unwrap().0).cooling_area_mm2())
        .sum();
    assert!((whole - parts).abs() < 1e-6 * whole, "{whole} vs {parts}");
}

#[test]
fn sub_product_of_a_missing_split_is_an_error() {
    let e = split_product().sub_product(3).unwrap_err().to_string();
    assert!(
        e.contains("split[3] does not exist: the product has 3 [[split]] tables"),
        "{e}"
    );
}

#[test]
fn floors_are_read_per_cooling_region_and_typed_back_out() {
    // docs/model.md §4.5: `min_coverage` on the regions that have one;
    // an integer 1 is a floor of the whole region.
    let p = load(
        "[[cooling]]\nname = \"a\"\nouter = [[5, 5], [15, 5], [15, 25], [5, 25]]\nmin_coverage = 0.95\n\
         [[cooling]]\nouter = [[16, 5], [25, 5], [25, 25], [16, 25]]\n\
         [[cooling]]\ncircle = { center = [30, 15], radius = 3 }\nmin_coverage = 1\n\
         [[taboo]]\ncircle = { center = [37, 27], radius = 1 }\n",
    );
    let floors: Vec<_> = p.cooling.iter().map(|r| r.min_coverage).collect();
    assert_eq!(floors, vec![Some(0.95), None, Some(1.0)]);
    assert_eq!(p.taboo[0].min_coverage, None);
    let text = product_toml(&p, &[]);
    assert_eq!(text.matches("min_coverage = ").count(), 2, "{text}");
    assert_eq!(Product::from_toml_str(&text, "back.toml").unwrap(), p);
    // The masks carry one floor per floored region, with its own mask.
    let masks = Masks::new(&p);
    let got: Vec<_> = masks
        .floors
        .iter()
        .map(|f| (f.region, f.min_coverage))
        .collect();
    assert_eq!(got, vec![(0, 0.95), (2, 1.0)]);
    // 10 × 20 mm on 0.8 mm cells.
    let cell2 = 0.8 * 0.8;
    assert!((masks.floors[0].mask.sum() * cell2 - 200.0).abs() < 1e-9);
    // A product without floors has none.
    let plain = load("[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\n");
    assert!(Masks::new(&plain).floors.is_empty());
}

#[test]
fn a_region_cut_by_a_split_window_keeps_its_floor_on_each_piece() {
    let p = load(
        "[[cooling]]\nouter = [[5, 5], [35, 5], [35, 25], [5, 25]]\nmin_coverage = 0.9\n\
         [[split]]\nwindow = [0, 0, 20, 30]\n[[split]]\nwindow = [20, 0, 40, 30]\n",
    );
    for i in 0..2 {
        let (sub, _) = p.sub_product(i).unwrap();
        assert_eq!(sub.cooling.len(), 1);
        assert_eq!(sub.cooling[0].min_coverage, Some(0.9));
    }
}
