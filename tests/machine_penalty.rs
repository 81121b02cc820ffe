//! `L_machine` (issue 14, `machine::penalty`): one test per constraint with
//! its value worked out by hand, and the promise the optimizer relies on:
//! a plan costs nothing exactly when the export's checks pass.

mod machine_common;

use machine_common::{SHIPPED, line, product, profile, profile_with};
use timplan::machine::export::{ExportOptions, Planner};
use timplan::machine::penalty::{MachineCost, machine_cost};
use timplan::machine::{Profile, export};
use timplan::path::Path;

fn cost_with(profile: &Profile, path: &Path, amount: f64, max_cycle: Option<f64>) -> MachineCost {
    let product = product("penalty");
    let options = ExportOptions {
        round_corners: true,
        max_cycle_time_s: max_cycle,
        ..ExportOptions::default()
    };
    let planner = Planner::new(&product, profile, options);
    let plan = planner.plan(path, amount).unwrap();
    let measured = planner.measure(&plan, amount);
    machine_cost(&plan, &measured, profile, max_cycle)
}

fn terms(cost: &MachineCost, check: &str) -> Vec<f64> {
    cost.violations
        .iter()
        .filter(|v| v.check == check)
        .map(|v| v.cost)
        .collect()
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9
}

#[test]
fn a_reversal_that_cannot_be_rounded_costs_its_whole_speed_ratio() {
    // Out and straight back: the junction speed is 0, the ratio 0 against
    // the gantry's 0.5, so (0.5 − 0)/0.5 = 1; nothing else is wrong.
    let path = Path::from_strokes(vec![vec![[9.0, 15.0], [31.0, 15.0], [9.0, 15.0]]]);
    let cost = cost_with(&profile("linuxcnc-gantry"), &path, 88.0, None);
    assert_eq!(terms(&cost, "corners").len(), 1, "{cost:?}");
    assert!(near(terms(&cost, "corners")[0], 1.0), "{cost:?}");
    assert!(near(cost.total, 1.0), "{cost:?}");
}

#[test]
fn a_right_angle_that_can_be_rounded_is_free() {
    let path = Path::from_strokes(vec![vec![[9.0, 9.0], [31.0, 9.0], [31.0, 21.0]]]);
    let cost = cost_with(&profile("linuxcnc-gantry"), &path, 68.0, None);
    assert!(cost.is_free(), "{cost:?}");
    assert_eq!(cost.total, 0.0);
}

#[test]
fn a_short_segment_costs_its_shortfall_over_min_segment() {
    // A 0.1 mm piece on a straight line, min_segment 0.2 mm, and the print
    // margin of 4 decimals (10 × 0.0001 mm): (0.2 + 0.001 − 0.1)/0.2.
    let path = Path::from_strokes(vec![vec![
        [9.0, 15.0],
        [20.0, 15.0],
        [20.1, 15.0],
        [31.0, 15.0],
    ]]);
    let cost = cost_with(&profile("linuxcnc-gantry"), &path, 44.0, None);
    let short = terms(&cost, "segments");
    assert_eq!(short.len(), 1, "{cost:?}");
    assert!((short[0] - 0.505).abs() < 1e-12, "{cost:?}");
    assert!(near(cost.total, short[0]), "{cost:?}");
}

#[test]
fn a_keep_out_contact_costs_its_penetration_over_the_clearance() {
    // The bead starts 1 mm right of the taboo square [1, 4]²: the bead
    // (half-width 1) needs 1 + 0.5 mm, so it is 0.5 mm in: 0.5/0.5 = 1.
    // The descent onto the start point brings the nozzle (radius 0.65)
    // 1 mm from it too: (0.65 + 0.5 − 1)/0.5 = 0.3.
    let path = line([5.0, 2.5], [30.0, 2.5]);
    let cost = cost_with(&profile("linuxcnc-gantry"), &path, 50.0, None);
    let mut keepout = terms(&cost, "keep-out");
    keepout.sort_by(f64::total_cmp);
    assert_eq!(keepout.len(), 2, "{cost:?}");
    assert!(near(keepout[0], 0.3), "{cost:?}");
    assert!(near(keepout[1], 1.0), "{cost:?}");
}

#[test]
fn leaving_the_envelope_costs_the_distance_outside() {
    // The fixture puts product x = 0 at machine x = 100; an envelope to
    // x = 125 leaves the stroke's end at product x = 31 6 mm outside, on
    // the dispensing move to it and on the lift from it.
    let p = profile_with("linuxcnc-gantry", "x = [0.0, 600.0]", "x = [0.0, 125.0]");
    let cost = cost_with(&p, &line([9.0, 15.0], [31.0, 15.0]), 44.0, None);
    let out = terms(&cost, "envelope");
    assert!(!out.is_empty(), "{cost:?}");
    for o in &out {
        assert!(near(*o, 6.0), "{cost:?}");
    }
    assert!(near(cost.total, 6.0 * out.len() as f64), "{cost:?}");
}

#[test]
fn a_bead_too_thin_for_the_valve_costs_how_far_the_feed_passes_max_feed() {
    // 22 mm laying 4 mm³: the valve's 60 mm³/s would need a feed far past
    // max_feed = 15000 mm/min.
    let p = profile("linuxcnc-gantry");
    let product = product("penalty");
    let planner = Planner::new(
        &product,
        &p,
        ExportOptions {
            round_corners: true,
            ..ExportOptions::default()
        },
    );
    let path = line([9.0, 15.0], [31.0, 15.0]);
    let plan = planner.plan(&path, 20.0).unwrap();
    let cost = machine_cost(&plan, &planner.measure(&plan, 20.0), &p, None);
    let rate = terms(&cost, "rate window");
    assert_eq!(rate.len(), 1, "{cost:?}");
    let expected = plan.feed().feed_mm_per_min / 15000.0 - 1.0;
    assert!(expected > 0.5, "{expected}");
    assert!(near(rate[0], expected), "{cost:?}");
}

#[test]
fn a_cycle_over_the_limit_costs_its_share_over_it() {
    let p = profile("linuxcnc-gantry");
    let path = line([9.0, 15.0], [31.0, 15.0]);
    let free = cost_with(&p, &path, 44.0, None);
    assert!(free.is_free(), "{free:?}");
    let limited = cost_with(&p, &path, 44.0, Some(0.25));
    let over = terms(&limited, "cycle time");
    assert_eq!(over.len(), 1, "{limited:?}");
    // 22 mm at 30 mm/s with dwells of 0.25 s and the rapids: well over 1 s.
    assert!(over[0] > 3.0, "{limited:?}");
}

/// A small deterministic generator: the same paths on every run.
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The optimizer's promise: a plan with no machine cost is one whose
/// program the export writes (every check but the text's self-check is
/// decided by the same measures, and the self-check must pass too), and a
/// plan with a cost is one the export refuses, on every shipped profile.
#[test]
fn no_machine_cost_exactly_when_every_export_check_passes() {
    let product = product("penalty");
    let mut rng = Lcg(7);
    let mut free = 0;
    let mut costly = 0;
    for name in SHIPPED {
        let p = profile(name);
        for _ in 0..12 {
            let n = 3 + (rng.unit() * 6.0) as usize;
            let stroke: Vec<[f64; 2]> = (0..n)
                .map(|_| [2.0 + 36.0 * rng.unit(), 2.0 + 26.0 * rng.unit()])
                .collect();
            let path = Path::from_strokes(vec![stroke]);
            let amount = 150.0 + 300.0 * rng.unit();
            let options = ExportOptions {
                round_corners: true,
                ..ExportOptions::default()
            };
            let planner = Planner::new(&product, &p, options.clone());
            let plan = planner.plan(&path, amount).unwrap();
            let cost = machine_cost(&plan, &planner.measure(&plan, amount), &p, None);
            let out = export(&product, &path, amount, &p, &options).unwrap();
            assert_eq!(
                cost.is_free(),
                out.report.passed(),
                "{name}: cost {cost:?}\nreport:\n{}",
                out.report
            );
            if cost.is_free() {
                free += 1;
            } else {
                costly += 1;
                let mut failed: Vec<&str> = out.report.failed().map(|c| c.name).collect();
                let mut costs = cost.failed_checks();
                failed.sort();
                costs.sort();
                assert_eq!(failed, costs, "{name}: the same checks fail");
            }
        }
    }
    // Both sides of the promise were exercised.
    assert!(free > 0 && costly > 0, "free {free}, costly {costly}");
}

/// What the export writes, `check` passes: the printed digits move a
/// length by up to `Profile::print_margin_mm`, so an arc the export sized
/// at exactly `min_segment` came out a hair below it in the program, and
/// check refused the program optimize had written (sample C on the gantry).
/// Zig-zags of short legs with sharp turns make arcs sized by `min_segment`
/// on every profile.
#[test]
fn check_passes_every_program_the_export_writes() {
    let product = product("penalty");
    let mut rng = Lcg(11);
    let mut written = 0;
    for name in SHIPPED {
        let p = profile(name);
        for _ in 0..16 {
            let mut at = [6.0 + 4.0 * rng.unit(), 6.0 + 4.0 * rng.unit()];
            let mut stroke = vec![at];
            for k in 0..6 {
                let leg = 0.6 + 2.5 * rng.unit();
                let up = if k % 2 == 0 { 1.0 } else { -1.0 };
                at = [at[0] + leg * (0.3 + rng.unit()), at[1] + up * leg * 2.0];
                stroke.push(at);
            }
            let path = Path::from_strokes(vec![stroke]);
            let amount = 60.0 + 120.0 * rng.unit();
            let options = ExportOptions {
                round_corners: true,
                ..ExportOptions::default()
            };
            let out = export(&product, &path, amount, &p, &options).unwrap();
            let Some(text) = &out.program else { continue };
            written += 1;
            let (report, _) = timplan::machine::check_program(&product, text, &p).unwrap();
            assert!(
                report.passed(),
                "{name}: the export wrote it, check refuses it:\n{report}"
            );
        }
    }
    assert!(written > 20, "only {written} programs written");
}
