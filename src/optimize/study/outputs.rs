//! The study's files for people and scripts: `study.csv` (every figure at
//! full precision, Rust's shortest round-trip formatting), `study.md` (the
//! paper's appendix layout, best values bold) and `study.svg` (the three
//! figures per configuration, ours beside the paper's). Each also reports
//! the cross-check of every configuration's best run (`docs/hele-shaw.md`),
//! from the journal's lines like every other figure. Each is a function
//! of `study.json` and `runs.jsonl` alone, so one machine and a merge of
//! shards write the same bytes.

use super::grid::StudyConfig;
use super::identity::StudyHeader;
use super::journal::RunCrosscheck;
use super::summary::{ConfigSummary, best_configs};
use crate::report::{Align, BarChart, BarSeries, Table, bar_chart_svg};

/// `study.csv`: one row per configuration.
pub fn study_csv(configs: &[StudyConfig], summaries: &[ConfigSummary]) -> String {
    let mut out = String::from(
        "config,label,w_comp_tab,w_void_area,w_void_bin,w_init_over,f_con,f_area,f_init,\
         runs,converged_runs,mean_coverage,convergence_ratio,average_performance,\
         mean_overflow_ratio,mean_void,mean_taboo,best_run,best_objective,best_coverage,\
         hele_shaw_objective,hele_shaw_coverage,crosscheck_iou,crosscheck_verdict,\
         crosscheck_differ_in,paper_coverage,paper_convergence,paper_average\n",
    );
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for (c, s) in configs.iter().zip(summaries) {
        let paper = c.paper;
        let best = s.best.as_ref();
        let cross = best.and_then(|b| b.crosscheck.as_ref());
        let fields = [
            (s.config + 1).to_string(),
            csv_text(&c.name(s.config)),
            c.w_comp_tab.to_string(),
            c.w_void_area.to_string(),
            c.w_void_bin.to_string(),
            c.w_init_over.to_string(),
            c.f_con.name().to_string(),
            c.f_area.name().to_string(),
            c.f_init.name().to_string(),
            s.runs.to_string(),
            s.converged_runs.to_string(),
            s.mean_coverage.to_string(),
            s.convergence_ratio.to_string(),
            s.average_performance.to_string(),
            opt(s.mean_overflow_ratio),
            s.mean_void.to_string(),
            s.mean_taboo.to_string(),
            best.map(|b| b.run.to_string()).unwrap_or_default(),
            opt(best.map(|b| b.objective)),
            opt(best.map(|b| b.coverage)),
            opt(cross.map(|x| x.objective)),
            opt(cross.map(|x| x.coverage)),
            opt(cross.map(|x| x.iou)),
            cross.map(|x| verdict(x).to_string()).unwrap_or_default(),
            cross.map(|x| x.differ_in.join(";")).unwrap_or_default(),
            opt(paper.map(|p| p.coverage)),
            opt(paper.map(|p| p.convergence)),
            opt(paper.map(|p| p.average)),
        ];
        out += &fields.join(",");
        out.push('\n');
    }
    out
}

fn verdict(cross: &RunCrosscheck) -> &'static str {
    if cross.agree { "agree" } else { "differ" }
}

/// RFC 4180 quoting when the text needs it.
fn csv_text(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// `study.md`: the appendix's columns, ours then the paper's figures; the
/// best value of each figure column bold.
pub fn study_markdown(
    header: &StudyHeader,
    configs: &[StudyConfig],
    summaries: &[ConfigSummary],
) -> String {
    let id = &header.identity;
    let with_paper = configs.iter().any(|c| c.paper.is_some());
    let mut headers = vec![
        "#",
        "w_comp,tab",
        "w_voidArea",
        "w_voidBin",
        "w_init,over",
        "f_con",
        "f_area",
        "f_init",
        "coverage",
        "convergence",
        "average",
    ];
    if with_paper {
        headers.extend(["paper coverage", "paper convergence", "paper average"]);
    }
    let mut table = Table::new(&headers).numbers_from(1);
    for column in 5..8 {
        table = table.align(column, Align::Left);
    }
    let ours: [fn(&ConfigSummary) -> f64; 3] = [
        |s| s.mean_coverage,
        |s| s.convergence_ratio,
        |s| s.average_performance,
    ];
    let our_top = ours.map(|f| summaries.iter().map(f).fold(f64::NEG_INFINITY, f64::max));
    let paper_of = |c: &StudyConfig| c.paper.map(|p| [p.coverage, p.convergence, p.average]);
    let paper_top = (0..3).map(|k| {
        configs
            .iter()
            .filter_map(|c| paper_of(c).map(|p| p[k]))
            .fold(f64::NEG_INFINITY, f64::max)
    });
    let paper_top: Vec<f64> = paper_top.collect();
    let bold = |text: String, best: bool| if best { format!("**{text}**") } else { text };
    for (c, s) in configs.iter().zip(summaries) {
        let mut row = vec![
            c.name(s.config),
            c.w_comp_tab.to_string(),
            c.w_void_area.to_string(),
            c.w_void_bin.to_string(),
            c.w_init_over.to_string(),
            c.f_con.name().to_string(),
            c.f_area.name().to_string(),
            c.f_init.name().to_string(),
        ];
        for (k, f) in ours.iter().enumerate() {
            row.push(bold(format!("{:.3}", f(s)), f(s) == our_top[k]));
        }
        if with_paper {
            match paper_of(c) {
                Some(p) => {
                    for k in 0..3 {
                        row.push(bold(format!("{:.2}", p[k]), p[k] == paper_top[k]));
                    }
                }
                None => row.extend(["".to_string(), "".to_string(), "".to_string()]),
            }
        }
        table.push(row);
    }

    let title = header.title.as_deref().unwrap_or("Hyper-parameter study");
    let mut out = format!("# {title}\n\n");
    out += &format!(
        "Product {:?} ({}), grid {}; {} runs × {} evaluations per configuration, \
         K = {}..{} segments, seed {}; timplan {}.\n\n",
        id.product_name,
        id.product_hash,
        id.grid_hash,
        id.runs,
        id.evals,
        id.segments[0],
        id.segments[1],
        id.seed,
        id.timplan_version
    );
    out += &table.to_markdown();
    out += "\nCoverage: mean over the runs of the best path's coverage; convergence: \
            share of runs whose best path converged (coverage ≥ 80 %, taboo ≤ 1 %, \
            voids ≤ 5 %); average: their mean. Bold: the best value of each column.\n";
    let names = |indices: Vec<usize>| {
        indices
            .iter()
            .map(|&i| format!("#{}", configs[i].name(i)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    out += &crosscheck_markdown(configs, summaries);
    let best = best_configs(summaries);
    if let Some(&b) = best.first() {
        out += &format!(
            "\nBest average performance: {} ({:.3}).",
            names(best.clone()),
            summaries[b].average_performance
        );
    }
    if with_paper {
        let top = paper_top[2];
        let paper_best: Vec<usize> = (0..configs.len())
            .filter(|&i| paper_of(&configs[i]).is_some_and(|p| p[2] == top))
            .collect();
        out += &format!(" The paper's: {} ({top:.2}).", names(paper_best));
    }
    out.push('\n');
    out
}

/// The table of each configuration's best run under both models.
fn crosscheck_markdown(configs: &[StudyConfig], summaries: &[ConfigSummary]) -> String {
    let mut table = Table::new(&[
        "#",
        "best run",
        "objective",
        "objective (Hele-Shaw)",
        "coverage",
        "coverage (Hele-Shaw)",
        "lowest IoU",
        "verdict",
    ])
    .numbers_from(1)
    .align(7, Align::Left);
    let dash = || "–".to_string();
    for (c, s) in configs.iter().zip(summaries) {
        let mut row = vec![c.name(s.config)];
        match &s.best {
            None => row.extend(std::iter::repeat_with(dash).take(7)),
            Some(b) => {
                row.extend([b.run.to_string(), format!("{:.4}", b.objective)]);
                match &b.crosscheck {
                    None => row.extend([dash(), format!("{:.3}", b.coverage), dash(), dash()]),
                    Some(x) => row.extend([
                        format!("{:.4}", x.objective),
                        format!("{:.3}", b.coverage),
                        format!("{:.3}", x.coverage),
                        format!("{:.3}", x.iou),
                    ]),
                }
                row.push(match &b.crosscheck {
                    None => "not cross-checked".into(),
                    Some(x) if x.agree => "agree".into(),
                    Some(x) => format!("differ: {}", x.differ_in.join(", ")),
                });
            }
        }
        table.push(row);
    }
    let mut out = String::from(
        "\n## Cross-check of each configuration's best run\n\n\
         The best run by the optimizer's rule (converged first, then the lowest objective), \
         its path evaluated again under the Hele-Shaw model (`docs/hele-shaw.md`) with the \
         configuration's weights.\n\n",
    );
    out += &table.to_markdown();
    out
}

/// `study.svg`: a grouped bar chart, per configuration our three figures
/// each followed by the paper's.
pub fn study_svg(
    header: &StudyHeader,
    configs: &[StudyConfig],
    summaries: &[ConfigSummary],
) -> String {
    let id = &header.identity;
    let with_paper = configs.iter().any(|c| c.paper.is_some());
    let figure = |label: &str, ours: fn(&ConfigSummary) -> f64, paper: fn(&[f64; 3]) -> f64| {
        let mut series = vec![BarSeries {
            label: label.to_string(),
            values: summaries.iter().map(|s| Some(ours(s))).collect(),
        }];
        if with_paper {
            series.push(BarSeries {
                label: format!("{label} (paper)"),
                values: configs
                    .iter()
                    .map(|c| {
                        c.paper
                            .map(|p| paper(&[p.coverage, p.convergence, p.average]))
                    })
                    .collect(),
            });
        }
        series
    };
    let mut series = figure("mean coverage", |s| s.mean_coverage, |p| p[0]);
    series.extend(figure(
        "convergence ratio",
        |s| s.convergence_ratio,
        |p| p[1],
    ));
    series.extend(figure(
        "average performance",
        |s| s.average_performance,
        |p| p[2],
    ));
    // A dark and light pair, like ours and the paper's: the best run's
    // coverage under each model.
    series.push(BarSeries {
        label: "best run's coverage".into(),
        values: summaries
            .iter()
            .map(|s| s.best.as_ref().map(|b| b.coverage))
            .collect(),
    });
    series.push(BarSeries {
        label: "best run's coverage (Hele-Shaw)".into(),
        values: summaries
            .iter()
            .map(|s| s.best.as_ref().and_then(|b| b.crosscheck.as_ref()))
            .map(|x| x.map(|x| x.coverage))
            .collect(),
    });
    let title = header.title.clone().unwrap_or_else(|| {
        format!(
            "Study on {}: {} runs × {} evaluations per configuration",
            id.product_name, id.runs, id.evals
        )
    });
    let chart = BarChart {
        title,
        y_label: "share".into(),
        categories: summaries.iter().map(|s| format!("#{}", s.name)).collect(),
        series,
        y_range: Some([0.0, 1.0]),
    };
    bar_chart_svg(&chart)
}
