//! The as-run panel (issue 14, Report): the path as a machine lays it
//! (`docs/programs.md`, "Dispenser kinds and the as-run path"): its short
//! pieces, so that rounded corners show as the arcs the machine runs, each
//! coloured by its bead `λ` (mm³/mm) on a scale from the path's least to
//! its most, and the dwell dots of pre- and post-flow.

use super::frame::{Frame, mm};
use super::panels::{self, DEPOSIT_LEVELS, points_attr};
use super::scene::Scene;
use super::style::{INK, PATH_INK, Rgb, sequential, sig};
use crate::path::Path;
use svg::node::element::{Circle, Group, Polyline};

/// The least and the most `λ` of the path's pieces (finite ones), mm³/mm;
/// `None` for a path without its own amounts per piece.
pub fn range(path: &Path) -> Option<[f64; 2]> {
    let lambdas = path.lambda_mm3_per_mm.as_ref()?;
    lambdas
        .iter()
        .flatten()
        .copied()
        .filter(|l| l.is_finite())
        .fold(None, |r: Option<[f64; 2]>, l| {
            Some(r.map_or([l, l], |[lo, hi]| [lo.min(l), hi.max(l)]))
        })
}

/// The colour scale for a range of `λ`: the range itself, widened
/// downwards to at least 2 % of its top, so that a bead of one `λ` up to
/// the planner's rounding (a valve's constant feed) shows as one colour at
/// the top (as a path of one `λ` does), not as noise stretched over the
/// whole scale.
pub fn scale([lo, hi]: [f64; 2]) -> [f64; 2] {
    let min_span = 0.02 * hi.abs();
    if hi - lo >= min_span {
        return [lo, hi];
    }
    [hi - min_span, hi]
}

/// Where `λ` sits on the scale `[lo, hi]`, quantised to the scale's
/// levels (0 the least); a path of one `λ` sits at the top.
pub fn level(lambda: f64, [lo, hi]: [f64; 2]) -> usize {
    let t = if hi > lo {
        (lambda - lo) / (hi - lo)
    } else {
        1.0
    };
    (t.clamp(0.0, 1.0) * (DEPOSIT_LEVELS - 1) as f64).round() as usize
}

fn level_colour(level: usize) -> Rgb {
    sequential(level as f64 / (DEPOSIT_LEVELS - 1) as f64)
}

/// The panel's note: the scale's ends and the dots.
pub fn note(path: &Path, [lo, hi]: [f64; 2]) -> String {
    let dots = match path.dots.len() {
        0 => String::new(),
        1 => " · 1 dwell dot".to_string(),
        n => format!(" · {n} dwell dots"),
    };
    format!("λ from {} to {} mm³/mm{dots}", sig(lo), sig(hi))
}

/// The panel: faded target areas, the bead in runs of pieces of one colour
/// level (round caps, so a run overlaps the next by half a bead), a thin
/// centre line, and each dot as a dark ring around the bead.
pub fn plot(scene: &Scene, path: &Path, range: [f64; 2], frame: &Frame) -> Group {
    let px = frame.mm_per_px();
    let mut beads = Group::new()
        .set("class", "lambda")
        .set("fill", "none")
        .set("stroke-width", mm(scene.bead_width_mm))
        .set("stroke-linecap", "round")
        .set("stroke-linejoin", "round");
    let mut centre = Group::new()
        .set("class", "centre-line")
        .set("fill", "none")
        .set("stroke", PATH_INK.hex())
        .set("stroke-width", mm(0.6 * px))
        .set("stroke-opacity", 0.6);
    let lambdas = path.lambda_mm3_per_mm.as_deref().unwrap_or(&[]);
    for (stroke, lambda) in path.strokes.iter().zip(lambdas) {
        for (points, level) in runs(stroke, lambda, range) {
            beads = beads.add(
                Polyline::new()
                    .set("points", points_attr(&points))
                    .set("stroke", level_colour(level).hex()),
            );
        }
        centre = centre.add(Polyline::new().set("points", points_attr(stroke)));
    }
    // A ring just outside the bead, so that the bead's colour under a dot
    // (the slow first and last pieces) still shows.
    let mut dots = Group::new()
        .set("class", "dwell-dots")
        .set("fill", "none")
        .set("stroke", INK.hex())
        .set("stroke-width", mm(1.5 * px));
    for d in path
        .dots
        .iter()
        .filter(|d| d.at[0].is_finite() && d.at[1].is_finite())
    {
        dots = dots.add(
            Circle::new()
                .set("cx", mm(d.at[0]))
                .set("cy", mm(d.at[1]))
                .set("r", mm(scene.bead_width_mm / 2.0 + 2.0 * px)),
        );
    }
    panels::faded_targets(scene, frame)
        .add(beads)
        .add(centre)
        .add(dots)
}

/// A stroke cut where its pieces' colour level changes: each run's points
/// (sharing its ends with its neighbours) and its level.
fn runs(stroke: &[[f64; 2]], lambda: &[f64], range: [f64; 2]) -> Vec<(Vec<[f64; 2]>, usize)> {
    let mut out: Vec<(Vec<[f64; 2]>, usize)> = Vec::new();
    for (k, l) in lambda.iter().enumerate() {
        let (Some(&a), Some(&b)) = (stroke.get(k), stroke.get(k + 1)) else {
            break;
        };
        if ![a, b].iter().flatten().all(|x| x.is_finite()) || !l.is_finite() {
            continue;
        }
        let lv = level(*l, range);
        match out.last_mut() {
            Some((points, last)) if *last == lv && points.last() == Some(&a) => points.push(b),
            _ => out.push((vec![a, b], lv)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scale_spans_at_least_two_percent_of_its_top() {
        assert_eq!(scale([0.1, 0.3]), [0.1, 0.3]);
        let [lo, hi] = scale([21.44, 21.440001]);
        assert!((hi - lo - 0.02 * 21.440001).abs() < 1e-12);
        assert!(lo < 21.44 && hi == 21.440001);
        // Every piece of such a bead is one colour: the top's.
        for l in [21.44, 21.4400005, 21.440001] {
            assert_eq!(level(l, [lo, hi]), DEPOSIT_LEVELS - 1);
        }
    }

    #[test]
    fn pieces_of_one_level_run_together_and_a_change_starts_a_run() {
        let stroke = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
        let runs = runs(&stroke, &[0.1, 0.1, 0.2], [0.1, 0.2]);
        assert_eq!(
            runs,
            vec![
                (vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], 0),
                (vec![[2.0, 0.0], [3.0, 0.0]], DEPOSIT_LEVELS - 1),
            ]
        );
    }

    #[test]
    fn the_range_is_the_least_and_the_most_lambda() {
        let mut path = Path::from_strokes(vec![vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]]);
        assert_eq!(range(&path), None);
        path.lambda_mm3_per_mm = Some(vec![vec![0.3, f64::NAN]]);
        assert_eq!(range(&path), Some([0.3, 0.3]));
        path.lambda_mm3_per_mm = Some(vec![vec![0.3, 0.1]]);
        assert_eq!(range(&path), Some([0.1, 0.3]));
        assert_eq!(level(0.3, [0.3, 0.3]), DEPOSIT_LEVELS - 1);
    }
}
