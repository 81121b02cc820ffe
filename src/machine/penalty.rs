//! `L_machine`, the machine's term of the objective (issue 14; the formula
//! is written out for `docs/optimizer.md` in the session note): 0 for a
//! path whose plan passes every export check the [`Measured`] lists decide,
//! and otherwise the sum, over the violations, of how far each one lies
//! past its limit:
//!
//! | check | one term per | term |
//! |---|---|---|
//! | corners | slow corner that could not be rounded | `(r_min − r)/r_min`, `r = v_j/v` |
//! | segments | element shorter than `min_segment` + the print margin `m` | `(ℓ_min + m − ℓ)/ℓ_min` |
//! | keep-out | move and zone too close | `δ/c`, `δ = h + c − d` (+ the depth inside the zone), `c` the clearance (`h` when it is 0) |
//! | envelope | move and axis outside | the distance outside, in mm |
//! | domain | stroke whose bead leaves the domain | the distance past the edge, in mm |
//! | rate window | the feed | `F/F_max − 1`, `1 − F/F_min` (pump rate and setpoint alike) |
//! | amount | the plan | `|laid − asked|/asked`, past 0.1 % |
//! | stitch points | problem | 1 |
//! | cycle time | the plan, with `--max-cycle-time` | `(t − t_max)/t_max` |
//!
//! A corner that can be rounded is rounded, and costs nothing: the
//! optimizer plans with rounding on. The objective the optimizer minimises
//! is `L + w_machine · L_machine` (`[objective] w_machine`, default 1000,
//! as a taboo violation), with `L` the model's objective of the as-run path.

use super::export::{Measured, RunPlan};
use super::profile::Profile;
use serde::Serialize;

/// One violation and what it costs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// The export check it fails (`corners`, `keep-out`, …).
    pub check: &'static str,
    /// Where, in the check's own words.
    pub at: String,
    /// Its term of `L_machine`.
    pub cost: f64,
}

/// `L_machine` and its terms.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MachineCost {
    pub total: f64,
    pub violations: Vec<Violation>,
}

impl MachineCost {
    pub fn is_free(&self) -> bool {
        self.violations.is_empty()
    }

    /// The checks that cost something, each once, in the order met.
    pub fn failed_checks(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = Vec::new();
        for v in &self.violations {
            if !out.contains(&v.check) {
                out.push(v.check);
            }
        }
        out
    }

    fn add(&mut self, check: &'static str, at: impl FnOnce() -> String, cost: f64) {
        self.total += cost;
        self.violations.push(Violation {
            check,
            at: at(),
            cost,
        });
    }
}

/// `L_machine` of a plan and what was measured on it. `max_cycle_time_s`
/// is the `--max-cycle-time` limit, if any.
pub fn machine_cost(
    plan: &RunPlan,
    measured: &Measured,
    profile: &Profile,
    max_cycle_time_s: Option<f64>,
) -> MachineCost {
    let mut cost = MachineCost::default();
    let m = &profile.motion;
    for d in &measured.domain {
        cost.add("domain", || d.to_string(), d.out_mm);
    }
    if measured.rate_excess > super::feed::WINDOW_SLACK {
        cost.add(
            "rate window",
            || {
                plan.feeds
                    .iter()
                    .find_map(|f| f.problem(profile))
                    .unwrap_or_default()
            },
            measured.rate_excess,
        );
    }
    if measured.amount_miss > super::checks::AMOUNT_TOLERANCE {
        cost.add(
            "amount",
            || {
                format!(
                    "lays {:.3} mm³, {:.2} % off the amount",
                    plan.as_run.total_mm3(),
                    100.0 * measured.amount_miss
                )
            },
            measured.amount_miss,
        );
    }
    let r_min = m.min_corner_speed_ratio;
    for u in &plan.unrounded {
        let shortfall = (r_min - u.corner.speed_ratio).max(0.0) / r_min;
        cost.add(
            "corners",
            || format!("{}; not rounded: {}", u.corner, u.reason),
            shortfall,
        );
    }
    for s in &measured.short {
        let shortfall = (s.needed_mm() - s.length_mm).max(0.0) / s.min_segment_mm;
        cost.add("segments", || s.to_string(), shortfall);
    }
    for k in &measured.keepout {
        let reach = k.half_width_mm + k.clearance_mm - k.path_distance_mm + k.depth_mm;
        let scale = if k.clearance_mm > 0.0 {
            k.clearance_mm
        } else {
            k.half_width_mm
        };
        cost.add("keep-out", || k.to_string(), reach.max(0.0) / scale);
    }
    for e in &measured.envelope {
        let [lo, hi] = e.range_mm;
        let out = (lo - e.value_mm).max(e.value_mm - hi).max(0.0);
        cost.add("envelope", || e.to_string(), out);
    }
    for s in &measured.stitches {
        cost.add("stitch points", || s.clone(), 1.0);
    }
    if let Some(limit) = max_cycle_time_s
        && measured.cycle.total_s > limit
    {
        cost.add(
            "cycle time",
            || format!("{:.2} s against {limit} s", measured.cycle.total_s),
            (measured.cycle.total_s - limit) / limit,
        );
    }
    cost
}
