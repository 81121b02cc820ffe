//! Reading the inputs that several commands share: products, paths, machine
//! profiles, and programs wherever a path is accepted.

use anyhow::{Context, Result, bail};
use std::path::Path as FsPath;
use timplan::gcode::import::Import;
use timplan::machine::as_run::AsRun;
use timplan::machine::{Profile, read_program};
use timplan::path::Path;
use timplan::product::Product;

pub fn product(file: &FsPath) -> Result<Product> {
    Ok(Product::load(file)?)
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
    Ok(program(file, profile)?.1.path)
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
