//! Study grid files (`docs/optimizer.md`, "Study"): the weight
//! configurations to compare, how many runs each, the evaluation budget and
//! the segment range. Read strictly: an unknown key, a wrong type or a value
//! out of range is an error at its line and column, never a default.
//!
//! ```toml
//! runs = 100
//! evals = 1000
//! segments = "5..10"     # K from 5 to 10, both included; or one integer
//! seed = 0               # optional
//! title = "..."          # optional, heads the table and the chart
//!
//! [[config]]
//! label = "1"            # optional
//! w_comp_tab = 100
//! w_void_area = 100
//! w_void_bin = 0
//! w_init_over = 0
//! f_con = "con"          # con | log
//! f_area = "con"         # con | lin | squ | log
//! f_init = "none"        # none | lin | log
//! paper = { coverage = 0.89, convergence = 0.82, average = 0.85 }  # optional
//! ```

use super::StudyError;
use crate::optimize::runs::SegmentRange;
use crate::product::{ObjectiveConfig, Weighting};
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

/// A study: configurations, runs per configuration, budget per run.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyGrid {
    pub title: Option<String>,
    pub configs: Vec<StudyConfig>,
    pub runs: usize,
    pub evals: usize,
    /// `K_min..=K_max` segments (spec, "Runs").
    pub segments: SegmentRange,
    pub seed: u64,
}

/// One weight configuration of the study (`w_comp,cool = 0` and
/// `w_comp,over = 1` throughout, as in the paper's appendix).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    pub label: Option<String>,
    pub w_comp_tab: f64,
    pub w_void_area: f64,
    pub w_void_bin: f64,
    pub w_init_over: f64,
    pub f_con: Weighting,
    pub f_area: Weighting,
    pub f_init: Weighting,
    /// The paper's own figures for this row, shown beside ours.
    pub paper: Option<Figures>,
}

/// The three figures of a configuration (spec, "Study"), each in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub coverage: f64,
    pub convergence: f64,
    pub average: f64,
}

impl StudyConfig {
    /// The objective this configuration scores with.
    pub fn objective(&self) -> ObjectiveConfig {
        ObjectiveConfig {
            w_comp_cool: 0.0,
            w_comp_over: 1.0,
            w_comp_tab: self.w_comp_tab,
            w_init_over: self.w_init_over,
            w_void_bin: self.w_void_bin,
            w_void_area: self.w_void_area,
            w_machine: ObjectiveConfig::default().w_machine,
            f_con: self.f_con,
            f_area: self.f_area,
            f_init: self.f_init,
        }
    }

    /// The configuration's name in tables: its label, else its number from 1.
    pub fn name(&self, index: usize) -> String {
        self.label
            .clone()
            .unwrap_or_else(|| (index + 1).to_string())
    }
}

/// The largest number of runs or evaluations a grid may ask for: far past
/// any study, and small enough that a typo is an error, not a year of work.
const MAX_COUNT: u64 = 100_000_000;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    title: Option<String>,
    runs: Spanned<u64>,
    evals: Spanned<u64>,
    segments: Spanned<toml::Value>,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    config: Vec<Spanned<ConfigFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    label: Option<String>,
    w_comp_tab: Spanned<f64>,
    w_void_area: Spanned<f64>,
    w_void_bin: Spanned<f64>,
    w_init_over: Spanned<f64>,
    f_con: Spanned<String>,
    f_area: Spanned<String>,
    f_init: Spanned<String>,
    paper: Option<PaperFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PaperFile {
    coverage: Spanned<f64>,
    convergence: Spanned<f64>,
    average: Spanned<f64>,
}

impl StudyGrid {
    /// Reads and checks a grid file.
    pub fn load(file: &std::path::Path) -> Result<StudyGrid, StudyError> {
        let text = std::fs::read_to_string(file).map_err(|source| StudyError::Io {
            path: file.to_path_buf(),
            source,
        })?;
        StudyGrid::from_toml_str(&text, &file.display().to_string())
    }

    /// Parses and checks grid text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<StudyGrid, StudyError> {
        let at = |span: Range<usize>, message: String| at(text, file, span, message);
        let raw: GridFile = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().to_string();
            at(e.span().unwrap_or(0..0), message)
        })?;
        let count = |field: &Spanned<u64>, name: &str| -> Result<usize, StudyError> {
            let v = *field.get_ref();
            if (1..=MAX_COUNT).contains(&v) {
                Ok(v as usize)
            } else {
                Err(at(
                    field.span(),
                    format!("`{name}` must be from 1 to {MAX_COUNT}, found {v}"),
                ))
            }
        };
        let runs = count(&raw.runs, "runs")?;
        let evals = count(&raw.evals, "evals")?;
        let segments = parse_segments(raw.segments.get_ref())
            .map_err(|message| at(raw.segments.span(), message))?;
        if raw.config.is_empty() {
            return Err(at(
                0..0,
                "the grid has no configuration; add at least one [[config]] table".into(),
            ));
        }
        let configs = raw
            .config
            .iter()
            .enumerate()
            .map(|(i, c)| read_config(c.get_ref(), i, &at))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(StudyGrid {
            title: raw.title,
            configs,
            runs,
            evals,
            segments,
            seed: raw.seed,
        })
    }
}

/// The largest `K` a grid may ask for: `2(K+1)` coordinates stay a search
/// space CMA-ES handles, and the model's layout stays small.
pub const MAX_SEGMENTS: usize = 200;

/// `"5..10"` (both ends included, as `--segments 5..10`) or one integer,
/// at most [`MAX_SEGMENTS`].
fn parse_segments(field: &toml::Value) -> Result<SegmentRange, String> {
    let expected = "write `segments = \"5..10\"` (K from 5 to 10, both included) or one integer";
    let range = match field {
        toml::Value::Integer(k) if *k >= 1 => SegmentRange {
            min: *k as usize,
            max: *k as usize,
        },
        toml::Value::Integer(k) => {
            return Err(format!("`segments = {k}`: K must be ≥ 1; {expected}"));
        }
        toml::Value::String(text) => text
            .parse::<SegmentRange>()
            .map_err(|e| format!("{e}; {expected}"))?,
        other => {
            return Err(format!(
                "`segments` must be a string or an integer, found a {}; {expected}",
                other.type_str()
            ));
        }
    };
    if range.max > MAX_SEGMENTS {
        return Err(format!(
            "`segments` is {range}; K may be at most {MAX_SEGMENTS}; {expected}"
        ));
    }
    Ok(range)
}

fn read_config(
    c: &ConfigFile,
    index: usize,
    at: &impl Fn(Range<usize>, String) -> StudyError,
) -> Result<StudyConfig, StudyError> {
    let place = format!("config[{index}]");
    let weight = |field: &Spanned<f64>, name: &str| {
        let w = *field.get_ref();
        if w.is_finite() && w >= 0.0 {
            Ok(w)
        } else {
            Err(at(
                field.span(),
                format!("{place}.{name} must be a finite number ≥ 0, found {w}"),
            ))
        }
    };
    let choice = |field: &Spanned<String>, name: &str, accepted: &[Weighting]| {
        let text = field.get_ref();
        match Weighting::from_name(text) {
            Some(w) if accepted.contains(&w) => Ok(w),
            _ => Err(at(
                field.span(),
                format!(
                    "{place}.{name} = \"{text}\" is not accepted; accepted: {}",
                    accepted
                        .iter()
                        .map(|w| w.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    };
    let share = |field: &Spanned<f64>, name: &str| {
        let v = *field.get_ref();
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(at(
                field.span(),
                format!("{place}.paper.{name} must be a share from 0 to 1, found {v}"),
            ))
        }
    };
    let paper = c
        .paper
        .as_ref()
        .map(|p| {
            Ok::<_, StudyError>(Figures {
                coverage: share(&p.coverage, "coverage")?,
                convergence: share(&p.convergence, "convergence")?,
                average: share(&p.average, "average")?,
            })
        })
        .transpose()?;
    use Weighting::*;
    Ok(StudyConfig {
        label: c.label.clone(),
        w_comp_tab: weight(&c.w_comp_tab, "w_comp_tab")?,
        w_void_area: weight(&c.w_void_area, "w_void_area")?,
        w_void_bin: weight(&c.w_void_bin, "w_void_bin")?,
        w_init_over: weight(&c.w_init_over, "w_init_over")?,
        f_con: choice(&c.f_con, "f_con", &[Con, Log])?,
        f_area: choice(&c.f_area, "f_area", &[Con, Lin, Squ, Log])?,
        f_init: choice(&c.f_init, "f_init", &[None, Lin, Log])?,
        paper,
    })
}

/// An error at a byte span of `text` (1-based line and column, in
/// characters as editors count them).
fn at(text: &str, file: &str, span: Range<usize>, message: String) -> StudyError {
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    StudyError::At {
        file: file.to_string(),
        line,
        column,
        message,
    }
}
