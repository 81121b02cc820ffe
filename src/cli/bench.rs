//! `timplan bench PRODUCT PATH [--evals N] [--json] [--model M]`: the full objective N
//! times on one thread, buffers reused, as the optimizer calls it.

use super::model_choice::ModelChoice;
use super::{Outcome, inputs};
use anyhow::Result;
use std::time::Instant;
use timplan::model::Model;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: inputs::ProductPath,
    /// Number of evaluations.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..))]
    evals: u64,
    /// Print one JSON object (µs per evaluation, wall and CPU) instead of text.
    #[arg(long)]
    json: bool,
    /// The squeeze model: the heuristic, or the Hele-Shaw cross-check.
    #[arg(long, value_enum, default_value_t)]
    model: ModelChoice,
}

pub fn run(args: Args) -> Result<Outcome> {
    let (product, path) = args.input.load()?;
    let model = Model::new(&product, args.model.options());
    let mut ws = model.workspace();
    let first = model.evaluate(&path, &mut ws)?; // warm-up, and the value every run must repeat
    let cpu_start = timplan::clock::thread_cpu_seconds();
    let start = Instant::now();
    for _ in 0..args.evals {
        let eval = model.evaluate(&path, &mut ws)?;
        anyhow::ensure!(
            eval.objective.to_bits() == first.objective.to_bits(),
            "evaluation is not repeatable"
        );
    }
    let seconds = start.elapsed().as_secs_f64();
    let us_per_eval = seconds * 1e6 / args.evals as f64;
    // CPU time is what a busy machine does not inflate; wall time is the spec's figure.
    let cpu = cpu_start.and_then(|a| timplan::clock::thread_cpu_seconds().map(|b| b - a));
    let cpu_us_per_eval = cpu.map(|c| c * 1e6 / args.evals as f64);
    let st = ws.squeeze.stats;
    let work = serde_json::json!({"gaps": st.gaps, "rounds": st.rounds, "senders": st.senders, "first_round_senders": st.first_round_senders, "kernel_entries": st.kernel_entries, "floods": st.floods, "pressure_solves": st.pressure_solves, "cg_iterations": st.cg_iterations});
    if args.json {
        println!(
            "{}",
            serde_json::json!({"model": args.model.routing().name(), "evals": args.evals, "seconds": seconds, "us_per_eval": us_per_eval, "cpu_us_per_eval": cpu_us_per_eval, "work_per_eval": work})
        );
    } else {
        println!(
            "{}: {} evaluations in {seconds:.3} s: {us_per_eval:.1} µs per evaluation (one thread)",
            product.name, args.evals
        );
        if let Some(c) = cpu_us_per_eval {
            println!("  CPU time: {c:.1} µs per evaluation");
        }
        println!("  work per evaluation: {work}");
    }
    Ok(Outcome::Ok)
}
