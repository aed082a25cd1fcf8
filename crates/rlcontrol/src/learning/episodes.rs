//! Learning runs through the solver protocol: a tabular learner's settings solve an
//! [`Episodes`] problem — trials of an environment built from a finite MDP — and return the
//! learned Q-table with the summary of every trial.

use std::ops::ControlFlow;

use serde::Serialize;

use super::{TabularAgent, run_trials};
use crate::error::Result;
use crate::mdp::{Environment, FiniteMdp};
use crate::memory::{self, Size};
use crate::observe::{Observer, TrialSummary};
use crate::random::derive_seed;
use crate::solver::{Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// The problem of one learning run: `trials` trials on `mdp`, each cut after `max_steps`
/// steps, from `seed` (the environment's generator gets `derive_seed(seed, 0)`, the agent's
/// `derive_seed(seed, 1)`, as run `i` of an experiment with seed `derive_seed(master, i)`).
#[derive(Debug, Clone, Copy)]
pub struct Episodes<'a> {
    /// The model the environment simulates.
    pub mdp: &'a FiniteMdp,
    /// Trials to run (≥ 1).
    pub trials: usize,
    /// Steps of a trial before it is truncated (≥ 1).
    pub max_steps: usize,
    /// The run's seed.
    pub seed: u64,
}

impl<'a> Episodes<'a> {
    /// `trials` trials on `mdp` of at most 1000 steps, seed 0.
    pub fn new(mdp: &'a FiniteMdp, trials: usize) -> Self {
        Episodes {
            mdp,
            trials,
            max_steps: 1000,
            seed: 0,
        }
    }

    /// The same problem with another seed.
    pub fn with_seed(self, seed: u64) -> Self {
        Episodes { seed, ..self }
    }

    /// The same problem with another step limit.
    pub fn with_max_steps(self, max_steps: usize) -> Self {
        Episodes { max_steps, ..self }
    }
}

/// A learner of Q-tables: what every tabular learner's settings provide.
pub trait TabularLearner: Settings {
    /// The running learner.
    type Agent: TabularAgent;

    /// A learner for `mdp` with its generator seeded by `seed`.
    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<Self::Agent>;
}

/// What a learning run returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LearningResult {
    /// The Q-table at the end of the run.
    #[serde(skip)]
    pub q: QTable,
    /// Every trial, in order.
    pub trials: Vec<TrialSummary>,
    /// Environment steps over all trials.
    pub steps: u64,
    /// [`Termination::IterationLimit`] when every trial ran, [`Termination::Stopped`] when the
    /// observer stopped the run.
    pub termination: Termination,
}

impl<L: TabularLearner> Solver<Episodes<'_>> for L {
    type Output = LearningResult;

    /// Runs the trials, reporting every step and trial to `observer`. More trials than the
    /// memory can hold the summaries of are an error naming `trials`, before any is run.
    ///
    /// ```
    /// use rlcontrol::learning::Episodes;
    /// use rlcontrol::prelude::*;
    /// use rlcontrol::td::QLearning;
    /// let robot = rlcontrol::systems::cleaning_robot();
    /// let run = QLearning::default().solve(&Episodes::new(&robot, 300).with_seed(7))?;
    /// assert_eq!(run.trials.len(), 300);
    /// assert!(run.q.get(4, 1) > 4.9); // right from 4 always earns 5
    /// assert_eq!(run.termination, Termination::IterationLimit);
    /// let huge = QLearning::default().solve(&Episodes::new(&robot, usize::MAX)).unwrap_err();
    /// assert!(huge.to_string().starts_with("trials = 18446744073709551615 is too large"));
    /// # Ok::<(), rlcontrol::Error>(())
    /// ```
    fn solve_observed(
        &self,
        problem: &Episodes<'_>,
        observer: &mut dyn Observer,
    ) -> Result<LearningResult> {
        let settings = self.checked()?;
        validate::at_least("trials", problem.trials, 1)?;
        validate::at_least("max_steps", problem.max_steps, 1)?;
        // Every trial's summary is kept: a count too large for the memory is refused first.
        let summary = std::mem::size_of::<TrialSummary>();
        memory::ensure("trials", problem.trials, Size::of(problem.trials, summary))?;
        let mut agent = settings.tabular_agent(problem.mdp, derive_seed(problem.seed, 1))?;
        let mut env = Environment::new(
            problem.mdp.clone(),
            problem.max_steps,
            derive_seed(problem.seed, 0),
        );
        let run = run_trials(&mut env, &mut agent, problem.trials, observer, |_, _| {
            ControlFlow::Continue(())
        });
        Ok(LearningResult {
            q: agent.q().clone(),
            trials: run.summaries,
            steps: run.steps,
            termination: run.termination,
        })
    }
}
