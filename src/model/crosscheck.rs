//! The cross-check of a path (`spec/hele-shaw.md`, "What the project offers
//! with it"): the heuristic and the Hele-Shaw squeeze of the same deposit,
//! compared at every checkpoint, and a verdict an engineer can act on.

use super::{Evaluation, Workspace};

/// IoU of the wetted cells at or above which the models agree (spec).
pub const AGREE_IOU: f64 = 0.95;
/// Largest coverage or taboo difference (a share) at which they agree.
pub const AGREE_POINTS: f64 = 0.01;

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
    /// True when every checkpoint's IoU is at least [`AGREE_IOU`] and
    /// coverage and taboo differ by at most [`AGREE_POINTS`].
    pub agree: bool,
    /// What differs, in words (empty when they agree).
    pub differences: Vec<String>,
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
        let mut differences = Vec::new();
        for cp in &checkpoints {
            if cp.iou < AGREE_IOU {
                differences.push(format!(
                    "wetted area at {} mm: IoU {:.3} < {AGREE_IOU}",
                    cp.gap_mm, cp.iou
                ));
            }
        }
        let (a, b) = (&heuristic.metrics, &hele_shaw.metrics);
        for (name, x, y) in [
            ("coverage", a.coverage, b.coverage),
            ("taboo", a.taboo, b.taboo),
        ] {
            if (x - y).abs() > AGREE_POINTS {
                differences.push(format!(
                    "{name}: {:.2} % (heuristic) against {:.2} % (Hele-Shaw), more than {} point apart",
                    100.0 * x,
                    100.0 * y,
                    100.0 * AGREE_POINTS
                ));
            }
        }
        Crosscheck {
            agree: differences.is_empty(),
            checkpoints,
            differences,
        }
    }

    /// The lowest IoU over the checkpoints.
    pub fn min_iou(&self) -> f64 {
        self.checkpoints.iter().map(|c| c.iou).fold(1.0, f64::min)
    }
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
