//! Reading the inputs that several commands share: products, paths, machine
//! profiles, and programs wherever a path is accepted.

use anyhow::{Context, Result, bail};
use std::path::Path as FsPath;
use timplan::gcode::import::{Import, import_program};
use timplan::machine::Profile;
use timplan::path::Path;
use timplan::product::Product;

/// Reads a product; what its loading assumed or adjusted (`spec/cad.md`:
/// units, clipped taboo zones, ignored drawing entities) goes to stderr.
pub fn product(file: &FsPath) -> Result<Product> {
    let (product, notes) = Product::load_with_notes(file)?;
    for note in notes {
        eprintln!("{}: note: {note}", file.display());
    }
    Ok(product)
}

pub fn path(file: &FsPath) -> Result<Path> {
    Ok(Path::load(file)?)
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
    Ok(program(file, profile)?
        .path
        .map_points(|p| profile.to_product(p)))
}

/// Reads a program under `profile`: canonical moves and what they lay, in
/// machine coordinates.
pub fn program(file: &FsPath, profile: &Profile) -> Result<Import> {
    let bytes = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    let options = timplan::machine::read_options(profile)
        .map_err(|e| anyhow::anyhow!("{}: {e}", profile.source.display()))?;
    import_program(&bytes, &options).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))
}
