//! Reading the inputs that several commands share: products, paths, machine
//! profiles, and programs wherever a path is accepted.

use anyhow::{Context, Result, bail};
use std::path::Path as FsPath;
use timplan::gcode::import::Import;
use timplan::machine::as_run::AsRun;
use timplan::machine::{Profile, read_program};
use timplan::path::Path;
use timplan::product::Product;

/// The product and the path that `evaluate`, `bench` and `crosscheck`
/// read: a path.json, or a program read under `--machine`.
#[derive(clap::Args)]
pub struct ProductPath {
    /// The product file (product.toml).
    pub product: std::path::PathBuf,
    /// The path (path.json), or a program with --machine.
    pub path: std::path::PathBuf,
    /// Machine profile to read a program with (a file, or a name in machines/).
    #[arg(long)]
    pub machine: Option<String>,
}

impl ProductPath {
    /// The product and the path, in product coordinates.
    pub fn load(&self) -> Result<(Product, Path)> {
        let product = product(&self.product)?;
        let profile = self.machine.as_deref().map(profile).transpose()?;
        let path = path_or_program(&self.path, profile.as_ref())?;
        Ok((product, path))
    }
}

/// Prints the product's warnings (`model::warnings`) on stderr.
pub fn print_warnings(file: &FsPath, model: &timplan::model::Model) {
    for warning in model.warnings() {
        eprintln!("timplan: warning: {}: {warning}", file.display());
    }
}

/// Reads a product; what its loading assumed or adjusted (`docs/cad.md`:
/// units, clipped taboo zones, ignored drawing entities) goes to stderr.
pub fn product(file: &FsPath) -> Result<Product> {
    let (product, notes) = Product::load_with_notes(file)?;
    for note in notes {
        eprintln!("{}: note: {note}", file.display());
    }
    Ok(product)
}

/// A path from `path.json`. A program here is said to be one, with what
/// to do instead, not read as broken JSON.
pub fn path(file: &FsPath) -> Result<Path> {
    if is_program(file) {
        bail!(
            "{}: this is a program, not a path.json (only files ending in .json are read as \
             paths); read it back into a path with `timplan import {} --machine M -o path.json`, \
             or check it as it stands with `timplan check PRODUCT {} --machine M`",
            file.display(),
            file.display(),
            file.display()
        );
    }
    lays_something(file, Path::load(file)?)
}

/// Refuses a path that lays nothing (`docs/model.md §2`): it is bad input,
/// not a perfect or a terrible score.
fn lays_something(file: &FsPath, path: Path) -> Result<Path> {
    if path.lays_nothing() {
        bail!(
            "{}: the path lays nothing: its strokes have zero total length ({} stroke(s), {} \
             point(s)) and it has no dots; give at least one stroke with two distinct points, \
             or a dot",
            file.display(),
            path.strokes.len(),
            path.strokes.iter().map(Vec::len).sum::<usize>()
        );
    }
    Ok(path)
}

pub fn profile(arg: &str) -> Result<Profile> {
    Ok(Profile::load_arg(arg)?)
}

/// A file is read as a program unless it is `.json`.
pub fn is_program(file: &FsPath) -> bool {
    !file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// A path from `path.json`, or from a program read under the machine
/// profile (then in product coordinates: the fixture transform undone).
pub fn path_or_program(file: &FsPath, machine: Option<&Profile>) -> Result<Path> {
    if !is_program(file) {
        return path(file);
    }
    let Some(profile) = machine else {
        bail!(
            "{}: reading a program needs the machine it was written for: add --machine PROFILE \
             (a profile file, or a name in machines/ such as linuxcnc-gantry); a path must end in .json",
            file.display()
        );
    };
    let path = program(file, profile)?.1.path;
    lays_something(file, path)
}

/// Reads a program under `profile`: its canonical moves, and the as-run
/// path they lay (product coordinates; one piece per move, since no
/// product names a cell here).
pub fn program(file: &FsPath, profile: &Profile) -> Result<(Import, AsRun)> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    read_program(&text, profile, f64::INFINITY)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))
}
