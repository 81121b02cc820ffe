//! `runs.jsonl`: one line per finished run, appended with a single write and
//! flushed as the run ends, so that a study stopped at any moment (SIGINT,
//! SIGKILL, a node lost) leaves whole lines and at most one half-written last
//! line. Resuming drops that last line and redoes its run; merging refuses it.
//!
//! Lines are kept as written: sorting or merging copies the text, never
//! re-formats a number, so every reader sees the same bits.

use super::StudyError;
use crate::geom::Point;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One run of a study, as `runs.jsonl` keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// Configuration index, from 0, in grid order.
    pub config: usize,
    /// Run index within the configuration, from 0.
    pub run: usize,
    pub seed: u64,
    /// `K`.
    pub segments: usize,
    pub evaluations: usize,
    /// The best objective; `null` when no evaluation gave a number.
    pub objective: Option<f64>,
    /// Metrics of the best path (`docs/model.md §5`).
    pub coverage: f64,
    pub taboo: f64,
    pub void: f64,
    pub overflow_ratio: Option<f64>,
    pub converged: bool,
    /// The best path's `K + 1` points, mm.
    pub path: Vec<Point>,
    /// Wall and CPU time of the run (CPU: `None` where it cannot be read).
    pub seconds: f64,
    pub cpu_seconds: Option<f64>,
    /// The best path under the Hele-Shaw model (`docs/hele-shaw.md`);
    /// `None` when the run has no best path, the Hele-Shaw squeeze did not
    /// settle, or the line was journalled before runs were cross-checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crosscheck: Option<RunCrosscheck>,
}

/// The cross-check of a run's best path, as the journal keeps it: the
/// Hele-Shaw model's metrics and objective (the heuristic's are the
/// record's own) and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunCrosscheck {
    /// The lowest IoU of the wetted cells over the checkpoints.
    pub iou: f64,
    pub coverage: f64,
    pub taboo: f64,
    pub void: f64,
    pub objective: f64,
    pub agree: bool,
    /// What differs, by name (`crate::model::crosscheck::Crosscheck::differ_in`).
    pub differ_in: Vec<String>,
}

/// A record and the exact line it was read from (without the newline).
#[derive(Debug, Clone)]
pub struct JournalLine {
    pub record: RunRecord,
    pub text: String,
    /// 1-based line number in its file.
    pub line: usize,
}

/// What `runs.jsonl` holds.
#[derive(Debug, Clone, Default)]
pub struct Journal {
    pub lines: Vec<JournalLine>,
    /// A half-written last line: its line number and the byte length of the
    /// whole lines before it.
    pub torn_tail: Option<(usize, u64)>,
}

pub fn journal_path(dir: &Path) -> PathBuf {
    dir.join("runs.jsonl")
}

impl Journal {
    /// Reads a journal; a missing file is an empty journal. A line before
    /// the last that is not a run is an error (the file was edited or
    /// damaged, not stopped).
    pub fn read(path: &Path) -> Result<Journal, StudyError> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Journal::default()),
            Err(source) => {
                return Err(StudyError::Io {
                    path: path.to_path_buf(),
                    source,
                });
            }
        };
        let mut journal = Journal::default();
        let mut start = 0usize;
        let mut line = 0usize;
        while start < bytes.len() {
            line += 1;
            let end = bytes[start..].iter().position(|&b| b == b'\n');
            let whole = end.is_some();
            let stop = end.map_or(bytes.len(), |e| start + e);
            let parsed = std::str::from_utf8(&bytes[start..stop])
                .ok()
                .map(|text| (serde_json::from_str::<RunRecord>(text), text));
            let is_last = stop + 1 >= bytes.len();
            match parsed {
                Some((Ok(record), text)) if whole => journal.lines.push(JournalLine {
                    record,
                    text: text.to_string(),
                    line,
                }),
                _ if is_last => {
                    journal.torn_tail = Some((line, start as u64));
                    break;
                }
                Some((Err(e), _)) => {
                    return Err(StudyError::Journal {
                        path: path.to_path_buf(),
                        line,
                        message: format!("not a run record: {e}"),
                    });
                }
                _ => {
                    return Err(StudyError::Journal {
                        path: path.to_path_buf(),
                        line,
                        message: "not UTF-8 text".into(),
                    });
                }
            }
            start = stop + 1;
        }
        Ok(journal)
    }
}

/// Drops a torn last line from the file, so that appends start on a fresh
/// line.
pub fn cut_torn_tail(path: &Path, whole_bytes: u64) -> Result<(), StudyError> {
    let io = |source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io)?;
    file.set_len(whole_bytes).map_err(io)?;
    file.sync_all().map_err(io)
}

/// Appends records to `runs.jsonl` from many threads.
pub struct JournalWriter {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl JournalWriter {
    pub fn open(path: &Path) -> Result<JournalWriter, StudyError> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|source| StudyError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(JournalWriter {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// One line, one `write`, then flushed to disk: a stop leaves the line
    /// whole or visibly torn.
    pub fn append(&self, record: &RunRecord) -> Result<(), StudyError> {
        let mut line = serde_json::to_string(record).expect("a run record always serializes");
        line.push('\n');
        let io = |source| StudyError::Io {
            path: self.path.clone(),
            source,
        };
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        file.write_all(line.as_bytes()).map_err(io)?;
        file.sync_data().map_err(io)
    }
}

/// The lines in (configuration, run) order as one file's text.
pub fn sorted_text(lines: &[JournalLine]) -> String {
    let mut order: Vec<&JournalLine> = lines.iter().collect();
    order.sort_by_key(|l| (l.record.config, l.record.run));
    let mut text = String::new();
    for l in order {
        text += &l.text;
        text.push('\n');
    }
    text
}
