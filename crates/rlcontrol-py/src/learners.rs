//! The settings classes of the learners, each with `learn` and `run_experiment`: on a
//! `FiniteMdp` the tabular runs of `learning/`, on a continuous `System` the online runs of
//! `online.rs` (above both, so that neither refers to the other).

use pyo3::prelude::*;

use crate::mdp::PyFiniteMdp;
use crate::settings::{SettingsView, restore_classes, settings_class};

/// The settings class of a tabular learner: `learn` and `run_experiment` on a FiniteMdp, and
/// on a continuous System when `$online` gives the learner's online form.
macro_rules! learner_class {
    (
        $(#[doc = $doc:literal])*
        $name:ident($inner:ty), $tabular:ident, $online:expr
    ) => {
        settings_class! {
            $(#[doc = $doc])*
            $name($inner) {
                /// One seeded run of `trials` trials: on a `FiniteMdp` (trials cut after
                /// `max_steps`, default 1000) a `LearningResult`; on a continuous `System`
                /// (the Q-based learners, with a linear `approximator` over the discrete
                /// `actions`) a `ControlRun`. `observer(trial, discounted_return)` sees every
                /// trial and stops the run by returning False.
                #[pyo3(signature = (system, trials=None, *, max_steps=None, seed=$crate::arguments::Seed(0), approximator=None, actions=None, reference=None, observer=None))]
                #[pyo3(text_signature = "($self, system, trials=None, *, max_steps=None, seed=0, approximator=None, actions=None, reference=None, observer=None)")]
                #[allow(clippy::too_many_arguments)]
                fn learn(
                    &self,
                    py: Python<'_>,
                    system: &Bound<'_, PyAny>,
                    trials: Option<$crate::arguments::Trials>,
                    max_steps: Option<$crate::arguments::MaxSteps>,
                    seed: $crate::arguments::Seed,
                    approximator: Option<&Bound<'_, PyAny>>,
                    actions: Option<$crate::actions::Actions>,
                    reference: Option<$crate::arguments::Reference>,
                    observer: Option<Py<PyAny>>,
                ) -> PyResult<Py<PyAny>> {
                    let (trials, max_steps, seed, reference) = (trials.map(|t| t.0), max_steps.map(|m| m.0), seed.0, reference.map(|r| r.0));
                    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
                        $crate::errors::refuse_continuous_options(py, &[
                            ("approximator", approximator.is_some()),
                            ("actions", actions.is_some()),
                            ("reference", reference.is_some()),
                        ])?;
                        let trials = trials.unwrap_or(rlcontrol::experiment::presets::TRIALS);
                        let r = $crate::learning::learn_finite(py, &self.inner, mdp.get(), trials, max_steps, seed, observer)?;
                        return Ok(Py::new(py, r)?.into_any());
                    }
                    let online: Option<rlcontrol::experiment::OnlineAlgorithm> = ($online)(&self.inner);
                    let options = $crate::online::Options { given: &self.given, trials, runs: Some(1), max_steps, seed, approximator, actions, reference };
                    $crate::online::learn(py, online, <$inner as SettingsView>::NAME, system, options, observer)
                }

                /// `runs` seeded runs (run `i` from `derive_seed(seed, i)`) in parallel: on a
                /// `FiniteMdp` (default 30 runs) `LearningCurves` with `‖Q − Q*‖∞` and the
                /// wrong actions after every trial; on a continuous `System` (default 10 runs)
                /// `ControlCurves` with the greedy return after every trial.
                #[pyo3(signature = (system, trials=None, *, runs=None, max_steps=None, seed=$crate::arguments::Seed(0), approximator=None, actions=None, reference=None, observer=None))]
                #[pyo3(text_signature = "($self, system, trials=None, *, runs=None, max_steps=None, seed=0, approximator=None, actions=None, reference=None, observer=None)")]
                #[allow(clippy::too_many_arguments)]
                fn run_experiment(
                    &self,
                    py: Python<'_>,
                    system: &Bound<'_, PyAny>,
                    trials: Option<$crate::arguments::Trials>,
                    runs: Option<$crate::arguments::Runs>,
                    max_steps: Option<$crate::arguments::MaxSteps>,
                    seed: $crate::arguments::Seed,
                    approximator: Option<&Bound<'_, PyAny>>,
                    actions: Option<$crate::actions::Actions>,
                    reference: Option<$crate::arguments::Reference>,
                    observer: Option<Py<PyAny>>,
                ) -> PyResult<Py<PyAny>> {
                    let (trials, max_steps, seed, reference) = (trials.map(|t| t.0), max_steps.map(|m| m.0), seed.0, reference.map(|r| r.0));
                    let runs = runs.map(|r| r.0);
                    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
                        $crate::errors::refuse_continuous_options(py, &[
                            ("approximator", approximator.is_some()),
                            ("actions", actions.is_some()),
                            ("reference", reference.is_some()),
                        ])?;
                        let algorithm = rlcontrol::experiment::TabularAlgorithm::$tabular(self.inner.clone());
                        let trials = trials.unwrap_or(rlcontrol::experiment::presets::TRIALS);
                        let r = $crate::learning::experiment_finite(py, algorithm, mdp.get(), trials, runs, max_steps, seed, observer)?;
                        return Ok(Py::new(py, r)?.into_any());
                    }
                    let online: Option<rlcontrol::experiment::OnlineAlgorithm> = ($online)(&self.inner);
                    let options = $crate::online::Options { given: &self.given, trials, runs, max_steps, seed, approximator, actions, reference };
                    $crate::online::run_experiment(py, online, <$inner as SettingsView>::NAME, system, options, observer)
                }
            }
        }
    };
}

use rlcontrol::experiment::OnlineAlgorithm as Online;

learner_class! {
    /// Q-learning (Alg. 5.1; approximate, Alg. 9.1): `Q(x,u) += α [r + γ max_u' Q(x',u') − Q(x,u)]`.
    QLearning(rlcontrol::td::QLearning), QLearning, |s: &rlcontrol::td::QLearning| Some(Online::ApproxQLearning(*s))
}

learner_class! {
    /// SARSA (Alg. 5.2; approximate, Alg. 9.2): `Q(x,u) += α [r + γ Q(x',u') − Q(x,u)]` with
    /// `u'` chosen before the update.
    Sarsa(rlcontrol::td::Sarsa), Sarsa, |s: &rlcontrol::td::Sarsa| Some(Online::ApproxSarsa(*s))
}

learner_class! {
    /// Expected SARSA: the target averages `Q(x', ·)` under the exploration policy.
    ExpectedSarsa(rlcontrol::td::ExpectedSarsa), ExpectedSarsa, |_: &rlcontrol::td::ExpectedSarsa| None
}

learner_class! {
    /// Watkins' Q(λ) (Alg. 6.1; approximate, Alg. 10.1) with sparse eligibility traces.
    QLambda(rlcontrol::td::QLambda), QLambda, |s: &rlcontrol::td::QLambda| Some(Online::ApproxQLambda(*s))
}

learner_class! {
    /// SARSA(λ) (Alg. 6.2; approximate on a continuous system, accumulating traces over θ)
    /// with sparse traces.
    SarsaLambda(rlcontrol::td::SarsaLambda), SarsaLambda, |s: &rlcontrol::td::SarsaLambda| Some(Online::ApproxSarsaLambda(*s))
}

learner_class! {
    /// Experience replay (Alg. 6.3; approximate, Alg. 10.2): after every update, `replays`
    /// stored samples or trials replayed with the same rule.
    ExperienceReplay(rlcontrol::td::ExperienceReplay), Replay, |s: &rlcontrol::td::ExperienceReplay| Some(Online::ApproxReplay(*s))
}

learner_class! {
    /// Dyna-Q (Alg. 6.4): a model learned from the data and `planning_steps` simulated
    /// updates after every real step.
    DynaQ(rlcontrol::td::DynaQ), DynaQ, |_: &rlcontrol::td::DynaQ| None
}

learner_class! {
    /// Monte Carlo policy iteration (Alg. 4.1): each policy evaluated by
    /// `trials_per_evaluation` trials (`Q = A/C`, restarted for every policy), then improved.
    McPolicyIteration(rlcontrol::mc::McPolicyIteration), McPolicyIteration, |_: &rlcontrol::mc::McPolicyIteration| None
}

learner_class! {
    /// Optimistic Monte Carlo (Alg. 4.2): the greedy policy improved after every trial.
    OptimisticMc(rlcontrol::mc::OptimisticMc), OptimisticMc, |_: &rlcontrol::mc::OptimisticMc| None
}

/// Registers the classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<QLearning>()?;
    module.add_class::<Sarsa>()?;
    module.add_class::<ExpectedSarsa>()?;
    module.add_class::<QLambda>()?;
    module.add_class::<SarsaLambda>()?;
    module.add_class::<ExperienceReplay>()?;
    module.add_class::<DynaQ>()?;
    module.add_class::<McPolicyIteration>()?;
    module.add_class::<OptimisticMc>()?;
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
        QLearning(rlcontrol::td::QLearning),
        Sarsa(rlcontrol::td::Sarsa),
        ExpectedSarsa(rlcontrol::td::ExpectedSarsa),
        QLambda(rlcontrol::td::QLambda),
        SarsaLambda(rlcontrol::td::SarsaLambda),
        ExperienceReplay(rlcontrol::td::ExperienceReplay),
        DynaQ(rlcontrol::td::DynaQ),
        McPolicyIteration(rlcontrol::mc::McPolicyIteration),
        OptimisticMc(rlcontrol::mc::OptimisticMc),
    )
}
