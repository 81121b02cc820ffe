//! The expert comparison, the paper's Table 4 (`docs/optimizer.md`, "Expert
//! comparison"): an engineer's path and an optimized one are each given the
//! amount that brings them to the same coverage, and then compared by the
//! material that ends up outside the cooling surface.
//!
//! Everything here is a pure function of the model and the two paths: the
//! coverage curves are evaluated in parallel, but each point on its own
//! workspace and collected in order, so the thread count never changes a
//! number.

use crate::model::{Metrics, Model, NotSettled, TABOO_MAX, VOID_MAX};
use crate::path::Path;
use rayon::prelude::*;
use serde::Serialize;

/// The curve's first amount, as a share of `A0` (spec step 1).
pub const CURVE_START: f64 = 0.5;
/// The curve's step, as a share of `A0`.
pub const CURVE_STEP: f64 = 0.02;
/// The curve's last amount, as a share of `A0`; also the most material a
/// path may use to reach the target (spec step 3).
pub const CURVE_END: f64 = 3.0;
/// The knee: the first point where, for two steps in a row, less than this
/// share of the added material covers new cooling area.
pub const KNEE_EFFICIENCY: f64 = 0.25;
/// The fixed targets both paths are also compared at (spec step 5).
pub const FIXED_TARGETS: [f64; 3] = [0.90, 0.95, 0.98];
/// The bisection stops when the amount is known to this relative width.
pub const AMOUNT_REL_TOL: f64 = 1e-4;

/// Which of the two paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Expert,
    Optimized,
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Role::Expert => "expert",
            Role::Optimized => "optimized",
        })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("target coverage {0} is not in (0, 1]; give a share such as 0.95")]
    BadCoverage(f64),
    #[error(
        "the expert path covers nothing of the cooling surface at any amount from \
         {CURVE_START}·A0 to {CURVE_END}·A0, so it sets no target; check that it lies \
         on the product, or give --coverage"
    )]
    ExpertCoversNothing,
    #[error(
        "the expert path's coverage curve has no knee up to {CURVE_END}·A0 (every step \
         still covers at least {KNEE_EFFICIENCY} of its added material); give --coverage"
    )]
    NoKnee,
    #[error("the {role} path at {amount_mm3:.6} mm³: {source}")]
    Model {
        role: Role,
        amount_mm3: f64,
        #[source]
        source: NotSettled,
    },
}

/// One point of a coverage curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    pub amount_mm3: f64,
    /// At the widest checkpoint (model §5).
    pub coverage: f64,
    pub overflow_ratio: Option<f64>,
}

/// Where the target coverage came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum Target {
    /// Given by the user.
    Given,
    /// The knee of the expert's curve: point `index`, where the efficiency
    /// `η` of the running maximum of coverage fell below
    /// [`KNEE_EFFICIENCY`] for two steps in a row (`efficiency` is the
    /// first of the two).
    Knee { index: usize, efficiency: f64 },
}

/// The state of one path at the amount that reaches the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AtTarget {
    /// The smallest amount found that reaches the target.
    pub amount_mm3: f64,
    /// The largest amount found that does not: the amount is known to lie
    /// in `(below_mm3, amount_mm3]`.
    pub below_mm3: f64,
    pub metrics: Metrics,
    /// Voids ≤ 5 % and taboo ≤ 1 % there (model §5; spec step 4): a path
    /// that traps air or touches a taboo zone is not usable, whatever its
    /// overflow.
    pub usable: bool,
}

impl AtTarget {
    /// Whether this beats `other` at the same target: usable, and with less
    /// overflow, or the other not usable or not reaching it at all.
    fn beats(&self, other: Option<&AtTarget>) -> bool {
        if !self.usable {
            return false;
        }
        match other {
            Some(o) if o.usable => match (self.metrics.overflow_ratio, o.metrics.overflow_ratio) {
                (Some(a), Some(b)) => a < b,
                _ => false,
            },
            _ => true,
        }
    }
}

/// The winner at one target: `None` when neither path is usable there (or
/// both are, with the same overflow).
fn winner(expert: Option<&AtTarget>, optimized: Option<&AtTarget>) -> Option<Role> {
    if expert.is_some_and(|e| e.beats(optimized)) {
        Some(Role::Expert)
    } else if optimized.is_some_and(|o| o.beats(expert)) {
        Some(Role::Optimized)
    } else {
        None
    }
}

/// Both paths at one of the [`FIXED_TARGETS`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedTarget {
    pub coverage: f64,
    pub expert: Option<AtTarget>,
    pub optimized: Option<AtTarget>,
    pub winner: Option<Role>,
}

/// The verdict line (spec step 5): the winner at `C*`, and how many of the
/// targets (`C*` and the fixed ones) each path wins.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Verdict {
    pub at_target: Option<Role>,
    pub expert_wins: usize,
    pub optimized_wins: usize,
    pub targets: usize,
}

/// One side of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Side {
    pub role: Role,
    pub strokes: usize,
    /// Straight runs (`Path::straight_runs`): a program read back comes as
    /// one piece per planned move.
    pub segments: usize,
    pub dots: usize,
    pub length_mm: f64,
    /// The amount the path itself carries (a program's, or `amount_mm3`),
    /// else `A0`; and the coverage it gives.
    pub own_amount_mm3: f64,
    pub own_coverage: f64,
    /// `None`: the target is not reached with up to `CURVE_END·A0`.
    pub at_target: Option<AtTarget>,
    /// The largest coverage anywhere on its curve.
    pub max_coverage: f64,
    pub curve: Vec<CurvePoint>,
}

impl Side {
    pub fn reachable(&self) -> bool {
        self.at_target.is_some()
    }

    pub fn amount_mm3(&self) -> Option<f64> {
        self.at_target.map(|t| t.amount_mm3)
    }

    /// Overflow ratio at the target; `None` when unreachable (or nothing lies
    /// inside, which cannot happen at a positive coverage).
    pub fn overflow_ratio(&self) -> Option<f64> {
        self.at_target.and_then(|t| t.metrics.overflow_ratio)
    }
}

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// `C*`.
    pub coverage: f64,
    pub target: Target,
    /// `A0`, the product's default amount (model §2).
    pub nominal_amount_mm3: f64,
    pub expert: Side,
    pub optimized: Side,
    pub fixed_targets: Vec<FixedTarget>,
    pub verdict: Verdict,
}

/// The amounts of the coverage curve: `a_j = A0·(0.5 + 0.02 j)` up to `3·A0`
/// (spec step 1).
pub fn curve_amounts(a0_mm3: f64) -> Vec<f64> {
    let last = ((CURVE_END - CURVE_START) / CURVE_STEP).round() as usize;
    (0..=last)
        .map(|j| a0_mm3 * (CURVE_START + CURVE_STEP * j as f64))
        .collect()
}

/// `cov⁺_j = max_{i ≤ j} cov_i`: a dip where voids seal is not saturation
/// (spec step 1).
pub fn running_max_coverage(curve: &[CurvePoint]) -> Vec<f64> {
    curve
        .iter()
        .scan(f64::NEG_INFINITY, |max, p| {
            *max = max.max(p.coverage);
            Some(*max)
        })
        .collect()
}

/// `η_j = (cov⁺_{j+1} − cov⁺_j)·A0 / (a_{j+1} − a_j)`: the share of the
/// added material that covers new cooling area (spec step 1). One fewer
/// than points.
pub fn efficiencies(curve: &[CurvePoint], a0_mm3: f64) -> Vec<f64> {
    let cov = running_max_coverage(curve);
    (0..curve.len().saturating_sub(1))
        .map(|j| (cov[j + 1] - cov[j]) * a0_mm3 / (curve[j + 1].amount_mm3 - curve[j].amount_mm3))
        .collect()
}

/// The knee: the first `j` with `η_j` and `η_{j+1}` both below
/// [`KNEE_EFFICIENCY`], with its `η_j`; `C*` is `cov⁺_j` there.
pub fn knee(curve: &[CurvePoint], a0_mm3: f64) -> Option<(usize, f64)> {
    let eta = efficiencies(curve, a0_mm3);
    (0..eta.len().saturating_sub(1))
        .find(|&j| eta[j] < KNEE_EFFICIENCY && eta[j + 1] < KNEE_EFFICIENCY)
        .map(|j| (j, eta[j]))
}

/// Compares `expert` and `optimized` at equal coverage: `coverage`, or the
/// knee of the expert's curve when `None` (spec steps 1–3). A side that
/// cannot reach the target is reported with `at_target: None`, not as an
/// error.
pub fn compare(
    model: &Model,
    expert: &Path,
    optimized: &Path,
    coverage: Option<f64>,
) -> Result<Comparison, CompareError> {
    if let Some(c) = coverage.filter(|c| !(*c > 0.0 && *c <= 1.0)) {
        return Err(CompareError::BadCoverage(c));
    }
    let a0 = model.default_amount_mm3;
    let amounts = curve_amounts(a0);
    let expert_curve = curve(model, expert, Role::Expert, &amounts)?;
    let optimized_curve = curve(model, optimized, Role::Optimized, &amounts)?;

    let (target_coverage, target) = match coverage {
        Some(c) => (c, Target::Given),
        None => {
            if expert_curve.iter().all(|p| p.coverage <= 0.0) {
                return Err(CompareError::ExpertCoversNothing);
            }
            let (index, efficiency) = knee(&expert_curve, a0).ok_or(CompareError::NoKnee)?;
            (
                running_max_coverage(&expert_curve)[index],
                Target::Knee { index, efficiency },
            )
        }
    };
    let mut fixed_targets = Vec::with_capacity(FIXED_TARGETS.len());
    let mut ws = model.workspace();
    for coverage in FIXED_TARGETS {
        let e = amount_for(
            model,
            expert,
            Role::Expert,
            &expert_curve,
            coverage,
            &mut ws,
        )?;
        let o = amount_for(
            model,
            optimized,
            Role::Optimized,
            &optimized_curve,
            coverage,
            &mut ws,
        )?;
        fixed_targets.push(FixedTarget {
            coverage,
            expert: e,
            optimized: o,
            winner: winner(e.as_ref(), o.as_ref()),
        });
    }
    let expert = side(model, expert, Role::Expert, expert_curve, target_coverage)?;
    let optimized = side(
        model,
        optimized,
        Role::Optimized,
        optimized_curve,
        target_coverage,
    )?;
    let at_target = winner(expert.at_target.as_ref(), optimized.at_target.as_ref());
    let winners = std::iter::once(at_target).chain(fixed_targets.iter().map(|t| t.winner));
    let (mut expert_wins, mut optimized_wins) = (0, 0);
    for w in winners {
        match w {
            Some(Role::Expert) => expert_wins += 1,
            Some(Role::Optimized) => optimized_wins += 1,
            None => {}
        }
    }
    Ok(Comparison {
        coverage: target_coverage,
        target,
        nominal_amount_mm3: a0,
        expert,
        optimized,
        verdict: Verdict {
            at_target,
            expert_wins,
            optimized_wins,
            targets: 1 + fixed_targets.len(),
        },
        fixed_targets,
    })
}

/// Coverage and overflow at each amount, in order.
fn curve(
    model: &Model,
    path: &Path,
    role: Role,
    amounts: &[f64],
) -> Result<Vec<CurvePoint>, CompareError> {
    let results: Vec<Result<CurvePoint, CompareError>> = amounts
        .par_iter()
        .map_init(
            || model.workspace(),
            |ws, &amount_mm3| {
                let m = metrics_at(model, path, role, amount_mm3, ws)?;
                Ok(CurvePoint {
                    amount_mm3,
                    coverage: m.coverage,
                    overflow_ratio: m.overflow_ratio,
                })
            },
        )
        .collect();
    // The first failure in amount order, whatever thread met it first.
    results.into_iter().collect()
}

fn metrics_at(
    model: &Model,
    path: &Path,
    role: Role,
    amount_mm3: f64,
    ws: &mut crate::model::Workspace,
) -> Result<Metrics, CompareError> {
    model
        .evaluate_into(path, Some(amount_mm3), ws)
        .map(|e| e.metrics)
        .map_err(|source| CompareError::Model {
            role,
            amount_mm3,
            source,
        })
}

fn side(
    model: &Model,
    path: &Path,
    role: Role,
    curve: Vec<CurvePoint>,
    target: f64,
) -> Result<Side, CompareError> {
    let mut ws = model.workspace();
    let own = model
        .evaluate_into(path, None, &mut ws)
        .map_err(|source| CompareError::Model {
            role,
            amount_mm3: path.amount_mm3.unwrap_or(model.default_amount_mm3),
            source,
        })?
        .metrics;
    let at_target = amount_for(model, path, role, &curve, target, &mut ws)?;
    Ok(Side {
        role,
        strokes: path.strokes.len(),
        segments: path.straight_runs(),
        dots: path.dots.len(),
        // `+ 0.0`: an empty sum is −0.0, and a dot matrix has no strokes.
        length_mm: path.length_mm() + 0.0,
        own_amount_mm3: own.amount_mm3,
        own_coverage: own.coverage,
        at_target,
        max_coverage: curve.iter().map(|p| p.coverage).fold(0.0, f64::max),
        curve,
    })
}

/// Spec step 2: the first curve amount that reaches `target`, then bisection
/// against the point before it (against nothing, amount 0, when the very
/// first point already reaches it) until the amount is known to
/// [`AMOUNT_REL_TOL`] relative.
fn amount_for(
    model: &Model,
    path: &Path,
    role: Role,
    curve: &[CurvePoint],
    target: f64,
    ws: &mut crate::model::Workspace,
) -> Result<Option<AtTarget>, CompareError> {
    let Some(j) = curve.iter().position(|p| p.coverage >= target) else {
        return Ok(None);
    };
    let mut hi = curve[j].amount_mm3;
    let mut lo = if j == 0 { 0.0 } else { curve[j - 1].amount_mm3 };
    let mut hi_metrics = metrics_at(model, path, role, hi, ws)?;
    while hi - lo > AMOUNT_REL_TOL * hi {
        let mid = 0.5 * (lo + hi);
        let m = metrics_at(model, path, role, mid, ws)?;
        if m.coverage >= target {
            hi = mid;
            hi_metrics = m;
        } else {
            lo = mid;
        }
    }
    Ok(Some(AtTarget {
        amount_mm3: hi,
        below_mm3: lo,
        usable: hi_metrics.void <= VOID_MAX && hi_metrics.taboo <= TABOO_MAX,
        metrics: hi_metrics,
    }))
}
