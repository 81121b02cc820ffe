//! Region floors on the command line (`docs/optimizer.md`, "Region
//! floors"; `docs/model.md §4.5`). `optimize`: `best.json` lists every
//! region's coverage under both models with its floor where it has one, a
//! floor missed makes the result unconverged, the console and the report
//! show the regions, and a region the delivered path leaves below 80 % is
//! warned of, floor or not. `evaluate` and `compare` give the floors too.

mod common;

use common::timplan;

/// Two pads 10 mm apart, the left with a floor. `--strokes 1` and a tiny
/// budget make one stroke that serves them unevenly.
const TWO_PADS: &str = r#"
name = "two pads"
[domain]
width = 40.0
height = 16.0
cell = 1.0
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
name = "left"
outer = [[3.0, 3.0], [15.0, 3.0], [15.0, 13.0], [3.0, 13.0]]
min_coverage = 0.95
[[cooling]]
name = "right"
outer = [[25.0, 3.0], [37.0, 3.0], [37.0, 13.0], [25.0, 13.0]]
"#;

/// `optimize` of `product` into `out_dir` with a tiny budget: one stroke
/// over both pads that serves them unevenly.
fn small_optimize(product: &std::path::Path, out_dir: &std::path::Path) -> std::process::Output {
    timplan(&[
        "optimize",
        product.to_str().unwrap(),
        "--runs",
        "2",
        "--evals",
        "30",
        "--segments",
        "2..3",
        "--strokes",
        "1",
        "--quiet",
        "--out",
        out_dir.to_str().unwrap(),
    ])
}

#[test]
fn best_json_the_console_and_the_report_give_every_region_and_its_floor() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("two.toml");
    std::fs::write(&product, TWO_PADS).unwrap();
    let out_dir = dir.path().join("out");
    let run = small_optimize(&product, &out_dir);
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("best.json")).unwrap()).unwrap();
    let regions = best["regions"].as_array().expect("regions[]");
    assert_eq!(regions.len(), 2);
    assert_eq!(regions[0]["name"], "left");
    assert_eq!(regions[0]["min_coverage"], 0.95);
    assert!(regions[1].get("min_coverage").is_none(), "{}", regions[1]);
    // Under Hele-Shaw too, in the delivered path's record.
    let hele_shaw = best["delivered"]["hele_shaw"]["regions"]
        .as_array()
        .expect("delivered.hele_shaw.regions[]");
    assert_eq!(hele_shaw.len(), 2);
    let heuristic = &best["delivered"]["heuristic"]["regions"];
    let mut below_80 = 0;
    let mut floor_missed = false;
    for (i, r) in regions.iter().enumerate() {
        let name = r["name"].as_str().unwrap();
        let h = r["coverage"].as_f64().unwrap();
        assert_eq!(heuristic[i]["coverage"], r["coverage"]);
        assert_eq!(hele_shaw[i]["name"], r["name"]);
        let s = hele_shaw[i]["coverage"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&h) && (0.0..=1.0).contains(&s), "{r}");
        // Every region in the console, under both models.
        assert!(stdout.contains(&format!("    {name} ")), "{stdout}");
        let warned = stderr.contains(&format!(
            "the delivered path leaves the cooling region {name} at"
        ));
        assert_eq!(warned, h.min(s) < 0.8, "{name}: {h}, {s}: {stderr}");
        below_80 += usize::from(h.min(s) < 0.8);
        if let Some(m) = r["min_coverage"].as_f64() {
            floor_missed |= h.min(s) < m;
        }
    }
    // The case tests something: a region is warned of, and the floor is
    // missed, so the result is not usable and optimize says so.
    assert!(below_80 > 0, "{stdout}");
    assert!(floor_missed, "{stdout}");
    assert_eq!(best["converged"], false);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stdout.contains("every region at its floor"), "{stdout}");
    assert!(
        stdout.contains("left") && stdout.contains("floor 95 %"),
        "{stdout}"
    );
    // The heuristic's metrics count the floors missed.
    assert!(
        best["metrics"]["floors_missed"].as_u64().is_some(),
        "{best}"
    );
    assert!(
        best["metrics"]["terms"]["floor"].as_f64().is_some(),
        "{best}"
    );
    let report = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    // The report's regions table has a column of floors.
    assert!(report.contains("<th class=\"num\">floor</th>"), "report");
    let row = |name: &str| {
        let at = report.find(&format!("<tr><td>{name}</td>")).unwrap();
        report[at..at + report[at..].find("</tr>").unwrap()].to_string()
    };
    // The report's picture and table are the heuristic's.
    let missed = if regions[0]["coverage"].as_f64().unwrap() < 0.95 {
        "MISSED"
    } else {
        "met"
    };
    assert!(
        row("left").contains(&format!("95.0 %, {missed}")),
        "{}",
        row("left")
    );
    assert!(
        row("right").contains("<td class=\"num\">none</td>"),
        "{}",
        row("right")
    );
}

#[test]
fn a_product_without_floors_has_no_floor_keys() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("two.toml");
    std::fs::write(&product, TWO_PADS.replace("min_coverage = 0.95\n", "")).unwrap();
    let out_dir = dir.path().join("out");
    let run = small_optimize(&product, &out_dir);
    assert!(run.status.code().is_some_and(|c| c <= 1));
    let text = std::fs::read_to_string(out_dir.join("best.json")).unwrap();
    assert!(!text.contains("floor"), "{text}");
    let report = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert!(!report.contains("floor"), "report");
}

/// A serpentine over the left pad alone.
const LEFT_ONLY: &str =
    r#"{"strokes": [[[4, 4.5], [14, 4.5], [14, 8], [4, 8], [4, 11.5], [14, 11.5]]]}"#;

#[test]
fn evaluate_gives_the_floor_term_and_each_regions_floor() {
    let dir = tempfile::tempdir().unwrap();
    let product = dir.path().join("two.toml");
    std::fs::write(
        &product,
        TWO_PADS.replace("min_coverage = 0.95\n", "").replace(
            "name = \"right\"\n",
            "name = \"right\"\nmin_coverage = 0.5\n",
        ),
    )
    .unwrap();
    let path = dir.path().join("left.json");
    std::fs::write(&path, LEFT_ONLY).unwrap();
    let (product, path) = (product.to_str().unwrap(), path.to_str().unwrap());
    let run = timplan(&["evaluate", product, path, "--json"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let right = &json["regions"][1];
    assert_eq!(right["min_coverage"], 0.5);
    assert!(json["regions"][0].get("min_coverage").is_none());
    // The right pad is dry: 100 · (0.5 − cov) is in the objective, and
    // the path is not converged.
    let cov = right["coverage"].as_f64().unwrap();
    assert!(cov < 0.5, "{json}");
    let floor = json["terms"]["floor"].as_f64().unwrap();
    assert!((floor - (0.5 - cov)).abs() < 1e-12, "{json}");
    assert_eq!(json["floors_missed"], 1);
    assert_eq!(json["converged"], false);
    let text = String::from_utf8(timplan(&["evaluate", product, path]).stdout).unwrap();
    assert!(text.contains("floor 50 %, MISSED"), "{text}");
    assert!(text.contains("every region at its floor"), "{text}");
    assert!(text.contains("    floor "), "{text}");
    // compare: a column of floors, each side's coverage marked below it.
    let run = timplan(&["compare", product, "--expert", path, "--optimized", path]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = &text[text.find("coverage per cooling region").unwrap()..];
    assert!(table.contains("floor"), "{text}");
    let right_row = table.lines().find(|l| l.contains("right")).unwrap();
    assert!(
        right_row.contains("(below)") && right_row.contains("50.00 %"),
        "{right_row}"
    );
    let run = timplan(&[
        "compare",
        product,
        "--expert",
        path,
        "--optimized",
        path,
        "--json",
    ]);
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(json["expert"]["regions"]["regions"][1]["min_coverage"], 0.5);
}
