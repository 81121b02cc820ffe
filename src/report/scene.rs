//! What a picture shows, as plain data: the grids of one evaluated path
//! (`docs/model.md §1–§3`), borrowed from whoever computed them. The report
//! never calls the model; it draws what it is given.

use crate::path::Path;
use crate::product::{Domain, Grid, Region, RegionCoverage};

/// The state at one checkpoint gap (`docs/model.md §3`).
#[derive(Debug, Clone, Copy)]
pub struct CheckpointView<'a> {
    pub gap_mm: f64,
    /// `M_comp = clamp(V/C, 0, 1)`, one value per cell.
    pub coverage: &'a [f64],
    /// Cells that are voids at this gap (trapped air), one per cell.
    pub voids: &'a [bool],
}

/// How a checkpoint panel is titled when it shows something other than the
/// squeeze's own state at that gap (the cross-check's Hele-Shaw and
/// difference panels): its title, and the note for its `n` marked cells
/// (the hatched layer, voids by default).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointTitle {
    pub title: String,
    /// What one marked cell is, and several (`"void cell"`, `"void cells"`).
    pub marked: [&'static str; 2],
}

/// One evaluated path on a product's grid. Every per-cell slice has
/// `grid.nx · grid.ny` values, row-major, `iy` outer, row 0 at `y = 0`.
#[derive(Debug, Clone)]
pub struct Scene<'a> {
    /// The product's name, shown as the picture's title.
    pub title: &'a str,
    pub grid: Grid,
    pub domain: Domain,
    /// `M_cool`, area fraction of cooling surface per cell, in `[0, 1]`.
    pub cool: &'a [f64],
    /// `M_tab`, area fraction of taboo zones per cell, in `[0, 1]`.
    pub tab: &'a [f64],
    pub cooling_regions: &'a [Region],
    pub taboo_regions: &'a [Region],
    pub path: Option<&'a Path>,
    pub bead_width_mm: f64,
    /// `V0`, mm³ per cell; `None` leaves the deposit panel out.
    pub deposit: Option<&'a [f64]>,
    /// One per checkpoint gap, widest first; each gets a panel.
    pub checkpoints: Vec<CheckpointView<'a>>,
    /// Cells holding initial voids (trapped right after dispensing).
    pub initial_voids: Option<&'a [bool]>,
    /// Key metrics, `(name, value)`, shown under the panels.
    pub legend: Vec<(String, String)>,
    /// Coverage per cooling region at the widest checkpoint (`docs/cad.md`,
    /// "Reporting"), one per `cooling_regions`, in their order; when given,
    /// a panel marks each region's cells left dry, labelled by its name.
    /// Empty leaves that panel out.
    pub regions: Vec<RegionCoverage>,
    /// `path` is as a machine lays it (`docs/programs.md`, "The as-run
    /// path": short pieces, `λ` per piece, dwell dots): a panel colours
    /// its pieces by `λ` on a scale from the least to the most.
    pub as_run: bool,
}

/// Why a scene cannot be drawn: its parts do not fit its grid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    #[error("scene \"{title}\": {what} has {got} values, expected {expected} (grid {nx} × {ny})")]
    Length {
        title: String,
        what: String,
        got: usize,
        expected: usize,
        nx: usize,
        ny: usize,
    },
    #[error("scene \"{title}\": {what} must be a positive finite number of mm, got {value}")]
    Size {
        title: String,
        what: &'static str,
        value: f64,
    },
    #[error("scene \"{title}\": the grid is empty ({nx} × {ny} cells)")]
    EmptyGrid { title: String, nx: usize, ny: usize },
    #[error("scene \"{title}\": the coverage per cooling region {what}")]
    Regions { title: String, what: String },
}

impl Scene<'_> {
    /// The number of cells, `nx · ny`.
    pub fn cells(&self) -> usize {
        self.grid.nx * self.grid.ny
    }

    /// Checks that every per-cell slice matches the grid and that the sizes
    /// can be drawn.
    pub fn check(&self) -> Result<(), SceneError> {
        let title = || self.title.to_string();
        let Grid { nx, ny, cell } = self.grid;
        if nx == 0 || ny == 0 {
            return Err(SceneError::EmptyGrid {
                title: title(),
                nx,
                ny,
            });
        }
        let sizes = [
            ("the cell edge", cell),
            ("the domain width", self.domain.width),
            ("the domain height", self.domain.height),
            ("the bead width", self.bead_width_mm),
        ];
        for (what, value) in sizes {
            if !(value.is_finite() && value > 0.0) {
                return Err(SceneError::Size {
                    title: title(),
                    what,
                    value,
                });
            }
        }
        let expected = nx * ny;
        let mut lengths = vec![
            ("M_cool".to_string(), self.cool.len()),
            ("M_tab".to_string(), self.tab.len()),
        ];
        if let Some(v0) = self.deposit {
            lengths.push(("the deposit V0".into(), v0.len()));
        }
        if let Some(voids) = self.initial_voids {
            lengths.push(("the initial void mask".into(), voids.len()));
        }
        for cp in &self.checkpoints {
            let gap = crate::report::style::num(cp.gap_mm, 4);
            lengths.push((format!("M_comp at gap {gap} mm"), cp.coverage.len()));
            lengths.push((format!("the void mask at gap {gap} mm"), cp.voids.len()));
        }
        for (what, got) in lengths {
            if got != expected {
                return Err(SceneError::Length {
                    title: title(),
                    what,
                    got,
                    expected,
                    nx,
                    ny,
                });
            }
        }
        self.check_regions()
    }

    fn check_regions(&self) -> Result<(), SceneError> {
        if self.regions.is_empty() {
            return Ok(());
        }
        let fail = |what: String| {
            Err(SceneError::Regions {
                title: self.title.to_string(),
                what,
            })
        };
        if self.checkpoints.is_empty() {
            return fail("needs the checkpoint it was read at, and the scene has none".into());
        }
        if self.regions.len() != self.cooling_regions.len() {
            return fail(format!(
                "has {} entries for {} cooling regions",
                self.regions.len(),
                self.cooling_regions.len()
            ));
        }
        let cells = self.cells();
        for r in &self.regions {
            if let Some(c) = r.uncovered_cells.iter().find(|c| **c >= cells) {
                return fail(format!(
                    "of \"{}\" names cell {c}, past the grid's {cells} cells",
                    r.name
                ));
            }
        }
        Ok(())
    }

    /// The grid's extent in mm: the domain, or the grid where it sticks out
    /// past the domain's far edges (`docs/model.md §1`).
    pub fn grid_extent_mm(&self) -> [f64; 2] {
        [
            self.domain.width.max(self.grid.nx as f64 * self.grid.cell),
            self.domain.height.max(self.grid.ny as f64 * self.grid.cell),
        ]
    }

    /// The rectangle every panel shows, `[x0, y0, x1, y1]` mm: the grid,
    /// widened to the bead where the path leaves it, but by at most
    /// `VIEW_MARGIN_MAX` of the domain's size on each side (what lies further
    /// out is cut off). Rounded outwards to the written mm decimals.
    pub fn view_mm(&self) -> [f64; 4] {
        let [gw, gh] = self.grid_extent_mm();
        let mut view = [0.0, 0.0, gw, gh];
        if let Some(path) = self.path {
            let r = self.bead_width_mm / 2.0;
            let points = path
                .strokes
                .iter()
                .flatten()
                .chain(path.dots.iter().map(|d| &d.at));
            for p in points.filter(|p| p[0].is_finite() && p[1].is_finite()) {
                view[0] = view[0].min(p[0] - r);
                view[1] = view[1].min(p[1] - r);
                view[2] = view[2].max(p[0] + r);
                view[3] = view[3].max(p[1] + r);
            }
        }
        let (mx, my) = (
            VIEW_MARGIN_MAX * self.domain.width,
            VIEW_MARGIN_MAX * self.domain.height,
        );
        let step = 10f64.powi(-(crate::report::frame::MM_DECIMALS as i32));
        [
            (view[0].max(-mx) / step).floor() * step,
            (view[1].max(-my) / step).floor() * step,
            (view[2].min(gw + mx) / step).ceil() * step,
            (view[3].min(gh + my) / step).ceil() * step,
        ]
    }
}

/// How far past the grid a picture reaches for a path that leaves it, as a
/// share of the domain's width (height) on each side.
pub const VIEW_MARGIN_MAX: f64 = 0.25;
