//! `rlcontrol run` on a sweep file: every cell of the `[sweep]` table in turn, each with its
//! seeded runs in parallel → `sweep.csv` (one row per cell, run and trial), `sweep.json` (the
//! final metrics of every cell with 95% intervals) and plots of the final metrics against the
//! swept values and of every cell's learning curve.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use rlcontrol::Termination;
use rlcontrol::eval::MeanInterval;
use rlcontrol::experiment::{ExperimentResult, Metric, PlotFormat, Sweep, SweepResult};
use rlcontrol::files::write_atomically;
use rlcontrol_plot::{LineChart, Series, write_line_chart};
use serde_json::json;

use super::run::RunArgs;
use crate::format::{Table, number};
use crate::progress::Bar;

/// The most cells whose learning curves share one chart.
const MAX_CURVES: usize = 12;

/// The metrics a sweep's charts and text show: tabular `q_error`, `wrong_actions` and
/// `return`; online `greedy_return`.
fn shown_metrics(sweep: &Sweep) -> Vec<&'static str> {
    match &sweep.cells()[0].experiment {
        rlcontrol::experiment::Experiment::Tabular(_) => vec!["q_error", "wrong_actions", "return"],
        _ => vec!["greedy_return"],
    }
}

fn files(sweep: &Sweep, directory: &Path, plots: &[PlotFormat]) -> Vec<PathBuf> {
    let mut files = vec![directory.join("sweep.csv"), directory.join("sweep.json")];
    for metric in shown_metrics(sweep) {
        for format in plots {
            let ext = format.extension();
            files.push(directory.join(format!("sweep-{metric}.{ext}")));
            if sweep.cells().len() <= MAX_CURVES {
                files.push(directory.join(format!("sweep-curves-{metric}.{ext}")));
            }
        }
    }
    files
}

/// Runs (or with `--dry-run` lists) a sweep file into `directory`.
pub fn run(
    args: &RunArgs,
    path: &Path,
    mut sweep: Sweep,
    directory: PathBuf,
    plots: Vec<PlotFormat>,
) -> Result<ExitCode> {
    sweep
        .override_counts(args.runs, args.trials, args.seed)
        .with_context(|| path.display().to_string())?;
    let outputs = files(&sweep, &directory, &plots);
    if args.dry_run {
        let mut table = Table::new(vec!["cell".into(), "settings".into(), "runs".into()]);
        for cell in sweep.cells() {
            table.row(vec![
                cell.index.to_string(),
                cell.label(),
                cell.runs().to_string(),
            ]);
        }
        print!("{}", table.render());
        println!(
            "{} cells, {} trials; would write: {}",
            sweep.cells().len(),
            sweep.total_trials(),
            outputs
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
        return Ok(ExitCode::SUCCESS);
    }
    if !args.overwrite {
        if let Some(existing) = outputs.iter().find(|f| f.exists()) {
            bail!(
                "{} exists; pass --overwrite to replace earlier results, or choose another --out",
                existing.display()
            );
        }
    }
    let mut bar = Bar::trials(sweep.total_trials() as u64, "trials");
    let start = Instant::now();
    let result = sweep
        .run(&mut bar)
        .with_context(|| path.display().to_string())?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&directory)
        .with_context(|| format!("cannot create {}", directory.display()))?;
    write_atomically(directory.join("sweep.csv"), result.table_csv().as_bytes())?;
    let mut summary = result.summary();
    summary["seconds"] = json!(seconds);
    summary["output"] = json!(directory.display().to_string());
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    write_atomically(directory.join("sweep.json"), text.as_bytes())?;
    for format in &plots {
        write_plots(&sweep, &result, &directory, format.extension())?;
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{}", text_summary(&sweep, &result, seconds));
        println!(
            "wrote: sweep.csv, sweep.json and {} plots in {}",
            outputs.len() - 2,
            directory.display()
        );
    }
    if result.termination == Termination::Stopped {
        eprintln!(
            "interrupted after {} of {} cells: results so far written to {}",
            result.results.len(),
            sweep.cells().len(),
            directory.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn interval_text(m: &Option<MeanInterval>) -> String {
    m.map_or("-".into(), |m| {
        format!(
            "{} [{}, {}]",
            number(m.mean),
            number(m.lower),
            number(m.upper)
        )
    })
}

fn text_summary(sweep: &Sweep, result: &SweepResult, seconds: f64) -> String {
    let mut text = format!(
        "{}: {} cells, {} trials in {seconds:.2} s{}\n",
        sweep.cells()[0].experiment.title(),
        result.results.len(),
        sweep.total_trials(),
        if result.termination == Termination::Stopped {
            " (stopped)"
        } else {
            ""
        }
    );
    let tabular = matches!(result.results.first(), Some(ExperimentResult::Tabular(_)));
    let mut header = vec!["cell".to_string()];
    header.extend(result.paths.iter().cloned());
    if tabular {
        header.extend(
            [
                "final ‖Q − Q*‖∞",
                "optimal at end",
                "all optimal by trial",
                "optimal from (mean)",
            ]
            .map(String::from),
        );
    } else {
        header.extend(["final greedy return, 95% CI", "runs reaching"].map(String::from));
    }
    let mut table = Table::new(header);
    let finals = result.finals(if tabular { "q_error" } else { "greedy_return" });
    for ((cell, r), last) in result.cells.iter().zip(&result.results).zip(&finals) {
        let mut row = vec![cell.index.to_string()];
        row.extend(cell.values.iter().map(|(_, v)| match v {
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        }));
        match r {
            ExperimentResult::Tabular(r) => {
                let o = &r.optimality;
                row.extend([
                    last.map_or("-".into(), |m| number(m.mean)),
                    format!("{} of {}", o.runs_optimal_at_end, r.runs.len()),
                    o.max_first_optimal.map_or("-".into(), |t| t.to_string()),
                    o.mean_optimal_from
                        .map_or("-".into(), |t| format!("{t:.1}")),
                ]);
            }
            ExperimentResult::Control(r) => row.extend([
                interval_text(last),
                format!("{} of {}", r.runs_reaching, r.runs.len()),
            ]),
            _ => {}
        }
        table.row(row);
    }
    text.push_str(&table.render());
    if let Some(ExperimentResult::Control(first)) = result.results.first() {
        text.push_str(&format!("reference return {}\n", number(first.reference)));
    }
    text
}

/// The swept value of a cell as a number (the chart's x), when it is one.
fn numeric(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(v) => Some(*v),
        toml::Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
}

fn metric_label(metric: &str) -> String {
    Metric::ALL.iter().find(|m| m.name() == metric).map_or_else(
        || "greedy return from the test state".into(),
        |m| m.label().into(),
    )
}

/// Per metric: the final value against the first swept setting (one line per combination of
/// the others), and every cell's learning curve when there are few cells.
fn write_plots(sweep: &Sweep, result: &SweepResult, directory: &Path, ext: &str) -> Result<()> {
    let first = &result.paths[0];
    let all_numeric = result
        .cells
        .iter()
        .all(|c| numeric(&c.values[0].1).is_some());
    for metric in shown_metrics(sweep) {
        let finals = result.finals(metric);
        // Group cells by the values of the other settings, in cell order.
        let mut groups: Vec<(String, Series)> = Vec::new();
        for (k, cell) in result.cells.iter().enumerate() {
            let Some(m) = finals[k] else { continue };
            let rest: Vec<String> = cell.values[1..]
                .iter()
                .map(|(p, v)| format!("{p} = {v}"))
                .collect();
            let label = if rest.is_empty() {
                metric.to_string()
            } else {
                rest.join(", ")
            };
            let x = if all_numeric {
                numeric(&cell.values[0].1).expect("checked numeric")
            } else {
                k as f64
            };
            let position = match groups.iter().position(|(l, _)| *l == label) {
                Some(p) => p,
                None => {
                    groups.push((
                        label.clone(),
                        Series {
                            label,
                            x: vec![],
                            mean: vec![],
                            band: Some((vec![], vec![])),
                        },
                    ));
                    groups.len() - 1
                }
            };
            let series = &mut groups[position].1;
            series.x.push(x);
            series.mean.push(m.mean);
            if let Some((lower, upper)) = &mut series.band {
                lower.push(m.lower);
                upper.push(m.upper);
            }
        }
        let chart = LineChart {
            title: format!(
                "{} after the last trial (mean, 95% CI)",
                metric_label(metric)
            ),
            x_label: if all_numeric {
                first.clone()
            } else {
                "cell".into()
            },
            y_label: metric_label(metric),
            series: groups.into_iter().map(|(_, s)| s).collect(),
            log_y: false,
        };
        write_line_chart(&chart, &directory.join(format!("sweep-{metric}.{ext}")))?;
        if result.cells.len() <= MAX_CURVES {
            let series = result
                .cells
                .iter()
                .zip(&result.results)
                .filter_map(|(cell, r)| {
                    let curve: &[MeanInterval] = match r {
                        ExperimentResult::Tabular(r) => {
                            r.curve(*Metric::ALL.iter().find(|m| m.name() == metric)?)
                        }
                        ExperimentResult::Control(r) => &r.greedy_return,
                        _ => return None,
                    };
                    Some(Series {
                        label: cell.label(),
                        x: (1..=curve.len()).map(|t| t as f64).collect(),
                        mean: curve.iter().map(|m| m.mean).collect(),
                        band: None,
                    })
                })
                .collect();
            let chart = LineChart {
                title: format!("{} per cell (mean of the runs)", metric_label(metric)),
                x_label: "trial".into(),
                y_label: metric_label(metric),
                series,
                log_y: false,
            };
            write_line_chart(
                &chart,
                &directory.join(format!("sweep-curves-{metric}.{ext}")),
            )?;
        }
    }
    Ok(())
}
