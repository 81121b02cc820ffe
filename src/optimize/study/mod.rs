//! The hyper-parameter study of the paper's appendix (`docs/optimizer.md`,
//! "Study"): for each weight configuration of a grid file, `R` independent
//! runs; per configuration the mean coverage, the convergence ratio and
//! their average.
//!
//! It promises:
//! - a study folder is a function of its inputs: every run is fixed by
//!   (configuration, seed, run index), and the figures are aggregated in
//!   (configuration, run) order from `runs.jsonl`, so thread count, shard
//!   count and stops never change a byte of `study.csv`, `study.md` or
//!   `study.svg`;
//! - shards (`i/n`, Slurm array ids) split the (configuration, run) pairs by
//!   a fixed rule and merge back into exactly what one machine writes; a run
//!   missing or given twice, or shards of different studies, are refused;
//! - a stopped study resumes: finished runs are kept, a half-written last
//!   line is dropped and its run redone.
//!
//! Folder layout: `study.json` (identity, shard, configurations),
//! `runs.jsonl` (one line per run), and for a whole study the three outputs.

mod execute;
mod folder;
mod grid;
mod identity;
mod journal;
mod merge;
mod outputs;
mod summary;

pub use execute::{NoProgress, StudyInputs, StudyOutcome, StudyProgress, run_study};
pub use grid::{Figures, MAX_SEGMENTS, StudyConfig, StudyGrid};
pub use identity::{HEADER_FORMAT, Shard, StudyHeader, StudyIdentity, fnv1a64_hex};
pub use journal::{RunCrosscheck, RunRecord};
pub use merge::merge_shards;
pub use outputs::{study_csv, study_markdown, study_svg};
pub use summary::{BestRun, ConfigSummary, best_configs, summarize};

use std::path::PathBuf;

/// Why a study could not be read, run, resumed or merged.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A grid file refused at a place (1-based line and column).
    #[error("{file}:{line}:{column}: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a study header: {message}")]
    Header { path: PathBuf, message: String },
    #[error("{path}:{line}: {message}")]
    Journal {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error(
        "{dir}: this folder holds another study ({differences}); use another --out folder, \
         or the arguments it was started with"
    )]
    Identity { dir: PathBuf, differences: String },
    #[error(
        "{dir}: this folder holds shard {recorded}, not {given}; resume it with --shard {recorded}"
    )]
    ShardMismatch {
        dir: PathBuf,
        recorded: Shard,
        given: Shard,
    },
    #[error("{dir}: runs.jsonl exists without study.json; this is not a study folder")]
    NoHeader { dir: PathBuf },
    #[error("run {run} of configuration #{config} appears twice: {first} and {second}")]
    Duplicate {
        config: String,
        run: usize,
        first: String,
        second: String,
    },
    #[error("{count} run(s) missing from the merge, e.g. {examples}")]
    Missing { count: usize, examples: String },
    #[error(
        "{path}:{line}: a half-written last line; the shard was stopped: resume it with the \
         same arguments before merging"
    )]
    Torn { path: PathBuf, line: usize },
    #[error("study-merge needs at least one shard folder")]
    NoShards,
    #[error("{dir}: the merge output folder is one of the shard folders; choose another --out")]
    OutputIsShard { dir: PathBuf },
    #[error(
        "product {name:?} has [[split]] tables; the study optimizes one stroke over the whole \
         domain: study each sub-area as a product of its own"
    )]
    SplitProduct { name: String },
    #[error("run {run} of configuration #{config}: {source}")]
    Run {
        config: String,
        run: usize,
        #[source]
        source: crate::optimize::runs::RunsError,
    },
    #[error(transparent)]
    Write(#[from] crate::fsio::WriteError),
    #[error("thread pool: {0}")]
    Threads(String),
}
