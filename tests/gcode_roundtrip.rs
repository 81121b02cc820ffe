//! Round trip (`docs/programs.md`, Export step 7 and Import; issue 5): every
//! program that `export` writes reads back, under the same profile, as the
//! strokes it was meant to lay. Property test over every shipped profile ×
//! random paths (1–3 strokes of 2–8 points inside the cooling surface, clear
//! of the taboo zones and inside the machine envelope), with and without
//! `--round-corners`:
//!
//! - the importer's canonical strokes are the intended dispensing moves:
//!   same start, lines by end point, arcs by end point and centre (to
//!   1e-6 mm), same direction, same feed;
//! - the imported path, back in product coordinates and with arcs cut at the
//!   export's chord tolerance, is `run_path` point for point (to 1e-6 mm);
//! - and, independent of the exporter's own idea of the moves: without
//!   rounding the imported strokes are the user's points; with it they keep
//!   the user's end points and every arc has a radius of at least v²/a.
//!
//! Most generated paths are meant to pass (gentle bends, beads the pumps can
//! lay); the test counts the refusals and requires that at least 30 % of the
//! cases of every profile give a program, so that it proves something.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestError, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::PathBuf;
use timplan::gcode::canon::Canon;
use timplan::gcode::import::{Import, import_program};
use timplan::geom::{Point, dist};
use timplan::machine::export::CHORD_TOLERANCE_MM;
use timplan::machine::plan::Label;
use timplan::machine::{ExportOptions, ExportOutcome, Profile, export, read_options, read_program};
use timplan::path::Path;
use timplan::product::Product;

/// Positions must agree to this, mm (the export's self-check tolerance).
const TOL_MM: f64 = 1e-6;

/// Cases per profile; each is exported twice (with and without rounding).
const CASES: u32 = 256;

/// The share of cases per profile that must give a program.
const MIN_PROGRAM_SHARE: f64 = 0.30;

/// Product: a 120 × 90 mm domain, cooling surface [10, 110] × [10, 80];
/// taboo zones only in the 10 mm border band around it. Paths stay inside
/// `PATH_BOX`, at least 5 mm inside the cooling surface, so bead
/// (1 mm half width) and nozzle (≤ 0.8 mm) plus clearance (≤ 0.5 mm) never
/// reach a zone.
const DOMAIN_MM: [f64; 2] = [120.0, 90.0];
const PATH_BOX: [f64; 4] = [15.0, 15.0, 105.0, 75.0];

/// Every coordinate is a multiple of this, the last digit of the coarsest
/// shipped `decimals` (3): the user's points print exactly.
const GRID_MM: f64 = 1e-3;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every profile in `machines/`, by name.
fn shipped_profiles() -> Vec<(String, Profile)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join("machines"))
        .expect("machines/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let name = f.file_stem().unwrap().to_string_lossy().into_owned();
            let profile = Profile::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            (name, profile)
        })
        .collect()
}

/// A taboo zone in one of eight fixed slots of the border band (four
/// corners, four edge middles), so zones never overlap each other, the
/// cooling surface or the path box.
#[derive(Debug, Clone)]
struct Zone {
    slot: usize,
    /// 0..1: how much of its slot the zone fills.
    size: f64,
}

impl Zone {
    fn toml(&self) -> String {
        let s = 1.0 + 3.0 * self.size; // circle radius or half side, 1..4 mm
        let (w, h) = (DOMAIN_MM[0], DOMAIN_MM[1]);
        let corners = [
            [5.0, 5.0],
            [w - 5.0, 5.0],
            [w - 5.0, h - 5.0],
            [5.0, h - 5.0],
        ];
        let edges = [
            [w / 2.0, 5.0],
            [w - 5.0, h / 2.0],
            [w / 2.0, h - 5.0],
            [5.0, h / 2.0],
        ];
        if self.slot < 4 {
            let [x, y] = corners[self.slot];
            format!("[[taboo]]\ncircle = {{ center = [{x}, {y}], radius = {s} }}\n")
        } else {
            let [x, y] = edges[self.slot - 4];
            // Long along its edge: bottom and top lie, right and left stand.
            let (hx, hy) = if self.slot % 2 == 0 {
                (3.0 * s, s)
            } else {
                (s, 3.0 * s)
            };
            let (x0, y0, x1, y1) = (x - hx, y - hy, x + hx, y + hy);
            format!("[[taboo]]\nouter = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]]\n")
        }
    }
}

fn product(zones: &[Zone]) -> Product {
    let [w, h] = DOMAIN_MM;
    let mut text = format!(
        "name = \"round trip\"\n[domain]\nwidth = {w}\nheight = {h}\ncell = 1.0\n\
         [process]\ngap = 0.5\nbead_width = 2.0\n\
         [[cooling]]\nouter = [[10.0, 10.0], [110.0, 10.0], [110.0, 80.0], [10.0, 80.0]]\n"
    );
    for z in zones {
        text.push_str(&z.toml());
    }
    Product::from_toml_str(&text, "round-trip.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// One stroke before it is placed: a heading, the turn at each inner
/// vertex (rad, signed), each segment's length (mm), and where in the path
/// box it goes (0..1 of the room left).
#[derive(Debug, Clone)]
struct StrokeShape {
    heading: f64,
    turns: Vec<f64>,
    lengths: Vec<f64>,
    place: [f64; 2],
}

impl StrokeShape {
    /// The stroke, scaled down (never up) to fit the path box and snapped
    /// to the grid; turning angles are kept, and segments stay above
    /// 3 mm × 60/210 ≈ 0.86 mm (7 segments of ≤ 30 mm into a 60 mm box).
    fn points(&self) -> Vec<Point> {
        let mut p = [0.0, 0.0];
        let mut heading = self.heading;
        let mut raw = vec![p];
        for (k, l) in self.lengths.iter().enumerate() {
            if k > 0 {
                heading += self.turns[k - 1];
            }
            p = [p[0] + l * heading.cos(), p[1] + l * heading.sin()];
            raw.push(p);
        }
        let lo = raw
            .iter()
            .fold([f64::INFINITY; 2], |a, q| [a[0].min(q[0]), a[1].min(q[1])]);
        let hi = raw.iter().fold([f64::NEG_INFINITY; 2], |a, q| {
            [a[0].max(q[0]), a[1].max(q[1])]
        });
        let (bw, bh) = (PATH_BOX[2] - PATH_BOX[0], PATH_BOX[3] - PATH_BOX[1]);
        let scale = 1f64
            .min(bw / (hi[0] - lo[0]).max(1e-9))
            .min(bh / (hi[1] - lo[1]).max(1e-9));
        let room = [bw - scale * (hi[0] - lo[0]), bh - scale * (hi[1] - lo[1])];
        let snap = |v: f64| (v / GRID_MM).round() * GRID_MM;
        raw.iter()
            .map(|q| {
                [
                    snap(PATH_BOX[0] + room[0] * self.place[0] + scale * (q[0] - lo[0])),
                    snap(PATH_BOX[1] + room[1] * self.place[1] + scale * (q[1] - lo[1])),
                ]
            })
            .collect()
    }
}

/// A generated case: the path, the bead it lays (mm³/mm), the taboo zones.
#[derive(Debug, Clone)]
struct Case {
    strokes: Vec<StrokeShape>,
    lambda_mm3_per_mm: f64,
    zones: Vec<Zone>,
}

impl Case {
    fn path(&self) -> Path {
        Path::from_strokes(self.strokes.iter().map(StrokeShape::points).collect())
    }
}

/// A signed turn of at most `max_deg` degrees, in radians.
fn turn(max_deg: f64) -> impl Strategy<Value = f64> {
    (prop_oneof![Just(1.0), Just(-1.0)], 0.0..max_deg)
        .prop_map(|(sign, deg): (f64, f64)| sign * deg.to_radians())
}

/// The bends of one stroke: mostly gentle ones, which keep the feed; in
/// some strokes sharp ones too, which the corner check refuses unless they
/// are rounded.
fn turns(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        2 => prop::collection::vec(turn(12.0), n),
        1 => prop::collection::vec(prop_oneof![2 => turn(12.0), 1 => turn(110.0)], n),
    ]
}

fn stroke() -> impl Strategy<Value = StrokeShape> {
    (2usize..=8).prop_flat_map(|n| {
        (
            0.0..std::f64::consts::TAU,
            turns(n - 2),
            prop::collection::vec(3.0f64..30.0, n - 1),
            [0.0f64..=1.0, 0.0f64..=1.0],
        )
            .prop_map(|(heading, turns, lengths, place)| StrokeShape {
                heading,
                turns,
                lengths,
                place,
            })
    })
}

fn case() -> impl Strategy<Value = Case> {
    let lambda = prop_oneof![
        // Beads every shipped pump lays at some feed.
        9 => 2.0f64..8.0,
        // Too thin for every shipped pump even at the fastest feed.
        1 => 0.002f64..0.015,
    ];
    let zones =
        prop::sample::subsequence((0..8).collect::<Vec<usize>>(), 0..=4).prop_flat_map(|slots| {
            let n = slots.len();
            (Just(slots), prop::collection::vec(0.0f64..=1.0, n)).prop_map(|(slots, sizes)| {
                slots
                    .into_iter()
                    .zip(sizes)
                    .map(|(slot, size)| Zone { slot, size })
                    .collect()
            })
        });
    (prop::collection::vec(stroke(), 1..=3), lambda, zones).prop_map(
        |(strokes, lambda_mm3_per_mm, zones)| Case {
            strokes,
            lambda_mm3_per_mm,
            zones,
        },
    )
}

fn fail(message: String) -> TestCaseError {
    TestCaseError::fail(message)
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= TOL_MM)
}

/// The intended dispensing moves of stroke `s`, and where it starts (the
/// end of its descent).
fn intended_stroke(outcome: &ExportOutcome, s: usize) -> (Option<[f64; 3]>, Vec<&Canon>) {
    let start = outcome
        .moves
        .iter()
        .find_map(|m| match (&m.label, &m.canon) {
            (Label::Descent { stroke }, Canon::Line { to, .. }) if *stroke == s => Some(*to),
            _ => None,
        });
    let moves = outcome
        .moves
        .iter()
        .filter(|m| matches!(m.label, Label::Dispense { stroke, .. } if stroke == s))
        .map(|m| &m.canon)
        .filter(|c| matches!(c, Canon::Line { .. } | Canon::Arc { .. }))
        .collect();
    (start, moves)
}

/// The importer's canonical strokes are the intended dispensing moves.
fn same_canonical_strokes(outcome: &ExportOutcome, read: &Import) -> Result<(), String> {
    let strokes = &read.dispensing.strokes;
    let planned = outcome.run_path.strokes.len();
    if strokes.len() != planned {
        return Err(format!(
            "{} strokes read back, {planned} intended",
            strokes.len()
        ));
    }
    let feed = outcome.report.feed.feed_mm_per_min;
    for (s, got) in strokes.iter().enumerate() {
        let (start, want) = intended_stroke(outcome, s);
        let start = start.ok_or(format!("strokes[{s}]: no descent among the intended moves"))?;
        if !close(&got.start, &start) {
            return Err(format!(
                "strokes[{s}] starts at {:?}, intended {start:?}",
                got.start
            ));
        }
        if got.moves.len() != want.len() {
            return Err(format!(
                "strokes[{s}]: {} moves read back, {} intended",
                got.moves.len(),
                want.len()
            ));
        }
        for (k, (g, w)) in got.moves.iter().zip(&want).enumerate() {
            let same = match (&g.canon, *w) {
                (
                    Canon::Line {
                        to: t1,
                        feed_mm_per_min: f1,
                    },
                    Canon::Line {
                        to: t2,
                        feed_mm_per_min: f2,
                    },
                ) => close(t1, t2) && *f1 == *f2 && *f1 == feed,
                (
                    Canon::Arc {
                        to: t1,
                        center: c1,
                        clockwise: w1,
                        turns: n1,
                        feed_mm_per_min: f1,
                    },
                    Canon::Arc {
                        to: t2,
                        center: c2,
                        clockwise: w2,
                        turns: n2,
                        feed_mm_per_min: f2,
                    },
                ) => {
                    close(t1, t2)
                        && close(c1, c2)
                        && w1 == w2
                        && n1 == n2
                        && *f1 == *f2
                        && *f1 == feed
                }
                _ => false,
            };
            if !same {
                return Err(format!(
                    "strokes[{s}] move {k} (line {}): read {:?}, intended {w:?} (feed F{feed})",
                    g.pos.line, g.canon
                ));
            }
        }
    }
    Ok(())
}

/// The as-run path read back from the program is the export's `run_path`:
/// point for point, amount for amount, dot for dot (docs/programs.md,
/// "Reading a program back"); and it lays the amount asked for.
fn same_run_path(
    outcome: &ExportOutcome,
    program: &str,
    product: &Product,
    profile: &Profile,
    amount_mm3: f64,
) -> Result<(), String> {
    let (_, read) = read_program(program, profile, product.domain.cell / 4.0)
        .map_err(|e| format!("the program does not read back: {e}"))?;
    let got = &read.path.strokes;
    let want = &outcome.run_path.strokes;
    if (read.total_mm3() - amount_mm3).abs() > 1e-3 * amount_mm3 {
        return Err(format!(
            "the program lays {} mm³ read back, {amount_mm3} mm³ were asked for",
            read.total_mm3()
        ));
    }
    let (got_l, want_l) = (
        read.path.lambda_mm3_per_mm.clone().unwrap_or_default(),
        outcome
            .run_path
            .lambda_mm3_per_mm
            .clone()
            .unwrap_or_default(),
    );
    for (s, (g, w)) in got_l.iter().zip(&want_l).enumerate() {
        if g.len() != w.len() || g.iter().zip(w).any(|(a, b)| (a - b).abs() > 1e-9 * b.abs()) {
            return Err(format!(
                "strokes[{s}]: amounts {g:?} read back, {w:?} intended"
            ));
        }
    }
    if read.path.dots != outcome.run_path.dots {
        return Err(format!(
            "dots {:?} read back, {:?} intended",
            read.path.dots, outcome.run_path.dots
        ));
    }
    if got.len() != want.len() {
        return Err(format!(
            "{} strokes imported, run_path has {}",
            got.len(),
            want.len()
        ));
    }
    for (s, (g, w)) in got.iter().zip(want).enumerate() {
        if g.len() != w.len() {
            return Err(format!(
                "strokes[{s}]: {} points imported, run_path has {}",
                g.len(),
                w.len()
            ));
        }
        for (k, (a, b)) in g.iter().zip(w).enumerate() {
            if !close(a, b) {
                return Err(format!(
                    "strokes[{s}][{k}]: imported {a:?}, run_path {b:?} ({:.3e} mm apart)",
                    dist(*a, *b)
                ));
            }
        }
    }
    Ok(())
}

/// Against the user's path itself: sharp corners give back its points;
/// rounded ones keep its ends and use arcs of radius ≥ v²/a (spec step 3).
fn true_to_the_user(
    path: &Path,
    read: &Import,
    outcome: &ExportOutcome,
    profile: &Profile,
    round_corners: bool,
) -> Result<(), String> {
    for (s, (user, got)) in path
        .strokes
        .iter()
        .zip(&read.dispensing.strokes)
        .enumerate()
    {
        let mut points = vec![[got.start[0], got.start[1]]];
        let mut arcs = 0;
        let mut from = points[0];
        for m in &got.moves {
            match m.canon {
                Canon::Line { to, .. } => points.push([to[0], to[1]]),
                Canon::Arc { to, center, .. } => {
                    arcs += 1;
                    let v = outcome.report.feed.speed_mm_per_s;
                    let min_radius = v * v / profile.arc_accel_mm_per_s2();
                    let r = dist(from, center).min(dist([to[0], to[1]], center));
                    // The printed centre and ends may each be half a last digit off.
                    if r < min_radius - 2.0 * GRID_MM {
                        return Err(format!(
                            "strokes[{s}]: an arc of radius {r:.4} mm (line {}), below v²/a = {min_radius:.4} mm",
                            m.pos.line
                        ));
                    }
                    points.push([to[0], to[1]]);
                }
                _ => {}
            }
            from = *points.last().unwrap();
        }
        let points: Vec<Point> = points.iter().map(|p| profile.to_product(*p)).collect();
        let ends_kept =
            close(&points[0], &user[0]) && close(points.last().unwrap(), user.last().unwrap());
        if !round_corners || arcs == 0 {
            if points.len() != user.len() || !points.iter().zip(user).all(|(a, b)| close(a, b)) {
                return Err(format!(
                    "strokes[{s}]: read back as {points:?}, the user's points are {user:?}"
                ));
            }
        } else if !ends_kept {
            return Err(format!(
                "strokes[{s}]: read back from {:?} to {:?}, the user's stroke runs from {:?} to {:?}",
                points[0],
                points.last().unwrap(),
                user[0],
                user.last().unwrap()
            ));
        }
        let rounded = outcome
            .report
            .rounded
            .iter()
            .filter(|c| c.stroke == s)
            .count();
        if arcs != rounded {
            return Err(format!(
                "strokes[{s}]: {arcs} arcs read back, {rounded} corners rounded"
            ));
        }
    }
    Ok(())
}

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    programs: usize,
    /// Arcs (rounded corners) in the programs read back.
    arcs: usize,
    /// Failed check name → cases it refused.
    refused_by: BTreeMap<&'static str, usize>,
}

impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:>3}/{} programs, {:>3} arcs",
            self.programs, self.cases, self.arcs
        )?;
        if !self.refused_by.is_empty() {
            let why: Vec<String> = self
                .refused_by
                .iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect();
            write!(f, " (refused by {})", why.join(", "))?;
        }
        Ok(())
    }
}

/// One case under one profile and rounding mode: export, and when a program
/// comes out, import it and compare.
fn round_trip(
    profile: &Profile,
    case: &Case,
    round_corners: bool,
    tally: &RefCell<Tally>,
) -> Result<(), TestCaseError> {
    let product = product(&case.zones);
    let path = case.path();
    let min_segment_mm = profile.motion.min_segment_mm;
    if let Some(l) = path
        .segment_lengths()
        .iter()
        .flatten()
        .find(|l| **l <= min_segment_mm)
    {
        return Err(fail(format!(
            "generator: a {l} mm segment, min_segment is {min_segment_mm} mm"
        )));
    }
    let amount_mm3 = case.lambda_mm3_per_mm * path.length_mm();
    let opts = ExportOptions {
        round_corners,
        ..ExportOptions::default()
    };
    let outcome = export(&product, &path, amount_mm3, profile, &opts)
        .map_err(|e| fail(format!("export failed outright: {e}")))?;
    let mut t = tally.borrow_mut();
    t.cases += 1;
    let Some(program) = &outcome.program else {
        for check in outcome.report.failed() {
            *t.refused_by.entry(check.name).or_default() += 1;
        }
        return Ok(());
    };
    t.programs += 1;
    drop(t);
    let mut options = read_options(profile).map_err(fail)?;
    options.chord_tolerance_mm = CHORD_TOLERANCE_MM;
    let read = import_program(program.as_bytes(), &options)
        .map_err(|e| fail(format!("the program does not import: {e}\n{program}")))?;
    let context = |why: String| fail(format!("round_corners = {round_corners}: {why}\n{program}"));
    tally.borrow_mut().arcs += read
        .dispensing
        .strokes
        .iter()
        .flat_map(|s| &s.moves)
        .filter(|m| matches!(m.canon, Canon::Arc { .. }))
        .count();
    same_canonical_strokes(&outcome, &read).map_err(context)?;
    same_run_path(&outcome, program, &product, profile, amount_mm3).map_err(context)?;
    true_to_the_user(&path, &read, &outcome, profile, round_corners).map_err(context)?;
    Ok(())
}

/// The generator keeps its promise: the path box lies inside every
/// profile's envelope once the fixture has placed the product.
fn path_box_inside_envelope(name: &str, profile: &Profile) {
    let [x0, y0, x1, y1] = PATH_BOX;
    for corner in [[x0, y0], [x1, y0], [x1, y1], [x0, y1]] {
        let [x, y] = profile.to_machine(corner);
        let e = &profile.envelope;
        assert!(
            (e.x[0]..=e.x[1]).contains(&x) && (e.y[0]..=e.y[1]).contains(&y),
            "{name}: the path box corner {corner:?} lands at ({x}, {y}), outside x {:?}, y {:?}",
            e.x,
            e.y
        );
    }
}

#[test]
fn every_exported_program_imports_back_to_the_same_strokes() {
    let profiles = shipped_profiles();
    let names: Vec<&str> = profiles.iter().map(|(n, _)| n.as_str()).collect();
    for shipped in [
        "linuxcnc-gantry",
        "grbl-desktop",
        "marlin-dispenser",
        "fanuc-cell",
        "linuxcnc-spindle-valve",
    ] {
        assert!(
            names.contains(&shipped),
            "{shipped} is not in machines/: {names:?}"
        );
    }
    let started = std::time::Instant::now();
    let mut too_few = Vec::new();
    for (index, (name, profile)) in profiles.iter().enumerate() {
        path_box_inside_envelope(name, profile);
        let config = Config {
            cases: CASES,
            rng_seed: RngSeed::Fixed(0x5EED_0000 + index as u64),
            failure_persistence: None,
            ..Config::default()
        };
        let sharp = RefCell::new(Tally::default());
        let rounded = RefCell::new(Tally::default());
        let result = TestRunner::new(config).run(&case(), |case| {
            round_trip(profile, &case, false, &sharp)?;
            round_trip(profile, &case, true, &rounded)?;
            Ok(())
        });
        match result {
            Ok(()) => {}
            Err(TestError::Fail(why, case)) => {
                panic!(
                    "{name}: {why}\nminimal case: {case:#?}\npath: {:?}",
                    case.path()
                )
            }
            Err(e) => panic!("{name}: {e}"),
        }
        let (sharp, rounded) = (sharp.into_inner(), rounded.into_inner());
        eprintln!("{name:<24} sharp corners: {sharp}");
        eprintln!("{:<24} --round-corners: {rounded}", "");
        for (mode, t) in [("sharp", &sharp), ("--round-corners", &rounded)] {
            if (t.programs as f64) < MIN_PROGRAM_SHARE * t.cases as f64 {
                too_few.push(format!("{name} {mode}: {t}"));
            }
        }
    }
    eprintln!(
        "round trip over {} profiles in {:.1} s",
        profiles.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        too_few.is_empty(),
        "fewer than {:.0} % of the cases gave a program, so the round trip proves little:\n{}",
        100.0 * MIN_PROGRAM_SHARE,
        too_few.join("\n")
    );
}
