//! The panel "Left dry": each cooling region's cells that the squeezed
//! material has not reached at the widest checkpoint, where coverage is
//! read (`docs/model.md §5`, `docs/cad.md` "Reporting"), over the faded
//! target areas, each region labelled with its name and coverage, so that
//! an engineer sees which pad is short and where.

use super::frame::{Frame, cell_layer, label, outline_layer};
use super::panels::{background, domain_edge, target_colour};
use super::scene::Scene;
use super::style::{COOLING_EDGE, DRY, INK, Rgb, TABOO_EDGE, percent, text_width_px};
use crate::product::RegionCoverage;
use svg::node::element::Group;

/// How far the target areas fade towards white, so that the dry cells are
/// what the eye finds first.
const FADE: f64 = 0.7;
/// Font size of the region labels, px.
pub const LABEL_FONT_PX: f64 = 10.0;
/// Space kept between a label and the plot's edge, px.
const EDGE_PX: f64 = 2.0;

/// The panel's note: how many cells are dry, in how many regions.
pub fn note(regions: &[RegionCoverage]) -> String {
    let cells: usize = regions.iter().map(|r| r.uncovered_cells.len()).sum();
    let short = regions
        .iter()
        .filter(|r| !r.uncovered_cells.is_empty())
        .count();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    match cells {
        0 => "no cooling cell left dry".into(),
        n => format!(
            "{} dry in {short} of {}",
            plural(n, "cell"),
            plural(regions.len(), "region")
        ),
    }
}

/// The plot: faded target areas, the dry cells of every region, and the
/// region outlines (drawn in mm inside the frame).
pub fn plot(scene: &Scene, frame: &Frame) -> Group {
    let mut dry = vec![false; scene.cells()];
    for r in &scene.regions {
        for &c in &r.uncovered_cells {
            dry[c] = true;
        }
    }
    let layer = cell_layer(scene.grid, |c| {
        if dry[c] {
            return Some(DRY);
        }
        let faded = target_colour(scene.cool[c], scene.tab[c]).towards(Rgb::WHITE, FADE);
        (faded != Rgb::WHITE).then_some(faded)
    });
    let mut g = Group::new().add(background(scene)).add(layer);
    if let Some(edge) = domain_edge(scene, frame) {
        g = g.add(edge);
    }
    let w = 1.2 * frame.mm_per_px();
    g.add(outline_layer(scene.cooling_regions, COOLING_EDGE, w))
        .add(outline_layer(scene.taboo_regions, TABOO_EDGE, w))
}

/// `text` cut to at most `width_px` at `size_px`, an ellipsis marking the cut.
fn fitted(text: &str, width_px: f64, size_px: f64) -> String {
    if text_width_px(text, size_px) <= width_px {
        return text.to_string();
    }
    let keep = ((width_px / (size_px * 0.58)).floor() as usize).saturating_sub(1);
    let mut cut: String = text.chars().take(keep).collect();
    cut.push('…');
    cut
}

/// One label per cooling region, "name 87.5 %", in page px: above the
/// region's bounding box at its left edge (inside the box's top when that
/// would leave the plot), kept within the plot, and moved down past the
/// labels already placed so that none covers another.
pub fn labels(scene: &Scene, frame: &Frame) -> Group {
    let size = LABEL_FONT_PX;
    let line = size + 2.0;
    let (left, right) = (frame.left_px + EDGE_PX, frame.right_px() - EDGE_PX);
    let (top, bottom) = (frame.top_px + size, frame.bottom_px() - EDGE_PX);
    let mut placed: Vec<[f64; 4]> = Vec::new();
    let mut g = Group::new()
        .set("class", "region-labels")
        .set("fill", INK.hex())
        .set("stroke", "#ffffff")
        .set("stroke-width", 3)
        .set("stroke-linejoin", "round")
        .set("paint-order", "stroke");
    for (region, cover) in scene.cooling_regions.iter().zip(&scene.regions) {
        let text = fitted(
            &format!("{} {}", cover.name, percent(cover.coverage)),
            right - left,
            size,
        );
        let w = text_width_px(&text, size);
        let [x0, _, _, y1] = region.bounds();
        let [bx, by] = frame.page_px([x0, y1]);
        let x = bx.clamp(left, (right - w).max(left));
        let mut y = if by - 3.0 - size >= frame.top_px {
            by - 3.0
        } else {
            by + size + 1.0
        };
        y = y.clamp(top, bottom);
        let overlaps = |y: f64, placed: &[[f64; 4]]| {
            placed
                .iter()
                .any(|b| x < b[2] && b[0] < x + w && y - size < b[3] && b[1] < y)
        };
        while overlaps(y, &placed) && y + line <= bottom {
            y += line;
        }
        placed.push([x, y - size, x + w, y]);
        g = g.add(label(x, y, &text, size, "start"));
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_name_is_cut_to_the_width_with_an_ellipsis() {
        assert_eq!(fitted("pad 90.0 %", 100.0, 10.0), "pad 90.0 %");
        let cut = fitted("TIM: LWPOLYLINE #2F in block PADS 90.0 %", 58.0, 10.0);
        assert_eq!(cut, "TIM: LWPO…");
        assert!(text_width_px(&cut, 10.0) <= 58.0);
    }

    #[test]
    fn the_note_counts_dry_cells_and_short_regions() {
        let region = |cells: Vec<usize>| RegionCoverage {
            name: "r".into(),
            area_mm2: 1.0,
            coverage: 0.5,
            uncovered_mm2: cells.len() as f64,
            uncovered_cells: cells,
            min_coverage: None,
        };
        assert_eq!(note(&[region(vec![])]), "no cooling cell left dry");
        assert_eq!(note(&[region(vec![3])]), "1 cell dry in 1 of 1 region");
        assert_eq!(
            note(&[region(vec![3]), region(vec![])]),
            "1 cell dry in 1 of 2 regions"
        );
        assert_eq!(
            note(&[region(vec![3, 4]), region(vec![]), region(vec![9])]),
            "3 cells dry in 2 of 3 regions"
        );
    }
}
