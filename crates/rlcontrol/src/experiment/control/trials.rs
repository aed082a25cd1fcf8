//! The online learners as [`Solver`]s: [`OnlineTrials`] is the problem of one learning run on
//! a continuous system — the system with its discrete actions, the linear basis, the trials
//! and their length, the seed — as [`Episodes`](crate::learning::Episodes) is for a table, and
//! every online learner's settings solve it into the run ([`ControlRun`]). It is one run of the
//! online experiment ([`ControlExperiment`]), which is the one implementation.
//!
//! ```
//! use rlcontrol::prelude::*;
//! use rlcontrol::experiment::OnlineTrials;
//! use rlcontrol::td::QLearning;
//! let mut problem = OnlineTrials::for_system("dc-motor", "approx-q-learning").unwrap();
//! problem.trials = 2;
//! problem.max_steps = 20;
//! problem.reference = Some(-441.0); // a known reference return: no fuzzy Q-iteration to compute
//! let run = QLearning::default().solve(&problem).unwrap();
//! assert_eq!(run.greedy_return.len(), 2);
//! ```

use super::{ControlExperiment, ControlRun, OnlineAlgorithm, ReferenceSpec};
use crate::approx::ApproximatorSpec;
use crate::error::{Error, Result};
use crate::mdp::ActionList;
use crate::observe::Observer;
use crate::online::{ActorCritic, OnlineLspi};
use crate::solver::Solver;
use crate::td::{ApproxDyna, ExperienceReplay, QLambda, QLearning, Sarsa, SarsaLambda};
use crate::validate::Settings;

/// One learning run on a continuous system: what an online learner is solved on.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct OnlineTrials {
    /// The continuous system, by name with its `:key=value` parameters.
    pub system: String,
    /// The discrete actions of the Q-based learners.
    pub actions: ActionList,
    /// The linear basis of the Q-function (or of actor and critic).
    pub approximator: ApproximatorSpec,
    /// Trials of the run.
    pub trials: usize,
    /// Steps per trial.
    pub max_steps: usize,
    /// The seed of the run (its environment and agent streams derive from it, as run 0 of an
    /// experiment with this master seed).
    pub seed: u64,
    /// A known reference return from the test state, or `None` for the preset's (fuzzy
    /// Q-iteration on a fine grid).
    pub reference: Option<f64>,
}

impl OnlineTrials {
    /// The run of `algorithm` on `system` at the library's presets (its actions, basis, trial
    /// count and length, seed 0).
    pub fn for_system(system: &str, algorithm: &str) -> Result<OnlineTrials> {
        let experiment = ControlExperiment::for_system(system, algorithm)?;
        Ok(OnlineTrials {
            system: experiment.system,
            actions: experiment.actions,
            approximator: experiment.approximator,
            trials: experiment.trials,
            max_steps: experiment.max_steps,
            seed: experiment.seed,
            reference: None,
        })
    }

    /// The one-run experiment of `algorithm` on this problem.
    fn experiment(&self, algorithm: OnlineAlgorithm) -> Result<ControlExperiment> {
        let mut experiment = ControlExperiment::for_system(&self.system, algorithm.name())?;
        experiment.actions = self.actions.clone();
        experiment.approximator = self.approximator.clone();
        experiment.trials = self.trials;
        experiment.max_steps = self.max_steps;
        experiment.seed = self.seed;
        experiment.runs = 1;
        experiment.algorithm = algorithm;
        if let Some(value) = self.reference {
            experiment.reference = ReferenceSpec::Return { value };
        }
        experiment.check()?;
        Ok(experiment)
    }
}

impl Solver<OnlineTrials> for OnlineAlgorithm {
    type Output = ControlRun;

    /// Runs the learner on the problem, the observer seeing every trial.
    fn solve_observed(
        &self,
        problem: &OnlineTrials,
        observer: &mut dyn Observer,
    ) -> Result<ControlRun> {
        let experiment = problem.experiment(self.clone())?;
        let mut result = experiment.run(observer)?;
        result
            .runs
            .pop()
            .ok_or_else(|| Error::Unsupported("the run was stopped before its first trial".into()))
    }
}

/// Each online learner's settings solve [`OnlineTrials`] as its online form.
macro_rules! online_solver {
    ($($settings:ty => $variant:ident),* $(,)?) => {$(
        impl Solver<OnlineTrials> for $settings {
            type Output = ControlRun;

            /// Runs the learner online on the problem's linear basis (its approximate form).
            fn solve_observed(
                &self,
                problem: &OnlineTrials,
                observer: &mut dyn Observer,
            ) -> Result<ControlRun> {
                OnlineAlgorithm::$variant(self.clone()).solve_observed(problem, observer)
            }
        }
    )*};
}

online_solver!(
    QLearning => ApproxQLearning,
    Sarsa => ApproxSarsa,
    QLambda => ApproxQLambda,
    SarsaLambda => ApproxSarsaLambda,
    ExperienceReplay => ApproxReplay,
    ApproxDyna => ApproxDyna,
    OnlineLspi => OnlineLspi,
    ActorCritic => ActorCritic,
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::NoObserver;

    /// Solving the problem is run 0 of the experiment with the same settings, bit for bit.
    #[test]
    fn a_solved_problem_is_run_zero_of_the_experiment() {
        let mut problem = OnlineTrials::for_system("dc-motor", "approx-sarsa").unwrap();
        problem.trials = 3;
        problem.max_steps = 30;
        problem.reference = Some(-441.0);
        let run = Sarsa::default().solve(&problem).unwrap();
        let mut experiment = ControlExperiment::for_system("dc-motor", "approx-sarsa").unwrap();
        experiment.algorithm = OnlineAlgorithm::ApproxSarsa(Sarsa::default());
        experiment.trials = 3;
        experiment.max_steps = 30;
        experiment.runs = 2;
        experiment.reference = ReferenceSpec::Return { value: -441.0 };
        let runs = experiment.run(&mut NoObserver).unwrap().runs;
        assert_eq!(run.greedy_return, runs[0].greedy_return);
        assert_eq!(run.seed, runs[0].seed);
        let invalid = OnlineTrials {
            trials: 0,
            ..problem
        };
        let e = Sarsa::default().solve(&invalid).unwrap_err();
        assert!(e.to_string().contains("trials"), "{e}");
    }
}
