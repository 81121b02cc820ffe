//! Dispensing: the initial state `V0` (`docs/model.md §2`).
//!
//! A path becomes a list of straight pieces with their material per unit
//! length `λ` and a list of dots; each piece is cut into short sub-pieces
//! that lay a truncated Gaussian footprint on the grid.

use crate::geom::{Point, dist};
use crate::path::Path;
use crate::product::Grid;

/// One straight dispensing segment with its amount per unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub a: Point,
    pub b: Point,
    pub lambda_mm3_per_mm: f64,
}

/// What a path lays, after the amount has been fixed (spec §2): pieces in
/// stroke order, dots, and the total amount.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layout {
    pub pieces: Vec<Piece>,
    /// `(stroke index, index of its first piece)` for each stroke, so that
    /// neighbours within a stroke can be told apart (§4.3).
    pub stroke_starts: Vec<usize>,
    pub dots: Vec<(Point, f64)>,
    pub amount_mm3: f64,
}

impl Layout {
    /// Fixes the amount of `path` (spec §2). `default_amount` is the
    /// product's `A_cool · h_design · amount_factor`; `amount_override`
    /// rescales (the expert comparison's bisection does that).
    ///
    /// - With `lambda_mm3_per_mm` and/or dots, the path carries its own
    ///   amount (a program's). Strokes without `lambda_mm3_per_mm` then take
    ///   the default amount spread evenly, the dots come on top. `amount_mm3`
    ///   or an override scales every `λ_k` and every dot alike.
    /// - Otherwise `λ = amount / L` is constant over the whole path.
    pub fn of(path: &Path, default_amount: f64, amount_override: Option<f64>) -> Layout {
        let mut out = Layout::default();
        out.fill(path, default_amount, amount_override);
        out
    }

    /// Like [`Layout::of`], reusing this layout's buffers.
    pub fn fill(&mut self, path: &Path, default_amount: f64, amount_override: Option<f64>) {
        self.pieces.clear();
        self.stroke_starts.clear();
        self.dots.clear();
        let total_length = path.length_mm();
        let target = amount_override.or(path.amount_mm3);
        // Base amount per unit length of the strokes without their own λ_k:
        // the whole amount when the path is plain strokes, the default
        // amount under a program's dots otherwise.
        let plain = !path.has_own_amount();
        let spread = if plain {
            target.unwrap_or(default_amount)
        } else {
            default_amount
        };
        let even_lambda = if total_length > 0.0 {
            spread / total_length
        } else {
            0.0
        };
        for (i, stroke) in path.strokes.iter().enumerate() {
            self.stroke_starts.push(self.pieces.len());
            for (k, w) in stroke.windows(2).enumerate() {
                let lambda = match &path.lambda_mm3_per_mm {
                    Some(ls) => ls[i][k],
                    None => even_lambda,
                };
                self.pieces.push(Piece {
                    a: w[0],
                    b: w[1],
                    lambda_mm3_per_mm: lambda,
                });
            }
        }
        self.dots
            .extend(path.dots.iter().map(|d| (d.at, d.volume_mm3)));
        if plain {
            self.amount_mm3 = spread;
            return;
        }
        let own: f64 = self
            .pieces
            .iter()
            .map(|p| p.lambda_mm3_per_mm * dist(p.a, p.b))
            .sum::<f64>()
            + self.dots.iter().map(|d| d.1).sum::<f64>();
        self.amount_mm3 = target.unwrap_or(own);
        if let Some(t) = target {
            // Scaling the amount scales every λ_k and every dot alike (§2).
            let scale = if own > 0.0 { t / own } else { 1.0 };
            self.pieces
                .iter_mut()
                .for_each(|p| p.lambda_mm3_per_mm *= scale);
            self.dots.iter_mut().for_each(|d| d.1 *= scale);
        }
    }
}

/// Lays `layout` on the grid into `v0` (mm³ per cell, `nx·ny`, row-major).
/// Returns nothing: what is not on the grid is lost, `amount − Σ V0`.
pub fn deposit(
    layout: &Layout,
    grid: Grid,
    bead_width_mm: f64,
    v0: &mut [f64],
    scratch: &mut Footprint,
) {
    v0.iter_mut().for_each(|v| *v = 0.0);
    let quarter = grid.cell / 4.0;
    for piece in &layout.pieces {
        let length = dist(piece.a, piece.b);
        if length <= 0.0 {
            continue; // zero-length segments lay nothing (spec §2)
        }
        let n = ((length / quarter).ceil() as usize).max(1);
        let volume = piece.lambda_mm3_per_mm * length / n as f64;
        if volume == 0.0 {
            continue;
        }
        let (dx, dy) = (piece.b[0] - piece.a[0], piece.b[1] - piece.a[1]);
        for j in 0..n {
            let t = (j as f64 + 0.5) / n as f64;
            let p = [piece.a[0] + t * dx, piece.a[1] + t * dy];
            scratch.lay(p, volume, grid, bead_width_mm, v0);
        }
    }
    for &(at, volume) in &layout.dots {
        if volume > 0.0 {
            scratch.lay(at, volume, grid, bead_width_mm, v0);
        }
    }
}

/// The separable truncated Gaussian footprint (spec §2), with reusable
/// per-axis weight buffers.
#[derive(Debug, Default, Clone)]
pub struct Footprint {
    x: Axis,
    y: Axis,
}

/// The weights along one axis for the last position asked, kept because a
/// straight piece along an axis lays many footprints at the same `x` or
/// `y`.
#[derive(Debug, Default, Clone)]
struct Axis {
    /// `(p, n, cell, width)` the weights are for.
    key: Option<(f64, usize, f64, f64)>,
    first: Option<usize>,
    weights: Vec<f64>,
}

impl Axis {
    fn at(&mut self, p: f64, n: usize, cell: f64, width: f64) -> Option<usize> {
        let key = Some((p, n, cell, width));
        if self.key != key {
            self.first = axis_weights(p, n, cell, width, &mut self.weights);
            self.key = key;
        }
        self.first
    }
}

impl Footprint {
    /// Adds `volume` laid at `p` to `v0`.
    fn lay(&mut self, p: Point, volume: f64, grid: Grid, bead_width_mm: f64, v0: &mut [f64]) {
        let Some(x0) = self.x.at(p[0], grid.nx, grid.cell, bead_width_mm) else {
            return;
        };
        let Some(y0) = self.y.at(p[1], grid.ny, grid.cell, bead_width_mm) else {
            return;
        };
        for (jy, wy) in self.y.weights.iter().enumerate() {
            let row = (y0 + jy) * grid.nx + x0;
            let vy = volume * wy;
            for (jx, wx) in self.x.weights.iter().enumerate() {
                v0[row + jx] += vy * wx;
            }
        }
    }
}

/// `2·erf(√2)`, the mass of the footprint inside `±w/2`.
fn footprint_norm() -> f64 {
    static NORM: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *NORM.get_or_init(|| 2.0 * libm::erf(std::f64::consts::SQRT_2))
}

/// `w(i) = [erf((b−p)/(σ√2)) − erf((a−p)/(σ√2))] / (2·erf(√2))` for the
/// cells `i` that the cut footprint `[p − w/2, p + w/2]` touches, clipped
/// to `0..n`. Returns the first cell index, or `None` when it misses the grid.
/// A cell's `b` is its right neighbour's `a`, so each boundary's erf is
/// computed once.
fn axis_weights(p: f64, n: usize, cell: f64, width: f64, out: &mut Vec<f64>) -> Option<usize> {
    out.clear();
    let half = width / 2.0;
    let (lo, hi) = (p - half, p + half);
    let scale = 1.0 / (width / 4.0 * std::f64::consts::SQRT_2);
    let norm = footprint_norm();
    let first = (lo / cell).floor().max(0.0);
    let last = (hi / cell).floor().min(n as f64 - 1.0);
    if !(first <= last) {
        return None;
    }
    let (first, last) = (first as usize, last as usize);
    // The cut ends lie exactly at `±w/2 = ±2σ`, where the erf argument is
    // `±√2`: their erf is the constant `±norm/2` (the spec's value, free of
    // the rounding of `(lo − p)·scale`, and the costliest erf to compute).
    let erf_at = |x: f64| {
        if x == lo {
            -norm / 2.0
        } else if x == hi {
            norm / 2.0
        } else {
            libm::erf((x - p) * scale)
        }
    };
    let mut a = (first as f64 * cell).max(lo);
    let mut erf_a = erf_at(a);
    for i in first..=last {
        let b = ((i + 1) as f64 * cell).min(hi);
        let erf_b = erf_at(b);
        out.push(if b > a { (erf_b - erf_a) / norm } else { 0.0 });
        let next = ((i + 1) as f64 * cell).max(lo);
        erf_a = if next == b { erf_b } else { erf_at(next) };
        a = next;
    }
    Some(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_centred_footprint_sums_to_one() {
        let mut w = Vec::new();
        let first = axis_weights(10.0, 100, 0.3, 2.0, &mut w).unwrap();
        assert!(first > 0);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn mass_beyond_the_grid_is_lost() {
        let mut w = Vec::new();
        axis_weights(0.0, 100, 0.3, 2.0, &mut w).unwrap();
        assert!((w.iter().sum::<f64>() - 0.5).abs() < 1e-14);
        assert!(axis_weights(-5.0, 100, 0.3, 2.0, &mut w).is_none());
    }
}
