//! `timplan bench-product [PRODUCT] [--outline-vertices N] [--json]`: the
//! time to load a product and build its masks (`docs/cad.md`: a
//! 100 000-vertex outline loads in under 1 s). Without PRODUCT, a wavy
//! cooling outline of N vertices (with a hole and four screw zones) is
//! typed out as product.toml text and loaded from it.

use super::Outcome;
use anyhow::{Result, bail};
use std::path::PathBuf;
use std::time::Instant;
use timplan::product::{Masks, Product};

#[derive(clap::Args)]
pub struct Args {
    /// A product file; default: the synthetic outline.
    product: Option<PathBuf>,
    /// Vertices of the synthetic outline.
    #[arg(long, default_value_t = 100_000)]
    outline_vertices: usize,
    /// Print one JSON object (seconds to load and to build the masks) instead of text.
    #[arg(long)]
    json: bool,
}

/// A 60 × 60 mm product whose cooling outline is a wavy ring of `n`
/// vertices around (30, 30) (radius 20 ± 1 mm, 37 waves), with a square
/// hole and four screw circles in the corners.
pub fn synthetic_product(n: usize) -> String {
    let mut text = String::from(
        "name = \"synthetic outline\"\n[domain]\nwidth = 60.0\nheight = 60.0\n\
         [process]\ngap = 0.4\nbead_width = 2.0\n[[cooling]]\nname = \"wavy pad\"\nouter = [",
    );
    for k in 0..n {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let r = 20.0 + (37.0 * a).sin();
        if k > 0 {
            text += ", ";
        }
        text += &format!("[{:?}, {:?}]", 30.0 + r * a.cos(), 30.0 + r * a.sin());
    }
    text += "]\nholes = [[[26, 26], [34, 26], [34, 34], [26, 34]]]\n";
    for (x, y) in [(4, 4), (56, 4), (4, 56), (56, 56)] {
        text += &format!("[[taboo]]\ncircle = {{ center = [{x}, {y}], radius = 3 }}\n");
    }
    text
}

pub fn run(args: Args) -> Result<Outcome> {
    let (text, file) = match &args.product {
        Some(p) => (std::fs::read_to_string(p)?, p.display().to_string()),
        None => {
            if args.outline_vertices < 3 {
                bail!("--outline-vertices must be at least 3");
            }
            (
                synthetic_product(args.outline_vertices),
                "synthetic.toml".into(),
            )
        }
    };
    let start = Instant::now();
    let product = Product::from_toml_str(&text, &file)?;
    let load_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let masks = Masks::new(&product);
    let masks_s = start.elapsed().as_secs_f64();
    let vertices: usize = product
        .cooling
        .iter()
        .chain(&product.taboo)
        .map(|r| r.outer.len() + r.holes.iter().map(Vec::len).sum::<usize>())
        .sum();
    let cells = masks.grid.len();
    if args.json {
        println!(
            "{}",
            serde_json::json!({"vertices": vertices, "cells": cells, "load_seconds": load_s, "masks_seconds": masks_s, "total_seconds": load_s + masks_s})
        );
    } else {
        println!(
            "{}: {vertices} vertices, {cells} cells: loaded and checked in {load_s:.3} s, \
             masks in {masks_s:.3} s, {:.3} s in all",
            product.name,
            load_s + masks_s
        );
    }
    Ok(Outcome::Ok)
}
