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
    // With --machine, the evaluation as `optimize --machine M` makes it (the
    // as-run path planned, measured and scored) is timed beside the plain one.
    let machine_name = args.input.machine.clone();
    let (product, path) = args.input.load()?;
    let model = Model::new(&product, args.model.options());
    let mut ws = model.workspace();
    let warm = Instant::now();
    let first = model.evaluate(&path, &mut ws)?; // warm-up, and the value every run must repeat
    // Said up front (issue 28: 64 s without a word), from the warm-up.
    let passes = if machine_name.is_some() { 3.0 } else { 1.0 };
    let guess = warm.elapsed().as_secs_f64() * args.evals as f64 * passes;
    if !args.json && guess > 2.0 {
        eprintln!(
            "timing {} evaluations{}: about {:.0} s",
            args.evals,
            if machine_name.is_some() {
                " three ways"
            } else {
                ""
            },
            guess
        );
    }
    let bar = super::progress_bar(args.evals, "evaluations", args.json || guess <= 2.0);
    let cpu_start = timplan::clock::thread_cpu_seconds();
    let start = Instant::now();
    for i in 0..args.evals {
        let eval = model.evaluate(&path, &mut ws)?;
        anyhow::ensure!(
            eval.objective.to_bits() == first.objective.to_bits(),
            "evaluation is not repeatable"
        );
        if i % 16 == 0 {
            bar.set_position(i);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let us_per_eval = seconds * 1e6 / args.evals as f64;
    // CPU time is what a busy machine does not inflate; wall time is the spec's figure.
    let cpu = cpu_start.and_then(|a| timplan::clock::thread_cpu_seconds().map(|b| b - a));
    let cpu_us_per_eval = cpu.map(|c| c * 1e6 / args.evals as f64);
    let machine = match &machine_name {
        Some(name) => Some(bench_machine(&product, &path, &model, name, args.evals)?),
        None => None,
    };
    let st = ws.squeeze.stats;
    let work = serde_json::json!({"gaps": st.gaps, "rounds": st.rounds, "senders": st.senders, "first_round_senders": st.first_round_senders, "kernel_entries": st.kernel_entries, "floods": st.floods, "pressure_solves": st.pressure_solves, "cg_iterations": st.cg_iterations});
    if args.json {
        println!(
            "{}",
            serde_json::json!({"model": args.model.routing().name(), "evals": args.evals, "seconds": seconds, "us_per_eval": us_per_eval, "cpu_us_per_eval": cpu_us_per_eval, "work_per_eval": work, "machine": machine})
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
        if let Some(m) = &machine {
            println!(
                "  as {} lays it (CPU time, interleaved with the plain one at {:.1} µs): {:.1} µs per evaluation ({:.1} planning, {:.1} the model), {:.2}× the plain one",
                m["machine"].as_str().unwrap_or(""),
                m["plain_us_per_eval"].as_f64().unwrap_or(f64::NAN),
                m["us_per_eval"].as_f64().unwrap_or(f64::NAN),
                m["plan_us_per_eval"].as_f64().unwrap_or(f64::NAN),
                m["model_us_per_eval"].as_f64().unwrap_or(f64::NAN),
                m["ratio"].as_f64().unwrap_or(f64::NAN),
            );
        }
    }
    Ok(Outcome::Ok)
}

/// The machine-aware evaluation of `optimize --machine`, timed as the plain
/// one is, and its two parts: planning (feed, rounding, moves, as-run path,
/// the export's measures) and the model on the as-run path.
fn bench_machine(
    product: &timplan::product::Product,
    path: &timplan::path::Path,
    model: &Model,
    name: &str,
    evals: u64,
) -> Result<serde_json::Value> {
    use timplan::optimize::machine::{MachineAware, MachineLimits};
    let profile = inputs::profile(name)?;
    let aware = MachineAware::new(
        product,
        &profile,
        path.amount_mm3.unwrap_or(model.default_amount_mm3),
        MachineLimits::default(),
    );
    let mut ws = model.workspace();
    let Some((first, score)) = aware.evaluate(model, path, &mut ws) else {
        anyhow::bail!("{name} cannot plan this path, or its as-run squeeze does not settle");
    };
    // Interleaved blocks of the plain evaluation, the machine-aware one and
    // the model alone on the as-run path, timed in thread CPU time where the
    // system gives it: a shared machine's load then falls on all three alike.
    let clock = || {
        timplan::clock::thread_cpu_seconds().unwrap_or_else(|| {
            std::time::UNIX_EPOCH
                .elapsed()
                .map_or(0.0, |d| d.as_secs_f64())
        })
    };
    let block = 10.min(evals);
    let (mut plain, mut aware_s, mut alone) = (0.0, 0.0, 0.0);
    let mut done = 0;
    while done < evals {
        let n = block.min(evals - done);
        let t0 = clock();
        for _ in 0..n {
            model.evaluate(path, &mut ws)?;
        }
        let t1 = clock();
        for _ in 0..n {
            let (e, _) = aware
                .evaluate(model, path, &mut ws)
                .ok_or_else(|| anyhow::anyhow!("the machine-aware evaluation failed"))?;
            anyhow::ensure!(
                e.objective.to_bits() == first.objective.to_bits(),
                "the machine-aware evaluation is not repeatable"
            );
        }
        let t2 = clock();
        for _ in 0..n {
            model.evaluate(&score.as_run, &mut ws)?;
        }
        let t3 = clock();
        plain += t1 - t0;
        aware_s += t2 - t1;
        alone += t3 - t2;
        done += n;
    }
    let per = |s: f64| s * 1e6 / evals as f64;
    let (plain_us, us, model_us) = (per(plain), per(aware_s), per(alone));
    let st = ws.squeeze.stats;
    Ok(serde_json::json!({
        "machine": profile.name,
        "us_per_eval": us,
        "model_us_per_eval": model_us,
        "plan_us_per_eval": us - model_us,
        "plain_us_per_eval": plain_us,
        "ratio": us / plain_us,
        "as_run_segments": score.as_run.segment_count(),
        "objective": first.objective,
        "l_machine": score.cost.total,
        "work_per_eval": {"gaps": st.gaps, "rounds": st.rounds, "senders": st.senders, "first_round_senders": st.first_round_senders, "kernel_entries": st.kernel_entries, "floods": st.floods},
    }))
}
