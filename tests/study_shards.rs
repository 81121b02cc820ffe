//! Sharding a study (`docs/optimizer.md`, "Study"): shards merge into
//! exactly what one machine writes, and a merge refuses runs missing, runs
//! given twice and shards of different studies.

mod study_support;
use study_support::*;

#[test]
fn three_shards_merge_into_the_unsharded_study_byte_for_byte() {
    let s = Setup::new();
    ok(s.study("whole", &["--threads", "2"]));
    for shard in ["1/3", "2/3", "3/3"] {
        let out = format!("shard{}", &shard[..1]);
        ok(s.study(&out, &["--shard", shard, "--threads", "1"]));
        // A shard alone has no table: its figures would be partial.
        assert!(!exists(&s.path(&format!("{out}/study.csv"))));
    }
    ok(s.merge(&["shard1", "shard2", "shard3"], "merged"));
    assert_same_outputs(&s, "whole", "merged");
    assert_eq!(
        runs_without_times(&s, "whole"),
        runs_without_times(&s, "merged")
    );
    // 3 configurations × 3 runs = 9 pairs; shard 2 holds pairs 1, 4, 7:
    // run 1 of each configuration.
    let pairs: Vec<(u64, u64)> = runs_without_times(&s, "shard2")
        .iter()
        .map(|v| (v["config"].as_u64().unwrap(), v["run"].as_u64().unwrap()))
        .collect();
    assert_eq!(pairs, [(0, 1), (1, 1), (2, 1)]);
}

#[test]
fn thread_count_changes_no_byte_of_the_outputs() {
    let s = Setup::new();
    ok(s.study("one", &["--threads", "1"]));
    ok(s.study("two", &["--threads", "2"]));
    assert_same_outputs(&s, "one", "two");
}

#[test]
fn whole_study_table_has_one_row_per_configuration_with_the_three_figures() {
    let s = Setup::new();
    ok(s.study("whole", &[]));
    let csv = s.lines("whole/study.csv");
    assert_eq!(csv.len(), 4, "header and three rows");
    let header: Vec<&str> = csv[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let runs = s.lines("whole/runs.jsonl");
    for (c, row) in csv[1..].iter().enumerate() {
        let cells: Vec<&str> = row.split(',').collect();
        // The figures recomputed here from the runs: mean coverage, share of
        // converged runs, and their mean.
        let mine: Vec<serde_json::Value> = runs
            .iter()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
            .filter(|v| v["config"] == c as u64)
            .collect();
        assert_eq!(mine.len(), 3);
        let coverage: f64 = mine
            .iter()
            .map(|v| v["coverage"].as_f64().unwrap())
            .sum::<f64>()
            / 3.0;
        let converged = mine.iter().filter(|v| v["converged"] == true).count() as f64 / 3.0;
        let num = |name: &str| cells[col(name)].parse::<f64>().unwrap();
        assert!((num("mean_coverage") - coverage).abs() < 1e-12);
        assert!((num("convergence_ratio") - converged).abs() < 1e-12);
        assert!((num("average_performance") - (coverage + converged) / 2.0).abs() < 1e-12);
        assert_eq!(cells[col("runs")], "3");
        // The best run by the optimizer's rule (converged first, then the
        // lowest objective, then the lower run), and its cross-check as
        // journalled.
        let objective = |v: &serde_json::Value| v["objective"].as_f64().unwrap_or(f64::INFINITY);
        let best = mine
            .iter()
            .min_by(|a, b| {
                (b["converged"] == true)
                    .cmp(&(a["converged"] == true))
                    .then(objective(a).total_cmp(&objective(b)))
                    .then(a["run"].as_u64().cmp(&b["run"].as_u64()))
            })
            .unwrap();
        assert_eq!(cells[col("best_run")], best["run"].to_string());
        assert_eq!(num("best_objective"), objective(best));
        let cross = &best["crosscheck"];
        assert_eq!(
            num("hele_shaw_objective"),
            cross["objective"].as_f64().unwrap()
        );
        assert_eq!(
            num("hele_shaw_coverage"),
            cross["coverage"].as_f64().unwrap()
        );
        let iou = num("crosscheck_iou");
        assert!(iou > 0.0 && iou <= 1.0, "{iou}");
        let verdict = cells[col("crosscheck_verdict")];
        assert_eq!(verdict == "agree", cross["agree"] == true, "{verdict}");
    }
    // Every run of the journal carries its cross-check.
    assert!(runs.iter().all(|l| l.contains("\"crosscheck\":{")));
    assert_eq!(csv[1].split(',').nth(1), Some("area"));
    // The paper's figures ride along; the third configuration has none.
    assert!(csv[1].ends_with(",0.92,0.78,0.85"), "{}", csv[1]);
    assert!(csv[3].ends_with(",,,"), "{}", csv[3]);
    let md = String::from_utf8(s.read("whole/study.md")).unwrap();
    assert!(md.contains("| w_comp,tab |"), "{md}");
    assert!(md.contains("**"), "best values are bold:\n{md}");
    assert!(
        md.contains("## Cross-check of each configuration's best run")
            && md.contains("| coverage (Hele-Shaw) |"),
        "{md}"
    );
    let svg = String::from_utf8(s.read("whole/study.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("convergence ratio (paper)"));
    assert!(
        svg.contains("best run&apos;s coverage (Hele-Shaw)")
            || svg.contains("best run's coverage (Hele-Shaw)")
    );
}

#[test]
fn merge_refuses_a_missing_run_naming_it() {
    let s = Setup::new();
    ok(s.study("shard1", &["--shard", "1/3"]));
    ok(s.study("shard2", &["--shard", "2/3"]));
    let err = refused(s.merge(&["shard1", "shard2"], "merged"));
    // Shard 3 holds pairs 2, 5, 8: run 2 of each configuration.
    assert!(err.contains("3 run(s) missing"), "{err}");
    assert!(err.contains("run 2 of configuration #area"), "{err}");
    assert!(!exists(&s.path("merged/study.csv")));
}

#[test]
fn merge_refuses_a_run_given_twice_naming_both_places() {
    let s = Setup::new();
    for shard in ["1/3", "2/3", "3/3"] {
        ok(s.study(&format!("shard{}", &shard[..1]), &["--shard", shard]));
    }
    // The same shard copied to a second folder.
    std::fs::create_dir(s.path("again")).unwrap();
    for f in ["study.json", "runs.jsonl"] {
        std::fs::copy(
            s.path(&format!("shard1/{f}")),
            s.path(&format!("again/{f}")),
        )
        .unwrap();
    }
    let err = refused(s.merge(&["shard1", "shard2", "shard3", "again"], "merged"));
    assert!(
        err.contains("run 0 of configuration #area appears twice"),
        "{err}"
    );
    assert!(
        err.contains("shard1/runs.jsonl:1") && err.contains("again/runs.jsonl:1"),
        "{err}"
    );

    // Twice within one shard's file.
    let mut text = s.read("shard2/runs.jsonl");
    let first_line: Vec<u8> = text.iter().copied().take_while(|&b| b != b'\n').collect();
    text.extend_from_slice(&first_line);
    text.push(b'\n');
    std::fs::write(s.path("shard2/runs.jsonl"), text).unwrap();
    let err = refused(s.merge(&["shard1", "shard2", "shard3"], "merged"));
    assert!(err.contains("appears twice"), "{err}");
    assert!(
        err.contains("shard2/runs.jsonl:1") && err.contains("shard2/runs.jsonl:4"),
        "{err}"
    );
}

#[test]
fn merge_refuses_shards_of_different_studies() {
    let s = Setup::new();
    ok(s.study("shard1", &["--shard", "1/2", "--evals", "60"]));
    ok(s.study("shard2", &["--shard", "2/2", "--evals", "61"]));
    let err = refused(s.merge(&["shard1", "shard2"], "merged"));
    assert!(err.contains("evals 60 vs 61"), "{err}");
    assert!(!exists(&s.path("merged/study.json")));
}

#[test]
fn merge_refuses_a_shard_that_was_stopped_mid_line() {
    let s = Setup::new();
    ok(s.study("shard1", &["--shard", "1/2"]));
    ok(s.study("shard2", &["--shard", "2/2"]));
    let mut text = s.read("shard2/runs.jsonl");
    text.truncate(text.len() - 20);
    std::fs::write(s.path("shard2/runs.jsonl"), text).unwrap();
    let err = refused(s.merge(&["shard1", "shard2"], "merged"));
    assert!(
        err.contains("shard2/runs.jsonl:4: a half-written last line"),
        "{err}"
    );
}

#[test]
fn resuming_with_other_arguments_is_refused() {
    let s = Setup::new();
    ok(s.study("out", &["--runs", "2"]));
    let err = refused(s.study("out", &["--runs", "3"]));
    assert!(err.contains("runs 2 vs 3"), "{err}");
    let err = refused(s.study("out", &["--runs", "2", "--shard", "1/2"]));
    assert!(err.contains("holds shard 1/1, not 1/2"), "{err}");
    // Another product in the same folder.
    std::fs::write(
        s.path("product.toml"),
        TINY_PRODUCT.replace("Tiny pad", "Other pad"),
    )
    .unwrap();
    let err = refused(s.study("out", &["--runs", "2"]));
    assert!(err.contains("product name"), "{err}");
    assert!(err.contains("product file hash"), "{err}");
}

#[test]
fn each_journalled_path_re_evaluates_to_its_recorded_metrics() {
    use timplan::model::{Model, ModelOptions};
    use timplan::path::Path;
    use timplan::product::Product;
    let s = Setup::new();
    ok(s.study("whole", &["--runs", "1"]));
    let product = Product::from_toml_str(TINY_PRODUCT, "product.toml").unwrap();
    // The metrics do not depend on the objective's weights.
    let model = Model::new(&product, ModelOptions::default());
    let mut ws = model.workspace();
    for line in s.lines("whole/runs.jsonl") {
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        let points: Vec<[f64; 2]> = serde_json::from_value(v["path"].clone()).unwrap();
        assert_eq!(points.len(), v["segments"].as_u64().unwrap() as usize + 1);
        let m = model
            .evaluate(&Path::from_strokes(vec![points]), &mut ws)
            .unwrap()
            .metrics;
        assert_eq!(m.coverage, v["coverage"].as_f64().unwrap());
        assert_eq!(m.converged, v["converged"].as_bool().unwrap());
        assert_eq!(m.overflow_ratio, v["overflow_ratio"].as_f64());
    }
}

/// Like every command, study-merge replaces an earlier result only with
/// --force; refused, it leaves the folder as it was.
#[test]
fn merging_into_a_folder_that_holds_results_needs_force() {
    let s = Setup::new();
    ok(s.study("shard1", &["--shard", "1/2", "--quiet"]));
    ok(s.study("shard2", &["--shard", "2/2", "--quiet"]));
    ok(s.merge(&["shard1", "shard2"], "merged"));
    let before = outputs(&s, "merged");
    std::fs::write(s.path("merged/notes.txt"), "mine").unwrap();
    let err = refused(s.merge(&["shard1", "shard2"], "merged"));
    assert!(err.contains("merged") && err.contains("--force"), "{err}");
    assert_eq!(outputs(&s, "merged"), before);
    assert_eq!(s.read("merged/notes.txt"), b"mine");
    let forced = std::process::Command::new(env!("CARGO_BIN_EXE_timplan"))
        .arg("study-merge")
        .arg(s.path("shard1"))
        .arg(s.path("shard2"))
        .arg("-o")
        .arg(s.path("merged"))
        .arg("--force")
        .output()
        .unwrap();
    ok(forced);
    assert_eq!(outputs(&s, "merged"), before);
}
