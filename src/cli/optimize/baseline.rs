//! `optimize --machine M --baseline DIR/best.json` (issue 14, Report: "what
//! the machine cost"): the best path of an earlier machine-free optimize of
//! the same product, read from its `best.json`, so that the console, the
//! report and `best.json` set the machine-aware result beside it.

use crate::cli::evaluate::fixed;
use anyhow::{Result, bail};
use serde_json::{Value, json};
use std::path::{Path as FsPath, PathBuf};
use timplan::model::Evaluation;
use timplan::optimize::runs::RunsConfig;
use timplan::product::Product;
use timplan::report;

/// The machine-free result that the machine-aware one is compared with.
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    pub file: PathBuf,
    pub objective: f64,
    pub coverage: f64,
    pub overflow_ratio: Option<f64>,
    /// Its seed, runs and evaluations per run, where it says.
    pub seed: Option<u64>,
    pub runs: Option<u64>,
    pub evals: Option<u64>,
}

/// What `--baseline` takes, for the messages.
const WHAT_IT_TAKES: &str = "--baseline takes the best.json of an earlier timplan optimize of the same product without --machine";

impl Baseline {
    /// Reads `file` as the best.json of a machine-free optimize of
    /// `product`; every way it can fail names the file and says why.
    pub fn read(file: &FsPath, product: &Product) -> Result<Baseline> {
        let name = file.display();
        let text = match std::fs::read_to_string(file) {
            Ok(text) => text,
            Err(e) => bail!("{name}: cannot read the baseline: {e}; {WHAT_IT_TAKES}"),
        };
        let value: Value = match serde_json::from_str(&text) {
            Ok(value) => value,
            Err(e) => bail!("{name}: not JSON ({e}); {WHAT_IT_TAKES}"),
        };
        let Some(of) = value.get("product").and_then(Value::as_str) else {
            bail!(
                "{name}: has no \"product\" name, so it is no best.json of optimize; {WHAT_IT_TAKES}"
            );
        };
        if of != product.name {
            bail!(
                "{name}: the baseline is a result for the product \"{of}\", not \"{}\"; {WHAT_IT_TAKES}",
                product.name
            );
        }
        if let Some(machine) = value.get("machine").filter(|m| !m.is_null()) {
            let profile = machine
                .get("profile")
                .and_then(Value::as_str)
                .unwrap_or("?");
            bail!("{name}: the baseline was optimized for the machine {profile}; {WHAT_IT_TAKES}");
        }
        let metrics = value.get("metrics");
        let number = |key: &str| metrics.and_then(|m| m.get(key)).and_then(Value::as_f64);
        let (Some(objective), Some(coverage)) = (number("objective"), number("coverage")) else {
            bail!("{name}: has no metrics.objective and metrics.coverage; {WHAT_IT_TAKES}");
        };
        let config = |key: &str| {
            value
                .get("config")
                .and_then(|c| c.get(key))
                .and_then(Value::as_u64)
        };
        Ok(Baseline {
            file: file.to_path_buf(),
            objective,
            coverage,
            overflow_ratio: number("overflow_ratio"),
            seed: config("seed"),
            runs: config("runs"),
            evals: config("evals"),
        })
    }

    /// best.json's `machine.baseline`.
    pub fn json(&self) -> Value {
        json!({
            "objective": self.objective,
            "coverage": self.coverage,
            "overflow_ratio": self.overflow_ratio,
            "file": self.file.display().to_string(),
        })
    }

    /// The console's line: what the machine cost.
    pub fn cost_line(&self, best: &Evaluation) -> String {
        format!(
            "machine cost: coverage {} % vs {} % without the machine; objective {} vs {}",
            fixed(100.0 * best.metrics.coverage, 2),
            fixed(100.0 * self.coverage, 2),
            fixed(best.objective, 6),
            fixed(self.objective, 6)
        )
    }

    /// Its configuration in words, and whether it is this run's.
    fn about(&self, config: &RunsConfig) -> String {
        let known = |x: Option<u64>| x.map_or_else(|| "?".to_string(), |x| x.to_string());
        let about = format!(
            "seed {}, {} runs × {} evaluations",
            known(self.seed),
            known(self.runs),
            known(self.evals)
        );
        let same = self.seed == Some(config.seed)
            && self.runs == Some(config.runs as u64)
            && self.evals == Some(config.evaluations as u64);
        if same {
            format!("{about}, as this run")
        } else {
            format!(
                "{about}; this run: seed {}, {} × {}, so the comparison is not like for like",
                config.seed, config.runs, config.evaluations
            )
        }
    }

    /// The report's view.
    pub fn report(&self, config: &RunsConfig) -> report::Baseline {
        report::Baseline {
            file: self.file.display().to_string(),
            about: self.about(config),
            objective: self.objective,
            coverage: self.coverage,
            overflow_ratio: self.overflow_ratio,
        }
    }
}

/// The report's sentence when no baseline was given.
pub fn how_to_compare(product_file: &FsPath, config: &RunsConfig) -> String {
    format!(
        "To see what the machine cost, optimize without it on the same seed \
         (timplan optimize {} --seed {} --runs {} --evals {} -o DIR0) and add \
         --baseline DIR0/best.json to this command.",
        product_file.display(),
        config.seed,
        config.runs,
        config.evaluations
    )
}
