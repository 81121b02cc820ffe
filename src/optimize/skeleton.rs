//! A start along the arms of a cooling surface (issue 32;
//! `docs/optimizer.md`, "Shapes with arms").
//!
//! Why: on a surface with fingers (an E, a comb, a T) the paste has to be
//! laid along each finger, because the squeeze spreads a bead about as far
//! as the finger is wide and no farther. A stroke through cluster centres
//! ([`super::start::tour`]) jumps across the slots, where the objective's
//! initial-overflow term (`docs/model.md §4.2`) punishes it, and the coarse
//! phase's `⌈K/2⌉` segments cannot follow four fingers. On an E and a comb
//! of our own, 0 of 16 runs converged from the tour (coverage 76 % and
//! 66 %), while a hand-drawn walk along the fingers converged at once.
//!
//! So: the medial axis (skeleton) of the window's cooling cells, pruned of
//! the short spurs that run into convex corners, is a tree whose leaves are
//! the arms' tips. The shortest open walk that passes along every branch
//! walks the tree's longest leaf-to-leaf path once and every other branch
//! out and back. Its corners are the start stroke; a run needs at least as
//! many segments as the walk has.
//!
//! Only surfaces with arms get it: one 8-connected piece without holes
//! whose pruned skeleton has three leaves or more. A blob (its skeleton
//! prunes to a point), a bar or an L (two leaves), a ring or a frame (a
//! hole), or separate pads keep the tour start, unchanged.

use crate::geom::{Point, dist2_point_segment};
use crate::model::Model;
use crate::model::edt::edt;

/// A cell is surface when at least half of it is cooling surface and less
/// than half of it taboo (as for the tour start's sites).
const SURFACE_SHARE: f64 = 0.5;

/// A branch from a leaf is an arm when it reaches beyond the inscribed disc
/// at its junction by at least this many times its own mean half-width: a
/// finger sticks out by several widths, a corner spur of a square pad by
/// less than one.
const ARM_LENGTH_IN_WIDTHS: f64 = 1.0;

/// The walk's corners are kept where the skeleton bends by more than this
/// many cells (Douglas–Peucker tolerance): a one-cell staircase is not a
/// bend.
const BEND_CELLS: f64 = 1.5;

/// Walks with more segments than this are left to the tour start: such a
/// stroke is more than a run of 1 000 evaluations can refine.
pub const MAX_SEGMENTS: usize = 24;

/// The start walk of the cooling surface inside `window`: its corners, in
/// mm, in walking order. `None` when the surface has no arms (see the
/// module's text).
pub fn arms_walk(model: &Model, window: [f64; 4]) -> Option<Vec<Point>> {
    let (nx, ny, cell) = (model.grid.nx, model.grid.ny, model.grid.cell);
    let inside = |ix: usize, iy: usize| {
        let c = iy * nx + ix;
        let p = [(ix as f64 + 0.5) * cell, (iy as f64 + 0.5) * cell];
        model.masks.cool[c] >= SURFACE_SHARE
            && model.masks.tab[c] < SURFACE_SHARE
            && p[0] >= window[0]
            && p[0] <= window[2]
            && p[1] >= window[1]
            && p[1] <= window[3]
    };
    let surface: Vec<bool> = (0..nx * ny).map(|c| inside(c % nx, c / nx)).collect();
    let image = Image {
        nx,
        ny,
        on: surface,
    };
    if !image.is_one_piece_without_holes() {
        return None;
    }
    let radius = edt(
        &image
            .on
            .iter()
            .map(|&s| f64::from(u8::from(s)))
            .collect::<Vec<_>>(),
        model.grid,
    );
    let mut skeleton = image.clone();
    skeleton.thin();
    let mut tree = Tree::spanning(&skeleton)?;
    tree.prune_spurs(&radius);
    let walk = tree.walk()?;
    let corners = simplify(&walk, nx, BEND_CELLS);
    if corners.len() < 3 || corners.len() - 1 > MAX_SEGMENTS {
        return None;
    }
    Some(
        corners
            .iter()
            .map(|&c| {
                [
                    ((c % nx) as f64 + 0.5) * cell,
                    ((c / nx) as f64 + 0.5) * cell,
                ]
            })
            .collect(),
    )
}

/// A binary image on the model's grid.
#[derive(Clone)]
struct Image {
    nx: usize,
    ny: usize,
    on: Vec<bool>,
}

/// The 8 neighbours in the order P2..P9 of Zhang and Suen (north first,
/// clockwise; y grows upwards here, which only mirrors the order).
const RING: [(i64, i64); 8] = [
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
];

impl Image {
    fn get(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.nx
            && (y as usize) < self.ny
            && self.on[y as usize * self.nx + x as usize]
    }

    fn neighbours(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = ((c % self.nx) as i64, (c / self.nx) as i64);
        RING.iter()
            .filter(move |&&(dx, dy)| self.get(x + dx, y + dy))
            .map(move |&(dx, dy)| (y + dy) as usize * self.nx + (x + dx) as usize)
    }

    /// One 8-connected piece, and every cell off it reaches the grid's
    /// border through cells off it (4-connected): no hole.
    fn is_one_piece_without_holes(&self) -> bool {
        let Some(first) = self.on.iter().position(|&s| s) else {
            return false;
        };
        let mut seen = vec![false; self.on.len()];
        let mut stack = vec![first];
        seen[first] = true;
        while let Some(c) = stack.pop() {
            for n in self.neighbours(c) {
                if !seen[n] {
                    seen[n] = true;
                    stack.push(n);
                }
            }
        }
        if self.on.iter().zip(&seen).any(|(&on, &s)| on && !s) {
            return false;
        }
        let (nx, ny) = (self.nx, self.ny);
        let mut outside = vec![false; self.on.len()];
        let mut stack: Vec<usize> = (0..nx * ny)
            .filter(|&c| {
                let (x, y) = (c % nx, c / nx);
                !self.on[c] && (x == 0 || y == 0 || x == nx - 1 || y == ny - 1)
            })
            .collect();
        for &c in &stack {
            outside[c] = true;
        }
        while let Some(c) = stack.pop() {
            let (x, y) = ((c % nx) as i64, (c / nx) as i64);
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (qx, qy) = (x + dx, y + dy);
                if qx < 0 || qy < 0 || qx >= nx as i64 || qy >= ny as i64 {
                    continue;
                }
                let q = qy as usize * nx + qx as usize;
                if !self.on[q] && !outside[q] {
                    outside[q] = true;
                    stack.push(q);
                }
            }
        }
        self.on.iter().zip(&outside).all(|(&on, &out)| on || out)
    }

    /// Zhang–Suen thinning (Comm. ACM 27(3), 1984): peel boundary cells in
    /// two alternating sub-steps until none goes, leaving 8-connected
    /// lines one cell wide along the medial axis.
    fn thin(&mut self) {
        loop {
            let mut changed = false;
            for step in 0..2 {
                let mut gone = Vec::new();
                for c in 0..self.on.len() {
                    if !self.on[c] {
                        continue;
                    }
                    let (x, y) = ((c % self.nx) as i64, (c / self.nx) as i64);
                    let p: [bool; 8] = RING.map(|(dx, dy)| self.get(x + dx, y + dy));
                    let b = p.iter().filter(|&&v| v).count();
                    let a = (0..8).filter(|&i| !p[i] && p[(i + 1) % 8]).count();
                    // P2·P4·P6 and P4·P6·P8 (first), P2·P4·P8 and P2·P6·P8 (second).
                    let (first, second) = if step == 0 {
                        (p[0] && p[2] && p[4], p[2] && p[4] && p[6])
                    } else {
                        (p[0] && p[2] && p[6], p[0] && p[4] && p[6])
                    };
                    if (2..=6).contains(&b) && a == 1 && !first && !second {
                        gone.push(c);
                    }
                }
                changed |= !gone.is_empty();
                for c in gone {
                    self.on[c] = false;
                }
            }
            if !changed {
                return;
            }
        }
    }
}

/// A spanning tree of the skeleton's cells (8-adjacency), which removes
/// the little triangles that thinning leaves where a line turns.
struct Tree {
    nx: usize,
    /// `adjacent[c]`: the tree's neighbours of cell `c` (empty off the tree).
    adjacent: Vec<Vec<usize>>,
}

impl Tree {
    /// Breadth-first from the lowest skeleton cell; `None` without cells.
    fn spanning(skeleton: &Image) -> Option<Tree> {
        let first = skeleton.on.iter().position(|&s| s)?;
        let mut adjacent = vec![Vec::new(); skeleton.on.len()];
        let mut seen = vec![false; skeleton.on.len()];
        let mut queue = std::collections::VecDeque::from([first]);
        seen[first] = true;
        while let Some(c) = queue.pop_front() {
            for n in skeleton.neighbours(c) {
                if !seen[n] {
                    seen[n] = true;
                    adjacent[c].push(n);
                    adjacent[n].push(c);
                    queue.push_back(n);
                }
            }
        }
        Some(Tree {
            nx: skeleton.nx,
            adjacent,
        })
    }

    fn step(&self, a: usize, b: usize) -> f64 {
        let (ax, ay) = ((a % self.nx) as f64, (a / self.nx) as f64);
        let (bx, by) = ((b % self.nx) as f64, (b / self.nx) as f64);
        (ax - bx).hypot(ay - by)
    }

    fn leaves(&self) -> Vec<usize> {
        (0..self.adjacent.len())
            .filter(|&c| self.adjacent[c].len() == 1)
            .collect()
    }

    /// The cells from leaf `leaf` up to (not including) the first cell with
    /// three tree neighbours or more, and that cell; `None` when the branch
    /// ends in another leaf (the tree is a line).
    fn branch(&self, leaf: usize) -> Option<(Vec<usize>, usize)> {
        let mut cells = vec![leaf];
        let (mut prev, mut at) = (usize::MAX, leaf);
        loop {
            let next = self.adjacent[at].iter().copied().find(|&n| n != prev)?;
            if self.adjacent[next].len() >= 3 {
                return Some((cells, next));
            }
            if self.adjacent[next].len() == 1 {
                return None;
            }
            cells.push(next);
            (prev, at) = (at, next);
        }
    }

    /// Removes, round after round, the leaf branches that are not arms
    /// ([`ARM_LENGTH_IN_WIDTHS`]; `radius` is the cells' distance to the
    /// surface's edge), until every leaf ends an arm.
    fn prune_spurs(&mut self, radius: &[f64]) {
        loop {
            let mut spurs = Vec::new();
            for leaf in self.leaves() {
                let Some((cells, junction)) = self.branch(leaf) else {
                    return;
                };
                let mut length = self.step(cells[cells.len() - 1], junction);
                for w in cells.windows(2) {
                    length += self.step(w[0], w[1]);
                }
                let half_width = cells.iter().map(|&c| radius[c]).sum::<f64>() / cells.len() as f64;
                let beyond = length + radius[leaf] - radius[junction];
                if beyond < ARM_LENGTH_IN_WIDTHS * 2.0 * half_width {
                    spurs.push(cells);
                }
            }
            if spurs.is_empty() {
                return;
            }
            for cells in spurs {
                for &c in &cells {
                    for n in std::mem::take(&mut self.adjacent[c]) {
                        self.adjacent[n].retain(|&m| m != c);
                    }
                }
            }
        }
    }

    /// Distances along the tree from `from` (cells), and each cell's parent.
    fn distances(&self, from: usize) -> (Vec<f64>, Vec<usize>) {
        let mut d = vec![f64::INFINITY; self.adjacent.len()];
        let mut parent = vec![usize::MAX; self.adjacent.len()];
        d[from] = 0.0;
        let mut stack = vec![from];
        while let Some(c) = stack.pop() {
            for &n in &self.adjacent[c] {
                if d[n].is_infinite() {
                    d[n] = d[c] + self.step(c, n);
                    parent[n] = c;
                    stack.push(n);
                }
            }
        }
        (d, parent)
    }

    /// The open walk along every branch: from one end of the longest
    /// leaf-to-leaf path to the other, each side branch out and back on the
    /// way. `None` with fewer than three leaves (a line needs no walk).
    fn walk(&self) -> Option<Vec<usize>> {
        let leaves = self.leaves();
        if leaves.len() < 3 {
            return None;
        }
        let farthest = |d: &[f64]| {
            leaves
                .iter()
                .copied()
                .max_by(|&a, &b| d[a].total_cmp(&d[b]).then(b.cmp(&a)))
        };
        let a = farthest(&self.distances(leaves[0]).0)?;
        let (from_a, parent) = self.distances(a);
        let b = farthest(&from_a)?;
        // The cells of the a–b path, walked last at each of its cells.
        let mut on_path = vec![false; self.adjacent.len()];
        let mut c = b;
        while c != usize::MAX {
            on_path[c] = true;
            c = parent[c];
        }
        let mut walk = Vec::new();
        self.visit(a, usize::MAX, &on_path, &mut walk);
        Some(walk)
    }

    /// Depth first from `c` (entered from `prev`): side branches first,
    /// returning to `c` after each, then on along the main path.
    fn visit(&self, c: usize, prev: usize, on_path: &[bool], walk: &mut Vec<usize>) {
        // An explicit stack: a skeleton can be thousands of cells long.
        enum Step {
            Enter(usize, usize),
            Back(usize),
        }
        let mut todo = vec![Step::Enter(c, prev)];
        while let Some(step) = todo.pop() {
            match step {
                Step::Back(c) => walk.push(c),
                Step::Enter(c, prev) => {
                    walk.push(c);
                    let mut side: Vec<usize> = Vec::new();
                    let mut main = None;
                    for &n in &self.adjacent[c] {
                        if n == prev {
                            continue;
                        }
                        if on_path[n] {
                            main = Some(n);
                        } else {
                            side.push(n);
                        }
                    }
                    // Pushed in reverse: the main path is taken last.
                    if let Some(m) = main {
                        todo.push(Step::Enter(m, c));
                    }
                    for &n in side.iter().rev() {
                        todo.push(Step::Back(c));
                        todo.push(Step::Enter(n, c));
                    }
                }
            }
        }
    }
}

/// Douglas–Peucker on the walk's cells (on a grid `nx` wide): the first
/// and the last cell, and every cell farther than `tolerance` cells from
/// the chord of the span it splits. A branch walked out and back keeps its
/// tip, which lies far from the chord back to its junction.
fn simplify(walk: &[usize], nx: usize, tolerance: f64) -> Vec<usize> {
    let at = |c: usize| [(c % nx) as f64, (c / nx) as f64];
    let mut keep = vec![false; walk.len()];
    let Some(last) = walk.len().checked_sub(1) else {
        return Vec::new();
    };
    keep[0] = true;
    keep[last] = true;
    let mut spans = vec![(0, last)];
    while let Some((i, j)) = spans.pop() {
        let (a, b) = (at(walk[i]), at(walk[j]));
        let farthest = (i + 1..j)
            .map(|k| (k, dist2_point_segment(at(walk[k]), a, b).sqrt()))
            .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)));
        if let Some((k, d)) = farthest
            && d > tolerance
        {
            keep[k] = true;
            spans.push((i, k));
            spans.push((k, j));
        }
    }
    walk.iter()
        .zip(&keep)
        .filter(|&(_, &k)| k)
        .map(|(&c, _)| c)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelOptions;
    use crate::product::Product;

    fn model(cooling: &str, width: f64, height: f64) -> Model {
        let text = format!(
            "name = \"t\"\n[domain]\nwidth = {width}\nheight = {height}\ncell = 1.0\n\
             [process]\ngap = 0.5\nbead_width = 2.5\n{cooling}"
        );
        let product = Product::from_toml_str(&text, "t.toml").expect("product");
        Model::new(&product, ModelOptions::default())
    }

    fn walk_of(cooling: &str, width: f64, height: f64) -> Option<Vec<Point>> {
        arms_walk(&model(cooling, width, height), [0.0, 0.0, width, height])
    }

    const E: &str = "[[cooling]]\nouter = [[10, 10], [45, 10], [45, 18], [18, 18], [18, 22], \
        [45, 22], [45, 30], [18, 30], [18, 34], [45, 34], [45, 42], [10, 42]]\n";
    const COMB: &str = "[[cooling]]\nouter = [[10, 10], [57, 10], [57, 45], [49, 45], \
        [49, 18], [44, 18], [44, 45], [36, 45], [36, 18], [31, 18], [31, 45], [23, 45], \
        [23, 18], [18, 18], [18, 45], [10, 45]]\n";

    /// The fingers' tips (within `reach` mm of `tip`) that the walk turns at.
    fn visits(walk: &[Point], tip: Point, reach: f64) -> bool {
        walk.iter()
            .any(|p| (p[0] - tip[0]).abs() <= reach && (p[1] - tip[1]).abs() <= reach)
    }

    #[test]
    fn the_walk_of_an_e_turns_at_each_finger_tip_and_runs_along_the_fingers() {
        let walk = walk_of(E, 55.0, 52.0).expect("an E has arms");
        // Tips at x = 45 on the fingers' centre lines y = 14, 26, 38; a tip
        // of the walk lies within about a half-width of the finger's end.
        for y in [14.0, 26.0, 38.0] {
            assert!(visits(&walk, [41.0, y], 4.0), "finger at y = {y}: {walk:?}");
        }
        // The walk stays on the E (every corner on a surface cell).
        let on_e = |p: Point| {
            (p[0] >= 10.0 && p[0] <= 18.0 && p[1] >= 10.0 && p[1] <= 42.0)
                || (p[0] >= 10.0
                    && p[0] <= 45.0
                    && [10.0, 22.0, 34.0]
                        .iter()
                        .any(|&y0| p[1] >= y0 && p[1] <= y0 + 8.0))
        };
        assert!(walk.iter().all(|&p| on_e(p)), "{walk:?}");
        assert!(walk.len() - 1 <= 8, "{} segments: {walk:?}", walk.len() - 1);
    }

    #[test]
    fn the_walk_of_a_comb_visits_all_four_fingers() {
        let walk = walk_of(COMB, 67.0, 55.0).expect("a comb has arms");
        for x in [14.0, 27.0, 40.0, 53.0] {
            assert!(visits(&walk, [x, 41.0], 4.0), "finger at x = {x}: {walk:?}");
        }
        assert!(
            walk.len() - 1 <= 12,
            "{} segments: {walk:?}",
            walk.len() - 1
        );
    }

    #[test]
    fn blobs_bars_ls_and_rings_keep_the_tour_start() {
        let square = "[[cooling]]\nouter = [[5, 5], [45, 5], [45, 45], [5, 45]]\n";
        assert_eq!(walk_of(square, 50.0, 50.0), None, "a square pad");
        let bar = "[[cooling]]\nouter = [[5, 12], [95, 12], [95, 24], [5, 24]]\n";
        assert_eq!(walk_of(bar, 100.0, 36.0), None, "a strip");
        let l = "[[cooling]]\nouter = [[5, 5], [45, 5], [45, 15], [15, 15], [15, 45], [5, 45]]\n";
        assert_eq!(walk_of(l, 50.0, 50.0), None, "an L");
        let frame = "[[cooling]]\nouter = [[5, 5], [45, 5], [45, 45], [5, 45]]\n\
                     holes = [[[15, 15], [35, 15], [35, 35], [15, 35]]]\n";
        assert_eq!(walk_of(frame, 50.0, 50.0), None, "a frame");
        let two = "[[cooling]]\nouter = [[5, 5], [20, 5], [20, 45], [5, 45]]\n\
                   [[cooling]]\nouter = [[30, 5], [45, 5], [45, 45], [30, 45]]\n";
        assert_eq!(walk_of(two, 50.0, 50.0), None, "two pads");
    }

    #[test]
    fn a_t_pad_has_three_arms() {
        let t = "[[cooling]]\nouter = [[20, 5], [30, 5], [30, 35], [45, 35], [45, 45], [5, 45], \
                 [5, 35], [20, 35]]\n";
        let walk = walk_of(t, 50.0, 50.0).expect("a T has arms");
        for tip in [[8.0, 40.0], [42.0, 40.0], [25.0, 8.0]] {
            assert!(visits(&walk, tip, 4.0), "tip {tip:?}: {walk:?}");
        }
    }
}
