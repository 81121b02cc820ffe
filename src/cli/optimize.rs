//! `timplan optimize PRODUCT [--runs R] [--evals N] [--segments A..B]
//! [--seed S] [--threads T] [--restarts none|ipop] [--out DIR] [--force]
//! [--json] [--quiet]`: independent CMA-ES runs (`spec/optimizer.md`,
//! "Runs"), or the sub-areas of a split product ("Split products"), then
//! `best.json`, `runs.csv`, `best.svg` and `report.html` in DIR.

use super::{Outcome, inputs};
use anyhow::{Result, bail};
use std::path::{Path as FsPath, PathBuf};
use std::time::{Duration, Instant};
use timplan::model::warnings::Warning;
use timplan::model::{Model, ModelOptions};
use timplan::optimize::cmaes::Restarts;
use timplan::optimize::runs::{
    Problem, Progress, Runs, RunsConfig, SegmentRange, Strategy, optimize,
};
use timplan::optimize::split::{SplitResult, optimize_split};
use timplan::product::Product;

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
    /// How each run spends its budget: `coarse-to-fine` searches strokes
    /// of ⌈K/2⌉ segments (each cut in two) for the first half, then all
    /// K + 1 points from the best of them; `direct` is the paper's set-up,
    /// one CMA-ES from the window centre.
    #[arg(long, value_enum, default_value_t = StrategyArg::CoarseToFine)]
    strategy: StrategyArg,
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
    /// How the result is chosen among the runs: `objective` (the spec's
    /// rule), or `crosscheck`: the best by the Hele-Shaw objective of the
    /// top runs (spec/hele-shaw.md), so that a path which wins only on the
    /// heuristic's bias is not chosen.
    #[arg(long, value_enum, default_value_t = SelectArg::Objective)]
    select: SelectArg,
    /// Runs that `--select crosscheck` scores.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    top: u32,
    /// With --machine: write the program even when the model calls the best
    /// path not converged (its header says so).
    #[arg(long)]
    allow_unconverged: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SelectArg {
    Objective,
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
enum StrategyArg {
    CoarseToFine,
    Direct,
}

/// What was optimized: one area, or the sub-areas of a split product.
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
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&args.product));
    // Refuse before hours of work, not after.
    check_outputs(&out_dir, &args.product, args.force)?;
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
            StrategyArg::CoarseToFine => Strategy::COARSE_TO_FINE,
            StrategyArg::Direct => Strategy::Direct,
        },
        ..RunsConfig::default()
    };
    let threads = args.threads.map(|t| t as usize);
    let areas = product.splits.len().max(1);
    let total = config.runs * config.evaluations * areas;
    let progress = Progress::default();
    let bar = super::progress_bar(total as u64, "evaluations", args.quiet);

    let started = Instant::now();
    let optimized = std::thread::scope(|scope| {
        let work = scope.spawn(|| optimize_product(&product, &model, &config, threads, &progress));
        while !work.is_finished() {
            bar.set_position(progress.evaluations() as u64);
            let best = progress.best_objective();
            if best.is_finite() {
                bar.set_message(format!("best {best:.5}"));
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
        select::by_crosscheck(&product, &model, &mut optimized, args.top as usize, quiet)?;
    }
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    // spec/hele-shaw.md: the best path checked against squeeze-flow physics.
    let cross =
        super::crosscheck::Crosschecked::evaluate(&product, outputs::best_path(&optimized).0)?;
    let run = outputs::RunInfo {
        product_file: &args.product,
        product: &product,
        config: &config,
        seconds,
        evaluations: total,
        crosscheck: Some(cross.summary()),
    };
    if args.force {
        // No program of an earlier run may stay beside the new results.
        for file in super::export::remove_old_programs(&out_dir)? {
            eprintln!("  removed the earlier program {}", file.display());
        }
    }
    outputs::write_all(&out_dir, &run, &optimized, args.force)?;
    if args.json {
        let mut summary = outputs::summary_json(&run, &optimized, &out_dir);
        summary["crosscheck"] = cross.json();
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", outputs::summary_text(&run, &optimized, &out_dir));
        print!("{}", cross.summary_line());
    }
    if !cross.both.check.agree {
        eprintln!(
            "timplan: warning: the best path's prediction differs under the Hele-Shaw model: {} (run timplan crosscheck for the picture)",
            cross.both.check.differences.join("; ")
        );
    }
    let converged = match &optimized {
        Optimized::Whole(runs) => runs.converged,
        Optimized::Split(split) => split.evaluation.metrics.converged,
    };
    let mut program_refused = false;
    if let Some(profile) = &profile {
        let (best, _) = outputs::best_path(&optimized);
        match super::export::export_into(
            &product,
            best,
            profile,
            &out_dir,
            args.quiet || args.json,
            args.allow_unconverged,
        )? {
            Some(file) => eprintln!("  wrote the program {}", file.display()),
            None => {
                eprintln!(
                    "timplan: the best path's program was not written: a check failed (run timplan check for the report)"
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

/// `model` is the whole product's (built once, for its warnings and the
/// runs); a split product's sub-areas build their own.
fn optimize_product(
    product: &Product,
    model: &Model,
    config: &RunsConfig,
    threads: Option<usize>,
    progress: &Progress,
) -> Result<Optimized> {
    let options = model.options;
    if product.splits.is_empty() {
        let problem = Problem::whole(model, product.domain.width, product.domain.height);
        Ok(Optimized::Whole(optimize(
            &problem, config, threads, progress,
        )?))
    } else {
        Ok(Optimized::Split(Box::new(optimize_split(
            product, options, config, threads, progress,
        )?)))
    }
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
