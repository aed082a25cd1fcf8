//! The online learners on the continuous systems (the DC motor, the pendulum): the Q-based
//! learners of `learning.rs` applied to a linear basis over discrete actions (approximate
//! Q-learning, SARSA, Q(λ), experience replay), approximate Dyna-Q with a learned model,
//! online LSPI and actor-critic, run as the library's online experiments
//! (`ControlExperiment`): after every trial the greedy (or actor) policy is evaluated from the
//! system's test state. Each run returns what it learned
//! (`ControlRun.learned` of the library) as a `QFunction`, or an actor `Policy` and a critic
//! `ValueFunction`.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::approx::LinearFunction;
use rlcontrol::experiment::FittedQ;
use rlcontrol::experiment::overrides::pick;
use rlcontrol::experiment::{
    ControlExperiment, ControlResult, ControlRun, Learned, OnlineAlgorithm, ReferenceSpec,
};
use rlcontrol::validate::Settings;

use crate::actions::Actions;
use crate::arrays::vector;
use crate::arrays::{index_array, reals};
use crate::errors::{IntoPy, invalid};
use crate::learned::{PyPolicy, PyQFunction, PyValueFunction};
use crate::learning::{PerTrial, learner_settings};
use crate::observer::run_detached;
use crate::results::{plot_with, plotted_result};
use crate::rollouts::trajectory_of_record;
use crate::settings::approximator_spec;
use crate::settings::{SettingsView, restore_classes, settings_class};
use crate::systems::PySystem;
use rlcontrol::systems::ContinuousSystem;

learner_settings!(
    rlcontrol::online::OnlineLspi => "OnlineLspi",
    rlcontrol::online::ActorCritic => "ActorCritic",
    rlcontrol::td::ApproxDyna => "ApproxDyna",
);

/// What a learning call asks for besides the learner; what it does not give comes from the
/// library's preset of the system and learner (`ControlExperiment::for_system`).
pub(crate) struct Options<'a, 'py> {
    /// The keywords the learner's settings were given (the others take the preset's values).
    pub(crate) given: &'a [String],
    /// Trials per run.
    pub(crate) trials: Option<usize>,
    /// Runs.
    pub(crate) runs: Option<usize>,
    /// Steps per trial (default: the system's trial length).
    pub(crate) max_steps: Option<usize>,
    /// The master seed.
    pub(crate) seed: u64,
    /// The linear basis (default: the CLI's for the learner).
    pub(crate) approximator: Option<&'a Bound<'py, PyAny>>,
    /// The discrete actions (default: the system's).
    pub(crate) actions: Option<Actions>,
    /// A known reference return (default: the preset's, fuzzy Q-iteration on a fine grid).
    pub(crate) reference: Option<f64>,
}

plotted_result! {
    /// One run of an online learner on a continuous system.
    ControlRunResult("ControlRun") {
        /// The greedy (or actor) policy's discounted return from the test state after each
        /// trial, float64 `(T,)`.
        greedy_returns: Py<PyAny>,
        /// The discounted return of each (exploring) trial from its initial state, float64 `(T,)`.
        trial_returns: Py<PyAny>,
        /// The steps of each trial, int64 `(T,)`.
        steps: Py<PyAny>,
        /// The final policy's greedy (or actor) return from the test state: the greedy return
        /// after the last trial.
        final_return: f64,
        /// Whether the final return is within 5% (the experiment's margin) of the reference.
        within_at_end: bool,
        /// Whether the greedy return stays within the margin over the last 10% of the trials.
        stays_within: bool,
        /// The system's task criterion, named with its thresholds (`settled near 0 (…)`).
        task: String,
        /// Whether the final policy's trajectory from the test state meets the task criterion.
        task_met: bool,
        /// What the task criterion measured on that trajectory (`ends at (0.10, 0.007)`).
        task_detail: String,
        /// Secondary: the first trial (from 1) whose greedy return touched the 5% band, or
        /// None; not a measure of the final policy, which may have left the band since.
        reached_at_trial: Option<usize>,
        /// Secondary: the environment steps up to and including that trial, or None.
        reached_at_step: Option<u64>,
        /// The mean return of the final policy over the system's evaluation states.
        mean_return: f64,
        /// The final policy's trajectory from the test state (`Trajectory`).
        trajectory: Py<PyAny>,
        /// The learned Q-function (`QFunction`), None for actor-critic.
        q: Py<PyAny>,
        /// The learned policy (`Policy`: greedy in `q`, or the actor).
        policy: Py<PyAny>,
        /// Actor-critic's critic (`ValueFunction`), None for the Q-based learners.
        critic: Py<PyAny>,
        /// The reference return from the test state.
        reference: f64,
        /// The run's seed.
        seed: u64,
        /// The experiment's settings as the library ran them (its preset of the system and
        /// learner with what was given on top), the dict an experiment file would hold.
        settings: Py<PyAny>,
    }
    methods {
        /// The greedy return after every trial against the reference (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_control", kwargs)
        }
    }
}

plotted_result! {
    /// Seeded runs of an online learner on a continuous system, with mean curves.
    ControlCurves("ControlCurves") {
        /// Every run (`ControlRun`), in run order.
        runs: Py<PyAny>,
        /// The greedy returns of every run, float64 `(R, T)`.
        greedy_returns: Py<PyAny>,
        /// The trial returns of every run, float64 `(R, T)`.
        trial_returns: Py<PyAny>,
        /// Mean, lower and upper end of the 95% interval across runs of the greedy return
        /// (row 0) and of the trial return (row 1), float64 `(2, T, 3)`.
        intervals: Py<PyAny>,
        /// The reference return from the test state.
        reference: f64,
        /// The mean over the runs of the final policies' greedy returns from the test state.
        final_return: f64,
        /// The 95% interval `(lower, upper)` of that mean.
        final_return_interval: (f64, f64),
        /// The fraction of runs whose final return is within 5% of the reference.
        fraction_within_at_end: f64,
        /// The fraction of runs whose greedy return stays within 5% over the last 10% of the
        /// trials.
        fraction_staying_within: f64,
        /// The system's task criterion, named with its thresholds.
        task: String,
        /// The runs whose final policy meets the task criterion from the test state.
        runs_meeting_task: usize,
        /// Secondary: the runs whose greedy return touched the 5% band in some trial.
        runs_reaching: usize,
        /// Environment steps over all runs.
        total_steps: u64,
        /// `iteration-limit` or `stopped`.
        termination: String,
    }
    methods {
        /// The mean greedy return per trial with its 95% band and the reference (a matplotlib
        /// Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_control_curves", kwargs)
        }
    }
}

/// The experiment of `algorithm` on `system` with `options`.
fn experiment(
    py: Python<'_>,
    algorithm: Option<OnlineAlgorithm>,
    name: &str,
    system: &Bound<'_, PyAny>,
    options: &Options<'_, '_>,
) -> PyResult<(ControlExperiment, ContinuousSystem)> {
    if system.cast::<crate::mdp::PyFiniteMdp>().is_ok() {
        return Err(invalid(
            py,
            format!(
                "system is a FiniteMdp, but {name} learns on continuous systems only ({}: \
                 rlcontrol.systems.build(name)); on a FiniteMdp use QLearning, Sarsa, \
                 ExpectedSarsa, QLambda, SarsaLambda, ExperienceReplay, DynaQ, \
                 McPolicyIteration or OptimisticMc",
                rlcontrol::systems::continuous_names()
            ),
        ));
    }
    let Ok(continuous) = system.cast::<PySystem>() else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "system is a {}; expected a System (rlcontrol.systems.build(name)) or a FiniteMdp",
            system.get_type().name()?
        )));
    };
    let Some(algorithm) = algorithm else {
        return Err(invalid(
            py,
            format!(
                "{name} learns on finite MDPs only; on continuous systems use QLearning, Sarsa, QLambda, ExperienceReplay, ApproxDyna, OnlineLspi or ActorCritic"
            ),
        ));
    };
    let continuous = continuous.get();
    let kind = algorithm.name();
    let mut experiment = ControlExperiment::for_system(&continuous.spec, kind).py_err(py)?;
    // The keywords given replace the preset's; `lambda_` is the library's `lambda`.
    let given: Vec<&str> = options
        .given
        .iter()
        .map(|k| if k == "lambda_" { "lambda" } else { k.as_str() })
        .chain(["kind"])
        .collect();
    experiment.algorithm = pick(&experiment.algorithm, &algorithm, &given).py_err(py)?;
    if let Some(a) = options.approximator {
        experiment.approximator = approximator_spec(py, a)?;
    }
    if let Some(values) = &options.actions {
        experiment.actions = values.0.clone();
    }
    experiment.runs = options.runs.unwrap_or(experiment.runs);
    experiment.trials = options.trials.unwrap_or(experiment.trials);
    experiment.max_steps = options.max_steps.unwrap_or(experiment.max_steps);
    experiment.seed = options.seed;
    if let Some(value) = options.reference {
        experiment.reference = ReferenceSpec::Return { value };
    }
    experiment.check().py_err(py)?;
    Ok((experiment, continuous.system.clone()))
}

/// Runs the experiment with Ctrl-C and the per-trial observer.
fn run(
    py: Python<'_>,
    experiment: &ControlExperiment,
    observer: Option<Py<PyAny>>,
) -> PyResult<ControlResult> {
    run_detached(py, observer, |w| experiment.run(&mut PerTrial(w)))?.py_err(py)
}

/// One run of an online learner: `ControlRun`.
pub(crate) fn learn(
    py: Python<'_>,
    algorithm: Option<OnlineAlgorithm>,
    name: &str,
    system: &Bound<'_, PyAny>,
    options: Options<'_, '_>,
    observer: Option<Py<PyAny>>,
) -> PyResult<Py<PyAny>> {
    let (experiment, continuous) = experiment(py, algorithm, name, system, &options)?;
    let mut result = run(py, &experiment, observer)?;
    let reference = result.reference;
    let Some(first) = result.runs.pop() else {
        return Err(invalid(py, "the run was stopped before its first trial"));
    };
    let r = control_run(py, &experiment, &continuous, first, reference, &result.task)?;
    Ok(Py::new(py, r)?.into_any())
}

/// `runs` seeded runs of an online learner: `ControlCurves`.
pub(crate) fn run_experiment(
    py: Python<'_>,
    algorithm: Option<OnlineAlgorithm>,
    name: &str,
    system: &Bound<'_, PyAny>,
    options: Options<'_, '_>,
    observer: Option<Py<PyAny>>,
) -> PyResult<Py<PyAny>> {
    let (experiment, continuous) = experiment(py, algorithm, name, system, &options)?;
    let result = run(py, &experiment, observer)?;
    let (runs, trials) = (result.runs.len(), result.greedy_return.len());
    let matrix = |pick: fn(&ControlRun) -> &Vec<f64>| -> PyResult<Py<PyAny>> {
        let values = result.runs.iter().flat_map(|r| pick(r).clone());
        reals(py, &[runs, trials], values.collect())
    };
    let greedy_returns = matrix(|r| &r.greedy_return)?;
    let trial_returns = matrix(|r| &r.trial_return)?;
    let mut intervals = Vec::with_capacity(2 * trials * 3);
    for curve in [&result.greedy_return, &result.trial_return] {
        for m in curve {
            intervals.extend([m.mean, m.lower, m.upper]);
        }
    }
    let runs_list = pyo3::types::PyList::empty(py);
    let (reference, termination) = (result.reference, result.termination);
    let (task, finals) = (result.task.clone(), result.final_return);
    for r in result.runs {
        runs_list.append(control_run(
            py,
            &experiment,
            &continuous,
            r,
            reference,
            &task,
        )?)?;
    }
    let curves = ControlCurves {
        runs: runs_list.into_any().unbind(),
        greedy_returns,
        trial_returns,
        intervals: reals(py, &[2, trials, 3], intervals)?,
        reference,
        final_return: finals.mean,
        final_return_interval: (finals.lower, finals.upper),
        fraction_within_at_end: result.fraction_within_at_end,
        fraction_staying_within: result.fraction_staying_within,
        task,
        runs_meeting_task: result.runs_meeting_task,
        runs_reaching: result.runs_reaching,
        total_steps: result.total_steps,
        termination: termination.name().to_string(),
    };
    Ok(Py::new(py, curves)?.into_any())
}

/// A library run as the Python class, its learned functions included.
fn control_run(
    py: Python<'_>,
    experiment: &ControlExperiment,
    system: &ContinuousSystem,
    run: ControlRun,
    reference: f64,
    task: &str,
) -> PyResult<ControlRunResult> {
    let gamma = system.gamma();
    let none = || py.None();
    let (q, policy, critic) = match run.learned {
        Some(Learned::Q(q)) => {
            let q = PyQFunction::new(FittedQ::Linear(q), experiment.actions.clone()).py_err(py)?;
            let policy = q.policy();
            (
                Py::new(py, q)?.into_any(),
                Py::new(py, policy)?.into_any(),
                none(),
            )
        }
        Some(Learned::ActorCritic {
            features,
            actor,
            critic,
            bounds,
        }) => {
            let actor = LinearFunction::new(features.clone(), actor).py_err(py)?;
            let critic = LinearFunction::new(features, critic).py_err(py)?;
            let policy = PyPolicy::actor(actor, bounds.0, bounds.1).py_err(py)?;
            let critic = PyValueFunction {
                inner: Arc::new(critic),
            };
            (
                none(),
                Py::new(py, policy)?.into_any(),
                Py::new(py, critic)?.into_any(),
            )
        }
        None => (none(), none(), none()),
    };
    let sampling_time = system.preset().sampling_time;
    // The continuous systems have no terminal states.
    let trajectory = trajectory_of_record(py, &run.trajectory, gamma, sampling_time, false)?;
    let steps: Vec<usize> = run.steps.iter().map(|&s| s as usize).collect();
    Ok(ControlRunResult {
        greedy_returns: vector(py, run.greedy_return)?,
        trial_returns: vector(py, run.trial_return)?,
        steps: index_array(py, &[steps.len()], steps)?,
        final_return: run.final_return,
        within_at_end: run.within_at_end,
        stays_within: run.stays_within,
        task: task.to_string(),
        task_met: run.task.met,
        task_detail: run.task.detail,
        reached_at_trial: run.reached_at_trial,
        reached_at_step: run.reached_at_step,
        mean_return: run.mean_return,
        trajectory: Py::new(py, trajectory)?.into_any(),
        q,
        policy,
        critic,
        reference,
        seed: run.seed,
        settings: match serde_json::to_value(experiment) {
            Ok(value) => crate::settings::to_python(py, &value)?.unbind(),
            Err(_) => py.None(),
        },
    })
}

/// The settings class of a learner that runs on continuous systems only.
macro_rules! online_class {
    (
        $(#[doc = $doc:literal])*
        $name:ident($inner:ty), $variant:ident
    ) => {
        settings_class! {
            $(#[doc = $doc])*
            $name($inner) {
                /// One seeded run of `trials` trials on a continuous `System` with a linear
                /// `approximator`: a `ControlRun`. What is not given (the settings' keywords
                /// included) takes the library's preset of the system and learner, as
                /// `rlcontrol learn` does. `observer(trial, discounted_return)` sees every trial.
                #[pyo3(signature = (system, trials=None, *, max_steps=None, seed=crate::arguments::Seed(0), approximator=None, actions=None, reference=None, observer=None))]
                #[pyo3(text_signature = "($self, system, trials=None, *, max_steps=None, seed=0, approximator=None, actions=None, reference=None, observer=None)")]
                #[allow(clippy::too_many_arguments)]
                fn learn(
                    &self,
                    py: Python<'_>,
                    system: &Bound<'_, PyAny>,
                    trials: Option<crate::arguments::Trials>,
                    max_steps: Option<crate::arguments::MaxSteps>,
                    seed: crate::arguments::Seed,
                    approximator: Option<&Bound<'_, PyAny>>,
                    actions: Option<Actions>,
                    reference: Option<crate::arguments::Reference>,
                    observer: Option<Py<PyAny>>,
                ) -> PyResult<Py<PyAny>> {
                    let (trials, max_steps, seed, reference) = (trials.map(|t| t.0), max_steps.map(|m| m.0), seed.0, reference.map(|r| r.0));
                    let options = Options { given: &self.given, trials, runs: Some(1), max_steps, seed, approximator, actions, reference };
                    let algorithm = Some(OnlineAlgorithm::$variant(self.inner.clone()));
                    learn(py, algorithm, <$inner as SettingsView>::NAME, system, options, observer)
                }

                /// `runs` seeded runs (default 10) in parallel: `ControlCurves`.
                #[pyo3(signature = (system, trials=None, *, runs=None, max_steps=None, seed=crate::arguments::Seed(0), approximator=None, actions=None, reference=None, observer=None))]
                #[pyo3(text_signature = "($self, system, trials=None, *, runs=None, max_steps=None, seed=0, approximator=None, actions=None, reference=None, observer=None)")]
                #[allow(clippy::too_many_arguments)]
                fn run_experiment(
                    &self,
                    py: Python<'_>,
                    system: &Bound<'_, PyAny>,
                    trials: Option<crate::arguments::Trials>,
                    runs: Option<crate::arguments::Runs>,
                    max_steps: Option<crate::arguments::MaxSteps>,
                    seed: crate::arguments::Seed,
                    approximator: Option<&Bound<'_, PyAny>>,
                    actions: Option<Actions>,
                    reference: Option<crate::arguments::Reference>,
                    observer: Option<Py<PyAny>>,
                ) -> PyResult<Py<PyAny>> {
                    let (trials, max_steps, seed, reference) = (trials.map(|t| t.0), max_steps.map(|m| m.0), seed.0, reference.map(|r| r.0));
                    let runs = runs.map(|r| r.0);
                    let options = Options { given: &self.given, trials, runs, max_steps, seed, approximator, actions, reference };
                    let algorithm = Some(OnlineAlgorithm::$variant(self.inner.clone()));
                    run_experiment(py, algorithm, <$inner as SettingsView>::NAME, system, options, observer)
                }
            }
        }
    };
}

online_class! {
    /// Online LSPI: LSTD-Q statistics updated at every step, the policy improved every
    /// `improvement_interval` steps.
    OnlineLspi(rlcontrol::online::OnlineLspi), OnlineLspi
}

online_class! {
    /// Actor-critic (Alg. 9.3): actor `ĥ(x) = φ(x)ᵀϑ` and critic `V̂(x) = φ(x)ᵀθ`, action
    /// `u = sat(ĥ(x) + Δu)`, `Δu ~ N(0, σ)`.
    ActorCritic(rlcontrol::online::ActorCritic), ActorCritic
}

online_class! {
    /// Approximate Dyna-Q with a learned generalizing model: approximate Q-learning
    /// (Alg. 9.1), `θ += α [r + γ max_u' φ(x',u')ᵀθ − φ(x,u)ᵀθ] φ(x,u)`, on every real
    /// transition, then `planning_steps` updates of the same rule on transitions predicted by
    /// a model learned from the real ones, from stored states (continuous systems only).
    ApproxDyna(rlcontrol::td::ApproxDyna), ApproxDyna
}

/// Registers the classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<OnlineLspi>()?;
    module.add_class::<ApproxDyna>()?;
    module.add_class::<ActorCritic>()?;
    module.add_class::<ControlRunResult>()?;
    module.add_class::<ControlCurves>()?;
    Ok(())
}

/// Rebuilds pickled settings of these classes.
pub(crate) fn restore(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: &[String],
) -> Option<PyResult<Py<PyAny>>> {
    restore_classes!(py, name, text, given;
        OnlineLspi(rlcontrol::online::OnlineLspi),
        ActorCritic(rlcontrol::online::ActorCritic),
        ApproxDyna(rlcontrol::td::ApproxDyna),
    )
}
