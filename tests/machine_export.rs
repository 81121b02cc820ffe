//! Export (`docs/programs.md`, Export): each check refuses what it must,
//! naming the place and the numbers, and then no file is written; programs
//! read back as exactly the moves intended.

mod machine_common;
use machine_common::*;
use timplan::gcode::canon::Canon;
use timplan::gcode::interp::interpret;
use timplan::machine::emit::Corruption;
use timplan::machine::selfcheck::read_options;
use timplan::machine::{ExportOptions, ExportOutcome, export, write_program};
use timplan::path::Path;
use timplan::product::Split;

fn run(name: &str, path: &Path, amount: f64, round_corners: bool) -> ExportOutcome {
    let opts = ExportOptions {
        round_corners,
        ..Default::default()
    };
    export(&product("sample pad"), path, amount, &profile(name), &opts).unwrap()
}

/// What the CLI does: write the program only if there is one.
fn deliver(outcome: &ExportOutcome, file: &std::path::Path, force: bool) -> Result<(), String> {
    match &outcome.program {
        Some(text) => write_program(file, text, force).map_err(|e| e.to_string()),
        None => Err(outcome.report.to_string()),
    }
}

fn check<'a>(outcome: &'a ExportOutcome, name: &str) -> &'a timplan::machine::report::Check {
    outcome
        .report
        .checks
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no check {name}"))
}

fn refused_without_a_file(outcome: &ExportOutcome, failing: &str) {
    assert!(
        outcome.program.is_none(),
        "a program was produced:\n{}",
        outcome.report
    );
    let failed: Vec<&str> = outcome.report.failed().map(|c| c.name).collect();
    assert_eq!(failed, [failing], "{}", outcome.report);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("program.ngc");
    assert!(deliver(outcome, &file, false).is_err());
    assert!(!file.exists());
}

#[test]
fn right_angles_below_the_ratio_are_refused_naming_vertex_angle_and_factor() {
    let out = run("linuxcnc-analog", &serpentine(), THICK_MM3, false);
    refused_without_a_file(&out, "corners");
    // The analog pump runs at rate_max = 200 mm³/s, the head at v = 200/λ;
    // at 90° the junction speed is sqrt(a·δ·s/(1 − s)), s = sin 45°.
    let s = std::f64::consts::FRAC_PI_4.sin();
    let vj = (1500.0 * 0.02 * s / (1.0 - s)).sqrt();
    let f = &out.report.feed;
    // Q rounded down to 4 decimals: just under 200.
    assert!((199.99..=200.0).contains(&f.pump_rate_mm3_per_s), "{f:?}");
    let v = f.speed_mm_per_s;
    let problems = &check(&out, "corners").problems;
    assert_eq!(problems.len(), 4, "{problems:?}");
    let first = &problems[0];
    assert!(
        first.contains("strokes[0][1] at (31.000, 9.000)"),
        "{first}"
    );
    assert!(first.contains("interior angle 90.0°"), "{first}");
    assert!(
        first.contains(&format!("junction speed {vj:.2} mm/s")),
        "{first}"
    );
    assert!(
        first.contains(&format!("lays about {:.1}×", v / vj)),
        "{first}"
    );
    assert!(problems[3].contains("strokes[0][4] at (9.000, 21.000)"));
}

/// The rounded serpentine's run length for arcs of radius `r` at its four
/// right angles: each corner saves 2r of straight and runs πr/2 of arc.
fn rounded_serpentine_mm(r: f64) -> f64 {
    SERPENTINE_MM - 4.0 * (2.0 * r - std::f64::consts::FRAC_PI_2 * r)
}

#[test]
fn round_corners_makes_the_serpentine_pass_with_arcs_of_v2_over_a() {
    let out = run("linuxcnc-analog", &serpentine(), THICK_MM3, true);
    assert!(out.report.passed(), "{}", out.report);
    let text = out.program.as_deref().unwrap();
    let arcs: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("G2 ") || l.starts_with("G3 "))
        .collect();
    assert_eq!(arcs.len(), 4, "{text}");
    // Left, left, right, right: the serpentine turns up at x = 31, then at x = 9.
    assert!(arcs[0].starts_with("G3") && arcs[2].starts_with("G2"));
    // LinuxCNC's arc-speed law: r ≥ v²/(0.866·a), so the head keeps v. The
    // first arc leaves the bottom row r before x = 31 and turns about
    // (31 − r, 9 + r) in product coordinates, (100, 100) on the machine.
    let v = out.report.feed.speed_mm_per_s;
    let centre = out
        .moves
        .iter()
        .find_map(|m| match m.canon {
            Canon::Arc { center, .. } => Some(center),
            _ => None,
        })
        .unwrap();
    let r = 131.0 - centre[0];
    assert!(r >= v * v / (0.866 * 1500.0) - 1e-4, "r = {r}, v = {v}");
    assert!((centre[1] - (109.0 + r)).abs() < 1e-4);
    let a = &out.report.amounts;
    let run_mm = rounded_serpentine_mm(r);
    // r as printed (4 decimals): the run length to a few 1e-4 mm.
    assert!(
        (a.run_length_mm - run_mm).abs() < 1e-3,
        "{} vs {run_mm}, r = {r}",
        a.run_length_mm
    );
    assert_eq!(out.report.rounded.len(), 4);
    // One trapezoid over the whole stroke: L/v plus v/a for speeding up and
    // slowing down; the pump at 200 mm³/s lays 200·t of bead.
    // The approach down (9.2 mm) and the snap-off (0.5 mm) run at 10 mm/s,
    // each from rest to rest.
    let c = &out.report.cycle;
    let t = run_mm / v + v / 1500.0;
    let z_moves = 9.2 / 10.0 + 0.5 / 10.0 + 2.0 * 10.0 / 1500.0;
    assert!((c.feed_s - t - z_moves).abs() < 1e-4, "{c:?}");
    assert!((c.dwell_s - 0.25).abs() < 1e-12);
    let rate = out.report.feed.pump_rate_mm3_per_s;
    assert!((a.run_beads_mm3 - rate * t).abs() < 1e-3 * a.run_beads_mm3);
    // Pre-flow 0.15 s and post-flow 0.1 s lay 0.25 s of the pump's rate, and
    // they come out of the bead: bead + dots is the amount asked for.
    assert!((a.dots_mm3 - rate * 0.25).abs() < 1e-9);
    assert!((a.run_total_mm3 - THICK_MM3).abs() < 1e-3 * THICK_MM3);
    assert!((a.run_beads_mm3 + a.dots_mm3 - a.run_total_mm3).abs() < 1e-9);
}

#[test]
fn corners_that_cannot_be_rounded_are_named_with_the_reason() {
    // 2 mm legs: an arc of r = 1.80 mm needs 1.80 mm of each, half is 1 mm.
    let tight = Path::from_strokes(vec![vec![
        [9.0, 9.0],
        [31.0, 9.0],
        [31.0, 11.0],
        [9.0, 11.0],
    ]]);
    let length = 22.0 + 2.0 + 22.0;
    let out = run("linuxcnc-analog", &tight, 300.0 / 78.0 * length, true);
    refused_without_a_file(&out, "corners");
    assert_eq!(out.report.unrounded.len(), 2);
    let p = &check(&out, "corners").problems[0];
    assert!(
        p.contains("strokes[0][1]") && p.contains("not rounded"),
        "{p}"
    );
    assert!(
        p.contains("half of the shorter neighbour is 1.000 mm"),
        "{p}"
    );
}

#[test]
fn a_bead_too_close_to_a_taboo_zone_is_refused_naming_segment_zone_and_distance() {
    // taboo[0] is [1, 4]²; the line at y = 2 starts 1.3 mm right of it. The
    // bead (half-width 1 mm) keeps 0.3 mm, the gantry wants 0.5 mm.
    let out = run(
        "linuxcnc-gantry",
        &line([5.3, 2.0], [20.0, 2.0]),
        30.0,
        false,
    );
    refused_without_a_file(&out, "keep-out");
    let problems = &check(&out, "keep-out").problems;
    assert_eq!(problems.len(), 1, "{problems:?}");
    let p = &problems[0];
    assert!(p.contains("strokes[0] segment [0]→[1]"), "{p}");
    assert!(p.contains("taboo[0]"), "{p}");
    assert!(p.contains("edge is 0.300 mm"), "{p}");
    assert!(p.contains("clearance 0.500 mm"), "{p}");
}

#[test]
fn a_move_entirely_inside_a_taboo_zone_is_caught() {
    // Zones are solid: a bead wholly inside [36, 39] × [26, 29] touches it.
    let out = run(
        "linuxcnc-gantry",
        &line([36.5, 27.5], [38.5, 27.5]),
        5.0,
        false,
    );
    assert!(out.program.is_none());
    let problems = &check(&out, "keep-out").problems;
    assert!(
        problems
            .iter()
            .any(|p| p.contains("strokes[0] segment [0]→[1]: the path enters taboo[1]")),
        "{problems:?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| p.contains("the descent to strokes[0]"))
    );
    // One line per move and zone (the bead and the nozzle both enter it),
    // saying how far the bead must stay from the zone.
    let lines: Vec<&String> = problems
        .iter()
        .filter(|p| p.starts_with("strokes[0] segment [0]→[1]:"))
        .collect();
    assert_eq!(lines.len(), 1, "{problems:?}");
    assert!(
        lines[0].contains("must stay") && lines[0].contains("clearance"),
        "{}",
        lines[0]
    );
    // Its middle, (37.5, 27.5), is 1.5 mm from every side of the zone.
    assert!(
        lines[0].contains("enters taboo[1] 1.500 mm deep"),
        "{}",
        lines[0]
    );
}

#[test]
fn a_bead_too_thin_for_the_pump_is_refused_with_the_rates() {
    // 1 mm³ over 20 mm: even at max_feed 250 mm/s the analog pump would run
    // near 2 mm³/s (over 0.08 s of bead, 0.17 s of ramps and 0.25 s of
    // dwells), below rate_min = 5.
    let out = run(
        "linuxcnc-analog",
        &line([10.0, 15.0], [30.0, 15.0]),
        1.0,
        false,
    );
    refused_without_a_file(&out, "rate window");
    let c = check(&out, "rate window");
    assert!(
        c.summary.contains("does not fit the dispenser"),
        "{}",
        c.summary
    );
    assert!(
        c.problems[0].contains("outside rate_min..rate_max = 5..200 mm³/s"),
        "{}",
        c.problems[0]
    );
    assert_eq!(out.report.feed.feed_mm_per_min, 15000.0);
    // A valve runs at its calibrated 60 mm³/s: the bead sets the feed, and a
    // thin one would need more than max_feed; the message says what fits
    // (60·60/15000 = 0.24 mm³/mm). Here the ramps alone (2·sqrt(L/a) = 0.23 s
    // at least) lay more than the 5 mm³ left after the dwells, so the amount
    // fails too.
    let out = run(
        "linuxcnc-gantry",
        &line([10.0, 15.0], [30.0, 15.0]),
        20.0,
        false,
    );
    assert!(out.program.is_none());
    let failed: Vec<&str> = out.report.failed().map(|c| c.name).collect();
    assert_eq!(failed, ["rate window", "amount"], "{}", out.report);
    let p = &check(&out, "rate window").problems[0];
    assert!(
        p.contains("outside min_feed..max_feed = 0..15000 mm/min"),
        "{p}"
    );
    assert!(p.contains("a bead of at least 0.2400 mm³/mm"), "{p}");
}

#[test]
fn a_program_leaving_the_envelope_is_refused_naming_axis_and_value() {
    // The fixture at x = 580: the line's end at product x = 31 is machine x = 611.
    let p = profile_with(
        "linuxcnc-gantry",
        "origin = [100.0, 100.0, 40.0]",
        "origin = [580.0, 100.0, 40.0]",
    );
    let out = export(
        &product("pad"),
        &line([9.0, 9.0], [31.0, 9.0]),
        60.0,
        &p,
        &ExportOptions::default(),
    )
    .unwrap();
    refused_without_a_file(&out, "envelope");
    let problems = &check(&out, "envelope").problems;
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(
        problems[0].contains(
            "strokes[0] segment [0]→[1]: reaches X = 611.000 mm, outside the envelope X = [0, 600]"
        ),
        "{}",
        problems[0]
    );
    assert!(problems[1].contains("the lift after strokes[0]"));
}

#[test]
fn a_segment_shorter_than_min_segment_is_refused_naming_it() {
    let path = Path::from_strokes(vec![vec![
        [10.0, 10.0],
        [20.0, 10.0],
        [20.1, 10.0],
        [30.0, 10.0],
    ]]);
    let out = run("linuxcnc-gantry", &path, 40.0, false);
    refused_without_a_file(&out, "segments");
    let p = &check(&out, "segments").problems;
    assert_eq!(
        p,
        &[
            "strokes[0] segment [1]→[2] is 0.1000 mm long, shorter than min_segment = 0.2 mm"
                .to_string()
        ]
    );
}

#[test]
fn an_existing_file_survives_a_refused_export_and_is_replaced_only_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("pad.ngc");
    std::fs::write(&file, "(the program that runs today)\n").unwrap();
    let refused = run("linuxcnc-analog", &serpentine(), THICK_MM3, false);
    assert!(deliver(&refused, &file, true).is_err());
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "(the program that runs today)\n"
    );
    let good = run("linuxcnc-analog", &serpentine(), THICK_MM3, true);
    let err = deliver(&good, &file, false).unwrap_err();
    assert!(err.contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "(the program that runs today)\n"
    );
    deliver(&good, &file, true).unwrap();
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        good.program.unwrap()
    );
}

#[test]
fn hostile_product_names_stay_inside_comments() {
    for name in [
        "pad ) ; G0 Z-50 (",
        "pad\nG0 Z-50",
        "pad\r\nM64 P0 (MSG,x) %",
    ] {
        for machine in ["linuxcnc-gantry", "marlin-dispenser"] {
            let p = profile(machine);
            let out = export(
                &product(name),
                &line([10.0, 15.0], [30.0, 15.0]),
                40.0,
                &p,
                &ExportOptions {
                    notes: vec![name.to_string()],
                    ..Default::default()
                },
            )
            .unwrap();
            let text = out
                .program
                .as_deref()
                .unwrap_or_else(|| panic!("{}", out.report));
            // Read independently of the self-check: the moves are the intended ones.
            let read = interpret(text.as_bytes(), &read_options(&p).unwrap()).unwrap();
            let read: Vec<&Canon> = read
                .moves
                .iter()
                .map(|m| &m.canon)
                .filter(|c| **c != Canon::Stop)
                .collect();
            let intended: Vec<&Canon> = out.moves.iter().map(|m| &m.canon).collect();
            assert_eq!(read, intended, "{text}");
            // Nothing goes below the dispensing height, and one on, one off.
            let lowest = p.dispense_z_machine_mm();
            for c in &read {
                if let Canon::Rapid { to } | Canon::Line { to, .. } = c {
                    assert!(to[2] >= lowest - 1e-9, "{c:?} in\n{text}");
                }
            }
            assert_eq!(
                read.iter()
                    .filter(|c| matches!(c, Canon::Dispenser { .. }))
                    .count(),
                2
            );
            assert!(
                text.lines().any(|l| l.contains("program for pad G0 Z-50")
                    || l.contains("program for pad M64 P0 MSG x")),
                "{text}"
            );
        }
    }
}

#[test]
fn a_corrupted_emitter_is_caught_by_the_self_check() {
    let opts = ExportOptions {
        round_corners: true,
        corruption: Some(Corruption {
            stroke: 0,
            element: 2,
            dx_mm: 0.001,
        }),
        ..Default::default()
    };
    let out = export(
        &product("pad"),
        &serpentine(),
        THICK_MM3,
        &profile("linuxcnc-analog"),
        &opts,
    )
    .unwrap();
    refused_without_a_file(&out, "self-check");
    let p = &check(&out, "self-check").problems[0];
    // Element 2 is the line up the right side at machine x = 131 after the first arc.
    assert!(p.contains("strokes[0] segment [1]→[2]"), "{p}");
    assert!(p.contains("intended a line to (131.000000,"), "{p}");
    assert!(p.contains("the program says a line to (131.001000,"), "{p}");
}

#[test]
fn stitch_points_stay_sharp_and_on_the_one_stroke() {
    let mut split = product("split pad");
    split.splits = vec![
        Split {
            window: [0.0, 0.0, 20.0, 30.0],
            start: None,
            end: Some([20.0, 20.0]),
        },
        Split {
            window: [20.0, 0.0, 40.0, 30.0],
            start: Some([20.0, 20.0]),
            end: None,
        },
    ];
    let p = profile("linuxcnc-gantry");
    let opts = ExportOptions {
        round_corners: true,
        ..Default::default()
    };
    // A right angle at the stitch point: it may not be rounded away.
    let through = Path::from_strokes(vec![vec![[9.0, 9.0], [20.0, 20.0], [31.0, 9.0]]]);
    let out = export(&split, &through, 60.0, &p, &opts).unwrap();
    assert!(check(&out, "stitch points").passed, "{}", out.report);
    let u = &out.report.unrounded;
    assert_eq!(u.len(), 1);
    assert!(u[0].reason.contains("stitch point"));
    // Two strokes, or a path that misses the point, are refused.
    let two = Path::from_strokes(vec![
        vec![[9.0, 9.0], [20.0, 20.0]],
        vec![[20.0, 20.0], [31.0, 9.0]],
    ]);
    assert!(
        !check(
            &export(&split, &two, 60.0, &p, &opts).unwrap(),
            "stitch points"
        )
        .passed
    );
    let off = Path::from_strokes(vec![vec![[9.0, 9.0], [20.0, 19.0], [31.0, 9.0]]]);
    let c = export(&split, &off, 60.0, &p, &ExportOptions::default()).unwrap();
    let problem = &check(&c, "stitch points").problems[0];
    assert!(
        problem.contains("(20.0000, 20.0000) is not on the path"),
        "{problem}"
    );
    assert!(
        problem.contains("the nearest vertex is 1.000000 mm away"),
        "{problem}"
    );
}

#[test]
fn the_run_path_is_what_the_machine_lays() {
    let out = run("linuxcnc-analog", &serpentine(), THICK_MM3, true);
    let path = &out.run_path;
    assert_eq!(path.strokes.len(), 1);
    assert_eq!(path.strokes[0][0], [9.0, 9.0]);
    assert_eq!(*path.strokes[0].last().unwrap(), [31.0, 21.0]);
    // Pieces of at most cell/4 = 0.2 mm; at cruise the pump's rate over the
    // head's speed, more where the head speeds up from the stroke's start.
    let lengths = &path.segment_lengths()[0];
    assert!(lengths.iter().all(|l| *l <= 0.2 + 1e-9), "{lengths:?}");
    let lambda = &path.lambda_mm3_per_mm.as_ref().unwrap()[0];
    let f = &out.report.feed;
    let cruise = f.pump_rate_mm3_per_s / f.speed_mm_per_s;
    let middle = lambda[lambda.len() / 2];
    assert!(
        (middle - cruise).abs() < 1e-9 * cruise,
        "{middle} vs {cruise}"
    );
    assert!(lambda[0] > 2.0 * cruise, "{} vs {cruise}", lambda[0]);
    let bead: f64 = lengths.iter().zip(lambda).map(|(l, k)| l * k).sum();
    assert!((bead - out.report.amounts.run_beads_mm3).abs() < 1e-9);
    // The pre-flow dot at the start, the post-flow dot at the end.
    let dots: Vec<([f64; 2], f64)> = path.dots.iter().map(|d| (d.at, d.volume_mm3)).collect();
    assert_eq!(dots.len(), 2);
    let rate = f.pump_rate_mm3_per_s;
    assert!((dots[0].0[0] - 9.0).abs() < 1e-9 && (dots[0].1 - rate * 0.15).abs() < 1e-9);
    assert!((dots[1].0[0] - 31.0).abs() < 1e-9 && (dots[1].1 - rate * 0.1).abs() < 1e-9);
}

#[test]
fn the_report_reads_as_text_and_as_json() {
    let out = run("linuxcnc-analog", &serpentine(), THICK_MM3, false);
    let text = out.report.to_string();
    let f = &out.report.feed;
    assert!(
        text.contains(&format!(
            "feed: F{} mm/min (v = {:.3} mm/s, limited by the dispenser's rate_max)",
            f.feed_mm_per_min, f.speed_mm_per_s
        )),
        "{text}"
    );
    let a = &out.report.amounts;
    assert!(
        text.contains(&format!(
            "amount: bead {:.3} mm³ over 78.000 mm + dwells {:.3} mm³ = 400.000 mm³",
            a.run_beads_mm3, a.dots_mm3
        )),
        "{text}"
    );
    assert!(text.contains("[FAIL] corners"), "{text}");
    assert!(text.ends_with("no program: corners failed"), "{text}");
    let json = out.report.to_json();
    assert_eq!(json["passed"], false);
    assert_eq!(json["feed"]["feed_mm_per_min"], f.feed_mm_per_min);
    assert_eq!(json["feed"]["limited_by"], "dispenser");
    assert_eq!(json["kind"], "analog");
    let corners = json["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "corners")
        .unwrap();
    assert_eq!(corners["details"][0]["vertex"], 1);
    assert_eq!(corners["details"][0]["at"], serde_json::json!([31.0, 9.0]));
    assert!(json["cycle"]["total_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn an_exported_program_checks_back_clean_with_the_same_cycle_time() {
    use timplan::machine::program_check::check_program;
    let out = run("linuxcnc-analog", &serpentine(), THICK_MM3, true);
    let text = out.program.as_deref().unwrap();
    let (report, path) = check_program(&product("pad"), text, &profile("linuxcnc-analog")).unwrap();
    assert!(report.passed(), "{report}");
    assert_eq!(
        (report.strokes, report.feeds_mm_per_min.clone()),
        (1, vec![out.report.feed.feed_mm_per_min])
    );
    // The setpoint read back is the one commanded, and then 0 at the end.
    assert_eq!(
        report.setpoints,
        vec![out.report.feed.setpoint.unwrap(), 0.0]
    );
    assert!((report.cycle.total_s - out.report.cycle.total_s).abs() < 1e-12);
    // The amount read back is the one asked for, and the path the export's.
    let read = report.bead_mm3 + report.dots_mm3;
    assert!((read - THICK_MM3).abs() < 1e-3 * THICK_MM3, "{read}");
    assert_eq!(path.strokes.len(), out.run_path.strokes.len());
    let (got, want) = (
        path.lambda_mm3_per_mm.as_ref().unwrap(),
        out.run_path.lambda_mm3_per_mm.as_ref().unwrap(),
    );
    for (g, w) in got[0].iter().zip(&want[0]) {
        assert!((g - w).abs() < 1e-9 * w, "{g} vs {w}");
    }
    // Back in product coordinates, from (9, 9) to (31, 21).
    let s = &path.strokes[0];
    assert!((s[0][0] - 9.0).abs() < 1e-9 && (s[0][1] - 9.0).abs() < 1e-9);
    let end = s.last().unwrap();
    assert!((end[0] - 31.0).abs() < 1e-9 && (end[1] - 21.0).abs() < 1e-9);
}

#[test]
fn a_hand_written_program_is_checked_on_its_own_moves_naming_lines() {
    use timplan::machine::program_check::check_program;
    // Product (5, 2) → (20, 2) → (20, 20) with the fixture at (100, 100):
    // the bead passes 1 mm from taboo[0] and turns a right angle at F3000.
    let text = "G21 G90\nG0 Z50\nG0 X105 Y102\nG0 Z40.8\nM64 P0\nG1 X120 Y102 F3000\nG1 X120 Y120\nM65 P0\nG0 Z50\nM2\n";
    let (report, _) = check_program(&product("pad"), text, &profile("linuxcnc-gantry")).unwrap();
    assert!(!report.passed());
    let failed: Vec<&str> = report
        .checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name)
        .collect();
    assert_eq!(failed, ["corners", "keep-out"], "{report}");
    let corner = &report.checks[0].problems[0];
    let s = std::f64::consts::FRAC_PI_4.sin();
    let vj = (1500.0 * 0.02 * s / (1.0 - s)).sqrt();
    assert!(
        corner.starts_with("line 7 (stroke 0) at (120.000, 102.000): interior angle 90.0°"),
        "{corner}"
    );
    assert!(
        corner.contains(&format!("lays about {:.1}×", 50.0 / vj)),
        "{corner}"
    );
    // The nozzle (0.65 + 0.5 mm) on the way down already comes too close.
    let keepout = &report.checks[2].problems;
    assert!(
        keepout[0].starts_with("line 4: the nozzle's edge is 0.350 mm from taboo[0]"),
        "{keepout:?}"
    );
    assert!(
        keepout
            .iter()
            .any(|p| p.starts_with("line 6: the bead's edge is 0.000 mm from taboo[0]")),
        "{keepout:?}"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Whatever a product is called, the program makes exactly its moves.
    #[test]
    fn any_product_name_leaves_the_moves_alone(name in "\\PC{0,60}|[()%;,*\\n\\r#\\[\\]GXYZMP0-9 .-]{0,60}") {
        for machine in ["linuxcnc-gantry", "marlin-dispenser", "grbl-desktop"] {
            let p = profile(machine);
            let opts = ExportOptions { notes: vec![name.clone()], ..Default::default() };
            let out = export(&product(&name), &line([10.0, 15.0], [30.0, 15.0]), 40.0, &p, &opts).unwrap();
            let text = out.program.as_deref().unwrap();
            let read = interpret(text.as_bytes(), &read_options(&p).unwrap()).unwrap();
            let read: Vec<&Canon> = read.moves.iter().map(|m| &m.canon).filter(|c| **c != Canon::Stop).collect();
            let intended: Vec<&Canon> = out.moves.iter().map(|m| &m.canon).collect();
            proptest::prop_assert_eq!(read, intended);
        }
    }
}

#[test]
fn a_bead_that_leaves_the_product_is_refused() {
    // The centre line at y = 0.5 mm, the bead 2 mm wide: it reaches 0.5 mm
    // below the domain's edge, onto the fixture.
    let out = run(
        "linuxcnc-gantry",
        &line([10.0, 0.5], [30.0, 0.5]),
        60.0,
        false,
    );
    refused_without_a_file(&out, "domain");
    let p = &check(&out, "domain").problems[0];
    assert!(p.contains("0.500 mm past the domain's edge"), "{p}");
}

#[test]
fn sequence_numbers_past_the_profiles_digits_are_refused() {
    // Fanuc reads five digits: with a step of 10 000 the second block would
    // be N20000, the tenth N100000.
    let p = profile_with(
        "fanuc-cell",
        "line_number_step = 10",
        "line_number_step = 9999",
    );
    let err = export(
        &product("pad"),
        &line([10.0, 15.0], [30.0, 15.0]),
        60.0,
        &p,
        &ExportOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("program.sequence_digits = 5"), "{err}");
}
