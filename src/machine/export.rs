//! The export pipeline (`spec/programs.md`, Export, steps 1–8): fixture
//! transform, constant feed, corners (optionally rounded), segments,
//! keep-out, envelope, stitch points, emission through the template, the
//! self-check, cycle time and the report. The program text comes back only
//! when every check passed; nothing here writes a file except
//! `write_program`, on the caller's word.

use super::as_run::{AsRun, AsRunError, as_run};
use super::checks;
use super::corners::{round_corners, slow_corners};
use super::cycle::cycle_time;
use super::emit::{Corruption, EmitError, Emitted, emit, moves_only};
use super::envelope::check_envelope;
use super::feed::choose_feed_given;
use super::geometry::RunStroke;
use super::keepout::{check_keepout, taboo_zones};
use super::plan::{PlannedMove, ProgramPlan};
use super::profile::Profile;
use super::report::{Amounts, ExportReport};
use super::segments::{short_segments, stitch_points, stitch_problems};
use super::selfcheck::self_check;
use crate::gcode::canon::Canon;
use crate::path::Path;
use crate::product::Product;

/// Chords for the model: at most this far from the arcs they replace (the
/// importer's default, `spec/programs.md`, Import).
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

/// What the machine will run for a path: the feed that lays the requested
/// amount, the strokes after corner rounding, the program's moves and the
/// as-run path. `export` checks this; the optimizer may score it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    pub feed: super::feed::Feed,
    /// Strokes in product coordinates, after rounding.
    pub run: Vec<RunStroke>,
    pub slow: Vec<super::corners::SlowCorner>,
    pub rounded: Vec<super::corners::RoundedCorner>,
    pub unrounded: Vec<super::corners::UnroundedCorner>,
    pub emitted: Emitted,
    pub as_run: AsRun,
}

/// Iterations of the amount solve; each changes the bead by the ratio of
/// what was asked to what was laid, and converges in two or three.
const AMOUNT_ITERATIONS: usize = 8;

/// Plans how `profile` runs `path` laying `amount_mm3` (spec/programs.md,
/// Dispenser kinds: bead plus dwell dots is the amount, so the dots come
/// out of the bead): the bead `λ` is solved so that the as-run path lays
/// the amount, corners are rounded on request at the feed found, and the
/// program is rendered. Errors only when nothing can be planned at all.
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
    let piece_mm = product.domain.cell / 4.0;
    let sharp: Vec<RunStroke> = path
        .strokes
        .iter()
        .map(|s| RunStroke::from_polyline(s))
        .collect();
    let first = solve(
        product,
        &sharp,
        amount_mm3 / length_mm,
        amount_mm3,
        profile,
        opts,
        piece_mm,
        text,
    )?;
    let m = &profile.motion;
    let slow = slow_corners(
        &path.strokes,
        first.0.speed_mm_per_s,
        m.max_accel_mm_per_s2,
        m.junction_deviation_mm,
        m.min_corner_speed_ratio,
    );
    if !opts.round_corners {
        let (feed, emitted, as_run) = first;
        return Ok(RunPlan {
            feed,
            run: sharp,
            slow,
            rounded: Vec::new(),
            unrounded: Vec::new(),
            emitted,
            as_run,
        });
    }
    // Arcs of radius v²/a at the feed found; where taking the dots out of
    // the bead speeds the head up, round again for the faster feed.
    let mut speed = first.0.speed_mm_per_s;
    let mut lambda = first.0.lambda_mm3_per_mm;
    let round_solve = |speed: f64, lambda: f64| -> Result<_, ExportError> {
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
            product, &r.strokes, lambda, amount_mm3, profile, opts, piece_mm, text,
        )?;
        Ok((r, solved))
    };
    let (mut r, mut solved) = round_solve(speed, lambda)?;
    for _ in 0..3 {
        if solved.0.speed_mm_per_s <= speed * (1.0 + 1e-9) {
            break;
        }
        speed = solved.0.speed_mm_per_s;
        lambda = solved.0.lambda_mm3_per_mm;
        (r, solved) = round_solve(speed, lambda)?;
    }
    let (feed, emitted, as_run) = solved;
    Ok(RunPlan {
        feed,
        run: r.strokes,
        slow,
        rounded: r.rounded,
        unrounded: r.unrounded,
        emitted,
        as_run,
    })
}

/// The bead that makes the as-run path lay `amount_mm3` over `run`.
fn solve(
    product: &Product,
    run: &[RunStroke],
    mut lambda: f64,
    amount_mm3: f64,
    profile: &Profile,
    opts: &ExportOptions,
    piece_mm: f64,
    text: bool,
) -> Result<(super::feed::Feed, Emitted, AsRun), ExportError> {
    let strokes: Vec<RunStroke> = run
        .iter()
        .map(|s| s.mapped(|p| profile.to_machine(p)))
        .collect();
    let mut best: Option<(f64, (super::feed::Feed, Emitted, AsRun))> = None;
    let mut previous: Option<(f64, f64)> = None;
    let mut stalled = 0;
    for _ in 0..AMOUNT_ITERATIONS {
        let Some(feed) = choose_feed_given(lambda, profile, opts.feed_mm_per_min) else {
            break;
        };
        let plan = ProgramPlan {
            product_name: product.name.clone(),
            notes: opts.notes.clone(),
            strokes: strokes.clone(),
            feed,
        };
        let emitted = moves_only(&plan, profile)?;
        let canon: Vec<Canon> = emitted.moves.iter().map(|m| m.canon.clone()).collect();
        let as_run = as_run(&canon, profile, piece_mm).map_err(ExportError::AsRun)?;
        // total(λ) is close to proportional, so the first step scales λ
        // by the ratio; then secant steps take the dwells' share (fixed for
        // a valve, proportional for a pump whose rate follows λ) into account.
        let total = as_run.total_mm3();
        let miss = (total - amount_mm3).abs();
        let done = miss <= 1e-7 * amount_mm3;
        let next = match previous {
            Some((l0, t0)) if total != t0 => {
                lambda + (amount_mm3 - total) * (lambda - l0) / (total - t0)
            }
            _ => lambda * amount_mm3 / total,
        };
        previous = Some((lambda, total));
        // Keep the closest: an amount the machine cannot lay (dwells or
        // ramps alone lay more) ends at the nearest it can, and the amount
        // check says so.
        // Two steps in a row that do not improve on the best are where the
        // program's printed numbers (an axis pump's E words, an analog
        // setpoint) cannot come closer: stop there. One alone may be a
        // secant step past a limit (a feed held at the pump's rate_max).
        let improved = best.as_ref().is_none_or(|(m, _)| miss < *m);
        if improved {
            best = Some((miss, (feed, emitted, as_run)));
            stalled = 0;
        } else {
            stalled += 1;
        }
        if done || stalled == 2 {
            break;
        }
        lambda = if next.is_finite() && next > 0.0 {
            next
        } else {
            lambda / 4.0
        };
    }
    let best = best.map(|(_, b)| b);
    // The text once, for the bead chosen.
    let best = match best {
        Some(moves) if !text => Some(moves),
        Some((feed, _, as_run)) => {
            let plan = ProgramPlan {
                product_name: product.name.clone(),
                notes: opts.notes.clone(),
                strokes,
                feed,
            };
            Some((
                feed,
                emit(&plan, profile, opts.corruption.as_ref())?,
                as_run,
            ))
        }
        None => None,
    };
    best.ok_or_else(|| {
        ExportError::NothingToDispense(format!("no bead lays {amount_mm3} mm³ on this machine"))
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
    /// [`Feed::window_excess`](super::feed::Feed::window_excess).
    pub rate_excess: f64,
    /// `|laid − asked| / asked`.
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
            rate_excess: plan.feed.window_excess(profile),
            amount_miss: (plan.as_run.total_mm3() - amount_mm3).abs() / amount_mm3,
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
/// amount_factor`, spec/model.md §2), and checks it.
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
    let RunPlan {
        feed,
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
    checks.push(checks::rate(&feed, profile));
    checks.push(checks::amount(&as_run, amount_mm3));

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

    // Step 7.
    let n = emitted.moves.len();
    checks.push(checks::self_check(
        self_check(&emitted.text, &emitted.moves, profile),
        n,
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
