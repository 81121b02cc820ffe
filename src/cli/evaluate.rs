//! `timplan evaluate PRODUCT PATH [--json] [--steps N] [--model M]`.

use super::model_choice::ModelChoice;
use super::{Outcome, inputs};
use anyhow::Result;
use timplan::model::{Evaluation, MODEL_VERSION, Model, ModelOptions};
use timplan::optimize::machine::{MachineAware, MachineLimits, MachineScore};
use timplan::product::{RegionCoverage, RegionMasks};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: inputs::ProductPath,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Geometric squeeze steps per checkpoint.
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    steps: u32,
    /// The squeeze model: the heuristic, or the Hele-Shaw cross-check.
    #[arg(long, value_enum, default_value_t)]
    model: ModelChoice,
}

pub fn run(args: Args) -> Result<Outcome> {
    // A path.json with --machine is evaluated as the machine lays it, as
    // `optimize --machine` scores it (a program is its own as-run path).
    let planned_on = match &args.input.machine {
        Some(name) if !inputs::is_program(&args.input.path) => Some(inputs::profile(name)?),
        _ => None,
    };
    let (product, path) = args.input.load()?;
    let options = ModelOptions {
        steps: args.steps as usize,
        ..args.model.options()
    };
    let model = Model::new(&product, options);
    inputs::print_warnings(&args.input.product, &model);
    let mut ws = model.workspace();
    let (eval, machine) = match &planned_on {
        None => (model.evaluate(&path, &mut ws)?, None),
        Some(profile) => {
            let aware = MachineAware::new(
                &product,
                profile,
                path.amount_mm3.unwrap_or(model.default_amount_mm3),
                MachineLimits::default(),
            );
            let (eval, score) = aware.evaluate(&model, &path, &mut ws).ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: {} cannot plan this path, or its as-run squeeze does not settle (timplan check gives the machine's report)",
                    args.input.path.display(),
                    profile.name
                )
            })?;
            (eval, Some(score))
        }
    };
    let regions = super::picture::region_cover(&RegionMasks::new(&product), &ws);
    if args.json {
        let mut json = evaluation_json(&eval);
        if let Some(m) = &machine {
            // spec: terms.machine is L_machine; the objective adds
            // w_machine times it to the model's L of the as-run path.
            json["terms"]["machine"] = m.cost.total.into();
            json["machine"] = serde_json::json!({
                "profile": planned_on.as_ref().map(|p| p.name.clone()),
                "w_machine": product.objective.w_machine,
                "model_objective": m.model_objective,
                "l_machine": m.cost.total,
                "violations": m.cost.violations,
                "feed_mm_per_min": m.feed.feed_mm_per_min,
                "cycle_time_s": m.cycle.total_s,
                "rounded_corners": m.rounded_corners,
            });
            if let Some(feeds) = m.stroke_feeds_mm_per_min() {
                json["machine"]["stroke_feeds_mm_per_min"] = feeds.into();
            }
        }
        json["model"] = options.routing.name().into();
        json["regions"] = regions_json(&regions);
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        let name = match args.model {
            ModelChoice::Heuristic => product.name.clone(),
            ModelChoice::HeleShaw => format!("{}, Hele-Shaw model", product.name),
        };
        print!("{}", evaluation_text(&name, &eval));
        if let Some(m) = &machine {
            print!("{}", machine_text(m, product.objective.w_machine));
        }
        print!("{}", regions_text(&regions));
    }
    Ok(Outcome::Ok)
}

/// `regions: [{name, coverage, area_mm2, uncovered_cells, uncovered_mm2}]`
/// (`spec/cad.md`, "Reporting"): coverage per cooling region at the widest
/// gap; `uncovered_cells` counts the region's cells left dry, `uncovered_mm2`
/// is the region's area in them.
pub fn regions_json(regions: &[RegionCoverage]) -> serde_json::Value {
    regions
        .iter()
        .map(|r| {
            serde_json::json!({
                "name": r.name,
                "coverage": r.coverage,
                "area_mm2": r.area_mm2,
                "uncovered_cells": r.uncovered_cells.len(),
                "uncovered_mm2": r.uncovered_mm2,
            })
        })
        .collect()
}

/// The per-region lines under the metrics table.
pub fn regions_text(regions: &[RegionCoverage]) -> String {
    let mut out = String::from(
        "  coverage per cooling region   (widest gap)
",
    );
    for r in regions {
        out += &format!(
            "    {:<28} {:>7.2} %   {:.3} mm², {} cells dry ({:.3} mm²)\n",
            r.name,
            100.0 * r.coverage,
            r.area_mm2,
            r.uncovered_cells.len(),
            r.uncovered_mm2
        );
    }
    out
}

/// The `--json` object of the issue: metrics at top level, `terms` inside,
/// and the model version they were computed with. A negative zero (an
/// empty sum, `-ln 1`) is written as 0.
pub fn evaluation_json(eval: &Evaluation) -> serde_json::Value {
    let m = &eval.metrics;
    let mut value = serde_json::json!({
        "model_version": MODEL_VERSION,
        "objective": eval.objective,
        "coverage": m.coverage,
        "taboo": m.taboo,
        "void": m.void,
        "void_init": m.void_init,
        "void_med": m.void_med,
        "overflow_ratio": m.overflow_ratio,
        "converged": m.converged,
        "amount_mm3": m.amount_mm3,
        "lost_mm3": m.lost_mm3,
        "initial_void_area_mm2": eval.initial_void_area_mm2,
        "sealed_cells": eval.sealed_cells,
        "terms": eval.terms,
    });
    without_negative_zeros(&mut value);
    value
}

/// Replaces every `-0.0` in `value` by `0.0`.
pub fn without_negative_zeros(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Number(n) if n.as_f64() == Some(0.0) && n.is_f64() => {
            *value = serde_json::json!(0.0);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(without_negative_zeros),
        serde_json::Value::Object(map) => map.values_mut().for_each(without_negative_zeros),
        _ => {}
    }
}

/// `x` with `decimals` decimals, never as "-0.000": a value that rounds
/// to zero prints without its sign.
pub fn fixed(x: f64, decimals: usize) -> String {
    let text = format!("{x:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

pub fn evaluation_text(name: &str, eval: &Evaluation) -> String {
    let m = &eval.metrics;
    let t = &eval.terms;
    let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
    let overflow = m
        .overflow_ratio
        .map(|r| fixed(r, 4))
        .unwrap_or_else(|| "n/a (nothing inside)".into());
    let mut out = String::new();
    out += &format!("{name}   (model version {MODEL_VERSION})\n");
    out += &format!("  objective        {}\n", fixed(eval.objective, 6));
    out += &format!("  coverage         {}   (widest gap)\n", pct(m.coverage));
    out += &format!("  taboo            {}   (narrowest gap)\n", pct(m.taboo));
    out += &format!(
        "  voids            {}   (initial {}, while squeezing {})\n",
        pct(m.void),
        pct(m.void_init),
        pct(m.void_med)
    );
    out += &format!(
        "  overflow ratio   {overflow}   (lost off the grid {} mm³, counted as overflow)\n",
        fixed(m.lost_mm3, 3)
    );
    out += &format!("  amount           {} mm³\n", fixed(m.amount_mm3, 3));
    out += &format!(
        "  converged        {}   (coverage ≥ 80 %, taboo ≤ 1 %, voids ≤ 5 %)\n",
        if m.converged { "yes" } else { "NO" }
    );
    out += "  terms\n";
    for (k, v) in t.entries() {
        out += &format!("    {k:<15} {}\n", fixed(v, 6));
    }
    out
}

/// The machine's lines under the metrics: `L_machine` and its violations.
fn machine_text(m: &MachineScore, w_machine: f64) -> String {
    let mut out = format!(
        "  as the machine lays it: {} mm/min, cycle time {:.2} s, {} corner(s) rounded\n  \
         model objective {:.6} + w_machine {w_machine} × L_machine {:.6}\n",
        m.feed_text(),
        m.cycle.total_s,
        m.rounded_corners,
        m.model_objective,
        m.cost.total
    );
    for v in &m.cost.violations {
        out += &format!("    {}: {:.6}: {}\n", v.check, v.cost, v.at);
    }
    out
}
