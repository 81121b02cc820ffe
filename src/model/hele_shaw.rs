//! The Hele-Shaw routing step (`docs/hele-shaw.md`, "The routing step"):
//! a round's excess leaves the full cells down the pressure gradient of a
//! thin-gap flow instead of going to the nearest front.
//!
//! The pressure solves a discrete Poisson problem on the full cells with
//! the receivers at zero pressure. The systems are small (a few hundred
//! to about a thousand unknowns in a few dozen rows), and Jacobi CG needed
//! 60–190 iterations a solve for the spec's `1e-13·‖b‖`, so it is solved
//! directly (`Envelope`): the unknowns numbered along the shorter side
//! of the rows' box, so that a cell's neighbours are at most about a
//! column away in the numbering and the Cholesky factor's envelope (which
//! Cholesky does not fill outside) holds about `n · rows` entries. A round
//! adds few full cells, and the factor's rows before the first cell that
//! differs from the last system's numbering are kept, bit for bit what a
//! factor from scratch would give. So that this is most of the factor, a
//! system keeps the last one's numbering and numbers only its new cells
//! after the old ones (only their rows are factored), as long as the
//! envelope stays within `GROWTH` (1.5) times that of the cells numbered
//! afresh; past that, they are numbered afresh. The numbering thus depends
//! on the squeeze's earlier rounds (never on an earlier squeeze: the
//! factor is forgotten at a reset). The factor runs two rows at a time,
//! so that their short dot products overlap (the same operations, in the
//! same order, as row by row).
//!
//! Conjugate gradient then starts from the direct solution and checks the
//! true residual against the tolerance; it iterates only if the direct
//! solve falls short (it does not on the fixtures) or could not run (its
//! factor over the memory budget, a pivot not positive), in which case it
//! is Jacobi-preconditioned CG from a warm start as before: the last
//! round's pressure (the last gap's first round's, in a gap's first
//! round), scaled by the α minimising `‖b − αAx‖`. CG works matrix-free on
//! the padded grid's flat buffers: every vector is zero outside the full
//! cells, so the operator is one 5-point stencil over the rows that hold
//! full cells; its kernels sum in eight fixed lanes (AVX2, or the same
//! operations one lane at a time: the same bits). Every buffer lives here
//! and is reused: no allocation per round. Nothing carries over from one
//! squeeze to the next ([`Pressure::reset`]).

/// Relative residual the pressure is solved to (spec: `1e-13·‖b‖`).
const TOLERANCE: f64 = 1e-13;

/// What the pressure solves of the last squeeze cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolveStats {
    pub solves: u64,
    pub iterations: u64,
}

/// Which pressure solver runs (to compare them on the same systems).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Solver {
    /// The direct solve (CG only checks its residual, and improves it
    /// where it falls short of the tolerance).
    #[default]
    Direct,
    /// Jacobi-preconditioned CG from the warm start.
    Cg,
}

/// The pressure solver's buffers for one padded grid.
#[derive(Debug, Clone, Default)]
pub struct Pressure {
    w: usize,
    /// The pressure of the last round (the warm start), zero outside `F`.
    phi: Vec<f64>,
    /// Excess per full cell, zero elsewhere.
    b: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    q: Vec<f64>,
    /// Faces of a full cell to full cells or receivers (the diagonal), and
    /// 1.0 on full cells (the stencil's mask); both zero elsewhere.
    open_faces: Vec<f64>,
    inv_open_faces: Vec<f64>,
    mask: Vec<f64>,
    /// Void cells that take material this round (spec rule 2).
    yielding: Vec<bool>,
    /// Flags and stack of the component search of rule 2.
    seen: Vec<bool>,
    stack: Vec<usize>,
    component: Vec<usize>,
    listed: Vec<bool>,
    /// The pressure of the last gap's first round (the warm start of the
    /// next gap's first round), zero outside the cells full then.
    phi_first: Vec<f64>,
    /// The capacity of the last round (a new one starts a gap).
    last_capacity: f64,
    /// Rows `[lo, hi)` (as cell indices) that have held full cells since
    /// the last reset; every buffer is zero outside them.
    lo: usize,
    hi: usize,
    pub stats: SolveStats,
    /// The CPU has AVX2 (see [`Pressure::solve`]).
    avx2: bool,
    /// The direct solve, tried first.
    envelope: Envelope,
    /// Which solver runs (see [`Solver`]).
    pub solver: Solver,
    /// The systems solved, when recording (the solver benchmark); `None`
    /// otherwise, so the model's loop allocates nothing.
    recorded: Option<Vec<System>>,
}

/// One pressure system as the squeeze solved it, for comparing solvers on
/// the very systems the model meets: on rows `[lo, lo + n)` of the padded
/// grid `w` wide, the stencil's diagonal (`open_faces`) and mask, the
/// excess `b`, the warm start and our solution (all zero outside the full
/// cells).
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub w: usize,
    pub lo: usize,
    pub open_faces: Vec<f64>,
    pub mask: Vec<f64>,
    pub b: Vec<f64>,
    pub start: Vec<f64>,
    pub solution: Vec<f64>,
}

impl System {
    /// The full cells (unknowns), as offsets into the system's rows.
    pub fn unknowns(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.mask.len()).filter(|&i| self.mask[i] != 0.0)
    }

    /// `‖b − Aφ‖ / ‖b‖` of `phi` (values on the system's rows).
    pub fn relative_residual(&self, phi: &[f64]) -> f64 {
        let w = self.w;
        let (mut r2, mut b2) = (0.0, 0.0);
        for i in self.unknowns() {
            let at = |j: Option<usize>| j.and_then(|j| phi.get(j)).copied().unwrap_or(0.0);
            let around =
                at(i.checked_sub(1)) + at(Some(i + 1)) + at(i.checked_sub(w)) + at(Some(i + w));
            let r = self.b[i] - (self.open_faces[i] * phi[i] - around);
            r2 += r * r;
            b2 += self.b[i] * self.b[i];
        }
        if b2 > 0.0 {
            (r2 / b2).sqrt()
        } else {
            r2.sqrt()
        }
    }

    /// Solves the system again with `pressure`'s solver ([`Solver`]: the
    /// direct solve checked by CG, or Jacobi CG from the same warm start),
    /// a solver for a grid at least as large; returns the CG iterations.
    /// The solution is then in [`System::solution_in`].
    pub fn solve_with(&self, pressure: &mut Pressure) -> u64 {
        let (lo, n) = (self.lo, self.mask.len());
        pressure.reset();
        pressure.open_faces[lo..lo + n].copy_from_slice(&self.open_faces);
        pressure.mask[lo..lo + n].copy_from_slice(&self.mask);
        pressure.b[lo..lo + n].copy_from_slice(&self.b);
        pressure.phi[lo..lo + n].copy_from_slice(&self.start);
        for i in lo..lo + n {
            let f = pressure.open_faces[i];
            pressure.inv_open_faces[i] = if f > 0.0 { 1.0 / f } else { 0.0 };
        }
        (pressure.lo, pressure.hi) = (lo, lo + n);
        pressure.solve(lo, lo + n);
        pressure.stats.iterations
    }

    /// The solution [`System::solve_with`] left in `pressure`.
    pub fn solution_in<'p>(&self, pressure: &'p Pressure) -> &'p [f64] {
        &pressure.phi[self.lo..self.lo + self.mask.len()]
    }
}

/// The cell sets of the round, as the squeeze holds them (padded grid).
pub struct Cells<'a> {
    pub full: &'a [bool],
    pub void: &'a [bool],
    pub full_cells: &'a [usize],
    /// The full cells with excess (`V > C`).
    pub senders: &'a [usize],
}

impl Pressure {
    /// Buffers for a padded grid `w × h`.
    pub fn new(w: usize, h: usize) -> Pressure {
        let n = w * h;
        Pressure {
            w,
            phi: vec![0.0; n],
            b: vec![0.0; n],
            r: vec![0.0; n],
            z: vec![0.0; n],
            d: vec![0.0; n],
            q: vec![0.0; n],
            open_faces: vec![0.0; n],
            inv_open_faces: vec![0.0; n],
            mask: vec![0.0; n],
            yielding: vec![false; n],
            seen: vec![false; n],
            stack: Vec::with_capacity(n),
            component: Vec::with_capacity(n),
            listed: vec![false; n],
            phi_first: vec![0.0; n],
            last_capacity: f64::NAN,
            lo: n,
            hi: 0,
            stats: SolveStats::default(),
            avx2: has_avx2(),
            envelope: Envelope::new(n),
            solver: Solver::default(),
            recorded: None,
        }
    }

    /// Starts (or stops) keeping every system solved, for
    /// [`Pressure::take_recorded`].
    pub fn record(&mut self, on: bool) {
        self.recorded = on.then(Vec::new);
    }

    /// The systems kept since recording started (or was last taken).
    pub fn take_recorded(&mut self) -> Vec<System> {
        self.recorded
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Forgets the warm start: a squeeze depends only on its own input.
    pub fn reset(&mut self) {
        let (lo, hi) = (self.lo, self.hi);
        if lo < hi {
            for buf in [
                &mut self.phi,
                &mut self.phi_first,
                &mut self.b,
                &mut self.r,
                &mut self.z,
                &mut self.d,
                &mut self.q,
                &mut self.open_faces,
                &mut self.inv_open_faces,
                &mut self.mask,
            ] {
                buf[lo..hi].iter_mut().for_each(|x| *x = 0.0);
            }
        }
        self.lo = self.phi.len();
        self.hi = 0;
        self.last_capacity = f64::NAN;
        self.envelope.reset();
        self.stats = SolveStats::default();
    }

    /// One round's steps 1–4 of the spec: sets every sender to `capacity`,
    /// solves the pressure, and adds each full cell's pressure to `delta`
    /// of each neighbouring receiver, listing every receiver once in
    /// `touched`. Returns the number listed.
    pub fn flow(
        &mut self,
        cells: &Cells,
        v: &mut [f64],
        capacity: f64,
        delta: &mut [f64],
        touched: &mut [usize],
    ) -> usize {
        let w = self.w;
        if cells.full_cells.is_empty() {
            return 0;
        }
        // The rows that hold full cells (full cells are interior, so the
        // stencil's p ± w stays inside the padded grid).
        let (mut y_lo, mut y_hi) = (usize::MAX, 0);
        for &p in cells.full_cells {
            let y = p / w;
            y_lo = y_lo.min(y);
            y_hi = y_hi.max(y);
        }
        self.lo = self.lo.min(y_lo * w);
        self.hi = self.hi.max((y_hi + 1) * w);
        let (lo, hi) = (self.lo, self.hi);
        for p in lo..hi {
            self.b[p] = 0.0;
            self.mask[p] = 0.0;
            self.open_faces[p] = 0.0;
            self.inv_open_faces[p] = 0.0;
        }
        for &p in cells.senders {
            let e = v[p] - capacity;
            v[p] = capacity;
            self.b[p] = e;
        }
        self.mark_yielding_voids(cells);
        let receiver =
            |q: usize, yielding: &[bool]| !cells.full[q] && (!cells.void[q] || yielding[q]);
        for &p in cells.full_cells {
            self.mask[p] = 1.0;
            let faces = [p - 1, p + 1, p - w, p + w]
                .into_iter()
                .filter(|&q| cells.full[q] || receiver(q, &self.yielding))
                .count() as f64;
            self.open_faces[p] = faces;
            self.inv_open_faces[p] = 1.0 / faces;
        }
        // Warm start, zero where a cell is not full (the solve scales it):
        // in a gap's first round every full cell sends, as in the last
        // gap's first round, so that round's pressure; in a later round,
        // the last round's.
        let first_round = capacity != self.last_capacity;
        self.last_capacity = capacity;
        if first_round {
            for p in lo..hi {
                self.phi[p] = self.phi_first[p] * self.mask[p];
            }
        } else {
            for p in lo..hi {
                self.phi[p] *= self.mask[p];
            }
        }
        let start = self.recorded.is_some().then(|| self.phi[lo..hi].to_vec());
        self.solve(lo, hi);
        if first_round {
            self.phi_first[lo..hi].copy_from_slice(&self.phi[lo..hi]);
        }
        if let (Some(recorded), Some(start)) = (&mut self.recorded, start) {
            recorded.push(System {
                w,
                lo,
                open_faces: self.open_faces[lo..hi].to_vec(),
                mask: self.mask[lo..hi].to_vec(),
                b: self.b[lo..hi].to_vec(),
                start,
                solution: self.phi[lo..hi].to_vec(),
            });
        }
        // Step 4: the flux across each face to a receiver is the sender's
        // pressure (the receiver's is 0).
        let mut n = 0;
        for &p in cells.full_cells {
            let phi = self.phi[p];
            for q in [p - 1, p + 1, p - w, p + w] {
                if receiver(q, &self.yielding) {
                    if !self.listed[q] {
                        self.listed[q] = true;
                        touched[n] = q;
                        n += 1;
                    }
                    delta[q] += phi;
                }
            }
        }
        for &q in &touched[..n] {
            self.listed[q] = false;
        }
        for &p in &self.component {
            self.yielding[p] = false;
        }
        self.component.clear();
        n
    }

    /// Spec rule 2, "no outlet, air yields": a component of full cells
    /// with no receiver among its 4-neighbours (voids all round) makes its
    /// neighbouring voids receivers for this round. `component` keeps the
    /// yielding cells to clear them after the round.
    fn mark_yielding_voids(&mut self, cells: &Cells) {
        let w = self.w;
        let open = |q: usize| !cells.full[q] && !cells.void[q];
        // Only a full cell next to a void can be in such a component.
        let next_to_void = |p: usize| [p - 1, p + 1, p - w, p + w].iter().any(|&q| cells.void[q]);
        if !cells.full_cells.iter().any(|&p| next_to_void(p)) {
            return;
        }
        let mut yielding = std::mem::take(&mut self.component);
        yielding.clear();
        for &start in cells.full_cells {
            if self.seen[start] || !next_to_void(start) {
                continue;
            }
            // One component by a flood; `stack` keeps its cells to read
            // them again.
            self.stack.clear();
            self.stack.push(start);
            self.seen[start] = true;
            let (mut k, mut outlet) = (0, false);
            while k < self.stack.len() {
                let p = self.stack[k];
                k += 1;
                for q in [p - 1, p + 1, p - w, p + w] {
                    outlet |= open(q);
                    if cells.full[q] && !self.seen[q] {
                        self.seen[q] = true;
                        self.stack.push(q);
                    }
                }
            }
            if !outlet {
                for &p in &self.stack {
                    for q in [p - 1, p + 1, p - w, p + w] {
                        if cells.void[q] && !self.yielding[q] {
                            self.yielding[q] = true;
                            yielding.push(q);
                        }
                    }
                }
            }
        }
        // `seen` back to all false: every full cell reached was flagged.
        for &p in cells.full_cells {
            self.seen[p] = false;
        }
        self.component = yielding;
    }

    /// Preconditioned conjugate gradient on rows `[lo, hi)`, from `phi`,
    /// to `‖b − Aφ‖ ≤ TOLERANCE·‖b‖` (the recursively updated residual,
    /// as SciPy's `cg` tests it).
    fn solve(&mut self, lo: usize, hi: usize) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: the CPU has AVX2 (`avx2`, detected at construction).
            return unsafe { self.solve_avx2(lo, hi) };
        }
        self.solve_with_kernels::<false>(lo, hi)
    }

    /// [`Pressure::solve`] with the AVX2 kernels: four lanes a vector
    /// instead of one. The same additions and products in the same order
    /// (no fused multiply-add), so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_avx2(&mut self, lo: usize, hi: usize) {
        self.solve_with_kernels::<true>(lo, hi)
    }

    #[inline(always)]
    fn solve_with_kernels<const AVX2: bool>(&mut self, lo: usize, hi: usize) {
        self.stats.solves += 1;
        let w = self.w;
        let n = hi - lo;
        // The direct solve; conjugate gradient then only checks (and, if
        // ever needed, improves) its residual.
        let direct = self.solver != Solver::Cg
            && self.envelope.solve(
                w,
                (lo, hi),
                &self.open_faces,
                &self.mask,
                &self.b,
                &mut self.phi,
            );
        let b = &self.b[lo..hi];
        let (b_norm2, _) = kernels::dot2::<AVX2>(b, b, b);
        let tol2 = TOLERANCE * TOLERANCE * b_norm2;
        // The warm start `x` in `phi`, scaled by the α that minimises
        // ‖b − αAx‖ (so the start is never worse than zero): q = Ax,
        // φ = αx, r = b − αq, z = M⁻¹r, d = z.
        kernels::apply_dot::<AVX2>(
            w,
            lo,
            hi,
            &self.open_faces,
            &self.mask,
            &self.phi,
            &mut self.q,
        );
        let (qb, qq) = kernels::dot2::<AVX2>(&self.q[lo..hi], &self.b[lo..hi], &self.q[lo..hi]);
        let scale = if direct {
            1.0 // the direct solution as it is
        } else if qq > 0.0 {
            qb / qq
        } else {
            0.0
        };
        {
            let (phi, r, z, d) = (
                &mut self.phi[lo..hi],
                &mut self.r[lo..hi],
                &mut self.z[lo..hi],
                &mut self.d[lo..hi],
            );
            let (b, q, m) = (
                &self.b[lo..hi],
                &self.q[lo..hi],
                &self.inv_open_faces[lo..hi],
            );
            for i in 0..n {
                phi[i] *= scale;
                r[i] = b[i] - scale * q[i];
                z[i] = r[i] * m[i];
                d[i] = z[i];
            }
        }
        let (mut rr, mut rz) =
            kernels::dot2::<AVX2>(&self.r[lo..hi], &self.r[lo..hi], &self.z[lo..hi]);
        // Far more than CG needs in exact arithmetic (one per unknown).
        let max_iterations = 4 * n + 100;
        let mut iterations = 0;
        while rr > tol2 && iterations < max_iterations {
            iterations += 1;
            let dq = kernels::apply_dot::<AVX2>(
                w,
                lo,
                hi,
                &self.open_faces,
                &self.mask,
                &self.d,
                &mut self.q,
            );
            if dq <= 0.0 {
                break; // d = 0: nothing left to reduce
            }
            let alpha = rz / dq;
            // φ += αd, r −= αq, z = M⁻¹r, and r·r, r·z in the same pass.
            let rz_next;
            (rr, rz_next) = kernels::update::<AVX2>(
                alpha,
                &mut self.phi[lo..hi],
                &mut self.r[lo..hi],
                &mut self.z[lo..hi],
                &self.d[lo..hi],
                &self.q[lo..hi],
                &self.inv_open_faces[lo..hi],
            );
            let beta = rz_next / rz;
            rz = rz_next;
            let (d, z) = (&mut self.d[lo..hi], &self.z[lo..hi]);
            for i in 0..n {
                d[i] = z[i] + beta * d[i];
            }
        }
        self.stats.iterations += iterations as u64;
    }
}

/// Most matrix entries the direct solve keeps (8 MB); a system whose
/// envelope is larger is left to conjugate gradient alone.
const ENVELOPE_BUDGET: usize = 1 << 20;

/// A direct solve of the pressure system: the unknowns numbered along the
/// shorter side of the rows' box (so a cell's neighbours are at most that
/// side's length away in the numbering), and a Cholesky factor kept in its
/// envelope (row `i` from its first neighbour `first[i]` to the diagonal;
/// Cholesky fills no entry outside it).
///
/// Row `i` of the factor depends only on rows `0..=i` of the matrix, and
/// row `i` of the matrix only on the first `i + 1` cells of the numbering
/// and the open faces of cell `i`. So the rows before the first place
/// where this system's numbering or faces differ from the last one's are
/// kept: the same inputs, the same operations, the same bits as a factor
/// from scratch.
#[derive(Debug, Clone, Default)]
struct Envelope {
    /// The full cells in solve order, and the open faces of each, as last
    /// factored (`rows` of them are valid).
    order: Vec<usize>,
    faces: Vec<f64>,
    rows: usize,
    /// This system's numbering, while it is compared with `order`.
    next: Vec<usize>,
    /// The other candidate numbering (the old cells first) and numbers
    /// to measure the envelope of either.
    appended: Vec<usize>,
    scratch: Vec<u32>,
    /// The number of each full cell in `order` (other cells: stale).
    number: Vec<u32>,
    /// Per unknown: first column of its row, and where the row starts in
    /// `factor`.
    first: Vec<usize>,
    start: Vec<usize>,
    /// `1 / L_ii`.
    inv_diag: Vec<f64>,
    /// The right-hand side, then the solution, in solve order.
    y: Vec<f64>,
    factor: Vec<f64>,
}

impl Envelope {
    fn new(cells: usize) -> Envelope {
        Envelope {
            order: Vec::with_capacity(cells),
            faces: Vec::with_capacity(cells),
            rows: 0,
            next: Vec::with_capacity(cells),
            appended: Vec::with_capacity(cells),
            scratch: vec![0; cells],
            number: vec![0; cells],
            first: Vec::with_capacity(cells),
            start: Vec::with_capacity(cells + 1),
            inv_diag: Vec::with_capacity(cells),
            y: Vec::with_capacity(cells),
            factor: Vec::with_capacity(ENVELOPE_BUDGET),
        }
    }

    /// Forgets the factor.
    fn reset(&mut self) {
        self.rows = 0;
    }

    /// Solves `Aφ = b` on rows `[lo, hi)` into `phi` (zero off the
    /// unknowns). Returns false, with `phi` untouched, if the factor
    /// would not fit the budget or a pivot is not positive.
    #[inline(always)]
    fn solve(
        &mut self,
        w: usize,
        (lo, hi): (usize, usize),
        faces: &[f64],
        mask: &[f64],
        b: &[f64],
        phi: &mut [f64],
    ) -> bool {
        // Number the unknowns along the shorter side of the rows' box.
        self.next.clear();
        if (hi - lo) / w <= w {
            for x in 0..w {
                for p in (lo + x..hi).step_by(w) {
                    if mask[p] != 0.0 {
                        self.next.push(p);
                    }
                }
            }
        } else {
            self.next.extend((lo..hi).filter(|&p| mask[p] != 0.0));
        }
        let n = self.next.len();
        // Or the last factor's cells in their order, still unknowns, and
        // the new ones after them in that numbering: the rows of the old
        // cells stay as they are and only the new rows are factored. The
        // new rows reach back to their neighbours' numbers, so the
        // envelope grows; once it is more than `GROWTH` times the one
        // numbered afresh, the cells are numbered afresh.
        if self.rows > 0 {
            let old = self.rows;
            self.appended.clear();
            self.appended.extend(
                self.order[..old]
                    .iter()
                    .copied()
                    .filter(|&p| mask[p] != 0.0),
            );
            for &p in &self.next {
                let j = self.number[p] as usize;
                if !(j < old && self.order[j] == p) {
                    self.appended.push(p);
                }
            }
            let fresh = envelope_size(w, &self.next, &mut self.scratch, mask);
            let grown = envelope_size(w, &self.appended, &mut self.scratch, mask);
            if grown as f64 <= GROWTH * fresh as f64 {
                std::mem::swap(&mut self.next, &mut self.appended);
            }
        }
        // The rows kept: as long as the cells and their faces agree.
        let mut kept = 0;
        let last = self.rows.min(n);
        while kept < last
            && self.next[kept] == self.order[kept]
            && faces[self.next[kept]] == self.faces[kept]
        {
            kept += 1;
        }
        std::mem::swap(&mut self.order, &mut self.next);
        self.rows = 0; // valid again once factored
        for (i, &p) in self.order.iter().enumerate() {
            self.number[p] = i as u32;
        }
        self.faces.truncate(kept);
        self.faces
            .extend(self.order[kept..].iter().map(|&p| faces[p]));
        self.first.truncate(kept);
        self.start.truncate(kept);
        let mut size = if kept > 0 {
            self.start[kept - 1] + kept - self.first[kept - 1]
        } else {
            0
        };
        for i in kept..n {
            let p = self.order[i];
            let mut f = i;
            for q in [p - 1, p + 1, p - w, p + w] {
                if mask[q] != 0.0 {
                    f = f.min(self.number[q] as usize);
                }
            }
            self.first.push(f);
            self.start.push(size);
            size += i - f + 1;
        }
        if size > self.factor.capacity() {
            return false;
        }
        self.start.push(size);
        let done = self.start[kept];
        self.factor.truncate(done);
        self.factor.resize(size, 0.0);
        // The lower triangle of A in the envelope, from row `kept` on.
        for i in kept..n {
            let p = self.order[i];
            let (f, s) = (self.first[i], self.start[i]);
            self.factor[s + i - f] = faces[p];
            for q in [p - 1, p + 1, p - w, p + w] {
                if mask[q] != 0.0 {
                    let j = self.number[q] as usize;
                    if j < i {
                        self.factor[s + j - f] = -1.0;
                    }
                }
            }
        }
        // Row-by-row Cholesky: L_ij = (A_ij − Σ_k L_ik L_jk) / L_jj over
        // the columns both rows hold. Two rows at a time: rows `i` and
        // `i + 1` take their columns `j < i` from the same finished row `j`
        // in one pass (two independent chains of short dot products that
        // overlap), then row `i + 1` its column `i`; every entry is the
        // same dot product, in the same order, as row by row.
        self.inv_diag.truncate(kept);
        let mut i = kept;
        while i < n {
            let (fi, si) = (self.first[i], self.start[i]);
            let (done, rest) = self.factor.split_at_mut(si);
            if i + 1 < n {
                let fi1 = self.first[i + 1];
                let (row, rest) = rest.split_at_mut(i - fi + 1);
                let row1 = &mut rest[..i + 1 - fi1 + 1];
                for j in fi.min(fi1)..i {
                    let (fj, sj) = (self.first[j], self.start[j]);
                    let rj = &done[sj..sj + j - fj];
                    let inv = self.inv_diag[j];
                    if j >= fi {
                        let k0 = fi.max(fj);
                        let s = dot4(&row[k0 - fi..j - fi], &rj[k0 - fj..]);
                        row[j - fi] = (row[j - fi] - s) * inv;
                    }
                    if j >= fi1 {
                        let k0 = fi1.max(fj);
                        let s = dot4(&row1[k0 - fi1..j - fi1], &rj[k0 - fj..]);
                        row1[j - fi1] = (row1[j - fi1] - s) * inv;
                    }
                }
                let off = &row[..i - fi];
                let pivot = row[i - fi] - dot4(off, off);
                if !(pivot > 0.0) {
                    return false;
                }
                let l = pivot.sqrt();
                row[i - fi] = l;
                let inv = 1.0 / l;
                self.inv_diag.push(inv);
                // Row `i + 1`, column `i` (row `i` now finished), and its
                // pivot.
                if i >= fi1 {
                    let k0 = fi1.max(fi);
                    let s = dot4(&row1[k0 - fi1..i - fi1], &row[k0 - fi..i - fi]);
                    row1[i - fi1] = (row1[i - fi1] - s) * inv;
                }
                let off = &row1[..i + 1 - fi1];
                let pivot = row1[i + 1 - fi1] - dot4(off, off);
                if !(pivot > 0.0) {
                    return false;
                }
                let l = pivot.sqrt();
                row1[i + 1 - fi1] = l;
                self.inv_diag.push(1.0 / l);
                i += 2;
            } else {
                let row = &mut rest[..i - fi + 1];
                for j in fi..i {
                    let (fj, sj) = (self.first[j], self.start[j]);
                    let k0 = fi.max(fj);
                    let s = dot4(&row[k0 - fi..j - fi], &done[sj + k0 - fj..sj + j - fj]);
                    row[j - fi] = (row[j - fi] - s) * self.inv_diag[j];
                }
                let off = &row[..i - fi];
                let pivot = row[i - fi] - dot4(off, off);
                if !(pivot > 0.0) {
                    return false;
                }
                let l = pivot.sqrt();
                row[i - fi] = l;
                self.inv_diag.push(1.0 / l);
                i += 1;
            }
        }
        self.rows = n;
        // L y = b, then Lᵀ φ = y.
        self.y.clear();
        for i in 0..n {
            let (fi, si) = (self.first[i], self.start[i]);
            let s = dot4(&self.factor[si..si + i - fi], &self.y[fi..i]);
            let yi = (b[self.order[i]] - s) * self.inv_diag[i];
            self.y.push(yi);
        }
        for i in (0..n).rev() {
            let (fi, si) = (self.first[i], self.start[i]);
            let x = self.y[i] * self.inv_diag[i];
            self.y[i] = x;
            let (y, row) = (&mut self.y[fi..i], &self.factor[si..si + i - fi]);
            for k in 0..y.len() {
                y[k] -= row[k] * x;
            }
        }
        for (i, &p) in self.order.iter().enumerate() {
            phi[p] = self.y[i];
        }
        true
    }
}

/// How much larger than the envelope of the cells numbered afresh the
/// envelope of the numbering that keeps the last factor's rows may grow.
const GROWTH: f64 = 1.5;

/// The entries of the envelope of the unknowns numbered by `order`
/// (`number` is overwritten with the numbers).
#[inline(always)]
fn envelope_size(w: usize, order: &[usize], number: &mut [u32], mask: &[f64]) -> usize {
    for (i, &p) in order.iter().enumerate() {
        number[p] = i as u32;
    }
    let mut size = 0;
    for (i, &p) in order.iter().enumerate() {
        let mut f = i;
        for q in [p - 1, p + 1, p - w, p + w] {
            if mask[q] != 0.0 {
                f = f.min(number[q] as usize);
            }
        }
        size += i - f + 1;
    }
    size
}

/// `a · b` in four interleaved sums, then the rest in order (a fixed
/// order: the same bits on every run and in both builds).
#[inline(always)]
fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let b = &b[..n];
    let (a_c, a_t) = a.as_chunks::<4>();
    let (b_c, b_t) = b.as_chunks::<4>();
    let mut s = [0.0; 4];
    for (x, y) in a_c.iter().zip(b_c) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    let mut tail = (s[0] + s[2]) + (s[1] + s[3]);
    for (x, y) in a_t.iter().zip(b_t) {
        tail += x * y;
    }
    tail
}

/// Whether [`Pressure::solve`] may use AVX2.
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The loops of the solve that sum. A sum runs in eight interleaved
/// accumulators (two AVX2 vectors: independent additions that hide their
/// latency), element `i` into lane `i % 8`, added up at the end in a fixed
/// tree and then the elements past the last whole eight in order. The
/// portable kernels do the very same operations one lane at a time, so
/// both give the same bits.
mod kernels {
    const LANES: usize = 8;

    /// The lanes added up: `(s_k + s_{k+4})` as one vector, then
    /// `(c_0 + c_2) + (c_1 + c_3)`.
    #[inline(always)]
    fn fold(s: &[f64; LANES]) -> f64 {
        let c = [s[0] + s[4], s[1] + s[5], s[2] + s[6], s[3] + s[7]];
        (c[0] + c[2]) + (c[1] + c[3])
    }

    /// `y = A x` on rows `[lo, hi)` (`open_faces·x − mask·(sum of the four
    /// neighbours)`, which is the spec's operator because `x` is zero
    /// outside the full cells); returns `x · y`.
    #[inline(always)]
    pub fn apply_dot<const AVX2: bool>(
        w: usize,
        lo: usize,
        hi: usize,
        faces: &[f64],
        mask: &[f64],
        x: &[f64],
        y: &mut [f64],
    ) -> f64 {
        let n = hi - lo;
        let (left, right) = (&x[lo - 1..hi - 1], &x[lo + 1..hi + 1]);
        let (below, above) = (&x[lo - w..hi - w], &x[lo + w..hi + w]);
        let (centre, faces, mask, y) = (&x[lo..hi], &faces[lo..hi], &mask[lo..hi], &mut y[lo..hi]);
        let whole = n / LANES * LANES;
        let mut s = [0.0; LANES];
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: AVX2 is there (the caller's `AVX2`); every access
            // is below `whole ≤ n`, the length of every slice.
            unsafe {
                use std::arch::x86_64::*;
                let mut acc = [_mm256_setzero_pd(); 2];
                let mut i = 0;
                while i < whole {
                    for (h, a) in acc.iter_mut().enumerate() {
                        let j = i + 4 * h;
                        let around = _mm256_add_pd(
                            _mm256_add_pd(
                                _mm256_loadu_pd(left.as_ptr().add(j)),
                                _mm256_loadu_pd(right.as_ptr().add(j)),
                            ),
                            _mm256_add_pd(
                                _mm256_loadu_pd(below.as_ptr().add(j)),
                                _mm256_loadu_pd(above.as_ptr().add(j)),
                            ),
                        );
                        let c = _mm256_loadu_pd(centre.as_ptr().add(j));
                        let yv = _mm256_sub_pd(
                            _mm256_mul_pd(_mm256_loadu_pd(faces.as_ptr().add(j)), c),
                            _mm256_mul_pd(_mm256_loadu_pd(mask.as_ptr().add(j)), around),
                        );
                        _mm256_storeu_pd(y.as_mut_ptr().add(j), yv);
                        *a = _mm256_add_pd(*a, _mm256_mul_pd(c, yv));
                    }
                    i += LANES;
                }
                _mm256_storeu_pd(s.as_mut_ptr(), acc[0]);
                _mm256_storeu_pd(s.as_mut_ptr().add(4), acc[1]);
            }
        }
        if !AVX2 || cfg!(not(target_arch = "x86_64")) {
            for i in 0..whole {
                let around = (left[i] + right[i]) + (below[i] + above[i]);
                y[i] = faces[i] * centre[i] - mask[i] * around;
                s[i % LANES] += centre[i] * y[i];
            }
        }
        let mut tail = 0.0;
        for i in whole..n {
            let around = (left[i] + right[i]) + (below[i] + above[i]);
            y[i] = faces[i] * centre[i] - mask[i] * around;
            tail += centre[i] * y[i];
        }
        fold(&s) + tail
    }

    /// `φ += αd`, `r −= αq`, `z = m·r`; returns `(r · r, r · z)`.
    #[inline(always)]
    pub fn update<const AVX2: bool>(
        alpha: f64,
        phi: &mut [f64],
        r: &mut [f64],
        z: &mut [f64],
        d: &[f64],
        q: &[f64],
        m: &[f64],
    ) -> (f64, f64) {
        let n = phi.len();
        let (r, z, d, q, m) = (&mut r[..n], &mut z[..n], &d[..n], &q[..n], &m[..n]);
        let whole = n / LANES * LANES;
        let (mut s, mut t) = ([0.0; LANES], [0.0; LANES]);
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: as in `apply_dot`.
            unsafe {
                use std::arch::x86_64::*;
                let al = _mm256_set1_pd(alpha);
                let mut acc_s = [_mm256_setzero_pd(); 2];
                let mut acc_t = [_mm256_setzero_pd(); 2];
                let mut i = 0;
                while i < whole {
                    for h in 0..2 {
                        let j = i + 4 * h;
                        let pv = _mm256_add_pd(
                            _mm256_loadu_pd(phi.as_ptr().add(j)),
                            _mm256_mul_pd(al, _mm256_loadu_pd(d.as_ptr().add(j))),
                        );
                        _mm256_storeu_pd(phi.as_mut_ptr().add(j), pv);
                        let rv = _mm256_sub_pd(
                            _mm256_loadu_pd(r.as_ptr().add(j)),
                            _mm256_mul_pd(al, _mm256_loadu_pd(q.as_ptr().add(j))),
                        );
                        _mm256_storeu_pd(r.as_mut_ptr().add(j), rv);
                        let zv = _mm256_mul_pd(rv, _mm256_loadu_pd(m.as_ptr().add(j)));
                        _mm256_storeu_pd(z.as_mut_ptr().add(j), zv);
                        acc_s[h] = _mm256_add_pd(acc_s[h], _mm256_mul_pd(rv, rv));
                        acc_t[h] = _mm256_add_pd(acc_t[h], _mm256_mul_pd(rv, zv));
                    }
                    i += LANES;
                }
                _mm256_storeu_pd(s.as_mut_ptr(), acc_s[0]);
                _mm256_storeu_pd(s.as_mut_ptr().add(4), acc_s[1]);
                _mm256_storeu_pd(t.as_mut_ptr(), acc_t[0]);
                _mm256_storeu_pd(t.as_mut_ptr().add(4), acc_t[1]);
            }
        }
        if !AVX2 || cfg!(not(target_arch = "x86_64")) {
            for i in 0..whole {
                phi[i] += alpha * d[i];
                r[i] -= alpha * q[i];
                z[i] = r[i] * m[i];
                s[i % LANES] += r[i] * r[i];
                t[i % LANES] += r[i] * z[i];
            }
        }
        let (mut s_tail, mut t_tail) = (0.0, 0.0);
        for i in whole..n {
            phi[i] += alpha * d[i];
            r[i] -= alpha * q[i];
            z[i] = r[i] * m[i];
            s_tail += r[i] * r[i];
            t_tail += r[i] * z[i];
        }
        (fold(&s) + s_tail, fold(&t) + t_tail)
    }

    /// `(a · b, a · c)`.
    #[inline(always)]
    pub fn dot2<const AVX2: bool>(a: &[f64], b: &[f64], c: &[f64]) -> (f64, f64) {
        let n = a.len();
        let (b, c) = (&b[..n], &c[..n]);
        let whole = n / LANES * LANES;
        let (mut s, mut t) = ([0.0; LANES], [0.0; LANES]);
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: as in `apply_dot`.
            unsafe {
                use std::arch::x86_64::*;
                let mut acc_s = [_mm256_setzero_pd(); 2];
                let mut acc_t = [_mm256_setzero_pd(); 2];
                let mut i = 0;
                while i < whole {
                    for h in 0..2 {
                        let j = i + 4 * h;
                        let av = _mm256_loadu_pd(a.as_ptr().add(j));
                        let bv = _mm256_loadu_pd(b.as_ptr().add(j));
                        let cv = _mm256_loadu_pd(c.as_ptr().add(j));
                        acc_s[h] = _mm256_add_pd(acc_s[h], _mm256_mul_pd(av, bv));
                        acc_t[h] = _mm256_add_pd(acc_t[h], _mm256_mul_pd(av, cv));
                    }
                    i += LANES;
                }
                _mm256_storeu_pd(s.as_mut_ptr(), acc_s[0]);
                _mm256_storeu_pd(s.as_mut_ptr().add(4), acc_s[1]);
                _mm256_storeu_pd(t.as_mut_ptr(), acc_t[0]);
                _mm256_storeu_pd(t.as_mut_ptr().add(4), acc_t[1]);
            }
        }
        if !AVX2 || cfg!(not(target_arch = "x86_64")) {
            for i in 0..whole {
                s[i % LANES] += a[i] * b[i];
                t[i % LANES] += a[i] * c[i];
            }
        }
        let (mut s_tail, mut t_tail) = (0.0, 0.0);
        for i in whole..n {
            s_tail += a[i] * b[i];
            t_tail += a[i] * c[i];
        }
        (fold(&s) + s_tail, fold(&t) + t_tail)
    }
}

#[cfg(test)]
mod tests {
    use super::{Cells, Pressure};

    /// Random full sets on a 30 × 20 grid padded to 32 × 22, some with
    /// full islands inside voids (spec rule 2): in every round the flux
    /// sent equals the excess (the discrete divergence theorem, to the
    /// solver's residual), every full cell is left at C, and only
    /// receivers receive.
    #[test]
    fn the_flux_sent_equals_the_excess_every_round() {
        let (w, h) = (32, 22);
        let n = w * h;
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut pressure = Pressure::new(w, h);
        let mut islands = 0;
        for case in 0..200 {
            let interior = |p: usize| {
                let (x, y) = (p % w, p / w);
                x >= 1 && y >= 1 && x + 1 < w && y + 1 < h
            };
            let mut full = vec![false; n];
            let mut void = vec![false; n];
            for (p, cell) in full.iter_mut().enumerate() {
                *cell = interior(p) && next() % 4 < 2;
            }
            let mut island = None;
            if case % 2 == 0 {
                // A full wall (5 × 5 border) round voids round a full
                // centre: the centre has no outlet, its voids yield.
                let (cx, cy) = (3 + (next() % 24) as usize, 3 + (next() % 14) as usize);
                for dy in 0..5 {
                    for dx in 0..5 {
                        let p = (cy + dy - 2) * w + cx + dx - 2;
                        let wall = dx == 0 || dy == 0 || dx == 4 || dy == 4;
                        full[p] = wall || (dx == 2 && dy == 2);
                        void[p] = !full[p];
                    }
                }
                island = Some(cy * w + cx);
                islands += 1;
            }
            let full_cells: Vec<usize> = (0..n).filter(|&p| full[p]).collect();
            let senders: Vec<usize> = full_cells
                .iter()
                .copied()
                .filter(|_| next() % 3 > 0)
                .collect();
            let capacity = 0.3;
            let mut v = vec![0.0; n];
            let mut excess = 0.0;
            for &p in &full_cells {
                v[p] = capacity;
            }
            for &p in &senders {
                let e = 0.01 + (next() % 1000) as f64 * 1e-4;
                v[p] += e;
                excess += e;
            }
            let cells = Cells {
                full: &full,
                void: &void,
                full_cells: &full_cells,
                senders: &senders,
            };
            let mut delta = vec![0.0; n];
            let mut touched = vec![0; n + 1];
            let listed = pressure.flow(&cells, &mut v, capacity, &mut delta, &mut touched);
            let sent: f64 = touched[..listed].iter().map(|&q| delta[q]).sum();
            assert!(
                (sent - excess).abs() <= 1e-12 * excess,
                "case {case}: sent {sent}, excess {excess}"
            );
            assert!(full_cells.iter().all(|&p| v[p] == capacity));
            for p in 0..n {
                if delta[p] != 0.0 {
                    assert!(!full[p], "case {case}: full cell {p} received");
                    assert!(
                        touched[..listed].contains(&p),
                        "case {case}: {p} not listed"
                    );
                }
            }
            if let Some(c) = island {
                let yielded = [c - 1, c + 1, c - w, c + w].map(|q| delta[q]);
                let sent_by_island = v[c] == capacity && senders.contains(&c);
                assert!(
                    !sent_by_island || yielded.iter().all(|&d| d > 0.0),
                    "case {case}: {yielded:?}"
                );
                // The voids beside the wall are walls to it: the wall's
                // component has outlets, so they get nothing.
                assert!(
                    [c - w - 1, c - w + 1, c + w - 1, c + w + 1]
                        .iter()
                        .all(|&q| delta[q] == 0.0)
                );
            }
        }
        assert!(islands > 50);
    }
}

#[cfg(test)]
mod builds {
    use super::{Cells, Pressure, Solver};

    /// The solve compiled for AVX2 gives the same bits as the one for any
    /// CPU (where the CPU has AVX2), with either solver: a disc of full
    /// cells, excess at its rim.
    #[test]
    fn both_builds_of_the_solve_agree() {
        if !super::has_avx2() {
            return;
        }
        let (w, h) = (41, 37);
        let n = w * h;
        let full: Vec<bool> = (0..n)
            .map(|p| {
                let (x, y) = ((p % w) as f64 - 20.0, (p / w) as f64 - 18.0);
                x.hypot(y) < 15.0
            })
            .collect();
        let void = vec![false; n];
        let full_cells: Vec<usize> = (0..n).filter(|&p| full[p]).collect();
        let senders: Vec<usize> = full_cells.iter().copied().filter(|p| p % 3 == 0).collect();
        for solver in [Solver::Cg, Solver::Direct] {
            let runs = [true, false].map(|avx2| {
                let mut pressure = Pressure::new(w, h);
                pressure.avx2 = avx2;
                pressure.solver = solver;
                let mut v: Vec<f64> = (0..n)
                    .map(|p| {
                        if full[p] {
                            0.3 + (p % 7) as f64 * 1e-3
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let (mut delta, mut touched) = (vec![0.0; n], vec![0; n + 1]);
                let cells = Cells {
                    full: &full,
                    void: &void,
                    full_cells: &full_cells,
                    senders: &senders,
                };
                pressure.flow(&cells, &mut v, 0.3, &mut delta, &mut touched);
                (
                    delta.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    pressure.stats,
                )
            });
            if solver == Solver::Cg {
                assert!(runs[0].1.iterations > 10);
            }
            assert_eq!(runs[0], runs[1]);
        }
    }
}
