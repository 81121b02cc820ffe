//! What makes two study folders parts of the same study: the identity that
//! each folder records in `study.json` (hashes of the grid and product
//! files, runs, budget, segment range, seed, the timplan version), and the
//! shard's place in it. Resuming or merging refuses a folder whose identity
//! differs, naming the fields that differ.

use super::StudyError;
use super::grid::{Figures, StudyConfig, StudyGrid};
use crate::product::Weighting;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `study.json` format this code writes and reads.
pub const HEADER_FORMAT: &str = "timplan study 1";

/// Why runs scored by another model version cannot join this study.
const MODEL_VERSION_CHANGE: &str = "the objective changed (since version 2, paste that \
     leaves the grid counts as overflow), so its runs' objectives cannot be compared with \
     these";

fn model_version_1() -> u32 {
    1
}

/// The study a folder belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyIdentity {
    /// Different versions may score differently: their runs do not mix.
    pub timplan_version: String,
    /// The `docs/model.md` version the runs were scored with. Folders
    /// written before the field existed were scored with version 1.
    #[serde(default = "model_version_1")]
    pub model_version: u32,
    pub product_name: String,
    /// FNV-1a 64 of the product file's bytes.
    pub product_hash: String,
    /// FNV-1a 64 of the grid file's bytes.
    pub grid_hash: String,
    /// Runs per configuration and evaluations per run, after command-line
    /// overrides.
    pub runs: usize,
    pub evals: usize,
    pub segments: [usize; 2],
    pub seed: u64,
}

impl StudyIdentity {
    pub fn new(
        product_name: &str,
        product_bytes: &[u8],
        grid: &StudyGrid,
        grid_bytes: &[u8],
    ) -> StudyIdentity {
        StudyIdentity {
            timplan_version: env!("CARGO_PKG_VERSION").to_string(),
            model_version: crate::model::MODEL_VERSION,
            product_name: product_name.to_string(),
            product_hash: fnv1a64_hex(product_bytes),
            grid_hash: fnv1a64_hex(grid_bytes),
            runs: grid.runs,
            evals: grid.evals,
            segments: [grid.segments.min, grid.segments.max],
            seed: grid.seed,
        }
    }

    /// `name: recorded X, given Y` for every field that differs.
    pub fn differences(&self, other: &StudyIdentity) -> Vec<String> {
        let mut out = Vec::new();
        if self.model_version != other.model_version {
            out.push(format!(
                "model version {} vs {}: {}",
                self.model_version, other.model_version, MODEL_VERSION_CHANGE
            ));
        }
        let mut cmp = |name: &str, a: String, b: String| {
            if a != b {
                out.push(format!("{name} {a} vs {b}"));
            }
        };
        cmp(
            "timplan version",
            self.timplan_version.clone(),
            other.timplan_version.clone(),
        );
        cmp(
            "product name",
            format!("{:?}", self.product_name),
            format!("{:?}", other.product_name),
        );
        cmp(
            "product file hash",
            self.product_hash.clone(),
            other.product_hash.clone(),
        );
        cmp(
            "grid file hash",
            self.grid_hash.clone(),
            other.grid_hash.clone(),
        );
        cmp("runs", self.runs.to_string(), other.runs.to_string());
        cmp("evals", self.evals.to_string(), other.evals.to_string());
        cmp(
            "segments",
            format!("{}..{}", self.segments[0], self.segments[1]),
            format!("{}..{}", other.segments[0], other.segments[1]),
        );
        cmp("seed", self.seed.to_string(), other.seed.to_string());
        out
    }
}

/// One part of a study: `index` from 1 to `count` (Slurm array task ids).
/// It holds the (configuration, run) pairs whose index
/// `config · runs + run` is `index − 1` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Whether the pair `config · runs + run` belongs to this shard.
    pub fn holds(&self, pair_index: usize) -> bool {
        pair_index % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// `i/n` with `1 ≤ i ≤ n`.
    fn from_str(text: &str) -> Result<Shard, String> {
        let bad = || {
            format!("shard `{text}`: write i/n with 1 ≤ i ≤ n (e.g. 2/8, as Slurm array task ids)")
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// `study.json`: the identity, the shard, and the configurations (so that
/// a merge needs no grid file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyHeader {
    pub format: String,
    pub identity: StudyIdentity,
    pub shard: Shard,
    pub title: Option<String>,
    pub configs: Vec<ConfigRecord>,
}

/// A configuration as `study.json` keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigRecord {
    pub label: Option<String>,
    pub w_comp_tab: f64,
    pub w_void_area: f64,
    pub w_void_bin: f64,
    pub w_init_over: f64,
    pub f_con: String,
    pub f_area: String,
    pub f_init: String,
    pub paper: Option<[f64; 3]>,
}

impl StudyHeader {
    pub fn new(identity: StudyIdentity, shard: Shard, grid: &StudyGrid) -> StudyHeader {
        StudyHeader {
            format: HEADER_FORMAT.to_string(),
            identity,
            shard,
            title: grid.title.clone(),
            configs: grid.configs.iter().map(ConfigRecord::from).collect(),
        }
    }

    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a header always serializes");
        text.push('\n');
        text
    }

    /// Reads `DIR/study.json`; `Ok(None)` when it does not exist.
    pub fn read(dir: &Path) -> Result<Option<StudyHeader>, StudyError> {
        let path = dir.join("study.json");
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(StudyError::Io { path, source }),
        };
        let header: StudyHeader = serde_json::from_str(&text).map_err(|e| StudyError::Header {
            path: path.clone(),
            message: format!("{e} (line {}, column {})", e.line(), e.column()),
        })?;
        if header.format != HEADER_FORMAT {
            return Err(StudyError::Header {
                path,
                message: format!(
                    "format {:?}; this timplan reads {HEADER_FORMAT:?}",
                    header.format
                ),
            });
        }
        Ok(Some(header))
    }

    /// The configurations back as the grid's types.
    pub fn study_configs(&self, path: &Path) -> Result<Vec<StudyConfig>, StudyError> {
        self.configs
            .iter()
            .enumerate()
            .map(|(i, c)| {
                c.to_config().ok_or_else(|| StudyError::Header {
                    path: path.to_path_buf(),
                    message: format!("configs[{i}] has an unknown weighting name"),
                })
            })
            .collect()
    }
}

impl From<&StudyConfig> for ConfigRecord {
    fn from(c: &StudyConfig) -> ConfigRecord {
        ConfigRecord {
            label: c.label.clone(),
            w_comp_tab: c.w_comp_tab,
            w_void_area: c.w_void_area,
            w_void_bin: c.w_void_bin,
            w_init_over: c.w_init_over,
            f_con: c.f_con.name().to_string(),
            f_area: c.f_area.name().to_string(),
            f_init: c.f_init.name().to_string(),
            paper: c.paper.map(|p| [p.coverage, p.convergence, p.average]),
        }
    }
}

impl ConfigRecord {
    fn to_config(&self) -> Option<StudyConfig> {
        Some(StudyConfig {
            label: self.label.clone(),
            w_comp_tab: self.w_comp_tab,
            w_void_area: self.w_void_area,
            w_void_bin: self.w_void_bin,
            w_init_over: self.w_init_over,
            f_con: Weighting::from_name(&self.f_con)?,
            f_area: Weighting::from_name(&self.f_area)?,
            f_init: Weighting::from_name(&self.f_init)?,
            paper: self.paper.map(|[coverage, convergence, average]| Figures {
                coverage,
                convergence,
                average,
            }),
        })
    }
}

/// FNV-1a, 64 bits, as 16 hex digits: a file's fingerprint for telling
/// studies apart (not a defence against forgery).
pub fn fnv1a64_hex(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{hash:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_reference_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a64_hex(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(fnv1a64_hex(b"a"), "fnv1a64:af63dc4c8601ec8c");
    }

    #[test]
    fn shards_parse_as_slurm_ids_and_split_pairs_evenly() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(s, Shard { index: 2, count: 3 });
        assert_eq!(
            (0..9).filter(|&p| s.holds(p)).collect::<Vec<_>>(),
            [1, 4, 7]
        );
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
