//! `timplan compare PRODUCT --expert PATH_OR_PROGRAM --optimized PATH_OR_PROGRAM
//! [--coverage C] [--machine PROFILE] [--json | --markdown] [-o FILE.svg]`:
//! the paper's Table 4 (`docs/optimizer.md`, "Expert comparison"). Both
//! paths get the amount that reaches the same coverage; the table shows the
//! overflow ratio there, the path's size and, with a profile, cycle time.

mod cycle;
mod picture;
mod regions;

use super::{Outcome, inputs};
use anyhow::{Context, Result, bail};
use cycle::SideCycle;
use serde_json::{Value, json};
use std::path::{Path as FsPath, PathBuf};
use timplan::fsio;
use timplan::machine::Profile;
use timplan::machine::program_check::{ProgramReport, check_program};
use timplan::model::{Model, ModelOptions};
use timplan::model::{TABOO_MAX, VOID_MAX};
use timplan::optimize::compare::{AtTarget, Comparison, Side, Target, compare};
use timplan::path::Path;
use timplan::product::Product;
use timplan::report::Table;

#[derive(clap::Args)]
pub struct Args {
    /// The product file (product.toml).
    product: PathBuf,
    /// The engineer's path: a program (.ngc, .nc, .gcode, .tap, …; needs
    /// --machine) or a path.json.
    #[arg(long)]
    expert: PathBuf,
    /// The optimized path (path.json, e.g. optimize's best.json), or a program.
    #[arg(long)]
    optimized: PathBuf,
    /// Target coverage in (0, 1]; without it, the knee of the expert's curve.
    #[arg(long)]
    coverage: Option<f64>,
    /// Machine profile (path or shipped name): reads programs, gives cycle times.
    #[arg(long)]
    machine: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long, conflicts_with = "markdown")]
    json: bool,
    /// Print the table as Markdown.
    #[arg(long)]
    markdown: bool,
    /// Also draw both paths side by side with their coverage curves (SVG).
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
}

/// A side's input, read into product coordinates.
pub struct Input {
    pub file: PathBuf,
    pub path: Path,
    /// Set when the file is a program: what the machine reads in it.
    pub program: Option<Program>,
}

pub struct Program {
    /// What `timplan check` says of it: cycle time as written, checks.
    pub report: ProgramReport,
}

fn read_input(
    file: &FsPath,
    flag: &str,
    product: &Product,
    profile: Option<&Profile>,
) -> Result<Input> {
    if !inputs::is_program(file) {
        return Ok(Input {
            file: file.to_path_buf(),
            path: inputs::path(file)?,
            program: None,
        });
    }
    let Some(profile) = profile else {
        bail!(
            "{flag} {}: a program (not .json) is read under a machine profile; add --machine \
             PROFILE (a profile file or a shipped name such as linuxcnc-gantry), or give a path.json",
            file.display()
        );
    };
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("{flag} {}: reading the program", file.display()))?;
    let (report, path) = check_program(product, &text, profile).with_context(|| {
        format!(
            "{flag} {}: reading the program under machine {}",
            file.display(),
            profile.name
        )
    })?;
    Ok(Input {
        file: file.to_path_buf(),
        path,
        program: Some(Program { report }),
    })
}

pub fn run(args: Args) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let profile = args.machine.as_deref().map(Profile::load_arg).transpose()?;
    let expert = read_input(&args.expert, "--expert", &product, profile.as_ref())?;
    let optimized = read_input(&args.optimized, "--optimized", &product, profile.as_ref())?;
    if let Some(out) = &args.output {
        fsio::ensure_can_write(
            out,
            &[&args.product, &args.expert, &args.optimized],
            args.force,
        )?;
    }
    let model = Model::new(&product, ModelOptions::default());
    let comparison = compare(&model, &expert.path, &optimized.path, args.coverage)?;
    let cycles = match &profile {
        Some(profile) => Some([
            cycle::side_cycle(&product, &expert, &comparison.expert, profile)?,
            cycle::side_cycle(&product, &optimized, &comparison.optimized, profile)?,
        ]),
        None => None,
    };
    for (input, side) in [(&expert, "expert"), (&optimized, "optimized")] {
        if let Some(p) = &input.program {
            let failed = p.report.checks.iter().filter(|c| !c.passed).count();
            if failed > 0 {
                eprintln!(
                    "note: the {side} program fails {failed} check(s) under {} \
                     (timplan check shows them); compared as it is written",
                    p.report.machine
                );
            }
        }
    }

    let region_masks = timplan::product::RegionMasks::new(&product);
    let per_region = [
        regions::side_regions(&model, &region_masks, &expert.path, &comparison.expert)?,
        regions::side_regions(
            &model,
            &region_masks,
            &optimized.path,
            &comparison.optimized,
        )?,
    ];
    if args.json {
        let mut value = comparison_json(
            &product,
            &comparison,
            [&expert, &optimized],
            cycles.as_ref(),
            profile.as_ref(),
        );
        for (side, (amount, r)) in ["expert", "optimized"].into_iter().zip(&per_region) {
            value[side]["regions"] = regions::side_regions_json(*amount, r);
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        let table = comparison_table(&comparison, [&expert, &optimized], cycles.as_ref());
        print!("{}", heading(&product, &comparison, profile.as_ref()));
        let by_region = regions::regions_table([&per_region[0], &per_region[1]]);
        if args.markdown {
            println!("{}", table.to_markdown().trim_end());
            println!("\n{}", by_region.to_markdown().trim_end());
        } else {
            println!("{}", table.to_text().trim_end());
            println!("\ncoverage per cooling region, each side at its amount for the target:");
            println!("{}", by_region.to_text().trim_end());
        }
        println!("\n{}", verdict_text(&comparison));
        for c in cycles.iter().flatten() {
            for note in &c.notes {
                eprintln!("note: {note}");
            }
        }
    }
    if let Some(out) = &args.output {
        let svg = picture::comparison_svg(&product, &model, &comparison, [&expert, &optimized])?;
        fsio::write_atomic(out, svg.as_bytes(), args.force)
            .with_context(|| format!("writing {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(Outcome::Ok)
}

fn target_text(c: &Comparison) -> String {
    match c.target {
        Target::Given => "given (--coverage)".into(),
        Target::Knee { index, efficiency } => format!(
            "where the expert's coverage stops rising, at {:.2}·A0: beyond it less than a \
             quarter of the added paste covers new cooling area (there, {})",
            c.expert.curve[index].amount_mm3 / c.nominal_amount_mm3,
            if efficiency <= 0.0 {
                "none does".to_string()
            } else {
                format!("{:.0} %", 100.0 * efficiency)
            }
        ),
    }
}

fn heading(product: &Product, c: &Comparison, profile: Option<&Profile>) -> String {
    let mut out = format!("{}\n", product.name);
    out += &format!(
        "target coverage C* = {:.2} %: {}\n",
        100.0 * c.coverage,
        target_text(c)
    );
    out += &format!(
        "A0 = A_cool · h_design = {:.3} mm³; overflow ratio = outside / inside at the narrowest gap\n",
        c.nominal_amount_mm3
    );
    if let Some(p) = profile {
        out += &format!("machine: {} ({})\n", p.name, p.description);
    }
    out + "\n"
}

fn file_name(input: &Input) -> String {
    input
        .file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| input.file.display().to_string())
}

/// The Table-4 rows, one column per side.
pub fn comparison_table(
    c: &Comparison,
    inputs: [&Input; 2],
    cycles: Option<&[SideCycle; 2]>,
) -> Table {
    let sides = [&c.expert, &c.optimized];
    let a0 = c.nominal_amount_mm3;
    let mut t = Table::new(&["", "expert", "optimized"]).numbers_from(1);
    let row = |t: &mut Table, name: &str, f: &dyn Fn(usize, &Side) -> String| {
        t.push([name.to_string(), f(0, sides[0]), f(1, sides[1])]);
    };
    let unreachable = |s: &Side| format!("not reached (max {:.2} %)", 100.0 * s.max_coverage);
    row(&mut t, "file", &|i, _| file_name(inputs[i]));
    row(&mut t, "overflow ratio at C*", &|_, s| match &s.at_target {
        Some(at) => at_text(at),
        None => unreachable(s),
    });
    let percent_at = |s: &Side, f: fn(&timplan::model::Metrics) -> f64| {
        s.at_target.map_or("—".into(), |at| {
            format!("{:.2} %", 100.0 * f(&at.metrics))
        })
    };
    row(&mut t, "voids at C*", &|_, s| percent_at(s, |m| m.void));
    row(&mut t, "taboo at C*", &|_, s| percent_at(s, |m| m.taboo));
    row(&mut t, "amount at C* (mm³)", &|_, s| match s.amount_mm3() {
        Some(a) => format!("{a:.2} ({:.3}·A0)", a / a0),
        None => format!("> {:.2} (3·A0)", 3.0 * a0),
    });
    for fixed in &c.fixed_targets {
        let name = format!("overflow ratio at {:.0} %", 100.0 * fixed.coverage);
        let cell = |at: &Option<AtTarget>| at.as_ref().map_or("not reached".into(), at_text);
        t.push([name, cell(&fixed.expert), cell(&fixed.optimized)]);
    }
    row(&mut t, "strokes", &|_, s| s.strokes.to_string());
    row(&mut t, "segments", &|_, s| s.segments.to_string());
    row(&mut t, "dots", &|_, s| s.dots.to_string());
    row(&mut t, "length (mm)", &|_, s| format!("{:.1}", s.length_mm));
    if let Some(cycles) = cycles {
        row(&mut t, "cycle time at C* (s)", &|i, _| {
            cycles[i]
                .at_target_s
                .map_or("—".into(), |s| format!("{s:.2}"))
        });
        row(&mut t, "cycle time as written (s)", &|i, _| {
            cycles[i]
                .as_written_s
                .map_or("—".into(), |s| format!("{s:.2}"))
        });
    }
    row(&mut t, "own amount (mm³)", &|_, s| {
        format!("{:.2} ({:.3}·A0)", s.own_amount_mm3, s.own_amount_mm3 / a0)
    });
    row(&mut t, "coverage at own amount", &|_, s| {
        format!("{:.2} %", 100.0 * s.own_coverage)
    });
    t
}

/// The overflow ratio at a target, marked when the path is not usable there.
fn at_text(at: &AtTarget) -> String {
    let ratio = at
        .metrics
        .overflow_ratio
        .map_or("n/a".into(), |r| format!("{r:.4}"));
    if at.usable {
        ratio
    } else {
        let why = match (at.metrics.void > VOID_MAX, at.metrics.taboo > TABOO_MAX) {
            (true, true) => "voids and taboo",
            (true, false) => "voids",
            _ => "taboo",
        };
        format!("{ratio} (not usable: {why})")
    }
}

/// The verdict line: who wins at C*, and how many of the targets each wins.
pub fn verdict_text(c: &Comparison) -> String {
    let v = &c.verdict;
    let at = match v.at_target {
        Some(role) => format!("the {role} path wins at C* = {:.2} %", 100.0 * c.coverage),
        None => format!(
            "neither path wins at C* = {:.2} % (neither is usable there, or they tie)",
            100.0 * c.coverage
        ),
    };
    format!(
        "verdict: {at}; of the {} targets (C*, {}), the optimized path wins {} and the expert \
         path {}",
        v.targets,
        c.fixed_targets
            .iter()
            .map(|t| format!("{:.0} %", 100.0 * t.coverage))
            .collect::<Vec<_>>()
            .join(", "),
        v.optimized_wins,
        v.expert_wins
    )
}

fn side_json(side: &Side, input: &Input, cycle: Option<&SideCycle>, a0: f64) -> Value {
    let at = side.at_target;
    let mut v = json!({
        "file": input.file.display().to_string(),
        "input": if input.program.is_some() { "program" } else { "path" },
        "reachable": side.reachable(),
        "overflow_ratio": side.overflow_ratio(),
        "amount_mm3": side.amount_mm3(),
        "amount_over_a0": side.amount_mm3().map(|a| a / a0),
        "amount_known_above_mm3": at.map(|t| t.below_mm3),
        "usable": at.map(|t| t.usable),
        "coverage": at.map(|t| t.metrics.coverage),
        "strokes": side.strokes,
        "segments": side.segments,
        "dots": side.dots,
        "length_mm": side.length_mm,
        "own_amount_mm3": side.own_amount_mm3,
        "own_coverage": side.own_coverage,
        "max_coverage": side.max_coverage,
        "metrics": at.map(|t| t.metrics),
        "curve": side.curve,
    });
    if let (Some(c), Value::Object(map)) = (cycle, &mut v) {
        map.insert("cycle_time_s".into(), json!(c.at_target_s));
        map.insert("cycle_time_as_written_s".into(), json!(c.as_written_s));
        map.insert("cycle_notes".into(), json!(c.notes));
    }
    v
}

pub fn comparison_json(
    product: &Product,
    c: &Comparison,
    inputs: [&Input; 2],
    cycles: Option<&[SideCycle; 2]>,
    profile: Option<&Profile>,
) -> Value {
    let a0 = c.nominal_amount_mm3;
    json!({
        "product": product.name,
        "coverage": c.coverage,
        "target": c.target,
        "nominal_amount_mm3": a0,
        "machine": profile.map(|p| p.name.clone()),
        "expert": side_json(&c.expert, inputs[0], cycles.map(|c| &c[0]), a0),
        "optimized": side_json(&c.optimized, inputs[1], cycles.map(|c| &c[1]), a0),
        "fixed_targets": c.fixed_targets,
        "verdict": c.verdict,
    })
}
