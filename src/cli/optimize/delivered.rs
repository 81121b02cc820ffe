//! How `optimize` tells what it delivers under both models
//! (`docs/optimizer.md`, "Paths that hold under physics", item 4): the
//! console, `best.json` and the report all show the delivered path's
//! metrics under the heuristic and the Hele-Shaw model, its robust score
//! `R`, how it was chosen, and, when no path is usable under both, which
//! model refuses it and why (item 5). Each cooling region's coverage
//! under both models goes with it (`docs/optimizer.md`, "Region floors"):
//! a floor must hold under each, and a pad below 80 % is warned of.

use super::Optimized;
use crate::cli::crosscheck::Crosschecked;
use crate::cli::evaluate::{fixed, floor_text};
use serde_json::{Value, json};
use timplan::model::{COVERAGE_MIN, Evaluation};
use timplan::optimize::deliver::{Delivered, limit_reasons};
use timplan::optimize::runs::Runs;
use timplan::product::{RegionCoverage, RegionMasks};

/// The delivered path on the whole product under both models, and how each
/// part chose it.
pub struct Delivery {
    /// `robust`, `heuristic` or `crosscheck`.
    pub selection: &'static str,
    pub heuristic: Evaluation,
    pub hele_shaw: Evaluation,
    /// Per part (one for a product optimized whole): its label (empty for
    /// a whole product) and its delivery, with the robust selection.
    pub parts: Vec<(String, Option<Delivered>)>,
    /// A joined product's delivered parts set against their heuristic
    /// choices on the whole product (`R`, usable of each; kept?).
    pub whole: Option<timplan::optimize::split::WholeVerdict>,
    /// With a machine, the machine's verdict on the delivered path.
    pub machine_free: bool,
    /// Each cooling region's coverage at the widest gap under the
    /// heuristic and under the Hele-Shaw model, in `Product::cooling` order.
    pub regions: [Vec<RegionCoverage>; 2],
}

impl Delivery {
    pub fn new(
        selection: &'static str,
        optimized: &Optimized,
        cross: &Crosschecked,
        machine_free: bool,
        masks: &RegionMasks,
    ) -> Delivery {
        let part = |label: String, runs: &Runs| (label, runs.delivered.as_deref().cloned());
        let (parts, whole) = match optimized {
            Optimized::Whole(runs) => (vec![part(String::new(), runs)], None),
            Optimized::Split(split) => (
                split
                    .areas
                    .iter()
                    .map(|a| part(split.label(a.index), &a.runs))
                    .collect(),
                split.whole,
            ),
        };
        Delivery {
            selection,
            heuristic: cross.both.h,
            hele_shaw: cross.both.s,
            parts,
            whole,
            machine_free,
            regions: [&cross.both.h_ws, &cross.both.s_ws]
                .map(|ws| crate::cli::picture::region_cover(masks, ws)),
        }
    }

    /// Why `e` (the model `k`, 0 heuristic, 1 Hele-Shaw) is not converged:
    /// the limits of `docs/model.md §5`, and each region below its floor
    /// by name (§4.5).
    fn reasons(&self, k: usize, e: &Evaluation) -> Vec<String> {
        let mut why = limit_reasons(&e.metrics);
        for r in self.regions[k].iter().filter(|r| r.below_floor()) {
            why.push(format!(
                "{} {} % < its floor {} %",
                r.name,
                fixed(100.0 * r.coverage, 2),
                fixed(100.0 * r.min_coverage.unwrap_or(0.0), 2)
            ));
        }
        why
    }

    /// The console's lines of each region's coverage under both models
    /// (each indented by two spaces, ending in `\n`).
    pub fn regions_text(&self) -> String {
        let [h, s] = &self.regions;
        let width = h.iter().map(|r| r.name.chars().count()).max().unwrap_or(0);
        let mut out = String::from(
            "  coverage per cooling region at the widest gap (heuristic, Hele-Shaw):\n",
        );
        for (a, b) in h.iter().zip(s) {
            let floor = floor_text(a);
            let hs_missed = if b.below_floor() && !a.below_floor() {
                " (MISSED under Hele-Shaw)"
            } else {
                ""
            };
            out += &format!(
                "    {:<width$}  {:>7} %  {:>7} %{}{hs_missed}\n",
                a.name,
                fixed(100.0 * a.coverage, 2),
                fixed(100.0 * b.coverage, 2),
                if floor.is_empty() {
                    floor
                } else {
                    format!("   {floor}")
                }
            );
        }
        out
    }

    /// `docs/optimizer.md`, "Region floors": each cooling region that the
    /// delivered path leaves below 80 % under either model, floor or not.
    pub fn region_warnings(&self) -> Vec<String> {
        let [h, s] = &self.regions;
        h.iter()
            .zip(s)
            .filter(|(a, b)| a.coverage.min(b.coverage) < COVERAGE_MIN)
            .map(|(a, b)| {
                format!(
                    "the delivered path leaves the cooling region {} at {} % under the heuristic \
                     model and {} % under Hele-Shaw, below {} %{}",
                    a.name,
                    fixed(100.0 * a.coverage, 2),
                    fixed(100.0 * b.coverage, 2),
                    fixed(100.0 * COVERAGE_MIN, 0),
                    a.min_coverage.map_or_else(
                        || " (it has no floor: min_coverage in its [[cooling]] table sets one)"
                            .to_string(),
                        |m| format!(" (its floor is {} %)", fixed(100.0 * m, 2))
                    )
                )
            })
            .collect()
    }

    /// `R = max(L_heuristic, L_hele-shaw)` of the delivered path on the
    /// whole product (the model's objective of the as-run path, with a
    /// machine).
    pub fn r(&self) -> f64 {
        self.heuristic.objective.max(self.hele_shaw.objective)
    }

    /// Converged under both models (and runnable, with a machine).
    pub fn usable(&self) -> bool {
        self.heuristic.metrics.converged && self.hele_shaw.metrics.converged && self.machine_free
    }

    /// What refuses the delivered path, each model with its reasons.
    pub fn refusals(&self) -> Vec<String> {
        let mut why = Vec::new();
        for (k, (name, e)) in [
            ("heuristic", &self.heuristic),
            ("Hele-Shaw", &self.hele_shaw),
        ]
        .into_iter()
        .enumerate()
        {
            let reasons = self.reasons(k, e);
            if !reasons.is_empty() {
                why.push(format!("the {name} model ({})", reasons.join(", ")));
            }
        }
        if !self.machine_free {
            why.push("the machine (see the machine's checks)".into());
        }
        why
    }

    pub fn json(&self) -> Value {
        // Each model's coverage per region: a floor holds under both
        // (docs/optimizer.md, "Region floors").
        let model = |e: &Evaluation, regions: &[RegionCoverage]| {
            let regions: Vec<Value> = regions
                .iter()
                .map(|r| json!({ "name": r.name, "coverage": r.coverage }))
                .collect();
            let mut v = json!({
                "objective": e.objective,
                "coverage": e.metrics.coverage,
                "void": e.metrics.void,
                "taboo": e.metrics.taboo,
                "overflow_ratio": e.metrics.overflow_ratio,
                "converged": e.metrics.converged,
                "regions": regions,
            });
            if e.terms.floor.is_some() {
                v["floors_missed"] = e.metrics.floors_missed.into();
            }
            v
        };
        let parts: Vec<Value> = self
            .parts
            .iter()
            .map(|(label, d)| {
                let mut v = match d {
                    None => json!({}),
                    Some(d) => json!({
                        "run": d.judged.run,
                        "finalist": d.judged.place,
                        "polished": d.judged.place.is_none(),
                        "r": d.judged.r,
                        "usable": d.judged.usable,
                        "heuristic_objective": d.judged.best.evaluation.objective,
                        "hele_shaw_objective": d.judged.hele_shaw.objective,
                        "candidates": d.candidates,
                        "usable_candidates": d.usable_candidates,
                        "polish": {
                            "share": d.polish.share,
                            "evaluations": d.polish.evaluations,
                            "hele_shaw_evaluations": d.polish.hele_shaw_evaluations,
                            "from": d.polish.from,
                            "to": d.polish.to,
                        },
                        "heuristic_choice": d.heuristic_choice.as_ref().map(|h| json!({
                            "run": h.run,
                            "r": h.r,
                            "usable": h.usable,
                            "heuristic_objective": h.best.evaluation.objective,
                            "hele_shaw_objective": h.hele_shaw.objective,
                        })),
                    }),
                };
                if !label.is_empty()
                    && let Some(m) = v.as_object_mut()
                {
                    m.insert("part".into(), json!(label));
                }
                v
            })
            .collect();
        json!({
            "selection": self.selection,
            "r": self.r(),
            "usable": self.usable(),
            "refused_by": self.refusals(),
            "heuristic": model(&self.heuristic, &self.regions[0]),
            "hele_shaw": model(&self.hele_shaw, &self.regions[1]),
            "parts": parts,
            "whole": self.whole.map(|w| json!({
                "delivered_r": w.delivered.0,
                "delivered_usable": w.delivered.1,
                "parts_alone_r": w.parts_alone.0,
                "parts_alone_usable": w.parts_alone.1,
                "joins_tried": w.joins_tried,
                "heuristic_choices_r": w.heuristic.0,
                "heuristic_choices_usable": w.heuristic.1,
                "delivered_kept": w.delivered_kept,
            })),
        })
    }

    /// The console's lines (each indented by two spaces, ending in `\n`).
    pub fn text(&self) -> String {
        let pct = |x: f64| format!("{} %", fixed(100.0 * x, 2));
        let model = |name: &str, e: &Evaluation| {
            format!(
                "{name}: coverage {}, voids {}, taboo {}, objective {}{}",
                pct(e.metrics.coverage),
                pct(e.metrics.void),
                pct(e.metrics.taboo),
                fixed(e.objective, 4),
                if e.metrics.converged {
                    ""
                } else {
                    ", NOT converged"
                }
            )
        };
        let mut out = format!(
            "  delivered path ({} selection), {}; {}; R = {}\n",
            self.selection,
            model("heuristic", &self.heuristic),
            model("Hele-Shaw", &self.hele_shaw),
            fixed(self.r(), 4)
        );
        for (label, d) in &self.parts {
            let Some(d) = d else { continue };
            let label = if label.is_empty() {
                String::new()
            } else {
                format!("{label}: ")
            };
            let origin = match d.judged.place {
                Some(0) => format!("run {}'s best", d.judged.run),
                Some(p) => format!("run {}'s finalist {}", d.judged.run, p + 1),
                None => format!("polished from run {}", d.judged.run),
            };
            let from = d.heuristic_choice.as_ref().map_or_else(String::new, |h| {
                format!(
                    "; the heuristic's choice (run {}) has R = {}{}",
                    h.run,
                    fixed(h.r, 4),
                    if h.usable { "" } else { ", not usable" }
                )
            });
            out += &format!(
                "  {label}{origin}: chosen among {} candidates ({} usable under both models), polish {} evaluations ({:.0} % of the budget): R {} -> {}{from}\n",
                d.candidates,
                d.usable_candidates,
                d.polish.evaluations,
                100.0 * d.polish.share,
                fixed(d.polish.from, 4),
                fixed(d.polish.to, 4),
            );
        }
        if let Some(w) = self.whole {
            out += &format!(
                "  the join chosen on the whole product among {} joins of the parts' choices: R {}{}; the parts' own delivered paths joined: {}; their heuristic choices joined: {}\n",
                w.joins_tried,
                fixed(w.delivered.0, 4),
                if w.delivered_kept {
                    " (the parts' own delivered paths)"
                } else {
                    ""
                },
                fixed(w.parts_alone.0, 4),
                fixed(w.heuristic.0, 4),
            );
        }
        if !self.usable() {
            out += &format!(
                "  NOT USABLE under both models: refused by {}\n",
                self.refusals().join("; ")
            );
        }
        out
    }

    /// The report's line: the console's lines as one cell's sentences (a
    /// table cell does not keep line breaks).
    pub fn report_line(&self) -> String {
        self.text()
            .lines()
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(". ")
    }

    /// The physical risk worth a warning: air the Hele-Shaw model traps, or
    /// a path it does not call converged (`None`: nothing to warn of).
    pub fn warning(&self) -> Option<String> {
        let s = &self.hele_shaw.metrics;
        if !s.converged {
            return Some(format!(
                "the delivered path is not converged under the Hele-Shaw model ({}); it may trap air or leave the surface dry on a real part",
                self.reasons(1, &self.hele_shaw).join(", ")
            ));
        }
        (s.void > 0.0).then(|| {
            format!(
                "the Hele-Shaw model traps {} of the cooling area as voids under the delivered path (the heuristic: {}); check the crosscheck picture before production",
                format_args!("{:.2} %", 100.0 * s.void),
                format_args!("{:.2} %", 100.0 * self.heuristic.metrics.void)
            )
        })
    }
}
