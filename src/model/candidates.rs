//! The candidate cells of a squeeze round as bit rows, and the routing
//! kernel of one full cell (`spec/model.md §3` step 5).
//!
//! `d_min` must be exact and global. Rows of bits give it cheaply: the
//! nearest candidate within one row is a leading/trailing-zero count away,
//! so the search visits rows outward from the sender and stops when the
//! row offset alone exceeds the best distance found. The kernel then reads
//! the set bits of the rows within `d_min + 3τ`.

/// τ of the routing weights, in cells (fixed, spec §3).
pub const TAU_CELLS: f64 = 0.5;
/// Candidates farther than `d_min + 3τ` get no share.
pub const REACH_CELLS: f64 = 3.0 * TAU_CELLS;
/// Squared distances below which the weights come from a table.
const TABLE_D2: usize = 1024;

/// Candidate flags of a padded grid, one bit per cell.
#[derive(Debug, Clone)]
pub struct Candidates {
    w: usize,
    h: usize,
    words: usize,
    bits: Vec<u64>,
    /// `(x, y)` of every cell, so that no hot path divides by `w`.
    xy: Vec<(u32, u32)>,
    /// `exp(−(√d2 − √d2min)/τ)` for `d2min < TABLE_D2`, by `row[d2min] + d2 − d2min`.
    weight_row: Vec<usize>,
    weights: Vec<f64>,
    /// Half-width in columns of the kernel's row at offset `dy`, by
    /// `span_row[d2min] + |dy|`, for `d2min < TABLE_D2` (one extra entry
    /// closes the last row): exactly the largest `dx` with
    /// `dx² + dy² ≤ max_d2`, so every candidate inside it is in reach.
    span_row: Vec<usize>,
    spans: Vec<i64>,
    /// The largest `d2` with `√d2 ≤ √d2min + 3τ`, by `d2min < TABLE_D2`:
    /// the same predicate as the spec's, decided once per integer.
    max_d2: Vec<usize>,
    /// The 5×5 window of [`Candidates::near_kernel`].
    near: NearTables,
}

/// Side of the window around a sender that holds the whole kernel when its
/// nearest candidate is a 4- or diagonal neighbour.
const NEAR: usize = 5;

/// Tables of the 5×5 window, bit `i = (dy + 2)·5 + dx + 2`.
#[derive(Debug, Clone)]
struct NearTables {
    /// Grid offset `dy·w + dx` of every bit.
    offset: [isize; NEAR * NEAR],
    /// The 4-neighbours (`d² = 1`) and the diagonal ones (`d² = 2`).
    ring: [u32; 2],
    /// The cells in reach for `d_min² = 1` and `d_min² = 2`.
    reach: [u32; 2],
    /// The weight of every bit for `d_min² = 1` and `d_min² = 2`.
    weight: [[f64; NEAR * NEAR]; 2],
}

/// A sender's kernel read off its 5×5 window: the candidates in reach as
/// window bits, their weights by bit and the weights' sum.
#[derive(Debug, Clone, Copy)]
pub struct NearKernel<'a> {
    pub bits: u32,
    pub weight: &'a [f64; NEAR * NEAR],
    pub offset: &'a [isize; NEAR * NEAR],
    pub total: f64,
}

impl Candidates {
    pub fn new(w: usize, h: usize) -> Candidates {
        let words = w.div_ceil(64);
        let mut weight_row = Vec::with_capacity(TABLE_D2);
        let mut weights = Vec::new();
        for d2min in 0..TABLE_D2 {
            weight_row.push(weights.len());
            let d_min = (d2min as f64).sqrt();
            let limit = d_min + REACH_CELLS;
            let last = (limit * limit).floor() as usize + 1;
            for d2 in d2min..=last {
                weights.push(weight(d_min, (d2 as f64).sqrt()));
            }
        }
        let max_d2: Vec<usize> = (0..TABLE_D2)
            .map(|d2min| {
                let limit = (d2min as f64).sqrt() + REACH_CELLS;
                let mut d2 = d2min;
                while ((d2 + 1) as f64).sqrt() <= limit {
                    d2 += 1;
                }
                d2
            })
            .collect();
        let mut span_row = Vec::with_capacity(TABLE_D2 + 1);
        let mut spans = Vec::new();
        for &max in &max_d2 {
            span_row.push(spans.len());
            // `dy ≤ √max_d2` always leaves `dx = 0` in reach.
            let mut dy = 0;
            while dy * dy <= max {
                let mut dx = 0;
                while (dx + 1) * (dx + 1) + dy * dy <= max {
                    dx += 1;
                }
                spans.push(dx as i64);
                dy += 1;
            }
        }
        span_row.push(spans.len());
        let near = NearTables::new(w, &max_d2, |d2min, d2| weights[weight_row[d2min] + d2 - d2min]);
        Candidates {
            w,
            h,
            words,
            bits: vec![0; words * h],
            xy: (0..w * h).map(|p| ((p % w) as u32, (p / w) as u32)).collect(),
            weight_row,
            weights,
            span_row,
            spans,
            max_d2,
            near,
        }
    }

    /// The kernel of `p` from its 5×5 window, when its nearest candidate is
    /// a 4- or diagonal neighbour (`d_min² ≤ 2`: then everything in reach,
    /// `d² ≤ 8`, lies in the window). `None` otherwise, or when rows are too
    /// wide for the window's shifts.
    #[inline]
    pub fn near_kernel(&self, p: usize) -> Option<NearKernel<'_>> {
        // The window needs one-word rows with two spare bits for the shift.
        if self.words != 1 || self.w > 62 {
            return None;
        }
        let (sx, sy) = self.xy(p);
        let mut window = 0u32;
        for k in 0..NEAR {
            // Rows off the grid (one above or below) hold nothing.
            let row = self.bits.get((sy + k).wrapping_sub(2)).copied().unwrap_or(0);
            let part = ((row << 2) >> sx) as u32 & 0x1f;
            window |= part << (NEAR * k);
        }
        let t = &self.near;
        let i = if window & t.ring[0] != 0 {
            0
        } else if window & t.ring[1] != 0 {
            1
        } else {
            return None;
        };
        let bits = window & t.reach[i];
        let weight = &t.weight[i];
        let mut total = 0.0;
        let mut b = bits;
        while b != 0 {
            total += weight[b.trailing_zeros() as usize];
            b &= b - 1;
        }
        Some(NearKernel {
            bits,
            weight,
            offset: &t.offset,
            total,
        })
    }

    pub fn clear(&mut self) {
        self.bits.iter_mut().for_each(|b| *b = 0);
    }

    fn xy(&self, p: usize) -> (usize, usize) {
        let (x, y) = self.xy[p];
        (x as usize, y as usize)
    }

    pub fn set(&mut self, p: usize, on: bool) {
        let (x, y) = self.xy(p);
        let (i, bit) = (y * self.words + x / 64, 1u64 << (x % 64));
        if on {
            self.bits[i] |= bit;
        } else {
            self.bits[i] &= !bit;
        }
    }

    pub fn get(&self, p: usize) -> bool {
        let (x, y) = self.xy(p);
        self.bits[y * self.words + x / 64] >> (x % 64) & 1 == 1
    }

    /// The distance along row `y` from column `x` to its nearest
    /// candidate, `usize::MAX` when the row has none.
    #[inline(always)]
    fn nearest_in_row(&self, y: usize, x: usize) -> usize {
        if self.words == 1 {
            // One word per row (grids up to 62 cells wide): two bit counts.
            let row = self.bits[y];
            let right = (row >> x).trailing_zeros() as usize;
            let left = (row << (63 - x)).leading_zeros() as usize;
            let d = right.min(left);
            return if d < 64 { d } else { usize::MAX };
        }
        self.nearest_in_wide_row(y, x).unwrap_or(usize::MAX)
    }

    fn nearest_in_wide_row(&self, y: usize, x: usize) -> Option<usize> {
        let row = &self.bits[y * self.words..(y + 1) * self.words];
        let (wi, bi) = (x / 64, x % 64);
        let mut best: Option<usize> = None;
        let mut word = row[wi] & (!0u64 << bi);
        let mut i = wi;
        loop {
            if word != 0 {
                best = Some(i * 64 + word.trailing_zeros() as usize - x);
                break;
            }
            i += 1;
            if i == self.words {
                break;
            }
            word = row[i];
        }
        let mut word = row[wi] & if bi == 63 { !0 } else { (1u64 << (bi + 1)) - 1 };
        let mut i = wi;
        loop {
            if word != 0 {
                let d = x - (i * 64 + 63 - word.leading_zeros() as usize);
                return Some(best.map_or(d, |b| b.min(d)));
            }
            if i == 0 || best.is_some_and(|b| b < x - i * 64) {
                return best;
            }
            i -= 1;
            word = row[i];
        }
    }

    /// The squared distance (cells) from `p` to its nearest candidate.
    fn nearest_d2(&self, p: usize) -> Option<usize> {
        let (sx, sy) = self.xy(p);
        let mut best = usize::MAX;
        let mut dy = 0;
        while dy < self.h && dy * dy < best {
            if sy + dy < self.h {
                let dx = self.nearest_in_row(sy + dy, sx);
                best = best.min(dx.saturating_mul(dx).saturating_add(dy * dy));
            }
            if dy > 0 && dy <= sy {
                let dx = self.nearest_in_row(sy - dy, sx);
                best = best.min(dx.saturating_mul(dx).saturating_add(dy * dy));
            }
            dy += 1;
        }
        (best != usize::MAX).then_some(best)
    }

    /// Fills `kernel` with `(cell, weight)` for every candidate within
    /// `d_min + 3τ` of `p`, weights `exp(−(d − d_min)/τ)`, and returns their
    /// sum (0 when there is no candidate at all).
    pub fn kernel(&self, p: usize, kernel: &mut Vec<(usize, f64)>) -> f64 {
        kernel.clear();
        if self.words == 1 {
            if let Some(total) = self.kernel_one_word(p, kernel) {
                return total;
            }
        }
        let Some(d2min) = self.nearest_d2(p) else {
            return 0.0;
        };
        let (sx, sy) = ((p % self.w) as i64, (p / self.w) as i64);
        let d_min = (d2min as f64).sqrt();
        let limit = d_min + REACH_CELLS;
        // Both are non-negative, so truncation is the floor.
        let reach = limit as i64;
        let mut total = 0.0;
        let y_lo = (sy - reach).max(0);
        let y_hi = (sy + reach).min(self.h as i64 - 1);
        let mut y = y_lo;
        while y <= y_hi {
            let dy = y - sy;
            y += 1;
            let y = y - 1;
            let span = row_span(limit, dy);
            let x0 = (sx - span).max(0) as usize;
            let x1 = ((sx + span) as usize).min(self.w - 1);
            let row = y as usize * self.words;
            let (w0, w1) = (x0 / 64, x1 / 64);
            let mut wi = w0;
            while wi <= w1 {
                let mut word = self.bits[row + wi];
                if wi == w0 {
                    word &= !0u64 << (x0 % 64);
                }
                if wi == w1 && x1 % 64 != 63 {
                    word &= (1u64 << (x1 % 64 + 1)) - 1;
                }
                while word != 0 {
                    let x = (wi * 64 + word.trailing_zeros() as usize) as i64;
                    word &= word - 1;
                    let d = (((x - sx) * (x - sx) + dy * dy) as f64).sqrt();
                    if d <= limit {
                        let wgt = weight(d_min, d);
                        kernel.push((y as usize * self.w + x as usize, wgt));
                        total += wgt;
                    }
                }
                wi += 1;
            }
        }
        total
    }

    /// [`Candidates::kernel`] for one-word rows and `d2min < TABLE_D2`: one
    /// pass finds `d_min` and remembers each row's nearest candidate, so the
    /// kernel masks only the rows that hold a candidate in reach; the reach
    /// test and the weights are integer table look-ups. `None` (nothing
    /// written) when `d_min` is beyond the tables.
    fn kernel_one_word(&self, p: usize, kernel: &mut Vec<(usize, f64)>) -> Option<f64> {
        const ROWS: usize = 34; // d_min < 32 (TABLE_D2 = 1024) plus the reach
        let (sx, sy) = self.xy(p);
        // Row distances fit a byte in one-word rows; 255 is "none".
        const NONE: u8 = u8::MAX;
        let mut up = [NONE; ROWS];
        let mut down = [NONE; ROWS];
        let near = |y: usize| self.nearest_in_row(y, sx).min(NONE as usize) as u8;
        let d2 = |dx: u8, dy: usize| {
            if dx == NONE {
                usize::MAX
            } else {
                dx as usize * dx as usize + dy * dy
            }
        };
        let mut best = usize::MAX;
        let mut dy = 0;
        while dy < ROWS && dy * dy < best {
            if sy + dy < self.h {
                up[dy] = near(sy + dy);
                best = best.min(d2(up[dy], dy));
            }
            if dy > 0 && dy <= sy {
                down[dy] = near(sy - dy);
                best = best.min(d2(down[dy], dy));
            }
            dy += 1;
        }
        if best >= TABLE_D2 {
            return if best == usize::MAX && dy < ROWS {
                Some(0.0)
            } else {
                None
            };
        }
        let d2min = best;
        let max_d2 = self.max_d2[d2min];
        let weights = &self.weights[self.weight_row[d2min]..];
        let spans = &self.spans[self.span_row[d2min]..self.span_row[d2min + 1]];
        let reach = spans.len() - 1;
        // The rows past the search, up to the reach, were not looked at yet.
        while dy <= reach {
            if sy + dy < self.h {
                up[dy] = near(sy + dy);
            }
            if dy <= sy {
                down[dy] = near(sy - dy);
            }
            dy += 1;
        }
        let mut total = 0.0;
        for dy in 0..=reach {
            for (y, near) in [(sy.wrapping_sub(dy), down[dy]), (sy + dy, up[dy])] {
                if (dy == 0 && y != sy) || d2(near, dy) > max_d2 {
                    continue;
                }
                let span = spans[dy] as usize;
                let x0 = sx.saturating_sub(span);
                let x1 = (sx + span).min(self.w - 1);
                let mut word = (self.bits[y] >> x0) & (u64::MAX >> (63 - (x1 - x0)));
                // The span is exact: every bit left is in reach.
                let base = y * self.w;
                let dy2 = dy * dy;
                while word != 0 {
                    let x = x0 + word.trailing_zeros() as usize;
                    word &= word - 1;
                    let wgt = weights[x.abs_diff(sx).pow(2) + dy2 - d2min];
                    kernel.push((base + x, wgt));
                    total += wgt;
                }
            }
        }
        Some(total)
    }
}

impl NearTables {
    fn new(w: usize, max_d2: &[usize], weight: impl Fn(usize, usize) -> f64) -> NearTables {
        let h = NEAR as i64 / 2;
        let mut t = NearTables {
            offset: [0; NEAR * NEAR],
            ring: [0; 2],
            reach: [0; 2],
            weight: [[0.0; NEAR * NEAR]; 2],
        };
        for i in 0..NEAR * NEAR {
            let (dx, dy) = ((i % NEAR) as i64 - h, (i / NEAR) as i64 - h);
            let d2 = (dx * dx + dy * dy) as usize;
            t.offset[i] = (dy * w as i64 + dx) as isize;
            for (k, d2min) in [1usize, 2].into_iter().enumerate() {
                if d2 == d2min {
                    t.ring[k] |= 1 << i;
                }
                if d2 > 0 && d2 <= max_d2[d2min] {
                    t.reach[k] |= 1 << i;
                    t.weight[k][i] = weight(d2min, d2);
                }
            }
        }
        // The window must hold the whole reach: d² ≤ max_d2 means |dx|, |dy| ≤ 2.
        debug_assert!(max_d2[2] < ((h + 1) * (h + 1)) as usize);
        t
    }
}

/// A column half-width that holds every cell of row offset `dy` within
/// `limit` (one more than needed; the exact test is done per cell).
fn row_span(limit: f64, dy: i64) -> i64 {
    (limit * limit - (dy * dy) as f64).max(0.0).sqrt() as i64 + 1
}

fn weight(d_min: f64, d: f64) -> f64 {
    (-(d - d_min) / TAU_CELLS).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel by brute force over every cell.
    fn brute(c: &Candidates, p: usize) -> Vec<(usize, f64)> {
        let (sx, sy) = ((p % c.w) as f64, (p / c.w) as f64);
        let dist = |q: usize| ((q % c.w) as f64 - sx).hypot((q / c.w) as f64 - sy);
        let cands: Vec<usize> = (0..c.w * c.h).filter(|&q| c.get(q)).collect();
        let d_min = cands.iter().map(|&q| dist(q)).fold(f64::INFINITY, f64::min);
        let mut out: Vec<(usize, f64)> = cands
            .into_iter()
            .filter(|&q| dist(q) <= d_min + REACH_CELLS + 1e-12)
            .map(|q| (q, weight(d_min, dist(q))))
            .collect();
        out.sort_by_key(|e| e.0);
        out
    }

    #[test]
    fn kernel_matches_brute_force_on_wide_and_narrow_grids() {
        let mut near_hits = 0;
        for (w, h) in [(9, 7), (70, 40), (130, 12), (62, 30)] {
            let mut c = Candidates::new(w, h);
            let mut seed = 12345u64;
            for q in 0..w * h {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if seed >> 59 == 0 {
                    c.set(q, true);
                }
            }
            let mut k = Vec::new();
            // A sender is full, never a candidate itself.
            for p in (0..w * h).filter(|&p| !c.get(p)) {
                if let Some(nk) = c.near_kernel(p) {
                    let mut got: Vec<(usize, f64)> = (0..25)
                        .filter(|&i| nk.bits >> i & 1 == 1)
                        .map(|i| ((p as isize + nk.offset[i]) as usize, nk.weight[i]))
                        .collect();
                    got.sort_by_key(|e| e.0);
                    let want = brute(&c, p);
                    assert_eq!(got.len(), want.len(), "near kernel, grid {w}x{h}, cell {p}");
                    for (g, e) in got.iter().zip(&want) {
                        assert_eq!(g.0, e.0);
                        assert!((g.1 - e.1).abs() < 1e-15);
                    }
                    assert!((nk.total - want.iter().map(|e| e.1).sum::<f64>()).abs() < 1e-12);
                    near_hits += 1;
                }
            }
            for p in (0..w * h).step_by(7) {
                let total = c.kernel(p, &mut k);
                let mut got = k.clone();
                got.sort_by_key(|e| e.0);
                let want = brute(&c, p);
                assert_eq!(got.len(), want.len(), "grid {w}x{h}, cell {p}");
                for (g, e) in got.iter().zip(&want) {
                    assert_eq!(g.0, e.0);
                    assert!((g.1 - e.1).abs() < 1e-15);
                }
                assert!((total - want.iter().map(|e| e.1).sum::<f64>()).abs() < 1e-12);
            }
        }
        assert!(near_hits > 100, "the 5×5 path ran {near_hits} times");
    }
}
