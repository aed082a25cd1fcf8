//! Parameter sweeps: an experiment file with a `[sweep]` table of lists or ranges over any of
//! its settings runs every combination (a *cell*), each with the experiment's runs and seeds.
//!
//! ```toml
//! system = "cleaning-robot"
//! runs = 30
//! trials = 50
//! seed = 1
//! [algorithm]
//! kind = "q-lambda"
//! lambda = 0.5
//! [sweep]
//! "algorithm.lambda" = [0.0, 0.3, 0.6, 0.9]
//! "algorithm.alpha.value" = { start = 0.1, stop = 0.5, step = 0.2 }
//! ```
//!
//! Keys are dotted paths into the experiment (the last key may be new, its parent must
//! exist); values are lists, or ranges `{ start, stop, step }` with `stop` included when a
//! step lands on it. Cells are the Cartesian product, the first parameter varying slowest.
//! Every cell uses the experiment's master seed, so cells are compared on the same random
//! numbers (sweep `seed` to change that). A cell's result is exactly what its experiment gives
//! alone; cells can also run block by block ([`SweepCell::run_block`]) on other machines and be
//! assembled ([`Sweep::assemble`]) into the same result, bit for bit.

use serde::Serialize;
use serde_json::{Value, json};

use super::{ControlRun, Experiment, ExperimentResult, Metric, RunCurves, overrides};
use crate::error::{Error, Result};
use crate::observe::Observer;
use crate::solver::{Solver, Termination};

/// The most cells a sweep may have.
pub const MAX_CELLS: usize = 10_000;

/// One swept setting: its dotted path and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParameter {
    /// The dotted path of the setting (`algorithm.lambda`).
    pub path: String,
    /// Its values, in order.
    pub values: Vec<toml::Value>,
}

/// A sweep: the experiment without its `[sweep]` table, and the swept settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    base: toml::Table,
    /// The swept settings, the first varying slowest.
    pub parameters: Vec<SweepParameter>,
    cells: Vec<SweepCell>,
}

/// One combination of the swept values, with its experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCell {
    /// Its position in the sweep, from 0.
    pub index: usize,
    /// `(path, value)` of every swept setting.
    pub values: Vec<(String, toml::Value)>,
    /// The experiment of this cell.
    pub experiment: Experiment,
}

/// The runs of one block of a cell, as [`SweepCell::run_block`] returns them.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum CellRuns {
    /// Runs of a tabular experiment.
    Tabular {
        /// The runs, in run order.
        runs: Vec<RunCurves>,
    },
    /// Runs of an online experiment and its reference return.
    Control {
        /// The reference return.
        reference: f64,
        /// The runs, in run order.
        runs: Vec<ControlRun>,
    },
}

/// What a sweep produced: every cell's experiment result.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SweepResult {
    /// The cells, in order.
    pub cells: Vec<SweepCell>,
    /// The result of each cell.
    pub results: Vec<ExperimentResult>,
    /// The swept settings' paths (the table's parameter columns).
    pub paths: Vec<String>,
    /// [`Termination::Stopped`] when the observer stopped the sweep (the cells that did not
    /// run are missing), [`Termination::IterationLimit`] otherwise.
    pub termination: Termination,
}

fn values_of(path: &str, value: &toml::Value) -> Result<Vec<toml::Value>> {
    let bad = |what: &str| {
        Error::setting(
            &format!("sweep.\"{path}\""),
            what,
            "a list of values or a range { start, stop, step }",
        )
    };
    match value {
        toml::Value::Array(items) if !items.is_empty() => Ok(items.clone()),
        toml::Value::Array(_) => Err(bad("an empty list")),
        toml::Value::Table(range) => {
            let number = |key: &str| -> Result<f64> {
                match range.get(key) {
                    Some(toml::Value::Float(v)) => Ok(*v),
                    Some(toml::Value::Integer(v)) => Ok(*v as f64),
                    _ => Err(bad(&format!("a range without a numeric `{key}`"))),
                }
            };
            if let Some(key) = range
                .keys()
                .find(|k| !matches!(k.as_str(), "start" | "stop" | "step"))
            {
                return Err(bad(&format!("a range with the unknown key `{key}`")));
            }
            let (start, stop, step) = (number("start")?, number("stop")?, number("step")?);
            if !(step.is_finite()
                && step > 0.0
                && start.is_finite()
                && stop.is_finite()
                && stop >= start)
            {
                return Err(bad(
                    "a range that is empty or not finite (needs start ≤ stop, step > 0)",
                ));
            }
            let count = ((stop - start) / step + 1e-9).floor() as usize + 1;
            if count > MAX_CELLS {
                return Err(bad(&format!("a range of {count} values")));
            }
            let integers = range.values().all(|v| matches!(v, toml::Value::Integer(_)));
            Ok((0..count)
                .map(|k| {
                    let v = start + k as f64 * step;
                    if integers {
                        toml::Value::Integer(v.round() as i64)
                    } else {
                        toml::Value::Float(v)
                    }
                })
                .collect())
        }
        _ => Err(bad("a single value")),
    }
}

/// A value as a table cell: numbers and strings as they are, anything else as TOML.
fn value_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(v) => format!("{v:?}"),
        other => other.to_string(),
    }
}

impl Sweep {
    /// The sweep of an experiment table that has a `[sweep]` table (removed from the base).
    /// Every cell's experiment is built and checked here, so a bad value fails before any work.
    pub fn from_table(table: toml::Table) -> Result<Sweep> {
        Sweep::from_table_with(table, &[])
    }

    /// [`Sweep::from_table`] with settings set by path on every cell before its swept values.
    pub fn from_table_with(mut table: toml::Table, sets: &[(String, Value)]) -> Result<Sweep> {
        let Some(toml::Value::Table(sweep)) = table.remove("sweep") else {
            return Err(Error::Format("the [sweep] table is missing".into()));
        };
        if sweep.is_empty() {
            return Err(Error::Format("the [sweep] table names no setting".into()));
        }
        let parameters = sweep
            .iter()
            .map(|(path, value)| {
                Ok(SweepParameter {
                    path: path.clone(),
                    values: values_of(path, value)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let count = parameters
            .iter()
            .try_fold(1usize, |n, p| n.checked_mul(p.values.len()))
            .filter(|&n| n <= MAX_CELLS)
            .ok_or_else(|| Error::TooLarge {
                what: "the sweep".into(),
                detail: format!("more than {MAX_CELLS} cells"),
            })?;
        // Every cell is the experiment resolved over its preset, then its values set by path.
        let mut base =
            Experiment::resolve(overrides::toml_to_json(toml::Value::Table(table.clone())))?;
        for (path, value) in sets {
            overrides::set(&mut base, path, value.clone())?;
        }
        let mut cells = Vec::with_capacity(count);
        for index in 0..count {
            let mut rest = index;
            let mut values = vec![(String::new(), toml::Value::Boolean(false)); parameters.len()];
            for (k, p) in parameters.iter().enumerate().rev() {
                values[k] = (p.path.clone(), p.values[rest % p.values.len()].clone());
                rest /= p.values.len();
            }
            let mut cell = base.clone();
            for (path, value) in &values {
                overrides::set(&mut cell, path, overrides::toml_to_json(value.clone())).map_err(
                    |_| {
                        Error::setting(
                            "sweep",
                            format!("\"{path}\""),
                            "a path into the tables of the experiment (its settings, e.g. algorithm.lambda)",
                        )
                    },
                )?;
            }
            let experiment = Experiment::typed(cell, None).map_err(|e| {
                let label: Vec<String> = values
                    .iter()
                    .map(|(p, v)| format!("{p} = {}", value_text(v)))
                    .collect();
                Error::Format(format!("sweep cell {index} ({}): {e}", label.join(", ")))
            })?;
            match experiment {
                Experiment::Tabular(_) | Experiment::Control(_) => {}
                _ => {
                    return Err(Error::Unsupported(
                        "sweeps run tabular and online experiments (a fit is one run: run it for each setting)".into(),
                    ));
                }
            }
            cells.push(SweepCell {
                index,
                values,
                experiment,
            });
        }
        let family = |c: &SweepCell| matches!(c.experiment, Experiment::Tabular(_));
        if cells.iter().any(|c| family(c) != family(&cells[0])) {
            return Err(Error::Unsupported(
                "a sweep's cells must all be tabular or all online experiments".into(),
            ));
        }
        Ok(Sweep {
            base: table,
            parameters,
            cells,
        })
    }

    /// The cells, in order.
    pub fn cells(&self) -> &[SweepCell] {
        &self.cells
    }

    /// The experiment without its `[sweep]` table.
    pub fn base(&self) -> &toml::Table {
        &self.base
    }

    /// Sets the runs, trials and master seed of every cell (the command line's overrides),
    /// checking each cell again.
    pub fn override_counts(
        &mut self,
        runs: Option<usize>,
        trials: Option<usize>,
        seed: Option<u64>,
    ) -> Result<()> {
        for cell in &mut self.cells {
            let (r, t, s) = match &mut cell.experiment {
                Experiment::Tabular(e) => (&mut e.runs, &mut e.trials, &mut e.seed),
                Experiment::Control(e) => (&mut e.runs, &mut e.trials, &mut e.seed),
                _ => unreachable!("sweeps hold tabular and online experiments"),
            };
            *r = runs.unwrap_or(*r);
            *t = trials.unwrap_or(*t);
            *s = seed.unwrap_or(*s);
            crate::validate::Settings::check(&cell.experiment)?;
        }
        Ok(())
    }

    /// The number of trials of all cells together (for progress bars).
    pub fn total_trials(&self) -> usize {
        self.cells
            .iter()
            .map(|c| match &c.experiment {
                Experiment::Tabular(e) => e.runs * e.trials,
                Experiment::Control(e) => e.runs * e.trials,
                _ => 0,
            })
            .sum()
    }

    /// Runs every cell in turn, each with its runs in parallel; the observer sees every trial
    /// and may stop the sweep.
    pub fn run(&self, observer: &mut dyn Observer) -> Result<SweepResult> {
        let mut results = Vec::with_capacity(self.cells.len());
        let mut termination = Termination::IterationLimit;
        for cell in &self.cells {
            let result = cell.experiment.run(observer)?;
            let stopped = match &result {
                ExperimentResult::Tabular(r) => r.termination == Termination::Stopped,
                ExperimentResult::Control(r) => r.termination == Termination::Stopped,
                _ => false,
            };
            results.push(result);
            if stopped {
                termination = Termination::Stopped;
                break;
            }
        }
        Ok(SweepResult {
            cells: self.cells[..results.len()].to_vec(),
            results,
            paths: self.parameters.iter().map(|p| p.path.clone()).collect(),
            termination,
        })
    }

    /// The result from blocks of runs computed anywhere: `(cell index, runs)` pairs whose
    /// runs, concatenated in block order for each cell, are all the runs of that cell in run
    /// order. Equal to [`Sweep::run`]'s result, bit for bit.
    pub fn assemble(&self, blocks: Vec<(usize, CellRuns)>) -> Result<SweepResult> {
        let mut tabular: Vec<Vec<RunCurves>> = vec![Vec::new(); self.cells.len()];
        let mut control: Vec<(f64, Vec<ControlRun>)> =
            vec![(f64::NAN, Vec::new()); self.cells.len()];
        for (index, runs) in blocks {
            if index >= self.cells.len() {
                return Err(Error::setting(
                    "cell",
                    index,
                    &format!("a cell index below {}", self.cells.len()),
                ));
            }
            match runs {
                CellRuns::Tabular { runs } => tabular[index].extend(runs),
                CellRuns::Control { reference, runs } => {
                    control[index].0 = reference;
                    control[index].1.extend(runs);
                }
            }
        }
        let mut results = Vec::with_capacity(self.cells.len());
        for (cell, (runs, (reference, control_runs))) in
            self.cells.iter().zip(tabular.into_iter().zip(control))
        {
            let result = match &cell.experiment {
                Experiment::Tabular(e) => {
                    check_runs(cell.index, runs.len(), e.runs)?;
                    ExperimentResult::Tabular(e.assemble(&e.model()?, runs)?)
                }
                Experiment::Control(e) => {
                    check_runs(cell.index, control_runs.len(), e.runs)?;
                    ExperimentResult::Control(e.assemble(reference, control_runs))
                }
                _ => unreachable!("sweeps hold tabular and online experiments"),
            };
            results.push(result);
        }
        Ok(SweepResult {
            cells: self.cells.clone(),
            results,
            paths: self.parameters.iter().map(|p| p.path.clone()).collect(),
            termination: Termination::IterationLimit,
        })
    }
}

fn check_runs(cell: usize, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::Shape(format!(
            "cell {cell}: {got} runs assembled, the experiment has {expected}"
        )))
    }
}

impl SweepCell {
    /// Runs the runs `runs` of this cell (each seeded from the master seed as in the whole
    /// experiment), with the reference return of an online experiment when it is known.
    pub fn run_block(
        &self,
        runs: std::ops::Range<usize>,
        reference: Option<f64>,
    ) -> Result<CellRuns> {
        match &self.experiment {
            Experiment::Tabular(e) => Ok(CellRuns::Tabular {
                runs: e.run_block(&e.model()?, runs)?,
            }),
            Experiment::Control(e) => {
                let (runs, reference) = e.run_block(runs, reference)?;
                Ok(CellRuns::Control { reference, runs })
            }
            _ => unreachable!("sweeps hold tabular and online experiments"),
        }
    }

    /// The number of runs of this cell's experiment.
    pub fn runs(&self) -> usize {
        match &self.experiment {
            Experiment::Tabular(e) => e.runs,
            Experiment::Control(e) => e.runs,
            _ => 0,
        }
    }

    /// `path = value, …` of the cell.
    pub fn label(&self) -> String {
        self.values
            .iter()
            .map(|(p, v)| format!("{p} = {}", value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The per-trial metric columns of a family: names and how to read them from a run.
fn metric_names(result: &ExperimentResult) -> Vec<&'static str> {
    match result {
        ExperimentResult::Tabular(_) => Metric::ALL.iter().map(|m| m.name()).collect(),
        _ => vec!["greedy_return", "trial_return", "steps"],
    }
}

impl SweepResult {
    /// The tidy table, one row per cell, run and trial: `cell`, one column per swept setting,
    /// `run`, `seed`, `trial` and the metrics.
    pub fn table_csv(&self) -> String {
        let Some(first) = self.results.first() else {
            return String::new();
        };
        let mut writer = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["cell".to_string()];
        header.extend(self.paths.iter().cloned());
        header.extend(["run", "seed", "trial"].map(String::from));
        header.extend(metric_names(first).iter().map(|m| m.to_string()));
        writer.write_record(&header).expect("in memory");
        for (cell, result) in self.cells.iter().zip(&self.results) {
            let prefix: Vec<String> = std::iter::once(cell.index.to_string())
                .chain(cell.values.iter().map(|(_, v)| value_text(v)))
                .collect();
            let mut row = |run: usize, seed: u64, trial: usize, metrics: Vec<f64>| {
                let mut record = prefix.clone();
                record.extend([run.to_string(), seed.to_string(), (trial + 1).to_string()]);
                record.extend(metrics.iter().map(|v| format!("{v:?}")));
                writer.write_record(&record).expect("in memory");
            };
            match result {
                ExperimentResult::Tabular(r) => {
                    for run in &r.runs {
                        for t in 0..run.trials() {
                            row(
                                run.run,
                                run.seed,
                                t,
                                Metric::ALL.iter().map(|&m| run.metric(m)[t]).collect(),
                            );
                        }
                    }
                }
                ExperimentResult::Control(r) => {
                    for run in &r.runs {
                        for t in 0..run.steps.len() {
                            row(
                                run.run,
                                run.seed,
                                t,
                                vec![run.greedy_return[t], run.trial_return[t], run.steps[t]],
                            );
                        }
                    }
                }
                ExperimentResult::Fit(_) | ExperimentResult::Sweep(_) => {}
            }
        }
        String::from_utf8(writer.into_inner().expect("in memory")).expect("UTF-8 fields")
    }

    /// The final metrics of every cell: mean and 95% interval after the last trial.
    pub fn summary(&self) -> Value {
        let cells: Vec<Value> = self
            .cells
            .iter()
            .zip(&self.results)
            .map(|(cell, result)| {
                let values: serde_json::Map<String, Value> = cell
                    .values
                    .iter()
                    .map(|(p, v)| (p.clone(), serde_json::to_value(v).unwrap_or(Value::Null)))
                    .collect();
                let finals: serde_json::Map<String, Value> = match result {
                    ExperimentResult::Tabular(r) => Metric::ALL
                        .iter()
                        .map(|&m| (m.name().to_string(), json!(r.curve(m).last())))
                        .chain([
                            ("runs_optimal_at_end".to_string(), json!(r.optimality.runs_optimal_at_end)),
                            ("max_first_optimal".to_string(), json!(r.optimality.max_first_optimal)),
                            ("mean_optimal_from".to_string(), json!(r.optimality.mean_optimal_from)),
                            ("mean_curve_optimal_at".to_string(), json!(r.optimality.mean_curve_optimal_at)),
                        ])
                        .collect(),
                    ExperimentResult::Control(r) => [
                        ("greedy_return".to_string(), json!(r.greedy_return.last())),
                        ("trial_return".to_string(), json!(r.trial_return.last())),
                        ("final_return".to_string(), json!(r.final_return)),
                        ("fraction_within_at_end".to_string(), json!(r.fraction_within_at_end)),
                        ("fraction_staying_within".to_string(), json!(r.fraction_staying_within)),
                        ("runs_meeting_task".to_string(), json!(r.runs_meeting_task)),
                        ("runs_reaching".to_string(), json!(r.runs_reaching)),
                        ("reference".to_string(), json!(r.reference)),
                    ]
                    .into_iter()
                    .collect(),
                    ExperimentResult::Fit(_) | ExperimentResult::Sweep(_) => serde_json::Map::new(),
                };
                json!({"cell": cell.index, "values": values, "title": cell.experiment.title(), "final": finals})
            })
            .collect();
        json!({"parameters": self.paths, "cells": cells, "termination": self.termination})
    }

    /// The cells' final value of `metric` (a column name of the table): mean, lower and upper
    /// ends of the 95% interval after the last trial, per cell.
    pub fn finals(&self, metric: &str) -> Vec<Option<crate::eval::MeanInterval>> {
        self.results
            .iter()
            .map(|result| match result {
                ExperimentResult::Tabular(r) => Metric::ALL
                    .iter()
                    .find(|m| m.name() == metric)
                    .and_then(|&m| r.curve(m).last().copied()),
                ExperimentResult::Control(r) => match metric {
                    "greedy_return" => r.greedy_return.last().copied(),
                    "trial_return" => r.trial_return.last().copied(),
                    _ => None,
                },
                ExperimentResult::Fit(_) | ExperimentResult::Sweep(_) => None,
            })
            .collect()
    }

    /// The metric columns of the table.
    pub fn metrics(&self) -> Vec<&'static str> {
        self.results.first().map(metric_names).unwrap_or_default()
    }
}

impl Solver<()> for Sweep {
    type Output = SweepResult;

    /// Runs the sweep (its cells carry their own systems).
    fn solve_observed(&self, _: &(), observer: &mut dyn Observer) -> Result<SweepResult> {
        self.run(observer)
    }
}
