//! The cross-check of a path (`docs/hele-shaw.md`, "What the project offers
//! with it"): the heuristic and the Hele-Shaw squeeze of the same deposit,
//! compared at every checkpoint, and a verdict an engineer can act on.
//!
//! The verdict extends the spec's rule (IoU, coverage, taboo) with voids
//! and the objective: the same wetted area can hide a void that one model
//! seals and the other does not (sample D's expert serpentine: IoU 0.989,
//! objectives 43.5 against 17.7), and the objective is what the optimizer
//! acts on. The extension is proposed for `docs/hele-shaw.md` in the
//! issue-19 note.

use super::{Evaluation, Model, ModelOptions, NotSettled, Routing, Workspace};
use crate::path::Path;

/// IoU of the wetted cells at or above which the models agree (spec).
pub const AGREE_IOU: f64 = 0.95;
/// Largest coverage, taboo or void difference (a share) at which they
/// agree (the spec's 1 point, applied to voids too).
pub const AGREE_POINTS: f64 = 0.01;
/// Largest objective difference, as a share of the larger objective, at
/// which they agree. Expert serpentines and lines, where the models agree
/// on every other count, differ by at most 4 % (samples A–E).
pub const AGREE_OBJECTIVE: f64 = 0.10;

/// How the two squezes compare at one checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CheckpointAgreement {
    pub gap_mm: f64,
    /// Intersection over union of the wetted cells (`M_comp ≥ 0.5`).
    pub iou: f64,
    /// Mean `|ΔM_comp|` over the grid.
    pub mean_abs_dm: f64,
}

/// The comparison of one path under both models.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Crosscheck {
    pub checkpoints: Vec<CheckpointAgreement>,
    /// True when every checkpoint's IoU is at least [`AGREE_IOU`],
    /// coverage, taboo and voids differ by at most [`AGREE_POINTS`] and the
    /// objectives by at most [`AGREE_OBJECTIVE`].
    pub agree: bool,
    /// What differs, in words (empty when they agree).
    pub differences: Vec<String>,
    /// What differs, by name (`wetted area`, `coverage`, `taboo`, `voids`,
    /// `objective`), each once, in that order.
    pub differ_in: Vec<&'static str>,
}

impl Crosscheck {
    /// Compares the heuristic's evaluation (`heuristic`, its grids in
    /// `h_ws`) with the Hele-Shaw one of the same path and amount.
    pub fn new(
        heuristic: &Evaluation,
        h_ws: &Workspace,
        hele_shaw: &Evaluation,
        s_ws: &Workspace,
    ) -> Crosscheck {
        let checkpoints: Vec<CheckpointAgreement> = h_ws
            .squeeze
            .checkpoints
            .iter()
            .zip(&s_ws.squeeze.checkpoints)
            .map(|(a, b)| CheckpointAgreement {
                gap_mm: a.gap_mm,
                iou: wetted_iou(&a.m_comp, &b.m_comp),
                mean_abs_dm: a
                    .m_comp
                    .iter()
                    .zip(&b.m_comp)
                    .map(|(x, y)| (x - y).abs())
                    .sum::<f64>()
                    / a.m_comp.len().max(1) as f64,
            })
            .collect();
        Crosscheck::judge(checkpoints, heuristic, hele_shaw)
    }

    /// The verdict on the checkpoints' agreement and both evaluations.
    fn judge(
        checkpoints: Vec<CheckpointAgreement>,
        heuristic: &Evaluation,
        hele_shaw: &Evaluation,
    ) -> Crosscheck {
        let (mut differences, mut differ_in) = (Vec::new(), Vec::new());
        let mut differ = |name: &'static str, text: String| {
            differences.push(text);
            if !differ_in.contains(&name) {
                differ_in.push(name);
            }
        };
        for cp in &checkpoints {
            if cp.iou < AGREE_IOU {
                differ(
                    "wetted area",
                    format!(
                        "wetted area at {} mm: IoU {:.3} < {AGREE_IOU}",
                        cp.gap_mm, cp.iou
                    ),
                );
            }
        }
        let (a, b) = (&heuristic.metrics, &hele_shaw.metrics);
        for (name, x, y) in [
            ("coverage", a.coverage, b.coverage),
            ("taboo", a.taboo, b.taboo),
            ("voids", a.void, b.void),
        ] {
            if (x - y).abs() > AGREE_POINTS {
                differ(
                    name,
                    format!(
                        "{name}: {:.2} % (heuristic) against {:.2} % (Hele-Shaw), more than {} point apart",
                        100.0 * x,
                        100.0 * y,
                        100.0 * AGREE_POINTS
                    ),
                );
            }
        }
        let (x, y) = (heuristic.objective, hele_shaw.objective);
        if objectives_differ(x, y) {
            differ(
                "objective",
                format!(
                    "objective: {x:.4} (heuristic) against {y:.4} (Hele-Shaw), more than {} % apart",
                    100.0 * AGREE_OBJECTIVE
                ),
            );
        }
        Crosscheck {
            agree: differences.is_empty(),
            checkpoints,
            differences,
            differ_in,
        }
    }

    /// The lowest IoU over the checkpoints.
    pub fn min_iou(&self) -> f64 {
        self.checkpoints.iter().map(|c| c.iou).fold(1.0, f64::min)
    }
}

/// Whether two objectives are more than [`AGREE_OBJECTIVE`] of the larger
/// apart (two zeros agree).
fn objectives_differ(x: f64, y: f64) -> bool {
    (x - y).abs() > AGREE_OBJECTIVE * x.abs().max(y.abs())
}

/// One path evaluated under both models, with their grids.
#[derive(Debug, Clone)]
pub struct Both {
    /// The heuristic's and the Hele-Shaw model's buffers, holding the
    /// evaluation's grids.
    pub h_ws: Workspace,
    pub s_ws: Workspace,
    pub h: Evaluation,
    pub s: Evaluation,
    pub check: Crosscheck,
}

impl Both {
    /// `path` (its own amount, or the default) under `heuristic` and under
    /// `hele_shaw`, two models of the same masks and objective (see
    /// [`hele_shaw_of`]).
    pub fn evaluate(heuristic: &Model, hele_shaw: &Model, path: &Path) -> Result<Both, NotSettled> {
        let (mut h_ws, mut s_ws) = (heuristic.workspace(), hele_shaw.workspace());
        let h = heuristic.evaluate(path, &mut h_ws)?;
        let s = hele_shaw.evaluate(path, &mut s_ws)?;
        let check = Crosscheck::new(&h, &h_ws, &s, &s_ws);
        Ok(Both {
            h_ws,
            s_ws,
            h,
            s,
            check,
        })
    }
}

/// The Hele-Shaw model of the same masks, process, objective and
/// discretisation as `model`.
pub fn hele_shaw_of(model: &Model) -> Model {
    let options = ModelOptions {
        routing: Routing::HeleShaw,
        ..model.options
    };
    Model::from_masks(model.masks.clone(), model.process, model.objective, options)
}

/// IoU of `M ≥ 0.5` in `a` and in `b` (1 when neither wets a cell).
pub fn wetted_iou(a: &[f64], b: &[f64]) -> f64 {
    let (mut both, mut either) = (0usize, 0usize);
    for (x, y) in a.iter().zip(b) {
        let (p, q) = (*x >= 0.5, *y >= 0.5);
        both += (p && q) as usize;
        either += (p || q) as usize;
    }
    if either == 0 {
        1.0
    } else {
        both as f64 / either as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Metrics, Terms};

    fn evaluation(objective: f64, coverage: f64, void: f64) -> Evaluation {
        Evaluation {
            objective,
            metrics: Metrics {
                coverage,
                taboo: 0.0,
                void,
                void_init: 0.0,
                void_med: void,
                overflow_ratio: None,
                converged: true,
                amount_mm3: 1.0,
                lost_mm3: 0.0,
                floors_missed: 0,
            },
            terms: Terms::default(),
            initial_void_area_mm2: 0.0,
            sealed_cells: 0,
        }
    }

    fn at(iou: f64) -> Vec<CheckpointAgreement> {
        vec![CheckpointAgreement {
            gap_mm: 0.5,
            iou,
            mean_abs_dm: 0.0,
        }]
    }

    #[test]
    fn the_verdict_names_each_count_that_differs_beyond_its_tolerance() {
        let a = evaluation(1.0, 0.90, 0.0);
        let agree = Crosscheck::judge(at(0.96), &a, &evaluation(1.09, 0.905, 0.009));
        assert!(agree.agree && agree.differences.is_empty(), "{agree:?}");
        // Sample D's serpentine: the same wetted area and coverage, a void
        // sealed under one model only, and objectives far apart.
        let d = Crosscheck::judge(
            at(0.989),
            &evaluation(43.46, 0.8368, 0.226),
            &evaluation(17.72, 0.8368, 0.0),
        );
        assert!(!d.agree);
        assert_eq!(d.differ_in, ["voids", "objective"]);
        let all = Crosscheck::judge(at(0.90), &a, &evaluation(0.5, 0.85, 0.02));
        assert_eq!(
            all.differ_in,
            ["wetted area", "coverage", "voids", "objective"]
        );
        assert_eq!(all.differences.len(), 4);
        // Two zero objectives agree.
        let zero = Crosscheck::judge(
            at(1.0),
            &evaluation(0.0, 1.0, 0.0),
            &evaluation(0.0, 1.0, 0.0),
        );
        assert!(zero.agree);
    }
}
