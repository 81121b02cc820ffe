//! Coverage per named cooling region in the pictures and the report page
//! (`docs/cad.md`, "Reporting"): the panel that marks each region's cells
//! left dry, labelled by name, and the report's table.

mod report_support;

use report_support::*;
use timplan::product::{Region, RegionCoverage};
use timplan::report::{Metrics, ReportPage, render_svg, report_html};

/// `DRY` in `report::style`, as written.
const DRY_HEX: &str = "#6a1b9a";

/// The small scene's cooling rectangle `[1.5, 8.5] × [1.5, 6.5]` with the
/// first checkpoint's material on rows 2–6 and columns 1–8: row 1's eight
/// cells (each half inside in y; the end cells a quarter) are left dry,
/// 6 · 0.5 + 2 · 0.25 = 3.5 mm² of the 35 mm².
fn pad(name: &str) -> RegionCoverage {
    RegionCoverage {
        name: name.into(),
        area_mm2: 35.0,
        coverage: 31.5 / 35.0,
        uncovered_cells: (11..=18).collect(),
        uncovered_mm2: 3.5,
        min_coverage: None,
    }
}

fn titles(elements: &[Element]) -> Vec<String> {
    panels(elements)
        .into_iter()
        .map(|p| {
            inside(elements, p)
                .into_iter()
                .find(|k| elements[*k].name == "text")
                .map(|k| elements[k].text.clone())
                .unwrap()
        })
        .collect()
}

/// The frame rect's `(x, y)` of panel `p`, px.
fn frame_corner(elements: &[Element], p: usize) -> (f64, f64) {
    let frame = inside(elements, p)
        .into_iter()
        .find(|k| elements[*k].attr("class") == "frame")
        .unwrap();
    (elements[frame].num("x"), elements[frame].num("y"))
}

/// The texts of panel `p`'s region labels.
fn labels(elements: &[Element], p: usize) -> Vec<usize> {
    inside(elements, p)
        .into_iter()
        .filter(|k| elements[*k].name == "text" && within(elements, *k, "region-labels"))
        .collect()
}

#[test]
fn the_dry_panel_marks_exactly_the_uncovered_cells_and_names_the_region() {
    let small = SmallScene::new();
    let mut scene = small.scene();
    scene.regions = vec![pad("pad <left>")];
    let elements = parse(&render_svg(&scene).unwrap()).unwrap();
    let titles = titles(&elements);
    assert_eq!(titles.len(), 6, "{titles:?}");
    assert_eq!(titles[5], "Left dry at gap 0.5 mm", "the widest gap");
    let panel = panels(&elements)[5];
    let notes: Vec<&str> = inside(&elements, panel)
        .into_iter()
        .filter(|k| elements[*k].name == "text")
        .map(|k| elements[k].text.as_str())
        .collect();
    assert_eq!(notes[1], "8 cells dry in 1 of 1 region");

    // Row 1, columns 1–8, merged into one rect in mm.
    let dry: Vec<(f64, f64, f64, f64)> = inside(&elements, panel)
        .into_iter()
        .filter(|k| elements[*k].name == "rect" && elements[*k].attr("fill") == DRY_HEX)
        .map(|k| {
            let e = &elements[k];
            (e.num("x"), e.num("y"), e.num("width"), e.num("height"))
        })
        .collect();
    assert_eq!(dry, [(1.0, 1.0, 8.0, 1.0)]);
    // No other panel uses the colour.
    for other in &panels(&elements)[..5] {
        assert!(
            !inside(&elements, *other)
                .iter()
                .any(|k| elements[*k].attr("fill") == DRY_HEX)
        );
    }

    // The label sits just above the region's top-left corner (1.5, 6.5) mm:
    // 24 px per mm, the plot's top at y = 8 mm.
    let (left, top) = frame_corner(&elements, panel);
    let label = labels(&elements, panel);
    assert_eq!(label.len(), 1);
    let e = &elements[label[0]];
    assert_eq!(e.text, "pad <left> 90.0 %");
    assert_eq!(e.num("x"), left + 1.5 * 24.0);
    assert_eq!(e.num("y"), top + 1.5 * 24.0 - 3.0);

    let legend: Vec<&str> = (0..elements.len())
        .filter(|k| elements[*k].name == "text" && within(&elements, *k, "legend"))
        .map(|k| elements[k].text.as_str())
        .collect();
    assert!(legend.contains(&"cooling cell left dry"), "{legend:?}");
}

#[test]
fn without_coverage_per_region_there_is_no_dry_panel() {
    let small = SmallScene::new();
    let svg = render_svg(&small.scene()).unwrap();
    assert!(!svg.contains("Left dry") && !svg.contains(DRY_HEX));
    assert!(!svg.contains("cooling cell left dry"));
}

#[test]
fn labels_that_would_cover_each_other_are_stacked_and_long_names_cut() {
    let small = SmallScene::new();
    // Two regions with the same top-left corner: the second label goes a
    // line (font 10 px + 2) lower. The long name is cut to the plot's 240 px.
    let long = "TIM: LWPOLYLINE #2F in block PAD_LEFT (INSERT #3A), a very long name";
    let cooling: Vec<Region> = vec![small.cooling[0].clone(), small.cooling[0].clone()];
    let mut scene = small.scene();
    scene.cooling_regions = &cooling;
    let mut second = pad(long);
    second.uncovered_cells.clear();
    second.coverage = 1.0;
    scene.regions = vec![pad("left"), second];
    let elements = parse(&render_svg(&scene).unwrap()).unwrap();
    let panel = panels(&elements)[5];
    let (left, _) = frame_corner(&elements, panel);
    let label = labels(&elements, panel);
    assert_eq!(label.len(), 2);
    let (a, b) = (&elements[label[0]], &elements[label[1]]);
    assert_eq!(b.num("y") - a.num("y"), 12.0);
    assert!(b.text.ends_with('…') && b.text.starts_with("TIM: LWPOLYLINE #2F"));
    let width = b.text.chars().count() as f64 * 10.0 * 0.58;
    assert!(b.num("x") >= left && b.num("x") + width <= left + 240.0);
}

#[test]
fn coverage_per_region_that_does_not_fit_the_scene_is_an_error() {
    let small = SmallScene::new();
    let mut scene = small.scene();
    scene.regions = vec![pad("a"), pad("b")];
    let err = render_svg(&scene).unwrap_err().to_string();
    assert!(err.contains("has 2 entries for 1 cooling regions"), "{err}");
    let mut far = pad("a");
    far.uncovered_cells.push(80);
    scene.regions = vec![far];
    let err = render_svg(&scene).unwrap_err().to_string();
    assert!(
        err.contains("of \"a\" names cell 80, past the grid's 80 cells"),
        "{err}"
    );
}

fn metrics() -> Metrics {
    Metrics {
        coverage: 0.9,
        overflow_ratio: Some(0.1),
        void: 0.0,
        taboo: 0.0,
        converged: true,
        amount_mm3: 30.0,
        lost_mm3: 0.0,
        objective: 0.1,
        terms: vec![],
        floors_missed: None,
    }
}

#[test]
fn the_report_lists_each_region_and_draws_its_dry_cells() {
    let small = SmallScene::new();
    let mut best = small.scene();
    best.regions = vec![pad("pad <left>")];
    let page = ReportPage {
        product: "Small pad",
        model_version: 2,
        summary: vec![],
        best,
        best_metrics: metrics(),
        runs: vec![],
        machine: None,
    };
    let html = report_html(&page).unwrap();
    let elements = parse(&html).unwrap();
    let headings: Vec<&str> = elements
        .iter()
        .filter(|e| e.name == "h2")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(
        headings,
        ["Best path", "Metrics", "Coverage per cooling region"]
    );
    let cells: Vec<&str> = elements
        .iter()
        .filter(|e| e.name == "td" || e.name == "th")
        .map(|e| e.text.as_str())
        .collect();
    let at = cells.iter().position(|c| *c == "pad <left>").unwrap();
    assert_eq!(
        &cells[at - 5..at + 5],
        [
            "cooling region",
            "area",
            "coverage",
            "cells dry",
            "area dry",
            "pad <left>",
            "35 mm²",
            "90.0 %",
            "8",
            "3.5 mm²"
        ]
    );
    assert!(html.contains("pad &lt;left&gt;") && !html.contains("pad <left>"));
    assert!(html.contains("Left dry at gap 0.5 mm"));

    let mut without = page.clone();
    without.best.regions.clear();
    let html = report_html(&without).unwrap();
    assert!(!html.contains("Coverage per cooling region"));
}
