//! `timplan import PROGRAM --machine PROFILE [-o path.json] [--force]`: a
//! program back to a path (`spec/programs.md`, Import): strokes in product
//! coordinates, the program's own amount per segment and its dots.

use super::{Outcome, inputs};
use anyhow::{Context, Result};
use std::path::PathBuf;
use timplan::fsio;

#[derive(clap::Args)]
pub struct Args {
    /// The program (.ngc, .nc, .gcode, …).
    program: PathBuf,
    /// Machine profile the program was written for.
    #[arg(long)]
    machine: String,
    /// Write the path here (default: print it).
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
}

pub fn run(args: Args) -> Result<Outcome> {
    let profile = inputs::profile(&args.machine)?;
    let (import, as_run) = inputs::program(&args.program, &profile)?;
    let path = as_run.path;
    let s = &import.summary;
    eprintln!(
        "{}: {} strokes, {} segments, {:.3} mm, {} dots; bead {:.3} mm³ + dwells {:.3} mm³",
        args.program.display(),
        path.strokes.len(),
        path.segment_count(),
        path.length_mm(),
        path.dots.len(),
        as_run.bead_mm3,
        as_run.dots_mm3
    );
    if !s.ignored.is_empty() {
        let words: Vec<String> = s.ignored.iter().map(|(w, n)| format!("{w} ×{n}")).collect();
        eprintln!("  accepted and ignored: {}", words.join(", "));
    }
    // Notices (a mid-program G20) and warnings (a dispensing G0), the
    // first few of each with a count of the rest.
    for (what, list) in [("notice", &s.notices), ("warning", &s.warnings)] {
        for line in list.iter().take(10) {
            eprintln!("  {what}: {line}");
        }
        if list.len() > 10 {
            eprintln!("  … and {} more {what}s", list.len() - 10);
        }
    }
    let json = serde_json::to_string_pretty(&path.to_json_value())? + "\n";
    match &args.output {
        Some(out) => {
            fsio::ensure_not_input(out, &[args.program.as_path()])?;
            fsio::write_atomic(out, json.as_bytes(), args.force)
                .with_context(|| format!("writing {}", out.display()))?;
            eprintln!("wrote {}", out.display());
        }
        None => print!("{json}"),
    }
    Ok(Outcome::Ok)
}
