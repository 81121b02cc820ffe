//! Bad product files are refused with a message that names the file, the
//! place (line:column), the region or field, and what is wrong
//! (`docs/model.md §1`; split tables: `docs/optimizer.md`, "Split
//! products"). One file per rule in `tests/data/bad-products/`, each
//! opening with a comment that says why it is bad.

use std::path::PathBuf;

use timplan::product::Product;

fn bad_products_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/bad-products"
    ))
}

/// The refusal of `tests/data/bad-products/<name>.toml`, as the user sees it.
fn refusal(name: &str) -> String {
    let path = bad_products_dir().join(format!("{name}.toml"));
    match Product::load(&path) {
        Ok(_) => panic!("{name}.toml was accepted"),
        Err(e) => {
            let message = e.to_string();
            let file = path.display().to_string();
            assert!(
                message.starts_with(&format!("{file}:")),
                "{message:?} does not start with the file name {file:?}"
            );
            message[file.len()..].to_string()
        }
    }
}

/// `rest` is the message after the file name: `:line:column: ...`.
fn assert_says(rest: &str, parts: &[&str]) {
    for part in parts {
        assert!(rest.contains(part), "{rest:?} lacks {part:?}");
    }
}

#[test]
fn every_bad_product_is_refused_naming_its_file() {
    let mut count = 0;
    for entry in std::fs::read_dir(bad_products_dir()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        refusal(&name);
        count += 1;
    }
    assert!(count >= 40, "only {count} bad products");
}

// --- keys, syntax, types -------------------------------------------------

#[test]
fn unknown_top_level_key_is_named_with_the_accepted_keys() {
    assert_says(
        &refusal("unknown-key-top"),
        &[
            ":12:3:",
            "unknown key `colling` at the top level",
            "accepted keys: name, drawing, domain, process, cooling, taboo, objective, split",
        ],
    );
}

#[test]
fn unknown_region_key_names_the_region() {
    assert_says(
        &refusal("unknown-key-region"),
        &[
            ":13:1:",
            "unknown key `outr` in taboo[0]",
            "accepted keys: name, outer, holes, circle",
        ],
    );
}

#[test]
fn unknown_circle_key_names_the_circle_table() {
    assert_says(
        &refusal("unknown-key-circle"),
        &[
            ":13:33:",
            "unknown key `r` in taboo[0].circle",
            "accepted keys: center, radius",
        ],
    );
}

#[test]
fn unknown_process_key_lists_the_process_keys() {
    assert_says(
        &refusal("unknown-key-process"),
        &[
            ":8:1:",
            "unknown key `gap_mm` in process",
            "gap, gap_min, gap_max, bead_width, amount_factor",
        ],
    );
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    assert_says(
        &refusal("toml-syntax"),
        &[":10:11:", "TOML syntax", "expected `]`"],
    );
}

#[test]
fn string_where_a_number_belongs_is_refused() {
    assert_says(
        &refusal("wrong-type"),
        &[":8:7:", "process.gap must be a number, found a string"],
    );
}

#[test]
fn vertex_with_three_coordinates_is_refused() {
    assert_says(
        &refusal("point-with-three-numbers"),
        &[
            ":11:22:",
            "cooling[0].outer[1] must have exactly 2 numbers, found 3",
        ],
    );
}

#[test]
fn nan_and_inf_are_refused() {
    assert_says(
        &refusal("non-finite-number"),
        &[
            ":13:42:",
            "taboo[0].circle.radius must be a finite number, found nan",
        ],
    );
}

#[test]
fn missing_table_and_missing_key_are_named() {
    assert_says(
        &refusal("missing-domain"),
        &["needs a [domain] table", "`width` and `height`"],
    );
    assert_says(&refusal("missing-gap"), &[":7:1:", "[process] needs `gap`"]);
}

// --- rings and regions ---------------------------------------------------

#[test]
fn self_intersecting_ring_names_the_crossing_edges() {
    assert_says(
        &refusal("self-intersecting-ring"),
        &[
            ":11:9:",
            "cooling[0] (polygon)",
            "the outer ring intersects itself",
            "edge [5, 5]→[35, 25] meets edge [35, 5]→[5, 25]",
        ],
    );
}

#[test]
fn ring_with_two_distinct_vertices_is_refused() {
    assert_says(
        &refusal("too-few-vertices"),
        &["cooling[0] (polygon)", "2 distinct vertices", "at least 3"],
    );
}

#[test]
fn collinear_ring_has_zero_area() {
    assert_says(
        &refusal("zero-area"),
        &[":11:9:", "cooling[0] (polygon)", "zero area"],
    );
}

#[test]
fn hole_outside_its_ring_is_refused() {
    assert_says(
        &refusal("hole-outside-ring"),
        &[
            ":12:9:",
            "cooling[0] (polygon)",
            "hole 0 is not inside the outer ring",
        ],
    );
}

#[test]
fn hole_crossing_its_ring_is_refused() {
    assert_says(
        &refusal("hole-crossing-ring"),
        &[
            "cooling[0] (polygon)",
            "hole 1 is not inside the outer ring",
            "crosses it",
        ],
    );
}

#[test]
fn overlapping_cooling_regions_name_both_and_the_common_area() {
    // The pads share [15, 20] × [5, 25]: 100 mm².
    assert_says(
        &refusal("cooling-overlap"),
        &[
            ":12:1:",
            "cooling[1] (polygon) overlaps cooling[0] (polygon)",
            "100.000000 mm² in common",
        ],
    );
}

#[test]
fn overlapping_taboo_circles_are_refused() {
    assert_says(
        &refusal("taboo-overlap"),
        &[":16:1:", "taboo[2] (circle) overlaps taboo[0] (circle)"],
    );
}

#[test]
fn taboo_zone_over_the_cooling_surface_is_refused() {
    // [34, 35] × [10, 20] lies on the pad: 10 mm².
    assert_says(
        &refusal("taboo-over-cooling"),
        &[
            ":12:1:",
            "taboo[0] (polygon) overlaps the cooling surface cooling[0] (polygon)",
            "10.000000 mm² in common",
        ],
    );
}

#[test]
fn region_past_the_domain_edge_is_refused_with_the_area_outside() {
    // [40, 45] × [5, 25] is outside: 100 of 800 mm².
    assert_says(
        &refusal("region-outside-domain"),
        &[
            ":10:1:",
            "cooling[0] (polygon) lies partly outside the domain [0, 40] × [0, 30] mm",
            "100.000000 mm² of its 800.000000 mm²",
        ],
    );
}

#[test]
fn circle_past_the_domain_corner_is_refused() {
    assert_says(
        &refusal("circle-outside-domain"),
        &[
            ":13:1:",
            "cooling[1] (circle) lies partly outside the domain",
        ],
    );
}

#[test]
fn taboo_circle_past_the_domain_corner_is_clipped_and_said() {
    // docs/cad.md: a screw's clear zone at the part's edge is clipped, not
    // refused; a quarter of it stays, and the note says how much went.
    let text = "name = \"p\"\n[domain]\nwidth = 40.0\nheight = 30.0\ncell = 0.8\n\
                [process]\ngap = 0.5\nbead_width = 2.0\n\
                [[cooling]]\nouter = [[5.0, 5.0], [35.0, 5.0], [35.0, 25.0], [5.0, 25.0]]\n\
                [[taboo]]\nname = \"M3 corner\"\ncircle = { center = [0.0, 0.0], radius = 1.5 }\n";
    let (product, notes) = Product::from_toml_str_with_notes(text, "p.toml").unwrap();
    let zone = &product.taboo[0];
    let full = 32.0 * 1.5f64.powi(2) * (2.0 * std::f64::consts::PI / 64.0).sin();
    assert!(
        (zone.area_mm2() - full / 4.0).abs() < 1e-9,
        "{} vs {}",
        zone.area_mm2(),
        full / 4.0
    );
    assert!(zone.circle.is_none(), "a clipped circle is a polygon");
    assert_eq!(zone.name.as_deref(), Some("M3 corner"));
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("taboo[0] \"M3 corner\" (circle) sticks out of the domain")
            && notes[0].contains("clipped to it"),
        "{notes:?}"
    );
}

#[test]
fn product_without_cooling_surface_is_refused() {
    assert_says(
        &refusal("no-cooling"),
        &["no cooling surface", "[[cooling]]"],
    );
}

#[test]
fn region_shape_must_be_polygon_or_circle() {
    assert_says(
        &refusal("outer-and-circle"),
        &[
            ":12:10:",
            "cooling[0]",
            "either `outer` (a polygon) or `circle`, not both",
        ],
    );
    assert_says(
        &refusal("region-without-shape"),
        &[
            ":12:1:",
            "taboo[0] needs `outer = [[x, y], ...]`",
            "or `circle = {",
        ],
    );
    assert_says(
        &refusal("circle-with-holes"),
        &[
            ":12:9:",
            "cooling[0] (circle)",
            "`holes` belong to polygons",
        ],
    );
}

// --- domain and process --------------------------------------------------

#[test]
fn non_positive_sizes_are_refused_naming_the_field() {
    for (file, place, says) in [
        (
            "width-zero",
            ":4:9:",
            "domain.width must be > 0 mm, found 0",
        ),
        (
            "height-negative",
            ":5:10:",
            "domain.height must be > 0 mm, found -30",
        ),
        ("cell-zero", ":6:8:", "domain.cell must be > 0 mm, found 0"),
        ("gap-zero", ":8:7:", "process.gap must be > 0 mm, found 0"),
        (
            "bead-width-negative",
            ":9:14:",
            "process.bead_width must be > 0 mm, found -2",
        ),
        (
            "amount-factor-zero",
            ":10:17:",
            "process.amount_factor must be > 0, found 0",
        ),
        (
            "gap-min-zero",
            ":9:11:",
            "process.gap_min must be > 0 mm, found 0",
        ),
    ] {
        assert_says(&refusal(file), &[place, says]);
    }
}

#[test]
fn one_gap_bound_alone_is_refused() {
    for (file, field) in [
        ("gap-min-alone", "process.gap_min"),
        ("gap-max-alone", "process.gap_max"),
    ] {
        assert_says(
            &refusal(file),
            &[
                ":9:11:",
                &format!("{field} is given alone"),
                "both process.gap_min and process.gap_max",
            ],
        );
    }
}

#[test]
fn gap_outside_its_band_is_refused() {
    assert_says(
        &refusal("gap-min-above-gap"),
        &[
            ":9:11:",
            "process.gap_min = 0.55 is larger than process.gap = 0.5",
            "0 < gap_min ≤ gap ≤ gap_max",
        ],
    );
    assert_says(
        &refusal("gap-above-gap-max"),
        &[
            ":10:11:",
            "process.gap_max = 0.45 is smaller than process.gap = 0.5",
            "0 < gap_min ≤ gap ≤ gap_max",
        ],
    );
}

#[test]
fn grid_beyond_the_cell_limit_is_refused() {
    assert_says(
        &refusal("grid-too-large"),
        &[
            ":6:8:",
            "domain.cell = 0.001 mm makes a grid of 40000 × 30000 cells",
            "use a larger cell",
        ],
    );
}

#[test]
fn objective_strategy_and_weights_are_checked() {
    assert_says(
        &refusal("objective-bad-strategy"),
        &[
            ":13:9:",
            "objective.f_con = \"lin\" is not accepted; accepted: con, log",
        ],
    );
    assert_says(
        &refusal("objective-negative-weight"),
        &[":13:15:", "objective.w_comp_over must be ≥ 0, found -1"],
    );
}

// --- split tables ----------------------------------------------------------

#[test]
fn split_window_needs_positive_size() {
    assert_says(
        &refusal("split-window-empty"),
        &[
            ":12:1:",
            "split[0].window [20, 0, 20, 30] has no positive size",
        ],
    );
}

#[test]
fn split_window_must_lie_in_the_domain() {
    assert_says(
        &refusal("split-window-outside-domain"),
        &[
            ":12:1:",
            "split[0].window [0, 0, 20, 35] reaches outside the domain [0, 40] × [0, 30] mm",
        ],
    );
}

#[test]
fn split_windows_must_not_overlap() {
    // [20, 22] × [0, 30]: 60 mm².
    assert_says(
        &refusal("split-windows-overlap"),
        &[
            ":14:1:",
            "split[1].window [20, 0, 40, 30] overlaps split[0].window [0, 0, 22, 30]",
            "60 mm² in common",
        ],
    );
}

#[test]
fn stitch_point_must_be_one_point() {
    assert_says(
        &refusal("split-stitch-mismatch"),
        &[
            ":15:1:",
            "split[0].end [20, 15] and split[1].start [20, 15.5] are 0.5 mm apart",
        ],
    );
}

#[test]
fn stitch_point_must_lie_in_both_windows() {
    assert_says(
        &refusal("split-stitch-outside-window"),
        &[
            ":15:1:",
            "stitch point split[0].end = split[1].start [18, 15] lies outside split[1].window",
        ],
    );
}

#[test]
fn fixed_start_must_lie_in_its_window() {
    assert_says(
        &refusal("split-start-outside-window"),
        &[
            ":12:1:",
            "split[0].start [25, 15] lies outside split[0].window [0, 0, 20, 30]",
        ],
    );
}

#[test]
fn split_window_needs_cooling_surface() {
    assert_says(
        &refusal("split-window-without-cooling"),
        &[
            ":14:1:",
            "split[1].window [35, 0, 40, 30] holds no cooling surface",
        ],
    );
}

#[test]
fn split_window_needs_four_numbers() {
    assert_says(
        &refusal("split-window-three-numbers"),
        &[
            ":13:10:",
            "split[0].window must have exactly 4 numbers, found 3",
        ],
    );
}

#[test]
fn regions_written_as_a_single_table_are_refused_with_the_right_syntax() {
    assert_says(
        &refusal("cooling-as-table"),
        &[
            ":10:1:",
            "cooling must be an array of tables (write [[cooling]]), found a table",
        ],
    );
}

#[test]
fn unknown_objective_key_lists_the_weights_and_strategies() {
    assert_says(
        &refusal("unknown-key-objective"),
        &[
            ":13:1:",
            "unknown key `w_tab` in objective",
            "w_comp_cool, w_comp_over, w_comp_tab, w_init_over, w_void_bin, w_void_area, w_machine, f_con, f_area, f_init",
        ],
    );
}

#[test]
fn self_intersecting_hole_is_refused() {
    assert_says(
        &refusal("hole-self-intersecting"),
        &[
            ":14:3:",
            "cooling[0] (polygon): hole 1 intersects itself",
            "edge [20, 10]→[24, 14] meets edge [24, 10]→[20, 14]",
        ],
    );
}

#[test]
fn absurd_sizes_are_refused_rather_than_overflowing() {
    assert_says(
        &refusal("domain-too-large"),
        &[
            ":4:9:",
            "domain.width = 1e300 mm is beyond the supported 1000000 mm",
        ],
    );
    assert_says(
        &refusal("circle-radius-tiny"),
        &[
            ":13:10:",
            "taboo[0] (circle): radius 1e-300 mm is too small",
            "1 distinct vertices",
        ],
    );
}

#[test]
fn a_region_wholly_outside_the_domain_is_said_to_be_wholly_outside() {
    let text = "name = \"x\"\n[domain]\nwidth = 40.0\nheight = 30.0\n[process]\ngap = 0.5\n\
                bead_width = 2.0\n[[cooling]]\nouter = [[5.0, 5.0], [20.0, 5.0], [20.0, 20.0], [5.0, 20.0]]\n\
                [[cooling]]\nouter = [[50.0, 5.0], [76.0, 5.0], [76.0, 25.0], [50.0, 25.0]]\n";
    let err = Product::from_toml_str(text, "wholly.toml")
        .expect_err("a region beyond the domain")
        .to_string();
    assert!(
        err.contains("cooling[1] (polygon) lies wholly outside the domain")
            && err.contains("520.000000 mm² of its 520.000000 mm²"),
        "{err}"
    );
}

// --- region floors (docs/model.md §4.5) -----------------------------------

#[test]
fn a_floor_of_zero_is_refused_with_the_accepted_range() {
    assert_says(
        &refusal("min-coverage-zero"),
        &[
            ":13:16:",
            "cooling[0].min_coverage (\"pad\") must be a share of the region in (0, 1], found 0",
        ],
    );
}

#[test]
fn a_floor_given_as_a_percentage_says_so() {
    assert_says(
        &refusal("min-coverage-percent"),
        &[
            ":15:16:",
            "cooling[1].min_coverage (\"pad B\") must be a share of the region in (0, 1], found 90",
            "a share, not a percentage: 0.9 for 90 %",
        ],
    );
}

#[test]
fn a_floor_as_text_is_refused() {
    assert_says(
        &refusal("min-coverage-string"),
        &[
            ":12:16:",
            "cooling[0].min_coverage must be a number, found a string",
        ],
    );
}

#[test]
fn a_floor_on_a_taboo_zone_is_refused_as_such() {
    assert_says(
        &refusal("min-coverage-taboo"),
        &[
            ":15:16:",
            "taboo[0].min_coverage: a floor is the share of a cooling region",
            "a taboo zone has none",
        ],
    );
}
