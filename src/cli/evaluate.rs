//! `timplan evaluate PRODUCT PATH [--json] [--steps N]`.

use super::{Outcome, inputs};
use anyhow::Result;
use std::path::PathBuf;
use timplan::model::{Evaluation, Model, ModelOptions};
use timplan::product::{RegionCoverage, RegionMasks};

#[derive(clap::Args)]
pub struct Args {
    /// The product file (product.toml).
    product: PathBuf,
    /// The path (path.json), or a program with --machine.
    path: PathBuf,
    /// Machine profile to read a program with (a file, or a name in machines/).
    #[arg(long)]
    machine: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Geometric squeeze steps per checkpoint.
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    steps: u32,
}

pub fn run(args: Args) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let profile = args.machine.as_deref().map(inputs::profile).transpose()?;
    let path = inputs::path_or_program(&args.path, profile.as_ref())?;
    let options = ModelOptions {
        steps: args.steps as usize,
        ..ModelOptions::default()
    };
    let model = Model::new(&product, options);
    let mut ws = model.workspace();
    let eval = model.evaluate(&path, &mut ws)?;
    let regions = RegionMasks::new(&product).coverage(&ws.squeeze.checkpoints[0].m_comp);
    if args.json {
        let mut json = evaluation_json(&eval);
        json["regions"] = regions_json(&regions);
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print!("{}", evaluation_text(&product.name, &eval));
        print!("{}", regions_text(&regions));
    }
    Ok(Outcome::Ok)
}

/// `regions: [{name, coverage, area_mm2, uncovered_cells}]` (`spec/cad.md`,
/// "Reporting"): coverage per cooling region at the widest gap.
pub fn regions_json(regions: &[RegionCoverage]) -> serde_json::Value {
    regions
        .iter()
        .map(|r| {
            serde_json::json!({
                "name": r.name,
                "coverage": r.coverage,
                "area_mm2": r.area_mm2,
                "uncovered_cells": r.uncovered_cells.len(),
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
            "    {:<28} {:>7.2} %   {:.3} mm², {} cells dry\n",
            r.name,
            100.0 * r.coverage,
            r.area_mm2,
            r.uncovered_cells.len()
        );
    }
    out
}

/// The `--json` object of the issue: metrics at top level, `terms` inside.
pub fn evaluation_json(eval: &Evaluation) -> serde_json::Value {
    let m = &eval.metrics;
    serde_json::json!({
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
    })
}

pub fn evaluation_text(name: &str, eval: &Evaluation) -> String {
    let m = &eval.metrics;
    let t = &eval.terms;
    let pct = |x: f64| format!("{:.2} %", 100.0 * x);
    let overflow = m
        .overflow_ratio
        .map(|r| format!("{r:.4}"))
        .unwrap_or_else(|| "n/a (nothing inside)".into());
    let mut out = String::new();
    out += &format!("{name}\n");
    out += &format!("  objective        {:.6}\n", eval.objective);
    out += &format!("  coverage         {}   (widest gap)\n", pct(m.coverage));
    out += &format!("  taboo            {}   (narrowest gap)\n", pct(m.taboo));
    out += &format!(
        "  voids            {}   (initial {}, while squeezing {})\n",
        pct(m.void),
        pct(m.void_init),
        pct(m.void_med)
    );
    out += &format!("  overflow ratio   {overflow}\n");
    out += &format!(
        "  amount           {:.3} mm³   (lost {:.3} mm³)\n",
        m.amount_mm3, m.lost_mm3
    );
    out += &format!(
        "  converged        {}   (coverage ≥ 80 %, taboo ≤ 1 %, voids ≤ 5 %)\n",
        if m.converged { "yes" } else { "NO" }
    );
    out += "  terms\n";
    for (k, v) in t.entries() {
        out += &format!("    {k:<15} {:.6}\n", v + 0.0); // + 0.0: no "-0"
    }
    out
}
