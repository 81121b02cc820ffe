//! `timplan optimize PRODUCT [--runs R] [--evals N] [--segments A..B]
//! [--seed S] [--threads T] [--restarts none|ipop] [--strokes auto|1] [--from PATH]
//! [--out DIR] [--force] [--json] [--quiet]`: independent CMA-ES runs
//! (`docs/optimizer.md`, "Runs"), or the sub-areas of a split product
//! ("Split products"), or one stroke per group of cooling regions
//! ("Products with separate cooling regions"), then `best.json`,
//! `runs.csv`, `best.svg` and `report.html` in DIR.

use super::{Outcome, inputs};
use anyhow::{Result, bail};
use std::path::{Path as FsPath, PathBuf};
use std::time::{Duration, Instant};
use timplan::geom::Point;
use timplan::machine::Profile;
use timplan::machine::bead::TallBead;
use timplan::machine::profile::Kind;
use timplan::model::warnings::Warning;
use timplan::model::{Model, ModelOptions};
use timplan::optimize::cmaes::Restarts;
use timplan::optimize::groups::{Strokes, optimize_groups, separate_groups};
use timplan::optimize::machine::{MachineAware, MachineLimits};
use timplan::optimize::runs::finalists;
use timplan::optimize::runs::{
    Problem, Progress, Runs, RunsConfig, SegmentRange, Selection, Strategy, optimize,
};
use timplan::optimize::split::{SplitResult, optimize_split};
use timplan::product::{CoolingGroup, Product, RegionMasks};

mod baseline;
mod delivered;
mod estimate;
mod machine;
mod outputs;
mod report;
mod select;

#[derive(clap::Args)]
pub struct Args {
    /// The product file (product.toml).
    product: PathBuf,
    /// Independent runs.
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// Objective evaluations per run.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    evals: u32,
    /// Segments per stroke, `A..B` with both ends included; run i uses
    /// K = A + (i mod (B − A + 1)).
    #[arg(long, default_value = "5..10")]
    segments: SegmentRange,
    /// Seed: with the other options it fixes every number of the result.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: one per core); never changes a result.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// What a run does when it stagnates.
    #[arg(long, value_enum, default_value_t = RestartsArg::None)]
    restarts: RestartsArg,
    /// How each run spends its budget: `tour` starts from a stroke through
    /// cluster centres of the cooling surface (clustered per run) with
    /// σ0 = 0.05, searches strokes of ⌈K/2⌉ segments (each cut in two) on
    /// cells twice as wide for the first 35 % of the budget, then all K + 1
    /// points from the best of them (on a surface with arms, an E or a
    /// comb: one phase from a walk along the arms); `coarse-to-fine`
    /// searches the first half from the window centre with σ0 = 1/6;
    /// `direct` is the paper's set-up, one CMA-ES from the window centre.
    #[arg(long, value_enum, default_value_t = StrategyArg::Tour)]
    strategy: StrategyArg,
    /// Start every run from this path.json and refine it: its strokes keep
    /// their number and order (the nozzle off between them), each cut into
    /// ⌈K/M⌉ segments of the M strokes (or kept at its own, if more); a run
    /// scores them first, so it never ends worse. Its amounts and dots are not used:
    /// the product's amount is laid at one feed. For an engineer's pattern
    /// of several strokes (an X), which one stroke cannot reproduce. Not
    /// with [[split]] tables; the groups of separate pads are not used.
    #[arg(long, value_name = "PATH_JSON", conflicts_with_all = ["strategy", "strokes"])]
    from: Option<PathBuf>,
    /// `auto`: one stroke per group of cooling regions (regions whose
    /// outlines, grown by the bead width, overlap), joined by travel with
    /// the nozzle off; `1`: one stroke over the whole domain, as in the
    /// paper. `[[split]]` tables override the groups.
    #[arg(long, value_enum, default_value_t = StrokesArg::Auto)]
    strokes: StrokesArg,
    /// Output folder (default: `<product stem>.timplan` beside the product).
    #[arg(short = 'o', long, visible_alias = "output")]
    out: Option<PathBuf>,
    /// Replace the result files of an earlier run in the output folder.
    #[arg(long)]
    force: bool,
    /// Print a JSON summary on stdout instead of text.
    #[arg(long)]
    json: bool,
    /// No progress bar (it is also off when stderr is not a terminal).
    #[arg(long)]
    quiet: bool,
    /// Also write the best path's program for this machine (a profile file,
    /// or a name in machines/), as `export` does: only if every check
    /// passes, with corners rounded when that is what makes it pass.
    #[arg(long)]
    machine: Option<String>,
    /// How the delivered path is chosen: `robust` scores every run's best
    /// few distinct paths under both models, takes the one converged under
    /// both with the least R = max(heuristic, Hele-Shaw objective), and
    /// polishes it on R with 5 % of the budget (docs/optimizer.md, "Paths
    /// that hold under physics"); `heuristic` is the paper's rule, the
    /// best heuristic objective among converged runs; `crosscheck` the
    /// best Hele-Shaw objective of the top runs by the heuristic (--top).
    #[arg(long, value_enum, default_value_t = SelectArg::Robust)]
    select: SelectArg,
    /// Runs that `--select crosscheck` scores.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    top: u32,
    /// With --machine: write the program even when the model calls the best
    /// path not converged (its header says so).
    #[arg(long)]
    allow_unconverged: bool,
    /// With --machine, for an analog or axis pump: the feed (mm/min) instead
    /// of the fastest the machine and the pump allow. A valve's feed follows
    /// from its rate.
    #[arg(long, value_name = "MM_PER_MIN")]
    feed: Option<f64>,
    /// With --machine: the cycle time (s) becomes a constraint, as the
    /// machine's other limits are.
    #[arg(long, value_name = "SECONDS")]
    max_cycle_time: Option<f64>,
    /// With --machine: the best.json of an earlier optimize of the same
    /// product without --machine; the console, the report and best.json
    /// then say what the machine cost (coverage and objective beside it).
    #[arg(long, value_name = "BEST_JSON")]
    baseline: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SelectArg {
    Robust,
    #[value(alias = "objective")]
    Heuristic,
    Crosscheck,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RestartsArg {
    /// Each run goes on until its budget is spent.
    None,
    /// A stagnating run restarts with twice the population from a new
    /// random mean, within its budget.
    Ipop,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum StrokesArg {
    Auto,
    #[value(name = "1")]
    One,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum StrategyArg {
    CoarseToFine,
    Tour,
    Direct,
}

/// What was optimized: one area, or the parts of a product (the sub-areas
/// of a split product, or its groups of cooling regions).
pub enum Optimized {
    Whole(Runs),
    Split(Box<SplitResult>),
}

/// The files written, in this order.
pub const OUTPUT_FILES: [&str; 4] = ["best.json", "runs.csv", "best.svg", "report.html"];

pub fn run(args: Args) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    // A bad profile is refused before the work, not after.
    let profile = args.machine.as_deref().map(inputs::profile).transpose()?;
    let limits = machine_limits(&args, profile.as_ref())?;
    let baseline = match (&args.baseline, &profile) {
        (None, _) => None,
        (Some(file), None) => bail!(
            "--baseline {}: the baseline is what a machine-aware optimization is compared with; \
             give --machine M too",
            file.display()
        ),
        (Some(file), Some(_)) => Some(baseline::Baseline::read(file, &product)?),
    };
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&args.product));
    // Refuse before hours of work, not after.
    check_outputs(&out_dir, &args.product, args.force)?;
    let from = args
        .from
        .as_deref()
        .map(|file| start_strokes(file, &product))
        .transpose()?;
    let model = Model::new(&product, ModelOptions::default());
    let band = model
        .warnings()
        .into_iter()
        .find(|w| matches!(w, Warning::UnmeetableBand { .. }));
    if let (Some(band), false) = (&band, args.force) {
        bail!(
            "{}: {band}. Widen the band or the free area around the surface, or add --force to \
             run anyway",
            args.product.display()
        );
    }
    inputs::print_warnings(&args.product, &model);
    if let Some(profile) = &profile {
        bead_warning(&model, &product, profile);
    }

    let config = RunsConfig {
        runs: args.runs as usize,
        evaluations: args.evals as usize,
        segments: args.segments,
        seed: args.seed,
        restarts: match args.restarts {
            RestartsArg::None => Restarts::None,
            RestartsArg::Ipop => Restarts::Ipop,
        },
        strategy: match args.strategy {
            _ if from.is_some() => Strategy::FROM_PATH,
            StrategyArg::CoarseToFine => Strategy::COARSE_TO_FINE,
            StrategyArg::Tour => Strategy::TOUR,
            StrategyArg::Direct => Strategy::Direct,
        },
        selection: match args.select {
            SelectArg::Robust => Selection::ROBUST,
            SelectArg::Heuristic | SelectArg::Crosscheck => Selection::Heuristic,
        },
        ..RunsConfig::default()
    };
    let threads = args.threads.map(|t| t as usize);
    let strokes = match args.strokes {
        StrokesArg::Auto => Strokes::Auto,
        StrokesArg::One => Strokes::One,
    };
    // Whether the product has separate groups at all (then best.json says
    // which --strokes chose its path), and which are optimized.
    let separate = separate_groups(&product, Strokes::Auto).filter(|_| from.is_none());
    let groups = separate.as_deref().filter(|_| strokes == Strokes::Auto);
    let areas = product.splits.len().max(groups.map_or(1, <[_]>::len));
    let total = config.runs * config.evaluations * areas + polish_evaluations(&config) * areas;
    let progress = Progress::default();
    let bar = super::progress_bar(total as u64, "evaluations", args.quiet);
    // Said before the work (issue 32): a short timing × the budget.
    let workers = threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if !args.quiet {
        let window = [0.0, 0.0, product.domain.width, product.domain.height];
        let searched = config.runs * config.evaluations * areas;
        let robust = match config.selection {
            Selection::Robust { .. } => {
                (polish_evaluations(&config) + finalists::KEPT * config.runs) * areas
            }
            Selection::Heuristic => 0,
        };
        if let Some(e) = estimate::estimate(&model, window, &config, searched, robust, workers) {
            eprintln!(
                "optimizing {}: {total} evaluations, about {} on {workers} thread(s) ({:.2} ms per evaluation, timed now{})",
                args.product.display(),
                estimate::duration_text(e.seconds),
                1e3 * e.per_evaluation_s,
                if profile.is_some() {
                    "; the machine's planning comes on top"
                } else {
                    ""
                }
            );
        }
    }
    let mut quarters = (bar.is_hidden() && !args.quiet).then(|| estimate::Quarters::new(total));

    let started = Instant::now();
    let optimized = std::thread::scope(|scope| {
        let work = scope.spawn(|| {
            let searched = match (groups, from.as_deref()) {
                (_, Some(strokes)) => Searched::From(strokes),
                (Some(groups), None) => Searched::Groups(groups),
                (None, None) => Searched::AsGiven,
            };
            optimize_product(
                &product,
                &model,
                searched,
                &config,
                threads,
                &progress,
                profile.as_ref().map(|p| (p, limits)),
            )
        });
        while !work.is_finished() {
            bar.set_position(progress.evaluations() as u64);
            let best = progress.best_objective();
            if best.is_finite() {
                bar.set_message(format!("best {best:.5}"));
            }
            if let Some(line) = quarters
                .as_mut()
                .and_then(|q| q.line(progress.evaluations(), best))
            {
                eprintln!("{line}");
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        work.join()
    });
    let mut optimized = match optimized {
        Ok(result) => result?,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    if args.select == SelectArg::Crosscheck {
        let quiet = args.quiet || args.json;
        select::by_crosscheck(
            &product,
            &model,
            &mut optimized,
            args.top as usize,
            quiet,
            profile.as_ref().map(|p| (p, limits)),
        )?;
    }
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    if args.force {
        // No program of an earlier run may stay beside the new results.
        for file in super::export::remove_old_programs(&out_dir)? {
            eprintln!("  removed the earlier program {}", file.display());
        }
    }
    // issue 14: with a machine, the result is the best run whose program
    // passes every check, and its program is written.
    let machine = match &profile {
        Some(profile) => Some(machine::finish(
            &product,
            &mut optimized,
            &MachineAware::new(&product, profile, model.default_amount_mm3, limits),
            limits,
            &out_dir,
            args.allow_unconverged,
            baseline,
        )?),
        None => None,
    };

    // docs/hele-shaw.md: the best path checked against squeeze-flow physics
    // (as the machine lays it, with a machine).
    let cross =
        super::crosscheck::Crosschecked::evaluate(&product, outputs::best_scored_path(&optimized))?;
    let delivery = delivered::Delivery::new(
        match args.select {
            SelectArg::Robust => "robust",
            SelectArg::Heuristic => "heuristic",
            SelectArg::Crosscheck => "crosscheck",
        },
        &optimized,
        &cross,
        outputs::best_machine(&optimized).is_none_or(|m| m.cost.is_free()),
        &RegionMasks::new(&product),
    );
    let run = outputs::RunInfo {
        product_file: &args.product,
        product: &product,
        config: &config,
        seconds,
        evaluations: total,
        crosscheck: Some(cross.summary()),
        machine: machine.as_ref(),
        strokes: separate.is_some().then_some(strokes),
        from: args.from.as_deref(),
        delivery: Some(&delivery),
    };
    outputs::write_all(&out_dir, &run, &optimized, args.force)?;
    if args.json {
        let mut summary = outputs::summary_json(&run, &optimized, &out_dir);
        summary["crosscheck"] = cross.json();
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", outputs::summary_text(&run, &optimized, &out_dir));
        if let Some(b) = machine.as_ref().and_then(|m| m.baseline.as_ref()) {
            println!("  {}", b.cost_line(outputs::best_path(&optimized).1));
        }
        print!("{}", cross.summary_line());
    }
    // A warning names a physical risk with its numbers, not a disagreement
    // of the two models' wetted areas that changes nothing on the part.
    if let Some(risk) = delivery.warning() {
        eprintln!(
            "timplan: warning: {risk} (timplan crosscheck {} {}/best.json draws both)",
            args.product.display(),
            out_dir.display()
        );
    }
    if let Some(profile) = &profile {
        let path = outputs::best_path(&optimized).0;
        let lambda = timplan::model::deposit::Layout::of(path, model.default_amount_mm3, None)
            .pieces
            .iter()
            .map(|p| p.lambda_mm3_per_mm)
            .fold(0.0, f64::max);
        if let Some(tall) = TallBead::check(
            lambda,
            product.process.bead_width_mm,
            profile.heights.dispense_z_mm,
        ) {
            eprintln!(
                "timplan: warning: the delivered path's bead on {}: {tall}",
                profile.name
            );
        }
    }
    // docs/optimizer.md, "Region floors": a pad left below 80 %, floor or not.
    for warning in delivery.region_warnings() {
        eprintln!("timplan: warning: {warning}");
    }
    let converged = match (&optimized, args.select) {
        (_, SelectArg::Robust) => delivery.usable(),
        (Optimized::Whole(runs), _) => runs.converged,
        (Optimized::Split(split), _) => split.evaluation.metrics.converged,
    };
    let mut program_refused = false;
    if let Some(m) = &machine {
        if !args.quiet && !args.json {
            for (run, why) in m.verdicts.iter().filter(|(_, why)| !why.is_empty()) {
                eprintln!("  run {run}: no program: {why}");
            }
        }
        match &m.program {
            Some((file, _)) => eprintln!("  wrote the program {}", file.display()),
            None => {
                eprintln!(
                    "timplan: no program was written: no run's best path is converged and passes every check of {} (see above; timplan check PRODUCT best.json --machine {} --round-corners gives the report)",
                    m.profile, m.profile
                );
                program_refused = true;
            }
        }
    }
    Ok(if converged && !program_refused {
        Outcome::Ok
    } else {
        Outcome::Refused
    })
}

/// What the runs search: one stroke per group of separate pads, the
/// strokes of `--from`, or the product as it is (one stroke over the
/// domain, or its `[[split]]` sub-areas).
#[derive(Clone, Copy)]
enum Searched<'a> {
    Groups(&'a [CoolingGroup]),
    From(&'a [Vec<Point>]),
    AsGiven,
}

/// `model` is the whole product's (built once, for its warnings and the
/// runs); a split product's sub-areas and the groups build their own.
fn optimize_product(
    product: &Product,
    model: &Model,
    searched: Searched,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
    machine: Option<(&Profile, MachineLimits)>,
) -> Result<Optimized> {
    let options = model.options;
    let from = match searched {
        Searched::Groups(groups) => {
            return Ok(Optimized::Split(Box::new(optimize_groups(
                product, groups, options, config, threads, progress, machine,
            )?)));
        }
        Searched::From(strokes) => Some(strokes),
        Searched::AsGiven => None,
    };
    if product.splits.is_empty() {
        let aware = machine.map(|(profile, limits)| {
            MachineAware::new(product, profile, model.default_amount_mm3, limits)
        });
        let problem = Problem {
            machine: aware.as_ref(),
            from,
            ..Problem::whole(model, product.domain.width, product.domain.height)
        };
        Ok(Optimized::Whole(optimize(
            &problem, config, threads, progress,
        )?))
    } else {
        Ok(Optimized::Split(Box::new(optimize_split(
            product, options, config, threads, progress, machine,
        )?)))
    }
}

/// The strokes of `--from`: every stroke of at least two points, each point
/// on the product's domain (the search's window). A split product's
/// sub-areas have fixed stitch points, which a given path does not know.
fn start_strokes(file: &FsPath, product: &Product) -> Result<Vec<Vec<Point>>> {
    if !product.splits.is_empty() {
        bail!(
            "--from {}: the product has [[split]] tables, whose sub-areas are optimized apart              through their stitch points; --from is for a product without them",
            file.display()
        );
    }
    let path = inputs::path(file)?;
    let (w, h) = (product.domain.width, product.domain.height);
    for (i, stroke) in path.strokes.iter().enumerate() {
        if let Some((j, p)) = stroke
            .iter()
            .enumerate()
            .find(|(_, p)| !(p[0] >= 0.0 && p[0] <= w && p[1] >= 0.0 && p[1] <= h))
        {
            bail!(
                "--from {}: strokes[{i}][{j}] = [{}, {}] lies outside the product's domain                  [0, {w}] × [0, {h}] mm; the search moves points only inside it",
                file.display(),
                p[0],
                p[1]
            );
        }
    }
    let strokes: Vec<Vec<Point>> = path.strokes.into_iter().filter(|s| s.len() >= 2).collect();
    if strokes.is_empty() {
        bail!(
            "--from {}: the path has no stroke of two points or more (only dots?); the search              refines strokes",
            file.display()
        );
    }
    Ok(strokes)
}

/// Before the runs (issue 32): the bead that the runs' first stroke lays
/// (the walk along the surface's arms, or the tour of it, over the whole
/// domain), checked against the nozzle's height (`machine::bead`).
fn bead_warning(model: &Model, product: &Product, profile: &Profile) {
    let window = [0.0, 0.0, product.domain.width, product.domain.height];
    let first = timplan::optimize::skeleton::arms_walk(model, window).or_else(|| {
        let space = timplan::optimize::search::SearchSpace::new(window, 8, None, None).ok()?;
        timplan::optimize::start::tour(model, &space, 0).map(|x| space.points(&x))
    });
    let Some(first) = first else { return };
    let length = timplan::geom::polyline_length(&first);
    if length <= 0.0 {
        return;
    }
    let lambda = model.default_amount_mm3 / length;
    if let Some(tall) = TallBead::check(
        lambda,
        product.process.bead_width_mm,
        profile.heights.dispense_z_mm,
    ) {
        eprintln!(
            "timplan: warning: the runs' first stroke ({length:.0} mm for {:.0} mm³) on {}: {tall}; the runs may lengthen the path, and the delivered path is checked again",
            model.default_amount_mm3, profile.name
        );
    }
}

/// The robust selection's polish budget per area (docs/optimizer.md,
/// "Paths that hold under physics"): the progress bar counts it.
fn polish_evaluations(config: &RunsConfig) -> usize {
    match config.selection {
        Selection::Robust { polish_share } => {
            (polish_share * (config.runs * config.evaluations) as f64).ceil() as usize
        }
        Selection::Heuristic => 0,
    }
}

/// `--feed` and `--max-cycle-time`, checked against the machine.
fn machine_limits(args: &Args, profile: Option<&Profile>) -> Result<MachineLimits> {
    let limits = MachineLimits {
        feed_mm_per_min: args.feed,
        max_cycle_time_s: args.max_cycle_time,
    };
    let Some(profile) = profile else {
        if args.feed.is_some() || args.max_cycle_time.is_some() {
            bail!("--feed and --max-cycle-time are limits of a machine; give --machine M too");
        }
        return Ok(limits);
    };
    if let Some(f) = args.feed {
        if profile.dispenser.kind == Kind::Valve {
            bail!(
                "--feed {f}: {} has a valve, whose feed follows from its calibrated rate and the \
                 bead; --feed is for analog and axis pumps",
                profile.name
            );
        }
        let max = profile.motion.max_feed_mm_per_min;
        if !(f.is_finite() && f > 0.0 && f <= max) {
            bail!(
                "--feed {f}: give a feed in mm/min above 0 and at most {}'s max_feed = {max}",
                profile.name
            );
        }
    }
    if let Some(t) = args.max_cycle_time
        && !(t.is_finite() && t > 0.0)
    {
        bail!("--max-cycle-time {t}: give a positive number of seconds");
    }
    Ok(limits)
}

/// `dir/stem.toml` → `dir/stem.timplan`.
fn default_out_dir(product_file: &FsPath) -> PathBuf {
    let stem = product_file
        .file_stem()
        .map_or_else(|| "product".into(), |s| s.to_string_lossy().into_owned());
    product_file.with_file_name(format!("{stem}.timplan"))
}

/// The output folder may not be a file, and may hold a result only with
/// `--force`; no output may be the product file itself.
fn check_outputs(out_dir: &FsPath, product_file: &FsPath, force: bool) -> Result<()> {
    if out_dir.exists() && !out_dir.is_dir() {
        bail!(
            "{}: the output folder is a file; give --out a folder",
            out_dir.display()
        );
    }
    for name in OUTPUT_FILES {
        let file = out_dir.join(name);
        timplan::fsio::ensure_not_input(&file, &[product_file])?;
        if file.exists() && !force {
            bail!(
                "{}: a result is already there ({name}); pass --force to replace it, or --out another folder",
                out_dir.display()
            );
        }
    }
    timplan::fsio::ensure_writable_dir(out_dir).map_err(|e| {
        anyhow::anyhow!(
            "{e}: the results cannot be written there; give --out a folder you can write"
        )
    })?;
    Ok(())
}
