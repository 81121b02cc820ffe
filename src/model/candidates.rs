//! The candidate cells of a squeeze round as bit rows, and the routing
//! kernel of one full cell (`docs/model.md §3` step 5).
//!
//! `d_min` must be exact and global. Rows of bits give it cheaply: the
//! nearest candidate within one row is a leading/trailing-zero count away,
//! so the search visits rows outward from the sender and stops when the
//! row offset alone exceeds the best distance found. The kernel then reads
//! the set bits within `d_min + 3τ`. [`Candidates::kernel_of`] takes the
//! cheapest exact route for each sender:
//! - a 7×7 window around it: when it holds a candidate at `d² ≤ 5`, the
//!   whole kernel lies inside (a memo by window pattern keeps what the
//!   window decided); at `d²` 8, 9, 10 or 13 it still gives `d_min`;
//! - otherwise (and at once for a sender whose window held nothing the
//!   last time: `d_min` never falls) the row search gives `d_min`, and the
//!   kernel is packed from the annulus `d_min ≤ d ≤ d_min + 3τ` into two
//!   words or, farther from the front, four; past those (`d_min` ≳ 26) it
//!   is read row by row into a list.
//!
//! A row is `⌈w/64⌉` words, with an empty word either side; every route
//! reads 64 columns from any column at once ([`Candidates::cols`]: one
//! word shifted on grids up to 64 wide, two words joined by a funnel shift
//! on wider ones), so one code path serves every width. The order in which
//! a kernel's weights are summed fixes the last bits of its total, and so
//! of every result: [`Order`] keeps, for each width, the order its kernels
//! have always had.

use std::sync::Arc;

/// τ of the routing weights, in cells (fixed, spec §3).
pub const TAU_CELLS: f64 = 0.5;
/// Candidates farther than `d_min + 3τ` get no share.
pub const REACH_CELLS: f64 = 3.0 * TAU_CELLS;
/// Squared distances below which the weights come from a table.
const TABLE_D2: usize = 1024;
/// More than `max_d2 − d2min` for any `d2min < TABLE_D2` (3·31 + 3).
const REACH_D2: usize = 128;
// A row with no candidate reads as 64² (see `nearest_d2_near`).
const _: () = assert!(64 * 64 >= TABLE_D2);
/// Empty rows above and below the grid, so that searches within the
/// tables' reach (`d_min < 32` plus `3τ`) never test for the edge.
const GUARD: usize = 34;
/// Half side of the near window, and the `d_min²` it decides.
const WINDOW_R: usize = 3;
const WINDOW_RINGS: usize = 4;
const WINDOW_NEAREST: usize = 4;
/// Words and bits of a packed annulus (see [`Annulus`]), and of a wide
/// one, for the senders farther from the front.
const ANNULUS_WORDS: usize = 2;
const ANNULUS_BITS: usize = 64 * ANNULUS_WORDS;
const WIDE_WORDS: usize = 4;
const WIDE_BITS: usize = 64 * WIDE_WORDS;

/// The order in which a kernel's cells are summed (its weights' total is a
/// floating-point sum) and sent. Each kind of grid keeps the order its
/// kernels have always had, so every width gives the bits it gave before
/// the wide rows had the fast routes; both orders are the spec's sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    /// Grids of one word a row: the sender's row, then at each `|dy|` the
    /// row above (`−dy`) and the row below, each left to right; the
    /// window's total summed by its rows.
    CentreOut,
    /// Wider grids: the rows in increasing `y`, each left to right, summed
    /// one cell at a time: the order of [`Candidates::list_wide`].
    Rows,
}

/// Candidate flags of a padded grid, one bit per cell, with the memo of
/// the window; the tables they are read with are shared.
#[derive(Debug, Clone)]
pub struct Candidates {
    t: Arc<Tables>,
    bits: Vec<u64>,
    /// What the window decided for recent window patterns (see [`Memo`]).
    memo: Vec<Memo>,
    /// For cells whose window held no candidate when they last sent, the
    /// `d_min²` then found ([`FAR`] past the tables); 0 for the others.
    /// `d_min` of a full cell never falls while the gap does (see
    /// [`Candidates::kernel_of`]), so their window would hold none again,
    /// and their kernel is tried first at that `d_min²`.
    deep: Vec<u16>,
    /// Tests: check every kernel against [`Candidates::kernel`]'s listing,
    /// and count the senders whose window was skipped.
    #[cfg(test)]
    pub check: Option<usize>,
    /// Tests: read every kernel by [`Candidates::list_wide`], the route
    /// that wider rows took before they had the others, to compare bits.
    #[cfg(test)]
    pub reference: bool,
}

/// What reading the candidates of a padded grid needs and never changes:
/// built once per grid (by the model) and shared by every workspace.
#[derive(Debug)]
pub struct Tables {
    w: usize,
    h: usize,
    /// Words a row (`⌈w/64⌉`), and words from one row to the next (an
    /// empty word either side).
    words: usize,
    stride: usize,
    order: Order,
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
    /// More entries than any kernel of `d2min < TABLE_D2` has: the cells
    /// of the largest square of rows in reach.
    list_max: usize,
    /// The 7×7 window of [`Candidates::kernel_of`].
    window: Window,
    /// The packed annulus of every `d2min` below its length, for senders
    /// the windows cannot decide; then the wide annuli of the next `d2min`.
    annuli: Vec<Annulus<ANNULUS_WORDS, ANNULUS_BITS>>,
    wide: Vec<Annulus<WIDE_WORDS, WIDE_BITS>>,
}

/// The kernel cells of one `d_min²`: every cell with
/// `d_min² ≤ d² ≤ max_d2`, as one [`Piece`] per row offset `dy`.
/// Nothing lies nearer than `d_min`, so these cells hold every candidate
/// in reach. A sender's candidates in the pieces, packed side by side, are
/// at most `W` words (`N = 64·W` bits): the kernel is read with one bit
/// loop per word instead of one per row. Rows are packed in the grid's
/// [`Order`], each left to right, so the weights are summed in the same
/// order as [`Candidates::kernel`] sums them.
#[derive(Debug, Clone)]
struct Annulus<const W: usize, const N: usize> {
    /// The rows of word 0, then those of word 1, …: word `k`'s end at
    /// `ends[k]`.
    pieces: Vec<Piece>,
    ends: [usize; W],
    /// Every packed bit's cell, as [`PackedKernel::entry`] reads it.
    cells: [u32; N],
    /// The bits of the cells at exactly `d_min`.
    ring: [u64; W],
    /// Rows of one word with `w + a ≤ 64` for every span: a row rotated
    /// right by `sx − a` holds the span in its low bits, and the bits
    /// rotated in from either end are columns at or past `w`, empty.
    rotate: bool,
}

/// The cells of the row `dy` of an [`Annulus`]: the span `−a ≤ dx ≤ a`,
/// less the cells nearer than `d_min` in its middle when there are any
/// (`|dx| < b`). Those are never candidates, so the span is read as one
/// word and the middle squeezed out by a shift: the two runs `[−a, −b]`
/// and `[b, a]` land side by side.
#[derive(Debug, Clone, Copy, Default)]
struct Piece {
    /// The span's first cell (`dy`, `−a`; `|dy|` below 32) as a bit of
    /// the candidate bits, from the sender's: `dy·64·stride − a`.
    at: i32,
    /// The row's first word from the sender's row's: `dy·stride` (read
    /// by a rotate on one-word rows, see [`Annulus::rotate`]).
    row: i16,
    /// `64 −` the span's length: its mask is `u64::MAX >> cut`.
    cut: u8,
    /// The cells of the left run (the whole span when the row is one run).
    left: u8,
    /// The cells squeezed out of the middle (`2b − 1`, or 0).
    gap: u8,
    /// The row's first bit within its packed word (rows never straddle).
    pos: u8,
}

/// The 7×7 window around a sender, which holds its whole kernel when its
/// nearest candidate is close: bit `i = (dy + 3)·7 + dx + 3`. It decides
/// the four `d_min²` whose reach stays inside it (1, 2, 4 and 5): each has
/// a ring (the cells at exactly that `d²`), the cells in reach and their
/// weights.
#[derive(Debug, Clone)]
struct Window {
    /// Grid offset `dy·w + dx` of every bit (64 entries, so that a bit
    /// index needs no bounds test).
    offset: [i32; 64],
    /// For each `d_min²` the window decides, in increasing order: the cells
    /// at exactly that distance, the cells in reach, and the weights.
    rings: [(u64, u64); WINDOW_RINGS],
    weight: [[f64; 64]; WINDOW_RINGS],
    /// The rings of the `d_min²` the window decides but whose reach
    /// leaves it (8, 9, 10 and 13: the cells outside lie at `d² ≥ 16`).
    nearest: [(u64, usize); WINDOW_NEAREST],
    /// The summed weight of every pattern of one window row, by
    /// `ring · 1024 + row · 128 + pattern`, so that a kernel's total is
    /// one look-up per row instead of a loop over its bits
    /// ([`Order::CentreOut`]; [`Order::Rows`] sums bit by bit, once per
    /// pattern, in the memo).
    row_total: Vec<f64>,
}

/// A sender's kernel read off a window: the candidates in reach as window
/// bits, their grid offsets and weights by bit, and the weights' sum.
#[derive(Debug, Clone, Copy)]
pub struct NearKernel<'a> {
    pub bits: u64,
    /// The number of bits set.
    pub entries: u32,
    pub weight: &'a [f64; 64],
    pub offset: &'a [i32; 64],
    pub total: f64,
}

/// A sender's kernel as packed annulus bits (see [`Annulus`]): the
/// candidates in reach, their grid offsets and weights by bit, and the
/// weights' sum.
#[derive(Debug, Clone, Copy)]
pub struct PackedKernel<'a, const W: usize, const N: usize> {
    pub bits: [u64; W],
    /// The number of bits set.
    pub entries: u32,
    /// By bit: the grid offset `dy·w + dx` in the low 16 bits, and
    /// `d² − d_min²` above, which indexes `weights`.
    cells: &'a [u32; N],
    weights: &'a [f64; REACH_D2],
    pub total: f64,
}

impl<const W: usize, const N: usize> PackedKernel<'_, W, N> {
    /// The grid offset and weight of bit `i`. (Four bytes a bit and the
    /// weights of one `d_min²` keep what a kernel reads small.)
    #[inline(always)]
    pub fn entry(&self, i: usize) -> (i32, f64) {
        let cell = self.cells[i % N];
        let above = (cell >> 16) as usize % REACH_D2;
        (cell as u16 as i16 as i32, self.weights[above])
    }
}

/// The kernel of a sender, in the form its distance from the front allows.
#[derive(Debug, Clone, Copy)]
pub enum Kernel<'a> {
    Near(NearKernel<'a>),
    Packed(PackedKernel<'a, ANNULUS_WORDS, ANNULUS_BITS>),
    Wide(PackedKernel<'a, WIDE_WORDS, WIDE_BITS>),
    /// Written to the caller's list.
    Listed(Listed),
}

/// A window pattern and what the window decided for it, in one word: the
/// 49-bit pattern, from bit 49 the count of the kernel's cells, and from
/// bit 56 the ring's index (rings past the kernel rings mean `Nearest`,
/// one past all of them `Beyond`); and the kernel's total. The decision is
/// a function of the pattern alone, and fronts repeat the same few
/// patterns, so a direct-mapped table of the last pattern per slot skips
/// most ring tests and totals. Only the pattern is compared, so a hit gives
/// exactly what computing would. 16 bytes a slot keeps the table small.
#[derive(Debug, Clone, Copy)]
struct Memo {
    key: u64,
    total: f64,
}

/// Slots of the memo (a power of two); the pattern bits of a key; a key
/// whose pattern no window has (the sender's own bit is never set).
const MEMO_BITS: u32 = 12;
const PATTERN: u64 = (1 << 49) - 1;
const NO_PATTERN: u64 = u64::MAX;

/// A kernel written to a list: its first `entries` entries, and the
/// weights' sum (0 when there is no candidate at all).
#[derive(Debug, Clone, Copy)]
pub struct Listed {
    pub total: f64,
    pub entries: usize,
}

/// What the 7×7 window decides for a sender.
enum Windowed {
    /// `d_min² ≤ 5`: the whole kernel is inside the window: its bits, the
    /// ring of `d_min` and the weights' sum.
    Kernel {
        bits: u64,
        entries: u32,
        ring: usize,
        total: f64,
    },
    /// `d_min²` is known (below 16, the nearest cell outside the window),
    /// but its reach leaves the window.
    Nearest(usize),
    /// Nothing within the window nearer than its edge.
    Beyond,
    /// The window was not read: `d_min²` is at least this (the sender's
    /// last, [`Candidates::deep`]).
    Floor(usize),
}

/// What the annulus of a floor of `d_min²` says (see
/// [`Candidates::from_floor`]).
enum FromFloor {
    /// Its bits (on up to four words): the kernel at the floor.
    Annulus([u64; WIDE_WORDS]),
    /// `d_min²`, past the floor but within its annulus.
    Nearest(usize),
    /// Nothing in the annulus: `d_min` lies past it.
    Unknown,
}

/// [`Candidates::deep`] of a sender whose `d_min` lies past the tables.
const FAR: u16 = u16::MAX;

impl Tables {
    /// The tables of a padded grid `w × h`.
    pub fn new(w: usize, h: usize) -> Tables {
        let words = w.div_ceil(64);
        let order = if words == 1 {
            Order::CentreOut
        } else {
            Order::Rows
        };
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
        // Slack after the last row, so that every row reads as `REACH_D2`.
        weights.resize(weights.len() + REACH_D2, 0.0);
        // The largest `d2` with `√d2 ≤ √d2min + 3τ`, by `d2min < TABLE_D2`:
        // the same predicate as the spec's, decided once per integer.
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
        let weight_of = |d2min: usize, d2: usize| weights[weight_row[d2min] + d2 - d2min];
        let window = Window::new(w, &max_d2, weight_of);
        let list_max = (0..TABLE_D2)
            .map(|d2min| {
                let reach = span_row[d2min + 1] - span_row[d2min] - 1;
                (2 * reach + 1) * (2 * reach + 1)
            })
            .max()
            .unwrap_or(0);
        let span_of = |d2min: usize| &spans[span_row[d2min]..span_row[d2min + 1]];
        let annuli: Vec<_> = (0..TABLE_D2)
            .map_while(|d2min| Annulus::new(d2min, (w, words + 2), span_of(d2min), order))
            .collect();
        let wide = (annuli.len()..TABLE_D2)
            .map_while(|d2min| Annulus::new(d2min, (w, words + 2), span_of(d2min), order))
            .collect();
        Tables {
            w,
            h,
            words,
            stride: words + 2,
            order,
            xy: (0..w * h)
                .map(|p| ((p % w) as u32, (p / w) as u32))
                .collect(),
            weight_row,
            weights,
            span_row,
            list_max,
            spans,
            window,
            annuli,
            wide,
        }
    }
}

impl Candidates {
    /// Candidates of a padded grid `w × h`, with tables of their own.
    pub fn new(w: usize, h: usize) -> Candidates {
        Candidates::with_tables(Arc::new(Tables::new(w, h)))
    }

    /// Candidates read with shared `tables`.
    pub fn with_tables(tables: Arc<Tables>) -> Candidates {
        Candidates {
            bits: vec![0; tables.stride * (tables.h + 2 * GUARD)],
            memo: vec![
                Memo {
                    key: NO_PATTERN,
                    total: 0.0,
                };
                1 << MEMO_BITS
            ],
            deep: vec![0; tables.w * tables.h],
            #[cfg(test)]
            check: None,
            #[cfg(test)]
            reference: false,
            t: tables,
        }
    }

    /// The kernel of `p` (spec §3 step 5): off the 7×7 window when it
    /// decides `d_min`, packed from its annulus when `d_min²` has one,
    /// otherwise written to `list`.
    ///
    /// `p` is full, and stays full between calls until
    /// [`Candidates::forget_depths`]: then its `d_min` never falls, and a
    /// window that held no candidate is not read again. (The open disc of
    /// radius `d_min` around `p` holds no receiver: on a monotone 4-path
    /// from `p` to a receiver in it, the first receiver after the last full
    /// cell would be a candidate nearer than `d_min`. Full cells stay full
    /// and receivers never come back, so no candidate appears in the disc.)
    /// The window is only the cheaper route: the row search finds `d_min`
    /// exactly whatever it holds. For the same reason the `d_min²` found
    /// last time is a floor: an annulus read there that holds a cell at
    /// exactly that distance is the kernel, with no search.
    #[inline(always)]
    pub fn kernel_of<'a>(&'a mut self, p: usize, list: &mut Vec<(usize, f64)>) -> Kernel<'a> {
        #[cfg(test)]
        if let Some(skipped) = self.check {
            self.check = Some(skipped + (self.deep[p] != 0) as usize);
            return tests::checked(self, p, list);
        }
        self.kernel_by_route(p, list)
    }

    #[inline(always)]
    fn kernel_by_route<'a>(&'a mut self, p: usize, list: &mut Vec<(usize, f64)>) -> Kernel<'a> {
        #[cfg(test)]
        if self.reference {
            let total = self.list_wide(p, list);
            return Kernel::Listed(Listed {
                total,
                entries: list.len(),
            });
        }
        if self.t.words == 1 {
            self.route::<true>(p, list)
        } else {
            self.route::<false>(p, list)
        }
    }

    /// [`Candidates::kernel_by_route`] on rows of one word (`ONE`) or more.
    #[inline(always)]
    fn route<'a, const ONE: bool>(
        &'a mut self,
        p: usize,
        list: &mut Vec<(usize, f64)>,
    ) -> Kernel<'a> {
        let known = self.deep[p];
        let windowed = match known {
            0 => self.window_kernel::<ONE>(p),
            // On one-word rows the row search is a few bit counts, cheaper
            // than an annulus read twice when the floor's ring is empty.
            _ if ONE || known == FAR => Windowed::Beyond,
            _ => Windowed::Floor(known as usize),
        };
        let d2min = match windowed {
            Windowed::Kernel {
                bits,
                entries,
                ring,
                total,
            } => {
                return Kernel::Near(NearKernel {
                    bits,
                    entries,
                    weight: &self.t.window.weight[ring % WINDOW_RINGS],
                    offset: &self.t.window.offset,
                    total,
                });
            }
            Windowed::Nearest(d2min) => Some(d2min),
            Windowed::Floor(floor) => {
                // The kernel at the floor when its ring holds a candidate.
                let found = match self.t.annuli.get(floor) {
                    Some(ann) => self.from_floor::<_, _, ONE>(p, floor, ann),
                    None => match self.t.wide.get(floor - self.t.annuli.len()) {
                        Some(ann) => self.from_floor::<_, _, ONE>(p, floor, ann),
                        None => FromFloor::Unknown,
                    },
                };
                match found {
                    FromFloor::Annulus(bits) => {
                        let bits = |k: usize| bits[k];
                        return match self.t.annuli.get(floor) {
                            Some(ann) => {
                                let two = std::array::from_fn(bits);
                                Kernel::Packed(self.packed_kernel(floor, ann, two))
                            }
                            None => {
                                let ann = &self.t.wide[floor - self.t.annuli.len()];
                                let four = std::array::from_fn(bits);
                                Kernel::Wide(self.packed_kernel(floor, ann, four))
                            }
                        };
                    }
                    FromFloor::Nearest(d2min) => {
                        self.deep[p] = d2min as u16;
                        Some(d2min)
                    }
                    FromFloor::Unknown => self.search_deep::<ONE>(p),
                }
            }
            Windowed::Beyond => self.search_deep::<ONE>(p),
        };
        if let Some(d2min) = d2min {
            if let Some(ann) = self.t.annuli.get(d2min) {
                return Kernel::Packed(self.packed::<_, _, ONE>(p, d2min, ann));
            }
            return match self.t.wide.get(d2min - self.t.annuli.len()) {
                Some(ann) => Kernel::Wide(self.packed::<_, _, ONE>(p, d2min, ann)),
                None => Kernel::Listed(self.list_near::<ONE>(p, d2min, list)),
            };
        }
        let total = self.list_wide(p, list);
        Kernel::Listed(Listed {
            total,
            entries: list.len(),
        })
    }

    /// What the 7×7 window around `p` decides.
    #[inline(always)]
    fn window_kernel<const ONE: bool>(&mut self, p: usize) -> Windowed {
        const R: usize = WINDOW_R;
        const SIDE: usize = 2 * R + 1;
        // One-word rows of more than `64 − R` cells have always gone
        // without the window (it was read by rotates): kept, so that their
        // senders take the routes, and so the sums, they always took.
        if ONE && self.t.w + R > 64 {
            return Windowed::Beyond;
        }
        let (sx, sy) = self.xy(p);
        let win = &self.t.window;
        let mut bits = 0u64;
        // Rows off the grid are guard rows and hold nothing.
        let (stride, top) = (self.t.stride, (sy + GUARD - R) * self.t.stride + 1);
        if ONE {
            // Three words a row (the row and an empty word either side):
            // the window's rows as one array, so its reads are unchecked.
            let rows: &[u64; 3 * (SIDE - 1) + 1] = self.bits[top..][..3 * (SIDE - 1) + 1]
                .try_into()
                .expect("the window's rows are within the guard rows");
            for k in 0..SIDE {
                // `w + R ≤ 64`: the bits rotated in from either end are
                // columns at or past `w`, which hold nothing.
                let cols = rows[3 * k].rotate_right((sx as u32).wrapping_sub(R as u32));
                bits |= (cols & ((1 << SIDE) - 1)) << (SIDE * k);
            }
        } else {
            for k in 0..SIDE {
                let cols = self.bits_from((top + k * stride) * 64 + sx - R);
                bits |= (cols & ((1 << SIDE) - 1)) << (SIDE * k);
            }
        }
        let slot = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - MEMO_BITS)) as usize;
        let memo = &mut self.memo[slot];
        if memo.key & PATTERN != bits {
            *memo = decide(win, bits, self.t.order);
        }
        let k = (memo.key >> 56) as usize;
        if k >= WINDOW_RINGS {
            return match win.nearest.get(k - WINDOW_RINGS) {
                Some(n) => Windowed::Nearest(n.1),
                None => Windowed::Beyond,
            };
        }
        Windowed::Kernel {
            bits: bits & win.rings[k].1,
            entries: (memo.key >> 49) as u32 & 127,
            ring: k,
            total: memo.total,
        }
    }

    /// Columns `x0 … x0 + 63` of the row `g` of `bits` (a grid row plus
    /// `GUARD`) as one word, bit 0 for column `x0`; columns off the grid
    /// read 0. On one-word rows (`ONE`) the row shifted, for
    /// `−64 < x0 < 64`; on wider rows two words joined by a funnel shift,
    /// for `−64 ≤ x0 < 64·words` (the empty word either side).
    #[inline(always)]
    fn cols<const ONE: bool>(&self, g: usize, x0: isize) -> u64 {
        let row = g * self.t.stride + 1;
        if ONE {
            let word = self.bits[row];
            (word >> x0.max(0)) << (-x0).max(0)
        } else {
            let i = (x0 + 64) as usize;
            let at = row - 1 + i / 64;
            let pair = (self.bits[at + 1] as u128) << 64 | self.bits[at] as u128;
            (pair >> (i % 64)) as u64
        }
    }

    /// Writes every candidate cell to `out` in row order and returns how
    /// many there are (`out` holds at least one slot per cell).
    pub fn list(&self, out: &mut [usize]) -> usize {
        let mut n = 0;
        for y in 0..self.t.h {
            let row = (y + GUARD) * self.t.stride + 1;
            for wi in 0..self.t.words {
                let mut word = self.bits[row + wi];
                while word != 0 {
                    out[n] = y * self.t.w + wi * 64 + word.trailing_zeros() as usize;
                    n += 1;
                    word &= word - 1;
                }
            }
        }
        n
    }

    pub fn clear(&mut self) {
        self.bits.iter_mut().for_each(|b| *b = 0);
        self.forget_depths();
    }

    /// Drops what [`Candidates::kernel_of`] learnt of its senders' depths:
    /// needed when a full cell may turn non-full (the gap rose).
    pub fn forget_depths(&mut self) {
        self.deep.iter_mut().for_each(|d| *d = 0);
    }

    /// The column and row of cell `p`.
    pub fn xy(&self, p: usize) -> (usize, usize) {
        let (x, y) = self.t.xy[p];
        (x as usize, y as usize)
    }

    /// The word of `bits` that holds cell `(x, y)`, and its bit.
    fn word_of(&self, x: usize, y: usize) -> (usize, u64) {
        ((y + GUARD) * self.t.stride + 1 + x / 64, 1u64 << (x % 64))
    }

    pub fn set(&mut self, p: usize, on: bool) {
        let (x, y) = self.xy(p);
        let (i, bit) = self.word_of(x, y);
        if on {
            self.bits[i] |= bit;
        } else {
            self.bits[i] &= !bit;
        }
    }

    pub fn get(&self, p: usize) -> bool {
        let (x, y) = self.xy(p);
        let (i, bit) = self.word_of(x, y);
        self.bits[i] & bit != 0
    }

    /// The distance along row `y` from column `x` to its nearest
    /// candidate, `usize::MAX` when the row has none.
    #[inline(always)]
    fn nearest_in_row(&self, y: usize, x: usize) -> usize {
        if self.t.words == 1 {
            // One word per row (grids up to 64 cells wide).
            let d = row_distance(self.bits[(y + GUARD) * self.t.stride + 1], x);
            return if d < 64 { d } else { usize::MAX };
        }
        self.nearest_in_wide_row(y, x).unwrap_or(usize::MAX)
    }

    fn nearest_in_wide_row(&self, y: usize, x: usize) -> Option<usize> {
        let first = (y + GUARD) * self.t.stride + 1;
        let row = &self.bits[first..first + self.t.words];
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
            if i == self.t.words {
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
        while dy < self.t.h && dy * dy < best {
            if sy + dy < self.t.h {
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
        let listed = if self.t.words == 1 {
            self.nearest_d2_near::<true>(p)
                .map(|d2min| self.list_near::<true>(p, d2min, kernel))
        } else {
            self.nearest_d2_near::<false>(p)
                .map(|d2min| self.list_near::<false>(p, d2min, kernel))
        };
        match listed {
            Some(listed) => {
                kernel.truncate(listed.entries);
                listed.total
            }
            None => self.list_wide(p, kernel),
        }
    }

    /// [`Candidates::kernel`] for any `d_min`, row by row in increasing
    /// `y`, each distance and weight computed.
    fn list_wide(&self, p: usize, kernel: &mut Vec<(usize, f64)>) -> f64 {
        kernel.clear();
        let Some(d2min) = self.nearest_d2(p) else {
            return 0.0;
        };
        let (sx, sy) = ((p % self.t.w) as i64, (p / self.t.w) as i64);
        let d_min = (d2min as f64).sqrt();
        let limit = d_min + REACH_CELLS;
        // Both are non-negative, so truncation is the floor.
        let reach = limit as i64;
        let mut total = 0.0;
        let y_lo = (sy - reach).max(0);
        let y_hi = (sy + reach).min(self.t.h as i64 - 1);
        let mut y = y_lo;
        while y <= y_hi {
            let dy = y - sy;
            y += 1;
            let y = y - 1;
            let span = row_span(limit, dy);
            let x0 = (sx - span).max(0) as usize;
            let x1 = ((sx + span) as usize).min(self.t.w - 1);
            let row = (y as usize + GUARD) * self.t.stride + 1;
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
                        kernel.push((y as usize * self.t.w + x as usize, wgt));
                        total += wgt;
                    }
                }
                wi += 1;
            }
        }
        total
    }

    /// The distance from column `x` to the nearest candidate of the rows
    /// `a` and `b` of `bits` (the same row twice for one), exact up to 63;
    /// 64 when there is none nearer.
    #[inline(always)]
    fn distance_in_rows<const ONE: bool>(&self, a: usize, b: usize, x: usize) -> usize {
        if ONE {
            // The nearest bit of their OR is the nearer of their nearest bits.
            let s = self.t.stride;
            row_distance(self.bits[a * s + 1] | self.bits[b * s + 1], x)
        } else {
            let x = x as isize;
            let right = self.cols::<ONE>(a, x) | self.cols::<ONE>(b, x);
            let left = self.cols::<ONE>(a, x - 63) | self.cols::<ONE>(b, x - 63);
            right.trailing_zeros().min(left.leading_zeros()) as usize
        }
    }

    /// `d_min²` of `p`, searching rows outward until the row offset alone
    /// is past the best distance. `None` when `d_min` is beyond the tables
    /// or there is no candidate.
    #[inline(always)]
    fn nearest_d2_near<const ONE: bool>(&self, p: usize) -> Option<usize> {
        let (sx, sy) = self.xy(p);
        let g = sy + GUARD; // the sender's row in `bits`
        // The squared distance to the nearest candidate of two rows; an
        // empty row gives 64², farther than anything in the tables, without
        // a branch.
        let in_rows = |a: usize, b: usize| self.distance_in_rows::<ONE>(a, b, sx).pow(2);
        let mut best = in_rows(g, g);
        let mut dy = 1;
        while dy * dy < best {
            if dy == GUARD {
                return None; // beyond the tables, or nothing at all
            }
            // The rows above and below at once.
            best = best.min(in_rows(g - dy, g + dy) + dy * dy);
            dy += 1;
        }
        (best < TABLE_D2).then_some(best)
    }

    /// The kernel of `p` with `d_min² = d2min` packed from its annulus,
    /// each row read as one word from the first column of its span
    /// ([`Candidates::bits_from`], on rows of any width; by a rotate on
    /// one-word rows when the annulus allows, see [`Annulus::rotate`]).
    #[inline(always)]
    fn packed<'a, const W: usize, const N: usize, const ONE: bool>(
        &'a self,
        p: usize,
        d2min: usize,
        ann: &'a Annulus<W, N>,
    ) -> PackedKernel<'a, W, N> {
        self.packed_kernel(d2min, ann, self.pack::<W, N, ONE>(p, ann))
    }

    /// `d_min²` of `p`, searched and kept as the floor for its next send.
    #[inline(always)]
    fn search_deep<const ONE: bool>(&mut self, p: usize) -> Option<usize> {
        let d2min = self.nearest_d2_near::<ONE>(p);
        self.deep[p] = d2min.map_or(FAR, |d2| d2 as u16);
        d2min
    }

    /// The annulus of `floor`, a floor of `d_min²` of `p`, read: the
    /// kernel when its ring holds a candidate, else the nearest distance
    /// in it (nothing lies nearer than the floor, so it is `d_min²`).
    #[inline(always)]
    fn from_floor<const W: usize, const N: usize, const ONE: bool>(
        &self,
        p: usize,
        floor: usize,
        ann: &Annulus<W, N>,
    ) -> FromFloor {
        let bits = self.pack::<W, N, ONE>(p, ann);
        if (0..W).any(|k| bits[k] & ann.ring[k] != 0) {
            let mut four = [0; WIDE_WORDS];
            four[..W].copy_from_slice(&bits);
            return FromFloor::Annulus(four);
        }
        let mut nearest = None;
        for (k, &word) in bits.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                let above =
                    (ann.cells[k * 64 + word.trailing_zeros() as usize % 64] >> 16) as usize;
                nearest = Some(nearest.map_or(above, |n: usize| n.min(above)));
                word &= word - 1;
            }
        }
        nearest.map_or(FromFloor::Unknown, |above| {
            FromFloor::Nearest(floor + above)
        })
    }

    /// The annulus bits of `p`: its candidates in the annulus' cells.
    #[inline(always)]
    fn pack<const W: usize, const N: usize, const ONE: bool>(
        &self,
        p: usize,
        ann: &Annulus<W, N>,
    ) -> [u64; W] {
        let (sx, sy) = self.xy(p);
        let g = sy + GUARD;
        let mut bits = [0; W];
        let mut from = 0;
        let squeeze = |cols: u64, pc: &Piece| {
            let cols = cols & u64::MAX >> pc.cut;
            let left = cols & !(u64::MAX << pc.left);
            (left | (cols ^ left) >> pc.gap) << pc.pos
        };
        // Only one-word rows (`ONE`) have annuli read by rotates.
        if ONE && ann.rotate {
            // One word a row: the sender's row, and the rotate by
            // `sx − a` (`dy·64·stride` is a multiple of 64).
            let row = g * self.t.stride + 1;
            for (word, &end) in bits.iter_mut().zip(&ann.ends) {
                for pc in &ann.pieces[from..end] {
                    let cols = self.bits[row.wrapping_add_signed(pc.row as isize)]
                        .rotate_right((sx as u32).wrapping_add(pc.at as u32));
                    *word |= squeeze(cols, pc);
                }
                from = end;
            }
            return bits;
        }
        // The sender's bit: rows off the grid are guard rows, columns off
        // it the empty words either side, so every read holds nothing there.
        let at = (g * self.t.stride + 1) * 64 + sx;
        for (word, &end) in bits.iter_mut().zip(&ann.ends) {
            for pc in &ann.pieces[from..end] {
                *word |= squeeze(self.bits_from(at.wrapping_add_signed(pc.at as isize)), pc);
            }
            from = end;
        }
        bits
    }

    /// The 64 bits of `bits` from bit `at` on (across two words).
    #[inline(always)]
    fn bits_from(&self, at: usize) -> u64 {
        let k = at / 64;
        let pair = (self.bits[k + 1] as u128) << 64 | self.bits[k] as u128;
        (pair >> (at % 64)) as u64
    }

    /// The packed kernel of the annulus `bits` of `d2min`: its entries and
    /// total.
    #[inline(always)]
    fn packed_kernel<'a, const W: usize, const N: usize>(
        &'a self,
        d2min: usize,
        ann: &'a Annulus<W, N>,
        bits: [u64; W],
    ) -> PackedKernel<'a, W, N> {
        let mut kernel = PackedKernel {
            bits,
            entries: 0,
            cells: &ann.cells,
            weights: self.t.weights[self.t.weight_row[d2min]..][..REACH_D2]
                .try_into()
                .expect("the weights end with a full row's slack"),
            total: 0.0,
        };
        for (k, &word) in bits.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                kernel.total += kernel.entry(k * 64 + word.trailing_zeros() as usize).1;
                word &= word - 1;
                kernel.entries += 1;
            }
        }
        kernel
    }

    /// The kernel of `p` with `d_min² = d2min < TABLE_D2`: reads the rows
    /// in reach, in the grid's [`Order`], through masks that are exact, so
    /// every bit left is a candidate in reach; weights are table look-ups.
    fn list_near<const ONE: bool>(
        &self,
        p: usize,
        d2min: usize,
        kernel: &mut Vec<(usize, f64)>,
    ) -> Listed {
        // Written by index into a list long enough for any reach.
        if kernel.len() < self.t.list_max {
            kernel.resize(self.t.list_max, (0, 0.0));
        }
        let mut n = 0;
        let (sx, sy) = self.xy(p);
        let g = sy + GUARD;
        let weights = &self.t.weights[self.t.weight_row[d2min]..];
        let spans = &self.t.spans[self.t.span_row[d2min]..self.t.span_row[d2min + 1]];
        let reach = (spans.len() - 1) as isize; // < GUARD: d_min < 32
        let mut total = 0.0;
        for k in 0..2 * reach + 1 {
            let dy = match self.t.order {
                // 0, −1, 1, −2, 2, …
                Order::CentreOut => (k + 1) / 2 * if k % 2 == 1 { -1 } else { 1 },
                Order::Rows => k - reach,
            };
            let span = spans[dy.unsigned_abs()] as usize;
            let dy2 = (dy * dy).wrapping_sub(d2min as isize) as usize; // the sums below do not wrap
            let y = g.wrapping_add_signed(dy);
            // Rows off the grid are guard rows and hold nothing.
            let base = y.wrapping_sub(GUARD).wrapping_mul(self.t.w);
            // The span's columns on the grid, 64 at a time.
            let (mut x0, x1) = (sx.saturating_sub(span), (sx + span).min(self.t.w - 1));
            while x0 <= x1 {
                let mut word =
                    self.cols::<ONE>(y, x0 as isize) & u64::MAX >> (63 - (x1 - x0).min(63));
                while word != 0 {
                    let x = x0 + word.trailing_zeros() as usize;
                    word &= word - 1;
                    let wgt = weights[(x.abs_diff(sx).pow(2)).wrapping_add(dy2)];
                    kernel[n] = (base.wrapping_add(x), wgt);
                    n += 1;
                    total += wgt;
                }
                x0 += 64;
            }
        }
        Listed { total, entries: n }
    }
}

impl<const W: usize, const N: usize> Annulus<W, N> {
    /// The annulus of `d2min` (with its kernel's row half-widths `spans`,
    /// as in [`Candidates`]) on a grid `w` wide, `stride` words a row of
    /// the candidate bits, its rows in `order`;
    /// `None` when it takes more than `W` words.
    fn new(
        d2min: usize,
        (w, stride): (usize, usize),
        spans: &[i64],
        order: Order,
    ) -> Option<Annulus<W, N>> {
        assert_eq!(N, 64 * W, "an annulus has 64 bits a word");
        let mut ann = Annulus {
            pieces: Vec::new(),
            ends: [0; W],
            cells: [0; N],
            ring: [0; W],
            rotate: stride == 3 && spans.iter().all(|&a| w + a as usize <= 64),
        };
        let reach = spans.len() as i64 - 1;
        let rows: Vec<i64> = match order {
            Order::CentreOut => std::iter::once(0)
                .chain((1..=reach).flat_map(|dy| [-dy, dy]))
                .collect(),
            Order::Rows => (-reach..=reach).collect(),
        };
        let mut pos = 0;
        for dy in rows {
            let a = spans[dy.unsigned_abs() as usize];
            // A span is one word, and its rows lie within the guard rows.
            if 2 * a >= 64 || dy.abs() >= 32 {
                return None;
            }
            // The row's cells at `d² ≥ d2min`, left to right.
            let cells: Vec<i64> = (-a..=a)
                .filter(|dx| (dx * dx + dy * dy) as usize >= d2min)
                .collect();
            if cells.is_empty() {
                if dy == 0 {
                    // Never: `√d2min ≤ dx ≤ √d2min + 3τ` holds an integer.
                    return None;
                }
                continue;
            }
            let runs: Vec<&[i64]> = cells.chunk_by(|l, r| r - l == 1).collect();
            // One run, or two mirrored about `dx = 0`.
            let (left, gap) = match runs[..] {
                [run] => (run.len(), 0),
                [l, r] => (l.len(), (r[0] - l[l.len() - 1] - 1) as usize),
                _ => unreachable!("a row of an annulus has one run or two"),
            };
            let len = cells.len();
            if pos % 64 + len > 64 {
                pos = pos.next_multiple_of(64); // rows never straddle
            }
            if pos + len > N {
                return None;
            }
            ann.pieces.push(Piece {
                at: i32::try_from(dy * 64 * stride as i64 - a).ok()?,
                row: i16::try_from(dy * stride as i64).ok()?,
                cut: (64 - (2 * a + 1)) as u8,
                left: left as u8,
                gap: gap as u8,
                pos: (pos % 64) as u8,
            });
            for end in &mut ann.ends[pos / 64..] {
                *end = ann.pieces.len();
            }
            for &dx in &cells {
                let offset = i16::try_from(dy * w as i64 + dx).ok()?;
                let above = (dx * dx + dy * dy) as u32 - d2min as u32;
                ann.cells[pos] = offset as u16 as u32 | above << 16;
                ann.ring[pos / 64] |= ((above == 0) as u64) << (pos % 64);
                pos += 1;
            }
        }
        Some(ann)
    }
}

impl Window {
    /// The window: it decides every `d_min²` whose reach (`d² ≤ max_d2`)
    /// stays inside it.
    fn new(w: usize, max_d2: &[usize], weight: impl Fn(usize, usize) -> f64) -> Window {
        let (r, side) = (WINDOW_R, 2 * WINDOW_R + 1);
        let cells: Vec<(i64, i64)> = (0..side * side)
            .map(|i| ((i % side) as i64 - r as i64, (i / side) as i64 - r as i64))
            .collect();
        let d2_of = |(dx, dy): (i64, i64)| (dx * dx + dy * dy) as usize;
        let mut offset = [0; 64];
        for (o, &(dx, dy)) in offset.iter_mut().zip(&cells) {
            *o = (dy * w as i64 + dx) as i32;
        }
        let mut win = Window {
            offset,
            rings: [(0, 0); WINDOW_RINGS],
            weight: [[0.0; 64]; WINDOW_RINGS],
            nearest: [(0, 0); WINDOW_NEAREST],
            row_total: vec![0.0; WINDOW_RINGS << 10],
        };
        let (mut k, mut last) = (0, 0);
        // A cell just outside the window is (r + 1, 0), at d² = (r + 1)².
        for d2min in (1..max_d2.len()).take_while(|&d2min| max_d2[d2min] < (r + 1) * (r + 1)) {
            let ring = mask(&cells, |c| d2_of(c) == d2min);
            if ring == 0 {
                continue; // no cell at this distance (not a sum of two squares)
            }
            let reach = mask(&cells, |c| (1..=max_d2[d2min]).contains(&d2_of(c)));
            win.rings[k] = (ring, reach);
            last = d2min;
            let ws = &mut win.weight[k];
            for (i, &c) in cells.iter().enumerate() {
                if reach >> i & 1 == 1 {
                    ws[i] = weight(d2min, d2_of(c));
                }
            }
            for row in 0..side {
                for pattern in 0..1 << side {
                    win.row_total[k << 10 | row << 7 | pattern] = (0..side)
                        .filter(|&col| pattern >> col & 1 == 1)
                        .map(|col| ws[row * side + col])
                        .sum();
                }
            }
            k += 1;
        }
        assert_eq!(k, WINDOW_RINGS, "the window decides d_min² 1, 2, 4 and 5");
        // Every cell outside the window is at `d² ≥ (r + 1)²`.
        let beyond = (r + 1) * (r + 1);
        let nearest = (last + 1..beyond)
            .map(|d2| (mask(&cells, |c| d2_of(c) == d2), d2))
            .filter(|&(ring, _)| ring != 0);
        let mut n = 0;
        for ring in nearest {
            win.nearest[n] = ring;
            n += 1;
        }
        assert_eq!(n, WINDOW_NEAREST, "the window finds d_min² 8, 9, 10 and 13");
        win
    }
}

/// What the window decides for the pattern `bits`, as a [`Memo`].
fn decide(win: &Window, bits: u64, order: Order) -> Memo {
    const SIDE: usize = 2 * WINDOW_R + 1;
    // The first ring that holds a candidate, without a branch per ring.
    let hits = win
        .rings
        .iter()
        .map(|r| r.0)
        .chain(win.nearest.iter().map(|n| n.0))
        .enumerate()
        .fold(0u32, |m, (k, ring)| m | ((bits & ring != 0) as u32) << k);
    let k = hits.trailing_zeros() as usize;
    if k >= WINDOW_RINGS {
        let k = k.min(WINDOW_RINGS + WINDOW_NEAREST) as u64;
        return Memo {
            key: bits | k << 56,
            total: 0.0,
        };
    }
    let kernel = bits & win.rings[k].1;
    let mut total = 0.0;
    match order {
        Order::CentreOut => {
            let row_total = &win.row_total[k << 10..(k + 1) << 10];
            for row in 0..SIDE {
                let pattern = (kernel >> (SIDE * row)) & ((1 << SIDE) - 1);
                total += row_total[(row << 7) | pattern as usize];
            }
        }
        Order::Rows => {
            let mut cells = kernel;
            while cells != 0 {
                total += win.weight[k][cells.trailing_zeros() as usize];
                cells &= cells - 1;
            }
        }
    }
    Memo {
        key: bits | (kernel.count_ones() as u64) << 49 | (k as u64) << 56,
        total,
    }
}

/// The distance along a one-word row from column `x` to its nearest set
/// bit: two bit counts; 64 when the row is empty.
#[inline(always)]
fn row_distance(row: u64, x: usize) -> usize {
    let right = (row >> x).trailing_zeros();
    let left = (row << (63 - x)).leading_zeros();
    right.min(left) as usize
}

fn mask(cells: &[(i64, i64)], keep: impl Fn((i64, i64)) -> bool) -> u64 {
    cells
        .iter()
        .enumerate()
        .filter(|&(_, &c)| keep(c))
        .fold(0, |m, (i, _)| m | 1 << i)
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
        let (sx, sy) = ((p % c.t.w) as f64, (p / c.t.w) as f64);
        let dist = |q: usize| ((q % c.t.w) as f64 - sx).hypot((q / c.t.w) as f64 - sy);
        let cands: Vec<usize> = (0..c.t.w * c.t.h).filter(|&q| c.get(q)).collect();
        let d_min = cands.iter().map(|&q| dist(q)).fold(f64::INFINITY, f64::min);
        let mut out: Vec<(usize, f64)> = cands
            .into_iter()
            .filter(|&q| dist(q) <= d_min + REACH_CELLS + 1e-12)
            .map(|q| (q, weight(d_min, dist(q))))
            .collect();
        out.sort_by_key(|e| e.0);
        out
    }

    /// The entries of a kernel, any form.
    fn entries(k: &Kernel, p: usize, list: &[(usize, f64)]) -> (Vec<(usize, f64)>, f64) {
        let packed = |words: &[u64], entry: &dyn Fn(usize) -> (i32, f64)| {
            (0..64 * words.len())
                .filter(|&i| words[i / 64] >> (i % 64) & 1 == 1)
                .map(|i| entry(i))
                .map(|(offset, weight)| ((p as isize + offset as isize) as usize, weight))
                .collect::<Vec<_>>()
        };
        match k {
            Kernel::Near(nk) => (
                packed(&[nk.bits], &|i| (nk.offset[i], nk.weight[i])),
                nk.total,
            ),
            Kernel::Packed(pk) => (packed(&pk.bits, &|i| pk.entry(i)), pk.total),
            Kernel::Wide(pk) => (packed(&pk.bits, &|i| pk.entry(i)), pk.total),
            Kernel::Listed(l) => (list[..l.entries].to_vec(), l.total),
        }
    }

    /// [`Candidates::kernel_of`] for `Candidates::check`: the kernel by its
    /// route, checked against the plain listing of every row in reach.
    pub(super) fn checked<'a>(
        c: &'a mut Candidates,
        p: usize,
        list: &mut Vec<(usize, f64)>,
    ) -> Kernel<'a> {
        let mut want = Vec::new();
        let want_total = c.list_wide(p, &mut want);
        want.sort_by_key(|e| e.0);
        let k = c.kernel_by_route(p, list);
        let (got, total) = entries(&k, p, list);
        assert_kernel(got, total, want.clone(), &format!("sender {p}"));
        assert!((total - want_total).abs() < 1e-12, "sender {p}");
        k
    }

    /// `got` (any order) and its `total` are the brute-force kernel `want`.
    fn assert_kernel(mut got: Vec<(usize, f64)>, total: f64, want: Vec<(usize, f64)>, what: &str) {
        got.sort_by_key(|e| e.0);
        assert_eq!(got.len(), want.len(), "{what}");
        for (g, e) in got.iter().zip(&want) {
            assert_eq!(g.0, e.0, "{what}");
            assert!((g.1 - e.1).abs() < 1e-15, "{what}");
        }
        assert!(
            (total - want.iter().map(|e| e.1).sum::<f64>()).abs() < 1e-12,
            "{what}"
        );
    }

    #[test]
    fn kernel_matches_brute_force_on_wide_and_narrow_grids() {
        let (mut near_hits, mut packed_hits) = (0, 0);
        for (w, h) in [(9, 7), (70, 40), (130, 12), (62, 30), (50, 40), (59, 20)] {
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
            let mut k_list = Vec::new();
            // A sender is full, never a candidate itself.
            let senders: Vec<usize> = (0..w * h).filter(|&p| !c.get(p)).collect();
            // Twice: the second pass reads the window's decisions back from
            // the memo.
            for p in senders.iter().chain(&senders).copied() {
                let what = format!("grid {w}x{h}, cell {p}");
                let want = brute(&c, p);
                let k = c.kernel_of(p, &mut k_list);
                let (got, total) = entries(&k, p, &k_list);
                let route = match k {
                    Kernel::Near(_) => {
                        near_hits += 1;
                        "window"
                    }
                    Kernel::Packed(_) => {
                        packed_hits += 1;
                        "packed"
                    }
                    Kernel::Wide(_) => "wide",
                    Kernel::Listed(_) => "listed",
                };
                assert_kernel(got, total, want, &format!("{route}, {what}"));
            }
            for p in (0..w * h).step_by(7) {
                let total = c.kernel(p, &mut k_list);
                assert_kernel(
                    k_list.clone(),
                    total,
                    brute(&c, p),
                    &format!("grid {w}x{h}, cell {p}"),
                );
            }
        }
        assert!(near_hits > 100, "the window path ran {near_hits} times");
        assert!(packed_hits > 100, "the packed path ran {packed_hits} times");
    }
}
