//! The convergence chart and the grouped bar chart, read back as XML.

mod report_support;

use report_support::*;
use timplan::report::{BarChart, BarSeries, RunHistory, bar_chart_svg, convergence_chart_svg};

fn plot_box(elements: &[Element]) -> [f64; 4] {
    let k = (0..elements.len())
        .find(|k| elements[*k].attr("class") == "plot")
        .unwrap();
    let e = &elements[k];
    [e.num("x"), e.num("y"), e.num("width"), e.num("height")]
}

fn points(e: &Element) -> Vec<[f64; 2]> {
    e.attr("points")
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            [x.parse().unwrap(), y.parse().unwrap()]
        })
        .collect()
}

fn run(run: usize, trace: &[f64], converged: bool, selected: bool) -> RunHistory<'_> {
    RunHistory {
        run,
        segments: 5 + run,
        best_so_far: trace,
        converged,
        selected,
    }
}

#[test]
fn values_spanning_decades_get_a_log_axis_with_decade_ticks() {
    // 100 → 10 → 1 over three evaluations: on a log axis from 1 to 100 the
    // middle value sits half-way up.
    let trace = [100.0, 10.0, 1.0];
    let svg = convergence_chart_svg(&[run(0, &trace, true, true)]);
    let elements = parse(&svg).unwrap();
    let [x, y, w, h] = plot_box(&elements);
    let line = elements.iter().find(|e| e.name == "polyline").unwrap();
    let pts = points(line);
    let eval_x = |e: f64| x + w * e / 3.0;
    let expected = [
        [eval_x(1.0), y],
        [eval_x(2.0), y],
        [eval_x(2.0), y + h / 2.0],
        [eval_x(3.0), y + h / 2.0],
        [eval_x(3.0), y + h],
    ];
    assert_eq!(pts.len(), expected.len(), "{pts:?}");
    for (got, want) in pts.iter().zip(expected) {
        assert!(
            (got[0] - want[0]).abs() < 0.01 && (got[1] - want[1]).abs() < 0.01,
            "{pts:?}"
        );
    }
    let labels: Vec<&str> = elements
        .iter()
        .filter(|e| e.attr("text-anchor") == "end")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(labels, ["1", "10", "100"]);
    assert!(svg.contains("best objective (log scale)"));
}

#[test]
fn infinite_and_huge_starts_do_not_flatten_the_curves() {
    let inf = f64::INFINITY;
    let a = [inf, inf, 1e300, 5.0, 0.5, 0.05];
    let b = [f64::NAN, 20.0, 2.0, 2.0, 0.2, 0.08];
    let svg = convergence_chart_svg(&[run(0, &a, true, true), run(1, &b, false, false)]);
    let elements = parse(&svg).unwrap();
    assert!(
        !svg.contains("NaN") && !svg.contains("inf\""),
        "no non-numbers in coordinates"
    );
    let [x, y, w, h] = plot_box(&elements);
    for line in elements.iter().filter(|e| e.name == "polyline") {
        for p in points(line) {
            assert!(
                p[0] >= x - 1e-9
                    && p[0] <= x + w + 1e-9
                    && p[1] >= y - 1e-9
                    && p[1] <= y + h + 1e-9,
                "{p:?}"
            );
        }
    }
    // At most 12 decades above the smallest value are shown; 0.05 is near the bottom.
    let top_label: f64 = elements
        .iter()
        .filter(|e| e.attr("text-anchor") == "end")
        .map(|e| e.text.parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(top_label <= 1e11, "{top_label}");
    assert!(svg.contains("drawn at the top edge"));
}

#[test]
fn the_selected_run_is_drawn_last_in_bold_and_named_first_in_the_legend() {
    let t: Vec<Vec<f64>> = (0..4)
        .map(|k| vec![10.0 + k as f64, 1.0 + k as f64])
        .collect();
    let runs: Vec<RunHistory> = (0..4).map(|k| run(k, &t[k], k != 3, k == 2)).collect();
    let svg = convergence_chart_svg(&runs);
    let elements = parse(&svg).unwrap();
    let lines: Vec<&Element> = elements.iter().filter(|e| e.name == "polyline").collect();
    assert_eq!(lines.len(), 4, "one line per run");
    let last = lines[3];
    assert_eq!(
        (last.attr("stroke"), last.num("stroke-width")),
        ("#212121", 2.6)
    );
    assert!(lines[..3].iter().all(|l| l.num("stroke-width") < 2.0));
    assert_eq!(
        lines
            .iter()
            .filter(|l| !l.attr("stroke-dasharray").is_empty())
            .count(),
        1,
        "run 3 did not converge"
    );
    let entries: Vec<&str> = elements
        .iter()
        .filter(|e| e.text.starts_with("run "))
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(
        entries,
        [
            "run 2 · K = 7 (selected)",
            "run 0 · K = 5",
            "run 1 · K = 6",
            "run 3 · K = 8"
        ]
    );
}

/// A run whose first phase scored on coarser cells has no value until its
/// second: its line starts at its first value, the axis fits the values
/// alone, and the chart says why the line starts late.
#[test]
fn a_run_without_values_at_first_starts_its_line_at_its_first_value() {
    let trace = [f64::INFINITY, f64::INFINITY, 0.5, 0.25];
    let svg = convergence_chart_svg(&[run(0, &trace, true, true)]);
    let elements = parse(&svg).unwrap();
    let [x, y, w, h] = plot_box(&elements);
    let line = elements.iter().find(|e| e.name == "polyline").unwrap();
    let pts = points(line);
    let eval_x = |e: f64| x + w * e / 4.0;
    assert!((pts[0][0] - eval_x(3.0)).abs() < 0.01, "{pts:?}");
    // Both values inside the plot: nothing was clipped to the top edge.
    assert!(
        pts.iter().all(|p| p[1] > y + 0.01 && p[1] <= y + h + 0.01),
        "{pts:?}"
    );
    assert!(
        elements
            .iter()
            .any(|e| e.text.contains("first phase scored on coarser cells"))
    );
    assert!(
        !elements.iter().any(|e| e.text.contains("infinite")),
        "{svg}"
    );
    // A run with no value at all says nothing of a first phase.
    let svg = convergence_chart_svg(&[run(0, &[f64::INFINITY; 3], false, true)]);
    assert!(!svg.contains("first phase"), "{svg}");
}

#[test]
fn no_runs_or_no_finite_values_still_give_a_valid_chart() {
    for svg in [
        convergence_chart_svg(&[]),
        convergence_chart_svg(&[run(0, &[f64::INFINITY], false, true)]),
    ] {
        let elements = parse(&svg).unwrap();
        assert!(
            elements
                .iter()
                .any(|e| e.text == "no runs" || e.text == "no finite objective values"),
            "{svg}"
        );
    }
}

fn study_chart() -> BarChart {
    BarChart {
        title: "Study <rows 1–2>".into(),
        y_label: "share".into(),
        categories: vec!["#1 con/con/none".into(), "#2 log & lin".into()],
        series: vec![
            BarSeries {
                label: "mean coverage".into(),
                values: vec![Some(0.5), Some(0.9)],
            },
            BarSeries {
                label: "mean coverage (paper)".into(),
                values: vec![Some(0.89), None],
            },
            BarSeries {
                label: "convergence ratio".into(),
                values: vec![Some(f64::NAN), Some(0.25)],
            },
        ],
        y_range: Some([0.0, 1.0]),
    }
}

#[test]
fn bars_have_heights_in_proportion_and_skip_missing_values() {
    let svg = bar_chart_svg(&study_chart());
    let elements = parse(&svg).unwrap();
    let [_, y, _, h] = plot_box(&elements);
    let bars: Vec<&Element> = (0..elements.len())
        .filter(|k| elements[*k].name == "rect" && within(&elements, *k, "bars"))
        .map(|k| &elements[k])
        .collect();
    assert_eq!(bars.len(), 4, "None and NaN draw no bar");
    let heights: Vec<f64> = bars.iter().map(|b| b.num("height")).collect();
    let want = [0.5 * h, 0.89 * h, 0.9 * h, 0.25 * h];
    for (got, want) in heights.iter().zip(want) {
        assert!((got - want).abs() < 0.02, "{heights:?} vs {want}");
    }
    for b in &bars {
        assert!(
            (b.num("y") + b.num("height") - (y + h)).abs() < 0.02,
            "bars stand on 0"
        );
    }
    // The two shades of one hue: ours dark, the paper's light.
    assert_eq!(bars[0].attr("fill"), "#1f78b4");
    assert_eq!(bars[1].attr("fill"), "#a6cee3");
}

#[test]
fn bar_chart_labels_are_escaped() {
    let svg = bar_chart_svg(&study_chart());
    assert!(svg.contains("Study &lt;rows 1–2&gt;"));
    assert!(svg.contains("#2 log &amp; lin"));
    let elements = parse(&svg).unwrap();
    assert!(elements.iter().any(|e| e.text == "#2 log & lin"));
}
