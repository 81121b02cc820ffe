//! Reading and validating `product.toml` (`docs/model.md §1`; the split
//! tables of `docs/optimizer.md`, "Split products").
//!
//! A product file is refused, never repaired: every rule of spec §1 that it
//! breaks is an error that names the file, the line and column, the field or
//! region (`cooling[1] (polygon)`), and what would be accepted.

use toml::de::DeTable;

use super::regions;
use super::toml_read::{Source, Table, fmt_num};
use super::{Domain, ObjectiveConfig, Process, Product, RegionKind, Split, Weighting};

/// The largest grid a product may ask for (cells): far past any joining
/// area modelled at a sensible cell size, and small enough that a typo in
/// `cell` is an error rather than an out-of-memory abort.
pub const MAX_GRID_CELLS: usize = 4_000_000;

/// The largest domain side (mm): a kilometre, far past any joining area,
/// so that no area or coordinate product comes near f64's limits.
pub const MAX_DOMAIN_MM: f64 = 1e6;

/// Why a product file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ProductError {
    /// A rule that belongs to no single place in the file.
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
    /// A rule broken at a place in the file (1-based line and column).
    #[error("{file}:{line}:{column}: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: cannot read the product file: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

impl Product {
    /// Reads and validates a product file.
    pub fn load(file: &std::path::Path) -> Result<Product, ProductError> {
        Product::load_with_notes(file).map(|(product, _)| product)
    }

    /// Reads and validates a product file, with the notes of its loading:
    /// what was assumed or adjusted (`docs/cad.md`: assumed units, taboo
    /// zones clipped at the domain's edge, ignored drawing entities).
    pub fn load_with_notes(file: &std::path::Path) -> Result<(Product, Vec<String>), ProductError> {
        let name = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|source| ProductError::Io {
            file: name.clone(),
            source,
        })?;
        Product::from_toml_str_with_notes(&text, &name)
    }

    /// Parses and validates product text; `file` names it in errors (and
    /// places a `[drawing]` file relative to it).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Product, ProductError> {
        Product::from_toml_str_with_notes(text, file).map(|(product, _)| product)
    }

    /// `from_toml_str` with the notes of `load_with_notes`.
    pub fn from_toml_str_with_notes(
        text: &str,
        file: &str,
    ) -> Result<(Product, Vec<String>), ProductError> {
        let src = Source { file, text };
        let doc = DeTable::parse(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            src.error(&span, format!("TOML syntax: {}", e.message().trim()))
        })?;
        let top = Table {
            src: &src,
            table: doc.get_ref(),
            span: 0..0,
            name: String::new(),
        };
        read_product(&top)
    }
}

/// The product and what its loading has to say (assumed units, clipped
/// zones, ignored drawing entities).
fn read_product(top: &Table<'_, '_>) -> Result<(Product, Vec<String>), ProductError> {
    let src = top.src;
    top.check_keys(&[
        "name",
        "drawing",
        "domain",
        "process",
        "cooling",
        "taboo",
        "objective",
        "split",
    ])?;
    let name = top.require("name")?.string(src)?.to_string();
    let domain = top.table("domain")?.map(|t| read_domain(&t)).transpose()?;
    let mut cooling = regions::read_regions(top, RegionKind::Cooling)?;
    let mut taboo = regions::read_regions(top, RegionKind::Taboo)?;
    let mut notes = Vec::new();
    let domain = match (top.table("drawing")?, domain) {
        (Some(t), domain) => {
            let drawn = super::drawing::read(&t, domain, [cooling.len(), taboo.len()])?;
            cooling.extend(drawn.cooling);
            taboo.extend(drawn.taboo);
            notes = drawn.notes;
            drawn.domain
        }
        (None, Some(domain)) => domain,
        (None, None) => {
            return Err(missing_table(
                top,
                "domain",
                "`width` and `height` (or a [drawing] to take it from)",
            ));
        }
    };
    let process_table = top
        .table("process")?
        .ok_or_else(|| missing_table(top, "process", "`gap` and `bead_width`"))?;
    let process = read_process(&process_table)?;
    let objective = match top.table("objective")? {
        Some(table) => read_objective(&table)?,
        None => ObjectiveConfig::default(),
    };

    if cooling.is_empty() {
        return Err(ProductError::Invalid {
            file: src.file.to_string(),
            message: "no cooling surface: add at least one [[cooling]] table \
                      (`outer = [[x, y], ...]` or `circle = { center = [x, y], radius = r }`)"
                .into(),
        });
    }
    let (taboo, clip_notes) = regions::check_regions(top, &domain, &cooling, taboo)?;
    notes.extend(clip_notes);

    let split_tables = top.tables("split")?;
    let splits = split_tables
        .iter()
        .map(read_split)
        .collect::<Result<Vec<_>, _>>()?;
    let product = Product {
        name,
        domain,
        process,
        cooling: cooling.into_iter().map(|(r, _)| r).collect(),
        taboo: taboo.into_iter().map(|(r, _)| r).collect(),
        objective,
        splits,
    };
    if let Err((i, message)) = super::split::check_splits(&product) {
        return Err(src.error(&split_tables[i].span, message));
    }
    Ok((product, notes))
}

fn missing_table(top: &Table<'_, '_>, name: &str, keys: &str) -> ProductError {
    ProductError::Invalid {
        file: top.src.file.to_string(),
        message: format!("the product file needs a [{name}] table with {keys} (mm)"),
    }
}

/// A domain side: positive, and at most `MAX_DOMAIN_MM`.
fn size(t: &Table<'_, '_>, key: &str) -> Result<f64, ProductError> {
    let field = t.require(key)?;
    let mm = field.positive(t.src, " mm")?;
    if mm > MAX_DOMAIN_MM {
        return Err(t.src.error(
            &field.span,
            format!(
                "{} = {} mm is beyond the supported {} mm",
                field.name,
                fmt_num(mm),
                fmt_num(MAX_DOMAIN_MM)
            ),
        ));
    }
    Ok(mm)
}

/// Spec §1: `width`, `height` and `cell` positive, `cell` by default
/// `max(width, height)/50`.
fn read_domain(t: &Table<'_, '_>) -> Result<Domain, ProductError> {
    t.check_keys(&["width", "height", "cell"])?;
    let width = size(t, "width")?;
    let height = size(t, "height")?;
    let cell = match t.get("cell") {
        Some(field) => field.positive(t.src, " mm")?,
        None => width.max(height) / 50.0,
    };
    let domain = Domain {
        width,
        height,
        cell,
    };
    let grid = super::Grid::new(&domain);
    if (grid.nx as f64) * (grid.ny as f64) > MAX_GRID_CELLS as f64 {
        let span = t.get("cell").map_or(t.span.clone(), |f| f.span);
        return Err(t.src.error(
            &span,
            format!(
                "domain.cell = {} mm makes a grid of {} × {} cells; at most {MAX_GRID_CELLS} \
                 are supported (use a larger cell)",
                fmt_num(cell),
                grid.nx,
                grid.ny
            ),
        ));
    }
    Ok(domain)
}

/// Spec §1: `gap`, `bead_width`, `amount_factor` positive; tolerances are on
/// exactly when both bounds are given, and then `0 < gap_min ≤ gap ≤ gap_max`.
fn read_process(t: &Table<'_, '_>) -> Result<Process, ProductError> {
    t.check_keys(&["gap", "gap_min", "gap_max", "bead_width", "amount_factor"])?;
    let gap_mm = t.positive("gap", " mm")?;
    let bead_width_mm = t.positive("bead_width", " mm")?;
    let amount_factor = match t.get("amount_factor") {
        Some(field) => field.positive(t.src, "")?,
        None => 1.0,
    };
    let (gap_min_mm, gap_max_mm) = match (t.get("gap_min"), t.get("gap_max")) {
        (None, None) => (None, None),
        (Some(f), None) | (None, Some(f)) => {
            return Err(t.src.error(
                &f.span,
                format!(
                    "{} is given alone: a gap tolerance band needs both process.gap_min and \
                     process.gap_max (or neither)",
                    f.name
                ),
            ));
        }
        (Some(lo), Some(hi)) => {
            let (lo_mm, hi_mm) = (lo.positive(t.src, " mm")?, hi.positive(t.src, " mm")?);
            let rule = "need 0 < gap_min ≤ gap ≤ gap_max";
            if lo_mm > gap_mm {
                return Err(t.src.error(
                    &lo.span,
                    format!(
                        "process.gap_min = {lo_mm} is larger than process.gap = {gap_mm}; {rule}"
                    ),
                ));
            }
            if gap_mm > hi_mm {
                return Err(t.src.error(
                    &hi.span,
                    format!(
                        "process.gap_max = {hi_mm} is smaller than process.gap = {gap_mm}; {rule}"
                    ),
                ));
            }
            (Some(lo_mm), Some(hi_mm))
        }
    };
    Ok(Process {
        gap_mm,
        gap_min_mm,
        gap_max_mm,
        bead_width_mm,
        amount_factor,
    })
}

const WEIGHT_KEYS: [&str; 7] = [
    "w_comp_cool",
    "w_comp_over",
    "w_comp_tab",
    "w_init_over",
    "w_void_bin",
    "w_void_area",
    "w_machine",
];

/// Spec §4: weights (finite, ≥ 0) and the three strategy choices.
fn read_objective(t: &Table<'_, '_>) -> Result<ObjectiveConfig, ProductError> {
    let mut keys = WEIGHT_KEYS.to_vec();
    keys.extend(["f_con", "f_area", "f_init"]);
    t.check_keys(&keys)?;
    let mut config = ObjectiveConfig::default();
    for key in WEIGHT_KEYS {
        let Some(field) = t.get(key) else { continue };
        let w = field.number(t.src)?;
        if w < 0.0 {
            return Err(t.src.error(
                &field.span,
                format!("{} must be ≥ 0, found {w}", field.name),
            ));
        }
        *match key {
            "w_comp_cool" => &mut config.w_comp_cool,
            "w_comp_over" => &mut config.w_comp_over,
            "w_comp_tab" => &mut config.w_comp_tab,
            "w_init_over" => &mut config.w_init_over,
            "w_void_bin" => &mut config.w_void_bin,
            "w_void_area" => &mut config.w_void_area,
            _ => &mut config.w_machine,
        } = w;
    }
    let choice = |key: &str, accepted: &[Weighting], default: Weighting| {
        let Some(field) = t.get(key) else {
            return Ok(default);
        };
        let text = field.string(t.src)?;
        match Weighting::from_name(text) {
            Some(w) if accepted.contains(&w) => Ok(w),
            _ => Err(t.src.error(
                &field.span,
                format!(
                    "{} = \"{text}\" is not accepted; accepted: {}",
                    field.name,
                    accepted
                        .iter()
                        .map(|w| w.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    };
    use Weighting::*;
    config.f_con = choice("f_con", &[Con, Log], config.f_con)?;
    config.f_area = choice("f_area", &[Con, Lin, Squ, Log], config.f_area)?;
    config.f_init = choice("f_init", &[None, Lin, Log], config.f_init)?;
    Ok(config)
}

/// One `[[split]]` table (`docs/optimizer.md`, "Split products"); its rules
/// are checked in `split.rs` once the whole product is known.
fn read_split(t: &Table<'_, '_>) -> Result<Split, ProductError> {
    t.check_keys(&["window", "start", "end"])?;
    let w = t.require("window")?.numbers(t.src, 4)?;
    let point = |key: &str| t.get(key).map(|f| f.point(t.src)).transpose();
    Ok(Split {
        window: [w[0], w[1], w[2], w[3]],
        start: point("start")?,
        end: point("end")?,
    })
}
