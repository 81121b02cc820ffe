//! `timplan export PRODUCT PATH --machine M [-o FILE] [--force]
//! [--round-corners] [--json]` and `timplan check PRODUCT PATH_OR_PROGRAM
//! --machine M [--json]` (`docs/programs.md`): the program is written only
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
    /// The names of the checks that failed.
    pub failed: Vec<&'static str>,
    /// Why no program is written although the machine's checks passed.
    pub refusal: Option<String>,
}

impl Checked {
    /// A program may be written.
    pub fn passed(&self) -> bool {
        self.passed
    }

    pub fn program(&self) -> Option<&str> {
        self.program.as_deref()
    }

    /// What stopped the program, in a few words: the failed checks, or the
    /// refusal.
    pub fn stopped_by(&self) -> String {
        if !self.failed.is_empty() {
            format!("failed {}", self.failed.join(", "))
        } else if self.refusal.is_some() {
            "not converged as the machine runs it".into()
        } else {
            String::new()
        }
    }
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
    let options = ExportOptions {
        round_corners,
        ..ExportOptions::default()
    };
    export_converged_with(product, path, profile, options, allow_unconverged)
}

/// [`export_converged`] with every export option given.
pub fn export_converged_with(
    product: &Product,
    path: &Path,
    profile: &Profile,
    options: ExportOptions,
    allow_unconverged: bool,
) -> Result<Checked> {
    let checked = export_path(product, path, profile, options.clone())?;
    if checked.eval.metrics.converged {
        return Ok(checked);
    }
    if allow_unconverged {
        let mut options = options;
        options.notes.push(UNCONVERGED_NOTE.into());
        return export_path(product, path, profile, options);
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
    options: ExportOptions,
) -> Result<Checked> {
    let model = Model::new(product, ModelOptions::default());
    let amount = path.amount_mm3.unwrap_or(model.default_amount_mm3);
    let out = export(product, path, amount, profile, &options)?;
    let mut ws = model.workspace();
    let eval = model.evaluate(&out.run_path, &mut ws)?;
    Ok(Checked {
        report_text: out.report.to_string(),
        report_json: out.report.to_json(),
        passed: out.report.passed() && out.program.is_some(),
        failed: out.report.failed().map(|c| c.name).collect(),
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
            failed: report
                .checks
                .iter()
                .filter(|c| !c.passed)
                .map(|c| c.name)
                .collect(),
            program: None,
            eval,
            refusal: None,
        }
    } else {
        let path = inputs::path(&args.path)?;
        let options = ExportOptions {
            round_corners: args.round_corners,
            ..ExportOptions::default()
        };
        export_path(&product, &path, &profile, options)?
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
    path.with_extension(profile.program_extension())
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
