//! From a path to a machine program (`docs/programs.md`): machine profiles,
//! the constant feed, corner, segment, keep-out and envelope checks, cycle
//! time, and the export pipeline that emits a program only when every check
//! passes and the program reads back as intended.

pub mod as_run;
pub mod bead;
pub mod checks;
pub mod corners;
pub mod cycle;
pub mod emit;
pub mod envelope;
pub mod export;
pub mod feed;
pub mod geometry;
pub mod keepout;
pub mod locate;
pub mod penalty;
pub mod plan;
mod plausible;
pub mod profile;
pub mod program_check;
pub mod render;
pub mod report;
pub mod segments;
pub mod selfcheck;
pub mod validate;

pub use export::{ExportError, ExportOptions, ExportOutcome, Planner, export, write_program};
pub use locate::ProfileError;
pub use profile::Profile;
pub use program_check::{ProgramReport, check_program, read_program};
pub use report::ExportReport;
pub use selfcheck::read_options;
