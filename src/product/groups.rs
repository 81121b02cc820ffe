//! Groups of cooling regions (`docs/optimizer.md`, "Products with separate
//! cooling regions"): the parts of a cooling surface that one stroke can
//! serve. Two regions are in one group when their outlines, each grown by
//! the bead width, overlap: their beads would meet, so one stroke can lay
//! both without crossing bare heatsink. Each region is one connected piece
//! (an outer ring with its holes), so the pieces of the spec are the regions.
//!
//! Grown outlines overlap exactly when the regions are less than two bead
//! widths apart (a Minkowski sum with a disc); `geo`'s polygon distance
//! (zero when one touches or holds the other) decides that, after a cheap
//! test of the grown bounding boxes.

use geo::{Distance, Euclidean};

use super::Product;

/// One group: its cooling regions and the window its stroke is optimized in.
#[derive(Debug, Clone, PartialEq)]
pub struct CoolingGroup {
    /// Indices into `Product::cooling`, ascending.
    pub regions: Vec<usize>,
    /// The regions' bounding box grown by the bead width and clipped to the
    /// domain, `[x0, y0, x1, y1]` in product coordinates.
    pub window: [f64; 4],
}

impl Product {
    /// The groups of the cooling surface, ordered by their lowest region
    /// index (so the order follows the file, and is the same on every run).
    pub fn cooling_groups(&self) -> Vec<CoolingGroup> {
        let bead = self.process.bead_width_mm;
        let n = self.cooling.len();
        let polygons: Vec<_> = self.cooling.iter().map(|r| r.to_geo()).collect();
        let bounds: Vec<[f64; 4]> = self.cooling.iter().map(|r| r.bounds()).collect();
        let mut group: Vec<usize> = (0..n).collect();
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (bounds[i], bounds[j]);
                let reach = 2.0 * bead;
                let apart = a[0] - reach >= b[2]
                    || b[0] - reach >= a[2]
                    || a[1] - reach >= b[3]
                    || b[1] - reach >= a[3];
                if !apart && Euclidean.distance(&polygons[i], &polygons[j]) < reach {
                    let (gi, gj) = (root(&mut group, i), root(&mut group, j));
                    // The lower index is the root, so a group's root is its
                    // first region.
                    group[gi.max(gj)] = gi.min(gj);
                }
            }
        }
        let mut groups: Vec<CoolingGroup> = Vec::new();
        let mut of_root: Vec<Option<usize>> = vec![None; n];
        for i in 0..n {
            let r = root(&mut group, i);
            let g = *of_root[r].get_or_insert_with(|| {
                groups.push(CoolingGroup {
                    regions: Vec::new(),
                    window: [0.0; 4],
                });
                groups.len() - 1
            });
            groups[g].regions.push(i);
        }
        let (width, height, cell) = (self.domain.width, self.domain.height, self.domain.cell);
        for g in &mut groups {
            let b = g.regions.iter().map(|&i| bounds[i]).fold(
                [
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ],
                |u, b| {
                    [
                        u[0].min(b[0]),
                        u[1].min(b[1]),
                        u[2].max(b[2]),
                        u[3].max(b[3]),
                    ]
                },
            );
            // The lower-left corner on a line of the whole product's grid,
            // so that the group's cells are the whole product's cells: a
            // group scored on cells of its own could lay its bead clear of
            // its partial edge cells and still touch the whole grid's,
            // which the initial-overflow term (w 1000) reacts to
            // (docs/optimizer.md, "Products with separate cooling regions").
            let snap = |x: f64| (x / cell + 1e-9).floor() * cell;
            g.window = [
                snap((b[0] - bead).max(0.0)),
                snap((b[1] - bead).max(0.0)),
                (b[2] + bead).min(width),
                (b[3] + bead).min(height),
            ];
        }
        groups
    }
}

/// The root of `i` in the union–find forest `parent`, with path halving.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

#[cfg(test)]
mod tests {
    use crate::product::Product;

    fn product(cooling: &str) -> Product {
        let text = format!(
            "name = \"t\"\n[domain]\nwidth = 100.0\nheight = 50.0\n\
             [process]\ngap = 0.5\nbead_width = 2.5\n{cooling}"
        );
        Product::from_toml_str(&text, "t.toml").unwrap()
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> String {
        format!("[[cooling]]\nouter = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]]\n")
    }

    #[test]
    fn pads_further_apart_than_two_bead_widths_are_separate_groups() {
        // 5.5 mm apart with a 2.5 mm bead: the grown outlines stay apart.
        let p = product(&(rect(5.0, 5.0, 40.0, 45.0) + &rect(45.5, 5.0, 95.0, 45.0)));
        let groups = p.cooling_groups();
        assert_eq!(groups.len(), 2);
        assert_eq!(groups[0].regions, vec![0]);
        // Grown by the bead, the lower-left corner moved down onto the
        // whole product's grid (cells of 2 mm): 2.5 → 2.0, 43.0 → 42.0.
        assert_eq!(groups[0].window, [2.0, 2.0, 42.5, 47.5]);
        // Clipped to the domain on the right.
        assert_eq!(groups[1].window, [42.0, 2.0, 97.5, 47.5]);
    }

    #[test]
    fn pads_closer_than_two_bead_widths_are_one_group() {
        // 4.5 mm apart: the grown outlines overlap by half a millimetre.
        let p = product(&(rect(5.0, 5.0, 40.0, 45.0) + &rect(44.5, 5.0, 95.0, 45.0)));
        let groups = p.cooling_groups();
        assert_eq!(groups.len(), 1);
        assert_eq!(groups[0].regions, vec![0, 1]);
        assert_eq!(groups[0].window, [2.0, 2.0, 97.5, 47.5]);
    }

    #[test]
    fn groups_chain_and_keep_the_file_order() {
        // 0 and 2 are far apart but both close to 1; 3 stands alone.
        let p = product(
            &(rect(5.0, 5.0, 20.0, 20.0)
                + &rect(80.0, 5.0, 95.0, 20.0)
                + &rect(22.0, 5.0, 78.0, 20.0)
                + &rect(5.0, 30.0, 95.0, 45.0)),
        );
        let groups = p.cooling_groups();
        let members: Vec<_> = groups.iter().map(|g| g.regions.clone()).collect();
        assert_eq!(members, vec![vec![0, 1, 2], vec![3]]);
    }

    #[test]
    fn a_pad_in_the_hole_of_a_ring_far_from_its_edge_is_a_group_of_its_own() {
        // Bounding boxes nest, yet the pad is 10 mm from the ring.
        let ring = "[[cooling]]\nouter = [[5.0, 5.0], [95.0, 5.0], [95.0, 45.0], [5.0, 45.0]]\n\
                    holes = [[[15.0, 10.0], [15.0, 40.0], [85.0, 40.0], [85.0, 10.0]]]\n";
        let p = product(&(ring.to_string() + &rect(25.0, 20.0, 75.0, 30.0)));
        assert_eq!(p.cooling_groups().len(), 2);
    }
}
