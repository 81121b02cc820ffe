//! `timplan optimize --from PATH`: every run refines the strokes of a given
//! path (an engineer's X of two strokes, which one stroke cannot lay), the
//! given path is scored first so that no run ends worse, and bad starts
//! are refused with what was wrong and where.

mod common;
use common::{read_json, timplan};
use std::path::{Path, PathBuf};
use std::process::Output;
use timplan::model::{Model, ModelOptions};
use timplan::path::Path as TimPath;
use timplan::product::Product;

const PAD: &str = r#"
name = "square pad"
[domain]
width = 20.0
height = 16.0
cell = 0.8
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[3.0, 3.0], [17.0, 3.0], [17.0, 13.0], [3.0, 13.0]]
"#;

/// Two crossing strokes, corner to corner: an expert's X.
const X: &str = r#"{"strokes": [[[4.5, 4.5], [15.5, 11.5]], [[4.5, 11.5], [15.5, 4.5]]]}"#;

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

/// `--segments K..K` with the X's 2 strokes: each cut into ⌈K/2⌉.
fn run_from(product: &Path, from: &Path, out: &Path, evals: &str, k: &str) -> Output {
    run_from_with(product, from, out, evals, k, &[])
}

fn run_from_with(
    product: &Path,
    from: &Path,
    out: &Path,
    evals: &str,
    k: &str,
    extra: &[&str],
) -> Output {
    let segments = format!("{k}..{k}");
    let mut args = vec![
        "optimize",
        product.to_str().unwrap(),
        "--from",
        from.to_str().unwrap(),
        "--runs",
        "2",
        "--evals",
        evals,
        "--segments",
        &segments,
        "--quiet",
        "--force",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    timplan(&args)
}

/// Each run's best objective, from runs.csv.
fn run_bests(out_dir: &Path) -> Vec<f64> {
    std::fs::read_to_string(out_dir.join("runs.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|line| line.split(',').nth(4).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn the_given_strokes_are_refined_and_no_run_ends_worse_than_them() {
    let dir = tempfile::tempdir().unwrap();
    let product_file = write(dir.path(), "pad.toml", PAD);
    let x_file = write(dir.path(), "x.json", X);
    let out_dir = dir.path().join("out");

    // The X itself, as the model scores it with the product's amount.
    let product = Product::load(&product_file).unwrap();
    let model = Model::new(&product, ModelOptions::default());
    let mut ws = model.workspace();
    let x = TimPath::load(&x_file).unwrap();
    let start = model.evaluate(&x, &mut ws).unwrap().objective;

    // K = 2: one segment per stroke, the X as given. One evaluation is the
    // X itself; with more, no run ends above it.
    let out = run_from(&product_file, &x_file, &out_dir, "1", "2");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", stderr(&out));
    assert_eq!(run_bests(&out_dir), vec![start, start]);
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(said.contains("no run improved on it"), "{said}");
    let out = run_from(&product_file, &x_file, &out_dir, "1000", "2");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", stderr(&out));
    for value in run_bests(&out_dir) {
        assert!(
            value <= start,
            "a run ends at {value}, above the X's {start}"
        );
    }
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(said.contains("runs improved on it"), "{said}");
    let best = read_json(&out_dir.join("best.json"));
    let objective = best["metrics"]["objective"].as_f64().unwrap();
    assert!(
        objective < start,
        "{objective}: the X is not improved on ({start})"
    );
    assert!(
        best["config"]["strategy"]
            .as_str()
            .unwrap()
            .contains("x.json"),
        "{}",
        best["config"]
    );
    // best.json is a path: the model gives it the objective it reports.
    let again = TimPath::load(&out_dir.join("best.json")).unwrap();
    let rescored = model.evaluate(&again, &mut ws).unwrap().objective;
    assert!((rescored - objective).abs() <= 1e-12 * objective.max(1e-12));

    // K = 4: the two strokes kept, each cut into two segments.
    let out = run_from(&product_file, &x_file, &out_dir, "30", "4");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", stderr(&out));
    let best = read_json(&out_dir.join("best.json"));
    let strokes = best["strokes"].as_array().unwrap();
    assert_eq!(strokes.len(), 2, "{}", best["strokes"]);
    for s in strokes {
        assert_eq!(s.as_array().unwrap().len(), 3, "{}", best["strokes"]);
    }
}

#[test]
fn a_start_the_search_cannot_use_is_refused_with_what_and_where() {
    let dir = tempfile::tempdir().unwrap();
    let product = write(dir.path(), "pad.toml", PAD);
    let out_dir = dir.path().join("out");
    let cases = [
        (
            r#"{"strokes": [], "dots": [[10.0, 8.0, 50.0]]}"#,
            "no stroke of two points",
        ),
        (
            r#"{"strokes": [[[4.0, 4.0], [16.0, 12.0]], [[4.0, 12.0], [25.0, 4.0]]]}"#,
            "strokes[1][1] = [25, 4] lies outside the product's domain",
        ),
    ];
    for (text, says) in cases {
        let from = write(dir.path(), "start.json", text);
        let out = run_from(&product, &from, &out_dir, "20", "2");
        assert_eq!(out.status.code(), Some(2), "{text}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{text}: {}", stderr(&out));
        assert!(!out_dir.join("best.json").exists());
    }
    // --from decides how the runs start: --strategy beside it is refused.
    let x = write(dir.path(), "x.json", X);
    let out = run_from_with(&product, &x, &out_dir, "20", "2", &["--strategy", "direct"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--strategy"), "{}", stderr(&out));
    // A split product's sub-areas are joined through stitch points.
    let split = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/e-split.toml");
    let out = run_from(&split, &x, &out_dir, "20", "2");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("[[split]]"), "{}", stderr(&out));
}
