//! Coverage per named cooling region on each side of a comparison
//! (`docs/cad.md`, "Reporting"), at the amount where the side reaches the
//! target coverage (else at its own amount), so that two paths of equal
//! total coverage show which pad each leaves dry.

use anyhow::Result;
use serde_json::Value;
use timplan::model::Model;
use timplan::optimize::compare::Side;
use timplan::path::Path;
use timplan::product::{RegionCoverage, RegionMasks};
use timplan::report::Table;

/// The side's coverage per region, and the amount it was read at.
pub fn side_regions(
    model: &Model,
    masks: &RegionMasks,
    path: &Path,
    side: &Side,
) -> Result<(f64, Vec<RegionCoverage>)> {
    let amount = side
        .at_target
        .as_ref()
        .map_or(side.own_amount_mm3, |t| t.amount_mm3);
    let mut ws = model.workspace();
    model.evaluate_into(path, Some(amount), &mut ws)?;
    Ok((amount, crate::cli::picture::region_cover(masks, &ws)))
}

/// `{amount_mm3, regions: [...]}` for one side's JSON.
pub fn side_regions_json(amount_mm3: f64, regions: &[RegionCoverage]) -> Value {
    serde_json::json!({
        "amount_mm3": amount_mm3,
        "regions": crate::cli::evaluate::regions_json(regions),
    })
}

/// One row per region: its coverage on each side, and, when any region has
/// a floor (`docs/model.md §4.5`), the floor, each side's coverage marked
/// where it misses it.
pub fn regions_table(sides: [&(f64, Vec<RegionCoverage>); 2]) -> Table {
    let floors = sides[0].1.iter().any(|r| r.min_coverage.is_some());
    let mut headers = vec!["cooling region", "area mm²", "expert", "optimized"];
    if floors {
        headers.push("floor");
    }
    let mut t = Table::new(&headers).numbers_from(1);
    let side = |r: &RegionCoverage| {
        let missed = if r.below_floor() { " (below)" } else { "" };
        format!("{:.2} %{missed}", 100.0 * r.coverage)
    };
    for (e, o) in sides[0].1.iter().zip(&sides[1].1) {
        let mut row = vec![
            e.name.clone(),
            format!("{:.1}", e.area_mm2),
            side(e),
            side(o),
        ];
        if floors {
            row.push(
                e.min_coverage
                    .map_or_else(|| "none".to_string(), |m| format!("{:.2} %", 100.0 * m)),
            );
        }
        t.push(row);
    }
    t
}
