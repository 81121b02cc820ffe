//! `study-merge`: the shards' folders as one study folder, byte for byte
//! what one machine would have written (`docs/optimizer.md`, "Study").

use super::StudyError;
use super::folder::{check_lines, config_name, finish, pair_index};
use super::identity::{Shard, StudyHeader};
use super::journal::{Journal, JournalLine, journal_path};
use super::summary::ConfigSummary;
use crate::fsio::write_atomic;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How many missing runs a refusal names.
const MISSING_EXAMPLES: usize = 5;

/// Merges the shard folders `dirs` into `out`: every run of the study must
/// be in exactly one of them, and all must record the same study.
pub fn merge_shards(dirs: &[PathBuf], out: &Path) -> Result<Vec<ConfigSummary>, StudyError> {
    let Some(first_dir) = dirs.first() else {
        return Err(StudyError::NoShards);
    };
    for dir in dirs {
        if same_folder(dir, out) {
            return Err(StudyError::OutputIsShard { dir: dir.clone() });
        }
    }
    let first = read_header(first_dir)?;
    let mut lines: Vec<JournalLine> = Vec::new();
    // Where each pair was found: (folder, line).
    let mut found: HashMap<usize, (PathBuf, usize)> = HashMap::new();
    for dir in dirs {
        let header = read_header(dir)?;
        let differences = first.identity.differences(&header.identity);
        if !differences.is_empty() {
            return Err(StudyError::Identity {
                dir: dir.clone(),
                differences: format!(
                    "{} vs {}: {}",
                    first_dir.display(),
                    dir.display(),
                    differences.join("; ")
                ),
            });
        }
        let path = journal_path(dir);
        let journal = Journal::read(&path)?;
        if let Some((line, _)) = journal.torn_tail {
            return Err(StudyError::Torn { path, line });
        }
        check_lines(&header, header.shard, &path, &journal.lines)?;
        for l in journal.lines {
            let pair = pair_index(&first, &l.record);
            if let Some((other, line)) = found.insert(pair, (path.clone(), l.line)) {
                return Err(StudyError::Duplicate {
                    config: config_name(&first, l.record.config),
                    run: l.record.run,
                    first: format!("{}:{line}", other.display()),
                    second: format!("{}:{}", path.display(), l.line),
                });
            }
            lines.push(l);
        }
    }
    let runs = first.identity.runs;
    let expected = first.configs.len() * runs;
    let missing: Vec<usize> = (0..expected).filter(|p| !found.contains_key(p)).collect();
    if !missing.is_empty() {
        let examples: Vec<String> = missing
            .iter()
            .take(MISSING_EXAMPLES)
            .map(|&p| {
                let (config, run) = (p / runs, p % runs);
                format!(
                    "run {run} of configuration #{} (pair {p})",
                    config_name(&first, config)
                )
            })
            .collect();
        return Err(StudyError::Missing {
            count: missing.len(),
            examples: examples.join(", "),
        });
    }

    if let Some(recorded) = StudyHeader::read(out)? {
        let differences = recorded.identity.differences(&first.identity);
        if !differences.is_empty() {
            return Err(StudyError::Identity {
                dir: out.to_path_buf(),
                differences: format!("recorded vs merged: {}", differences.join("; ")),
            });
        }
    }
    let whole = StudyHeader {
        shard: Shard::WHOLE,
        ..first
    };
    write_atomic(&out.join("study.json"), whole.to_json().as_bytes(), true)?;
    let summaries = finish(out, &whole, &lines)?;
    Ok(summaries.expect("a merge with every run is the whole study"))
}

fn read_header(dir: &Path) -> Result<StudyHeader, StudyError> {
    StudyHeader::read(dir)?.ok_or_else(|| StudyError::Header {
        path: dir.join("study.json"),
        message: "missing; is this a study folder (`timplan study --out`)?".into(),
    })
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
