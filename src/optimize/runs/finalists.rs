//! A run's best few distinct paths (`docs/optimizer.md`, "Paths that hold
//! under physics", Selection): the delivered path is chosen among more than
//! each run's single best, because the heuristic's best is often the path
//! that exploits its blind spot, while a near-best path of another shape
//! holds under Hele-Shaw too.
//!
//! Distinct means that no coordinate pair is closer than [`DISTINCT`] of
//! the window in every coordinate: two candidates whose normalised
//! coordinates all lie within it are one path for this purpose, and only
//! the better is kept. Offering a candidate never changes the run's best,
//! its history or any number the run reports.

use super::BestPath;

/// How many paths a run keeps.
pub const KEPT: usize = 4;

/// The largest normalised coordinate difference at which two candidates
/// are the same path (2 % of the window: on a 50 mm part, 1 mm, under half
/// a bead width).
pub const DISTINCT: f64 = 0.02;

/// The kept paths, best first (ties: the earlier candidate first).
#[derive(Debug, Default)]
pub struct Finalists {
    kept: Vec<BestPath>,
}

fn same_path(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= DISTINCT)
}

impl Finalists {
    /// Keeps `candidate` if it is among the best [`KEPT`] distinct paths so
    /// far; a kept path that is the same path and scores worse goes.
    pub fn offer(&mut self, candidate: &BestPath) {
        let value = candidate.evaluation.objective;
        if !value.is_finite() {
            return;
        }
        if self.kept.len() == KEPT
            && self
                .kept
                .last()
                .is_some_and(|worst| value >= worst.evaluation.objective)
        {
            return;
        }
        if self
            .kept
            .iter()
            .any(|k| same_path(&k.x, &candidate.x) && k.evaluation.objective <= value)
        {
            return;
        }
        self.kept.retain(|k| !same_path(&k.x, &candidate.x));
        let at = self
            .kept
            .partition_point(|k| k.evaluation.objective <= value);
        self.kept.insert(at, candidate.clone());
        self.kept.truncate(KEPT);
    }

    pub fn into_paths(self) -> Vec<BestPath> {
        self.kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Evaluation, Metrics, Terms};
    use crate::path::Path;

    fn candidate(x: f64, objective: f64) -> BestPath {
        BestPath {
            x: vec![x, 0.5],
            path: Path::from_strokes(vec![vec![[0.0, 0.0], [1.0, 1.0]]]),
            evaluation: Evaluation {
                objective,
                metrics: Metrics::default(),
                terms: Terms::default(),
                initial_void_area_mm2: 0.0,
                sealed_cells: 0,
            },
            machine: None,
        }
    }

    fn kept(f: &Finalists) -> Vec<(f64, f64)> {
        f.kept
            .iter()
            .map(|k| (k.x[0], k.evaluation.objective))
            .collect()
    }

    #[test]
    fn a_near_copy_of_a_kept_path_replaces_it_only_when_better() {
        let mut f = Finalists::default();
        f.offer(&candidate(0.10, 0.5));
        f.offer(&candidate(0.11, 0.6)); // the same path, worse: dropped
        assert_eq!(kept(&f), vec![(0.10, 0.5)]);
        f.offer(&candidate(0.115, 0.4)); // the same path, better: replaces
        assert_eq!(kept(&f), vec![(0.115, 0.4)]);
    }

    #[test]
    fn the_best_distinct_paths_are_kept_best_first() {
        let mut f = Finalists::default();
        for (i, v) in [0.9, 0.3, 0.7, 0.1, 0.5, 0.8].iter().enumerate() {
            f.offer(&candidate(0.1 * i as f64, *v));
        }
        assert_eq!(
            kept(&f).iter().map(|k| k.1).collect::<Vec<_>>(),
            vec![0.1, 0.3, 0.5, 0.7]
        );
        f.offer(&candidate(0.95, f64::INFINITY));
        assert_eq!(f.kept.len(), KEPT);
    }
}
