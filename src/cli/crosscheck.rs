//! `timplan crosscheck PRODUCT PATH_OR_PROGRAM [--machine M] [-o FILE.svg]
//! [--json]`: the path under both models (`docs/hele-shaw.md`), so that a
//! path is checked against squeeze-flow physics before it goes to a line.
//! With `--machine` the path is the program as the machine runs it. Exits 1
//! when the models differ.

use super::evaluate::{evaluation_json, fixed};
use super::model_choice::ModelChoice;
use super::{Outcome, inputs, picture};
use anyhow::{Context, Result};
use std::path::PathBuf;
use timplan::fsio;
use timplan::model::crosscheck::{self, Both, Crosscheck};
use timplan::model::{Evaluation, MODEL_VERSION, Model};
use timplan::path::Path;
use timplan::product::Product;
use timplan::report::{self, CheckpointTitle, CheckpointView};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: inputs::ProductPath,
    /// An SVG of both squeezes and where they differ.
    #[arg(short = 'o', long = "output", visible_alias = "out")]
    output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<Outcome> {
    let (product, path) = args.input.load()?;
    if let Some(out) = &args.output {
        fsio::ensure_can_write(
            out,
            &[args.input.product.as_path(), args.input.path.as_path()],
            args.force,
        )?;
    }
    let checked = Crosschecked::evaluate(&product, &path)?;
    let heuristic = &checked.heuristic;
    let Both {
        h_ws, s_ws, h, s, ..
    } = &checked.both;
    let (h, s, check) = (*h, *s, checked.both.check.clone());
    if args.json {
        let mut json = checked.json();
        json["model_version"] = MODEL_VERSION.into();
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print!("{}", text(&product.name, &check, &h, &s));
    }
    if let Some(out) = &args.output {
        let mut scene = picture::scene(&product, heuristic, Some((&path, h_ws, &h)));
        let title = format!(
            "{}: heuristic, then Hele-Shaw, then where they differ (per gap)",
            product.name
        );
        scene.title = &title;
        let diffs: Vec<(Vec<f64>, Vec<bool>)> = h_ws
            .squeeze
            .checkpoints
            .iter()
            .zip(&s_ws.squeeze.checkpoints)
            .map(|(a, b)| {
                let dm = a
                    .m_comp
                    .iter()
                    .zip(&b.m_comp)
                    .map(|(x, y)| (x - y).abs())
                    .collect();
                let wet_in_one = a
                    .m_comp
                    .iter()
                    .zip(&b.m_comp)
                    .map(|(x, y)| (*x >= 0.5) != (*y >= 0.5))
                    .collect();
                (dm, wet_in_one)
            })
            .collect();
        for cp in &s_ws.squeeze.checkpoints {
            scene.checkpoints.push(CheckpointView {
                gap_mm: cp.gap_mm,
                coverage: &cp.m_comp,
                voids: &cp.voids,
            });
        }
        for (cp, (dm, wet_in_one)) in s_ws.squeeze.checkpoints.iter().zip(&diffs) {
            scene.checkpoints.push(CheckpointView {
                gap_mm: cp.gap_mm,
                coverage: dm,
                voids: wet_in_one,
            });
        }
        scene.legend = legend(&check, &h, &s);
        let gap = |prefix: &str, cp: &timplan::model::Checkpoint| CheckpointTitle {
            title: format!("{prefix} gap {} mm", report::style::num(cp.gap_mm, 3)),
            marked: ["void cell", "void cells"],
        };
        let titles: Vec<CheckpointTitle> = (h_ws.squeeze.checkpoints.iter())
            .map(|cp| gap("Heuristic, squeezed to", cp))
            .chain(
                s_ws.squeeze
                    .checkpoints
                    .iter()
                    .map(|cp| gap("Hele-Shaw, squeezed to", cp)),
            )
            .chain(s_ws.squeeze.checkpoints.iter().map(|cp| CheckpointTitle {
                marked: ["cell wet in one model only", "cells wet in one model only"],
                ..gap("Difference at", cp)
            }))
            .collect();
        let svg = report::render_svg_titled(&scene, &titles)?;
        fsio::write_atomic(out, svg.as_bytes(), args.force)
            .with_context(|| format!("writing {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(if check.agree {
        Outcome::Ok
    } else {
        Outcome::Refused
    })
}

/// One path under both models of a product, and the heuristic model (for
/// the picture).
pub struct Crosschecked {
    pub heuristic: Model,
    pub both: Both,
}

impl Crosschecked {
    pub fn evaluate(product: &Product, path: &Path) -> Result<Crosschecked> {
        let heuristic = Model::new(product, ModelChoice::Heuristic.options());
        let hele_shaw = crosscheck::hele_shaw_of(&heuristic);
        let both = Both::evaluate(&heuristic, &hele_shaw, path)?;
        Ok(Crosschecked { heuristic, both })
    }

    /// The one-line summary `optimize` prints for its best path.
    pub fn summary_line(&self) -> String {
        format!("  cross-check (Hele-Shaw): {}\n", self.summary())
    }

    /// IoU, both coverages and objectives, and the verdict, in words.
    pub fn summary(&self) -> String {
        let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
        let Both { h, s, check, .. } = &self.both;
        let verdict = if check.agree {
            "agree".to_string()
        } else {
            format!("DIFFER ({})", check.differences.join("; "))
        };
        format!(
            "IoU {}, coverage {} heuristic / {} Hele-Shaw, objective {} / {}: {verdict}",
            fixed(check.min_iou(), 3),
            pct(h.metrics.coverage),
            pct(s.metrics.coverage),
            fixed(h.objective, 4),
            fixed(s.objective, 4)
        )
    }

    /// The `crosscheck` object of JSON outputs.
    pub fn json(&self) -> serde_json::Value {
        let Both { h, s, check, .. } = &self.both;
        serde_json::json!({
            "verdict": if check.agree { "agree" } else { "differ" },
            "differences": check.differences,
            "differ_in": check.differ_in,
            "checkpoints": check.checkpoints,
            "heuristic": evaluation_json(h),
            "hele_shaw": evaluation_json(s),
        })
    }
}

fn legend(check: &Crosscheck, h: &Evaluation, s: &Evaluation) -> Vec<(String, String)> {
    let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
    vec![
        (
            "verdict".into(),
            if check.agree {
                "agree".into()
            } else {
                format!("differ: {}", check.differences.join("; "))
            },
        ),
        ("lowest IoU".into(), fixed(check.min_iou(), 3)),
        (
            "coverage".into(),
            format!(
                "{} heuristic, {} Hele-Shaw",
                pct(h.metrics.coverage),
                pct(s.metrics.coverage)
            ),
        ),
        (
            "objective".into(),
            format!(
                "{} heuristic, {} Hele-Shaw",
                fixed(h.objective, 4),
                fixed(s.objective, 4)
            ),
        ),
        (
            "difference panels".into(),
            "|ΔM| as coverage; hatched: wetted (M ≥ 0.5) under one model only".into(),
        ),
    ]
}

fn text(name: &str, check: &Crosscheck, h: &Evaluation, s: &Evaluation) -> String {
    let mut out = format!(
        "{name}: cross-check, heuristic against Hele-Shaw (model version {MODEL_VERSION})\n"
    );
    for cp in &check.checkpoints {
        out += &format!(
            "  gap {} mm: IoU of the wetted cells {}, mean |ΔM| {}\n",
            cp.gap_mm,
            fixed(cp.iou, 4),
            fixed(cp.mean_abs_dm, 4)
        );
    }
    let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
    let ratio = |r: Option<f64>| r.map_or("n/a".into(), |r| fixed(r, 4));
    out += &format!("  {:<16} {:>12} {:>12}\n", "", "heuristic", "Hele-Shaw");
    let (a, b) = (&h.metrics, &s.metrics);
    for (k, x, y) in [
        ("coverage", pct(a.coverage), pct(b.coverage)),
        ("taboo", pct(a.taboo), pct(b.taboo)),
        ("voids", pct(a.void), pct(b.void)),
        (
            "overflow ratio",
            ratio(a.overflow_ratio),
            ratio(b.overflow_ratio),
        ),
        ("objective", fixed(h.objective, 6), fixed(s.objective, 6)),
    ] {
        out += &format!("  {k:<16} {x:>12} {y:>12}\n");
    }
    if check.agree {
        out += "  verdict: agree\n";
    } else {
        out += "  verdict: DIFFER\n";
        for d in &check.differences {
            out += &format!("    - {d}\n");
        }
    }
    out
}
