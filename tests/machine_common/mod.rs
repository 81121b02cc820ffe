//! Shared fixtures of the machine tests: the shipped profiles, a sample
//! product (a 40 × 30 mm part, a 30 × 20 mm cooling surface, two square
//! screw-hole keep-outs) and paths on it.
#![allow(dead_code)]

use std::path::PathBuf;
use timplan::machine::Profile;
use timplan::path::Path;
use timplan::product::{Domain, ObjectiveConfig, Process, Product, Region, RegionKind};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub const SHIPPED: [&str; 9] = [
    "linuxcnc-gantry",
    "linuxcnc-spindle-valve",
    "linuxcnc-analog",
    "linuxcnc-auger",
    "grbl-desktop",
    "grbl-laser-pump",
    "marlin-dispenser",
    "marlin-syringe",
    "fanuc-cell",
];

pub fn profile(name: &str) -> Profile {
    Profile::load(&repo().join("machines").join(format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A shipped profile with some of its TOML text replaced (`from` must occur).
pub fn profile_with(name: &str, from: &str, to: &str) -> Profile {
    let file = repo().join("machines").join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains(from), "{from:?} is not in {name}.toml");
    let shipped = profile(name);
    Profile::from_parts(
        &text.replace(from, to),
        &format!("{name}.toml"),
        shipped.template,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

pub fn product(name: &str) -> Product {
    let region = |kind, index, outer| Region {
        kind,
        index,
        outer,
        holes: vec![],
        circle: None,
        name: None,
        vent: false,
        min_coverage: None,
    };
    Product {
        name: name.to_string(),
        domain: Domain {
            width: 40.0,
            height: 30.0,
            cell: 0.8,
        },
        process: Process {
            gap_mm: 0.5,
            gap_min_mm: None,
            gap_max_mm: None,
            bead_width_mm: 2.0,
            amount_factor: 1.0,
        },
        cooling: vec![region(RegionKind::Cooling, 0, square(5.0, 5.0, 35.0, 25.0))],
        taboo: vec![
            region(RegionKind::Taboo, 0, square(1.0, 1.0, 4.0, 4.0)),
            region(RegionKind::Taboo, 1, square(36.0, 26.0, 39.0, 29.0)),
        ],
        objective: ObjectiveConfig::default(),
        splits: vec![],
    }
}

/// The amount that fills the sample's cooling surface at the gap:
/// 30 × 20 mm² × 0.5 mm.
pub const AMOUNT_MM3: f64 = 300.0;

/// A thicker bead for the serpentine (see `machine_export`).
pub const THICK_MM3: f64 = 400.0;

/// Three rows joined by 6 mm legs: four right-angle corners.
pub fn serpentine() -> Path {
    Path::from_strokes(vec![vec![
        [9.0, 9.0],
        [31.0, 9.0],
        [31.0, 15.0],
        [9.0, 15.0],
        [9.0, 21.0],
        [31.0, 21.0],
    ]])
}

/// Length of the serpentine: 3 × 22 + 2 × 6 mm.
pub const SERPENTINE_MM: f64 = 78.0;

pub fn line(from: [f64; 2], to: [f64; 2]) -> Path {
    Path::from_strokes(vec![vec![from, to]])
}
