//! The objective's terms (`docs/model.md §4`) and the reported metrics (§5).
//! Everything that depends only on the product (distance-transform weights)
//! is computed once in [`Weights::new`].

use super::edt::edt;
use crate::product::{Floor, Masks, ObjectiveConfig, Weighting};

/// Per-cell weights of the S-area and S-init strategies.
#[derive(Debug, Clone)]
pub struct Weights {
    /// S-area weights `W_cool`, `W_over`, `W_tab` (only when `f_area ≠ con`).
    pub area: Option<[Vec<f64>; 3]>,
    /// `Σ W_cool` of S-area.
    pub area_cool_sum: f64,
    /// S-init weights on non-cooling cells and their sum.
    pub init: Vec<f64>,
    pub init_sum: f64,
}

impl Weights {
    pub fn new(masks: &Masks, config: &ObjectiveConfig) -> Weights {
        let grid = masks.grid;
        let area = (config.f_area != Weighting::Con).then(|| {
            // S-area (§4.1): W_t = f_area(min(EDT(M_t), dmax)/dmax), dmax = max EDT(M_cool).
            let d_cool = edt(&masks.cool, grid);
            let dmax = d_cool.iter().cloned().fold(0.0, f64::max);
            let weigh = |m: &[f64]| -> Vec<f64> {
                let d = edt(m, grid);
                (0..m.len())
                    .map(|c| {
                        if m[c] > 0.0 && dmax > 0.0 {
                            config.f_area.apply(d[c].min(dmax) / dmax)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            };
            [weigh(&masks.cool), weigh(&masks.over), weigh(&masks.tab)]
        });
        let area_cool_sum = area.as_ref().map(|w| w[0].iter().sum()).unwrap_or(0.0);
        // S-init (§4.2): dmax is half the grid, fixed.
        let dmax = grid.nx.min(grid.ny) as f64 / 2.0;
        let d_over = edt(&masks.over, grid);
        let init: Vec<f64> = (0..masks.over.len())
            .map(|c| {
                if masks.over[c] > 0.0 {
                    config.f_init.apply(d_over[c].min(dmax) / dmax)
                } else {
                    0.0
                }
            })
            .collect();
        let init_sum = init.iter().sum();
        Weights {
            area,
            area_cool_sum,
            init,
            init_sum,
        }
    }
}

/// `w_floor` of `docs/model.md §4.5`, fixed: a region one point short of
/// its floor costs 1, as much as the whole overflow term at its cap.
pub const W_FLOOR: f64 = 100.0;

/// The unweighted terms of the objective (spec §4), the coverage terms
/// summed over the checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Terms {
    pub comp_cool: f64,
    pub comp_over: f64,
    pub comp_tab: f64,
    pub init_over: f64,
    pub void_area_init: f64,
    pub void_area_med: f64,
    pub void_bin_init: f64,
    pub void_bin_med: f64,
    /// `Σ_r max(0, m_r − cov_r)` of §4.5, unweighted; `None` for a product
    /// without floors, whose `L` (and JSON) is then as it was before them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<f64>,
}

impl Terms {
    /// Every term with its name (the names of `evaluate --json`).
    pub fn entries(&self) -> [(&'static str, f64); 8] {
        [
            ("comp_cool", self.comp_cool),
            ("comp_over", self.comp_over),
            ("comp_tab", self.comp_tab),
            ("init_over", self.init_over),
            ("void_area_init", self.void_area_init),
            ("void_area_med", self.void_area_med),
            ("void_bin_init", self.void_bin_init),
            ("void_bin_med", self.void_bin_med),
        ]
    }

    /// The total `L` of spec §4.4, plus `L_floor = w_floor · floor` (§4.5)
    /// when the product has floors.
    pub fn objective(&self, c: &ObjectiveConfig) -> f64 {
        let l = c.w_comp_cool * self.comp_cool
            + c.w_comp_over * self.comp_over
            + c.w_comp_tab * self.comp_tab
            + c.w_init_over * self.init_over
            + c.w_void_bin * (self.void_bin_init + self.void_bin_med)
            + c.w_void_area * (self.void_area_init + self.void_area_med);
        match self.floor {
            Some(floor) => l + W_FLOOR * floor,
            None => l,
        }
    }
}

/// `(L_cool, L_over, L_tab)` at one checkpoint (§4.1). `lost_cells` is
/// `n_lost = lost_h / (h · cell²)`: the cells that the material which has
/// left the grid by this checkpoint would wet beyond it. Since version 2 it
/// is overflow, the farthest there is (weight `f_area(1)` in S-area), so
/// paste pushed off the grid is never free.
pub fn coverage_terms(
    m_comp: &[f64],
    lost_cells: f64,
    masks: &Masks,
    weights: &Weights,
    config: &ObjectiveConfig,
) -> [f64; 3] {
    match &weights.area {
        None => {
            // S-con: cover_t = min(Σ M_comp·M_t / Σ M_cool, 1), and
            // cover_over also counts n_lost.
            let (mut cool, mut over, mut tab, mut total) = (0.0, 0.0, 0.0, 0.0);
            for c in 0..m_comp.len() {
                cool += m_comp[c] * masks.cool[c];
                over += m_comp[c] * masks.over[c];
                tab += m_comp[c] * masks.tab[c];
                total += masks.cool[c];
            }
            let cover = |x: f64| (x / total).min(1.0);
            let f = config.f_con;
            [
                f.apply(1.0 - cover(cool)),
                f.apply(cover(over + lost_cells)),
                f.apply(cover(tab)),
            ]
        }
        Some([w_cool, w_over, w_tab]) => {
            // S-area: cover_t = clamp(Σ [M_comp > 0]·W_t / Σ W_cool, 0, 1),
            // and cover_over also counts n_lost cells of weight f_area(1).
            let (mut cool, mut over, mut tab) = (0.0, 0.0, 0.0);
            for c in 0..m_comp.len() {
                if m_comp[c] > 0.0 {
                    cool += w_cool[c];
                    over += w_over[c];
                    tab += w_tab[c];
                }
            }
            let cover = |x: f64| (x / weights.area_cool_sum).clamp(0.0, 1.0);
            let lost = lost_cells * config.f_area.apply(1.0);
            [1.0 - cover(cool), cover(over + lost), cover(tab)]
        }
    }
}

/// The floors' part of §4.5 at the widest checkpoint's `m_comp`:
/// `(Σ_r max(0, m_r − cov_r), regions with cov_r < m_r)`.
pub fn floor_shortfall(m_comp: &[f64], floors: &[Floor]) -> (f64, usize) {
    let (mut shortfall, mut missed) = (0.0, 0);
    for f in floors {
        let cov = f.mask.coverage(m_comp);
        if cov < f.min_coverage {
            shortfall += f.min_coverage - cov;
            missed += 1;
        }
    }
    (shortfall, missed)
}

/// `L_init,over` (§4.2): the weighted share of non-cooling cells that the
/// initial deposit touches.
pub fn initial_overflow(v0: &[f64], weights: &Weights) -> f64 {
    if weights.init_sum == 0.0 {
        return 0.0;
    }
    let touched: f64 = v0
        .iter()
        .zip(&weights.init)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, w)| w)
        .sum();
    touched / weights.init_sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::product::Product;

    #[test]
    fn floor_shortfall_by_hand() {
        // docs/model.md §4.5 on four 1 mm cells: "left" covers cells 0–1,
        // floor 0.9; the other covers half of cell 2 and all of cell 3,
        // floor 0.5.
        let text = "name = \"t\"\n[domain]\nwidth = 4.0\nheight = 1.0\ncell = 1.0\n\
                    [process]\ngap = 0.5\nbead_width = 1.0\n\
                    [[cooling]]\nname = \"left\"\nouter = [[0, 0], [2, 0], [2, 1], [0, 1]]\n\
                    min_coverage = 0.9\n\
                    [[cooling]]\nouter = [[2.5, 0], [4, 0], [4, 1], [2.5, 1]]\nmin_coverage = 0.5\n";
        let product = Product::from_toml_str(text, "t.toml").unwrap();
        let masks = Masks::new(&product);
        // Left fully wet (cov 1, nothing short); right: 0.5 of its half
        // cell, nothing of the other: cov = 0.25 / 1.5 = 1/6, short by 1/3.
        let (shortfall, missed) = floor_shortfall(&[1.0, 1.0, 0.5, 0.0], &masks.floors);
        assert!(
            (shortfall - (0.5 - 0.25 / 1.5)).abs() < 1e-15,
            "{shortfall}"
        );
        assert_eq!(missed, 1);
        let terms = Terms {
            floor: Some(shortfall),
            ..Terms::default()
        };
        let l = terms.objective(&ObjectiveConfig::default());
        assert!((l - 100.0 / 3.0).abs() < 1e-12, "{l}");
        // Both met: nothing short, nothing missed.
        assert_eq!(
            floor_shortfall(&[1.0, 1.0, 1.0, 0.5], &masks.floors),
            (0.0, 0)
        );
    }
}
