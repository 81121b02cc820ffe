//! The export report (`docs/programs.md` step 8): feed, pump rate, amounts,
//! cycle time and every check with what it found, as text for people and as
//! JSON for scripts.

use super::corners::{RoundedCorner, UnroundedCorner};
use super::cycle::CycleTime;
use super::feed::{Feed, FeedLimit};
use serde::Serialize;
use serde_json::Value;

/// One check and what it found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// `path`, `rate window`, `corners`, `segments`, `keep-out`, `envelope`,
    /// `stitch points`, `self-check`.
    pub name: &'static str,
    pub passed: bool,
    /// One line.
    pub summary: String,
    /// One line per violation, naming where and the numbers: the first
    /// `LISTED`, then a line that counts the rest.
    pub problems: Vec<String>,
    /// The violations as data (the first `LISTED`).
    pub details: Value,
}

/// Violations listed one by one; a program with a million gets the first
/// ones and a count, not a million lines (issue 16).
pub const LISTED: usize = 50;

/// A check as the reports print it: a status line, then one indented line
/// per problem.
impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let status = if self.passed { "pass" } else { "FAIL" };
        writeln!(f, "  [{status}] {}: {}", self.name, self.summary)?;
        for p in &self.problems {
            writeln!(f, "      {p}")?;
        }
        Ok(())
    }
}

impl Check {
    /// A check that passes when `violations` is empty.
    pub fn from_violations<T: Serialize + std::fmt::Display>(
        name: &'static str,
        violations: &[T],
        pass_summary: String,
        fail_summary: String,
    ) -> Check {
        Check {
            name,
            passed: violations.is_empty(),
            summary: if violations.is_empty() {
                pass_summary
            } else {
                fail_summary
            },
            problems: {
                let mut lines: Vec<String> = violations
                    .iter()
                    .take(LISTED)
                    .map(|v| v.to_string())
                    .collect();
                if violations.len() > LISTED {
                    lines.push(format!(
                        "… and {} more (the first {LISTED} of {} are listed)",
                        violations.len() - LISTED,
                        violations.len()
                    ));
                }
                lines
            },
            details: serde_json::to_value(&violations[..violations.len().min(LISTED)])
                .unwrap_or(Value::Null),
        }
    }
}

/// How much material the program lays.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Amounts {
    /// What the caller asked for; with the path's length it fixes `λ`.
    pub requested_mm3: f64,
    pub path_length_mm: f64,
    /// The length the head dispenses along (shorter with rounded corners).
    pub run_length_mm: f64,
    /// `λ × run_length`.
    pub run_beads_mm3: f64,
    /// Laid by the dwells with the dispenser open (pre- and post-flow).
    pub dots_mm3: f64,
    /// Everything the program lays.
    pub run_total_mm3: f64,
}

/// One stroke's feed and amount, when the strokes lay amounts of their own
/// (docs/programs.md, Dispenser kinds: per-stroke amounts).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrokeFeed {
    pub stroke: usize,
    pub feed: Feed,
    /// Its share of the requested amount.
    pub target_mm3: f64,
    /// Its bead plus its own dwell dots, as run.
    pub laid_mm3: f64,
}

/// Everything an export found out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExportReport {
    pub product: String,
    /// The profile's name (file stem) and description.
    pub machine: String,
    pub description: String,
    pub dialect: String,
    pub kind: super::profile::Kind,
    pub template: String,
    /// The feed; the first stroke's when the strokes have their own.
    pub feed: Feed,
    /// Each stroke's feed and amount when the strokes lay amounts of their
    /// own; empty (and left out of the JSON) when one feed lays the path.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub strokes: Vec<StrokeFeed>,
    pub amounts: Amounts,
    /// From above the first stroke to the lift after the last.
    pub cycle: CycleTime,
    pub round_corners: bool,
    pub rounded: Vec<RoundedCorner>,
    pub unrounded: Vec<UnroundedCorner>,
    pub checks: Vec<Check>,
    /// Things the operator should know that are no violation.
    pub notes: Vec<String>,
}

impl ExportReport {
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    pub fn failed(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.passed)
    }

    pub fn to_json(&self) -> Value {
        let mut v = serde_json::to_value(self).unwrap_or(Value::Null);
        if let Value::Object(map) = &mut v {
            map.insert("passed".into(), Value::Bool(self.passed()));
        }
        v
    }
}

impl std::fmt::Display for ExportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let feed = &self.feed;
        let a = &self.amounts;
        writeln!(f, "product: {}", self.product)?;
        writeln!(
            f,
            "machine: {} ({}), dialect {}",
            self.machine, self.description, self.dialect
        )?;
        let limit = |feed: &Feed| match feed.limited_by {
            FeedLimit::Machine => "the machine's max_feed",
            FeedLimit::Dispenser => "the dispenser's rate_max",
            FeedLimit::Rate => "the valve's calibrated rate",
            FeedLimit::Given => "--feed",
        };
        let setpoint = |feed: &Feed| {
            feed.setpoint
                .map_or(String::new(), |q| format!(" (setpoint {q})"))
        };
        if self.strokes.is_empty() {
            writeln!(
                f,
                "feed: F{} mm/min (v = {:.3} mm/s, limited by {})",
                feed.feed_mm_per_min,
                feed.speed_mm_per_s,
                limit(feed)
            )?;
            writeln!(
                f,
                "bead: λ = {:.4} mm³/mm at the feed; {:?} dispenser at {:.3} mm³/s{}",
                feed.lambda_mm3_per_mm,
                self.kind,
                feed.pump_rate_mm3_per_s,
                setpoint(feed)
            )?;
        } else {
            writeln!(
                f,
                "feed: one per stroke, each laying its stroke's own amount; {:?} dispenser",
                self.kind
            )?;
            for s in &self.strokes {
                let feed = &s.feed;
                writeln!(
                    f,
                    "    strokes[{}]: F{} mm/min (v = {:.3} mm/s, limited by {}), λ = {:.4} mm³/mm, \
                     pump at {:.3} mm³/s{}; lays {:.3} mm³ of its {:.3} mm³",
                    s.stroke,
                    feed.feed_mm_per_min,
                    feed.speed_mm_per_s,
                    limit(feed),
                    feed.lambda_mm3_per_mm,
                    feed.pump_rate_mm3_per_s,
                    setpoint(feed),
                    s.laid_mm3,
                    s.target_mm3
                )?;
            }
        }
        writeln!(
            f,
            "amount: bead {:.3} mm³ over {:.3} mm + dwells {:.3} mm³ = {:.3} mm³ (requested {:.3} mm³ over a path of {:.3} mm)",
            a.run_beads_mm3,
            a.run_length_mm,
            a.dots_mm3,
            a.run_total_mm3,
            a.requested_mm3,
            a.path_length_mm,
        )?;
        let c = &self.cycle;
        writeln!(
            f,
            "cycle time: {:.2} s (feed {:.2} s, rapids {:.2} s, dwells {:.2} s)",
            c.total_s, c.feed_s, c.rapid_s, c.dwell_s
        )?;
        if self.round_corners {
            writeln!(
                f,
                "rounded corners: {} rounded, {} could not be rounded",
                self.rounded.len(),
                self.unrounded.len()
            )?;
            for r in &self.rounded {
                writeln!(
                    f,
                    "    strokes[{}][{}]: arc of radius {:.3} mm, {:.3} mm from the vertex",
                    r.stroke, r.vertex, r.radius_mm, r.setback_mm
                )?;
            }
        }
        writeln!(f, "checks:")?;
        for check in &self.checks {
            write!(f, "{check}")?;
        }
        for note in &self.notes {
            writeln!(f, "note: {note}")?;
        }
        if self.passed() {
            write!(f, "every check passed")
        } else {
            let failed: Vec<&str> = self.failed().map(|c| c.name).collect();
            write!(f, "no program: {} failed", failed.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_check_lists_the_first_violations_and_counts_the_rest() {
        let many: Vec<u32> = (0..1000).collect();
        let check = Check::from_violations("corners", &many, "ok".into(), "1000 bad".into());
        assert_eq!(check.problems.len(), LISTED + 1);
        assert_eq!(check.problems[LISTED - 1], "49");
        assert!(
            check.problems[LISTED].contains("950 more"),
            "{}",
            check.problems[LISTED]
        );
        assert_eq!(check.details.as_array().map(Vec::len), Some(LISTED));
        let few = Check::from_violations("corners", &many[..3], "ok".into(), "3 bad".into());
        assert_eq!(few.problems, vec!["0", "1", "2"]);
    }
}
