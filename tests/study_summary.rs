//! The study's figures (`docs/optimizer.md`, "Study"): mean coverage,
//! convergence ratio and their average per configuration, written with
//! Rust's shortest round-trip numbers, best rows marked.

use timplan::optimize::study::{RunRecord, StudyGrid, best_configs, study_csv, summarize};

const GRID: &str = r#"runs = 4
evals = 10
segments = 5

[[config]]
label = "a"
w_comp_tab = 100
w_void_area = 100
w_void_bin = 0
w_init_over = 0
f_con = "log"
f_area = "con"
f_init = "none"
paper = { coverage = 0.92, convergence = 0.78, average = 0.85 }

[[config]]
label = "b, binary"
w_comp_tab = 100
w_void_area = 0
w_void_bin = 100
w_init_over = 0
f_con = "log"
f_area = "con"
f_init = "none"
"#;

fn record(config: usize, run: usize, coverage: f64, converged: bool) -> RunRecord {
    RunRecord {
        config,
        run,
        seed: 0,
        segments: 5,
        evaluations: 10,
        objective: Some(1.0),
        coverage,
        taboo: 0.0,
        void: if converged { 0.0 } else { 0.25 },
        overflow_ratio: Some(0.1 * (run + 1) as f64),
        converged,
        path: vec![[0.0, 0.0]; 6],
        seconds: 1.0,
        cpu_seconds: None,
        crosscheck: None,
    }
}

#[test]
fn figures_are_mean_coverage_share_converged_and_their_mean() {
    let grid = StudyGrid::from_toml_str(GRID, "grid.toml").unwrap();
    let records = [
        record(0, 0, 0.80, true),
        record(0, 1, 0.90, true),
        record(0, 2, 1.00, false),
        record(0, 3, 0.70, false),
        record(1, 0, 0.50, false),
        record(1, 1, 0.50, false),
        record(1, 2, 0.50, false),
        record(1, 3, 0.50, true),
    ];
    let refs: Vec<&RunRecord> = records.iter().collect();
    let s = summarize(&grid.configs, &refs);
    // (0.8 + 0.9 + 1.0 + 0.7) / 4 = 0.85; 2 of 4 converged; (0.85 + 0.5) / 2.
    assert!((s[0].mean_coverage - 0.85).abs() < 1e-15);
    assert_eq!(s[0].convergence_ratio, 0.5);
    assert!((s[0].average_performance - 0.675).abs() < 1e-15);
    assert_eq!((s[0].runs, s[0].converged_runs), (4, 2));
    assert!((s[0].mean_overflow_ratio.unwrap() - 0.25).abs() < 1e-15);
    assert_eq!(s[0].mean_void, 0.125);
    assert_eq!(s[1].mean_coverage, 0.5);
    assert_eq!(s[1].convergence_ratio, 0.25);
    assert_eq!(s[1].average_performance, 0.375);
    assert_eq!(best_configs(&s), [0]);

    let csv = study_csv(&grid.configs, &s);
    let lines: Vec<&str> = csv.lines().collect();
    // Shortest round-trip numbers; a label with a comma is quoted; no paper
    // figures leave their cells empty.
    assert_eq!(
        lines[2],
        "2,\"b, binary\",100,0,100,0,log,con,none,4,1,0.5,0.25,0.375,0.25,0.1875,0,3,1,0.5,,,,,,,,"
    );
    assert!(
        lines[1].starts_with("1,a,100,100,0,0,log,con,none,4,2,"),
        "{}",
        lines[1]
    );
    assert!(lines[1].ends_with(",0.92,0.78,0.85"), "{}", lines[1]);
    let mean_coverage: f64 = lines[1].split(',').nth(11).unwrap().parse().unwrap();
    assert_eq!(
        mean_coverage, s[0].mean_coverage,
        "the CSV number reads back to the same bits"
    );
}
