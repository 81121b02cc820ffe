//! The checks of an export as report entries: what each one says when it
//! passes, and how each violation reads (`docs/programs.md` steps 2–7).

use super::corners::{SlowCorner, UnroundedCorner};
use super::envelope::EnvelopeViolation;
use super::feed::Feed;
use super::keepout::KeepOutViolation;
use super::profile::{Envelope, Motion, Profile};
use super::report::Check;
use super::segments::ShortSegment;
use super::selfcheck::Mismatch;
use crate::path::Path;
use serde::Serialize;

/// What the path itself must be for a program: strokes of two or more
/// finite points, no dots (a program lays beads only).
pub fn path(path: &Path, notes: &mut Vec<String>) -> Check {
    let mut problems = Vec::new();
    for (i, s) in path.strokes.iter().enumerate() {
        if s.len() < 2 {
            problems.push(format!(
                "strokes[{i}] has {} point(s); a stroke needs at least 2",
                s.len()
            ));
        }
        if let Some(j) = s
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            problems.push(format!("strokes[{i}][{j}] is not a finite point"));
        }
    }
    if !path.dots.is_empty() {
        problems.push(format!(
            "the path carries {} dot(s) (material laid standing still); the export lays beads at a constant λ only",
            path.dots.len()
        ));
    }
    if let Some(lambdas) = &path.lambda_mm3_per_mm {
        let all: Vec<f64> = lambdas.iter().flatten().copied().collect();
        let (lo, hi) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| {
                (a.min(*l), b.max(*l))
            });
        if hi - lo > 1e-9 * hi.abs() {
            notes.push(format!(
                "the path's own amounts per segment ({lo:.4}..{hi:.4} mm³/mm) are not reproduced: the program lays one λ"
            ));
        }
    }
    Check::from_violations(
        "path",
        &problems,
        format!(
            "{} stroke(s), {} segment(s)",
            path.strokes.len(),
            path.segment_count()
        ),
        "the path cannot be run".into(),
    )
}

/// Where the bead (centre line ± bead_width/2) leaves the product's
/// domain: past its edge the material lands on the fixture. Judged on the
/// as-run path (product coordinates); one entry per stroke, at its worst
/// point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DomainOvershoot {
    pub stroke: usize,
    /// How far the bead's edge reaches past the domain's edge, mm.
    pub out_mm: f64,
    pub at: crate::geom::Point,
    #[serde(skip)]
    domain: [f64; 2],
    #[serde(skip)]
    bead_width_mm: f64,
}

impl std::fmt::Display for DomainOvershoot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "strokes[{}]: the bead reaches {:.3} mm past the domain's edge at ({:.3}, {:.3}) \
             (domain [0, {}] × [0, {}] mm, bead width {} mm)",
            self.stroke,
            self.out_mm,
            self.at[0],
            self.at[1],
            self.domain[0],
            self.domain[1],
            self.bead_width_mm
        )
    }
}

pub fn domain_overshoot(run: &Path, product: &crate::product::Product) -> Vec<DomainOvershoot> {
    let bead_width_mm = product.process.bead_width_mm;
    let half = bead_width_mm / 2.0;
    let (w, h) = (product.domain.width, product.domain.height);
    let tol = 1e-9;
    let mut out = Vec::new();
    for (stroke, s) in run.strokes.iter().enumerate() {
        let worst = s
            .iter()
            .map(|p| {
                let out = (half - p[0])
                    .max(p[0] + half - w)
                    .max(half - p[1])
                    .max(p[1] + half - h);
                (out, *p)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((out_mm, at)) = worst.filter(|(out, _)| *out > tol) {
            out.push(DomainOvershoot {
                stroke,
                out_mm,
                at,
                domain: [w, h],
                bead_width_mm,
            });
        }
    }
    out
}

/// The bead must stay on the product's domain.
pub fn domain(overshoot: &[DomainOvershoot]) -> Check {
    Check::from_violations(
        "domain",
        overshoot,
        "the bead stays on the product".into(),
        "the bead leaves the product's domain".into(),
    )
}

/// Amounts that differ by more than this share of the request fail the
/// amount check.
pub const AMOUNT_TOLERANCE: f64 = 1e-3;

/// The amount is what was asked (docs/programs.md, Dispenser kinds): bead
/// plus dots within 0.1 % of it; where the strokes lay amounts of their
/// own (`strokes`, else empty), each stroke's within 0.1 % of its share.
pub fn amount(
    run: &super::as_run::AsRun,
    requested_mm3: f64,
    strokes: &[super::export::StrokeAmount],
) -> Check {
    let total = run.total_mm3();
    let mut problems: Vec<String> = ((total - requested_mm3).abs()
        > AMOUNT_TOLERANCE * requested_mm3)
        .then(|| {
            format!(
                "bead {:.3} mm³ + dwells {:.3} mm³ = {total:.3} mm³, not the {requested_mm3:.3} mm³ \
                 asked for{}",
                run.bead_mm3,
                run.dots_mm3,
                if run.dots_mm3 >= requested_mm3 {
                    " (the dwells alone lay more: shorten pre_flow/post_flow)"
                } else {
                    ""
                }
            )
        })
        .into_iter()
        .collect();
    for (i, s) in strokes.iter().enumerate() {
        if s.miss() > AMOUNT_TOLERANCE {
            problems.push(format!(
                "strokes[{i}] lays {:.3} mm³ (bead and its dwells), not its share of {:.3} mm³",
                s.laid_mm3, s.target_mm3
            ));
        }
    }
    Check::from_violations(
        "amount",
        &problems,
        format!(
            "bead {:.3} mm³ + dwells {:.3} mm³ = {total:.3} mm³{}",
            run.bead_mm3,
            run.dots_mm3,
            if strokes.is_empty() {
                String::new()
            } else {
                format!(", each of the {} strokes its own share", strokes.len())
            }
        ),
        "the program does not lay the amount asked for".into(),
    )
}

/// Step 2: the pump rate inside the rate window (a valve's feed inside
/// the feed range), for each stroke's feed (`feeds`, one per stroke).
pub fn rate(feeds: &[Feed], profile: &Profile) -> Check {
    let d = &profile.dispenser;
    let words = |feed: &Feed| {
        format!(
            "pump at {:.3} mm³/s{}, F{} mm/min",
            feed.pump_rate_mm3_per_s,
            feed.setpoint
                .map_or(String::new(), |q| format!(" (setpoint {q})")),
            feed.feed_mm_per_min,
        )
    };
    let one = !super::feed::per_stroke(feeds);
    let (problems, summary): (Vec<String>, String) = match feeds.first() {
        Some(feed) if one => (feed.problem(profile).into_iter().collect(), words(feed)),
        _ => (
            feeds
                .iter()
                .enumerate()
                .filter_map(|(i, f)| f.problem(profile).map(|p| format!("strokes[{i}]: {p}")))
                .collect(),
            feeds
                .iter()
                .enumerate()
                .map(|(i, f)| format!("strokes[{i}] {}", words(f)))
                .collect::<Vec<_>>()
                .join("; "),
        ),
    };
    Check::from_violations(
        "rate window",
        &problems,
        summary,
        format!(
            "this bead does not fit the dispenser (rate {}..{} mm³/s)",
            d.rate_min_mm3_per_s, d.rate_max_mm3_per_s
        ),
    )
}

#[derive(Serialize)]
struct CornerViolation {
    #[serde(flatten)]
    corner: SlowCorner,
    not_rounded: Option<String>,
}

impl std::fmt::Display for CornerViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.corner)?;
        match &self.not_rounded {
            Some(why) => write!(f, "; not rounded: {why}"),
            None => Ok(()),
        }
    }
}

/// Step 3: the corners that stay slow: all slow ones, or with
/// `--round-corners` those that could not be rounded.
pub fn corners(
    slow: &[SlowCorner],
    unrounded: &[UnroundedCorner],
    rounded: usize,
    round_corners: bool,
    m: &Motion,
) -> Check {
    let violations: Vec<CornerViolation> = if round_corners {
        unrounded
            .iter()
            .map(|u| CornerViolation {
                corner: u.corner.clone(),
                not_rounded: Some(u.reason.clone()),
            })
            .collect()
    } else {
        slow.iter()
            .map(|c| CornerViolation {
                corner: c.clone(),
                not_rounded: None,
            })
            .collect()
    };
    Check::from_violations(
        "corners",
        &violations,
        format!(
            "every junction keeps at least {} of the feed{}",
            m.min_corner_speed_ratio,
            if rounded == 0 {
                String::new()
            } else {
                format!(" ({rounded} corners rounded)")
            }
        ),
        format!(
            "{} corner(s) slow the head below {} of the feed{}",
            violations.len(),
            m.min_corner_speed_ratio,
            if round_corners {
                " and could not be rounded"
            } else {
                " (--round-corners may help)"
            }
        ),
    )
}

/// Step 3: segments shorter than `min_segment`.
pub fn segments(short: &[ShortSegment], m: &Motion) -> Check {
    Check::from_violations(
        "segments",
        short,
        format!(
            "every segment is at least min_segment = {} mm",
            m.min_segment_mm
        ),
        format!(
            "{} segment(s) shorter than min_segment = {} mm",
            short.len(),
            m.min_segment_mm
        ),
    )
}

/// Step 4: bead and nozzle against the taboo zones.
pub fn keepout(violations: &[KeepOutViolation], zones: usize, profile: &Profile) -> Check {
    Check::from_violations(
        "keep-out",
        violations,
        format!(
            "bead and nozzle keep {} mm from all {zones} taboo zone(s)",
            profile.keepout.clearance_mm
        ),
        format!(
            "{} move(s) come too close to a taboo zone",
            violations.len()
        ),
    )
}

/// Step 4: the work envelope.
pub fn envelope(violations: &[EnvelopeViolation], e: &Envelope) -> Check {
    Check::from_violations(
        "envelope",
        violations,
        format!("every point inside x {:?}, y {:?}, z {:?}", e.x, e.y, e.z),
        format!("{} move(s) leave the work envelope", violations.len()),
    )
}

/// Step 5: the stitch points of a split product.
pub fn stitches(problems: &[String], count: usize) -> Check {
    Check::from_violations(
        "stitch points",
        problems,
        if count == 0 {
            "the product has no stitch points".into()
        } else {
            format!("one stroke through all {count} stitch point(s)")
        },
        "the path does not keep its stitch points".into(),
    )
}

/// Step 7: the program read back against the `moves` intended moves;
/// `hint`, what may have gone wrong, follows a failure in brackets.
pub fn self_check(
    result: Result<Option<Mismatch>, String>,
    moves: usize,
    hint: Option<&str>,
) -> Check {
    let mut check = match result {
        Ok(None) => Check::from_violations::<String>(
            "self-check",
            &[],
            format!("the program reads back as the {moves} intended moves (to 1e-6 mm)"),
            String::new(),
        ),
        Ok(Some(mismatch)) => Check::from_violations(
            "self-check",
            &[mismatch],
            String::new(),
            "the program does not read back as intended".into(),
        ),
        Err(why) => Check::from_violations(
            "self-check",
            &[why],
            String::new(),
            "the importer cannot read the program".into(),
        ),
    };
    if let (Some(hint), Some(first)) = (hint, check.problems.first_mut()) {
        *first = format!("{first} ({hint})");
    }
    check
}

/// `--max-cycle-time`: the cycle time within the limit.
pub fn cycle_time(cycle: &super::cycle::CycleTime, limit_s: f64) -> Check {
    let over: Vec<String> = (cycle.total_s > limit_s)
        .then(|| {
            format!(
                "the cycle takes {:.2} s, {:.2} s over the limit of {limit_s} s",
                cycle.total_s,
                cycle.total_s - limit_s
            )
        })
        .into_iter()
        .collect();
    Check::from_violations(
        "cycle time",
        &over,
        format!("{:.2} s, within {limit_s} s", cycle.total_s),
        "the cycle takes longer than --max-cycle-time".into(),
    )
}
