//! The program lays what the model predicts (`docs/programs.md`, "Dispenser
//! kinds and the as-run path"): for every shipped profile and three paths,
//! `check` on the program `export` wrote reports the same model metrics, the
//! amount read back from the program is the amount asked for, and LinuxCNC's
//! own interpreter sees the setpoints and pump-axis words we mean.

mod machine_common;
use machine_common::*;
use timplan::gcode::canon::{Canon, Move};
use timplan::gcode::rs274::{self, Rs274Dispenser};
use timplan::machine::as_run::{as_run_by_move, laid_mm3, speed_profile};
use timplan::machine::profile::Kind;
use timplan::machine::{ExportOptions, ExportOutcome, Profile, check_program, export};
use timplan::model::{Evaluation, Model, ModelOptions};
use timplan::path::Path;

/// A gentle path (bends of at most 20°), a serpentine with 90° corners
/// (rounded), and three parallel strokes; with amounts that every shipped
/// dispenser can lay on them.
fn cases() -> Vec<(&'static str, Path, f64, bool)> {
    vec![
        (
            "gentle",
            Path::from_strokes(vec![vec![[8.0, 8.0], [20.0, 10.0], [32.0, 8.0]]]),
            150.0,
            false,
        ),
        ("serpentine", serpentine(), THICK_MM3, true),
        (
            "three strokes",
            Path::from_strokes(vec![
                vec![[8.0, 10.0], [32.0, 10.0]],
                vec![[8.0, 15.0], [32.0, 15.0]],
                vec![[8.0, 20.0], [32.0, 20.0]],
            ]),
            240.0,
            false,
        ),
    ]
}

fn export_ok(p: &Profile, path: &Path, amount: f64, round: bool, what: &str) -> ExportOutcome {
    let opts = ExportOptions {
        round_corners: round,
        ..Default::default()
    };
    let out = export(&product("sample pad"), path, amount, p, &opts).unwrap();
    assert!(out.program.is_some(), "{}, {what}:\n{}", p.name, out.report);
    out
}

fn evaluate(path: &Path) -> Evaluation {
    let model = Model::new(&product("sample pad"), ModelOptions::default());
    let mut ws = model.workspace();
    model.evaluate(path, &mut ws).unwrap()
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn check_of_an_exported_program_reports_the_exports_metrics_for_every_profile() {
    for name in SHIPPED {
        let p = profile(name);
        for (what, path, amount, round) in cases() {
            let out = export_ok(&p, &path, amount, round, what);
            let text = out.program.as_deref().unwrap();
            let (report, read) = check_program(&product("sample pad"), text, &p).unwrap();
            assert!(report.passed(), "{name}, {what}: {report}");
            // The amount is what was asked: bead + dwells, read from the
            // program's own setpoint, axis words, or rate and feed.
            let laid = report.bead_mm3 + report.dots_mm3;
            assert!(
                (laid - amount).abs() <= 1e-3 * amount,
                "{name}, {what}: {laid} mm³ read back, {amount} asked"
            );
            let (e, c) = (evaluate(&out.run_path), evaluate(&read));
            let pairs = [
                ("objective", e.objective, c.objective),
                ("coverage", e.metrics.coverage, c.metrics.coverage),
                ("taboo", e.metrics.taboo, c.metrics.taboo),
                ("void", e.metrics.void, c.metrics.void),
                ("amount", e.metrics.amount_mm3, c.metrics.amount_mm3),
                ("lost", e.metrics.lost_mm3, c.metrics.lost_mm3),
            ];
            for (metric, x, y) in pairs {
                assert!(
                    same(x, y),
                    "{name}, {what}: {metric} {x} at export, {y} at check"
                );
            }
            assert_eq!(e.metrics.converged, c.metrics.converged);
        }
    }
}

/// The export's amount search takes each move's volume whole
/// (`laid_mm3`); the path it keeps lays them piece by piece (`as_run`).
/// They must agree, in total and move by move, or the search would aim
/// at an amount the program does not lay.
#[test]
fn the_volumes_taken_whole_are_the_as_run_paths_volumes() {
    each_export(|name, what, p, amount, _, canon, piece_mm| {
        let (run, by_move) = as_run_by_move(canon, p, piece_mm).unwrap();
        let (total, whole) = laid_mm3(canon, p, true).unwrap();
        assert!(
            (total - run.total_mm3()).abs() <= 1e-12 * total,
            "{name}, {what}: {total} against {} mm³",
            run.total_mm3()
        );
        assert_eq!(whole.len(), by_move.len(), "{name}, {what}");
        for (i, (a, b)) in whole.iter().zip(&by_move).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * total,
                "{name}, {what}, move {i}: {a} against {b} mm³"
            );
        }
        // The export aims within its amount check.
        assert!(
            (total - amount).abs() <= 1e-3 * amount,
            "{name}, {what}: {total} mm³ for {amount}"
        );
        assert!(laid_mm3(canon, p, false).unwrap().1.is_empty());
    });
}

/// Every shipped profile's export of every case: `f(profile name, case,
/// profile, amount, export, its canonical moves, piece length)`.
fn each_export(mut f: impl FnMut(&str, &str, &Profile, f64, &ExportOutcome, &[Canon], f64)) {
    let piece_mm = product("sample pad").domain.cell / 4.0;
    for name in SHIPPED {
        let p = profile(name);
        for (what, path, amount, round) in cases() {
            let out = export_ok(&p, &path, amount, round, what);
            let canon: Vec<Canon> = out.moves.iter().map(|m| m.canon.clone()).collect();
            f(name, what, &p, amount, &out, &canon, piece_mm);
        }
    }
}

/// The report's speed profile is the as-run path's own pieces: the same
/// `λ` bit for bit, one after another along the strokes; no piece is
/// faster than the feed, and a valve's pump runs at its rate, `λ·v`, on
/// every piece.
#[test]
fn the_speed_profile_is_the_as_run_paths_pieces_with_their_planned_speeds() {
    each_export(|name, what, p, _, out, canon, piece_mm| {
        let samples = speed_profile(canon, p, piece_mm).unwrap();
        let lambdas = out.run_path.lambda_mm3_per_mm.clone().unwrap();
        let sampled: Vec<f64> = samples.iter().map(|s| s.lambda_mm3_per_mm).collect();
        assert_eq!(sampled, lambdas.concat(), "{name}, {what}");
        let strokes = samples.last().map_or(0, |s| s.stroke + 1);
        assert_eq!(strokes, out.run_path.strokes.len(), "{name}, {what}");
        let mut along = 0.0;
        for s in &samples {
            assert_eq!(s.start_mm, along, "{name}, {what}");
            along += s.length_mm;
        }
        let length = out.run_path.length_mm();
        assert!((along - length).abs() <= 1e-9 * length, "{name}, {what}");
        let feed = out.report.feed;
        for s in &samples {
            let v = s.speed_mm_per_s;
            assert!(
                v > 0.0 && v <= feed.speed_mm_per_s * (1.0 + 1e-9),
                "{name}, {what}: {v} mm/s at a feed of {} mm/s",
                feed.speed_mm_per_s
            );
            if p.dispenser.kind == Kind::Valve {
                let rate = s.lambda_mm3_per_mm * v;
                assert!(
                    (rate - feed.pump_rate_mm3_per_s).abs() <= 1e-9 * rate,
                    "{name}, {what}: λ·v = {rate} mm³/s"
                );
            }
        }
    });
}

fn rs274_or_skip() -> bool {
    if rs274::available() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "rs274 (Debian package linuxcnc-uspace) is required when CI is set"
    );
    eprintln!("rs274 not installed: LinuxCNC reference test skipped");
    false
}

fn run_rs274(out: &ExportOutcome, dispenser: Rs274Dispenser, what: &str) -> Vec<Move> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("program.ngc");
    std::fs::write(&file, out.program.as_deref().unwrap()).unwrap();
    let read = rs274::run(&file, dispenser).expect("rs274").unwrap();
    assert!(
        read.error.is_none(),
        "{what}: rs274 refused the program: {:?}\n{}",
        read.error,
        out.program.as_deref().unwrap()
    );
    read.moves
}

#[test]
fn rs274_runs_every_linuxcnc_export_and_commands_the_intended_rate() {
    if !rs274_or_skip() {
        return;
    }
    for name in SHIPPED.iter().filter(|n| n.starts_with("linuxcnc")) {
        let p = profile(name);
        let dispenser = if p.dispenser.on.as_deref() == Some("M3 S1") {
            Rs274Dispenser::Spindle
        } else {
            Rs274Dispenser::Output(0)
        };
        for (what, path, amount, round) in cases() {
            let what = format!("{name}, {what}");
            let out = export_ok(&p, &path, amount, round, &what);
            let moves = run_rs274(&out, dispenser, &what);
            let strokes = out.run_path.strokes.len();
            let feed = &out.report.feed;
            match p.dispenser.kind {
                Kind::Analog => {
                    // SET_AUX_OUTPUT_VALUE before each stroke: the calibration
                    // of what rs274 printed is the rate we mean, then 0 V.
                    let analog = p.dispenser.analog.as_ref().unwrap();
                    let set: Vec<f64> = moves
                        .iter()
                        .filter_map(|m| match m.canon {
                            Canon::Setpoint { value } => Some(value),
                            _ => None,
                        })
                        .collect();
                    assert_eq!(set.len(), strokes + 1, "{what}: {set:?}");
                    for q in &set[..strokes] {
                        let rate = analog.rate(*q);
                        assert!(
                            (rate - feed.pump_rate_mm3_per_s).abs() < 1e-4,
                            "{what}: rs274 sets {q} = {rate} mm³/s, intended {} mm³/s",
                            feed.pump_rate_mm3_per_s
                        );
                    }
                    assert_eq!(set[strokes], 0.0, "{what}");
                }
                Kind::Axis => {
                    // The A axis positions: their travel is the volume laid,
                    // bead and pre-/post-flow, to rs274's four decimals.
                    let k = p.dispenser.axis.as_ref().unwrap().mm3_per_unit;
                    let travel: f64 = moves
                        .iter()
                        .filter_map(|m| match m.canon {
                            Canon::Pump { travel, .. } => Some(travel),
                            _ => None,
                        })
                        .sum();
                    let laid = out.report.amounts.run_total_mm3;
                    assert!(
                        (travel * k - laid).abs() < 1e-3,
                        "{what}: A travels {travel}° = {} mm³, the export lays {laid} mm³",
                        travel * k
                    );
                    assert!((laid - amount).abs() <= 1e-3 * amount, "{what}");
                }
                Kind::Valve => {
                    // The valve's rate at the program's feed lays the bead.
                    let f = moves.iter().find_map(|m| match m.canon {
                        Canon::Line {
                            to,
                            feed_mm_per_min,
                        } if to[2] < p.safe_z_machine_mm() - 1e-6
                            && feed_mm_per_min != p.approach_feed_mm_per_min() =>
                        {
                            Some(feed_mm_per_min)
                        }
                        _ => None,
                    });
                    assert_eq!(f, Some(feed.feed_mm_per_min), "{what}");
                    let lambda = p.dispenser.rate_mm3_per_s / (feed.feed_mm_per_min / 60.0);
                    assert!((lambda - feed.lambda_mm3_per_mm).abs() < 1e-9, "{what}");
                }
            }
        }
    }
}

#[test]
fn every_program_is_safe_to_start() {
    for name in SHIPPED {
        let p = profile(name);
        let out = export_ok(&p, &serpentine(), THICK_MM3, true, "serpentine");
        let text = out.program.as_deref().unwrap();
        // The work offset is selected before the first motion.
        let blocks: Vec<&str> = text
            .lines()
            .map(|l| {
                l.trim_start_matches(|c: char| c == 'N' || c.is_ascii_digit())
                    .trim()
            })
            .collect();
        let offset = blocks.iter().position(|l| l.split(' ').any(|w| w == "G54"));
        let motion = blocks
            .iter()
            .position(|l| matches!(l.split(' ').next(), Some("G0" | "G00" | "G1" | "G01")));
        assert!(offset.is_some() && offset < motion, "{name}:\n{text}");
        // G21 stands in a block of its own, and no rapid goes below safe Z:
        // the head comes down at the approach feed.
        assert!(blocks.contains(&"G21"), "{name}:\n{text}");
        let safe = p.safe_z_machine_mm();
        for m in &out.moves {
            if let Canon::Rapid { to } = m.canon {
                assert!(
                    (to[2] - safe).abs() < 1e-9,
                    "{name}: {:?} {}",
                    m.label,
                    to[2]
                );
            }
        }
        let approach = p.approach_feed_mm_per_min();
        assert!(out.moves.iter().any(|m| matches!(
            m.canon,
            Canon::Line { to, feed_mm_per_min } if (to[2] - p.dispense_z_machine_mm()).abs() < 1e-9
                && (feed_mm_per_min - approach).abs() < 1e-9
        )));
    }
}
