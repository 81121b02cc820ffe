//! Spread starting means (issue 15; `docs/optimizer.md`, "CMA-ES": the
//! paper starts every run at the window centre).
//!
//! From the window centre with `σ0 = 1/6`, every run's first candidates
//! are scribbles in the middle third of the window. On a product whose
//! cooling surface is not a blob around the centre (a U, a frame, a long
//! strip) most runs settle in the local optimum next to that start: a
//! stroke over part of the surface, a thick bead squeezed into a disc.
//!
//! A **tour start** is a stroke that already spans the surface: the
//! cooling cells inside the window are cut into as many clusters as the
//! stroke has free points (k-means, seeded per run, so that runs start
//! from different strokes), and the clusters' centres are joined in the
//! open order with the shortest length. CMA-ES then starts from that
//! stroke with the run's usual `σ0`.

use super::groups::travel_order;
use super::search::SearchSpace;
use crate::geom::{Point, dist};
use crate::model::Model;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Lloyd iterations at most; the clusters of a few thousand cells settle
/// in far fewer.
const LLOYD_ITERATIONS: usize = 50;

/// A cell counts as cooling surface when at least half of it is (and less
/// than half of it is taboo).
const COOLING_SHARE: f64 = 0.5;

/// The start mean of a run on `space` (its free coordinates): a tour
/// through `free_points` cluster centres of the model's cooling cells in
/// the window, clustered with `seed`. `None` when the window holds fewer
/// cooling cells than the stroke has free points (the caller starts at
/// the centre then).
pub fn tour(model: &Model, space: &SearchSpace, seed: u64) -> Option<Vec<f64>> {
    let n = space.free_points();
    let sites = cooling_sites(model, space.window());
    if n == 0 || sites.len() < n {
        return None;
    }
    let centres = kmeans(&sites, n, seed);
    let order = travel_order(&centres.iter().map(|&c| vec![c]).collect::<Vec<_>>());
    let mut tour: Vec<Point> = order.iter().map(|&(i, _)| centres[i]).collect();
    // A fixed start or end (a stitch point) belongs next to the tour's
    // nearer end: turn the tour round when that is shorter.
    let (first, last) = (tour[0], tour[tour.len() - 1]);
    let gap = |a: Option<Point>, b: Point| a.map_or(0.0, |a| dist(a, b));
    let (start, end) = space.fixed_points();
    if gap(start, last) + gap(end, first) < gap(start, first) + gap(end, last) {
        tour.reverse();
    }
    let mut points = Vec::with_capacity(space.segments() + 1);
    points.extend(start);
    points.extend(tour);
    points.extend(end);
    Some(space.encode(&points))
}

/// Centres of the cooling cells whose centre lies in `window`.
fn cooling_sites(model: &Model, window: [f64; 4]) -> Vec<Point> {
    let (grid, masks) = (model.grid, &model.masks);
    let mut sites = Vec::new();
    for iy in 0..grid.ny {
        for ix in 0..grid.nx {
            let c = iy * grid.nx + ix;
            if masks.cool[c] < COOLING_SHARE || masks.tab[c] >= COOLING_SHARE {
                continue;
            }
            let p = [(ix as f64 + 0.5) * grid.cell, (iy as f64 + 0.5) * grid.cell];
            if p[0] >= window[0] && p[0] <= window[2] && p[1] >= window[1] && p[1] <= window[3] {
                sites.push(p);
            }
        }
    }
    sites
}

/// `k` cluster centres of `sites` (at least `k` of them): k-means++ seeding
/// with `seed`, then Lloyd's iterations until no site changes cluster.
/// Deterministic for a seed; a cluster that loses all its sites keeps its
/// centre.
fn kmeans(sites: &[Point], k: usize, seed: u64) -> Vec<Point> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut centres = vec![sites[rng.random_range(0..sites.len())]];
    let mut d2: Vec<f64> = sites.iter().map(|&s| dist2(s, centres[0])).collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        let next = if total > 0.0 {
            let mut pick = rng.random::<f64>() * total;
            let mut chosen = sites.len() - 1;
            for (i, &d) in d2.iter().enumerate() {
                if pick < d {
                    chosen = i;
                    break;
                }
                pick -= d;
            }
            chosen
        } else {
            rng.random_range(0..sites.len())
        };
        centres.push(sites[next]);
        for (d, &s) in d2.iter_mut().zip(sites) {
            *d = d.min(dist2(s, sites[next]));
        }
    }
    let mut label = vec![usize::MAX; sites.len()];
    for _ in 0..LLOYD_ITERATIONS {
        let mut changed = false;
        for (l, &s) in label.iter_mut().zip(sites) {
            let nearest = (0..k)
                .min_by(|&a, &b| dist2(s, centres[a]).total_cmp(&dist2(s, centres[b])))
                .unwrap_or(0);
            changed |= *l != nearest;
            *l = nearest;
        }
        if !changed {
            break;
        }
        let mut sum = vec![[0.0, 0.0, 0.0]; k];
        for (&l, &s) in label.iter().zip(sites) {
            sum[l][0] += s[0];
            sum[l][1] += s[1];
            sum[l][2] += 1.0;
        }
        for (c, s) in centres.iter_mut().zip(&sum) {
            if s[2] > 0.0 {
                *c = [s[0] / s[2], s[1] / s[2]];
            }
        }
    }
    centres
}

fn dist2(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A U of three bars, 10 mm wide: left arm, base, right arm.
    fn u_sites() -> Vec<Point> {
        let mut sites = Vec::new();
        for iy in 0..40 {
            for ix in 0..40 {
                let p = [ix as f64 + 0.5, iy as f64 + 0.5];
                if p[0] < 10.0 || p[0] > 30.0 || p[1] < 10.0 {
                    sites.push(p);
                }
            }
        }
        sites
    }

    #[test]
    fn clusters_of_a_u_lie_on_the_u_and_are_seeded() {
        let sites = u_sites();
        let on_u = |c: Point| c[0] < 10.0 || c[0] > 30.0 || c[1] < 10.0;
        for seed in 0..8 {
            let centres = kmeans(&sites, 6, seed);
            assert_eq!(centres.len(), 6);
            // Each bar holds at least one centre: the tour spans the U.
            assert!(
                centres.iter().any(|c| c[0] < 10.0 && c[1] > 10.0),
                "{centres:?}"
            );
            assert!(
                centres.iter().any(|c| c[0] > 30.0 && c[1] > 10.0),
                "{centres:?}"
            );
            assert!(centres.iter().any(|c| c[1] < 10.0), "{centres:?}");
            assert!(centres.iter().all(|&c| on_u(c)), "{centres:?}");
            assert_eq!(centres, kmeans(&sites, 6, seed), "same seed, same clusters");
        }
        assert_ne!(kmeans(&sites, 6, 0), kmeans(&sites, 6, 1));
    }

    #[test]
    fn the_tour_of_a_u_runs_up_one_arm_and_down_the_other() {
        let sites = u_sites();
        let centres = kmeans(&sites, 6, 3);
        let order = travel_order(&centres.iter().map(|&c| vec![c]).collect::<Vec<_>>());
        let tour: Vec<Point> = order.iter().map(|&(i, _)| centres[i]).collect();
        // The shortest open tour never jumps across the U's notch twice:
        // its ends are on the two arms or its length is that of one pass.
        let length: f64 = tour.windows(2).map(|w| dist(w[0], w[1])).sum();
        let (a, b) = (tour[0], tour[5]);
        assert!(
            (a[0] < 10.0 && b[0] > 30.0) || (a[0] > 30.0 && b[0] < 10.0),
            "ends {a:?} {b:?}, length {length}"
        );
    }
}
