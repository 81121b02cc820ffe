//! `optimize --machine M` after the runs (issue 14, Selection): every run's
//! best path is exported as `export` would, the result is the best objective
//! among runs whose best path is converged and passes every check, and only
//! its program is written. What stopped each other run goes to the console,
//! `best.json` and the report.

use super::Optimized;
use super::baseline::Baseline;
use crate::cli::export::{Checked, export_converged_with};
use anyhow::{Context, Result};
use serde_json::{Value, json};
use std::path::{Path as FsPath, PathBuf};
use timplan::machine::as_run::RunSample;
use timplan::machine::{Profile, write_program};
use timplan::optimize::machine::{MachineAware, MachineLimits, MachineScore};
use timplan::path::Path;
use timplan::product::Product;

/// What the machine made of the result.
pub struct MachineOutcome {
    pub profile: String,
    pub limits: MachineLimits,
    pub w_machine: f64,
    /// Per run (per joined path for a split product): its index and what
    /// stopped its best path's program, empty when it qualified.
    pub verdicts: Vec<(usize, String)>,
    /// The program written, and its text.
    pub program: Option<(PathBuf, String)>,
    /// The selected path's machine score.
    pub score: Option<MachineScore>,
    /// The pieces of the selected path's as-run path with their planned
    /// speeds (the report's chart); empty when it cannot be planned.
    pub speed: Vec<RunSample>,
    /// `--baseline`: the machine-free result to compare with.
    pub baseline: Option<Baseline>,
}

/// Lines of a program shown in the report's preview, at each end.
const PREVIEW_LINES: usize = 8;

impl MachineOutcome {
    pub fn json(&self) -> Value {
        let score = self.score.as_ref();
        let mut v = json!({
            "profile": self.profile,
            "program": self.program.as_ref().map(|(f, _)| f.display().to_string()),
            "w_machine": self.w_machine,
            "feed_given_mm_per_min": self.limits.feed_mm_per_min,
            "max_cycle_time_s": self.limits.max_cycle_time_s,
            "feed_mm_per_min": score.map(|s| s.feed.feed_mm_per_min),
            "cycle_time_s": score.map(|s| s.cycle.total_s),
            "rounded_corners": score.map(|s| s.rounded_corners),
            "model_objective": score.map(|s| s.model_objective),
            "l_machine": score.map(|s| s.cost.total),
            "violations": score.map(|s| &s.cost.violations),
            "as_run": self.as_run_json(),
            "baseline": self.baseline.as_ref().map(Baseline::json),
            "runs": self.verdicts.iter().map(|(run, why)| json!({
                "run": run,
                "qualified": why.is_empty(),
                "stopped_by": if why.is_empty() { Value::Null } else { json!(why) },
            })).collect::<Vec<_>>(),
        });
        // Strokes with their own amounts run at their own feeds: each
        // stroke's, beside the first's as feed_mm_per_min.
        if let Some(feeds) = score.and_then(MachineScore::stroke_feeds_mm_per_min) {
            v["stroke_feeds_mm_per_min"] = json!(feeds);
        }
        v
    }

    /// The as-run path's length and the ranges of its speed and `λ`.
    fn as_run_json(&self) -> Value {
        let range = |value: fn(&RunSample) -> f64| {
            let (lo, hi) = self
                .speed
                .iter()
                .map(value)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
            if lo <= hi {
                json!({"min": lo, "max": hi})
            } else {
                Value::Null
            }
        };
        json!({
            "length_mm": self.speed.iter().map(|p| p.length_mm).fold(0.0, |a, b| a + b),
            "pieces": self.speed.len(),
            "speed_mm_per_s": range(|p| p.speed_mm_per_s),
            "lambda_mm3_per_mm": range(|p| p.lambda_mm3_per_mm),
        })
    }

    /// The report's summary lines.
    pub fn report_lines(&self) -> Vec<(String, String)> {
        let mut lines = vec![(
            "machine".to_string(),
            format!(
                "{}: every candidate scored as the machine lays it (w_machine = {})",
                self.profile, self.w_machine
            ),
        )];
        if let Some(s) = &self.score {
            lines.push((
                "as the machine runs it".into(),
                format!(
                    "{} mm/min, cycle time {:.2} s, {} corner(s) rounded, L_machine {:.6}{}",
                    s.feed_text(),
                    s.cycle.total_s,
                    s.rounded_corners,
                    s.cost.total,
                    if s.cost.is_free() {
                        String::new()
                    } else {
                        format!(" ({})", s.cost.failed_checks().join(", "))
                    }
                ),
            ));
        }
        let stopped: Vec<String> = self
            .verdicts
            .iter()
            .filter(|(_, why)| !why.is_empty())
            .map(|(run, why)| format!("run {run}: {why}"))
            .collect();
        lines.push((
            "runs with a program".into(),
            format!(
                "{} of {}{}",
                self.verdicts.len() - stopped.len(),
                self.verdicts.len(),
                if stopped.is_empty() {
                    String::new()
                } else {
                    format!("; {}", stopped.join("; "))
                }
            ),
        ));
        match &self.program {
            Some((file, text)) => {
                let name = file.file_name().map_or_else(
                    || file.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                lines.push(("program".into(), format!("{name}\n{}", preview(text))));
            }
            None => lines.push((
                "program".into(),
                "not written: no run's best path is converged and passes every check".into(),
            )),
        }
        lines
    }
}

/// The first and last lines of a program, with the count left out.
fn preview(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() <= 2 * PREVIEW_LINES {
        return lines.join("\n");
    }
    format!(
        "{}\n… {} lines …\n{}",
        lines[..PREVIEW_LINES].join("\n"),
        lines.len() - 2 * PREVIEW_LINES,
        lines[lines.len() - PREVIEW_LINES..].join("\n")
    )
}

/// The program's file in the result folder: `best.<template extension>`.
pub fn program_file(dir: &FsPath, profile: &Profile) -> PathBuf {
    dir.join(format!("best.{}", profile.program_extension()))
}

/// Exports each candidate, selects, and writes the program of the
/// selected path into `dir`; `aware` is the machine the runs scored on.
pub fn finish(
    product: &Product,
    optimized: &mut Optimized,
    aware: &MachineAware,
    limits: MachineLimits,
    dir: &FsPath,
    allow_unconverged: bool,
    baseline: Option<Baseline>,
) -> Result<MachineOutcome> {
    let profile = aware.profile();
    let options = MachineAware::export_options(limits);
    let check = |path: &Path| -> Result<Checked> {
        export_converged_with(product, path, profile, options.clone(), allow_unconverged)
    };
    let mut verdicts = Vec::new();
    let mut chosen: Option<Checked> = None;
    match optimized {
        Optimized::Whole(runs) => {
            let mut qualified = vec![false; runs.runs.len()];
            let mut checked: Vec<Option<Checked>> = Vec::new();
            for r in &runs.runs {
                let Some(best) = &r.best else {
                    verdicts.push((r.run, "no candidate settled".to_string()));
                    checked.push(None);
                    continue;
                };
                let c = check(&best.path)?;
                qualified[r.run] = c.passed();
                verdicts.push((r.run, c.stopped_by()));
                checked.push(Some(c));
            }
            // The delivered path stands when its program passes (docs/
            // optimizer.md, "Paths that hold under physics"); else the
            // selection does (the heuristic's, or --select crosscheck's);
            // else the best run whose program passes.
            if let Some(d) = &runs.delivered {
                let c = check(&d.judged.best.path)?;
                if c.passed() {
                    chosen = Some(c);
                } else {
                    verdicts.push((
                        runs.best_run,
                        format!("the delivered path: {}", c.stopped_by()),
                    ));
                }
            }
            if chosen.is_none()
                && ((runs.delivered.is_none() && qualified[runs.best_run])
                    || runs.select_qualified(&qualified))
            {
                chosen = checked.swap_remove(runs.best_run);
            }
        }
        Optimized::Split(split) => {
            let c = check(&split.path)?;
            verdicts.push((0, c.stopped_by()));
            if c.passed() {
                chosen = Some(c);
            }
        }
    }
    let score = super::outputs::best_machine(optimized).cloned();
    // Once, for the selected path: the runs' evaluations never pay for it.
    let speed = aware
        .speed_profile(super::outputs::best_path(optimized).0)
        .unwrap_or_default();
    let program = match chosen.as_ref().and_then(|c| c.program()) {
        Some(text) => {
            let file = program_file(dir, profile);
            write_program(&file, text, true)
                .with_context(|| format!("writing {}", file.display()))?;
            Some((file, text.to_string()))
        }
        None => None,
    };
    Ok(MachineOutcome {
        profile: profile.name.clone(),
        limits,
        w_machine: product.objective.w_machine,
        verdicts,
        program,
        score,
        speed,
        baseline,
    })
}
