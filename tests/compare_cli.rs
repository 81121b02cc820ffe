//! `timplan compare`: the JSON it prints, the table, programs read under a
//! machine profile, and the errors a user meets.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// 40 × 30 mm domain, a 30 × 20 mm cooling surface at (5, 5), gap 0.5 mm:
/// `A0 = 300 mm³`.
const PRODUCT: &str = r#"
name = "Compare CLI bench"
[domain]
width = 40.0
height = 30.0
[process]
gap = 0.5
bead_width = 2.0
[[cooling]]
outer = [[5.0, 5.0], [35.0, 5.0], [35.0, 25.0], [5.0, 25.0]]
"#;

const SERPENTINE: &str =
    r#"{"strokes": [[[8, 8], [32, 8], [32, 15], [8, 15], [8, 22], [32, 22]]]}"#;
const X: &str = r#"{"strokes": [[[7, 7], [33, 23]], [[7, 23], [33, 7]]]}"#;

/// The same serpentine as a LinuxCNC program for `linuxcnc-gantry` (product
/// origin at machine (100, 100, 40), dispense Z 0.8 mm above the part):
/// 60 mm³/s at F1000 is 3.6 mm³/mm, plus a 0.15 s pre-flow dot of 9 mm³.
const SERPENTINE_NGC: &str = "\
(serpentine, three passes)
G21 G90 G17 G94
G0 Z50
G0 X108 Y108
G1 Z40.8 F600
M64 P0
G4 P0.15
G1 X132 F1000
G1 Y115
G1 X108
G1 Y122
G1 X132
M63 P0
G0 Z50
M2
";

struct Bench {
    dir: tempfile::TempDir,
}

impl Bench {
    fn new() -> Bench {
        let dir = tempfile::tempdir().unwrap();
        let bench = Bench { dir };
        bench.write("product.toml", PRODUCT);
        bench.write("serpentine.json", SERPENTINE);
        bench.write("x.json", X);
        bench.write("serpentine.ngc", SERPENTINE_NGC);
        bench
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn file(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn run(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_timplan"))
            .arg("compare")
            .arg(self.file("product.toml"))
            .args(args.iter().map(|a| {
                let p = self.file(a);
                if p.exists() {
                    p.into_os_string()
                } else {
                    a.into()
                }
            }))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
    }

    fn json(&self, args: &[&str]) -> Value {
        let mut all = args.to_vec();
        all.push("--json");
        let out = self.run(&all);
        assert!(out.status.success(), "{}", stderr(&out));
        serde_json::from_slice(&out.stdout).unwrap()
    }
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number: {}", v[key]))
}

#[test]
fn json_holds_the_target_and_both_sides_figures() {
    let bench = Bench::new();
    let v = bench.json(&["--expert", "serpentine.json", "--optimized", "x.json"]);
    let c = number(&v, "coverage");
    assert!(c > 0.5 && c <= 1.0, "C* = {c}");
    assert_eq!(v["target"]["rule"], "knee");
    assert_eq!(number(&v, "nominal_amount_mm3"), 300.0);
    for (side, strokes, segments) in [("expert", 1, 5), ("optimized", 2, 2)] {
        let s = &v[side];
        assert_eq!(s["reachable"], true, "{side}");
        assert!(number(s, "overflow_ratio") >= 0.0);
        let amount = number(s, "amount_mm3");
        assert!(amount > 150.0 && amount <= 900.0, "{side}: {amount}");
        assert!(number(s, "coverage") >= c);
        assert_eq!(s["strokes"], strokes);
        assert_eq!(s["segments"], segments);
        assert_eq!(s["curve"].as_array().unwrap().len(), 126);
        assert!(
            s.get("cycle_time_s").is_none(),
            "no cycle time without a profile"
        );
    }
    // 24 + 7 + 24 + 7 + 24 mm.
    assert!((number(&v["expert"], "length_mm") - 86.0).abs() < 1e-9);
}

#[test]
fn given_coverage_is_the_target() {
    let bench = Bench::new();
    let v = bench.json(&[
        "--expert",
        "serpentine.json",
        "--optimized",
        "x.json",
        "--coverage",
        "0.8",
    ]);
    assert_eq!(number(&v, "coverage"), 0.8);
    assert_eq!(v["target"]["rule"], "given");
}

#[test]
fn a_path_that_cannot_reach_the_target_is_reported_not_an_error() {
    let bench = Bench::new();
    // Written in machine coordinates by mistake: 100 mm off the product.
    bench.write(
        "off.json",
        r#"{"strokes": [[[108, 108], [132, 108], [132, 115], [108, 115]]]}"#,
    );
    let v = bench.json(&["--expert", "serpentine.json", "--optimized", "off.json"]);
    assert_eq!(v["expert"]["reachable"], true);
    assert_eq!(v["optimized"]["reachable"], false);
    assert_eq!(v["optimized"]["amount_mm3"], Value::Null);
    assert_eq!(v["optimized"]["overflow_ratio"], Value::Null);
    let table = bench.run(&["--expert", "serpentine.json", "--optimized", "off.json"]);
    assert!(table.status.success());
    assert!(String::from_utf8_lossy(&table.stdout).contains("not reached"));
}

#[test]
fn a_program_without_a_machine_profile_is_a_clear_error() {
    let bench = Bench::new();
    let out = bench.run(&["--expert", "serpentine.ngc", "--optimized", "x.json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("--expert"), "{err}");
    assert!(err.contains("serpentine.ngc"), "{err}");
    assert!(err.contains("--machine"), "{err}");
}

#[test]
fn a_program_is_read_under_its_profile_and_timed() {
    let bench = Bench::new();
    let v = bench.json(&[
        "--expert",
        "serpentine.ngc",
        "--optimized",
        "x.json",
        "--machine",
        "linuxcnc-gantry",
    ]);
    assert_eq!(v["machine"], "linuxcnc-gantry");
    let e = &v["expert"];
    assert_eq!(e["input"], "program");
    // The as-run path comes as the program's 5 moves cut into pieces of
    // cell/4; its segments are the 5 straight moves an engineer counts.
    assert_eq!(e["strokes"].as_u64(), Some(1));
    assert_eq!(e["segments"].as_u64(), Some(5), "{e}");
    assert_eq!(e["dots"], 1);
    // Back in product coordinates: the same 86 mm serpentine.
    assert!((number(e, "length_mm") - 86.0).abs() < 1e-9);
    // 86 mm at 3.6 mm³/mm and the 9 mm³ pre-flow dot, plus what the valve
    // lays while the head speeds up and slows down at the ends and corners
    // (a = 1500 mm/s² from and to 16.7 mm/s: a few mm³).
    let own = number(e, "own_amount_mm3");
    assert!(
        own > 86.0 * 3.6 + 9.0 && own < 1.05 * (86.0 * 3.6 + 9.0),
        "{own}"
    );
    for side in ["expert", "optimized"] {
        let t = number(&v[side], "cycle_time_s");
        assert!(t > 0.0 && t < 60.0, "{side}: {t} s");
    }
    // As written: 86 mm at 1000 mm/min alone takes 5.16 s.
    assert!(number(e, "cycle_time_as_written_s") > 5.16);
    assert_eq!(v["optimized"]["cycle_time_as_written_s"], Value::Null);
}

#[test]
fn markdown_table_has_a_row_per_figure() {
    let bench = Bench::new();
    let out = bench.run(&[
        "--expert",
        "serpentine.json",
        "--optimized",
        "x.json",
        "--markdown",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for row in [
        "| overflow ratio at C*",
        "| amount at C* (mm³)",
        "| strokes",
        "| segments",
        "| length (mm)",
    ] {
        assert!(text.contains(row), "missing {row:?} in\n{text}");
    }
    let header = text.lines().find(|l| l.starts_with('|')).unwrap();
    assert!(
        header.contains("expert") && header.contains("optimized"),
        "{header}"
    );
}

#[test]
fn picture_shows_both_paths_and_the_curves() {
    let bench = Bench::new();
    let svg_file = bench.file("cmp.svg");
    let out = bench.run(&[
        "--expert",
        "serpentine.json",
        "--optimized",
        "x.json",
        "-o",
        svg_file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&svg_file).unwrap();
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert_eq!(
        svg.matches("<svg x=").count(),
        2,
        "two scenes placed on one page"
    );
    assert!(svg.contains("Expert: serpentine.json"));
    assert!(svg.contains("Optimized: x.json"));
    assert!(svg.matches("<polyline").count() >= 2);
}

#[test]
fn the_table_marks_unusable_paths_adds_the_fixed_targets_and_ends_with_a_verdict() {
    let bench = Bench::new();
    let v = bench.json(&["--expert", "serpentine.json", "--optimized", "x.json"]);
    let fixed = v["fixed_targets"].as_array().unwrap();
    assert_eq!(fixed.len(), 3);
    assert_eq!(v["verdict"]["targets"], 4);
    let wins = v["verdict"]["expert_wins"].as_u64().unwrap()
        + v["verdict"]["optimized_wins"].as_u64().unwrap();
    assert!(wins <= 4);
    for side in ["expert", "optimized"] {
        let usable = v[side]["usable"].as_bool().unwrap();
        let m = &v[side]["metrics"];
        assert_eq!(
            usable,
            number(m, "void") <= 0.05 && number(m, "taboo") <= 0.01
        );
    }
    let out = bench.run(&["--expert", "serpentine.json", "--optimized", "x.json"]);
    let text = String::from_utf8(out.stdout).unwrap();
    for row in [
        "overflow ratio at 90 %",
        "overflow ratio at 95 %",
        "overflow ratio at 98 %",
    ] {
        assert!(text.contains(row), "{row} missing:\n{text}");
    }
    let verdict = text.lines().last().unwrap();
    assert!(verdict.starts_with("verdict: "), "{text}");
    assert!(!text.contains("η"), "the knee is said in words:\n{text}");
}
