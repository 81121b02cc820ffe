//! Coverage per named cooling region (`docs/cad.md`, "Reporting"): the
//! total coverage of docs/model.md §4 hides a pad left dry beside one
//! flooded; each region's own share tells them apart. The same share,
//! `cov_r`, is what a region's floor holds up (`docs/model.md §4.5`):
//! [`RegionMask::coverage`] is the one computation of it, so the model's
//! floors and every report read the same bits.

use super::raster::coverage;
use super::{Grid, Product, Region};

/// One cooling region's coverage at a checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionCoverage {
    /// `Region::display_name`: its name, or `cooling[i]`.
    pub name: String,
    /// The region's area on the grid, `Σ M_r · cell²` (mm²).
    pub area_mm2: f64,
    /// `Σ M_comp · M_r / Σ M_r`, in [0, 1].
    pub coverage: f64,
    /// Cells of the region (`M_r > 0`) left dry (`M_comp = 0`), flat indices.
    pub uncovered_cells: Vec<usize>,
    /// The region's area in those cells, `Σ M_r · cell²` over them (mm²).
    pub uncovered_mm2: f64,
    /// The region's floor, `min_coverage` (`docs/model.md §4.5`), if any.
    pub min_coverage: Option<f64>,
}

impl RegionCoverage {
    /// Whether the region has a floor and misses it.
    pub fn below_floor(&self) -> bool {
        self.min_coverage.is_some_and(|m| self.coverage < m)
    }
}

/// One region's own area-fraction mask `M_cool,r` (`docs/model.md §4.5`),
/// kept as its cells with a share (`M_r > 0`) in grid order: a pad is a
/// small part of the grid, and the model reads it at every evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionMask {
    /// `(flat index, M_r)`, ascending by index.
    cells: Vec<(usize, f64)>,
    /// `Σ M_r`.
    sum: f64,
}

impl RegionMask {
    /// The mask of `region` alone on `grid`.
    pub fn of(grid: Grid, region: &Region) -> RegionMask {
        RegionMask::from_dense(&coverage(grid, std::slice::from_ref(region)))
    }

    /// The cells of a dense mask that have a share.
    pub fn from_dense(mask: &[f64]) -> RegionMask {
        let cells: Vec<(usize, f64)> = mask
            .iter()
            .enumerate()
            .filter(|(_, m)| **m > 0.0)
            .map(|(i, m)| (i, *m))
            .collect();
        let sum = cells.iter().fold(0.0, |a, (_, m)| a + m);
        RegionMask { cells, sum }
    }

    /// The dense mask on a grid of `len` cells.
    pub fn to_dense(&self, len: usize) -> Vec<f64> {
        let mut mask = vec![0.0; len];
        for &(i, m) in &self.cells {
            mask[i] = m;
        }
        mask
    }

    /// `Σ M_r`, the region's area in cells.
    pub fn sum(&self) -> f64 {
        self.sum
    }

    /// `cov_r = Σ M_comp·M_r / Σ M_r`, capped at 1; 0 for a region with no
    /// cell on the grid. The cells are summed in grid order, so this is
    /// the same number as the sum over the whole grid.
    pub fn coverage(&self, m_comp: &[f64]) -> f64 {
        if self.sum <= 0.0 {
            return 0.0;
        }
        let covered = self.cells.iter().fold(0.0, |a, &(i, m)| a + m * m_comp[i]);
        (covered / self.sum).min(1.0)
    }

    /// The region's cells left dry (`M_comp = 0`) and its area in them (in cells).
    fn dry(&self, m_comp: &[f64]) -> (Vec<usize>, f64) {
        let dry: Vec<(usize, f64)> = self
            .cells
            .iter()
            .copied()
            .filter(|&(i, _)| m_comp[i] == 0.0)
            .collect();
        let area = dry.iter().fold(0.0, |a, (_, m)| a + m);
        (dry.into_iter().map(|(i, _)| i).collect(), area)
    }
}

/// A cooling region's floor as the model holds it (`docs/model.md §4.5`).
#[derive(Debug, Clone, PartialEq)]
pub struct Floor {
    /// The region's index in `Product::cooling`.
    pub region: usize,
    /// `m_r`, in (0, 1].
    pub min_coverage: f64,
    pub mask: RegionMask,
}

impl Floor {
    /// The floors of `product`'s cooling regions, in file order.
    pub fn of(grid: Grid, product: &Product) -> Vec<Floor> {
        product
            .cooling
            .iter()
            .enumerate()
            .filter_map(|(region, r)| {
                r.min_coverage.map(|min_coverage| Floor {
                    region,
                    min_coverage,
                    mask: RegionMask::of(grid, r),
                })
            })
            .collect()
    }
}

/// Each cooling region's own mask, computed once per product.
pub struct RegionMasks {
    pub grid: Grid,
    regions: Vec<(String, RegionMask, Option<f64>)>,
}

impl RegionMasks {
    pub fn new(product: &Product) -> RegionMasks {
        let grid = Grid::of(product);
        RegionMasks {
            grid,
            regions: product
                .cooling
                .iter()
                .map(|r| (r.display_name(), RegionMask::of(grid, r), r.min_coverage))
                .collect(),
        }
    }

    /// Coverage of each region by `m_comp` (a checkpoint's compressed
    /// state, one value per grid cell).
    pub fn coverage(&self, m_comp: &[f64]) -> Vec<RegionCoverage> {
        let cell2 = self.grid.cell_area_mm2();
        self.regions
            .iter()
            .map(|(name, mask, min_coverage)| {
                let (uncovered_cells, dry) = mask.dry(m_comp);
                RegionCoverage {
                    name: name.clone(),
                    area_mm2: mask.sum() * cell2,
                    coverage: mask.coverage(m_comp),
                    uncovered_mm2: dry * cell2,
                    uncovered_cells,
                    min_coverage: *min_coverage,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_pad_counts_its_own_cells() {
        let text = "name = \"t\"\n[domain]\nwidth = 4.0\nheight = 1.0\ncell = 1.0\n\
                    [process]\ngap = 0.5\nbead_width = 1.0\n\
                    [[cooling]]\nname = \"left\"\nouter = [[0, 0], [2, 0], [2, 1], [0, 1]]\n\
                    [[cooling]]\nouter = [[2.5, 0], [4, 0], [4, 1], [2.5, 1]]\n";
        let product = Product::from_toml_str(text, "t.toml").unwrap();
        let masks = RegionMasks::new(&product);
        // Left pad fully wet; right pad: half of the half cell, none of the other.
        let got = masks.coverage(&[1.0, 1.0, 0.5, 0.0]);
        assert_eq!(got[0].name, "left");
        assert_eq!(got[0].coverage, 1.0);
        assert_eq!(got[0].area_mm2, 2.0);
        assert!(got[0].uncovered_cells.is_empty());
        assert_eq!(got[0].uncovered_mm2, 0.0);
        assert_eq!(got[1].name, "cooling[1]");
        assert_eq!(got[1].area_mm2, 1.5);
        assert!((got[1].coverage - 0.25 / 1.5).abs() < 1e-15);
        assert_eq!(got[1].uncovered_cells, vec![3]);
        assert_eq!(got[1].uncovered_mm2, 1.0);
    }
}
