//! What the spec allows but a production engineer most likely did not mean,
//! found before any evaluation: a gap or bead width that is implausible
//! for TIM (a gap given in µm, a bead wider than half the part), and a
//! tolerance band that no path can meet. They are warnings, not errors:
//! `docs/model.md §1` accepts these products.

use super::Model;

/// Largest plausible TIM gap, mm: bond lines are 0.02–2 mm.
pub const GAP_PLAUSIBLE_MAX_MM: f64 = 5.0;

/// A warning about the product, in the user's words.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// A gap over [`GAP_PLAUSIBLE_MAX_MM`].
    ImplausibleGap { gap_mm: f64 },
    /// A bead wider than half the domain's shorter side.
    ImplausibleBead {
        bead_width_mm: f64,
        half_side_mm: f64,
    },
    /// The amount sized for `gap_max` needs, at `gap_min`, more extra
    /// wetted area than the overflow area outside the taboo zones holds:
    /// no path can keep the taboo zones clean at the narrowest gap.
    UnmeetableBand {
        gap_min_mm: f64,
        gap_max_mm: f64,
        extra_area_mm2: f64,
        free_overflow_mm2: f64,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::ImplausibleGap { gap_mm } => write!(
                f,
                "the gap is {gap_mm} mm, more than {GAP_PLAUSIBLE_MAX_MM} mm: TIM bond lines are \
                 0.02–2 mm; gaps are in millimetres (was it given in µm?)"
            ),
            Warning::ImplausibleBead {
                bead_width_mm,
                half_side_mm,
            } => write!(
                f,
                "the bead is {bead_width_mm} mm wide, more than half the domain's shorter side \
                 ({half_side_mm} mm): one bead would cover most of the part"
            ),
            Warning::UnmeetableBand {
                gap_min_mm,
                gap_max_mm,
                extra_area_mm2,
                free_overflow_mm2,
            } => write!(
                f,
                "the tolerance band {gap_min_mm}–{gap_max_mm} mm cannot be met: the amount that \
                 fills the cooling surface at {gap_max_mm} mm needs {extra_area_mm2:.1} mm² more \
                 at {gap_min_mm} mm (A_cool · (gap_max/gap_min − 1)), but the overflow area \
                 outside the taboo zones is only {free_overflow_mm2:.1} mm², so no path keeps the \
                 taboo zones clean at the narrowest gap"
            ),
        }
    }
}

impl Model {
    /// The warnings about this model's product, most serious last.
    pub fn warnings(&self) -> Vec<Warning> {
        let process = &self.process;
        let grid = self.grid;
        let mut out = Vec::new();
        let widest_gap = process.design_gap_mm();
        if widest_gap > GAP_PLAUSIBLE_MAX_MM {
            out.push(Warning::ImplausibleGap { gap_mm: widest_gap });
        }
        let half_side_mm = (grid.nx as f64 * grid.cell).min(grid.ny as f64 * grid.cell) / 2.0;
        if process.bead_width_mm > half_side_mm {
            out.push(Warning::ImplausibleBead {
                bead_width_mm: process.bead_width_mm,
                half_side_mm,
            });
        }
        if let (Some(lo), Some(hi)) = (process.gap_min_mm, process.gap_max_mm) {
            let extra_area_mm2 = self.cooling_area_mm2 * (hi / lo - 1.0);
            // M_over includes the taboo zones (§1): what is left is free.
            let cell2 = grid.cell * grid.cell;
            let free_overflow_mm2: f64 = (self.masks.over.iter())
                .zip(&self.masks.tab)
                .map(|(over, tab)| (over - tab).max(0.0) * cell2)
                .sum();
            if free_overflow_mm2 < extra_area_mm2 {
                out.push(Warning::UnmeetableBand {
                    gap_min_mm: lo,
                    gap_max_mm: hi,
                    extra_area_mm2,
                    free_overflow_mm2,
                });
            }
        }
        out
    }
}
