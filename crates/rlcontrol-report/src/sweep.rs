//! The files of a parameter sweep: `sweep.csv` (one row per cell, run and trial; the
//! library's [`SweepResult::table_csv`]), `sweep.json` (the cells' final metrics with 95%
//! intervals; [`SweepResult::summary`] with the run time and output directory) and, per shown
//! metric, `sweep-<metric>` (the final value against the first swept setting, one line per
//! combination of the others) and `sweep-curves-<metric>` (every cell's learning curve, when
//! there are at most [`MAX_CURVES`] cells).

use std::path::{Path, PathBuf};

use rlcontrol::eval::MeanInterval;
use rlcontrol::experiment::{Experiment, ExperimentResult, Metric, PlotFormat, Sweep, SweepResult};
use rlcontrol::files::write_atomically;
use rlcontrol_plot::{LineChart, Series, SeriesStyle, write_line_chart};
use serde_json::{Value, json};

use crate::Result;

/// The most cells whose learning curves share one chart.
pub const MAX_CURVES: usize = 12;

/// The metrics a sweep's charts show: tabular `q_error`, `wrong_actions` and `return`;
/// online `greedy_return`.
pub fn shown_metrics(sweep: &Sweep) -> Vec<&'static str> {
    match sweep.cells().first().map(|c| &c.experiment) {
        Some(Experiment::Tabular(_)) => vec!["q_error", "wrong_actions", "return"],
        _ => vec!["greedy_return"],
    }
}

/// Every file [`write_sweep`] writes into `directory`: the table and the summary first, then
/// the plots.
pub fn sweep_files(sweep: &Sweep, directory: &Path, plots: &[PlotFormat]) -> Vec<PathBuf> {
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

/// Writes the table, the summary (with `seconds` and the directory) and the plots of a
/// sweep's result into `directory` (created if needed); returns the summary.
pub fn write_sweep(
    sweep: &Sweep,
    result: &SweepResult,
    directory: &Path,
    seconds: f64,
    plots: &[PlotFormat],
) -> Result<Value> {
    write_sweep_into(sweep, result, directory, directory, seconds, plots)
}

/// The summary [`write_sweep`] writes to `sweep.json`: the cells' final metrics, `seconds` and
/// the output `directory`.
pub fn sweep_summary(result: &SweepResult, directory: &Path, seconds: f64) -> Value {
    let mut summary = result.summary();
    summary["seconds"] = json!(seconds);
    summary["output"] = json!(directory.display().to_string());
    summary
}

/// Writes the files of [`write_sweep`] into `into` (created if needed), with the summary
/// naming `directory` as the output: `into` is a staging directory whose complete files the
/// caller then moves into `directory`, so that earlier results there stay whole until the new
/// ones are. Returns the summary.
pub fn write_sweep_into(
    sweep: &Sweep,
    result: &SweepResult,
    into: &Path,
    directory: &Path,
    seconds: f64,
    plots: &[PlotFormat],
) -> Result<Value> {
    std::fs::create_dir_all(into).map_err(|e| rlcontrol::Error::io("create", into, e))?;
    write_atomically(into.join("sweep.csv"), result.table_csv().as_bytes())?;
    let summary = sweep_summary(result, directory, seconds);
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    write_atomically(into.join("sweep.json"), text.as_bytes())?;
    for format in plots {
        write_plots(sweep, result, into, format.extension())?;
    }
    Ok(summary)
}

/// The swept value of a cell as a number (the chart's x), when it is one.
fn numeric(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(v) => Some(*v),
        toml::Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
}

/// What a metric column measures, for axes and titles.
pub fn metric_label(metric: &str) -> String {
    Metric::ALL.iter().find(|m| m.name() == metric).map_or_else(
        || "greedy return from the test state".into(),
        |m| m.label().into(),
    )
}

/// A metric named in words, for legends: `q_error` is the largest error of Q.
pub fn metric_words(metric: &str) -> String {
    match Metric::ALL.iter().find(|m| m.name() == metric) {
        Some(Metric::QError) => "largest error of Q against Q*, ‖Q − Q*‖∞".into(),
        _ => metric_label(metric),
    }
}

fn write_plots(sweep: &Sweep, result: &SweepResult, directory: &Path, ext: &str) -> Result<()> {
    let Some(first) = result.paths.first() else {
        return Ok(());
    };
    let all_numeric = result
        .cells
        .iter()
        .all(|c| numeric(&c.values[0].1).is_some());
    for metric in shown_metrics(sweep) {
        let finals = result.finals(metric);
        // Cells grouped by the values of the other settings, in cell order.
        let mut groups: Vec<(String, Series)> = Vec::new();
        for (k, cell) in result.cells.iter().enumerate() {
            let Some(m) = finals[k] else { continue };
            let rest: Vec<String> = cell.values[1..]
                .iter()
                .map(|(p, v)| format!("{p} = {v}"))
                .collect();
            let label = if rest.is_empty() {
                metric_words(metric)
            } else {
                rest.join(", ")
            };
            let x = match numeric(&cell.values[0].1) {
                Some(x) if all_numeric => x,
                _ => k as f64,
            };
            let position = match groups.iter().position(|(l, _)| *l == label) {
                Some(p) => p,
                None => {
                    let series = Series {
                        label: label.clone(),
                        x: vec![],
                        mean: vec![],
                        band: Some((vec![], vec![])),
                        // The swept values are discrete: markers, no line between them.
                        style: SeriesStyle::Markers,
                    };
                    groups.push((label, series));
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
                        style: SeriesStyle::Line,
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
