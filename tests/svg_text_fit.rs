//! Every picture timplan writes fits its own text: no title, label,
//! legend entry or tick runs past the edge of the SVG it is drawn in. Each
//! command that writes a picture is run as a user runs it, and every
//! `<text>` is placed through its ancestors' viewports and transforms; its
//! width is estimated at 0.58 em a character, the pictures' own estimate,
//! which is wider than the sans-serif fonts' average advance (about 0.5 em).

mod common;
mod report_support;

use report_support::{Affine, Element, apply, compose, parse, transform};
use std::path::PathBuf;
use std::process::Command;

fn timplan(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_timplan"))
        .args(args)
        .output()
        .expect("run timplan");
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn sample(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name)
        .display()
        .to_string()
}

fn number(text: &str) -> f64 {
    text.trim_end_matches("px").parse().unwrap_or(0.0)
}

/// An attribute of `k` or of its nearest ancestor that has it.
fn inherited<'a>(elements: &'a [Element], k: usize, name: &str) -> Option<&'a str> {
    std::iter::once(&k)
        .chain(elements[k].ancestors.iter().rev())
        .find_map(|&a| elements[a].attrs.get(name).map(String::as_str))
}

/// The map from `k`'s coordinates to those of its outermost `<svg>`
/// (whose own viewBox is the page).
fn to_root(elements: &[Element], k: usize) -> Affine {
    let mut m = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    for (depth, &a) in elements[k]
        .ancestors
        .iter()
        .chain(std::iter::once(&k))
        .enumerate()
    {
        let e = &elements[a];
        let root = elements[k]
            .ancestors
            .iter()
            .position(|&x| elements[x].name == "svg");
        if e.name == "svg"
            && root.is_some_and(|r| depth > r)
            && let Some(vb) = e.attrs.get("viewBox")
        {
            let v: Vec<f64> = vb.split(' ').map(|x| x.parse().unwrap()).collect();
            let get = |n: &str| e.attrs.get(n).map_or(0.0, |x| number(x));
            let (sx, sy) = (get("width") / v[2], get("height") / v[3]);
            m = compose(
                m,
                [sx, 0.0, 0.0, sy, get("x") - sx * v[0], get("y") - sy * v[1]],
            );
        }
        if let Some(t) = e.attrs.get("transform") {
            m = compose(m, transform(t));
        }
    }
    m
}

/// Every text of every outermost `<svg>` in `doc` lies within that SVG's
/// viewBox; the failures name the text.
fn text_overflows(doc: &str) -> Vec<String> {
    let elements = parse(doc).unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    for k in 0..elements.len() {
        if elements[k].name != "text" {
            continue;
        }
        let Some(&root) = elements[k]
            .ancestors
            .iter()
            .find(|&&a| elements[a].name == "svg")
        else {
            continue;
        };
        let vb: Vec<f64> = elements[root]
            .attr("viewBox")
            .split(' ')
            .map(|x| x.parse().unwrap())
            .collect();
        let content: String = std::iter::once(k)
            .chain((k + 1..elements.len()).filter(|&c| elements[c].ancestors.contains(&k)))
            .map(|c| elements[c].text.as_str())
            .collect();
        let size = inherited(&elements, k, "font-size").map_or(16.0, number);
        let width = content.chars().count() as f64 * size * 0.58;
        let (x, y) = (number(elements[k].attr("x")), number(elements[k].attr("y")));
        let start = match inherited(&elements, k, "text-anchor").unwrap_or("start") {
            "middle" => x - width / 2.0,
            "end" => x - width,
            _ => x,
        };
        let m = to_root(&elements, k);
        let ends = [
            apply(m, [start, y]),
            apply(m, [start + width, y]),
            apply(m, [start, y - 0.7 * size]),
            apply(m, [start + width, y - 0.7 * size]),
        ];
        let slack = 1.0;
        let outside = ends.iter().any(|p| {
            p[0] < vb[0] - slack
                || p[0] > vb[0] + vb[2] + slack
                || p[1] < vb[1] - slack
                || p[1] > vb[1] + vb[3] + slack
        });
        if outside {
            failures.push(format!(
                "{content:?} (font {size} px) spans {:.1}..{:.1} × {:.1}..{:.1} px, the SVG {vb:?}",
                ends.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
                ends.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
                ends.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
                ends.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
            ));
        }
    }
    failures
}

fn assert_fits(file: &std::path::Path) {
    let doc = std::fs::read_to_string(file).unwrap();
    let failures = text_overflows(&doc);
    assert!(
        failures.is_empty(),
        "{}: text runs past its picture's edge:\n{}",
        file.display(),
        failures.join("\n")
    );
}

#[test]
fn render_of_every_sample_with_and_without_a_path_fits_its_text() {
    let dir = tempfile::tempdir().unwrap();
    // F's regions carry long drawn names ("TIM: LWPOLYLINE #…"), which the
    // panel of dry cells per region labels.
    for (name, expert) in [
        ("a-ecu-pad", "serpentine"),
        ("b-power-module", "serpentine"),
        ("c-l-shape", "serpentine"),
        ("d-inverter-strip", "serpentine"),
        ("e-split", "serpentine"),
        ("f-dxf-baseplate", "drawn"),
        ("g-igbt-two-pads", "serpentine"),
    ] {
        let product = sample(&format!("{name}.toml"));
        let bare = dir.path().join(format!("{name}.svg"));
        timplan(&["render", &product, "-o", bare.to_str().unwrap()]);
        assert_fits(&bare);
        let path = sample(&format!("experts/{name}/{expert}.json"));
        let with_path = dir.path().join(format!("{name}-path.svg"));
        timplan(&["render", &product, &path, "-o", with_path.to_str().unwrap()]);
        assert_fits(&with_path);
    }
}

#[test]
fn a_narrow_product_with_a_long_name_fits_its_title() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("narrow.toml");
    std::fs::write(
        &product,
        "name = \"A very narrow strip of thermal pad between two DBC pads on a long baseplate\"\n\
         [domain]\nwidth = 4.0\nheight = 30.0\n[process]\ngap = 0.5\nbead_width = 1.0\n\
         [[cooling]]\nouter = [[1.0, 1.0], [3.0, 1.0], [3.0, 29.0], [1.0, 29.0]]\n",
    )
    .unwrap();
    let svg = dir.path().join("narrow.svg");
    timplan(&[
        "render",
        product.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_fits(&svg);
}

#[test]
fn optimize_compare_and_study_pictures_fit_their_text() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("tiny.toml");
    std::fs::write(
        &product,
        "name = \"Tiny pad beside two screws and a connector\"\n[domain]\nwidth = 20.0\n\
         height = 15.0\ncell = 1.0\n[process]\ngap = 0.5\nbead_width = 2.0\n[[cooling]]\n\
         outer = [[3.0, 3.0], [17.0, 3.0], [17.0, 12.0], [3.0, 12.0]]\n[[taboo]]\n\
         circle = { center = [1.5, 1.5], radius = 1.0 }\n",
    )
    .unwrap();
    let product = product.to_str().unwrap();
    let out = dir.path().join("opt");
    timplan(&[
        "optimize",
        product,
        "--runs",
        "2",
        "--evals",
        "60",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_fits(&out.join("best.svg"));
    assert_fits(&out.join("report.html"));

    let expert = dir.path().join("expert.json");
    std::fs::write(
        &expert,
        r#"{"strokes": [[[4, 4], [16, 4], [16, 7.5], [4, 7.5], [4, 11], [16, 11]]]}"#,
    )
    .unwrap();
    let compare = dir.path().join("compare.svg");
    timplan(&[
        "compare",
        product,
        "--expert",
        expert.to_str().unwrap(),
        "--optimized",
        out.join("best.json").to_str().unwrap(),
        "-o",
        compare.to_str().unwrap(),
    ]);
    assert_fits(&compare);
    let crosscheck = dir.path().join("crosscheck.svg");
    timplan(&[
        "crosscheck",
        product,
        expert.to_str().unwrap(),
        "-o",
        crosscheck.to_str().unwrap(),
    ]);
    assert_fits(&crosscheck);

    let grid = dir.path().join("grid.toml");
    std::fs::write(
        &grid,
        "runs = 2\nevals = 40\nsegments = \"3..4\"\nseed = 1\n[[config]]\nlabel = \"area\"\n\
         w_comp_tab = 100\nw_void_area = 100\nw_void_bin = 0\nw_init_over = 0\n\
         f_con = \"log\"\nf_area = \"con\"\nf_init = \"none\"\n\
         paper = { coverage = 0.92, convergence = 0.78, average = 0.85 }\n",
    )
    .unwrap();
    let study = dir.path().join("study");
    timplan(&[
        "study",
        product,
        "--grid",
        grid.to_str().unwrap(),
        "--out",
        study.to_str().unwrap(),
    ]);
    assert_fits(&study.join("study.svg"));
}

/// With a machine, the picture gains the as-run panel with its λ scale and
/// the report the speed and λ chart with its reference labels.
#[test]
fn the_as_run_panel_and_the_speed_chart_fit_their_text() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("opt");
    timplan(&[
        "optimize",
        "samples/a-ecu-pad.toml",
        "--machine",
        "linuxcnc-gantry",
        "--runs",
        "2",
        "--evals",
        "60",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_fits(&out.join("best.svg"));
    assert_fits(&out.join("report.html"));
}
