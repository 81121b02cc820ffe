//! The report page (`timplan::report::report_html`): self-contained,
//! escaped, and showing what an engineer needs after an optimization.

mod report_support;

use report_support::*;
use timplan::report::{Metrics, ReportPage, RunEntry, report_html};

fn metrics(coverage: f64, converged: bool) -> Metrics {
    Metrics {
        coverage,
        overflow_ratio: Some(0.0903),
        void: 0.0,
        taboo: 0.0,
        converged,
        amount_mm3: 300.0,
        lost_mm3: 12.5,
        objective: 0.08646,
        terms: vec![
            ("comp_over".into(), 0.08646),
            ("<weird & term>".into(), 0.0),
        ],
        floors_missed: None,
    }
}

const HISTORY_A: [f64; 4] = [f64::INFINITY, 40.0, 2.0, 0.08646];
const HISTORY_B: [f64; 4] = [900.0, 90.0, 9.0, 0.9];

fn page<'a>(small: &'a SmallScene, converged: bool) -> ReportPage<'a> {
    let runs = vec![
        RunEntry {
            run: 4,
            segments: 9,
            seed: 17,
            evaluations: 1000,
            metrics: metrics(0.917, converged),
            scene: small.scene(),
            history: &HISTORY_A,
            selected: true,
        },
        RunEntry {
            run: 1,
            segments: 6,
            seed: 17,
            evaluations: 1000,
            metrics: metrics(0.71, false),
            scene: small.scene(),
            history: &HISTORY_B,
            selected: false,
        },
    ];
    ReportPage {
        product: "Pad <rev \"B\"> & co",
        model_version: 7,
        summary: vec![
            ("machine".into(), "linuxcnc <lab>".into()),
            ("runs".into(), "2 × 1000".into()),
        ],
        best: small.scene(),
        best_metrics: metrics(0.917, converged),
        runs,
        machine: None,
    }
}

#[test]
fn the_page_is_well_formed_and_fetches_nothing() {
    let small = SmallScene::new();
    let html = report_html(&page(&small, true)).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let elements = parse(&html).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(elements[0].name, "html");
    for needle in [
        "<script", "<link", "<img", "<iframe", " src=", " href=", "url(", "@import",
    ] {
        assert!(!html.contains(needle), "found {needle}");
    }
    let http: Vec<&str> = html
        .match_indices("http")
        .map(|(k, _)| &html[k..k + 26])
        .collect();
    assert!(
        http.iter().all(|h| *h == "http://www.w3.org/2000/svg"),
        "{http:?}"
    );
    assert!(elements.iter().any(|e| e.name == "style"), "inline CSS");
}

#[test]
fn all_given_text_is_escaped() {
    let small = SmallScene::new();
    let html = report_html(&page(&small, true)).unwrap();
    assert!(html.contains("<h1>Pad &lt;rev &quot;B&quot;&gt; &amp; co</h1>"));
    assert!(html.contains("<title>timplan report: Pad &lt;rev &quot;B&quot;&gt; &amp; co</title>"));
    assert!(html.contains("linuxcnc &lt;lab&gt;"));
    assert!(html.contains("term &lt;weird &amp; term&gt;"));
    assert!(!html.contains("<rev") && !html.contains("<lab>") && !html.contains("<weird"));
}

#[test]
fn it_shows_the_picture_metrics_chart_and_every_run_with_a_thumbnail() {
    let small = SmallScene::new();
    let html = report_html(&page(&small, true)).unwrap();
    let elements = parse(&html).unwrap();
    let headings: Vec<&str> = elements
        .iter()
        .filter(|e| e.name == "h2")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(
        headings,
        [
            "Summary",
            "Best path",
            "Metrics",
            "Convergence",
            "Runs, best first: converged runs first"
        ]
    );
    // The best picture (5 panels), the chart, and one thumbnail per run.
    let svgs: Vec<usize> = (0..elements.len())
        .filter(|k| {
            elements[*k].name == "svg"
                && !elements[*k]
                    .ancestors
                    .iter()
                    .any(|a| elements[*a].name == "svg")
        })
        .collect();
    assert_eq!(svgs.len(), 1 + 1 + 2);
    assert_eq!(panels(&elements).len(), 5);
    let rows: Vec<usize> = (0..elements.len())
        .filter(|k| elements[*k].name == "tr" && within(&elements, *k, "runs"))
        .collect();
    let body_rows: Vec<usize> = rows
        .into_iter()
        .filter(|k| {
            inside(&elements, *k)
                .iter()
                .any(|c| elements[*c].name == "td")
        })
        .collect();
    assert_eq!(body_rows.len(), 2);
    assert_eq!(elements[body_rows[0]].attr("class"), "selected");
    let cells = |row: usize| -> Vec<String> {
        inside(&elements, row)
            .into_iter()
            .filter(|c| elements[*c].name == "td" && elements[*c].ancestors.last() == Some(&row))
            .map(|c| elements[c].text.clone())
            .collect()
    };
    let first = cells(body_rows[0]);
    assert_eq!(
        &first[..11],
        [
            "1", "4", "9", "17", "1000", "0.08646", "91.7 %", "0.090", "0.0 %", "0.0 %", "yes"
        ]
    );
    assert_eq!(cells(body_rows[1])[10], "no");
    // Criteria beside the metrics.
    assert!(html.contains("<td>coverage</td><td class=\"num\">91.7 %</td><td class=\"num\">≥ 80.0 %</td><td class=\"num ok\">yes</td>"));
}

#[test]
fn a_selection_that_did_not_converge_carries_a_banner() {
    let small = SmallScene::new();
    let converged = report_html(&page(&small, true)).unwrap();
    assert!(!converged.contains("class=\"banner\""));
    let not = report_html(&page(&small, false)).unwrap();
    let elements = parse(&not).unwrap();
    let banner = elements
        .iter()
        .find(|e| e.attr("class") == "banner")
        .unwrap();
    assert!(banner.text.starts_with("Not converged"), "{}", banner.text);
}

#[test]
fn a_scene_that_does_not_fit_its_grid_is_an_error_not_a_broken_page() {
    let small = SmallScene::new();
    let short = [0.0; 3];
    let mut p = page(&small, true);
    p.runs[1].scene.tab = &short;
    let err = report_html(&p).unwrap_err();
    assert!(
        err.to_string().contains("M_tab has 3 values, expected 80"),
        "{err}"
    );
}

#[test]
fn the_same_page_gives_the_same_bytes() {
    let small = SmallScene::new();
    assert_eq!(
        report_html(&page(&small, true)).unwrap(),
        report_html(&page(&small, true)).unwrap()
    );
}

#[test]
fn the_page_names_its_model_version_and_the_paste_lost_off_the_grid() {
    let small = SmallScene::new();
    let html = report_html(&page(&small, true)).unwrap();
    assert!(html.contains("Model: docs/model.md, version 7."), "footer");
    let elements = parse(&html).unwrap();
    let cells: Vec<&str> = elements
        .iter()
        .filter(|e| e.name == "td" || e.name == "th")
        .map(|e| e.text.as_str())
        .collect();
    let at = cells
        .iter()
        .position(|c| *c == "lost off the grid")
        .expect("a metrics row for the lost paste");
    assert_eq!(cells[at + 1], "12.5 mm³");
    let paragraph = elements
        .iter()
        .find(|e| e.name == "p" && e.text.contains("Converged runs come first"))
        .expect("the runs table says why converged runs come first");
    assert!(paragraph.text.contains("not usable"), "{}", paragraph.text);
}
