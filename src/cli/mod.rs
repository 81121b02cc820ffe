//! One module per subcommand; thin: argument types, file I/O, printing.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bench;
mod bench_import;
mod bench_product;
mod compare;
mod crosscheck;
mod evaluate;
mod export;
mod import;
mod inputs;
mod model_choice;
mod optimize;
mod picture;
mod product;
mod render;
mod study;

#[derive(Parser)]
#[command(
    name = "timplan",
    version,
    about = "Coverage path planning for thermal interface material dispensing"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Metrics and objective terms of one path on a product (docs/model.md); PATH `-` evaluates one path.json per line of stdin, one JSON line out each.
    Evaluate(evaluate::Args),
    /// The program for a machine, written only when every check passes.
    Export(export::ExportArgs),
    /// The export checks and report for a path or an existing program.
    Check(export::CheckArgs),
    /// A program back to a path (path.json).
    Import(import::Args),
    /// SVG of the target areas, path, deposit, squeeze stages and voids.
    Render(render::Args),
    /// Microseconds per objective evaluation, one thread.
    Bench(bench::Args),
    /// Optimize a dispense path with independent CMA-ES runs (docs/optimizer.md).
    Optimize(optimize::Args),
    /// An expert path against an optimized one at equal coverage (the paper's Table 4).
    Compare(compare::Args),
    /// The path under both models, heuristic and Hele-Shaw (docs/hele-shaw.md).
    Crosscheck(crosscheck::Args),
    /// The appendix hyper-parameter study, shardable (docs/optimizer.md, "Study").
    Study(study::Args),
    /// The shards' study folders as one study.
    StudyMerge(study::MergeArgs),
    /// Seconds to load a product and build its masks (a 100 000-vertex outline by default).
    BenchProduct(bench_product::Args),
    /// Seconds to read a 1-million-line program and a 1-million-block O-word loop.
    BenchImport(bench_import::Args),
    /// Product files from other sources (`product from-dxf`: a CAD drawing).
    Product(product::Args),
}

/// The progress bar of a long command, on stderr: hidden with `--quiet`
/// and when stderr is not a terminal (a log file, a Slurm job).
pub fn progress_bar(total: u64, unit: &str, quiet: bool) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let template = format!("{{wide_bar:.cyan/blue}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}");
    let style = ProgressStyle::with_template(&template)
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// What a subcommand returns: success, or "ran fine but the result says no".
pub enum Outcome {
    Ok,
    Refused,
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Evaluate(a) => evaluate::run(a),
        Command::Render(a) => render::run(a),
        Command::Export(a) => export::run_export(a),
        Command::Check(a) => export::run_check(a),
        Command::Import(a) => import::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Crosscheck(a) => crosscheck::run(a),
        Command::Study(a) => study::run(a),
        Command::StudyMerge(a) => study::run_merge(a),
        Command::Product(a) => product::run(a),
        Command::BenchProduct(a) => bench_product::run(a),
        Command::BenchImport(a) => bench_import::run(a),
    };
    match result {
        Ok(Outcome::Ok) => ExitCode::SUCCESS,
        Ok(Outcome::Refused) => ExitCode::from(1),
        Err(e) => {
            eprintln!("timplan: error: {}", error_text(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes, each cause once: library errors often say
/// their cause already, and `{:#}` would repeat it.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !text.contains(&part) {
            if !text.is_empty() {
                text += ": ";
            }
            text += &part;
        }
    }
    text
}
