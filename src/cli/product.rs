//! `timplan product from-dxf DRAWING --cooling LAYER… [--taboo LAYER…]
//! --gap MM --bead-width MM [--min-coverage [WHICH=]SHARE…] -o product.toml`
//! (`docs/cad.md`, "Mapping layers to regions"): a plain product file with
//! the drawn regions typed out, checked by reading it back before it is
//! written. `--min-coverage` gives cooling regions floors
//! (`docs/model.md §4.5`) as the engineer thinks of them: all pads, the
//! pads of a layer, or one pad by its name.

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
    /// Floors (docs/model.md §4.5), each a share in (0, 1] of a cooling
    /// region that must be covered: `0.9` for every cooling region,
    /// `LAYER=0.95` for those on the layers a glob matches, `"NAME=0.95"`
    /// for the one region of that name (`TIM: LWPOLYLINE #2F`, as errors
    /// and reports name it). A name beats a layer, a layer beats the bare
    /// share: `--min-coverage 0.9 'PAD*=0.95'`.
    #[arg(long, num_args = 1.., value_name = "[WHICH=]SHARE")]
    min_coverage: Vec<String>,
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
    let mut drawn = regions_of(&drawing, &map, domain, [0, 0]).map_err(|e| match e {
        RegionError::Drawing(e) => anyhow::Error::new(e),
        RegionError::Rule(m) => anyhow::anyhow!(m),
    })?;
    let floors = floors_of(&args.min_coverage, &drawn.cooling, &drawn.cooling_layers)?;
    for (region, floor) in drawn.cooling.iter_mut().zip(floors) {
        region.min_coverage = floor;
    }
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
    if !args.min_coverage.is_empty() {
        header.push(format!(
            "Floors (min_coverage) from --min-coverage {}.",
            args.min_coverage.join(" ")
        ));
    }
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
    let floored = product
        .cooling
        .iter()
        .filter(|r| r.min_coverage.is_some())
        .count();
    eprintln!(
        "wrote {}: {} cooling regions{}, {} taboo zones, domain {} × {} mm",
        args.output.display(),
        product.cooling.len(),
        match floored {
            0 => String::new(),
            n => format!(" ({n} with a floor)"),
        },
        product.taboo.len(),
        product.domain.width,
        product.domain.height
    );
    Ok(Outcome::Ok)
}

/// How specific a `--min-coverage` entry is: a region's name beats a
/// layer, a layer beats the bare share for every region.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Rank {
    All,
    Layer,
    Name,
}

/// Each cooling region's floor from `--min-coverage` entries
/// (`[WHICH=]SHARE`), in `cooling` order; `layers` are the regions'
/// layers. Refused: a share outside (0, 1], an entry that names no cooling
/// region (a typo must not drop a floor silently), and two shares of one
/// rank for one region.
fn floors_of(
    entries: &[String],
    cooling: &[timplan::product::Region],
    layers: &[String],
) -> Result<Vec<Option<f64>>> {
    // Per region: the most specific share so far, its rank and its entry.
    let mut chosen: Vec<Option<(Rank, f64, &str)>> = vec![None; cooling.len()];
    for entry in entries {
        let (which, share_text) = match entry.rsplit_once('=') {
            Some((which, share)) => (Some(which.trim()), share.trim()),
            None => (None, entry.trim()),
        };
        let share: f64 = match share_text.parse::<f64>() {
            Ok(v) if v > 0.0 && v <= 1.0 => v,
            Ok(v) if v > 1.0 && v <= 100.0 => bail!(
                "--min-coverage {entry}: the floor is a share of the region in (0, 1], not a \
                 percentage: {} for {v} %",
                v / 100.0
            ),
            _ => bail!(
                "--min-coverage {entry}: the floor must be a share of the region in (0, 1] \
                 (0.9 for 90 %), as SHARE, LAYER=SHARE or \"REGION NAME=SHARE\""
            ),
        };
        let mut matched = 0;
        for (i, region) in cooling.iter().enumerate() {
            let rank = match which {
                None => Rank::All,
                Some(w) if region.display_name().eq_ignore_ascii_case(w) => Rank::Name,
                Some(w) if timplan::drawing::glob::layer_matches(w, &layers[i]) => Rank::Layer,
                Some(_) => continue,
            };
            matched += 1;
            match chosen[i] {
                Some((r, _, _)) if r > rank => {}
                Some((r, v, before)) if r == rank && v != share => bail!(
                    "--min-coverage {before} and {entry} both set the floor of {} ({} and {}); \
                     give it once",
                    region.display_name(),
                    v,
                    share
                ),
                _ => chosen[i] = Some((rank, share, entry.as_str())),
            }
        }
        if matched == 0 {
            let mut known: Vec<&str> = layers.iter().map(String::as_str).collect();
            known.sort_unstable();
            known.dedup();
            bail!(
                "--min-coverage {entry}: {:?} matches no cooling region's layer or name \
                 (cooling layers: {}; a region's name is as errors and reports give it, \
                 e.g. {:?})",
                which.unwrap_or_default(),
                known.join(", "),
                cooling
                    .first()
                    .map(|r| r.display_name())
                    .unwrap_or_default()
            );
        }
    }
    Ok(chosen.into_iter().map(|c| c.map(|(_, v, _)| v)).collect())
}
