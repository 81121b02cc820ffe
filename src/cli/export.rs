//! `timplan export PRODUCT PATH --machine M [-o FILE] [--force]
//! [--round-corners] [--json]` and `timplan check PRODUCT PATH_OR_PROGRAM
//! --machine M [--json]` (`spec/programs.md`): the program is written only
//! when every check passes; `check` prints the same report and writes
//! nothing.

use super::evaluate::evaluation_json;
use super::{Outcome, inputs};
use anyhow::{Context, Result};
use std::path::PathBuf;
use timplan::fsio;
use timplan::machine::{ExportOptions, Profile, check_program, export, write_program};
use timplan::model::{Evaluation, Model, ModelOptions};
use timplan::path::Path;
use timplan::product::Product;

#[derive(clap::Args)]
pub struct ExportArgs {
    /// The product file (product.toml).
    product: PathBuf,
    /// The path (path.json).
    path: PathBuf,
    /// Machine profile: a file, or a name in machines/ (e.g. linuxcnc-gantry).
    #[arg(long)]
    machine: String,
    /// The program file (default: beside the path, with the template's extension).
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: Option<PathBuf>,
    /// Replace an existing program file.
    #[arg(long)]
    force: bool,
    /// Replace corners the machine would take too slowly by tangent arcs.
    #[arg(long)]
    round_corners: bool,
    /// Write the program even when the model calls the path not converged
    /// (the program's header says so).
    #[arg(long)]
    allow_unconverged: bool,
    /// Print one JSON object (the checks, the model's metrics, the program written) instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct CheckArgs {
    /// The product file (product.toml).
    product: PathBuf,
    /// A path (path.json) or a program for the machine.
    path: PathBuf,
    /// Machine profile: a file, or a name in machines/.
    #[arg(long)]
    machine: String,
    /// Judge the path with rounded corners, as `export --round-corners` would.
    #[arg(long)]
    round_corners: bool,
    /// Print one JSON object (the checks and the model's metrics) instead of text.
    #[arg(long)]
    json: bool,
}

/// What export and check print: the machine report and the model's metrics
/// of the path as the machine will run it.
pub struct Checked {
    report_text: String,
    report_json: serde_json::Value,
    passed: bool,
    program: Option<String>,
    eval: Evaluation,
    /// Why no program is written although the machine's checks passed.
    refusal: Option<String>,
}

/// The program's header note when `--allow-unconverged` wrote it.
const UNCONVERGED_NOTE: &str =
    "written with --allow-unconverged: the model calls this path NOT CONVERGED";

/// Exports as `export_path` does, and refuses a path the model calls not
/// converged unless `allow_unconverged` (then the program's header says so).
pub fn export_converged(
    product: &Product,
    path: &Path,
    profile: &Profile,
    round_corners: bool,
    allow_unconverged: bool,
) -> Result<Checked> {
    let checked = export_path(product, path, profile, round_corners, Vec::new())?;
    if checked.eval.metrics.converged {
        return Ok(checked);
    }
    if allow_unconverged {
        return export_path(
            product,
            path,
            profile,
            round_corners,
            vec![UNCONVERGED_NOTE.into()],
        );
    }
    Ok(Checked {
        passed: false,
        refusal: Some(
            "the model calls this path NOT CONVERGED (as the machine runs it); \
             pass --allow-unconverged to write its program anyway"
                .into(),
        ),
        ..checked
    })
}

/// Runs the export pipeline on a path and evaluates what the machine runs.
fn export_path(
    product: &Product,
    path: &Path,
    profile: &Profile,
    round_corners: bool,
    notes: Vec<String>,
) -> Result<Checked> {
    let model = Model::new(product, ModelOptions::default());
    let amount = path.amount_mm3.unwrap_or(model.default_amount_mm3);
    let options = ExportOptions {
        round_corners,
        notes,
        corruption: None,
    };
    let out = export(product, path, amount, profile, &options)?;
    let mut ws = model.workspace();
    let eval = model.evaluate(&out.run_path, &mut ws)?;
    Ok(Checked {
        report_text: out.report.to_string(),
        report_json: out.report.to_json(),
        passed: out.report.passed() && out.program.is_some(),
        program: out.program,
        eval,
        refusal: None,
    })
}

fn print(checked: &Checked, json: bool, written: Option<&PathBuf>) -> Result<()> {
    if json {
        let mut v = serde_json::json!({
            "report": checked.report_json,
            "passed": checked.passed,
            "model_as_run": evaluation_json(&checked.eval),
        });
        if let Some(file) = written {
            v["program"] = serde_json::Value::from(file.display().to_string());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", checked.report_text);
        println!();
        print!(
            "{}",
            super::evaluate::evaluation_text("model, as the machine runs it", &checked.eval)
        );
        if let Some(file) = written {
            println!("wrote {}", file.display());
        }
    }
    Ok(())
}

pub fn run_export(args: ExportArgs) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let path = inputs::path(&args.path)?;
    let profile = inputs::profile(&args.machine)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.path, &profile));
    fsio::ensure_not_input(
        &output,
        &[
            args.product.as_path(),
            args.path.as_path(),
            profile.source.as_path(),
        ],
    )?;
    if !args.force && output.exists() {
        anyhow::bail!(
            "{}: already exists (pass --force to replace it)",
            output.display()
        );
    }
    let checked = export_converged(
        &product,
        &path,
        &profile,
        args.round_corners,
        args.allow_unconverged,
    )?;
    let written = match (&checked.program, checked.passed) {
        (Some(text), true) => {
            write_program(&output, text, args.force)
                .with_context(|| format!("writing {}", output.display()))?;
            Some(output)
        }
        _ => None,
    };
    print(&checked, args.json, written.as_ref())?;
    if written.is_none() {
        match &checked.refusal {
            Some(why) => eprintln!("timplan: the program was not written: {why}"),
            None => {
                eprintln!("timplan: the program was not written: a check failed (see the report)")
            }
        }
        return Ok(Outcome::Refused);
    }
    Ok(Outcome::Ok)
}

pub fn run_check(args: CheckArgs) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let profile = inputs::profile(&args.machine)?;
    let checked = if inputs::is_program(&args.path) {
        let text = std::fs::read_to_string(&args.path)
            .with_context(|| format!("reading {}", args.path.display()))?;
        let (report, path) = check_program(&product, &text, &profile)
            .map_err(|e| anyhow::anyhow!("{}: {e}", args.path.display()))?;
        let model = Model::new(&product, ModelOptions::default());
        let mut ws = model.workspace();
        let eval = model.evaluate(&path, &mut ws)?;
        let mut report_json = serde_json::to_value(&report)?;
        report_json["passed"] = report.passed().into();
        Checked {
            report_text: report.to_string(),
            report_json,
            passed: report.passed(),
            program: None,
            eval,
            refusal: None,
        }
    } else {
        let path = inputs::path(&args.path)?;
        export_path(&product, &path, &profile, args.round_corners, Vec::new())?
    };
    print(&checked, args.json, None)?;
    Ok(if checked.passed {
        Outcome::Ok
    } else {
        Outcome::Refused
    })
}

/// `path.json` → `path.ngc` (the template's extension) beside it.
fn default_output(path: &std::path::Path, profile: &Profile) -> PathBuf {
    let ext = profile
        .template
        .path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("nc");
    path.with_extension(ext)
}

/// `optimize --machine`: exports the best path into the result folder the
/// same way `export` does (written only when every check passes; corners
/// rounded when that is what makes it pass). Returns the program's file, or
/// `None` when a check refused it (the report is printed either way).
pub fn export_into(
    product: &Product,
    path: &Path,
    profile: &Profile,
    dir: &std::path::Path,
    quiet: bool,
    allow_unconverged: bool,
) -> Result<Option<PathBuf>> {
    let mut checked = export_converged(product, path, profile, false, allow_unconverged)?;
    if !checked.passed && checked.refusal.is_none() {
        // With corners rounded where they can be. Its report is the one to
        // show even when it fails too: it says why a corner could not be
        // rounded, where the sharp one would only say "--round-corners may help".
        checked = export_converged(product, path, profile, true, allow_unconverged)?;
    }
    let ext = profile
        .template
        .path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("nc");
    let file = dir.join(format!("best.{ext}"));
    let written = match (&checked.program, checked.passed) {
        (Some(text), true) => {
            write_program(&file, text, true)
                .with_context(|| format!("writing {}", file.display()))?;
            Some(file)
        }
        _ => None,
    };
    if !quiet {
        eprintln!("{}", checked.report_text);
    }
    if let (None, Some(why)) = (&written, &checked.refusal) {
        eprintln!("timplan: {why}");
    }
    Ok(written)
}

/// Extensions of the shipped templates: the program files `optimize
/// --machine` may have written into a result folder (`best.<ext>`).
pub const PROGRAM_EXTENSIONS: [&str; 3] = ["ngc", "nc", "gcode"];

/// `optimize --force`: removes the programs an earlier run wrote into
/// `dir`, so that no stale program is left beside new results.
pub fn remove_old_programs(dir: &std::path::Path) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for ext in PROGRAM_EXTENSIONS {
        let file = dir.join(format!("best.{ext}"));
        if file.is_file() {
            std::fs::remove_file(&file).with_context(|| format!("removing {}", file.display()))?;
            removed.push(file);
        }
    }
    Ok(removed)
}
