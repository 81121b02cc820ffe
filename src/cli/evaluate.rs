//! `timplan evaluate PRODUCT PATH [--json] [--steps N] [--model M]`, and
//! `timplan evaluate PRODUCT -`: one path.json per line of stdin, one JSON
//! line out per path (an evaluation service for scripts).

use super::model_choice::ModelChoice;
use super::{Outcome, inputs};
use anyhow::Result;
use timplan::machine::Profile;
use timplan::model::objective::W_FLOOR;
use timplan::model::{Evaluation, MODEL_VERSION, Model, ModelOptions, Workspace};
use timplan::optimize::machine::{MachineAware, MachineLimits, MachineScore};
use timplan::path::Path;
use timplan::product::{Product, RegionCoverage, RegionMasks};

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
    if args.input.path.as_os_str() == "-" {
        return run_batch(&args);
    }
    // A path.json with --machine is evaluated as the machine lays it, as
    // `optimize --machine` scores it (a program is its own as-run path).
    let planned_on = match &args.input.machine {
        Some(name) if !inputs::is_program(&args.input.path) => Some(inputs::profile(name)?),
        _ => None,
    };
    let (product, path) = args.input.load()?;
    let options = args.model_options();
    let model = Model::new(&product, options);
    inputs::print_warnings(&args.input.product, &model);
    let mut ws = model.workspace();
    let (eval, machine) =
        evaluate_path(&product, &model, planned_on.as_ref(), None, &path, &mut ws)
            .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.path.display()))?;
    let regions = super::picture::region_cover(&RegionMasks::new(&product), &ws);
    if args.json {
        let mut json = evaluation_json(&eval);
        if let Some(m) = &machine {
            json["terms"]["machine"] = m.cost.total.into();
            json["machine"] = machine_json(m, planned_on.as_ref(), product.objective.w_machine);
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

impl Args {
    fn model_options(&self) -> ModelOptions {
        ModelOptions {
            steps: self.steps as usize,
            ..self.model.options()
        }
    }
}

/// The model's evaluation of `path`; with a profile, as that machine lays
/// it (the objective adds `w_machine · L_machine`, as `optimize --machine`
/// scores a candidate).
fn evaluate_path(
    product: &Product,
    model: &Model,
    profile: Option<&Profile>,
    planned: Option<&MachineAware>,
    path: &Path,
    ws: &mut Workspace,
) -> Result<(Evaluation, Option<MachineScore>), String> {
    let Some(profile) = profile else {
        return model
            .evaluate(path, ws)
            .map(|e| (e, None))
            .map_err(|e| e.to_string());
    };
    // The planner built for the default amount serves every path that
    // carries no amount of its own (built once per batch, not per line).
    let own;
    let aware = match (planned, path.amount_mm3) {
        (Some(aware), None) => aware,
        _ => {
            own = machine_aware(product, profile, model, path.amount_mm3);
            &own
        }
    };
    let (eval, score) = aware.evaluate(model, path, ws).ok_or_else(|| {
        format!(
            "{} cannot plan this path, or its as-run squeeze does not settle (timplan \
             check gives the machine's report)",
            profile.name
        )
    })?;
    Ok((eval, Some(score)))
}

/// `product` on `profile` as `optimize --machine` scores it, laying
/// `amount_mm3` (the model's default amount when `None`).
fn machine_aware<'a>(
    product: &'a Product,
    profile: &'a Profile,
    model: &Model,
    amount_mm3: Option<f64>,
) -> MachineAware<'a> {
    MachineAware::new(
        product,
        profile,
        amount_mm3.unwrap_or(model.default_amount_mm3),
        MachineLimits::default(),
    )
}

/// spec: `terms.machine` is `L_machine`; the objective adds `w_machine`
/// times it to the model's `L` of the as-run path.
fn machine_json(m: &MachineScore, profile: Option<&Profile>, w_machine: f64) -> serde_json::Value {
    let mut json = serde_json::json!({
        "profile": profile.map(|p| p.name.clone()),
        "w_machine": w_machine,
        "model_objective": m.model_objective,
        "l_machine": m.cost.total,
        "violations": m.cost.violations,
        "feed_mm_per_min": m.feed.feed_mm_per_min,
        "cycle_time_s": m.cycle.total_s,
        "rounded_corners": m.rounded_corners,
    });
    if let Some(feeds) = m.stroke_feeds_mm_per_min() {
        json["stroke_feeds_mm_per_min"] = feeds.into();
    }
    json
}

/// `timplan evaluate PRODUCT -`: an evaluation service for scripts (an
/// external optimizer, a parameter sweep). Every line of stdin is one
/// path.json object; every line of stdout is the `--json` object of its
/// evaluation with `"line": n` (from 1), in input order, flushed per line
/// so that a caller can ask and read in turn. A line that is not a usable
/// path gives `{"line": n, "error": "..."}` and the service goes on; empty
/// lines are skipped. The model and its buffers are built once.
fn run_batch(args: &Args) -> Result<Outcome> {
    use std::io::{BufRead, Write};
    let product = inputs::product(&args.input.product)?;
    let profile = args
        .input
        .machine
        .as_deref()
        .map(inputs::profile)
        .transpose()?;
    let options = args.model_options();
    let model = Model::new(&product, options);
    inputs::print_warnings(&args.input.product, &model);
    let mut ws = model.workspace();
    let planned = profile
        .as_ref()
        .map(|p| machine_aware(&product, p, &model, None));
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut failed = 0usize;
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let n = i + 1;
        let line = line.map_err(|e| anyhow::anyhow!("stdin, line {n}: cannot read: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let where_ = format!("stdin, line {n}");
        let evaluated = Path::from_json_str(&line, &where_)
            .map_err(|e| e.to_string())
            .and_then(|path| {
                if path.lays_nothing() {
                    return Err(format!(
                        "{where_}: the path lays nothing: its strokes have zero total length \
                         and it has no dots; give at least one stroke with two distinct points, \
                         or a dot"
                    ));
                }
                evaluate_path(
                    &product,
                    &model,
                    profile.as_ref(),
                    planned.as_ref(),
                    &path,
                    &mut ws,
                )
                .map_err(|e| format!("{where_}: {e}"))
            });
        let json = match evaluated {
            Ok((eval, machine)) => {
                let mut json = evaluation_json(&eval);
                if let Some(m) = &machine {
                    json["terms"]["machine"] = m.cost.total.into();
                    json["machine"] =
                        machine_json(m, profile.as_ref(), product.objective.w_machine);
                }
                json["model"] = options.routing.name().into();
                json["line"] = n.into();
                json
            }
            Err(error) => {
                failed += 1;
                serde_json::json!({ "line": n, "error": error })
            }
        };
        let written = writeln!(out, "{json}").and_then(|_| out.flush());
        if written.is_err() {
            // The reader has gone (a closed pipe): nothing more to serve.
            break;
        }
    }
    if failed > 0 {
        eprintln!(
            "timplan: {failed} line(s) of stdin could not be evaluated (their lines carry \"error\")"
        );
    }
    Ok(Outcome::Ok)
}

/// `regions: [{name, coverage, area_mm2, uncovered_cells, uncovered_mm2}]`
/// (`docs/cad.md`, "Reporting"): coverage per cooling region at the widest
/// gap; `uncovered_cells` counts the region's cells left dry, `uncovered_mm2`
/// is the region's area in them. A region with a floor also gives
/// `min_coverage` (`docs/model.md §4.5`).
pub fn regions_json(regions: &[RegionCoverage]) -> serde_json::Value {
    regions
        .iter()
        .map(|r| {
            let mut entry = serde_json::json!({
                "name": r.name,
                "coverage": r.coverage,
                "area_mm2": r.area_mm2,
                "uncovered_cells": r.uncovered_cells.len(),
                "uncovered_mm2": r.uncovered_mm2,
            });
            if let Some(m) = r.min_coverage {
                entry["min_coverage"] = m.into();
            }
            entry
        })
        .collect()
}

/// A region's floor in words for the tables: `floor 90 %, met` (empty
/// without a floor).
pub fn floor_text(r: &RegionCoverage) -> String {
    match r.min_coverage {
        None => String::new(),
        Some(m) => format!(
            "floor {} %, {}",
            fixed_trim(100.0 * m),
            if r.below_floor() { "MISSED" } else { "met" }
        ),
    }
}

/// A percentage as an engineer writes a floor: `90`, `92.5`.
fn fixed_trim(x: f64) -> String {
    let text = format!("{x:.2}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The per-region lines under the metrics table.
pub fn regions_text(regions: &[RegionCoverage]) -> String {
    let mut out = String::from(
        "  coverage per cooling region   (widest gap)
",
    );
    for r in regions {
        let floor = floor_text(r);
        out += &format!(
            "    {:<28} {:>7.2} %   {:.3} mm², {} cells dry ({:.3} mm²){}\n",
            r.name,
            100.0 * r.coverage,
            r.area_mm2,
            r.uncovered_cells.len(),
            r.uncovered_mm2,
            if floor.is_empty() {
                floor
            } else {
                format!("; {floor}")
            }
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
    if eval.terms.floor.is_some() {
        // docs/model.md §4.5: only a product with floors has the key.
        value["floors_missed"] = m.floors_missed.into();
    }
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
        "  converged        {}   ({})\n",
        if m.converged { "yes" } else { "NO" },
        converged_rule(eval)
    );
    out += "  terms\n";
    for (k, v) in t.entries() {
        out += &format!("    {k:<15} {}\n", fixed(v, 6));
    }
    if let Some(floor) = t.floor {
        out += &format!(
            "    {:<15} {}   (× w_floor {}: {} of the objective)\n",
            "floor",
            fixed(floor, 6),
            W_FLOOR,
            fixed(W_FLOOR * floor, 6)
        );
    }
    out
}

/// What `converged` asks (`docs/model.md §5`), with the floors when the
/// product has any (§4.5).
pub fn converged_rule(eval: &Evaluation) -> String {
    let mut rule = String::from("coverage ≥ 80 %, taboo ≤ 1 %, voids ≤ 5 %");
    if eval.terms.floor.is_some() {
        rule += ", every region at its floor";
    }
    rule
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
