//! Study grid files (`docs/optimizer.md`, "Study"): the shipped grids read
//! as the paper's table says, and a bad grid is refused at its line and
//! column with what would be accepted.

mod common;
use timplan::optimize::study::StudyGrid;
use timplan::product::Weighting;

fn refusal(text: &str) -> String {
    StudyGrid::from_toml_str(text, "grid.toml")
        .expect_err("the grid must be refused")
        .to_string()
}

const ONE_CONFIG: &str = r#"runs = 3
evals = 60
segments = "5..10"

[[config]]
w_comp_tab = 100
w_void_area = 100
w_void_bin = 0
w_init_over = 0
f_con = "log"
f_area = "con"
f_init = "none"
"#;

#[test]
fn the_paper_grid_holds_the_56_rows_of_the_appendix_table() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let grid =
        StudyGrid::load(&std::path::Path::new(dir).join("samples/study-paper.toml")).unwrap();
    assert_eq!((grid.runs, grid.evals), (100, 1000));
    assert_eq!(grid.segments.to_string(), "5..10");
    // The paper's appendix table, vendored (`tests/data/README.md`).
    let table = common::data_dir().join("study-paper.csv");
    let csv =
        std::fs::read_to_string(&table).unwrap_or_else(|e| panic!("{}: {e}", table.display()));
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(grid.configs.len(), 56);
    assert_eq!(rows.len(), 56);
    for (c, row) in grid.configs.iter().zip(&rows) {
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        assert_eq!(c.label.as_deref(), Some(row[0]));
        assert_eq!(
            [c.w_comp_tab, c.w_void_area, c.w_void_bin, c.w_init_over],
            [num(1), num(2), num(3), num(4)],
            "row {}",
            row[0]
        );
        assert_eq!(
            [c.f_con.name(), c.f_area.name(), c.f_init.name()],
            [row[5], row[6], row[7]]
        );
        let p = c.paper.unwrap();
        assert_eq!(
            [p.coverage, p.convergence, p.average],
            [num(8), num(9), num(10)]
        );
        let objective = c.objective();
        assert_eq!((objective.w_comp_cool, objective.w_comp_over), (0.0, 1.0));
    }
}

#[test]
fn the_quick_grid_is_small() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let grid =
        StudyGrid::load(&std::path::Path::new(dir).join("samples/study-quick.toml")).unwrap();
    assert!(grid.configs.len() * grid.runs * grid.evals <= 20_000);
}

#[test]
fn a_minimal_grid_reads_with_seed_zero_and_no_paper_figures() {
    let grid = StudyGrid::from_toml_str(ONE_CONFIG, "grid.toml").unwrap();
    assert_eq!(grid.seed, 0);
    assert_eq!(grid.configs[0].f_con, Weighting::Log);
    assert_eq!(grid.configs[0].paper, None);
    assert_eq!(grid.configs[0].name(0), "1");
    let single = ONE_CONFIG.replace("\"5..10\"", "7");
    assert_eq!(
        StudyGrid::from_toml_str(&single, "g")
            .unwrap()
            .segments
            .to_string(),
        "7..7"
    );
}

#[test]
fn an_unknown_key_is_refused_at_its_line_and_column_with_the_accepted_keys() {
    let err =
        refusal(&ONE_CONFIG.replace("f_init = \"none\"", "f_init = \"none\"\nw_comp_cool = 1"));
    assert!(
        err.starts_with("grid.toml:13:1: unknown field `w_comp_cool`"),
        "{err}"
    );
    assert!(err.contains("w_void_area"), "{err}");
    let err = refusal(&format!("budget = 5\n{ONE_CONFIG}"));
    assert!(
        err.starts_with("grid.toml:1:1: unknown field `budget`"),
        "{err}"
    );
}

#[test]
fn a_weighting_outside_its_strategy_is_refused_with_the_accepted_names() {
    let err = refusal(&ONE_CONFIG.replace("f_con = \"log\"", "f_con = \"squ\""));
    assert_eq!(
        err,
        "grid.toml:10:9: config[0].f_con = \"squ\" is not accepted; accepted: con, log"
    );
    let err = refusal(&ONE_CONFIG.replace("f_init = \"none\"", "f_init = \"con\""));
    assert!(err.ends_with("accepted: none, lin, log"), "{err}");
}

#[test]
fn bad_numbers_are_refused_where_they_stand() {
    let err = refusal(&ONE_CONFIG.replace("w_void_bin = 0", "w_void_bin = -1"));
    assert_eq!(
        err,
        "grid.toml:8:14: config[0].w_void_bin must be a finite number ≥ 0, found -1"
    );
    let err = refusal(&ONE_CONFIG.replace("runs = 3", "runs = 0"));
    assert!(
        err.starts_with("grid.toml:1:8: `runs` must be from 1"),
        "{err}"
    );
    let err = refusal(&ONE_CONFIG.replace("evals = 60", "evals = \"many\""));
    assert!(err.starts_with("grid.toml:2:9:"), "{err}");
    let err = refusal(&ONE_CONFIG.replace(
        "f_init = \"none\"",
        "f_init = \"none\"\npaper = { coverage = 1.2, convergence = 0.5, average = 0.5 }",
    ));
    assert!(
        err.contains("config[0].paper.coverage must be a share from 0 to 1, found 1.2"),
        "{err}"
    );
}

#[test]
fn a_bad_segment_range_is_refused_with_the_form_that_works() {
    for bad in [
        "\"10..5\"",
        "\"0..4\"",
        "\"5-10\"",
        "\"5..\"",
        "0",
        "5.5",
        "[5, 10]",
    ] {
        let err = refusal(&ONE_CONFIG.replace("\"5..10\"", bad));
        assert!(err.starts_with("grid.toml:3:12:"), "{bad}: {err}");
        assert!(
            err.contains("segments = \\\"5..10\\\"") || err.contains("segments = \"5..10\""),
            "{bad}: {err}"
        );
    }
}

#[test]
fn a_grid_without_configurations_or_required_keys_is_refused() {
    let err = refusal("runs = 1\nevals = 1\nsegments = 5\n");
    assert!(err.contains("no configuration"), "{err}");
    let err = refusal(&ONE_CONFIG.replace("f_area = \"con\"\n", ""));
    assert!(err.contains("missing field `f_area`"), "{err}");
}
