//! `timplan product from-dxf DRAWING --cooling LAYER… [--taboo LAYER…]
//! --gap MM --bead-width MM -o product.toml` (`docs/cad.md`, "Mapping
//! layers to regions"): a plain product file with the drawn regions typed
//! out, checked by reading it back before it is written.

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use std::path::PathBuf;
use timplan::drawing::{Drawing, Units};
use timplan::fsio;
use timplan::product::drawing::{DEFAULT_MARGIN_MM, DrawingMap, RegionError, regions_of};
use timplan::product::{Domain, ObjectiveConfig, Process, Product, product_toml};

use super::Outcome;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: ProductCommand,
}

#[derive(Subcommand)]
enum ProductCommand {
    /// A product file from a CAD drawing's layers, the regions typed out.
    FromDxf(FromDxfArgs),
}

#[derive(clap::Args)]
struct FromDxfArgs {
    /// The drawing (DXF, ASCII or binary).
    drawing: PathBuf,
    /// Layers of the cooling surface (case-insensitive; globs such as PAD*).
    #[arg(long, num_args = 1.., required = true)]
    cooling: Vec<String>,
    /// Layers of taboo zones.
    #[arg(long, num_args = 1..)]
    taboo: Vec<String>,
    /// Layers whose regions are through-holes that let air out (docs/
    /// model.md §1, Vents): their taboo zones are vents, and so are their
    /// cooling regions' holes.
    #[arg(long, num_args = 1..)]
    vent: Vec<String>,
    /// The dispense gap (mm).
    #[arg(long)]
    gap: f64,
    /// The bead width (mm).
    #[arg(long)]
    bead_width: f64,
    /// Drawing point that becomes the domain's origin (drawing units).
    #[arg(long, num_args = 2, value_names = ["X", "Y"], allow_negative_numbers = true)]
    origin: Option<Vec<f64>>,
    /// Domain width and height (mm); default: the drawn extent grown by --margin.
    #[arg(long, num_args = 2, value_names = ["WIDTH", "HEIGHT"])]
    domain: Option<Vec<f64>>,
    /// Cell edge (mm), with --domain; default max(width, height)/50.
    #[arg(long, requires = "domain")]
    cell: Option<f64>,
    /// Growth of the drawn extent into the domain (mm).
    #[arg(long, default_value_t = DEFAULT_MARGIN_MM)]
    margin: f64,
    /// The drawing's units, over $INSUNITS: mm, cm, m, um, inch.
    #[arg(long)]
    units: Option<String>,
    /// The product's name (default: the drawing's file name).
    #[arg(long)]
    name: Option<String>,
    /// The product file to write.
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: PathBuf,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
}

pub fn run(args: Args) -> Result<Outcome> {
    match args.command {
        ProductCommand::FromDxf(a) => from_dxf(a),
    }
}

fn from_dxf(args: FromDxfArgs) -> Result<Outcome> {
    for (flag, v) in [("--gap", args.gap), ("--bead-width", args.bead_width)] {
        if !(v > 0.0 && v.is_finite()) {
            bail!("{flag} must be > 0 mm, found {v}");
        }
    }
    if args.margin.is_nan() || args.margin < 0.0 {
        bail!("--margin must be ≥ 0 mm, found {}", args.margin);
    }
    let units = match &args.units {
        None => None,
        Some(name) => Some(Units::from_name(name).with_context(|| {
            format!("--units {name} is not a unit; accepted: {}", Units::NAMES)
        })?),
    };
    let domain = match &args.domain {
        None => None,
        Some(wh) => {
            let (width, height) = (wh[0], wh[1]);
            if !(width > 0.0 && height > 0.0) {
                bail!("--domain needs a positive width and height, found {width} {height}");
            }
            Some(Domain {
                width,
                height,
                cell: args.cell.unwrap_or(width.max(height) / 50.0),
            })
        }
    };
    let drawing = Drawing::load(&args.drawing, units)?;
    let map = DrawingMap {
        cooling: args.cooling.clone(),
        taboo: args.taboo.clone(),
        vent: args.vent.clone(),
        origin: args.origin.as_ref().map(|o| [o[0], o[1]]),
        margin_mm: args.margin,
    };
    let drawn = regions_of(&drawing, &map, domain, [0, 0]).map_err(|e| match e {
        RegionError::Drawing(e) => anyhow::Error::new(e),
        RegionError::Rule(m) => anyhow::anyhow!(m),
    })?;
    let name = args.name.clone().unwrap_or_else(|| {
        args.drawing
            .file_stem()
            .map_or("product".into(), |s| s.to_string_lossy().into_owned())
    });
    let product = Product {
        name,
        domain: drawn.domain,
        process: Process {
            gap_mm: args.gap,
            gap_min_mm: None,
            gap_max_mm: None,
            bead_width_mm: args.bead_width,
            amount_factor: 1.0,
        },
        cooling: drawn.cooling,
        taboo: drawn.taboo,
        objective: ObjectiveConfig::default(),
        splits: Vec::new(),
    };
    let mut header = vec![format!(
        "Written by `timplan product from-dxf` from {} ({}; cooling layers {}, taboo layers {}).",
        args.drawing.display(),
        drawing.units.name(),
        args.cooling.join(", "),
        if args.taboo.is_empty() {
            "none".into()
        } else {
            args.taboo.join(", ")
        }
    )];
    header.extend(drawn.notes.iter().map(|n| format!("note: {n}")));
    let text = product_toml(&product, &header);
    // The file must read back as a valid product before it is written.
    let out_name = args.output.display().to_string();
    let (_, notes) = Product::from_toml_str_with_notes(&text, &out_name)
        .context("the drawn regions do not make a valid product")?;
    for note in drawn.notes.iter().chain(&notes) {
        eprintln!("note: {note}");
    }
    fsio::ensure_not_input(&args.output, &[args.drawing.as_path()])?;
    fsio::write_atomic(&args.output, text.as_bytes(), args.force)
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!(
        "wrote {}: {} cooling regions, {} taboo zones, domain {} × {} mm",
        args.output.display(),
        product.cooling.len(),
        product.taboo.len(),
        product.domain.width,
        product.domain.height
    );
    Ok(Outcome::Ok)
}
