//! A product as `product.toml` text with every region typed out
//! (`docs/cad.md`: `timplan product from-dxf` writes "a plain product file
//! … for those who want the numbers in the file"). Numbers are written in
//! Rust's shortest round-trip form, so the file reads back to the same
//! bits.

use super::{Product, Region};
use crate::geom::Point;

/// The product file of `product`, `header` lines first as comments.
pub fn product_toml(product: &Product, header: &[String]) -> String {
    let mut out = String::new();
    for line in header {
        out += &format!("# {}\n", inert(line));
    }
    out += &format!("name = {}\n\n[domain]\n", quoted(&product.name));
    let d = &product.domain;
    out += &format!(
        "width = {:?}\nheight = {:?}\ncell = {:?}\n\n",
        d.width, d.height, d.cell
    );
    let p = &product.process;
    out += &format!("[process]\ngap = {:?}\n", p.gap_mm);
    if let (Some(lo), Some(hi)) = (p.gap_min_mm, p.gap_max_mm) {
        out += &format!("gap_min = {lo:?}\ngap_max = {hi:?}\n");
    }
    out += &format!("bead_width = {:?}\n", p.bead_width_mm);
    if p.amount_factor != 1.0 {
        out += &format!("amount_factor = {:?}\n", p.amount_factor);
    }
    for region in product.cooling.iter().chain(&product.taboo) {
        out += &region_toml(region);
    }
    out
}

fn region_toml(region: &Region) -> String {
    let mut out = format!("\n[[{}]]\n", region.kind.table());
    if let Some(name) = &region.name {
        out += &format!("name = {}\n", quoted(name));
    }
    match &region.circle {
        Some(c) => {
            out += &format!(
                "circle = {{ center = {}, radius = {:?} }}\n",
                point(c.center),
                c.radius
            )
        }
        None => {
            out += &format!("outer = {}\n", ring(&region.outer));
            if !region.holes.is_empty() {
                let holes: Vec<String> = region.holes.iter().map(|h| ring(h)).collect();
                out += &format!("holes = [{}]\n", holes.join(", "));
            }
        }
    }
    if let Some(m) = region.min_coverage {
        // docs/model.md §4.5: the region's floor.
        out += &format!("min_coverage = {m:?}\n");
    }
    if region.vent {
        // docs/model.md §1, Vents: a taboo zone vents itself, a cooling
        // region through its holes.
        out += match region.kind {
            crate::product::RegionKind::Taboo => "vent = true\n",
            crate::product::RegionKind::Cooling => "vent_holes = true\n",
        };
    }
    out
}

fn point(p: Point) -> String {
    format!("[{:?}, {:?}]", p[0], p[1])
}

fn ring(points: &[Point]) -> String {
    let items: Vec<String> = points.iter().map(|&p| point(p)).collect();
    format!("[{}]", items.join(", "))
}

/// A TOML basic string (JSON's escapes are TOML's).
fn quoted(text: &str) -> String {
    serde_json::to_string(text).expect("a string serializes")
}

/// Text for a comment line: no control characters (a newline would end
/// the comment and make the rest of the text TOML).
fn inert(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}
