//! Grid masks by exact polygon clipping (`docs/model.md §1`).
//!
//! Each ring is clipped against every cell square it may touch
//! (Sutherland–Hodgman against a convex box, `clip`). The clipped ring may carry
//! degenerate bridge edges where a concave ring leaves and re-enters the
//! box, but those cancel in the shoelace sum, so its signed area is exactly
//! the area of ring ∩ box: CCW outer rings add, CW holes subtract.

use super::clip::{Bands, Side, clip_band, signed_area_about};
use super::geometry::ring_bounds;
use super::region_cover::{Floor, RegionMask};
use super::{Domain, Product, Region};
use crate::geom::Point;

/// Fractions this close to 0 or 1 are snapped to exactly 0 or 1 (spec §1,
/// fixed), so that rounding never makes an interior cell partly outside.
pub const SNAP_TOL: f64 = 1e-9;

/// Slack in `ceil(width/cell)` so that 40/0.8 gives 50 cells, not 51.
const CEIL_SLACK: f64 = 1e-9;

/// The model grid: `nx × ny` square cells of edge `cell` mm, row-major,
/// `iy` outer, cell `(ix, iy)` covering `[ix·cell, (ix+1)·cell] × [iy·cell, (iy+1)·cell]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub cell: f64,
}

/// Area fractions per cell: cooling, taboo and non-cooling (`1 − cool`).
#[derive(Debug, Clone, PartialEq)]
pub struct Masks {
    pub grid: Grid,
    pub cool: Vec<f64>,
    pub tab: Vec<f64>,
    pub over: Vec<f64>,
    /// Vent cells (`docs/model.md §1`, Vents): where a vent's own area
    /// fraction is at least 0.5; they let air out as the sink ring does.
    /// All false without vents.
    pub vent: Vec<bool>,
    /// The cooling regions' floors (`docs/model.md §4.5`), each with the
    /// region's own mask; empty for a product without floors.
    pub floors: Vec<Floor>,
}

fn cells_along(length_mm: f64, cell_mm: f64) -> usize {
    ((length_mm / cell_mm - CEIL_SLACK).ceil() as usize).max(1)
}

impl Grid {
    /// Spec §1: `nx = ceil(width/cell)`, `ny = ceil(height/cell)`, with slack.
    pub fn new(domain: &Domain) -> Grid {
        Grid {
            nx: cells_along(domain.width, domain.cell),
            ny: cells_along(domain.height, domain.cell),
            cell: domain.cell,
        }
    }

    pub fn of(product: &Product) -> Grid {
        Grid::new(&product.domain)
    }

    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of cell `(ix, iy)`.
    pub fn index(&self, ix: usize, iy: usize) -> usize {
        iy * self.nx + ix
    }

    /// Area of one cell, mm².
    pub fn cell_area_mm2(&self) -> f64 {
        self.cell * self.cell
    }
}

impl Masks {
    pub fn new(product: &Product) -> Masks {
        let grid = Grid::of(product);
        let cool = coverage(grid, &product.cooling);
        let tab = coverage(grid, &product.taboo);
        Masks {
            vent: vent_cells(grid, product),
            floors: Floor::of(grid, product),
            ..Masks::of(grid, cool, tab)
        }
    }

    /// Whether any cell is a vent.
    pub fn has_vents(&self) -> bool {
        self.vent.iter().any(|&v| v)
    }

    /// The masks of `grid` with these cooling and taboo fractions; the
    /// non-cooling fraction is `1 − cool` (spec §1).
    fn of(grid: Grid, cool: Vec<f64>, tab: Vec<f64>) -> Masks {
        let over = cool.iter().map(|c| 1.0 - c).collect();
        Masks {
            grid,
            vent: vec![false; cool.len()],
            floors: Vec::new(),
            cool,
            tab,
            over,
        }
    }

    /// The masks of a grid of cells `factor` times as wide, each the mean
    /// of the `factor × factor` cells it covers (exact area fractions: the
    /// cells nest). Cells past this grid's edge count as non-cooling, as
    /// what lies past a grid's far edge does (spec §1).
    pub fn coarsened(&self, factor: usize) -> Masks {
        let f = factor.max(1);
        let g = self.grid;
        let grid = Grid {
            nx: g.nx.div_ceil(f),
            ny: g.ny.div_ceil(f),
            cell: g.cell * f as f64,
        };
        let mean = |fine: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; grid.len()];
            for iy in 0..g.ny {
                for ix in 0..g.nx {
                    out[grid.index(ix / f, iy / f)] += fine[g.index(ix, iy)];
                }
            }
            let n = (f * f) as f64;
            out.into_iter().map(|a| snap(a / n)).collect()
        };
        // A coarse cell vents where any of its cells does: the coarse
        // model only ranks candidates of a first phase.
        let mut vent = vec![false; grid.len()];
        for iy in 0..g.ny {
            for ix in 0..g.nx {
                vent[grid.index(ix / f, iy / f)] |= self.vent[g.index(ix, iy)];
            }
        }
        // A floor's mask is coarsened as the cooling mask is.
        let floors = self
            .floors
            .iter()
            .map(|f| Floor {
                mask: RegionMask::from_dense(&mean(&f.mask.to_dense(g.len()))),
                ..f.clone()
            })
            .collect();
        Masks {
            vent,
            floors,
            ..Masks::of(grid, mean(&self.cool), mean(&self.tab))
        }
    }

    /// `A_cool = Σ M_cool · cell²` (spec §1), mm².
    pub fn cooling_area_mm2(&self) -> f64 {
        self.cool.iter().sum::<f64>() * self.grid.cell_area_mm2()
    }
}

/// The vent cells of `product` (`docs/model.md §1`, Vents): for each vent
/// (a taboo zone with `vent = true`, each hole of a cooling region with
/// `vent_holes = true`), the cells where its own area fraction is ≥ 0.5.
pub fn vent_cells(grid: Grid, product: &Product) -> Vec<bool> {
    let mut vent = vec![false; grid.len()];
    let mut mark = |ring: &[crate::geom::Point]| {
        let mut area_mm2 = vec![0.0; grid.len()];
        add_ring_area(grid, ring, &mut area_mm2);
        let cell_area = grid.cell_area_mm2();
        for (v, a) in vent.iter_mut().zip(area_mm2) {
            *v |= snap(a / cell_area) >= 0.5;
        }
    };
    for zone in product.taboo.iter().filter(|z| z.vent) {
        mark(&zone.outer);
    }
    for region in product.cooling.iter().filter(|r| r.vent) {
        for hole in &region.holes {
            // Holes are stored clockwise (they subtract area); the hole's
            // own area is that of the ring turned round.
            let own: Vec<_> = hole.iter().rev().copied().collect();
            mark(&own);
        }
    }
    vent
}

/// Area fraction of each cell covered by `regions` (which do not overlap,
/// so their areas add), snapped and clamped to `[0, 1]`.
pub fn coverage(grid: Grid, regions: &[Region]) -> Vec<f64> {
    let mut area_mm2 = vec![0.0; grid.len()];
    for region in regions {
        for ring in std::iter::once(&region.outer).chain(&region.holes) {
            add_ring_area(grid, ring, &mut area_mm2);
        }
    }
    let cell_area = grid.cell_area_mm2();
    area_mm2.into_iter().map(|a| snap(a / cell_area)).collect()
}

/// Spec §1: within `SNAP_TOL` of 0 or 1 is exactly 0 or 1; then `[0, 1]`.
pub fn snap(fraction: f64) -> f64 {
    if fraction.abs() <= SNAP_TOL {
        0.0
    } else if (fraction - 1.0).abs() <= SNAP_TOL {
        1.0
    } else {
        fraction.clamp(0.0, 1.0)
    }
}

/// Adds the signed area of `ring ∩ cell` to every cell of the ring's
/// bounding box. Each row's strip is cut from the ring's edges that reach
/// the row, then each cell from the strip's edges that reach its column
/// (`clip::clip_band`), so a long outline is not clipped whole per cell.
fn add_ring_area(grid: Grid, ring: &[Point], area_mm2: &mut [f64]) {
    let [_, ymin, _, ymax] = ring_bounds(ring);
    let Some((iy0, iy1)) = cell_span(ymin, ymax, grid.cell, grid.ny) else {
        return;
    };
    let (mut rows, mut columns) = (Bands::default(), Bands::default());
    rows.build(ring, 1, grid.cell, iy0, iy1);
    let mut strip = Vec::with_capacity(ring.len() + 8);
    let mut piece = Vec::with_capacity(ring.len() + 8);
    for iy in iy0..=iy1 {
        let (y0, y1) = (iy as f64 * grid.cell, (iy + 1) as f64 * grid.cell);
        clip_band(
            ring,
            rows.of(iy),
            Side::Above(y0),
            Side::Below(y1),
            &mut strip,
        );
        if strip.len() < 3 {
            continue;
        }
        let [xmin, _, xmax, _] = ring_bounds(&strip);
        let Some((ix0, ix1)) = cell_span(xmin, xmax, grid.cell, grid.nx) else {
            continue;
        };
        columns.build(&strip, 0, grid.cell, ix0, ix1);
        for ix in ix0..=ix1 {
            let (x0, x1) = (ix as f64 * grid.cell, (ix + 1) as f64 * grid.cell);
            clip_band(
                &strip,
                columns.of(ix),
                Side::Right(x0),
                Side::Left(x1),
                &mut piece,
            );
            if piece.len() >= 3 {
                area_mm2[grid.index(ix, iy)] += signed_area_about(&piece, [x0, y0]);
            }
        }
    }
}

/// Cells `first..=last` along one axis that `[lo, hi]` may touch.
fn cell_span(lo: f64, hi: f64, cell: f64, n: usize) -> Option<(usize, usize)> {
    let first = (lo / cell).floor().max(0.0);
    let last = ((hi / cell).floor()).min(n as f64 - 1.0);
    (first <= last).then_some((first as usize, last as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Averaging nested cells is clipping at the coarser cell: the masks
    /// of a product at cell 1 coarsened by 2 are those of the same product
    /// at cell 2 (circles, holes, taboo), to rounding; by 3, which does not
    /// divide the grid, every area is kept.
    #[test]
    fn coarsened_masks_are_the_masks_of_the_wider_cells() {
        let text = |cell: f64| {
            format!(
                "name = \"t\"\n[domain]\nwidth = 40.0\nheight = 30.0\ncell = {cell:?}\n\
                 [process]\ngap = 0.5\nbead_width = 2.0\n\
                 [[cooling]]\nouter = [[5.3, 4.1], [35.2, 4.1], [35.2, 26.7], [5.3, 26.7]]\n\
                 holes = [[[15.5, 12.2], [22.9, 12.2], [22.9, 18.4], [15.5, 18.4]]]\n\
                 [[taboo]]\ncircle = {{ center = [38.0, 2.0], radius = 1.7 }}\n"
            )
        };
        let at = |cell: f64| Masks::new(&Product::from_toml_str(&text(cell), "t.toml").unwrap());
        let (fine, wide) = (at(1.0), at(2.0));
        let coarse = fine.coarsened(2);
        assert_eq!(coarse.grid, wide.grid);
        for (a, b) in [
            (&coarse.cool, &wide.cool),
            (&coarse.tab, &wide.tab),
            (&coarse.over, &wide.over),
        ] {
            for (c, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                assert!((x - y).abs() < 1e-12, "cell {c}: {x} against {y}");
            }
        }
        assert!((coarse.cooling_area_mm2() - fine.cooling_area_mm2()).abs() < 1e-9);
        // 40 cells by 3: the last column holds the grid's last one (the
        // taboo circle reaches into it) and two past the grid's edge.
        let odd = fine.coarsened(3);
        assert_eq!((odd.grid.nx, odd.grid.ny), (14, 10));
        let area = |m: &Masks, of: &[f64]| of.iter().sum::<f64>() * m.grid.cell_area_mm2();
        assert!((area(&odd, &odd.tab) - area(&fine, &fine.tab)).abs() < 1e-9);
        assert!((0..10).any(|iy| odd.tab[odd.grid.index(13, iy)] > 0.0));
    }

    /// A product of the given domain and cooling tables (TOML), no taboo.
    fn product(domain: &str, cooling: &[&str]) -> Product {
        let mut text =
            format!("name = \"t\"\n[domain]\n{domain}\n[process]\ngap = 0.5\nbead_width = 2.0\n");
        for outer in cooling {
            text += &format!("[[cooling]]\n{outer}\n");
        }
        Product::from_toml_str(&text, "test.toml").unwrap()
    }

    /// The masks' first form: each row's strip clipped from the whole ring,
    /// each cell from the whole strip (`clip` four times per cell).
    fn whole_ring_areas(grid: Grid, ring: &[Point]) -> Vec<f64> {
        use crate::product::clip::clip;
        let mut area = vec![0.0; grid.len()];
        let [_, ymin, _, ymax] = ring_bounds(ring);
        let Some((iy0, iy1)) = cell_span(ymin, ymax, grid.cell, grid.ny) else {
            return area;
        };
        let (mut strip, mut scratch, mut piece) = (Vec::new(), Vec::new(), Vec::new());
        for iy in iy0..=iy1 {
            let (y0, y1) = (iy as f64 * grid.cell, (iy + 1) as f64 * grid.cell);
            clip(ring, &mut scratch, Side::Above(y0));
            clip(&scratch, &mut strip, Side::Below(y1));
            if strip.len() < 3 {
                continue;
            }
            let [xmin, _, xmax, _] = ring_bounds(&strip);
            let Some((ix0, ix1)) = cell_span(xmin, xmax, grid.cell, grid.nx) else {
                continue;
            };
            for ix in ix0..=ix1 {
                let (x0, x1) = (ix as f64 * grid.cell, (ix + 1) as f64 * grid.cell);
                clip(&strip, &mut scratch, Side::Right(x0));
                clip(&scratch, &mut piece, Side::Left(x1));
                if piece.len() >= 3 {
                    area[grid.index(ix, iy)] += signed_area_about(&piece, [x0, y0]);
                }
            }
        }
        area
    }

    #[test]
    fn band_sweep_gives_the_whole_ring_clips_areas_to_the_bit() {
        // Wavy stars (concave, some vertices on grid lines, some past the
        // grid), both orientations, on grids of several cells.
        let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..60 {
            let cell = [1.0, 0.37, 0.5, 0.8, 2.0][case % 5];
            let grid = Grid {
                nx: 23,
                ny: 17,
                cell,
            };
            let n = 3 + (next() * 400.0) as usize;
            let (cx, cy) = (next() * 23.0 * cell, next() * 17.0 * cell);
            let r0 = (1.0 + next() * 10.0) * cell;
            let waves = 1.0 + (next() * 12.0).floor();
            let mut ring: Vec<Point> = (0..n)
                .map(|k| {
                    let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    let r = r0 * (1.0 + 0.4 * (waves * a).sin() * next());
                    let mut p = [cx + r * a.cos(), cy + r * a.sin()];
                    if next() < 0.2 {
                        p[k % 2] = (p[k % 2] / cell).round() * cell;
                    }
                    p
                })
                .collect();
            if case % 2 == 1 {
                ring.reverse();
            }
            let mut area = vec![0.0; grid.len()];
            add_ring_area(grid, &ring, &mut area);
            let want = whole_ring_areas(grid, &ring);
            for (c, (a, w)) in area.iter().zip(&want).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    w.to_bits(),
                    "case {case}, cell {c}: {a} vs {w}"
                );
            }
        }
    }

    #[test]
    fn grid_size_is_ceil_with_slack() {
        let grid = |width, height, cell| {
            Grid::new(&Domain {
                width,
                height,
                cell,
            })
        };
        // 40/0.8 is 50.000000000000004 in floating point: still 50 cells.
        assert_eq!(
            grid(40.0, 30.0, 0.8),
            Grid {
                nx: 50,
                ny: 38,
                cell: 0.8
            }
        );
        assert_eq!(grid(40.1, 1.0, 0.8).nx, 51);
        assert_eq!(grid(0.1 * 3.0, 0.3, 0.1).nx, 3);
        assert_eq!(
            grid(0.5, 0.5, 2.0),
            Grid {
                nx: 1,
                ny: 1,
                cell: 2.0
            }
        );
    }

    #[test]
    fn cell_half_covered_is_one_half() {
        let p = product(
            "width = 2.0\nheight = 1.0\ncell = 1.0",
            &["outer = [[0, 0], [0.5, 0], [0.5, 1], [0, 1]]"],
        );
        let m = Masks::new(&p);
        assert_eq!(m.cool, vec![0.5, 0.0]);
        assert_eq!(m.over, vec![0.5, 1.0]);
        assert_eq!(m.tab, vec![0.0, 0.0]);
    }

    #[test]
    fn diagonal_edge_through_corners_halves_the_cells_it_crosses() {
        let p = product(
            "width = 2.0\nheight = 2.0\ncell = 1.0",
            &["outer = [[0, 0], [2, 0], [0, 2]]"],
        );
        // Rows iy outer: (0,0) (1,0) (0,1) (1,1).
        assert_eq!(Masks::new(&p).cool, vec![1.0, 0.5, 0.5, 0.0]);
    }

    #[test]
    fn hole_subtracts_its_area() {
        // The hole [1, 3]² takes a 1 × 1 corner out of each 2 × 2 cell.
        let p = product(
            "width = 4.0\nheight = 4.0\ncell = 2.0",
            &["outer = [[0, 0], [4, 0], [4, 4], [0, 4]]\n\
               holes = [[[1, 1], [3, 1], [3, 3], [1, 3]]]"],
        );
        let m = Masks::new(&p);
        assert_eq!(m.cool, vec![0.75; 4]);
        assert_eq!(m.cooling_area_mm2(), 12.0);
    }

    #[test]
    fn concave_ring_leaving_and_reentering_a_cell_is_exact() {
        // A U whose two arms cross the top of cell (0, 0): inside that cell
        // 16 − 2·3 = 10 mm² of 16; above it, the arms' 2 × (1 × 2) mm².
        let p = product(
            "width = 4.0\nheight = 8.0\ncell = 4.0",
            &["outer = [[0, 0], [4, 0], [4, 6], [3, 6], [3, 1], [1, 1], [1, 6], [0, 6]]"],
        );
        assert_eq!(Masks::new(&p).cool, vec![0.625, 0.25]);
    }

    #[test]
    fn circle_masks_sum_to_the_64_gon_area() {
        let text = "name = \"t\"\n[domain]\nwidth = 10.0\nheight = 10.0\ncell = 0.37\n\
                    [process]\ngap = 0.5\nbead_width = 2.0\n\
                    [[cooling]]\ncircle = { center = [4.9, 5.3], radius = 3.3 }\n";
        let m = Masks::new(&Product::from_toml_str(text, "t.toml").unwrap());
        // Regular n-gon of circumradius r: (n/2)·r²·sin(2π/n).
        let r: f64 = 3.3;
        let expected = 32.0 * r * r * (2.0 * std::f64::consts::PI / 64.0).sin();
        assert!((m.cooling_area_mm2() - expected).abs() < 1e-12 * expected);
        assert!(m.cool.iter().all(|&c| (0.0..=1.0).contains(&c)));
        let cell_area = 0.37 * 0.37;
        let full = m.cool.iter().filter(|&&c| c == 1.0).count() as f64 * cell_area;
        assert!(full < expected && full > expected - 2.0 * std::f64::consts::PI * r * 2.0 * 0.37);
    }

    #[test]
    fn fractions_near_zero_and_one_snap_exactly() {
        assert_eq!(snap(1e-10), 0.0);
        assert_eq!(snap(-1e-10), 0.0);
        assert_eq!(snap(1.0 - 1e-10), 1.0);
        assert_eq!(snap(1.0 + 1e-10), 1.0);
        assert_eq!(snap(0.5), 0.5);
        assert_eq!(snap(2e-9), 2e-9);
    }

    #[test]
    fn cell_split_between_two_touching_regions_is_exactly_full() {
        // 0.1 + 0.2 is not 0.3 in floating point; the two halves of the cell
        // still add up to a cell that counts as fully cooling.
        let p = product(
            "width = 0.3\nheight = 0.3\ncell = 0.3",
            &[
                "outer = [[0, 0], [0.1, 0], [0.1, 0.30000000000000004], [0, 0.30000000000000004]]",
                "outer = [[0.1, 0], [0.3, 0], [0.3, 0.30000000000000004], [0.1, 0.30000000000000004]]",
            ],
        );
        let m = Masks::new(&p);
        assert_eq!(m.cool, vec![1.0]);
        assert_eq!(m.over, vec![0.0]);
    }

    #[test]
    fn rotated_square_masks_sum_to_its_area() {
        // A 6 × 6 square turned by 30°, centred at (10, 10): 36 mm².
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let corners: Vec<String> = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
            .iter()
            .map(|[x, y]| format!("[{}, {}]", 10.0 + c * x - s * y, 10.0 + s * x + c * y))
            .collect();
        let p = product(
            "width = 20.0\nheight = 20.0\ncell = 0.7",
            &[&format!("outer = [{}]", corners.join(", "))],
        );
        assert!((Masks::new(&p).cooling_area_mm2() - 36.0).abs() < 1e-12 * 36.0);
    }
}
