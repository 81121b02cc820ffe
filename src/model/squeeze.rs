//! Squeezing: the heuristic flow behaviour model (`docs/model.md §3`).
//!
//! The grid is padded by one ring of sink cells (outside air that takes any
//! amount of material). At each gap of the schedule, rounds move the excess
//! of every full cell to the nearest cells that can still take material,
//! with exponentially decaying weights, until the gap is settled. Air that
//! the material encloses is a void and takes nothing.
//!
//! The routing step (§3 steps 4 and 5) is the one part that differs
//! between the two models ([`Routing`]): the heuristic's nearest-front
//! kernels, or the Hele-Shaw pressure (`docs/hele-shaw.md`,
//! [`super::hele_shaw`]). The schedule, the full, air and void sets, the
//! receipts and the checkpoints are this module's, shared by both.
//!
//! All buffers live in [`Squeeze`] and are reused between evaluations.

use super::candidates::{Candidates, Kernel, PackedKernel, Tables};
use super::hele_shaw::{Cells, Pressure};
use crate::product::Grid;
use std::sync::Arc;

/// A gap is settled when the total excess is at most this share of `Σ V0`.
const SETTLED_SHARE: f64 = 1e-12;
/// Rounds at one gap before the model gives up loudly.
pub const MAX_ROUNDS: usize = 10_000;

/// The squeeze failed to settle.
#[derive(Debug, Clone, thiserror::Error)]
#[error("the squeeze did not settle at gap {gap_mm} mm after {rounds} rounds")]
pub struct NotSettled {
    pub gap_mm: f64,
    pub rounds: usize,
}

/// The state read at one checkpoint.
#[derive(Debug, Clone, Default)]
pub struct Checkpoint {
    pub gap_mm: f64,
    /// `clamp(V/C, 0, 1)` per interior cell.
    pub m_comp: Vec<f64>,
    /// Material per interior cell, mm³.
    pub v: Vec<f64>,
    /// Void cells at this checkpoint.
    pub voids: Vec<bool>,
    /// Material sent to the sink ring so far, mm³.
    pub lost_in_squeeze_mm3: f64,
}

/// How a round routes the full cells' excess (§3 steps 4 and 5).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Routing {
    /// `docs/model.md §3`: to the nearest candidates, decaying weights.
    #[default]
    Heuristic,
    /// `docs/hele-shaw.md`: down the pressure of a Hele-Shaw flow.
    HeleShaw,
}

impl Routing {
    /// The name users give it (`--model`), and outputs carry.
    pub fn name(self) -> &'static str {
        match self {
            Routing::Heuristic => "heuristic",
            Routing::HeleShaw => "hele-shaw",
        }
    }
}

/// How much work the last squeeze did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SqueezeStats {
    pub gaps: u64,
    pub rounds: u64,
    pub senders: u64,
    /// Senders in the first round of a gap (every full cell above `C`).
    pub first_round_senders: u64,
    pub kernel_entries: u64,
    /// Times the air was flooded again (a new full cell was not simple).
    pub floods: u64,
    /// Hele-Shaw routing only: pressure solves and their CG iterations.
    pub pressure_solves: u64,
    pub cg_iterations: u64,
}

/// Squeeze buffers for one grid.
#[derive(Debug, Clone)]
pub struct Squeeze {
    grid: Grid,
    /// Padded width and height.
    w: usize,
    h: usize,
    v: Vec<f64>,
    delta: Vec<f64>,
    full: Vec<bool>,
    air: Vec<bool>,
    /// Words per padded row, `⌈w/64⌉`: cell `(x, y)` is bit `x % 64` of
    /// word `y·words + x/64` of the row words below.
    words: usize,
    /// Full, void, open and air cells as `words` words per padded row.
    full_rows: Vec<u64>,
    void_rows: Vec<u64>,
    open_rows: Vec<u64>,
    air_rows: Vec<u64>,
    /// One row's seeds and its grown air, for the flood.
    row_seed: Vec<u64>,
    row_grown: Vec<u64>,
    void: Vec<bool>,
    /// Vent cells (padded; `docs/model.md §1`, Vents): seeds of the air
    /// as the sink ring is, full or not. Empty without vents.
    vent: Vec<bool>,
    /// The vent cells as row words.
    vent_rows: Vec<u64>,
    /// True for the cells of the grid, false for the sink ring.
    interior: Vec<bool>,
    cand: Candidates,
    stack: Vec<usize>,
    senders: Vec<usize>,
    /// Every full cell, and the non-full cells that hold material (may list
    /// cells that have become full since; `is_wet` flags the listed ones).
    full_cells: Vec<usize>,
    wet: Vec<usize>,
    is_wet: Vec<bool>,
    new_full: Vec<usize>,
    /// Cells that received material this round: the first `n_touched`.
    touched: Vec<usize>,
    n_touched: usize,
    kernel: Vec<(usize, f64)>,
    routing: Routing,
    /// The Hele-Shaw solver's buffers (empty for the heuristic).
    pressure: Pressure,
    lost_mm3: f64,
    /// The CPU has BMI1, BMI2 and LZCNT (see [`Squeeze::run`]). Private:
    /// `run` relies on it to call the build that needs them.
    bit_instructions: bool,
    /// Work counters of the last run, for `timplan bench` and profiling.
    pub stats: SqueezeStats,
    /// Cells ever newly sealed (spec §3, intermediate voids).
    pub sealed_cells: usize,
    pub checkpoints: Vec<Checkpoint>,
}

impl Squeeze {
    pub fn new(grid: Grid) -> Squeeze {
        Squeeze::with_tables(grid, Squeeze::tables(grid))
    }

    /// The candidate tables of `grid`'s padded grid, to share between the
    /// squeezes of one model ([`Squeeze::with_tables`]).
    pub fn tables(grid: Grid) -> Arc<Tables> {
        Arc::new(Tables::new(grid.nx + 2, grid.ny + 2))
    }

    /// Squeeze buffers for `grid` that read candidates with `tables`
    /// (made by [`Squeeze::tables`] for the same grid).
    pub fn with_tables(grid: Grid, tables: Arc<Tables>) -> Squeeze {
        Squeeze::with_routing(grid, tables, Routing::Heuristic)
    }

    /// Marks the vent cells (`grid`'s cells, row by row; `docs/model.md
    /// §1`, Vents): air reaches them as it reaches the sink ring. Without
    /// any vent, nothing changes.
    pub fn set_vents(&mut self, vent: &[bool]) {
        if !vent.iter().any(|&v| v) {
            self.vent.clear();
            self.vent_rows.clear();
            return;
        }
        let (w, nx, words) = (self.w, self.grid.nx, self.words);
        self.vent = vec![false; w * self.h];
        self.vent_rows = vec![0; words * self.h];
        for (i, &v) in vent.iter().enumerate() {
            if v {
                let (x, y) = (i % nx + 1, i / nx + 1);
                self.vent[y * w + x] = true;
                self.vent_rows[y * words + x / 64] |= 1u64 << (x % 64);
            }
        }
    }

    /// The Hele-Shaw solver's buffers (to record its systems, for the
    /// solver benchmark).
    pub fn pressure_mut(&mut self) -> &mut Pressure {
        &mut self.pressure
    }

    /// [`Squeeze::with_tables`] with the given routing step.
    pub fn with_routing(grid: Grid, tables: Arc<Tables>, routing: Routing) -> Squeeze {
        let (w, h) = (grid.nx + 2, grid.ny + 2);
        let (n, words) = (w * h, w.div_ceil(64));
        Squeeze {
            grid,
            w,
            h,
            v: vec![0.0; n],
            delta: vec![0.0; n],
            full: vec![false; n],
            air: vec![false; n],
            words,
            full_rows: vec![0; words * h],
            void_rows: vec![0; words * h],
            open_rows: vec![0; words * h],
            air_rows: vec![0; words * h],
            row_seed: vec![0; words],
            row_grown: vec![0; words],
            void: vec![false; n],
            vent: Vec::new(),
            vent_rows: Vec::new(),
            interior: (0..n)
                .map(|p| {
                    let (x, y) = (p % w, p / w);
                    x >= 1 && y >= 1 && x <= grid.nx && y <= grid.ny
                })
                .collect(),
            cand: Candidates::with_tables(tables),
            stack: Vec::with_capacity(n),
            senders: Vec::with_capacity(n),
            full_cells: Vec::with_capacity(n),
            wet: Vec::with_capacity(n),
            is_wet: vec![false; n],
            new_full: Vec::with_capacity(n),
            // Every receiver at most once per round (a send adds a positive
            // amount, so a touched cell never reads 0 again), plus one slot
            // for the branch-free write.
            touched: vec![0; n + 1],
            n_touched: 0,
            kernel: Vec::with_capacity(64),
            routing,
            pressure: match routing {
                Routing::Heuristic => Pressure::default(),
                Routing::HeleShaw => Pressure::new(w, h),
            },
            lost_mm3: 0.0,
            bit_instructions: has_bit_instructions(),
            stats: SqueezeStats::default(),
            sealed_cells: 0,
            checkpoints: Vec::new(),
        }
    }

    fn interior(&self, ix: usize, iy: usize) -> usize {
        (iy + 1) * self.w + ix + 1
    }

    fn is_interior(&self, p: usize) -> bool {
        self.interior[p]
    }

    /// Squeezes `v0` through the gap schedule and records every checkpoint
    /// (given in decreasing order) into `self.checkpoints`.
    pub fn run(&mut self, v0: &[f64], checkpoints: &[f64], steps: usize) -> Result<(), NotSettled> {
        #[cfg(target_arch = "x86_64")]
        if self.bit_instructions {
            // SAFETY: the CPU has BMI1, BMI2 and LZCNT (`bit_instructions`).
            return unsafe { self.run_with_bit_instructions(v0, checkpoints, steps) };
        }
        self.run_on_any_cpu(v0, checkpoints, steps)
    }

    /// [`Squeeze::run`] compiled for x86-64 CPUs with the bit-manipulation
    /// instructions (BMI1, BMI2, LZCNT): shifts by a register, bit counts
    /// and masks take fewer instructions in the routing. The same
    /// operations give the same results; only their encoding differs.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "bmi1,bmi2,lzcnt")]
    unsafe fn run_with_bit_instructions(
        &mut self,
        v0: &[f64],
        checkpoints: &[f64],
        steps: usize,
    ) -> Result<(), NotSettled> {
        self.run_on_any_cpu(v0, checkpoints, steps)
    }

    #[inline(always)]
    fn run_on_any_cpu(
        &mut self,
        v0: &[f64],
        checkpoints: &[f64],
        steps: usize,
    ) -> Result<(), NotSettled> {
        let grid = self.grid;
        let cell2 = grid.cell * grid.cell;
        self.v.iter_mut().for_each(|x| *x = 0.0);
        self.void.iter_mut().for_each(|x| *x = false);
        self.full.iter_mut().for_each(|x| *x = false);
        self.full_rows.iter_mut().for_each(|x| *x = 0);
        self.void_rows.iter_mut().for_each(|x| *x = 0);
        self.cand.clear();
        if self.routing == Routing::HeleShaw {
            self.pressure.reset();
        }
        self.lost_mm3 = 0.0;
        self.sealed_cells = 0;
        self.stats = SqueezeStats::default();
        let mut sum_v0 = 0.0;
        let mut max_v0: f64 = 0.0;
        for iy in 0..grid.ny {
            for ix in 0..grid.nx {
                let x = v0[iy * grid.nx + ix];
                let p = self.interior(ix, iy);
                self.v[p] = x;
                sum_v0 += x;
                max_v0 = max_v0.max(x);
            }
        }
        self.rebuild_lists();
        self.checkpoints
            .resize_with(checkpoints.len(), Checkpoint::default);
        let squeeze = sum_v0 > 0.0; // with V0 = 0 there is nothing to squeeze
        // Gap schedule (spec §3).
        let mut h_hi = max_v0 / cell2;
        for (i, &h_cp) in checkpoints.iter().enumerate() {
            if squeeze {
                if h_hi > h_cp {
                    for k in 1..=steps {
                        let h = if k == steps {
                            h_cp
                        } else {
                            h_hi * (h_cp / h_hi).powf(k as f64 / steps as f64)
                        };
                        self.settle(h, sum_v0)?;
                    }
                    h_hi = h_cp;
                } else {
                    self.settle(h_cp, sum_v0)?;
                }
            }
            self.record(i, h_cp);
        }
        self.stats.pressure_solves = self.pressure.stats.solves;
        self.stats.cg_iterations = self.pressure.stats.iterations;
        Ok(())
    }

    fn record(&mut self, i: usize, gap_mm: f64) {
        let grid = self.grid;
        let capacity = gap_mm * grid.cell * grid.cell;
        let n = grid.nx * grid.ny;
        let mut cp = std::mem::take(&mut self.checkpoints[i]);
        cp.gap_mm = gap_mm;
        cp.m_comp.resize(n, 0.0);
        cp.v.resize(n, 0.0);
        cp.voids.resize(n, false);
        for iy in 0..grid.ny {
            for ix in 0..grid.nx {
                let p = self.interior(ix, iy);
                let c = iy * grid.nx + ix;
                cp.v[c] = self.v[p];
                cp.m_comp[c] = (self.v[p] / capacity).clamp(0.0, 1.0);
                cp.voids[c] = self.void[p];
            }
        }
        cp.lost_in_squeeze_mm3 = self.lost_mm3;
        self.checkpoints[i] = cp;
    }

    /// Runs rounds at gap `h` until settled (spec §3, steps 1–5).
    ///
    /// The sets of the spec are kept incrementally, since a round changes
    /// few cells: full cells only grow while the gap falls (a full cell is
    /// set to `C` and receives nothing), so after the first round of a gap
    /// the senders are exactly the cells that just became full; candidates
    /// change only around new full cells; and the air is flooded again only
    /// when a new full cell could split it (it is not a simple point).
    #[inline(always)]
    fn settle(&mut self, h: f64, sum_v0: f64) -> Result<(), NotSettled> {
        let capacity = h * self.grid.cell * self.grid.cell;
        self.stats.gaps += 1;
        // Round 1, step 1: every cell with V ≥ C is full; those above C send.
        // Only full and wet cells can hold `V ≥ C`, so only they are read.
        self.senders.clear();
        self.new_full.clear();
        let mut shrunk = false;
        for &p in &self.full_cells {
            let v = self.v[p];
            shrunk |= v < capacity;
            if v > capacity {
                self.senders.push(p);
            }
        }
        let (v, full) = (&self.v, &self.full);
        self.wet.retain(|&p| !full[p]);
        for &p in &self.wet {
            if v[p] >= capacity {
                self.new_full.push(p);
                if v[p] > capacity {
                    self.senders.push(p);
                }
            }
        }
        if shrunk {
            // The gap rose (only before anything was full): rebuild it all.
            self.full_rows.iter_mut().for_each(|r| *r = 0);
            for p in 0..self.v.len() {
                self.full[p] = self.is_interior(p) && self.v[p] >= capacity;
                if self.full[p] {
                    self.mark_row_bits(p);
                }
            }
            self.rebuild_lists();
            self.senders.clear();
            self.senders.extend(
                self.full_cells
                    .iter()
                    .copied()
                    .filter(|&p| self.v[p] > capacity),
            );
            self.rebuild_candidates_and_voids();
        } else {
            let new_full = std::mem::take(&mut self.new_full);
            self.add_full(&new_full);
            self.new_full = new_full;
        }
        for round in 0..MAX_ROUNDS {
            self.stats.rounds += 1;
            if round == 0 {
                self.stats.first_round_senders += self.senders.len() as u64;
            }
            // 3. Settled? Old full cells hold exactly C: only senders count.
            let total_excess: f64 = self.senders.iter().map(|&p| self.v[p] - capacity).sum();
            if total_excess <= SETTLED_SHARE * sum_v0 {
                return Ok(());
            }
            // 4 and 5: the routing step, the models' one difference.
            match self.routing {
                Routing::Heuristic => self.send_to_nearest(round, capacity),
                Routing::HeleShaw => self.send_by_pressure(capacity),
            }
            // Next round, step 1: cells that received material may be full.
            self.new_full.clear();
            for k in 0..self.n_touched {
                let q = self.touched[k];
                let d = std::mem::replace(&mut self.delta[q], 0.0);
                if d == 0.0 {
                    continue; // a listed candidate that received nothing
                }
                if self.is_interior(q) {
                    if !self.is_wet[q] {
                        self.is_wet[q] = true;
                        self.wet.push(q);
                    }
                    self.v[q] += d;
                    if self.v[q] >= capacity {
                        self.new_full.push(q);
                    }
                } else {
                    self.lost_mm3 += d;
                }
            }
            self.n_touched = 0;
            self.new_full.sort_unstable();
            self.senders.clear();
            for &q in &self.new_full {
                if self.v[q] > capacity {
                    self.senders.push(q);
                }
            }
            // Steps 2 and 4 for the new full cells.
            let new_full = std::mem::take(&mut self.new_full);
            self.add_full(&new_full);
            self.new_full = new_full;
        }
        Err(NotSettled {
            gap_mm: h,
            rounds: MAX_ROUNDS,
        })
    }

    /// §3 step 5: every full cell keeps C and sends its excess to the
    /// nearest candidates, all from the state at the start of the round
    /// (sends go to `delta`, receivers are listed in `touched`).
    #[inline(always)]
    fn send_to_nearest(&mut self, round: usize, capacity: f64) {
        let senders = std::mem::take(&mut self.senders);
        for &p in &senders {
            let excess = self.v[p] - capacity;
            self.v[p] = capacity;
            if excess > 0.0 {
                if round == 0 {
                    self.route::<false>(p, excess);
                } else {
                    self.route::<true>(p, excess);
                }
            }
        }
        self.senders = senders;
        if round == 0 {
            // Every full cell sent, so the receivers are (nearly) all
            // the candidates: list those rather than each receipt.
            self.n_touched = self.cand.list(&mut self.touched);
        }
    }

    /// `docs/hele-shaw.md`, the routing step: every full cell keeps C and
    /// sends its pressure across each face to a receiver.
    fn send_by_pressure(&mut self, capacity: f64) {
        self.stats.senders += self.senders.len() as u64;
        let cells = Cells {
            full: &self.full,
            void: &self.void,
            full_cells: &self.full_cells,
            senders: &self.senders,
        };
        self.n_touched = self.pressure.flow(
            &cells,
            &mut self.v,
            capacity,
            &mut self.delta,
            &mut self.touched,
        );
    }

    /// Marks `cells` full and updates candidates and voids (spec §3 steps 2
    /// and 4). Air is flooded again only if some new full cell is not a
    /// simple point, i.e. its non-full 4-neighbours are not connected
    /// around it, the only way the air can split.
    fn add_full(&mut self, cells: &[usize]) {
        self.full_cells.extend_from_slice(cells);
        let mut may_split = false;
        for &p in cells {
            may_split |= !self.is_simple(p);
            self.full[p] = true;
            self.mark_row_bits(p);
            // A void whose trapped material fills at a lower gap is full,
            // not a void, from now on (the void set is of non-full cells).
            self.void[p] = false;
        }
        for &p in cells {
            self.cand.set(p, false);
            for q in [p - 1, p + 1, p - self.w, p + self.w] {
                if !self.full[q] && !self.void[q] {
                    self.cand.set(q, true);
                }
            }
        }
        if may_split {
            self.flood_voids();
        }
    }

    /// Keeps the row words of the full and void cells in step with `p`
    /// turning full.
    fn mark_row_bits(&mut self, p: usize) {
        let (x, y) = self.cand.xy(p);
        let (i, bit) = (y * self.words + x / 64, 1u64 << (x % 64));
        self.full_rows[i] |= bit;
        self.void_rows[i] &= !bit;
    }

    /// True when making `p` full keeps its non-full 4-neighbours connected
    /// through its 8-neighbourhood (4-steps around the ring).
    fn is_simple(&self, p: usize) -> bool {
        let w = self.w;
        // The ring in order: N, NE, E, SE, S, SW, W, NW.
        let ring = [
            p + w,
            p + w + 1,
            p + 1,
            p + 1 - w,
            p - w,
            p - w - 1,
            p - 1,
            p - 1 + w,
        ];
        let open = ring
            .iter()
            .enumerate()
            .fold(0u8, |m, (k, &q)| m | ((!self.full[q]) as u8) << k);
        SIMPLE[open as usize]
    }

    /// Floods the air from the sink ring and records newly sealed voids
    /// (§3 step 2).
    fn flood_voids(&mut self) {
        self.stats.floods += 1;
        self.flood_voids_in_rows();
    }

    /// [`Squeeze::flood_voids`] on the row words: the air grown a whole row
    /// at a time (every run of open cells that touches air in the rows
    /// above or below, [`fill_row`]); a row that grew puts its neighbours
    /// back on the list, until nothing changes.
    fn flood_voids_in_rows(&mut self) {
        let (w, h, words) = (self.w, self.h, self.words);
        // The grid's columns in word `k`, and those of the sink ring.
        let all = |k: usize| u64::MAX >> (64 - (w - 64 * k).min(64));
        let ring = |k: usize| (k == 0) as u64 | (((w - 1) / 64 == k) as u64) << ((w - 1) % 64);
        let (air, open) = (&mut self.air_rows, &mut self.open_rows);
        for y in 0..h {
            for k in 0..words {
                let i = y * words + k;
                open[i] = all(k) & !self.full_rows[i];
                air[i] = if y == 0 || y == h - 1 {
                    all(k)
                } else {
                    open[i] & ring(k)
                };
            }
        }
        // Vents are outside air, full or not: air passes them as it passes
        // the ring, so they are open and air from the start.
        for (i, &v) in self.vent_rows.iter().enumerate() {
            open[i] |= v;
            air[i] |= v;
        }
        // The rows still to grow; `air` (the cell flags of the other flood)
        // serves as their "listed" flags here.
        let (rows, listed) = (&mut self.stack, &mut self.air);
        let (seed, grown) = (&mut self.row_seed, &mut self.row_grown);
        rows.clear();
        for y in 1..h - 1 {
            rows.push(y);
            listed[y] = true;
        }
        while let Some(y) = rows.pop() {
            listed[y] = false;
            let row = y * words..(y + 1) * words;
            for k in 0..words {
                let i = y * words + k;
                seed[k] = air[i] | (air[i - words] | air[i + words]) & open[i];
            }
            fill_row(seed, &open[row.clone()], grown);
            if grown[..] != air[row.clone()] {
                air[row].copy_from_slice(grown);
                for next in [y - 1, y + 1] {
                    if next >= 1 && next < h - 1 && !listed[next] {
                        listed[next] = true;
                        rows.push(next);
                    }
                }
            }
        }
        for y in 1..h - 1 {
            for k in 0..words {
                let i = y * words + k;
                let void = open[i] & all(k) & !ring(k) & !air[i];
                let old = self.void_rows[i];
                if void == old {
                    continue;
                }
                let first = y * w + 64 * k; // the cell of bit 0
                // Voids end only when the whole state is rebuilt (the gap rose).
                let mut gone = old & !void;
                while gone != 0 {
                    self.void[first + gone.trailing_zeros() as usize] = false;
                    gone &= gone - 1;
                }
                let mut sealed = void & !old;
                while sealed != 0 {
                    let p = first + sealed.trailing_zeros() as usize;
                    sealed &= sealed - 1;
                    self.void[p] = true;
                    self.sealed_cells += 1;
                    self.cand.set(p, false);
                }
                self.void_rows[i] = void;
            }
        }
    }

    /// Lists the full cells, and the wet ones: non-full cells with material.
    fn rebuild_lists(&mut self) {
        self.full_cells.clear();
        self.wet.clear();
        for p in 0..self.v.len() {
            self.is_wet[p] = false;
            if !self.interior[p] {
                continue;
            }
            if self.full[p] {
                self.full_cells.push(p);
            } else if self.v[p] > 0.0 {
                self.is_wet[p] = true;
                self.wet.push(p);
            }
        }
    }

    /// Rebuilds candidates and voids from the full cells alone.
    fn rebuild_candidates_and_voids(&mut self) {
        self.cand.forget_depths(); // full cells may have turned non-full
        self.flood_voids();
        for p in 0..self.v.len() {
            let receiver = !self.full[p] && !self.void[p];
            let cand = receiver && self.next_to_full(p);
            self.cand.set(p, cand);
        }
    }

    fn next_to_full(&self, p: usize) -> bool {
        let (x, y) = (p % self.w, p / self.w);
        (x > 0 && self.full[p - 1])
            || (x + 1 < self.w && self.full[p + 1])
            || (y > 0 && self.full[p - self.w])
            || (y + 1 < self.h && self.full[p + self.w])
    }

    /// Marks the non-full cells 4-connected to the sink ring through
    /// non-full cells, cell by cell: the reference for the flood by rows.
    #[cfg(test)]
    fn flood_air(&mut self) {
        // The ring is air; the flood starts from the interior cells next to
        // it, so every cell on the stack is interior and has 4 neighbours.
        for p in 0..self.v.len() {
            self.air[p] = !self.interior[p];
        }
        self.stack.clear();
        let (nx, ny, w) = (self.grid.nx, self.grid.ny, self.w);
        for iy in 0..ny {
            for ix in 0..nx {
                if ix == 0 || iy == 0 || ix + 1 == nx || iy + 1 == ny {
                    let p = (iy + 1) * w + ix + 1;
                    if !self.full[p] && !self.air[p] {
                        self.air[p] = true;
                        self.stack.push(p);
                    }
                }
            }
        }
        // Vents are outside air too (`docs/model.md §1`), full or not.
        for p in 0..self.vent.len() {
            if self.vent[p] && !self.air[p] {
                self.air[p] = true;
                self.stack.push(p);
            }
        }
        while let Some(p) = self.stack.pop() {
            for q in [p - 1, p + 1, p - w, p + w] {
                if !self.air[q] && !self.full[q] {
                    self.air[q] = true;
                    self.stack.push(q);
                }
            }
        }
    }

    /// Sends `excess` from full cell `p` to the candidates within
    /// `d_min + 3τ`, weights `exp(−(d − d_min)/τ)` normalised (spec §3 step 5).
    /// `TRACK` lists each receiver in `touched` (the first round lists the
    /// candidates instead).
    #[inline(always)]
    fn route<const TRACK: bool>(&mut self, p: usize, excess: f64) {
        self.stats.senders += 1;
        let (delta, touched, n) = (&mut self.delta, &mut self.touched, self.n_touched);
        let listed = match self.cand.kernel_of(p, &mut self.kernel) {
            Kernel::Near(k) => {
                // The common case: a sender at the front.
                let share = excess / k.total;
                self.stats.kernel_entries += k.entries as u64;
                self.n_touched = scatter::<TRACK>(delta, touched, n, p, share, &[k.bits], |i| {
                    (k.offset[i % 64], k.weight[i % 64])
                });
                return;
            }
            Kernel::Packed(k) => {
                self.stats.kernel_entries += k.entries as u64;
                self.n_touched = scatter_packed::<TRACK, _, _>(delta, touched, n, p, excess, &k);
                return;
            }
            Kernel::Wide(k) => {
                self.stats.kernel_entries += k.entries as u64;
                self.n_touched = scatter_packed::<TRACK, _, _>(delta, touched, n, p, excess, &k);
                return;
            }
            Kernel::Listed(listed) => listed,
        };
        let (total, kernel) = (listed.total, &self.kernel[..listed.entries]);
        self.stats.kernel_entries += kernel.len() as u64;
        if kernel.is_empty() {
            // Unreachable (a full region always borders air), but never
            // lose material silently: the cell keeps its excess.
            self.v[p] += excess;
            return;
        }
        let share = excess / total;
        let (delta, touched, mut n) = (&mut self.delta, &mut self.touched, self.n_touched);
        for &(q, weight) in kernel {
            receive::<TRACK>(delta, touched, &mut n, q, share * weight);
        }
        self.n_touched = n;
    }
}

/// Whether [`Squeeze::run`] may use BMI1, BMI2 and LZCNT.
fn has_bit_instructions() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("lzcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Adds `share ×` the weight of every set bit of `words` to `delta` at `p`
/// plus the bit's offset (`entry(64k + i)` for bit `i` of word `k`).
/// `TRACK` lists each first receipt in `touched` from slot `n`; returns the
/// new count.
#[inline(always)]
fn scatter<const TRACK: bool>(
    delta: &mut [f64],
    touched: &mut [usize],
    mut n: usize,
    p: usize,
    share: f64,
    words: &[u64],
    entry: impl Fn(usize) -> (i32, f64),
) -> usize {
    for (k, &word) in words.iter().enumerate() {
        let mut bits = word;
        while bits != 0 {
            let (offset, weight) = entry(k * 64 + bits.trailing_zeros() as usize);
            bits &= bits - 1;
            let q = p.wrapping_add_signed(offset as isize);
            receive::<TRACK>(delta, touched, &mut n, q, share * weight);
        }
    }
    n
}

/// [`scatter`] of `excess` over a packed kernel.
#[inline(always)]
fn scatter_packed<const TRACK: bool, const W: usize, const N: usize>(
    delta: &mut [f64],
    touched: &mut [usize],
    n: usize,
    p: usize,
    excess: f64,
    k: &PackedKernel<W, N>,
) -> usize {
    let share = excess / k.total;
    scatter::<TRACK>(delta, touched, n, p, share, &k.bits, |i| k.entry(i))
}

/// Adds `amount` to `delta[q]`; `TRACK` lists `q` in `touched` at slot `n`
/// if this is its first receipt of the round. Branch-free: the slot is
/// always written and kept only for a first receipt (a cell not yet
/// touched holds +0.0; a receipt is positive).
#[inline(always)]
fn receive<const TRACK: bool>(
    delta: &mut [f64],
    touched: &mut [usize],
    n: &mut usize,
    q: usize,
    amount: f64,
) {
    if TRACK {
        touched[*n] = q;
        *n += (delta[q].to_bits() == 0) as usize;
    }
    delta[q] += amount;
}

/// [`Squeeze::is_simple`] by the open cells of the ring around a cell (bit
/// `k` for ring position `k`: N, NE, E, SE, S, SW, W, NW, so consecutive
/// positions are 4-adjacent and even ones are the 4-neighbours): true when
/// at most one run of open cells around the ring holds a 4-neighbour.
static SIMPLE: [bool; 256] = {
    let mut table = [false; 256];
    let mut open = 0;
    while open < 256 {
        let start = {
            let mut k = 0;
            while k < 8 && open >> k & 1 == 1 {
                k += 1;
            }
            k
        };
        table[open] = if start == 8 {
            true // all around is open: one run
        } else {
            let (mut runs, mut in_run, mut has_neighbour) = (0, false, false);
            let mut step = 1;
            while step <= 8 {
                let k = (start + step) % 8;
                if open >> k & 1 == 1 {
                    in_run = true;
                    has_neighbour |= k % 2 == 0;
                } else if in_run {
                    runs += has_neighbour as usize;
                    in_run = false;
                    has_neighbour = false;
                }
                step += 1;
            }
            runs <= 1
        };
        open += 1;
    }
    table
};

/// [`fill_runs`] on a row of words (bit `i` of word `k` for column
/// `64k + i`) into `out`: word by word, a run that reaches a word's end
/// carried into the next word up, then into the next word down.
fn fill_row(seed: &[u64], open: &[u64], out: &mut [u64]) {
    let mut carry = 0;
    for k in 0..open.len() {
        out[k] = fill_runs(seed[k] | carry, open[k]);
        carry = out[k] >> 63;
    }
    let mut carry = 0;
    for k in (0..open.len()).rev() {
        if carry != 0 {
            out[k] = fill_runs(out[k] | carry << 63, open[k]);
        }
        carry = out[k] & 1;
    }
}

/// The bits of `open` in every run of consecutive `open` bits that holds a
/// bit of `seed` (Kogge-Stone fills up and down: six doubling steps each).
fn fill_runs(seed: u64, open: u64) -> u64 {
    let (mut up, mut down) = (seed & open, seed & open);
    let (mut pass_up, mut pass_down) = (open, open);
    for shift in [1, 2, 4, 8, 16, 32] {
        up |= pass_up & (up << shift);
        pass_up &= pass_up << shift;
        down |= pass_down & (down >> shift);
        pass_down &= pass_down >> shift;
    }
    up | down
}

#[cfg(test)]
mod tests {
    use super::{Squeeze, fill_runs};
    use crate::product::Grid;

    /// Marsaglia's xorshift64 from `state` (not 0).
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// The simple-point table against its definition, by a flood on the
    /// 3×3 neighbourhood without its centre: the open 4-neighbours are
    /// simple when one 4-connected flood through open cells reaches them all.
    #[test]
    fn the_simple_point_table_matches_a_flood_of_the_ring() {
        // Ring positions N, NE, E, SE, S, SW, W, NW as (dx, dy), N = +y.
        let at = [
            (0, 1),
            (1, 1),
            (1, 0),
            (1, -1),
            (0, -1),
            (-1, -1),
            (-1, 0),
            (-1, 1),
        ];
        for open in 0..256usize {
            let is_open = |c: (i32, i32)| (0..8).any(|k| at[k] == c && open >> k & 1 == 1);
            let neighbours: Vec<(i32, i32)> = [(0, 1), (1, 0), (0, -1), (-1, 0)]
                .into_iter()
                .filter(|&c| is_open(c))
                .collect();
            let mut seen = neighbours.first().copied().into_iter().collect::<Vec<_>>();
            let mut k = 0;
            while k < seen.len() {
                let (x, y) = seen[k];
                for next in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)] {
                    if next != (0, 0) && is_open(next) && !seen.contains(&next) {
                        seen.push(next);
                    }
                }
                k += 1;
            }
            let connected = neighbours.iter().all(|c| seen.contains(c));
            assert_eq!(super::SIMPLE[open], connected, "ring pattern {open:08b}");
        }
    }

    /// The air flooded by rows and by the cell-by-cell flood agree on
    /// random full cells (rings, blobs, scattered cells), on rows of one
    /// word and of several (padded widths 42, 64, 65, 128 and 142).
    #[test]
    fn both_air_floods_find_the_same_voids() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut with_voids = 0;
        for case in 0..500 {
            let grid = Grid {
                nx: [40, 62, 63, 126, 140][case % 5],
                ny: 23,
                cell: 0.5,
            };
            let mut by_rows = Squeeze::new(grid);
            let density = 2 + case / 5 % 5; // about 1/8 to 5/8 of the cells full
            for p in 0..by_rows.v.len() {
                if by_rows.interior[p] && (next() % 8) < density as u64 {
                    by_rows.full[p] = true;
                    by_rows.mark_row_bits(p);
                }
            }
            let mut by_cells = by_rows.clone();
            by_rows.flood_voids_in_rows();
            by_cells.flood_air();
            for p in 0..by_cells.v.len() {
                let void = by_cells.interior[p] && !by_cells.full[p] && !by_cells.air[p];
                assert_eq!(by_rows.void[p], void, "case {case}, cell {p}");
            }
            let voids = by_rows.void.iter().filter(|&&v| v).count();
            assert_eq!(by_rows.sealed_cells, voids, "case {case}");
            with_voids += (voids > 0) as usize;
        }
        assert!(with_voids > 80, "only {with_voids} cases trap air");
    }

    /// On rows of several words, the squeeze through every route of
    /// `kernel_of` gives the same bits as through the listing that such
    /// rows took before (`Candidates::list_wide`, each distance and weight
    /// computed): every checkpoint's material and voids, the loss, and the
    /// work but for its routes. Discs and lines of random material, spread
    /// far enough for every route and for trapped air.
    #[test]
    fn wide_rows_give_the_bits_of_the_listing() {
        let mut random = xorshift(0x6a09_e667_f3bc_c909);
        let mut next = move |n: u64| random() % n;
        for (case, nx) in [63, 70, 131, 150].into_iter().enumerate() {
            let grid = Grid {
                nx,
                ny: 37,
                cell: 0.5,
            };
            let mut v0 = vec![0.0; grid.nx * grid.ny];
            for _ in 0..2 + case {
                let (cx, cy) = (next(nx as u64) as i64, next(37) as i64);
                let (r, line) = (2 + next(5) as i64, next(2) == 0);
                for (c, v) in v0.iter_mut().enumerate() {
                    let (x, y) = ((c % grid.nx) as i64, (c / grid.nx) as i64);
                    let on = if line {
                        (y - cy).abs() <= 1 && (x - cx).abs() <= 4 * r
                    } else {
                        (x - cx).pow(2) + (y - cy).pow(2) <= r * r
                    };
                    if on {
                        *v += 0.1 + 0.01 * next(10) as f64;
                    }
                }
            }
            let runs = [false, true].map(|reference| {
                let mut squeeze = Squeeze::new(grid);
                squeeze.cand.reference = reference;
                squeeze.run(&v0, &[0.06, 0.03], 32).expect("settles");
                squeeze
            });
            let [fast, listed] = &runs;
            assert!(fast.stats.senders > 2000, "case {case}: {:?}", fast.stats);
            assert_eq!(fast.stats.senders, listed.stats.senders, "case {case}");
            assert_eq!(fast.stats.rounds, listed.stats.rounds, "case {case}");
            assert_eq!(fast.sealed_cells, listed.sealed_cells, "case {case}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            for (a, b) in fast.checkpoints.iter().zip(&listed.checkpoints) {
                assert!(bits(&a.v) == bits(&b.v), "case {case}, gap {}", a.gap_mm);
                assert_eq!(a.voids, b.voids, "case {case}");
                assert_eq!(
                    a.lost_in_squeeze_mm3.to_bits(),
                    b.lost_in_squeeze_mm3.to_bits(),
                    "case {case}"
                );
            }
        }
    }

    /// Every kernel of squeezes that spread discs of material far (senders
    /// up to 20 cells behind the front, so every route of `kernel_of`;
    /// fronts that meet and trap air) is the plain listing of the
    /// candidates in reach. Most senders skip their window, deep the last
    /// time they sent.
    #[test]
    fn every_kernel_of_a_squeeze_is_the_plain_listing() {
        let grid = Grid {
            nx: 50,
            ny: 44,
            cell: 0.5,
        };
        let mut random = xorshift(0x853c_49e6_748f_ea9b);
        let mut next = move |n: u64| random() % n;
        let mut skipped = 0;
        for case in 0..4 {
            let mut v0 = vec![0.0; grid.nx * grid.ny];
            for _ in 0..1 + case {
                let (cx, cy, r) = (next(50) as i64, next(44) as i64, 2 + next(4) as i64);
                for (c, v) in v0.iter_mut().enumerate() {
                    let (x, y) = ((c % grid.nx) as i64, (c / grid.nx) as i64);
                    if (x - cx).pow(2) + (y - cy).pow(2) <= r * r {
                        *v += 0.1 + 0.01 * next(10) as f64;
                    }
                }
            }
            let mut squeeze = Squeeze::new(grid);
            squeeze.cand.check = Some(0);
            squeeze.run(&v0, &[0.02], 32).expect("settles");
            skipped += squeeze.cand.check.unwrap_or(0);
        }
        assert!(skipped > 1000, "only {skipped} senders skipped the window");
    }

    /// The squeeze compiled for the bit-manipulation instructions gives the
    /// same bits as the one for any CPU (where the CPU has them).
    #[test]
    fn both_builds_of_the_squeeze_agree() {
        if !super::has_bit_instructions() {
            return; // only the build for any CPU can run here
        }
        let grid = Grid {
            nx: 50,
            ny: 44,
            cell: 0.5,
        };
        let v0: Vec<f64> = (0..grid.nx * grid.ny)
            .map(|c| {
                let (x, y) = ((c % grid.nx) as f64, (c / grid.nx) as f64);
                let ring = ((x - 25.0).hypot(y - 22.0) - 12.0).abs();
                let line = (y - 0.6 * x - 5.0).abs();
                if ring < 1.5 || line < 1.0 { 0.12 } else { 0.0 }
            })
            .collect();
        let mut runs = [true, false].map(|bit_instructions| {
            let mut squeeze = Squeeze::new(grid);
            squeeze.bit_instructions = bit_instructions;
            squeeze.run(&v0, &[0.05, 0.02], 32).expect("settles");
            squeeze
        });
        let [fast, any] = &mut runs;
        assert!(fast.stats.senders > 1000, "{:?}", fast.stats);
        assert_eq!(fast.stats, any.stats);
        assert_eq!(fast.sealed_cells, any.sealed_cells);
        for (a, b) in fast.checkpoints.iter().zip(&any.checkpoints) {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.v), bits(&b.v));
            assert_eq!(a.voids, b.voids);
            assert_eq!(
                a.lost_in_squeeze_mm3.to_bits(),
                b.lost_in_squeeze_mm3.to_bits()
            );
        }
    }

    /// Each run of open bits by hand: kept whole when it holds a seed.
    fn fill_by_runs(seed: u64, open: u64) -> u64 {
        let mut out = 0;
        let mut x = 0;
        while x < 64 {
            if open >> x & 1 == 0 {
                x += 1;
                continue;
            }
            let start = x;
            while x < 64 && open >> x & 1 == 1 {
                x += 1;
            }
            let run = (u64::MAX >> (64 - (x - start))) << start;
            if seed & run != 0 {
                out |= run;
            }
        }
        out
    }

    #[test]
    fn fill_runs_keeps_every_seeded_run_whole() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20_000 {
            let (open, seed) = (next() | next(), next() & next() & next());
            assert_eq!(
                fill_runs(seed, open),
                fill_by_runs(seed, open),
                "open {open:#x} seed {seed:#x}"
            );
        }
        assert_eq!(fill_runs(1, u64::MAX), u64::MAX);
        assert_eq!(fill_runs(1 << 63, u64::MAX), u64::MAX);
    }
}
