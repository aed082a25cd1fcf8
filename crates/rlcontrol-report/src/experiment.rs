//! The files of one experiment — `runs.csv`, `aggregate.csv`, for an online experiment
//! `finals.csv` (the measures of each run's final policy), `summary.json` and a plot per
//! metric — and the comparison plots of several experiments of a family.
//!
//! ```no_run
//! use rlcontrol::experiment::{Experiment, PlotFormat};
//! use rlcontrol::observe::NoObserver;
//! use rlcontrol_report::experiment::{Outcome, write_experiment};
//!
//! let Experiment::Tabular(config) = Experiment::from_file("experiments/q_learning_cleaning_robot.toml")? else {
//!     unreachable!()
//! };
//! let mdp = config.model()?;
//! let result = config.run(&mut NoObserver)?;
//! let outcome = Outcome::Tabular { config: &config, gamma: mdp.gamma(), result: &result };
//! let summary = write_experiment("out/q".as_ref(), &outcome, 0.0, &[PlotFormat::Svg])?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use rlcontrol::experiment::{
    ControlExperiment, ControlResult, Metric, PlotFormat, TabularExperiment, TabularResult,
};
use rlcontrol::files::write_atomically;
use rlcontrol_plot::{LineChart, Series, write_line_chart, write_time_series};
use serde_json::{Value, json};

use crate::Result;
use crate::charts::{curve_chart, curve_series, reference_series, trajectory};

/// A finished experiment with its settings, as the writers need it.
#[derive(Debug, Clone, Copy)]
pub enum Outcome<'a> {
    /// A tabular experiment, the discount factor of its model and its result.
    Tabular {
        /// The experiment's settings.
        config: &'a TabularExperiment,
        /// γ of its model (for the summary).
        gamma: f64,
        /// What it produced.
        result: &'a TabularResult,
    },
    /// An online experiment and its result.
    Control {
        /// The experiment's settings.
        config: &'a ControlExperiment,
        /// What it produced.
        result: &'a ControlResult,
    },
}

/// The family of an experiment, which decides its plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Tabular learning on a finite MDP: one plot per [`Metric`].
    Tabular,
    /// Online learning on a continuous system: the greedy return and the trajectory.
    Control,
}

impl Family {
    /// The names of the plots one experiment of the family writes.
    pub fn plot_names(self) -> Vec<&'static str> {
        match self {
            Family::Tabular => Metric::ALL.iter().map(|m| m.name()).collect(),
            Family::Control => vec!["greedy_return", "trajectory"],
        }
    }

    /// The names of the comparison charts of several experiments of the family.
    pub fn comparison_names(self) -> Vec<&'static str> {
        match self {
            Family::Tabular => Metric::ALL.iter().map(|m| m.name()).collect(),
            Family::Control => vec!["greedy_return"],
        }
    }
}

impl Outcome<'_> {
    /// The family of the experiment.
    pub fn family(&self) -> Family {
        match self {
            Outcome::Tabular { .. } => Family::Tabular,
            Outcome::Control { .. } => Family::Control,
        }
    }

    /// The experiment's title.
    pub fn title(&self) -> String {
        match self {
            Outcome::Tabular { config, .. } => config.title(),
            Outcome::Control { config, .. } => config.title(),
        }
    }
}

/// Every file [`write_experiment`] writes into `directory` for an experiment of `family`.
pub fn experiment_files(directory: &Path, family: Family, plots: &[PlotFormat]) -> Vec<PathBuf> {
    let mut files = ["runs.csv", "aggregate.csv", "summary.json"]
        .map(|f| directory.join(f))
        .to_vec();
    if family == Family::Control {
        files.push(directory.join("finals.csv"));
    }
    for name in family.plot_names() {
        for format in plots {
            files.push(directory.join(format!("{name}.{}", format.extension())));
        }
    }
    files
}

/// Writes the CSVs, the summary (with `seconds` and the output directory) and the plots of
/// one experiment into `directory` (created if needed); returns the summary.
pub fn write_experiment(
    directory: &Path,
    outcome: &Outcome<'_>,
    seconds: f64,
    plots: &[PlotFormat],
) -> Result<Value> {
    write_experiment_into(directory, directory, outcome, seconds, plots)
}

/// The summary [`write_experiment`] writes to `summary.json`: the experiment's settings and
/// results, `seconds` and the output `directory`.
pub fn experiment_summary(directory: &Path, outcome: &Outcome<'_>, seconds: f64) -> Value {
    let mut summary = match outcome {
        Outcome::Tabular {
            config,
            gamma,
            result,
        } => result.summary(config, *gamma, seconds),
        Outcome::Control { config, result } => result.summary(config, seconds),
    };
    summary["output"] = json!(directory.display().to_string());
    summary
}

/// Writes the files of [`write_experiment`] into `into` (created if needed), with the summary
/// naming `directory` as the output: `into` is a staging directory whose complete files the
/// caller then moves into `directory`, so that earlier results there stay whole until the new
/// ones are. Returns the summary.
pub fn write_experiment_into(
    into: &Path,
    directory: &Path,
    outcome: &Outcome<'_>,
    seconds: f64,
    plots: &[PlotFormat],
) -> Result<Value> {
    std::fs::create_dir_all(into).map_err(|e| rlcontrol::Error::io("create", into, e))?;
    let summary = experiment_summary(directory, outcome, seconds);
    let (runs, aggregate) = match outcome {
        Outcome::Tabular { result, .. } => (result.runs_csv(), result.aggregate_csv()),
        Outcome::Control { result, .. } => (result.runs_csv(), result.aggregate_csv()),
    };
    write_atomically(into.join("runs.csv"), runs.as_bytes())?;
    write_atomically(into.join("aggregate.csv"), aggregate.as_bytes())?;
    if let Outcome::Control { result, .. } = outcome {
        write_atomically(into.join("finals.csv"), result.finals_csv().as_bytes())?;
    }
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    write_atomically(into.join("summary.json"), text.as_bytes())?;
    for format in plots {
        let ext = format.extension();
        match outcome {
            Outcome::Tabular { config, result, .. } => {
                for metric in Metric::ALL {
                    let chart = curve_chart(
                        config.title(),
                        metric.label(),
                        format!("mean of {} runs, 95% CI", config.runs),
                        result.curve(metric),
                        None,
                    );
                    write_line_chart(&chart, &into.join(format!("{}.{ext}", metric.name())))?;
                }
            }
            Outcome::Control { config, result } => {
                let chart = curve_chart(
                    config.title(),
                    "greedy return from the test state",
                    format!("mean of {} runs, 95% CI", config.runs),
                    &result.greedy_return,
                    Some(result.reference),
                );
                write_line_chart(&chart, &into.join(format!("greedy_return.{ext}")))?;
                if let Some(series) = trajectory(config, result) {
                    write_time_series(&series, &into.join(format!("trajectory.{ext}")))?;
                }
            }
        }
    }
    Ok(summary)
}

/// The comparison charts [`write_comparisons`] writes into `directory` for `family`.
pub fn comparison_files(directory: &Path, family: Family) -> Vec<PathBuf> {
    family
        .comparison_names()
        .iter()
        .flat_map(|m| ["svg", "png"].map(|e| directory.join(format!("comparison-{m}.{e}"))))
        .collect()
}

/// One chart per metric (SVG and PNG) with the mean curve and band of every experiment of a
/// family, for each family with at least two experiments among `outcomes`.
pub fn write_comparisons(directory: &Path, outcomes: &[Outcome<'_>]) -> Result<()> {
    std::fs::create_dir_all(directory).map_err(|e| rlcontrol::Error::io("create", directory, e))?;
    let write = |name: &str, label: &str, series: Vec<Series>| -> Result<()> {
        let chart = LineChart {
            title: format!("{label} (mean, 95% CI)"),
            x_label: "trial".into(),
            y_label: label.into(),
            series,
            log_y: false,
        };
        for ext in ["svg", "png"] {
            write_line_chart(&chart, &directory.join(format!("comparison-{name}.{ext}")))?;
        }
        Ok(())
    };
    let tabular: Vec<(String, &TabularResult)> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Tabular { result, .. } => Some((o.title(), *result)),
            _ => None,
        })
        .collect();
    let control: Vec<(String, &ControlResult)> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Control { result, .. } => Some((o.title(), *result)),
            _ => None,
        })
        .collect();
    if tabular.len() > 1 {
        for metric in Metric::ALL {
            let series = tabular
                .iter()
                .map(|(title, r)| curve_series(title.clone(), r.curve(metric)))
                .collect();
            write(metric.name(), metric.label(), series)?;
        }
    }
    if control.len() > 1 {
        let mut series: Vec<Series> = control
            .iter()
            .map(|(title, r)| curve_series(title.clone(), &r.greedy_return))
            .collect();
        // Each distinct reference return (one per system) as a dashed line over the longest
        // curve's trials.
        let trials = control
            .iter()
            .map(|(_, r)| r.greedy_return.len())
            .max()
            .unwrap_or(0);
        let mut references: Vec<f64> = Vec::new();
        for (_, r) in &control {
            let known = references
                .iter()
                .any(|&v| (v - r.reference).abs() <= 1e-9 * v.abs().max(1.0));
            if r.reference.is_finite() && !known {
                references.push(r.reference);
            }
        }
        for reference in references {
            let x = (1..=trials).map(|t| t as f64).collect();
            series.push(reference_series(reference, x));
        }
        write("greedy_return", "greedy return from the test state", series)?;
    }
    Ok(())
}
