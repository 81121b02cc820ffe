//! `timplan import PROGRAM --machine PROFILE [-o path.json] [--force]`: a
//! program back to a path (`docs/programs.md`, Import): strokes in product
//! coordinates, the program's own amount per segment and its dots.
//!
//! `timplan import DRAWING.dxf --layer PATH [--dots LAYER --dot-volume MM3]
//! [--order drawing|nearest]`: an expert path drawn in CAD (`docs/cad.md`,
//! "Expert paths from a drawing").

use super::{Outcome, inputs};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use timplan::drawing::{Drawing, ExpertLayers, StrokeOrder, Units, expert_path};
use timplan::fsio;
use timplan::path::Path;

#[derive(clap::Args)]
pub struct Args {
    /// The program (.ngc, .nc, .gcode, …), or a drawing (.dxf).
    program: PathBuf,
    /// Machine profile the program was written for.
    #[arg(long)]
    machine: Option<String>,
    /// Drawing: the layers whose polylines, lines and arcs are the strokes.
    #[arg(long, num_args = 1..)]
    layer: Vec<String>,
    /// Drawing: the layers whose points (or circles' centres) are dots.
    #[arg(long, num_args = 1..)]
    dots: Vec<String>,
    /// Drawing: the volume of each dot (mm³).
    #[arg(long)]
    dot_volume: Option<f64>,
    /// Drawing: stroke order, `drawing` (as drawn) or `nearest` (nearest-next from --start).
    #[arg(long, default_value = "drawing")]
    order: String,
    /// Drawing: where `--order nearest` starts (product mm).
    #[arg(long, num_args = 2, value_names = ["X", "Y"], allow_negative_numbers = true)]
    start: Option<Vec<f64>>,
    /// Drawing: the drawing point that is the product's origin (drawing units).
    #[arg(long, num_args = 2, value_names = ["X", "Y"], allow_negative_numbers = true)]
    origin: Option<Vec<f64>>,
    /// Drawing: units over $INSUNITS (mm, cm, m, um, inch).
    #[arg(long)]
    units: Option<String>,
    /// The amount to lay (mm³); default: the product's.
    #[arg(long)]
    amount: Option<f64>,
    /// Write the path here (default: print it).
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
}

fn is_drawing(file: &std::path::Path) -> bool {
    file.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dxf"))
}

/// The expert path of a drawing's layers.
fn drawn_path(args: &Args) -> Result<Path> {
    if args.layer.is_empty() && args.dots.is_empty() {
        bail!(
            "{}: say which layers hold the path: --layer LAYER (strokes) and/or --dots LAYER \
             --dot-volume MM3",
            args.program.display()
        );
    }
    let units = match &args.units {
        None => None,
        Some(name) => Some(Units::from_name(name).with_context(|| {
            format!("--units {name} is not a unit; accepted: {}", Units::NAMES)
        })?),
    };
    let order = match args.order.as_str() {
        "drawing" => StrokeOrder::Drawing,
        "nearest" => {
            let s = args.start.as_deref().unwrap_or(&[0.0, 0.0]);
            StrokeOrder::Nearest {
                start: [s[0], s[1]],
            }
        }
        other => bail!("--order {other} is not an order; accepted: drawing, nearest"),
    };
    if let Some(v) = args.dot_volume
        && !(v > 0.0 && v.is_finite())
    {
        bail!("--dot-volume must be > 0 mm³, found {v}");
    }
    let drawing = Drawing::load(&args.program, units)?;
    if drawing.units_assumed {
        eprintln!(
            "note: {}: the drawing gives no units ($INSUNITS): assumed mm (--units to say otherwise)",
            drawing.file
        );
    }
    let layers = ExpertLayers {
        strokes: args.layer.clone(),
        dots: args.dots.clone(),
        dot_volume_mm3: args.dot_volume,
        order,
        origin: args.origin.as_deref().map_or([0.0, 0.0], |o| [o[0], o[1]]),
    };
    let mut path = expert_path(&drawing, &layers)?;
    if let Some(a) = args.amount {
        if !(a > 0.0 && a.is_finite()) {
            bail!("--amount must be > 0 mm³, found {a}");
        }
        path.amount_mm3 = Some(a);
    }
    Ok(path)
}

pub fn run(args: Args) -> Result<Outcome> {
    if is_drawing(&args.program) {
        let path = drawn_path(&args)?;
        eprintln!(
            "{}: {} strokes, {} segments, {:.3} mm, {} dots",
            args.program.display(),
            path.strokes.len(),
            path.segment_count(),
            path.length_mm(),
            path.dots.len()
        );
        return write_path(&args, &path);
    }
    let Some(machine) = &args.machine else {
        bail!(
            "{}: reading a program needs the machine it was written for: add --machine PROFILE \
             (a drawing must end in .dxf)",
            args.program.display()
        );
    };
    let profile = inputs::profile(machine)?;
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
    write_path(&args, &path)
}

fn write_path(args: &Args, path: &Path) -> Result<Outcome> {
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
