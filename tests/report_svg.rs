//! The scene picture (`timplan::report::render_svg`): what an engineer reads
//! off it, checked on the SVG text.

mod report_support;

use report_support::*;
use timplan::report::{SceneError, render_svg, thumbnail_svg};

fn rgb(hex: &str) -> [i32; 3] {
    let v = |k: usize| i32::from_str_radix(&hex[1 + 2 * k..3 + 2 * k], 16).unwrap();
    [v(0), v(1), v(2)]
}

#[test]
fn picture_and_thumbnail_are_well_formed_xml() {
    let small = SmallScene::new();
    let svg = render_svg(&small.scene()).unwrap();
    let elements = parse(&svg).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(elements[0].name, "svg");
    assert_eq!(elements[0].attr("xmlns"), "http://www.w3.org/2000/svg");
    parse(&thumbnail_svg(&small.scene()).unwrap()).unwrap();
    // The svg crate's own reader sees no error either.
    let errors = svg::read(&svg)
        .unwrap()
        .filter(|e| matches!(e, svg::parser::Event::Error(_)))
        .count();
    assert_eq!(errors, 0);
}

#[test]
fn one_panel_per_checkpoint_titled_with_its_gap() {
    let small = SmallScene::new();
    let elements = parse(&render_svg(&small.scene()).unwrap()).unwrap();
    let titles: Vec<String> = panels(&elements)
        .into_iter()
        .map(|p| {
            inside(&elements, p)
                .into_iter()
                .find(|k| elements[*k].name == "text")
                .map(|k| elements[k].text.clone())
                .unwrap()
        })
        .collect();
    assert_eq!(
        titles,
        [
            "Target areas",
            "Path",
            "Initial deposit",
            "Squeezed to gap 0.5 mm",
            "Squeezed to gap 0.4 mm"
        ]
    );

    let mut one = small.scene();
    one.checkpoints.truncate(1);
    one.deposit = None;
    one.path = None;
    let elements = parse(&render_svg(&one).unwrap()).unwrap();
    assert_eq!(
        panels(&elements).len(),
        2,
        "target areas and the one checkpoint"
    );
}

#[test]
fn path_points_land_where_the_mm_axes_say() {
    // 10 × 8 mm drawn with its long side 240 px: 24 px per mm, y up.
    let small = SmallScene::new();
    let elements = parse(&render_svg(&small.scene()).unwrap()).unwrap();
    let path_panel = panels(&elements)[1];
    let in_panel = inside(&elements, path_panel);
    let frame = in_panel
        .iter()
        .copied()
        .find(|k| elements[*k].attr("class") == "frame")
        .unwrap();
    let (left, top) = (elements[frame].num("x"), elements[frame].num("y"));
    assert_eq!(
        (elements[frame].num("width"), elements[frame].num("height")),
        (240.0, 192.0)
    );

    let bead = in_panel
        .iter()
        .copied()
        .find(|k| elements[*k].name == "polyline" && within(&elements, *k, "bead"))
        .unwrap();
    assert_eq!(elements[bead].attr("points"), "2,4 8,4 8,5.5 2,5.5");
    assert_eq!(
        elements[bead].num("stroke-width"),
        1.2,
        "the bead is as wide as the bead, in mm"
    );
    assert_eq!(elements[bead].attr("stroke-linecap"), "round");
    assert_eq!(elements[bead].attr("stroke-linejoin"), "round");
    let m = to_page(&elements, bead);
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9;
    let cases = [
        ([0.0, 0.0], [left, top + 192.0]),
        ([10.0, 8.0], [left + 240.0, top]),
        ([2.0, 4.0], [left + 48.0, top + 96.0]),
        ([8.0, 5.5], [left + 192.0, top + 60.0]),
    ];
    for (mm, want) in cases {
        let got = apply(m, mm);
        assert!(close(got, want), "{mm:?} mm: {got:?} px, expected {want:?}");
    }
    // The tick labelled 4 on the x axis sits under x = 4 mm.
    let tick4 = in_panel
        .iter()
        .copied()
        .find(|k| {
            elements[*k].name == "text"
                && elements[*k].text == "4"
                && elements[*k].attr("text-anchor") == "middle"
        })
        .unwrap();
    assert_eq!(elements[tick4].num("x"), left + 96.0);
}

/// Fill colours of the target-area cells of row 0 of a 5 × 1 grid whose
/// cells hold the given fractions.
fn row_colours(cool: &[f64], tab: &[f64]) -> Vec<[i32; 3]> {
    use timplan::product::{Domain, Grid};
    let grid = Grid {
        nx: cool.len(),
        ny: 1,
        cell: 1.0,
    };
    let scene = timplan::report::Scene {
        title: "row",
        grid,
        domain: Domain {
            width: cool.len() as f64,
            height: 1.0,
            cell: 1.0,
        },
        cool,
        tab,
        cooling_regions: &[],
        taboo_regions: &[],
        path: None,
        bead_width_mm: 1.0,
        deposit: None,
        checkpoints: vec![],
        initial_voids: None,
        legend: vec![],
        regions: vec![],
        as_run: false,
    };
    let elements = parse(&render_svg(&scene).unwrap()).unwrap();
    let panel = panels(&elements)[0];
    let mut cells: Vec<(f64, [i32; 3])> = inside(&elements, panel)
        .into_iter()
        .filter(|k| {
            elements[*k].name == "rect"
                && elements[elements[*k].ancestors[elements[*k].ancestors.len() - 1]]
                    .attr("shape-rendering")
                    == "crispEdges"
        })
        .map(|k| (elements[k].num("x"), rgb(elements[k].attr("fill"))))
        .collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    // White cells are left to the background: put them back.
    (0..cool.len())
        .map(|ix| {
            cells
                .iter()
                .find(|c| c.0 == ix as f64)
                .map_or([255, 255, 255], |c| c.1)
        })
        .collect()
}

#[test]
fn partial_cells_saturate_monotonically_with_their_fraction() {
    let fractions = [0.0, 0.25, 0.5, 0.75, 1.0];
    let zeros = [0.0; 5];
    for (cool, tab, name) in [
        (&fractions, &zeros, "cooling"),
        (&zeros, &fractions, "taboo"),
    ] {
        let colours = row_colours(cool, tab);
        assert_eq!(
            colours[0],
            [255, 255, 255],
            "{name}: an empty cell is white"
        );
        let distance: Vec<i32> = colours
            .iter()
            .map(|c| c.iter().map(|v| 255 - v).sum())
            .collect();
        assert!(
            distance.windows(2).all(|w| w[0] < w[1]),
            "{name}: {colours:?}"
        );
        for channel in 0..3 {
            assert!(
                colours.windows(2).all(|w| w[1][channel] <= w[0][channel]),
                "{name}: {colours:?}"
            );
        }
    }
    // Full cells: green, red.
    assert_eq!(row_colours(&[1.0], &[0.0])[0], [76, 175, 80]);
    assert_eq!(row_colours(&[0.0], &[1.0])[0], [211, 47, 47]);
}

#[test]
fn voids_are_yellow_cells_at_their_place() {
    let small = SmallScene::new();
    let elements = parse(&render_svg(&small.scene()).unwrap()).unwrap();
    let p = panels(&elements);
    let yellow = |panel: usize| -> Vec<(f64, f64)> {
        inside(&elements, panel)
            .into_iter()
            .filter(|k| elements[*k].name == "rect" && elements[*k].attr("fill") == "#ffd600")
            .map(|k| (elements[k].num("x"), elements[k].num("y")))
            .collect()
    };
    assert_eq!(yellow(p[3]), vec![], "no void at 0.5 mm");
    let (vx, vy) = VOID_CELL;
    assert_eq!(yellow(p[4]), vec![(vx as f64, vy as f64)]);
}

#[test]
fn runs_of_equal_cells_are_one_rect_per_row() {
    // The small scene's cooling rectangle covers rows 2..=5 fully from x=2 to x=8:
    // each of those rows is half | full × 6 | half, i.e. 3 rects, not 8.
    let small = SmallScene::new();
    let elements = parse(&render_svg(&small.scene()).unwrap()).unwrap();
    let targets = panels(&elements)[0];
    let row3: Vec<(f64, f64)> = inside(&elements, targets)
        .into_iter()
        .filter(|k| {
            elements[*k].name == "rect"
                && elements[*k].attr("y") == "3"
                && elements[*k].attr("height") == "1"
        })
        .map(|k| (elements[k].num("x"), elements[k].num("width")))
        .collect();
    assert_eq!(row3, vec![(1.0, 1.0), (2.0, 6.0), (8.0, 1.0)]);
}

#[test]
fn user_text_is_escaped() {
    let small = SmallScene::new();
    let mut scene = small.scene();
    scene.title = r#"Pad <A&B> "rev 2""#;
    scene.legend.push(("<b>".into(), "x & y".into()));
    let svg = render_svg(&scene).unwrap();
    assert!(svg.contains("Pad &lt;A&amp;B&gt; \"rev 2\""), "title");
    assert!(svg.contains("&lt;b&gt;: "), "legend name");
    assert!(svg.contains("x &amp; y"), "legend value");
    assert!(!svg.contains("<A&B>") && !svg.contains("<b>"));
    let elements = parse(&svg).unwrap();
    assert!(elements.iter().any(|e| e.text == r#"Pad <A&B> "rev 2""#));
}

#[test]
fn the_same_scene_gives_the_same_bytes() {
    let a = render_svg(&SmallScene::new().scene()).unwrap();
    let b = render_svg(&SmallScene::new().scene()).unwrap();
    assert_eq!(a, b);
    assert!(!a.contains("NaN") && !a.contains("inf"));
}

#[test]
fn a_slice_that_does_not_fit_the_grid_is_an_error_naming_it() {
    let small = SmallScene::new();
    let short = vec![0.0; 79];
    let mut scene = small.scene();
    scene.cool = &short;
    let err = render_svg(&scene).unwrap_err();
    assert!(matches!(
        err,
        SceneError::Length {
            got: 79,
            expected: 80,
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        "scene \"Small pad\": M_cool has 79 values, expected 80 (grid 10 × 8)"
    );

    let mut scene = small.scene();
    scene.checkpoints[1].voids = &[];
    assert!(
        render_svg(&scene)
            .unwrap_err()
            .to_string()
            .contains("the void mask at gap 0.4 mm has 0 values")
    );
    let mut scene = small.scene();
    scene.bead_width_mm = f64::NAN;
    assert!(matches!(
        thumbnail_svg(&scene),
        Err(SceneError::Size { .. })
    ));
}

#[test]
fn small_scene_snapshot() {
    let small = SmallScene::new();
    // Three panels (the deposit's colour scale alone is 48 rects).
    let mut scene = small.scene();
    scene.checkpoints.remove(0);
    scene.deposit = None;
    insta::assert_snapshot!(render_svg(&scene).unwrap());
}

#[test]
fn a_path_that_leaves_the_grid_widens_the_view_by_at_most_a_quarter() {
    // Grid 10 × 8 mm, bead 1.2 mm: a stroke from (−1, 4) to (20, 4) reaches
    // 0.6 mm past its ends; the view goes to x = −1.6 on the left and stops at
    // 10 + 0.25 · 10 = 12.5 on the right.
    let small = SmallScene::new();
    let path = timplan::path::Path::from_strokes(vec![vec![[-1.0, 4.0], [20.0, 4.0]]]);
    let mut scene = small.scene();
    scene.path = Some(&path);
    assert_eq!(scene.view_mm(), [-1.6, 0.0, 12.5, 8.0]);

    let elements = parse(&render_svg(&scene).unwrap()).unwrap();
    let path_panel = panels(&elements)[1];
    let in_panel = inside(&elements, path_panel);
    let frame = in_panel
        .iter()
        .copied()
        .find(|k| elements[*k].attr("class") == "frame")
        .unwrap();
    let (left, top, width) = (
        elements[frame].num("x"),
        elements[frame].num("y"),
        elements[frame].num("width"),
    );
    assert_eq!(width, 240.0, "the longest side, 14.1 mm, spans 240 px");
    let s = 240.0 / 14.1;
    let bead = in_panel
        .iter()
        .copied()
        .find(|k| elements[*k].name == "polyline" && within(&elements, *k, "bead"))
        .unwrap();
    let start = apply(to_page(&elements, bead), [-1.0, 4.0]);
    // Pixel sizes are written to 0.01 px.
    let want = [left + 0.6 * s, top + 4.0 * s];
    assert!(
        (start[0] - want[0]).abs() < 0.01 && (start[1] - want[1]).abs() < 0.01,
        "{start:?} vs {want:?}"
    );
    // The plot viewport clips the rest of the stroke.
    let viewport = elements[bead]
        .ancestors
        .iter()
        .rev()
        .find(|a| elements[**a].name == "svg")
        .unwrap();
    assert_eq!(elements[*viewport].attr("viewBox"), "-1.6 -8 14.1 8");
}
