//! Products: the part whose cooling surface is to be covered
//! (`docs/model.md §1`). A product is plain data, read from `product.toml`
//! and validated on load; `raster` turns its regions into grid masks.

mod clip;
pub mod drawing;
mod geometry;
mod groups;
mod parse;
pub mod raster;
mod region_cover;
mod regions;
mod split;
#[cfg(test)]
mod tests;
mod toml_read;
mod toml_write;

pub use geometry::CIRCLE_VERTICES;
pub use groups::CoolingGroup;
pub use parse::{MAX_GRID_CELLS, ProductError};
pub use raster::{Grid, Masks};
pub use region_cover::{Floor, RegionCoverage, RegionMask, RegionMasks};
pub use split::STITCH_TOL_MM;
pub use toml_write::product_toml;

use crate::geom::Point;

/// Which role a region plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionKind {
    Cooling,
    Taboo,
}

impl RegionKind {
    /// The product-file table name: `cooling` or `taboo`.
    pub fn table(self) -> &'static str {
        match self {
            RegionKind::Cooling => "cooling",
            RegionKind::Taboo => "taboo",
        }
    }
}

/// A region as a polygon: outer ring plus holes, each ring counter-clockwise
/// for the outer and clockwise for holes after loading, closing vertex
/// dropped. A circle is already its regular 64-gon (spec §1).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    pub kind: RegionKind,
    /// Index of the region among those of its kind, from 0, in file order.
    pub index: usize,
    pub outer: Vec<Point>,
    pub holes: Vec<Vec<Point>>,
    /// The circle it was given as, if any (for pictures and reports).
    pub circle: Option<Circle>,
    /// `name = "pad left"` on a typed region; `LAYER: ENTITY #HANDLE` on a
    /// drawn one (`docs/cad.md`, "Regions get names").
    pub name: Option<String>,
    /// A through-hole where air escapes (`docs/model.md §1`, Vents): a
    /// taboo zone with `vent = true` is one; a cooling region with
    /// `vent_holes = true` has its holes as such.
    pub vent: bool,
    /// A cooling region's floor, `min_coverage = m_r` in (0, 1]
    /// (`docs/model.md §4.5`): the share of the region that must be
    /// covered at the widest gap. Always `None` on a taboo zone.
    pub min_coverage: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub center: Point,
    pub radius: f64,
}

/// The modelled joining area, `[0, width] × [0, height]` mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    pub width: f64,
    pub height: f64,
    /// Cell edge in mm (default `max(width, height)/50`).
    pub cell: f64,
}

/// Process parameters (spec §1–§3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Process {
    pub gap_mm: f64,
    /// Both or neither (validated).
    pub gap_min_mm: Option<f64>,
    pub gap_max_mm: Option<f64>,
    pub bead_width_mm: f64,
    pub amount_factor: f64,
}

impl Process {
    /// True when the product gives a gap tolerance band (spec §1).
    pub fn has_tolerances(&self) -> bool {
        self.gap_min_mm.is_some() && self.gap_max_mm.is_some()
    }

    /// Checkpoint gaps in decreasing order: `[gap]`, or `[gap_max, gap_min]`
    /// with tolerances (spec §3, §4.4).
    pub fn checkpoints(&self) -> Vec<f64> {
        match (self.gap_min_mm, self.gap_max_mm) {
            (Some(lo), Some(hi)) => vec![hi, lo],
            _ => vec![self.gap_mm],
        }
    }

    /// `h_design`: the largest gap evaluated (spec §2).
    pub fn design_gap_mm(&self) -> f64 {
        self.gap_max_mm.unwrap_or(self.gap_mm)
    }
}

/// A weighting function on `[0, 1]` (spec §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weighting {
    None,
    Con,
    Lin,
    Squ,
    Log,
}

impl Weighting {
    pub fn name(self) -> &'static str {
        match self {
            Weighting::None => "none",
            Weighting::Con => "con",
            Weighting::Lin => "lin",
            Weighting::Squ => "squ",
            Weighting::Log => "log",
        }
    }

    pub fn from_name(name: &str) -> Option<Weighting> {
        Some(match name {
            "none" => Weighting::None,
            "con" => Weighting::Con,
            "lin" => Weighting::Lin,
            "squ" => Weighting::Squ,
            "log" => Weighting::Log,
            _ => return None,
        })
    }

    /// The function's value at `x` (spec §4: `lin` is `x`, its slope cancels).
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Weighting::None => 0.0,
            Weighting::Con | Weighting::Lin => x,
            Weighting::Squ => x * x,
            // 0.0 − …: −ln 1 is −0.0, which would print as "-0".
            Weighting::Log => 0.0 - (1.0 - x.min(1.0 - 1e-6)).ln(),
        }
    }
}

/// Objective weights and strategies (spec §4.4 defaults: the best row of
/// the paper's study).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectiveConfig {
    pub w_comp_cool: f64,
    pub w_comp_over: f64,
    pub w_comp_tab: f64,
    pub w_init_over: f64,
    pub w_void_bin: f64,
    pub w_void_area: f64,
    /// The weight of `L_machine` when the optimizer scores paths as a
    /// machine lays them (`optimize --machine`, `machine::penalty`); the
    /// model's own `L` never reads it.
    pub w_machine: f64,
    /// `con` or `log` (S-con).
    pub f_con: Weighting,
    /// `con` (S-con) or `lin`/`squ`/`log` (S-area).
    pub f_area: Weighting,
    /// `none`, `lin` or `log` (S-init).
    pub f_init: Weighting,
}

impl Default for ObjectiveConfig {
    fn default() -> Self {
        ObjectiveConfig {
            w_comp_cool: 0.0,
            w_comp_over: 1.0,
            w_comp_tab: 100.0,
            w_init_over: 1000.0,
            w_void_bin: 0.0,
            w_void_area: 100.0,
            w_machine: 1000.0,
            f_con: Weighting::Log,
            f_area: Weighting::Con,
            f_init: Weighting::Log,
        }
    }
}

/// A sub-area of a split product (`docs/optimizer.md`, "Split products").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// `[x0, y0, x1, y1]`, mm, in product coordinates.
    pub window: [f64; 4],
    pub start: Option<Point>,
    pub end: Option<Point>,
}

/// A validated product.
#[derive(Debug, Clone, PartialEq)]
pub struct Product {
    pub name: String,
    pub domain: Domain,
    pub process: Process,
    pub cooling: Vec<Region>,
    pub taboo: Vec<Region>,
    pub objective: ObjectiveConfig,
    pub splits: Vec<Split>,
}
