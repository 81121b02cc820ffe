//! The expert programs in `samples/experts/`: each sample product has the
//! four hand-written patterns, in both shipped dialects; each program says
//! what it stands for, lays about the product's nominal amount, and reads
//! back to the strokes and dots of its `path.json` twin.

use std::path::{Path as FsPath, PathBuf};
use timplan::gcode::import::import_program;
use timplan::machine::{Profile, read_options};
use timplan::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `A0 = A_cool · h_design` of each sample product (its cooling area from
/// its `samples/*.toml` times its widest gap).
const NOMINAL_MM3: [(&str, f64); 6] = [
    ("a-ecu-pad", 36.0 * 24.0 * 0.4),
    ("b-power-module", 40.0 * 40.0 * 0.5),
    // The 40 × 40 U without its 12 × 17 notch.
    ("c-l-shape", (40.0 * 40.0 - 12.0 * 17.0) * 0.5),
    ("d-inverter-strip", 90.0 * 12.0 * 0.6),
    ("e-split", 70.0 * 40.0 * 0.5),
    // Two DBC pads of 36 × 40.
    ("g-igbt-two-pads", 2.0 * 36.0 * 40.0 * 0.5),
];

const PATTERNS: [&str; 4] = ["serpentine", "x", "lines", "dots"];

/// The profile a program is written for, by its extension.
fn profile_for(program: &FsPath) -> (&'static str, Profile) {
    let name = match program.extension().and_then(|e| e.to_str()) {
        Some("ngc") => "linuxcnc-gantry",
        Some("gcode") => "marlin-dispenser",
        other => panic!("{}: unexpected extension {other:?}", program.display()),
    };
    let file = PathBuf::from(ROOT)
        .join("machines")
        .join(format!("{name}.toml"));
    (name, Profile::load(&file).unwrap())
}

/// Every program of a product, found by pattern name.
fn programs(product: &str) -> Vec<PathBuf> {
    let dir = PathBuf::from(ROOT).join("samples/experts").join(product);
    PATTERNS
        .iter()
        .map(|p| {
            ["ngc", "gcode"]
                .iter()
                .map(|e| dir.join(format!("{p}.{e}")))
                .find(|f| f.is_file())
                .unwrap_or_else(|| panic!("{}: no {p}.ngc or {p}.gcode", dir.display()))
        })
        .collect()
}

fn read(program: &FsPath) -> (String, Path) {
    let (_, profile) = profile_for(program);
    let text = std::fs::read_to_string(program).unwrap();
    let import = import_program(text.as_bytes(), &read_options(&profile).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", program.display()));
    (text, import.path.map_points(|p| profile.to_product(p)))
}

#[test]
fn every_sample_product_has_the_four_patterns_in_both_dialects() {
    for (product, _) in NOMINAL_MM3 {
        let files = programs(product);
        let exts: Vec<&str> = files
            .iter()
            .map(|f| f.extension().unwrap().to_str().unwrap())
            .collect();
        assert!(
            exts.contains(&"ngc") && exts.contains(&"gcode"),
            "{product}: {exts:?}"
        );
    }
}

#[test]
fn each_program_opens_with_what_it_stands_for() {
    for (product, _) in NOMINAL_MM3 {
        for file in programs(product) {
            let (name, _) = profile_for(&file);
            let (text, _) = read(&file);
            let first = text.lines().next().unwrap();
            assert!(
                first.starts_with('(') || first.starts_with(';'),
                "{}: first line is no comment",
                file.display()
            );
            let head: String = text.lines().take(3).collect();
            assert!(
                head.contains(&format!("samples/{product}.toml")) && head.contains(name),
                "{}: the opening comment names neither the product nor the machine",
                file.display()
            );
        }
    }
}

#[test]
fn each_program_lays_about_its_products_nominal_amount() {
    for (product, a0) in NOMINAL_MM3 {
        for file in programs(product) {
            let (_, path) = read(&file);
            let lambdas = path.lambda_mm3_per_mm.clone().unwrap_or_default();
            let beads: f64 = path
                .segment_lengths()
                .iter()
                .zip(&lambdas)
                .map(|(ls, lam)| ls.iter().zip(lam).map(|(l, k)| l * k).sum::<f64>())
                .sum();
            let dots: f64 = path.dots.iter().map(|d| d.volume_mm3).sum();
            let share = (beads + dots) / a0;
            assert!(
                (0.95..=1.10).contains(&share),
                "{}: lays {:.1} mm³ = {share:.3}·A0",
                file.display(),
                beads + dots
            );
        }
    }
}

#[test]
fn each_program_reads_back_to_its_path_json_twin() {
    for (product, _) in NOMINAL_MM3 {
        for file in programs(product) {
            let (_, got) = read(&file);
            let twin = file.with_extension("json");
            let want = Path::load(&twin).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
            assert_eq!(got.strokes.len(), want.strokes.len(), "{}", twin.display());
            for (s, t) in got.strokes.iter().zip(&want.strokes) {
                assert_eq!(s.len(), t.len(), "{}", twin.display());
                for (p, q) in s.iter().zip(t) {
                    assert!(close(p[0], q[0]) && close(p[1], q[1]), "{}", twin.display());
                }
            }
            let (gl, wl) = (
                got.lambda_mm3_per_mm.unwrap_or_default(),
                want.lambda_mm3_per_mm.unwrap_or_default(),
            );
            assert_eq!(gl.len(), wl.len(), "{}", twin.display());
            for (a, b) in gl.iter().flatten().zip(wl.iter().flatten()) {
                assert!(close(*a, *b), "{}: λ {a} vs {b}", twin.display());
            }
            assert_eq!(got.dots.len(), want.dots.len(), "{}", twin.display());
            for (d, e) in got.dots.iter().zip(&want.dots) {
                assert!(
                    close(d.at[0], e.at[0])
                        && close(d.at[1], e.at[1])
                        && close(d.volume_mm3, e.volume_mm3),
                    "{}",
                    twin.display()
                );
            }
            assert!(want.extra.contains_key("comment"), "{}", twin.display());
        }
    }
}
