//! `timplan study PRODUCT --grid GRID [--runs R] [--evals N] [--shard i/n]
//! [--out DIR] [--threads T] [--json]` and `timplan study-merge DIR...
//! --out DIR [--json]`: the appendix study of `docs/optimizer.md`.

use super::{Outcome, inputs};
use anyhow::{Context, Result};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use timplan::optimize::study::{
    ConfigSummary, RunRecord, Shard, StudyGrid, StudyInputs, StudyProgress, merge_shards, run_study,
};
use timplan::report::{Align, Table};

#[derive(clap::Args)]
pub struct Args {
    /// The product file (product.toml).
    product: PathBuf,
    /// The grid file: configurations, runs, evals, segments (samples/study-*.toml).
    #[arg(long)]
    grid: PathBuf,
    /// Runs per configuration, instead of the grid's.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    runs: Option<u64>,
    /// Evaluations per run, instead of the grid's.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    evals: Option<u64>,
    /// Run only shard i of n (1-based, e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT).
    #[arg(long, default_value = "1/1")]
    shard: Shard,
    /// The study folder; an existing one of the same study is resumed.
    #[arg(short = 'o', long, visible_alias = "output", default_value = "study")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    threads: Option<u64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// No progress bar (it is also off when stderr is not a terminal).
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shards' study folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The merged study folder; an existing one is replaced only with --force.
    #[arg(short = 'o', long, visible_alias = "output")]
    out: PathBuf,
    /// Replace an existing merged study folder.
    #[arg(long)]
    force: bool,
    /// Print one JSON object (the folder and each configuration's figures) instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let read = |p: &Path| std::fs::read(p).with_context(|| format!("{}", p.display()));
    let product_bytes = read(&args.product)?;
    let grid_bytes = read(&args.grid)?;
    let mut grid = StudyGrid::load(&args.grid)?;
    if let Some(runs) = args.runs {
        grid.runs = runs as usize;
    }
    if let Some(evals) = args.evals {
        grid.evals = evals as usize;
    }
    let study = StudyInputs {
        product: &product,
        product_bytes: &product_bytes,
        grid: &grid,
        grid_bytes: &grid_bytes,
        shard: args.shard,
        threads: args.threads.map(|t| t as usize),
    };
    let bar = Bar::new(args.quiet || args.json);
    let outcome = run_study(&study, &args.out, &bar)?;
    bar.0.finish_and_clear();
    if args.json {
        let json = serde_json::json!({
            "out": args.out,
            "shard": args.shard.to_string(),
            "shard_runs": outcome.shard_runs,
            "ran": outcome.ran,
            "resumed": outcome.resumed,
            "dropped_torn_line": outcome.dropped_line,
            "configs": outcome.summaries,
        });
        println!("{}", serde_json::to_string_pretty(&json)?);
        return Ok(Outcome::Ok);
    }
    if let Some(line) = outcome.dropped_line {
        println!("dropped a half-written line {line} of runs.jsonl; its run was redone");
    }
    println!(
        "shard {}: {} runs, {} run now, {} found done ({})",
        args.shard,
        outcome.shard_runs,
        outcome.ran,
        outcome.resumed,
        args.out.join("runs.jsonl").display()
    );
    match &outcome.summaries {
        Some(summaries) => print_summaries(&args.out, summaries),
        None => println!(
            "merge the shards' folders with `timplan study-merge DIR... --out DIR` for the table"
        ),
    }
    Ok(Outcome::Ok)
}

pub fn run_merge(args: MergeArgs) -> Result<Outcome> {
    // Like every command, the merge replaces earlier results only with --force.
    if !args.force
        && let Some(found) = earlier_results(&args.out)?
    {
        anyhow::bail!(
            "{}: the folder exists and holds {found}; merge into a new --out folder, or add \
             --force to replace it",
            args.out.display()
        );
    }
    let summaries = merge_shards(&args.shards, &args.out)?;
    if args.json {
        let json = serde_json::json!({ "out": args.out, "configs": summaries });
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("merged {} shard folders", args.shards.len());
        print_summaries(&args.out, &summaries);
    }
    Ok(Outcome::Ok)
}

/// What an existing output folder holds, if anything (`None`: it does not
/// exist, or is empty).
fn earlier_results(out: &Path) -> Result<Option<String>> {
    if !out.exists() {
        return Ok(None);
    }
    if !out.is_dir() {
        return Ok(Some("no folder but a file".into()));
    }
    let mut names: Vec<String> = std::fs::read_dir(out)
        .with_context(|| format!("reading {}", out.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    Ok(match names.len() {
        0 => None,
        n if n <= 4 => Some(names.join(", ")),
        n => Some(format!("{}, … ({n} entries)", names[..4].join(", "))),
    })
}

/// The figures, and each configuration's best run cross-checked against
/// the Hele-Shaw model (`docs/hele-shaw.md`).
fn print_summaries(out: &Path, summaries: &[ConfigSummary]) {
    let mut table = Table::new(&[
        "config",
        "runs",
        "coverage",
        "convergence",
        "average",
        "best run",
        "objective",
        "Hele-Shaw",
        "coverage",
        "Hele-Shaw",
        "IoU",
        "verdict",
    ]);
    table = table.numbers_from(1).align(11, Align::Left);
    for s in summaries {
        let mut row = vec![
            format!("#{}", s.name),
            s.runs.to_string(),
            format!("{:.3}", s.mean_coverage),
            format!("{:.3}", s.convergence_ratio),
            format!("{:.3}", s.average_performance),
        ];
        let best = s.best.as_ref();
        let cross = best.and_then(|b| b.crosscheck.as_ref());
        let or_dash = |v: Option<String>| v.unwrap_or_else(|| "-".into());
        row.extend([
            or_dash(best.map(|b| b.run.to_string())),
            or_dash(best.map(|b| format!("{:.4}", b.objective))),
            or_dash(cross.map(|x| format!("{:.4}", x.objective))),
            or_dash(best.map(|b| format!("{:.3}", b.coverage))),
            or_dash(cross.map(|x| format!("{:.3}", x.coverage))),
            or_dash(cross.map(|x| format!("{:.3}", x.iou))),
            or_dash(cross.map(|x| {
                if x.agree {
                    "agree".into()
                } else {
                    format!("differ ({})", x.differ_in.join(", "))
                }
            })),
        ]);
        table.push(row);
    }
    print!("{}", table.to_text());
    println!(
        "wrote {}/{{study.csv, study.md, study.svg, runs.jsonl}}",
        out.display()
    );
}

/// The progress bar over the shard's runs, on stderr, hidden when stderr is
/// not a terminal.
struct Bar(ProgressBar);

impl Bar {
    fn new(quiet: bool) -> Bar {
        Bar(super::progress_bar(0, "runs", quiet))
    }
}

impl StudyProgress for Bar {
    fn start(&self, total: usize, done: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
        self.0.reset_eta();
    }
    fn run_done(&self, _record: &RunRecord) {
        self.0.inc(1);
    }
}
