//! Running an experiment: independent seeded runs in parallel, metrics after every trial,
//! mean and 95% confidence interval across runs.
//!
//! Run `i` gets the seed `derive_seed(master, i)`; its environment and its agent get
//! `derive_seed(run_seed, 0)` and `derive_seed(run_seed, 1)`. Runs share nothing, and their
//! results are collected in run order, so the outcome is bit-identical whatever the number of
//! threads.

use rayon::prelude::*;
use serde::Serialize;

use super::ExperimentConfig;
use crate::dp::{QIteration, Termination};
use crate::error::{Error, Result};
use crate::eval::{MeanInterval, mean_interval, q_error, wrong_actions};
use crate::learning::{Flow, run_trials};
use crate::mdp::{Environment, FiniteMdp};
use crate::observe::NoObserver;
use crate::random::derive_seed;
use crate::tabular::QTable;

/// The metrics recorded after every trial, in column order.
pub const METRICS: [&str; 4] = ["q_error", "wrong_actions", "return", "steps"];

/// Tolerance on `Q*` values when deciding whether an action is optimal.
pub const OPTIMAL_ACTION_TOLERANCE: f64 = 1e-9;

/// The curves of one run: one value per trial and metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunCurves {
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// `‖Q − Q*‖∞` after each trial.
    pub q_error: Vec<f64>,
    /// States with a non-optimal greedy action after each trial.
    pub wrong_actions: Vec<f64>,
    /// Discounted return of each trial from its initial state.
    pub returns: Vec<f64>,
    /// Steps of each trial.
    pub steps: Vec<f64>,
    /// The Q-table at the end of the run.
    #[serde(skip)]
    pub final_q: QTable,
}

impl RunCurves {
    /// The curve of metric `name` (one of [`METRICS`]).
    pub fn metric(&self, name: &str) -> &[f64] {
        match name {
            "q_error" => &self.q_error,
            "wrong_actions" => &self.wrong_actions,
            "return" => &self.returns,
            _ => &self.steps,
        }
    }

    /// The first trial (from 1) after which the greedy policy is optimal in every state.
    pub fn first_optimal(&self) -> Option<usize> {
        self.wrong_actions
            .iter()
            .position(|&w| w == 0.0)
            .map(|t| t + 1)
    }

    /// The first trial (from 1) from which the policy stays optimal to the end.
    pub fn optimal_from(&self) -> Option<usize> {
        let last_wrong = self.wrong_actions.iter().rposition(|&w| w > 0.0);
        match last_wrong {
            None => Some(1),
            Some(t) if t + 1 < self.wrong_actions.len() => Some(t + 2),
            Some(_) => None,
        }
    }
}

/// When the runs' policies became optimal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimality {
    /// Runs whose final greedy policy is optimal.
    pub runs_optimal_at_end: usize,
    /// Per run: the first trial with an optimal policy.
    pub first_optimal: Vec<Option<usize>>,
    /// Per run: the trial from which the policy stays optimal.
    pub optimal_from: Vec<Option<usize>>,
    /// Mean of `optimal_from` over the runs that end optimal.
    pub mean_optimal_from: Option<f64>,
    /// Largest `first_optimal` (when every run reaches an optimal policy).
    pub max_first_optimal: Option<usize>,
    /// The first trial at which the mean number of wrong actions across runs is 0.
    pub mean_curve_optimal_at: Option<usize>,
}

/// Everything an experiment produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentResult {
    /// Per-run curves, in run order.
    pub runs: Vec<RunCurves>,
    /// Mean and 95% interval per metric (in [`METRICS`] order) and trial.
    pub aggregate: Vec<Vec<MeanInterval>>,
    /// `Q*` by Q-iteration, the reference of the metrics.
    #[serde(skip)]
    pub q_star: QTable,
    /// When policies became optimal.
    pub optimality: Optimality,
    /// Environment steps over all runs.
    pub total_steps: u64,
}

/// Runs `config` on `mdp`; `on_trial` is called after every trial of every run (from any
/// thread), e.g. to advance a progress bar.
pub fn run_experiment(
    config: &ExperimentConfig,
    mdp: &FiniteMdp,
    on_trial: &(dyn Fn() + Sync),
) -> Result<ExperimentResult> {
    config.check()?;
    // Build one agent first, so bad settings fail before any work starts.
    config.algorithm.agent(mdp, 0)?;
    let reference = QIteration {
        tolerance: 1e-12,
        max_iterations: 1_000_000,
        ..QIteration::default()
    }
    .solve(mdp)?;
    if reference.termination != Termination::Converged {
        return Err(Error::Unsupported(
            "Q-iteration did not converge: no Q* to measure the runs against".into(),
        ));
    }
    let q_star = reference.q;
    let runs: Vec<RunCurves> = (0..config.runs)
        .into_par_iter()
        .map(|run| one_run(config, mdp, &q_star, run, on_trial))
        .collect::<Result<_>>()?;
    let trials = config.trials;
    let aggregate = METRICS
        .iter()
        .map(|name| {
            (0..trials)
                .map(|t| {
                    let values: Vec<f64> = runs.iter().map(|r| r.metric(name)[t]).collect();
                    mean_interval(&values)
                })
                .collect()
        })
        .collect::<Vec<Vec<MeanInterval>>>();
    let total_steps = runs
        .iter()
        .map(|r| r.steps.iter().sum::<f64>() as u64)
        .sum();
    let optimality = optimality(&runs, &aggregate[1]);
    Ok(ExperimentResult {
        runs,
        aggregate,
        q_star,
        optimality,
        total_steps,
    })
}

fn one_run(
    config: &ExperimentConfig,
    mdp: &FiniteMdp,
    q_star: &QTable,
    run: usize,
    on_trial: &(dyn Fn() + Sync),
) -> Result<RunCurves> {
    let seed = derive_seed(config.seed, run as u64);
    let mut agent = config.algorithm.agent(mdp, derive_seed(seed, 1))?;
    let mut env = Environment::new(mdp.clone(), config.max_steps, derive_seed(seed, 0));
    let mut curves = RunCurves {
        run,
        seed,
        q_error: Vec::with_capacity(config.trials),
        wrong_actions: Vec::with_capacity(config.trials),
        returns: Vec::with_capacity(config.trials),
        steps: Vec::with_capacity(config.trials),
        final_q: QTable::zeros(0, 0),
    };
    run_trials(
        &mut env,
        &mut agent,
        config.trials,
        &mut NoObserver,
        |summary, agent| {
            let q = agent.q();
            curves.q_error.push(q_error(q, q_star));
            curves
                .wrong_actions
                .push(wrong_actions(q, q_star, OPTIMAL_ACTION_TOLERANCE) as f64);
            curves.returns.push(summary.discounted_return);
            curves.steps.push(summary.steps as f64);
            on_trial();
            Flow::Continue
        },
    );
    curves.final_q = crate::learning::TabularAgent::q(&agent).clone();
    Ok(curves)
}

fn optimality(runs: &[RunCurves], wrong: &[MeanInterval]) -> Optimality {
    let first_optimal: Vec<Option<usize>> = runs.iter().map(RunCurves::first_optimal).collect();
    let optimal_from: Vec<Option<usize>> = runs.iter().map(RunCurves::optimal_from).collect();
    let ending: Vec<f64> = optimal_from.iter().flatten().map(|&t| t as f64).collect();
    Optimality {
        runs_optimal_at_end: runs
            .iter()
            .filter(|r| r.wrong_actions.last() == Some(&0.0))
            .count(),
        mean_optimal_from: (!ending.is_empty())
            .then(|| ending.iter().sum::<f64>() / ending.len() as f64),
        max_first_optimal: first_optimal
            .iter()
            .copied()
            .collect::<Option<Vec<usize>>>()
            .and_then(|v| v.into_iter().max()),
        first_optimal,
        optimal_from,
        mean_curve_optimal_at: wrong.iter().position(|m| m.mean == 0.0).map(|t| t + 1),
    }
}
