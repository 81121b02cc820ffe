//! Cycle time of each side at the amount that reaches the target coverage
//! (`docs/programs.md` step 8 for the planner).
//!
//! A path is timed as `timplan export` would run it with that amount (the
//! constant feed of step 2). A program is timed as written, and at the
//! target amount as the engineer would run it with the same pump: laying
//! `k` times its own amount means every dispensing move at `1/k` of its
//! feed (capped at the machine's `max_feed`) and every dwell with the
//! dispenser open `k` times as long; rapids and dry moves are unchanged.

use super::Input;
use crate::cli::inputs;
use anyhow::Result;
use timplan::gcode::canon::Canon;
use timplan::machine::cycle::cycle_time;
use timplan::machine::plan::{START, walk};
use timplan::machine::{ExportOptions, Profile, export};
use timplan::optimize::compare::Side;
use timplan::product::Product;

/// Cycle times of one side, seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct SideCycle {
    /// At the amount that reaches the target; `None` when it is not reached
    /// or the path cannot be timed (see `notes`).
    pub at_target_s: Option<f64>,
    /// The program as written (programs only).
    pub as_written_s: Option<f64>,
    pub notes: Vec<String>,
}

pub fn side_cycle(
    product: &Product,
    input: &Input,
    side: &Side,
    profile: &Profile,
) -> Result<SideCycle> {
    let mut notes = Vec::new();
    let Some(program) = &input.program else {
        let at_target_s = match side.amount_mm3() {
            None => None,
            Some(amount) => {
                match export(
                    product,
                    &input.path,
                    amount,
                    profile,
                    &ExportOptions::default(),
                ) {
                    Ok(outcome) => {
                        let failed: Vec<String> = outcome
                            .report
                            .failed()
                            .map(|c| c.name.to_string())
                            .collect();
                        if !failed.is_empty() {
                            notes.push(format!(
                                "{}: exported at {amount:.2} mm³ it fails {} (timplan export shows why); timed all the same",
                                input.file.display(),
                                failed.join(", ")
                            ));
                        }
                        Some(outcome.report.cycle.total_s)
                    }
                    Err(e) => {
                        notes.push(format!("{}: no cycle time: {e}", input.file.display()));
                        None
                    }
                }
            }
        };
        return Ok(SideCycle {
            at_target_s,
            as_written_s: None,
            notes,
        });
    };
    let as_written_s = Some(program.report.cycle.total_s);
    let own_mm3 = program.report.bead_mm3 + program.report.dots_mm3;
    let at_target_s = match side.amount_mm3() {
        Some(amount) if own_mm3 > 0.0 => {
            let (import, _) = inputs::program(&input.file, profile)?;
            let moves: Vec<Canon> = import.moves.into_iter().map(|m| m.canon).collect();
            let (scaled, capped) = rescaled(&moves, amount / own_mm3, profile);
            if capped > 0 {
                notes.push(format!(
                    "{}: {capped} dispensing move(s) would need more than max_feed {} mm/min to lay \
                     only {amount:.2} mm³; timed at max_feed, where they lay more",
                    input.file.display(),
                    profile.motion.max_feed_mm_per_min
                ));
            }
            Some(cycle_time(&scaled, profile, timed_from(&moves)).total_s)
        }
        _ => None,
    };
    Ok(SideCycle {
        at_target_s,
        as_written_s,
        notes,
    })
}

/// The moves with dispensing feeds divided by `k` (capped at `max_feed`) and
/// open dwells times `k`; and how many feeds were capped.
fn rescaled(moves: &[Canon], k: f64, profile: &Profile) -> (Vec<Canon>, usize) {
    let max_feed = profile.motion.max_feed_mm_per_min;
    let mut capped = 0;
    let mut slow = |feed: f64| {
        let f = feed / k;
        if f > max_feed {
            capped += 1;
            max_feed
        } else {
            f
        }
    };
    let out = walk(moves, START)
        .into_iter()
        .map(|step| match (step.canon, step.dispensing) {
            (
                Canon::Line {
                    to,
                    feed_mm_per_min,
                },
                true,
            ) => Canon::Line {
                to: *to,
                feed_mm_per_min: slow(*feed_mm_per_min),
            },
            (
                Canon::Arc {
                    to,
                    center,
                    clockwise,
                    turns,
                    feed_mm_per_min,
                },
                true,
            ) => Canon::Arc {
                to: *to,
                center: *center,
                clockwise: *clockwise,
                turns: *turns,
                feed_mm_per_min: slow(*feed_mm_per_min),
            },
            (Canon::Dwell { seconds }, true) => Canon::Dwell {
                seconds: seconds * k,
            },
            (c, _) => c.clone(),
        })
        .collect();
    (out, capped)
}

/// The first move that is timed, as `timplan check` times a program: the
/// moves up to the first one that leaves X = Y = 0 start from wherever the
/// head stood, so timing starts after it.
fn timed_from(moves: &[Canon]) -> usize {
    let unknown = timplan::machine::program_check::moves_from_unknown_xy(moves);
    (unknown + 1).min(moves.len())
}
