//! Products with separate cooling regions (`docs/optimizer.md`, "Products
//! with separate cooling regions"): one stroke per group of cooling regions.
//!
//! Why: a single stroke over two pads must cross the bare gap between them
//! and lays paste there, which is only waste (an IGBT baseplate with two
//! DBC pads is the common case). Each group (`Product::cooling_groups`) is
//! optimized as a product of its own, in its window with its own amount,
//! exactly as a sub-area of a split product is (`super::split`); the best
//! strokes are then put in the order and directions that make the rapids
//! between them shortest, with the nozzle off in between, and the whole
//! path is evaluated on the whole product with the whole product's amount.
//! Each stroke keeps its group's own amount (its own `λ`, the feed set per
//! stroke): one `λ = amount / L` over all strokes would give each group an
//! amount in proportion to its stroke's length, not to its area, and the
//! groups were optimized for their areas.
//!
//! A product with one group, or with `[[split]]` tables (which override the
//! groups), or `--strokes 1`, is optimized as before: [`separate_groups`]
//! says `None`, and nothing of this module runs.

use super::machine::MachineLimits;
use super::runs::BestPath;
use super::runs::{Progress, RunsConfig};
use super::split::{Joined, SplitError, SplitResult, SubArea, join_delivered, optimize_area};
use crate::geom::{Point, dist, polyline_length};
use crate::machine::Profile;
use crate::model::{Model, ModelOptions};
use crate::path::{Path, Stroke};
use crate::product::{CoolingGroup, Product};

/// How many strokes a path may have (`--strokes`, spec: `strokes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strokes {
    /// One stroke per group of cooling regions (the default).
    #[default]
    Auto,
    /// One stroke over the whole domain, as in the paper.
    One,
}

impl Strokes {
    /// As `--strokes` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Strokes::Auto => "auto",
            Strokes::One => "1",
        }
    }
}

/// The groups to give a stroke each, or `None` when the product is
/// optimized as one stroke: `strokes` is [`Strokes::One`], the product has
/// `[[split]]` tables, or its cooling surface is one group.
pub fn separate_groups(product: &Product, strokes: Strokes) -> Option<Vec<CoolingGroup>> {
    if strokes == Strokes::One || !product.splits.is_empty() {
        return None;
    }
    let groups = product.cooling_groups();
    (groups.len() > 1).then_some(groups)
}

/// Optimizes every group of `groups` with `config` (the same seed for each,
/// as the sub-areas of a split product: their problems differ), one after
/// the other, each over the thread pool; then joins the best strokes in
/// travel order and evaluates them on the whole product.
pub fn optimize_groups(
    product: &Product,
    groups: &[CoolingGroup],
    options: ModelOptions,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<SplitResult, SplitError> {
    let mut areas = Vec::with_capacity(groups.len());
    for (index, group) in groups.iter().enumerate() {
        let (sub, origin) = product.group_product(index, group);
        areas.push(optimize_area(
            (index, Joined::Travel),
            (sub, origin, group.window),
            (None, None),
            options,
            (config, threads, progress),
            machine,
        )?);
    }
    let (path, evaluation, machine, whole) =
        join_delivered(product, options, Joined::Travel, &mut areas, machine)?;
    Ok(SplitResult {
        areas,
        joined: Joined::Travel,
        groups: groups.to_vec(),
        path,
        evaluation,
        machine,
        whole,
    })
}

/// The best strokes of `areas` (groups) in product coordinates, in the
/// travel order, each with its group's own amount scaled so that together
/// they lay `whole`'s default amount.
pub(super) fn travel_path(whole: &Model, areas: &[SubArea], picked: &[&BestPath]) -> Path {
    let strokes: Vec<Stroke> = areas
        .iter()
        .enumerate()
        .map(|(i, area)| {
            let o = area.origin;
            picked[i].path.strokes[0]
                .iter()
                .map(|p| [p[0] + o[0], p[1] + o[1]])
                .collect()
        })
        .collect();
    // Each stroke lays its group's own amount, scaled so that the strokes
    // lay the whole product's amount together (the groups' masks are cut
    // from other windows than the whole one's, so the sum may differ by a
    // rounding). One λ over strokes of groups whose lengths do not follow
    // their areas would starve one group and flood another.
    let own: Vec<f64> = areas
        .iter()
        .enumerate()
        .map(|(i, _)| picked[i].evaluation.metrics.amount_mm3)
        .collect();
    let scale = whole.default_amount_mm3 / own.iter().sum::<f64>();
    let mut ordered = Vec::with_capacity(strokes.len());
    let mut lambdas = Vec::with_capacity(strokes.len());
    for (i, forward) in travel_order(&strokes) {
        let mut stroke = strokes[i].clone();
        if !forward {
            stroke.reverse();
        }
        let lambda = own[i] * scale / polyline_length(&stroke);
        lambdas.push(vec![lambda; stroke.len() - 1]);
        ordered.push(stroke);
    }
    Path {
        lambda_mm3_per_mm: Some(lambdas),
        ..Path::from_strokes(ordered)
    }
}

/// The summed length of the rapids between consecutive strokes, mm: from
/// each stroke's last point to the next one's first.
pub fn travel_mm(strokes: &[Stroke]) -> f64 {
    strokes
        .windows(2)
        .filter_map(|w| Some(dist(*w[0].last()?, *w[1].first()?)))
        .fold(0.0, |a, b| a + b)
}

/// Strokes up to this many are ordered exactly (Held–Karp over orders and
/// directions: `2^n · (2n)²` steps, 2.4 M at 12); more, greedily.
const EXACT_UP_TO: usize = 12;

/// A stroke's place in the travel order: its index, and whether it is
/// laid as given (`true`) or backwards.
pub type Visit = (usize, bool);

/// The order and directions of `strokes` that make [`travel_mm`] least.
/// Any stroke may be laid backwards (the model lays a stroke the same both
/// ways). Of two orders with the same travel the first found is kept, and
/// the order is turned round (which keeps its travel) when it would end on
/// a lower stroke index than it starts from, so that the first group tends
/// to come first. Deterministic: no randomness, fixed loop order. Strokes
/// need at least one point each.
pub fn travel_order(strokes: &[Stroke]) -> Vec<Visit> {
    let n = strokes.len();
    if n < 2 {
        return (0..n).map(|i| (i, true)).collect();
    }
    let ends: Vec<[Point; 2]> = strokes.iter().map(|s| [s[0], s[s.len() - 1]]).collect();
    // A visit starts at ends[i][0] when forward.
    let start = |(i, fwd): Visit| ends[i][usize::from(!fwd)];
    let end = |(i, fwd): Visit| ends[i][usize::from(fwd)];
    let mut visits = if n <= EXACT_UP_TO {
        held_karp(n, &|a, b| dist(end(a), start(b)))
    } else {
        nearest_next(n, &|a, b| dist(end(a), start(b)))
    };
    if visits.last().map(|v| v.0) < visits.first().map(|v| v.0) {
        visits.reverse();
        visits.iter_mut().for_each(|v| v.1 = !v.1);
    }
    visits
}

/// The shortest open tour over `n` strokes, each visited once in either
/// direction, `travel(a, b)` the rapid from visit `a` to visit `b`.
fn held_karp(n: usize, travel: &dyn Fn(Visit, Visit) -> f64) -> Vec<Visit> {
    let visit = |k: usize| (k / 2, k.is_multiple_of(2));
    let states = 2 * n;
    let full = (1usize << n) - 1;
    let mut best = vec![f64::INFINITY; (full + 1) * states];
    let mut from = vec![usize::MAX; (full + 1) * states];
    for k in 0..states {
        best[(1 << (k / 2)) * states + k] = 0.0;
    }
    for mask in 1..=full {
        for k in 0..states {
            let here = best[mask * states + k];
            if !here.is_finite() {
                continue;
            }
            for next in 0..states {
                let bit = 1 << (next / 2);
                if mask & bit != 0 {
                    continue;
                }
                let cell = (mask | bit) * states + next;
                let cost = here + travel(visit(k), visit(next));
                if cost < best[cell] {
                    best[cell] = cost;
                    from[cell] = k;
                }
            }
        }
    }
    let mut last = 0;
    for k in 1..states {
        if best[full * states + k] < best[full * states + last] {
            last = k;
        }
    }
    let (mut mask, mut k) = (full, last);
    let mut order = vec![visit(k)];
    while from[mask * states + k] != usize::MAX {
        let previous = from[mask * states + k];
        mask &= !(1 << (k / 2));
        k = previous;
        order.push(visit(k));
    }
    order.reverse();
    order
}

/// From stroke 0 forwards, each time the nearest unvisited stroke end.
fn nearest_next(n: usize, travel: &dyn Fn(Visit, Visit) -> f64) -> Vec<Visit> {
    let mut order = vec![(0, true)];
    let mut left: Vec<usize> = (1..n).collect();
    while !left.is_empty() {
        let here = order[order.len() - 1];
        let (at, visit) = left
            .iter()
            .enumerate()
            .flat_map(|(at, &i)| [(at, (i, true)), (at, (i, false))])
            .fold((0, (left[0], true)), |best, candidate| {
                if travel(here, candidate.1) < travel(here, best.1) {
                    candidate
                } else {
                    best
                }
            });
        left.remove(at);
        order.push(visit);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ordered(strokes: &[Stroke]) -> Vec<Stroke> {
        travel_order(strokes)
            .into_iter()
            .map(|(i, forward)| {
                let mut s = strokes[i].clone();
                if !forward {
                    s.reverse();
                }
                s
            })
            .collect()
    }

    fn all_orders_best(strokes: &[Stroke]) -> f64 {
        // Every order and direction, for a handful of strokes.
        fn go(left: &mut Vec<Stroke>, done: &mut Vec<Stroke>, best: &mut f64) {
            if left.is_empty() {
                *best = best.min(travel_mm(done));
                return;
            }
            for i in 0..left.len() {
                let s = left.remove(i);
                for fwd in [true, false] {
                    let mut t = s.clone();
                    if !fwd {
                        t.reverse();
                    }
                    done.push(t);
                    go(left, done, best);
                    done.pop();
                }
                left.insert(i, s);
            }
        }
        let mut best = f64::INFINITY;
        go(&mut strokes.to_vec(), &mut Vec::new(), &mut best);
        best
    }

    #[test]
    fn the_order_and_directions_give_the_least_travel() {
        // Four strokes scattered so that file order and directions are poor.
        let strokes: Vec<Stroke> = vec![
            vec![[0.0, 0.0], [10.0, 0.0]],
            vec![[50.0, 40.0], [60.0, 40.0]],
            vec![[12.0, 5.0], [12.0, 30.0]],
            vec![[40.0, 0.0], [20.0, 35.0]],
        ];
        let ordered = ordered(&strokes);
        assert_eq!(ordered.len(), 4);
        let got = travel_mm(&ordered);
        let want = all_orders_best(&strokes);
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        assert!(got < travel_mm(&strokes));
        // Every stroke is there once, maybe reversed.
        for s in &strokes {
            let r: Stroke = s.iter().rev().copied().collect();
            assert_eq!(ordered.iter().filter(|o| *o == s || **o == r).count(), 1);
        }
    }

    #[test]
    fn two_strokes_start_with_the_first_and_join_their_near_ends() {
        let strokes: Vec<Stroke> = vec![
            vec![[10.0, 0.0], [0.0, 0.0]],
            vec![[30.0, 0.0], [20.0, 0.0]],
        ];
        let ordered = ordered(&strokes);
        assert_eq!(
            ordered,
            vec![
                vec![[0.0, 0.0], [10.0, 0.0]],
                vec![[20.0, 0.0], [30.0, 0.0]]
            ]
        );
        assert_eq!(travel_mm(&ordered), 10.0);
    }

    #[test]
    fn many_strokes_are_ordered_greedily_and_kept_whole() {
        let strokes: Vec<Stroke> = (0..EXACT_UP_TO + 3)
            .map(|i| {
                let x = ((i * 7) % 15) as f64 * 10.0;
                vec![[x, 0.0], [x + 5.0, 3.0]]
            })
            .collect();
        let ordered = ordered(&strokes);
        assert_eq!(ordered.len(), strokes.len());
        assert!(travel_mm(&ordered) < travel_mm(&strokes));
    }
}
