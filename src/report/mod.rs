//! Pictures and pages for people: the scene picture of an evaluated path
//! (target areas, path, deposit, squeezed checkpoints), the convergence and
//! bar charts, the self-contained HTML report, and text tables.
//!
//! Everything here takes plain data (grids as slices, metrics as numbers;
//! never the model's types) and returns text; nothing reads or writes files
//! (callers write with `crate::fsio::write_atomic`). Output is
//! deterministic: the same input gives the same bytes, every number is
//! written with fixed decimals, and no SVG uses ids, so several can sit
//! inline in one HTML page.
//!
//! - `render_svg(&Scene)`: one SVG, panels side by side; `thumbnail_svg`
//!   the small version for tables. A `Scene` borrows the grids of one
//!   evaluation (`docs/model.md §1–§3`); `Scene::check` says what does not
//!   fit the grid.
//! - `convergence_chart_svg(&[RunHistory])`: best-so-far objective per run.
//! - `bar_chart_svg(&BarChart)`: grouped bars, e.g. a study's figures.
//! - `speed_chart_svg(&SpeedChart)`: planned speed and `λ` along an as-run
//!   path; a scene with `as_run` also gets a panel of that path coloured
//!   by `λ`.
//! - `report_html(&ReportPage)`: the page after an optimization.
//! - `Table`: Markdown, plain-text and HTML tables.

mod axis;
mod bars;
mod chart;
mod dry;
mod frame;
mod html;
mod lambda;
mod machine_html;
mod panels;
mod render;
mod scene;
mod speed_chart;
pub mod style;
mod table;

pub use bars::{BarChart, BarSeries, bar_chart_svg};
pub use chart::{RunHistory, convergence_chart_svg};
pub use html::{COVERAGE_MIN, Metrics, ReportPage, RunEntry, TABOO_MAX, VOID_MAX, report_html};
pub use machine_html::{Baseline, MACHINE_COST_TITLE, MachineCost, MachineSection};
pub use render::{AS_RUN_TITLE, render_svg, render_svg_in_rows, render_svg_titled, thumbnail_svg};
pub use scene::{CheckpointTitle, CheckpointView, Scene, SceneError, VIEW_MARGIN_MAX};
pub use speed_chart::{SPEED_CHART_TITLE, SpeedChart, SpeedPiece, speed_chart_svg};
pub use table::{Align, Table};
