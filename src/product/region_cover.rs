//! Coverage per named cooling region (`docs/cad.md`, "Reporting"): the
//! total coverage of docs/model.md §4 hides a pad left dry beside one
//! flooded; each region's own share tells them apart.

use super::raster::coverage;
use super::{Grid, Product};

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
}

/// Each cooling region's own mask, computed once per product.
pub struct RegionMasks {
    pub grid: Grid,
    regions: Vec<(String, Vec<f64>)>,
}

impl RegionMasks {
    pub fn new(product: &Product) -> RegionMasks {
        let grid = Grid::of(product);
        RegionMasks {
            grid,
            regions: product
                .cooling
                .iter()
                .map(|r| (r.display_name(), coverage(grid, std::slice::from_ref(r))))
                .collect(),
        }
    }

    /// Coverage of each region by `m_comp` (a checkpoint's compressed
    /// state, one value per grid cell).
    pub fn coverage(&self, m_comp: &[f64]) -> Vec<RegionCoverage> {
        let cell2 = self.grid.cell_area_mm2();
        self.regions
            .iter()
            .map(|(name, mask)| {
                let sum: f64 = mask.iter().sum();
                let covered: f64 = mask.iter().zip(m_comp).map(|(m, c)| m * c).sum();
                let uncovered_cells: Vec<usize> = mask
                    .iter()
                    .zip(m_comp)
                    .enumerate()
                    .filter(|(_, (m, c))| **m > 0.0 && **c == 0.0)
                    .map(|(i, _)| i)
                    .collect();
                let dry: f64 = uncovered_cells.iter().map(|&i| mask[i]).sum();
                RegionCoverage {
                    name: name.clone(),
                    area_mm2: sum * cell2,
                    coverage: if sum > 0.0 {
                        (covered / sum).min(1.0)
                    } else {
                        0.0
                    },
                    uncovered_mm2: dry * cell2,
                    uncovered_cells,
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
