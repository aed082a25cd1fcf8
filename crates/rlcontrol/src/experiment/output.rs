//! Writing experiment results: `runs.csv` (one row per run and trial), `aggregate.csv` (mean
//! and 95% interval per trial), for online experiments `finals.csv` (the final policy of each
//! run) and the summary as JSON, for tabular and online experiments and offline fits. Numbers are written in their shortest form that reads back to the same `f64`.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{ControlExperiment, ControlResult, FitExperiment, FitResult, Metric};
use super::{TabularExperiment, TabularResult};

/// Plot file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlotFormat {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl PlotFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            PlotFormat::Svg => "svg",
            PlotFormat::Png => "png",
        }
    }
}

fn default_plots() -> Vec<PlotFormat> {
    vec![PlotFormat::Svg, PlotFormat::Png]
}

/// What an experiment writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// The output directory (default: `out/<file stem>`); the command line may override it.
    #[serde(default)]
    pub directory: Option<String>,
    /// Plot formats of the learning curves.
    #[serde(default = "default_plots")]
    pub plots: Vec<PlotFormat>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            directory: None,
            plots: default_plots(),
        }
    }
}

/// A CSV table built in memory (the writers write it in one piece, atomically).
fn csv_text(header: &[String], rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut writer = csv::Writer::from_writer(Vec::new());
    // Writing to memory cannot fail.
    writer.write_record(header).expect("in memory");
    for row in rows {
        writer.write_record(&row).expect("in memory");
    }
    String::from_utf8(writer.into_inner().expect("in memory")).expect("CSV of UTF-8 fields")
}

/// A number in its shortest round-trip form.
fn real(v: f64) -> String {
    format!("{v:?}")
}

impl TabularResult {
    /// `runs.csv`: `run, seed, trial` and every metric, one row per run and trial.
    pub fn runs_csv(&self) -> String {
        let mut header = vec!["run".to_string(), "seed".into(), "trial".into()];
        header.extend(Metric::ALL.iter().map(|m| m.name().to_string()));
        let rows = self.runs.iter().flat_map(|run| {
            (0..run.trials()).map(move |t| {
                let mut row = vec![
                    run.run.to_string(),
                    run.seed.to_string(),
                    (t + 1).to_string(),
                ];
                row.extend(Metric::ALL.iter().map(|&m| real(run.metric(m)[t])));
                row
            })
        });
        csv_text(&header, rows)
    }

    /// `aggregate.csv`: per trial, `<metric>_mean`, `_lower`, `_upper` of every metric.
    pub fn aggregate_csv(&self) -> String {
        let mut header = vec!["trial".to_string()];
        for m in Metric::ALL {
            let m = m.name();
            header.extend([
                format!("{m}_mean"),
                format!("{m}_lower"),
                format!("{m}_upper"),
            ]);
        }
        let trials = self.aggregate.first().map_or(0, Vec::len);
        let rows = (0..trials).map(|t| {
            let mut row = vec![(t + 1).to_string()];
            for curve in &self.aggregate {
                let m = curve[t];
                row.extend([m.mean, m.lower, m.upper].map(real));
            }
            row
        });
        csv_text(&header, rows)
    }

    /// The summary: settings, final metrics, optimality, `Q*`, steps and speed.
    pub fn summary(&self, experiment: &TabularExperiment, gamma: f64, seconds: f64) -> Value {
        let finals: serde_json::Map<String, Value> = Metric::ALL
            .iter()
            .map(|&m| (m.name().to_string(), json!(self.curve(m).last())))
            .collect();
        json!({
            "experiment": experiment.title(),
            "system": experiment.system,
            "algorithm": experiment.algorithm,
            "gamma": gamma,
            "runs": experiment.runs,
            "trials": experiment.trials,
            "seed": experiment.seed,
            "max_steps": experiment.max_steps,
            "termination": self.termination,
            "final": finals,
            "optimality": self.optimality,
            "total_steps": self.total_steps,
            "seconds": seconds,
            "steps_per_second": self.total_steps as f64 / seconds.max(1e-12),
            "q_star": self.q_star.to_rows(),
        })
    }
}

impl ControlResult {
    /// `runs.csv`: `run, seed, trial, greedy_return, trial_return, steps`.
    pub fn runs_csv(&self) -> String {
        let header = [
            "run",
            "seed",
            "trial",
            "greedy_return",
            "trial_return",
            "steps",
        ]
        .map(String::from);
        let rows = self.runs.iter().flat_map(|run| {
            (0..run.steps.len()).map(move |t| {
                vec![
                    run.run.to_string(),
                    run.seed.to_string(),
                    (t + 1).to_string(),
                    real(run.greedy_return[t]),
                    real(run.trial_return[t]),
                    real(run.steps[t]),
                ]
            })
        });
        csv_text(&header, rows)
    }

    /// `aggregate.csv`: per trial, mean and 95% interval of the greedy and trial returns.
    pub fn aggregate_csv(&self) -> String {
        let header = [
            "trial",
            "greedy_return_mean",
            "greedy_return_lower",
            "greedy_return_upper",
            "trial_return_mean",
            "trial_return_lower",
            "trial_return_upper",
        ]
        .map(String::from);
        let rows = self
            .greedy_return
            .iter()
            .zip(&self.trial_return)
            .enumerate()
            .map(|(t, (g, r))| {
                std::iter::once((t + 1).to_string())
                    .chain([g.mean, g.lower, g.upper, r.mean, r.lower, r.upper].map(real))
                    .collect()
            });
        csv_text(&header, rows)
    }

    /// `finals.csv`: per run the measures of its final policy — `run, seed, final_return,
    /// within_at_end, stays_within, task_met, task_detail` — and, secondary,
    /// `first_touched_at_trial` (the first trial whose greedy return touched the margin, empty
    /// for none).
    pub fn finals_csv(&self) -> String {
        let header = [
            "run",
            "seed",
            "final_return",
            "within_at_end",
            "stays_within",
            "task_met",
            "task_detail",
            "first_touched_at_trial",
        ]
        .map(String::from);
        let rows = self.runs.iter().map(|run| {
            vec![
                run.run.to_string(),
                run.seed.to_string(),
                real(run.final_return),
                run.within_at_end.to_string(),
                run.stays_within.to_string(),
                run.task.met.to_string(),
                run.task.detail.clone(),
                run.reached_at_trial
                    .map_or(String::new(), |t| t.to_string()),
            ]
        });
        csv_text(&header, rows)
    }

    /// The summary: settings, reference, the measures of the final policies (final return with
    /// its 95% interval, the runs within the margin at the end and staying within, the task
    /// criterion met) and, secondary, when runs first touched the margin.
    pub fn summary(&self, experiment: &ControlExperiment, seconds: f64) -> Value {
        let runs = &self.runs;
        json!({
            "experiment": experiment.title(),
            "system": experiment.system,
            "algorithm": experiment.algorithm,
            "approximator": experiment.approximator,
            "actions": experiment.actions,
            "runs": experiment.runs,
            "trials": experiment.trials,
            "max_steps": experiment.max_steps,
            "seed": experiment.seed,
            "termination": self.termination,
            "reference": self.reference,
            "within": experiment.within,
            "final_greedy_return": self.greedy_return.last(),
            "final_return": self.final_return,
            "fraction_within_at_end": self.fraction_within_at_end,
            "fraction_staying_within": self.fraction_staying_within,
            "task": self.task,
            "runs_meeting_task": self.runs_meeting_task,
            "final_returns": runs.iter().map(|r| r.final_return).collect::<Vec<_>>(),
            "within_at_end": runs.iter().map(|r| r.within_at_end).collect::<Vec<_>>(),
            "stays_within": runs.iter().map(|r| r.stays_within).collect::<Vec<_>>(),
            "task_outcomes": runs.iter().map(|r| &r.task).collect::<Vec<_>>(),
            "runs_reaching": self.runs_reaching,
            "trials_to_reach": self.trials_to_reach,
            "steps_to_reach": self.steps_to_reach,
            "reached_at_trial": runs.iter().map(|r| r.reached_at_trial).collect::<Vec<_>>(),
            "final_states": runs.iter().map(|r| r.trajectory.final_state().to_vec()).collect::<Vec<_>>(),
            "mean_return": runs.iter().map(|r| r.mean_return).sum::<f64>() / runs.len().max(1) as f64,
            "total_steps": self.total_steps,
            "seconds": seconds,
        })
    }
}

impl FitResult {
    /// The summary: settings, iterations, how the fit ended, the greedy returns.
    pub fn summary(&self, experiment: &FitExperiment, seconds: f64) -> Value {
        let x0 = self
            .test_trajectory
            .states
            .get(..self.test_trajectory.dimension);
        json!({
            "name": experiment.title(),
            "system": experiment.system,
            "actions": experiment.actions,
            "algorithm": experiment.algorithm,
            "approximator": experiment.approximator,
            "samples": self.samples.len(),
            "parameters": self.parameters,
            "iterations": self.iterations,
            "termination": self.termination,
            "period": self.termination.period(),
            "amplitude": self.termination.amplitude(),
            "ridge": self.ridge,
            "residuals": self.residuals,
            "x0": x0,
            "evaluation_steps": experiment.evaluation_steps,
            "return_from_x0": self.return_from_x0,
            "mean_return": self.mean_return,
            "test_final_state": self.test_trajectory.final_state(),
            "fit_seconds": self.fit_seconds,
            "seconds": seconds,
        })
    }
}
