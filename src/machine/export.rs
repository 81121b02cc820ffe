//! The export pipeline (`docs/programs.md`, Export, steps 1–8): fixture
//! transform, constant feed (one per stroke where the strokes carry
//! amounts of their own: Dispenser kinds), corners (optionally rounded),
//! segments,
//! keep-out, envelope, stitch points, emission through the template, the
//! self-check, cycle time and the report. The program text comes back only
//! when every check passed; nothing here writes a file except
//! `write_program`, on the caller's word.

use super::as_run::{AsRun, AsRunError, as_run, as_run_by_move, laid_mm3};
use super::checks;
use super::corners::{round_corners, slow_corners};
use super::cycle::cycle_time;
use super::emit::{Corruption, EmitError, Emitted, emit, moves_only};
use super::envelope::check_envelope;
use super::feed::{Feed, choose_feed_given};
use super::geometry::RunStroke;
use super::keepout::{check_keepout, taboo_zones};
use super::plan::{PlannedMove, ProgramPlan};
use super::profile::Profile;
use super::report::{Amounts, ExportReport, StrokeFeed};
use super::segments::{short_segments, stitch_points, stitch_problems};
use super::selfcheck::self_check;
use crate::gcode::canon::Canon;
use crate::path::Path;
use crate::product::Product;

/// Chords for the model: at most this far from the arcs they replace (the
/// importer's default, `docs/programs.md`, Import).
pub const CHORD_TOLERANCE_MM: f64 = 0.01;

/// The program's first move, the lift to safe Z, starts from wherever the
/// head stands: its X and Y are unknown.
const UNKNOWN_XY_MOVES: usize = 1;

/// The rapid to the first stroke starts there too: the cycle time starts
/// after it, above the first stroke.
const FIRST_TIMED_MOVE: usize = 2;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExportOptions {
    /// `--round-corners`: replace slow corners by tangent arcs (step 3).
    pub round_corners: bool,
    /// Further text for the program's comments (made inert).
    pub notes: Vec<String>,
    /// `--feed`: the feed (mm/min) for kinds whose feed is free (`analog`,
    /// `axis`); the pump's rate then follows from the bead. A valve's feed
    /// always follows from its rate, so it is refused there.
    pub feed_mm_per_min: Option<f64>,
    /// `--max-cycle-time`: the cycle time (s) becomes a check.
    pub max_cycle_time_s: Option<f64>,
    /// Tests only: a wrong number in the text, to show the self-check works.
    #[doc(hidden)]
    pub corruption: Option<Corruption>,
}

/// What an export produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOutcome {
    pub report: ExportReport,
    /// The path as the machine runs it, in product coordinates, for the
    /// model (`as_run`): pieces of at most cell/4 with their planned
    /// amounts, and a dot for each pre- and post-flow.
    pub run_path: Path,
    /// The canonical moves the program makes, machine coordinates.
    pub moves: Vec<PlannedMove>,
    /// The program, only when every check passed.
    pub program: Option<String>,
}

/// Why no report could be made at all.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("nothing to dispense: {0}")]
    NothingToDispense(String),
    #[error("the amount must be a positive number of mm³, got {0}")]
    Amount(f64),
    #[error(transparent)]
    Emit(#[from] EmitError),
    #[error("the program's own moves: {0}")]
    AsRun(AsRunError),
}

/// Writes a program that passed every check: atomically, and over an
/// existing file only with `force`.
pub fn write_program(
    file: &std::path::Path,
    text: &str,
    force: bool,
) -> Result<(), crate::fsio::WriteError> {
    crate::fsio::write_atomic(file, text.as_bytes(), force)
}

/// What the machine will run for a path: the feed of each stroke that lays
/// the requested amount (or its share of it), the strokes after corner
/// rounding, the program's moves and the as-run path. `export` checks
/// this; the optimizer may score it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    /// One per stroke (docs/programs.md, Dispenser kinds: per-stroke
    /// amounts); all the same when one feed lays the whole path.
    pub feeds: Vec<Feed>,
    /// Each stroke's share of the amount and what its as-run path lays;
    /// empty when one feed lays the whole path (no per-stroke amounts).
    pub stroke_amounts: Vec<StrokeAmount>,
    /// Strokes in product coordinates, after rounding.
    pub run: Vec<RunStroke>,
    pub slow: Vec<super::corners::SlowCorner>,
    pub rounded: Vec<super::corners::RoundedCorner>,
    pub unrounded: Vec<super::corners::UnroundedCorner>,
    pub emitted: Emitted,
    pub as_run: AsRun,
}

impl RunPlan {
    /// The first stroke's feed: the feed of the whole path when its strokes
    /// share one (what reports give as "the feed").
    pub fn feed(&self) -> Feed {
        self.feeds[0]
    }

    /// How far the worst stroke's feed lies outside the rate window
    /// ([`Feed::window_excess`]).
    pub fn window_excess(&self, profile: &Profile) -> f64 {
        self.feeds
            .iter()
            .map(|f| f.window_excess(profile))
            .fold(0.0, f64::max)
    }
}

/// One stroke's amount, when the strokes lay amounts of their own.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StrokeAmount {
    /// Its share of the requested amount: `Σ λ_k ℓ_k` over its segments,
    /// scaled so that the strokes together lay the amount.
    pub target_mm3: f64,
    /// Bead plus its own dwell dots, as run.
    pub laid_mm3: f64,
}

impl StrokeAmount {
    /// `|laid − target| / target`.
    pub fn miss(&self) -> f64 {
        (self.laid_mm3 - self.target_mm3).abs() / self.target_mm3
    }
}

/// Differences below this share of the amount between a stroke's own
/// amount and its share by length are rounding: one feed lays the path.
const SAME_SHARE: f64 = 1e-9;

/// Each stroke's share of `amount_mm3` when the path carries amounts per
/// stroke (docs/programs.md, Dispenser kinds: per-stroke amounts): `Σ λ_k
/// ℓ_k` over the stroke's segments, scaled so that the strokes sum to the
/// amount. `None` when one feed lays the path as before: one stroke, no
/// `lambda_mm3_per_mm` (or one that does not fit the strokes, or lays
/// nothing at all), or shares that follow the strokes' lengths.
pub fn stroke_shares(path: &Path, amount_mm3: f64) -> Result<Option<Vec<f64>>, ExportError> {
    let Some(lambdas) = &path.lambda_mm3_per_mm else {
        return Ok(None);
    };
    let strokes = &path.strokes;
    if strokes.len() < 2 || lambdas.len() != strokes.len() {
        return Ok(None);
    }
    let mut own = Vec::with_capacity(strokes.len());
    for (stroke, lambda) in strokes.iter().zip(lambdas) {
        if lambda.len() != stroke.len().saturating_sub(1) {
            return Ok(None);
        }
        let laid = stroke
            .windows(2)
            .zip(lambda)
            .map(|(w, l)| l * crate::geom::dist(w[0], w[1]))
            .fold(0.0, |a, b| a + b);
        own.push(laid);
    }
    let sum: f64 = own.iter().sum();
    let length_mm = path.length_mm();
    if !(sum.is_finite() && sum > 0.0 && length_mm > 0.0) {
        return Ok(None);
    }
    let shares: Vec<f64> = own.iter().map(|o| amount_mm3 * o / sum).collect();
    let by_length = strokes.iter().zip(&shares).all(|(stroke, share)| {
        let by_length = amount_mm3 * crate::geom::polyline_length(stroke) / length_mm;
        (share - by_length).abs() <= SAME_SHARE * amount_mm3
    });
    if by_length {
        return Ok(None);
    }
    for (i, (stroke, share)) in strokes.iter().zip(&shares).enumerate() {
        let length = crate::geom::polyline_length(stroke);
        if !(*share > 0.0 && length > 0.0) {
            return Err(ExportError::NothingToDispense(format!(
                "strokes[{i}] has {length} mm and its lambda_mm3_per_mm give it {share} mm³: \
                 each stroke of a path with amounts per stroke must have a length and an amount \
                 (or leave it out)"
            )));
        }
    }
    Ok(Some(shares))
}

/// How the amount is shared out for the amount solve: one feed group over
/// all strokes with the whole amount, or one per stroke with its share.
struct Shares {
    /// mm³ per feed group.
    targets: Vec<f64>,
    per_stroke: bool,
}

impl Shares {
    /// The feed of each stroke, from one per group.
    fn stroke_feeds(&self, group_feeds: &[Feed], strokes: usize) -> Vec<Feed> {
        if self.per_stroke {
            group_feeds.to_vec()
        } else {
            vec![group_feeds[0]; strokes]
        }
    }

    /// The bead of each group, from the strokes' feeds.
    fn group_lambdas(&self, stroke_feeds: &[Feed]) -> Vec<f64> {
        let groups = if self.per_stroke {
            stroke_feeds
        } else {
            &stroke_feeds[..1]
        };
        groups.iter().map(|f| f.lambda_mm3_per_mm).collect()
    }
}

/// Iterations of the amount solve; each changes the bead by the ratio of
/// what was asked to what was laid, and converges in two or three.
const AMOUNT_ITERATIONS: usize = 8;

/// Plans how `profile` runs `path` laying `amount_mm3` (docs/programs.md,
/// Dispenser kinds: bead plus dwell dots is the amount, so the dots come
/// out of the bead): the bead `λ` is solved so that the as-run path lays
/// the amount, corners are rounded on request at the feed found, and the
/// program is rendered. A path with amounts per stroke (`stroke_shares`)
/// gets a feed per stroke, each solved for its stroke's share. Errors only
/// when nothing can be planned at all.
pub fn plan_run(
    product: &Product,
    path: &Path,
    amount_mm3: f64,
    profile: &Profile,
    opts: &ExportOptions,
) -> Result<RunPlan, ExportError> {
    plan(product, path, amount_mm3, profile, opts, true)
}

/// [`plan_run`]; `text: false` leaves the program's text empty (the
/// optimizer needs the moves and the as-run path only).
fn plan(
    product: &Product,
    path: &Path,
    amount_mm3: f64,
    profile: &Profile,
    opts: &ExportOptions,
    text: bool,
) -> Result<RunPlan, ExportError> {
    if !(amount_mm3.is_finite() && amount_mm3 > 0.0) {
        return Err(ExportError::Amount(amount_mm3));
    }
    if path.strokes.is_empty() {
        return Err(ExportError::NothingToDispense(
            "the path has no strokes".into(),
        ));
    }
    let length_mm = path.length_mm();
    if length_mm.is_nan() || length_mm <= 0.0 {
        return Err(ExportError::NothingToDispense(format!(
            "the path's strokes have no length ({length_mm} mm)"
        )));
    }
    // docs/programs.md, Dispenser kinds: each stroke's amount is its share
    // of the requested amount, and its own feed lays it.
    let (shares, lambdas) = match stroke_shares(path, amount_mm3)? {
        Some(targets) => {
            let lambdas = path
                .strokes
                .iter()
                .zip(&targets)
                .map(|(s, t)| t / crate::geom::polyline_length(s))
                .collect();
            (
                Shares {
                    targets,
                    per_stroke: true,
                },
                lambdas,
            )
        }
        None => (
            Shares {
                targets: vec![amount_mm3],
                per_stroke: false,
            },
            vec![amount_mm3 / length_mm],
        ),
    };
    let piece_mm = product.domain.cell / 4.0;
    let sharp: Vec<RunStroke> = path
        .strokes
        .iter()
        .map(|s| RunStroke::from_polyline(s))
        .collect();
    let first = solve(
        product, &sharp, lambdas, &shares, profile, opts, piece_mm, text,
    )?;
    let m = &profile.motion;
    let speeds = |feeds: &[Feed]| -> Vec<f64> { feeds.iter().map(|f| f.speed_mm_per_s).collect() };
    // Each stroke's corners at its own speed.
    let slow = slow_corners(
        &path.strokes,
        &speeds(&first.feeds),
        m.max_accel_mm_per_s2,
        m.junction_deviation_mm,
        m.min_corner_speed_ratio,
    );
    if !opts.round_corners {
        return Ok(first.into_plan(sharp, slow, None));
    }
    // Arcs of radius v²/a at the feed found; where taking the dots out of
    // the bead speeds the head up, round again for the faster feed.
    let mut speed = speeds(&first.feeds);
    let mut lambda = shares.group_lambdas(&first.feeds);
    let round_solve = |speed: &[f64], lambda: Vec<f64>| -> Result<_, ExportError> {
        let r = round_corners(
            &path.strokes,
            &slow,
            speed,
            profile.arc_accel_mm_per_s2(),
            &stitch_points(product),
            // Arcs clear the limit by twice what measure asks of them.
            m.min_segment_mm + 2.0 * profile.print_margin_mm(),
        );
        let solved = solve(
            product, &r.strokes, lambda, &shares, profile, opts, piece_mm, text,
        )?;
        Ok((r, solved))
    };
    let (mut r, mut solved) = round_solve(&speed, lambda)?;
    for _ in 0..3 {
        let faster = solved
            .feeds
            .iter()
            .zip(&speed)
            .any(|(f, v)| f.speed_mm_per_s > v * (1.0 + 1e-9));
        if !faster {
            break;
        }
        speed = speeds(&solved.feeds);
        lambda = shares.group_lambdas(&solved.feeds);
        (r, solved) = round_solve(&speed, lambda)?;
    }
    let run = std::mem::take(&mut r.strokes);
    Ok(solved.into_plan(run, slow, Some(r)))
}

/// What the amount solve found: a feed per stroke, the moves and the
/// as-run path, and (per-stroke amounts) each stroke's amount.
struct Solved {
    feeds: Vec<Feed>,
    stroke_amounts: Vec<StrokeAmount>,
    emitted: Emitted,
    as_run: AsRun,
}

impl Solved {
    fn into_plan(
        self,
        run: Vec<RunStroke>,
        slow: Vec<super::corners::SlowCorner>,
        rounding: Option<super::corners::Rounding>,
    ) -> RunPlan {
        let (rounded, unrounded) =
            rounding.map_or((Vec::new(), Vec::new()), |r| (r.rounded, r.unrounded));
        RunPlan {
            feeds: self.feeds,
            stroke_amounts: self.stroke_amounts,
            run,
            slow,
            rounded,
            unrounded,
            emitted: self.emitted,
            as_run: self.as_run,
        }
    }
}

/// One feed group's secant search for its bead.
#[derive(Clone, Copy)]
struct Search {
    lambda: f64,
    previous: Option<(f64, f64)>,
    /// The closest yet: its miss, bead and feed.
    best: Option<(f64, f64, Feed)>,
    stalled: usize,
    finished: bool,
}

/// The bead of each feed group of `shares` that makes the as-run path of
/// `run` lay the group's target; `lambdas` the first guess per group.
#[allow(clippy::too_many_arguments)]
fn solve(
    product: &Product,
    run: &[RunStroke],
    lambdas: Vec<f64>,
    shares: &Shares,
    profile: &Profile,
    opts: &ExportOptions,
    piece_mm: f64,
    text: bool,
) -> Result<Solved, ExportError> {
    let strokes: Vec<RunStroke> = run
        .iter()
        .map(|s| s.mapped(|p| profile.to_machine(p)))
        .collect();
    let mut searches: Vec<Search> = lambdas
        .into_iter()
        .map(|lambda| Search {
            lambda,
            previous: None,
            best: None,
            stalled: 0,
            finished: false,
        })
        .collect();
    let program = |feeds: Vec<Feed>| ProgramPlan {
        product_name: product.name.clone(),
        notes: opts.notes.clone(),
        strokes: strokes.clone(),
        feeds,
    };
    // What each group lays on `moves`: the total for one group over all
    // strokes, each stroke's own (bead and its dots) else.
    let per_group = |emitted: &Emitted, total: f64, by_move: Vec<f64>| -> Vec<f64> {
        if !shares.per_stroke {
            return vec![total];
        }
        let mut laid = vec![0.0; strokes.len()];
        for (m, v) in emitted.moves.iter().zip(by_move) {
            if let Some(slot) = m.label.stroke().and_then(|s| laid.get_mut(s)) {
                *slot += v;
            }
        }
        laid
    };
    let canon = |emitted: &Emitted| -> Vec<Canon> {
        emitted.moves.iter().map(|m| m.canon.clone()).collect()
    };
    // A trial of the search needs only the volumes; the as-run path is built
    // once, for the beads kept.
    let volumes = |emitted: &Emitted| -> Result<Vec<f64>, ExportError> {
        let (total, by_move) =
            laid_mm3(&canon(emitted), profile, shares.per_stroke).map_err(ExportError::AsRun)?;
        Ok(per_group(emitted, total, by_move))
    };
    let lay = |emitted: &Emitted| -> Result<(AsRun, Vec<f64>), ExportError> {
        let moves = canon(emitted);
        let (as_run, by_move) = if shares.per_stroke {
            as_run_by_move(&moves, profile, piece_mm).map_err(ExportError::AsRun)?
        } else {
            (
                as_run(&moves, profile, piece_mm).map_err(ExportError::AsRun)?,
                Vec::new(),
            )
        };
        let total = as_run.total_mm3();
        Ok((as_run, per_group(emitted, total, by_move)))
    };
    // The last plan on which every group stood at its best.
    let mut joint: Option<(Vec<Feed>, Emitted)> = None;
    'solve: for _ in 0..AMOUNT_ITERATIONS {
        let mut group_feeds = Vec::with_capacity(searches.len());
        for s in &searches {
            let lambda = match (s.finished, s.best) {
                (true, Some((_, best, _))) => best,
                _ => s.lambda,
            };
            let Some(feed) = choose_feed_given(lambda, profile, opts.feed_mm_per_min) else {
                break 'solve;
            };
            group_feeds.push(feed);
        }
        let plan = program(shares.stroke_feeds(&group_feeds, strokes.len()));
        let emitted = moves_only(&plan, profile)?;
        let laid = volumes(&emitted)?;
        let mut at_best = true;
        for ((s, &total), (&target, &feed)) in searches
            .iter_mut()
            .zip(&laid)
            .zip(shares.targets.iter().zip(&group_feeds))
        {
            if s.finished {
                continue;
            }
            // total(λ) is close to proportional, so the first step scales λ
            // by the ratio; then secant steps take the dwells' share (fixed
            // for a valve, proportional for a pump whose rate follows λ)
            // into account.
            let lambda = s.lambda;
            let miss = (total - target).abs();
            let done = miss <= 1e-7 * target;
            let next = match s.previous {
                Some((l0, t0)) if total != t0 => {
                    lambda + (target - total) * (lambda - l0) / (total - t0)
                }
                _ => lambda * target / total,
            };
            s.previous = Some((lambda, total));
            // Keep the closest: an amount the machine cannot lay (dwells or
            // ramps alone lay more) ends at the nearest it can, and the
            // amount check says so. Two steps in a row that do not improve
            // on the best are where the program's printed numbers (an axis
            // pump's E words, an analog setpoint) cannot come closer: stop
            // there. One alone may be a secant step past a limit (a feed
            // held at the pump's rate_max).
            if s.best.is_none_or(|(m, _, _)| miss < m) {
                s.best = Some((miss, lambda, feed));
                s.stalled = 0;
            } else {
                s.stalled += 1;
                at_best = false;
            }
            if done || s.stalled == 2 {
                s.finished = true;
            }
            s.lambda = if next.is_finite() && next > 0.0 {
                next
            } else {
                lambda / 4.0
            };
        }
        if at_best {
            joint = Some((plan.feeds, emitted));
        }
        if searches.iter().all(|s| s.finished) {
            break;
        }
    }
    let Some(best): Option<Vec<Feed>> = searches
        .iter()
        .map(|s| s.best.map(|(_, _, feed)| feed))
        .collect()
    else {
        return Err(ExportError::NothingToDispense(format!(
            "no bead lays {} mm³ on this machine",
            shares.targets.iter().sum::<f64>()
        )));
    };
    let feeds = shares.stroke_feeds(&best, strokes.len());
    // The moves of the best beads: the last ones tried when each group's
    // best came last, else made once more; their as-run path, once.
    let (feeds, emitted) = match joint {
        Some(j) if j.0 == feeds => j,
        _ => {
            let emitted = moves_only(&program(feeds.clone()), profile)?;
            (feeds, emitted)
        }
    };
    let (as_run, laid) = lay(&emitted)?;
    let stroke_amounts = if shares.per_stroke {
        shares
            .targets
            .iter()
            .zip(&laid)
            .map(|(&target_mm3, &laid_mm3)| StrokeAmount {
                target_mm3,
                laid_mm3,
            })
            .collect()
    } else {
        Vec::new()
    };
    // The text once, for the beads chosen.
    let emitted = if text {
        emit(&program(feeds.clone()), profile, opts.corruption.as_ref())?
    } else {
        emitted
    };
    Ok(Solved {
        feeds,
        stroke_amounts,
        emitted,
        as_run,
    })
}

/// What the export measures on a run plan before it puts anything into
/// words: one list per check. `export` turns it into the report's checks,
/// the optimizer into `L_machine` ([`super::penalty`]), so that a path the
/// optimizer calls free of machine cost passes every check the lists
/// decide (all but the self-check, which reads the text).
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub domain: Vec<checks::DomainOvershoot>,
    /// [`RunPlan::window_excess`]: the worst stroke's.
    pub rate_excess: f64,
    /// `|laid − asked| / asked`, of the whole and of each stroke's share
    /// (per-stroke amounts): the largest.
    pub amount_miss: f64,
    pub short: Vec<super::segments::ShortSegment>,
    pub keepout: Vec<super::keepout::KeepOutViolation>,
    pub envelope: Vec<super::envelope::EnvelopeViolation>,
    pub stitches: Vec<String>,
    /// From above the first stroke to the lift after the last.
    pub cycle: super::cycle::CycleTime,
}

/// A product on a machine: what every plan for it shares (the taboo zones
/// as solids on the machine, the stitch points), built once, so that the
/// optimizer can plan and measure thousands of candidates.
pub struct Planner<'a> {
    pub product: &'a Product,
    pub profile: &'a Profile,
    pub options: ExportOptions,
    zones: Vec<super::keepout::Zone>,
    stitches: Vec<crate::geom::Point>,
}

impl<'a> Planner<'a> {
    pub fn new(product: &'a Product, profile: &'a Profile, options: ExportOptions) -> Self {
        Planner {
            product,
            profile,
            zones: taboo_zones(product, profile),
            stitches: stitch_points(product),
            options,
        }
    }

    /// [`plan_run`] for this product and machine.
    pub fn plan(&self, path: &Path, amount_mm3: f64) -> Result<RunPlan, ExportError> {
        plan_run(self.product, path, amount_mm3, self.profile, &self.options)
    }

    /// [`Planner::plan`] without the program's text.
    pub fn plan_moves(&self, path: &Path, amount_mm3: f64) -> Result<RunPlan, ExportError> {
        plan(
            self.product,
            path,
            amount_mm3,
            self.profile,
            &self.options,
            false,
        )
    }

    /// The pieces of `plan`'s as-run path with their planned speeds
    /// ([`super::as_run::speed_profile`]), for the report of one path.
    pub fn speed_profile(
        &self,
        plan: &RunPlan,
    ) -> Result<Vec<super::as_run::RunSample>, AsRunError> {
        let canon: Vec<Canon> = plan.emitted.moves.iter().map(|m| m.canon.clone()).collect();
        super::as_run::speed_profile(&canon, self.profile, self.product.domain.cell / 4.0)
    }

    /// The export's checks, as numbers (steps 2–5 and 8).
    pub fn measure(&self, plan: &RunPlan, amount_mm3: f64) -> Measured {
        let product = self.product;
        let profile = self.profile;
        let canon: Vec<Canon> = plan.emitted.moves.iter().map(|m| m.canon.clone()).collect();
        let describe = |i: usize| {
            plan.emitted
                .moves
                .get(i)
                .map_or(format!("move {i}"), |m| m.label.to_string())
        };
        Measured {
            domain: checks::domain_overshoot(&plan.as_run.path, product),
            rate_excess: plan.window_excess(profile),
            amount_miss: plan.stroke_amounts.iter().map(StrokeAmount::miss).fold(
                (plan.as_run.total_mm3() - amount_mm3).abs() / amount_mm3,
                f64::max,
            ),
            // What check reads is the printed program, whose lengths differ
            // from the plan's by up to the print margin.
            short: short_segments(
                &plan.run,
                profile.motion.min_segment_mm,
                profile.print_margin_mm(),
            ),
            keepout: check_keepout(
                &canon,
                &self.zones,
                product.process.bead_width_mm,
                profile,
                UNKNOWN_XY_MOVES,
                &describe,
            ),
            envelope: check_envelope(&canon, &profile.envelope, UNKNOWN_XY_MOVES, &describe),
            stitches: stitch_problems(&plan.run, &self.stitches),
            cycle: cycle_time(&canon, profile, FIRST_TIMED_MOVE),
        }
    }
}

/// Turns `path` into a program for `profile`, laying `amount_mm3` over it
/// (the caller's amount; the model's default is `A_cool × design gap ×
/// amount_factor`, docs/model.md §2), and checks it.
pub fn export(
    product: &Product,
    path: &Path,
    amount_mm3: f64,
    profile: &Profile,
    opts: &ExportOptions,
) -> Result<ExportOutcome, ExportError> {
    let planner = Planner::new(product, profile, opts.clone());
    let plan = planner.plan(path, amount_mm3)?;
    let measured = planner.measure(&plan, amount_mm3);
    let feed = plan.feed();
    let RunPlan {
        feeds,
        stroke_amounts,
        run,
        slow,
        rounded,
        unrounded,
        emitted,
        as_run,
    } = plan;
    let length_mm = path.length_mm();
    let mut checks = Vec::new();
    let mut notes = Vec::new();
    checks.push(checks::path(path, &mut notes));
    checks.push(checks::domain(&measured.domain));

    // Step 2: the rate window, and the amount (bead + dots).
    checks.push(checks::rate(&feeds, profile));
    checks.push(checks::amount(&as_run, amount_mm3, &stroke_amounts));

    // Step 3: corners, rounded on request; stitch points stay sharp.
    let m = &profile.motion;
    checks.push(checks::corners(
        &slow,
        &unrounded,
        rounded.len(),
        opts.round_corners,
        m,
    ));
    checks.push(checks::segments(&measured.short, m));

    // Step 4: keep-out and envelope, on the moves the program makes.
    checks.push(checks::keepout(
        &measured.keepout,
        planner.zones.len(),
        profile,
    ));
    checks.push(checks::envelope(&measured.envelope, &profile.envelope));

    // Step 5.
    checks.push(checks::stitches(&measured.stitches, planner.stitches.len()));

    // Step 7. Where the strokes run at feeds of their own, a template that
    // writes the top-level `feed` into a move makes "F1200 / 850": say so.
    let n = emitted.moves.len();
    let hint = super::feed::per_stroke(&feeds).then_some(
        "the strokes run at feeds of their own, so the template's `feed` is each stroke's \
         in turn, \"a / b\", for comments only; write a move's F with `stroke.feed`",
    );
    checks.push(checks::self_check(
        self_check(&emitted.text, &emitted.moves, profile),
        n,
        hint,
    ));

    // Step 8, and the cycle time as a limit when one is given.
    let cycle = measured.cycle;
    if let Some(limit) = opts.max_cycle_time_s {
        checks.push(checks::cycle_time(&cycle, limit));
    }
    let run_length_mm: f64 = run.iter().map(RunStroke::length_mm).sum();
    if let Some(note) = &profile.note {
        notes.push(format!("machine: {note}"));
    }
    let report = ExportReport {
        product: product.name.clone(),
        machine: profile.name.clone(),
        description: profile.description.clone(),
        dialect: profile.dialect.clone(),
        kind: profile.dispenser.kind,
        template: profile.template.path.display().to_string(),
        feed,
        strokes: stroke_amounts
            .iter()
            .zip(&feeds)
            .enumerate()
            .map(|(stroke, (a, feed))| StrokeFeed {
                stroke,
                feed: *feed,
                target_mm3: a.target_mm3,
                laid_mm3: a.laid_mm3,
            })
            .collect(),
        amounts: Amounts {
            requested_mm3: amount_mm3,
            path_length_mm: length_mm,
            run_length_mm,
            run_beads_mm3: as_run.bead_mm3,
            dots_mm3: as_run.dots_mm3,
            run_total_mm3: as_run.total_mm3(),
        },
        cycle,
        round_corners: opts.round_corners,
        rounded,
        unrounded,
        checks,
        notes,
    };
    let program = report.passed().then(|| emitted.text.clone());
    Ok(ExportOutcome {
        report,
        run_path: as_run.path,
        moves: emitted.moves,
        program,
    })
}
