//! Split products (`spec/optimizer.md`, "Split products"): each sub-area
//! is optimized as a product of its own, with its fixed points (a fixed
//! start or end, stitch points) not searched; the best sub-paths are joined
//! in order through the stitch points into one stroke, which is then
//! evaluated on the whole product with the whole product's amount (so `λ`
//! is recomputed for the joined length).
//!
//! The rules of the `[[split]]` tables (windows that do not overlap, a
//! stitch point that is one point) are checked when the product is read
//! (`crate::product`); here they are relied on.

use super::runs::{BestPath, Problem, Progress, Runs, RunsConfig, RunsError, optimize};
use crate::geom::{Point, dist};
use crate::model::{Evaluation, Model, ModelOptions, NotSettled};
use crate::path::{Path, Stroke};
use crate::product::{Product, ProductError, STITCH_TOL_MM, Split};

/// Why a split product could not be optimized.
#[derive(Debug, thiserror::Error)]
pub enum SplitError {
    #[error("the product has no [[split]] tables; optimize it as one area")]
    NotSplit,
    #[error(transparent)]
    Product(#[from] ProductError),
    #[error("split[{area}]: {source}")]
    Runs {
        area: usize,
        #[source]
        source: RunsError,
    },
    #[error("the joined path, evaluated on the whole product: {0}")]
    Joined(NotSettled),
    #[error("split[{area}], scoring a run's best sub-path: {source}")]
    Scored {
        area: usize,
        #[source]
        source: NotSettled,
    },
}

/// One sub-area and its runs; paths in the sub-product's coordinates.
#[derive(Debug, Clone)]
pub struct SubArea {
    pub index: usize,
    pub product: Product,
    /// The window's lower-left corner in product coordinates: a sub-product
    /// point plus `origin` is a product point.
    pub origin: Point,
    pub runs: Runs,
}

/// The sub-areas and their joined path.
#[derive(Debug, Clone)]
pub struct SplitResult {
    pub areas: Vec<SubArea>,
    /// One stroke through every stitch point, in product coordinates.
    pub path: Path,
    /// The joined path on the whole product, with its default amount.
    pub evaluation: Evaluation,
}

/// Optimizes every sub-area of `product` with `config` (the same seed for
/// each: their problems differ), one after the other, each over the thread
/// pool, and joins the best sub-paths.
pub fn optimize_split(
    product: &Product,
    options: ModelOptions,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
) -> Result<SplitResult, SplitError> {
    if product.splits.is_empty() {
        return Err(SplitError::NotSplit);
    }
    let mut areas = Vec::with_capacity(product.splits.len());
    for (index, split) in product.splits.iter().enumerate() {
        let (sub, origin) = product.sub_product(index)?;
        let model = Model::new(&sub, options);
        let local = |p: Point| [p[0] - origin[0], p[1] - origin[1]];
        let problem = Problem {
            model: &model,
            window: [0.0, 0.0, sub.domain.width, sub.domain.height],
            start: split.start.map(local),
            end: split.end.map(local),
        };
        let runs =
            optimize(&problem, config, threads, progress).map_err(|source| SplitError::Runs {
                area: index,
                source,
            })?;
        areas.push(SubArea {
            index,
            product: sub,
            origin,
            runs,
        });
    }
    let (path, evaluation) = joined(product, options, &areas)?;
    Ok(SplitResult {
        areas,
        path,
        evaluation,
    })
}

impl SplitResult {
    /// Selects again in every sub-area, among its first `top` runs, by
    /// `score(area, best sub-path)` (lowest wins; see `Runs::reselect`), and
    /// joins the chosen sub-paths anew. Each sub-area is scored on its own,
    /// as it was optimized. Returns each area's `(run, score)` scored.
    pub fn reselect(
        &mut self,
        product: &Product,
        options: ModelOptions,
        top: usize,
        mut score: impl FnMut(usize, &BestPath) -> Result<f64, NotSettled>,
    ) -> Result<Vec<Vec<(usize, f64)>>, SplitError> {
        let mut scored = Vec::with_capacity(self.areas.len());
        for area in &mut self.areas {
            let index = area.index;
            let list = area.runs.reselect(top, |best| score(index, best));
            scored.push(list.map_err(|source| SplitError::Scored {
                area: index,
                source,
            })?);
        }
        (self.path, self.evaluation) = joined(product, options, &self.areas)?;
        Ok(scored)
    }
}

/// The best sub-paths of `areas` joined in product coordinates, and the
/// joined path evaluated on the whole product with its default amount.
fn joined(
    product: &Product,
    options: ModelOptions,
    areas: &[SubArea],
) -> Result<(Path, Evaluation), SplitError> {
    let strokes: Vec<Stroke> = areas
        .iter()
        .zip(&product.splits)
        .map(|(area, split)| to_product(area, split))
        .collect();
    let path = Path::from_strokes(vec![join(strokes)]);
    let whole = Model::new(product, options);
    let mut ws = whole.workspace();
    let evaluation = whole.evaluate(&path, &mut ws).map_err(SplitError::Joined)?;
    Ok((path, evaluation))
}

/// The best sub-path of `area` in product coordinates. Its fixed points are
/// the split's own, bit for bit: shifting there and back could move a
/// stitch point by a rounding error.
fn to_product(area: &SubArea, split: &Split) -> Stroke {
    let origin = area.origin;
    let best = &area.runs.best_path().path;
    let mut stroke: Stroke = best.strokes[0]
        .iter()
        .map(|p| [p[0] + origin[0], p[1] + origin[1]])
        .collect();
    if let (Some(start), Some(first)) = (split.start, stroke.first_mut()) {
        *first = start;
    }
    if let (Some(end), Some(last)) = (split.end, stroke.last_mut()) {
        *last = end;
    }
    stroke
}

/// The sub-strokes in order as one stroke: where one ends at the stitch
/// point the next starts from, the point is kept once (the earlier
/// sub-area's copy); between sub-areas without a stitch point the stroke
/// runs straight from one's last point to the next one's first.
pub fn join(strokes: Vec<Stroke>) -> Stroke {
    let mut joined: Stroke = Vec::new();
    for stroke in strokes {
        let mut points = stroke.into_iter();
        if let (Some(&last), Some(first)) = (joined.last(), points.as_slice().first())
            && dist(last, *first) <= STITCH_TOL_MM
        {
            points.next();
        }
        joined.extend(points);
    }
    joined
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stitch_point_is_kept_once_and_other_joins_are_straight() {
        let joined = join(vec![
            vec![[0.0, 0.0], [5.0, 5.0]],
            vec![[5.0, 5.0 + 1e-10], [9.0, 1.0]],
            vec![[12.0, 0.0], [14.0, 3.0]],
        ]);
        assert_eq!(
            joined,
            vec![[0.0, 0.0], [5.0, 5.0], [9.0, 1.0], [12.0, 0.0], [14.0, 3.0]]
        );
    }
}
