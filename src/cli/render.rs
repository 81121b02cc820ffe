//! `timplan render PRODUCT [PATH] -o FILE.svg`: the pictures an engineer
//! looks at: target areas, path, initial deposit, the compressed coverage
//! at each checkpoint with its voids, the cooling cells left dry per
//! region, and the key metrics.

use super::model_choice::ModelChoice;
use super::{Outcome, inputs, picture};
use anyhow::{Context, Result};
use std::path::PathBuf;
use timplan::fsio;
use timplan::model::Model;
use timplan::product::RegionMasks;
use timplan::report;

#[derive(clap::Args)]
pub struct Args {
    /// The product file (product.toml).
    product: PathBuf,
    /// A path (path.json), or a program with --machine; without it only the
    /// target areas are drawn.
    path: Option<PathBuf>,
    /// Machine profile to read a program with (a file, or a name in machines/).
    #[arg(long)]
    machine: Option<String>,
    /// The SVG file to write.
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: PathBuf,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
    /// The squeeze model: the heuristic, or the Hele-Shaw cross-check.
    #[arg(long, value_enum, default_value_t)]
    model: ModelChoice,
}

pub fn run(args: Args) -> Result<Outcome> {
    let product = inputs::product(&args.product)?;
    let profile = args.machine.as_deref().map(inputs::profile).transpose()?;
    let path = args
        .path
        .as_deref()
        .map(|p| inputs::path_or_program(p, profile.as_ref()))
        .transpose()?;
    let mut inputs_given = vec![args.product.as_path()];
    inputs_given.extend(args.path.as_deref());
    fsio::ensure_can_write(&args.output, &inputs_given, args.force)?;
    let model = Model::new(&product, args.model.options());
    let mut ws = model.workspace();
    let svg = match &path {
        Some(path) => {
            let eval = model.evaluate(path, &mut ws)?;
            let mut scene = picture::scene(&product, &model, Some((path, &ws, &eval)));
            scene.regions = picture::region_cover(&RegionMasks::new(&product), &ws);
            report::render_svg(&scene)?
        }
        None => report::render_svg(&picture::scene(&product, &model, None))?,
    };
    fsio::write_atomic(&args.output, svg.as_bytes(), args.force)
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!("wrote {}", args.output.display());
    Ok(Outcome::Ok)
}
