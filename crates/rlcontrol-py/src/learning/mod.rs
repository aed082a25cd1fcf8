//! The tabular learners: Q-learning, SARSA, expected SARSA, Q(λ), SARSA(λ), experience
//! replay, Dyna-Q, Monte Carlo policy iteration and optimistic Monte Carlo, one settings class
//! each, constructed from keywords that mirror the library's settings and defaults.
//!
//! - `learn(mdp, trials)`: one seeded run through the solver protocol (an `Episodes` problem),
//!   with the Q-table, greedy policy and every trial as NumPy arrays; the Q-based learners also
//!   learn online on the continuous systems with a linear basis (`online.rs`);
//! - `run_experiment(mdp, trials, runs=30)`: seeded runs in parallel with the distance to `Q*`
//!   and the wrong actions after every trial, and their mean with a 95% interval;
//! - `learn_from_transitions(...)`: logged transitions as arrays, fed once through a TD rule.
//!
//! Seeds are those of the CLI and of experiments: `seed` is the master seed, run `i` uses
//! `derive_seed(seed, i)`, so `learn(mdp, trials, seed=s)` is `rlcontrol learn ... --seed s`
//! bit for bit and run 0 of `run_experiment(..., seed=s)`.

mod logged;

use std::ops::ControlFlow;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::Solver;
use rlcontrol::experiment::{Metric, TabularAlgorithm, TabularExperiment};
use rlcontrol::learning::{Episodes, TabularLearner};
use rlcontrol::observe::{Iteration, Observer, TrialSummary};
use rlcontrol::random::derive_seed;
use serde_json::{Map, Value};

use crate::arrays::{array, reals};
use crate::arrays::{index_vector, q_array, vector};
use crate::errors::IntoPy;
use crate::mdp::PyFiniteMdp;
use crate::observer::{Watcher, run_detached};
use crate::results::{plot_with, plotted_result};
use crate::settings::SettingsView;

/// The library's `lambda` is `lambda_` in Python (`lambda` is a keyword there).
pub(crate) const LAMBDA: (&str, &str) = ("lambda", "lambda_");

/// The view of a learner's settings: `lambda` renamed `lambda_`, in place.
pub(crate) fn learner_view(view: Map<String, Value>) -> Map<String, Value> {
    view.into_iter()
        .map(|(key, value)| match key.as_str() {
            "lambda" => (LAMBDA.1.to_string(), value),
            _ => (key, value),
        })
        .collect()
}

/// The library's object from a view: `lambda_` renamed back (a number given for a schedule
/// or for `exploration` is read by the library's serde shorthands).
pub(crate) fn learner_unview(view: Map<String, Value>) -> Map<String, Value> {
    view.into_iter()
        .map(|(key, value)| {
            let key = if key == LAMBDA.1 {
                LAMBDA.0.to_string()
            } else {
                key
            };
            (key, value)
        })
        .collect()
}

/// Implements [`SettingsView`] for learners with the renaming and shorthands above.
macro_rules! learner_settings {
    ($($inner:ty => $name:literal),* $(,)?) => {$(
        impl SettingsView for $inner {
            const NAME: &'static str = $name;

            fn field_name(key: &str) -> &str {
                if key == $crate::learning::LAMBDA.1 { $crate::learning::LAMBDA.0 } else { key }
            }

            fn view(&self) -> serde_json::Map<String, serde_json::Value> {
                $crate::learning::learner_view($crate::settings::serialized(self))
            }

            fn unview(
                view: serde_json::Map<String, serde_json::Value>,
            ) -> rlcontrol::Result<serde_json::Map<String, serde_json::Value>> {
                Ok($crate::learning::learner_unview(view))
            }
        }
    )*};
}

pub(crate) use learner_settings;

learner_settings!(
    rlcontrol::td::QLearning => "QLearning",
    rlcontrol::td::Sarsa => "Sarsa",
    rlcontrol::td::ExpectedSarsa => "ExpectedSarsa",
    rlcontrol::td::QLambda => "QLambda",
    rlcontrol::td::SarsaLambda => "SarsaLambda",
    rlcontrol::td::ExperienceReplay => "ExperienceReplay",
    rlcontrol::td::DynaQ => "DynaQ",
    rlcontrol::mc::McPolicyIteration => "McPolicyIteration",
    rlcontrol::mc::OptimisticMc => "OptimisticMc",
);

/// The observer of a learning run seen from Python: the callback sees every trial as
/// `(trial, discounted_return)` (trials from 1); steps only check for Ctrl-C.
pub(crate) struct PerTrial<'a>(pub(crate) &'a mut Watcher);

impl Observer for PerTrial<'_> {
    fn on_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        self.0.quiet()
    }

    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        self.0.quiet()
    }

    fn on_trial_end(&mut self, summary: &TrialSummary) -> ControlFlow<()> {
        self.0.report(summary.trial + 1, summary.discounted_return)
    }
}

plotted_result! {
    /// What a tabular learner's `learn` returns: one seeded run.
    LearningResult("LearningResult") {
        /// The Q-table after the last trial, float64 `(S, A)`.
        q: Py<PyAny>,
        /// `V(x) = max_u Q(x, u)`, float64 `(S,)`.
        v: Py<PyAny>,
        /// The greedy policy (ties to the first action), int64 `(S,)`.
        policy: Py<PyAny>,
        /// The discounted return of each trial from its initial state, float64 `(T,)`.
        returns: Py<PyAny>,
        /// The sum of the rewards of each trial, float64 `(T,)`.
        rewards: Py<PyAny>,
        /// The steps of each trial, int64 `(T,)`.
        steps: Py<PyAny>,
        /// Whether each trial ended in a terminal state, bool `(T,)`.
        terminated: Py<PyAny>,
        /// Whether each trial was cut by the step limit, bool `(T,)`.
        truncated: Py<PyAny>,
        /// Environment steps over all trials.
        total_steps: u64,
        /// `iteration-limit` (every trial ran) or `stopped`.
        termination: String,
        /// The master seed (the run's seed is `derive_seed(seed, 0)`).
        seed: u64,
    }
    methods {
        /// The return of every trial, and `V` with the greedy action of every state as bars
        /// (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_learning", kwargs)
        }
    }
}

plotted_result! {
    /// What a tabular learner's `run_experiment` returns: `R` seeded runs of `T` trials.
    LearningCurves("LearningCurves") {
        /// The metrics of `intervals`, in order: `q_error`, `wrong_actions`, `return`, `steps`.
        metrics: Vec<String>,
        /// `‖Q − Q*‖∞` after each trial of each run, float64 `(R, T)`.
        q_error: Py<PyAny>,
        /// States with a non-optimal greedy action after each trial, float64 `(R, T)`.
        wrong_actions: Py<PyAny>,
        /// The discounted return of each trial, float64 `(R, T)`.
        returns: Py<PyAny>,
        /// The steps of each trial, float64 `(R, T)`.
        steps: Py<PyAny>,
        /// Mean, lower and upper end of the 95% interval across runs, per metric and trial,
        /// float64 `(4, T, 3)` (intervals clipped at 0 for the non-negative metrics).
        intervals: Py<PyAny>,
        /// The Q-table of each run after its last trial, float64 `(R, S, A)`.
        q: Py<PyAny>,
        /// `Q*` by Q-iteration (the reference of the metrics), float64 `(S, A)`.
        q_star: Py<PyAny>,
        /// The seed of each run, `derive_seed(seed, i)`.
        seeds: Vec<u64>,
        /// Per run: the first trial (from 1) whose greedy policy is optimal, or None.
        first_optimal: Vec<Option<usize>>,
        /// Per run: the trial from which the policy stays optimal to the end, or None.
        optimal_from: Vec<Option<usize>>,
        /// Runs whose final greedy policy is optimal.
        runs_optimal_at_end: usize,
        /// The first trial at which the mean number of wrong actions is 0, or None.
        mean_curve_optimal_at: Option<usize>,
        /// Environment steps over all runs.
        total_steps: u64,
        /// `iteration-limit` or `stopped` (the curves end at the last trial every run did).
        termination: String,
    }
    methods {
        /// The mean of `metric` (`q_error`, `wrong_actions`, `return`, `steps`) per trial with
        /// its 95% band (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_curves", kwargs)
        }
    }
}

/// One run of a tabular learner on `mdp` through the solver protocol.
pub(crate) fn learn_finite<L: TabularLearner + Sync>(
    py: Python<'_>,
    learner: &L,
    mdp: &PyFiniteMdp,
    trials: usize,
    max_steps: Option<usize>,
    seed: u64,
    observer: Option<Py<PyAny>>,
) -> PyResult<LearningResult> {
    let problem = Episodes::new(&mdp.inner, trials)
        .with_max_steps(max_steps.unwrap_or(rlcontrol::experiment::presets::TABULAR_MAX_STEPS))
        .with_seed(derive_seed(seed, 0));
    let r = run_detached(py, observer, |w| {
        learner.solve_observed(&problem, &mut PerTrial(w))
    })?
    .py_err(py)?;
    let t = r.trials.len();
    let pick = |f: fn(&TrialSummary) -> f64| r.trials.iter().map(f).collect::<Vec<f64>>();
    let flags = |f: fn(&TrialSummary) -> bool| r.trials.iter().map(f).collect::<Vec<bool>>();
    Ok(LearningResult {
        v: vector(py, r.q.state_values())?,
        policy: index_vector(py, &r.q.greedy_policy())?,
        returns: vector(py, pick(|s| s.discounted_return))?,
        rewards: vector(py, pick(|s| s.total_reward))?,
        steps: index_vector(py, &r.trials.iter().map(|s| s.steps).collect::<Vec<_>>())?,
        terminated: array(py, &[t], flags(|s| s.terminated))?,
        truncated: array(py, &[t], flags(|s| s.truncated))?,
        q: q_array(py, r.q)?,
        total_steps: r.steps,
        termination: r.termination.name().to_string(),
        seed,
    })
}

/// `runs` seeded runs of a tabular learner on `mdp` (a tabular experiment).
#[allow(clippy::too_many_arguments)]
pub(crate) fn experiment_finite(
    py: Python<'_>,
    algorithm: TabularAlgorithm,
    mdp: &PyFiniteMdp,
    trials: usize,
    runs: Option<usize>,
    max_steps: Option<usize>,
    seed: u64,
    observer: Option<Py<PyAny>>,
) -> PyResult<LearningCurves> {
    let defaults = rlcontrol::experiment::presets::TABULAR_RUNS;
    let experiment = TabularExperiment {
        runs: runs.unwrap_or(defaults),
        trials,
        seed,
        max_steps: max_steps.unwrap_or(rlcontrol::experiment::presets::TABULAR_MAX_STEPS),
        algorithm,
        ..TabularExperiment::for_system(mdp.name.as_deref().unwrap_or("model"), "q-learning")
            .py_err(py)?
    };
    let model = &mdp.inner;
    let r = run_detached(py, observer, |w| {
        experiment.solve_observed(model, &mut PerTrial(w))
    })?
    .py_err(py)?;
    let (runs, trials) = (r.runs.len(), r.aggregate[0].len());
    let (s, a) = (model.num_states(), model.num_actions());
    let matrix = |metric: Metric| -> PyResult<Py<PyAny>> {
        let values = r.runs.iter().flat_map(|run| run.metric(metric).to_vec());
        reals(py, &[runs, trials], values.collect())
    };
    let mut intervals = Vec::with_capacity(4 * trials * 3);
    for curve in &r.aggregate {
        for m in curve {
            intervals.extend([m.mean, m.lower, m.upper]);
        }
    }
    let mut tables = Vec::with_capacity(runs * s * a);
    for run in &r.runs {
        tables.extend_from_slice(run.final_q.values());
    }
    Ok(LearningCurves {
        metrics: Metric::ALL.iter().map(|m| m.name().to_string()).collect(),
        q_error: matrix(Metric::QError)?,
        wrong_actions: matrix(Metric::WrongActions)?,
        returns: matrix(Metric::Return)?,
        steps: matrix(Metric::Steps)?,
        intervals: reals(py, &[Metric::ALL.len(), trials, 3], intervals)?,
        q: reals(py, &[runs, s, a], tables)?,
        q_star: q_array(py, r.q_star.clone())?,
        seeds: r.runs.iter().map(|run| run.seed).collect(),
        first_optimal: r.optimality.first_optimal.clone(),
        optimal_from: r.optimality.optimal_from.clone(),
        runs_optimal_at_end: r.optimality.runs_optimal_at_end,
        mean_curve_optimal_at: r.optimality.mean_curve_optimal_at,
        total_steps: r.total_steps,
        termination: r.termination.name().to_string(),
    })
}

/// Registers the classes and functions.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<LearningResult>()?;
    module.add_class::<LearningCurves>()?;
    module.add_class::<logged::LoggedLearningResult>()?;
    module.add_function(wrap_pyfunction!(logged::learn_from_transitions, module)?)?;
    module.add_function(wrap_pyfunction!(logged::mean_interval, module)?)?;
    Ok(())
}
