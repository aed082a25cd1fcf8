//! Optimistic Monte Carlo (Alg. 4.2): after every trial `Q(x,u) = A(x,u)/C(x,u)` for the pairs
//! it visited, with `A` and `C` accumulated over all trials (never reset); the exploring
//! (ε-greedy) policy acts on the current `Q`.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::core::{ReturnStats, Visits};
use crate::error::Result;
use crate::explore::{Counts, Exploration};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::random::{Rng, seeded};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// Settings of optimistic Monte Carlo (Alg. 4.2).
///
/// Update rule: after every trial, `Q(x,u) = A(x,u)/C(x,u)` with `A`, `C` summed over all trials.
///
/// Actions are chosen by `exploration` on the current `Q` (ε-greedy in the literature; its
/// schedule counts steps, trials, or previous visits of the state). With exploring starts the
/// first action of every trial is uniformly random instead. Returns are computed as in
/// [`McPolicyIteration`](super::McPolicyIteration): backwards at the end of the trial, first
/// visit or every visit, truncated sums for truncated trials. `Q` starts at 0 and pairs never
/// visited keep 0.
///
/// ```
/// use rlcontrol::explore::{Exploration, Schedule};
/// use rlcontrol::learning::{TabularAgent, run_trials};
/// use rlcontrol::mc::{OptimisticMc, Visits, mc_horizon};
/// use rlcontrol::mdp::Environment;
/// use rlcontrol::observe::NoObserver;
/// use std::ops::ControlFlow;
///
/// let robot = rlcontrol::systems::cleaning_robot();
/// let settings = OptimisticMc {
///     exploration: Exploration::epsilon_greedy(Schedule::constant(0.2)),
///     visits: Visits::FirstVisit,
///     exploring_starts: false,
/// };
/// let mut agent = settings.agent(&robot, 1).unwrap();
/// let mut env = Environment::new(robot.clone(), mc_horizon(&robot, 0.01).unwrap(), 2);
/// run_trials(&mut env, &mut agent, 200, &mut NoObserver, |_, _| ControlFlow::Continue(()));
/// assert_eq!(agent.q().get(4, 1), 5.0); // right from 4 always earns 5 and ends the trial
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimisticMc {
    /// How actions are chosen from `Q` (default ε-greedy with ε = 0.1).
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// First-visit or every-visit estimates.
    #[serde(default)]
    pub visits: Visits,
    /// Whether the first action of every trial is uniformly random.
    #[serde(default)]
    pub exploring_starts: bool,
}

fn default_exploration() -> Exploration {
    Exploration::epsilon_greedy(crate::explore::Schedule::constant(0.1))
}

impl Default for OptimisticMc {
    /// ε-greedy with a constant ε = 0.1, first visit, no exploring starts.
    fn default() -> Self {
        OptimisticMc {
            exploration: default_exploration(),
            visits: Visits::FirstVisit,
            exploring_starts: false,
        }
    }
}

impl Settings for OptimisticMc {
    fn check(&self) -> Result<()> {
        self.exploration.check()
    }
}

impl OptimisticMc {
    /// A learner for `mdp` with its generator seeded by `seed`, after checking the exploration
    /// schedule (`ε ∈ [0, 1]`, `τ ≥ 0`).
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<OptimisticMcAgent> {
        self.agent_for(mdp.num_states(), mdp.num_actions(), mdp.gamma(), seed)
    }

    /// A learner over `states × actions` known only through the trials it observes (an
    /// environment without a model, as a Gymnasium one), returns discounted by `gamma ∈ [0, 1]`
    /// (its trials always end: terminated, or truncated at the step limit), after checking the
    /// exploration schedule as [`OptimisticMc::agent`] does.
    pub fn agent_for(
        &self,
        states: usize,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> Result<OptimisticMcAgent> {
        let settings = self.checked()?;
        validate::episodic_gamma("gamma", gamma, true)?;
        validate::at_least("actions", actions, 1)?;
        Ok(OptimisticMcAgent {
            stats: ReturnStats::new(states, actions, gamma, settings.visits),
            q: QTable::zeros(states, actions),
            exploration: settings.exploration,
            exploring_starts: settings.exploring_starts,
            state_visits: vec![0; states],
            steps: 0,
            trials: 0,
            rng: seeded(seed),
        })
    }
}

/// A running optimistic Monte Carlo learner (see [`OptimisticMc`]).
#[derive(Debug, Clone)]
pub struct OptimisticMcAgent {
    stats: ReturnStats,
    q: QTable,
    exploration: Exploration,
    exploring_starts: bool,
    state_visits: Vec<u64>,
    steps: u64,
    trials: u64,
    rng: Rng,
}

impl OptimisticMcAgent {
    /// `A(x,u)`: the sum of the returns after the counted visits of `(x,u)` over all trials.
    pub fn return_sum(&self, state: usize, action: usize) -> f64 {
        self.stats.sum(state, action)
    }

    /// `C(x,u)`: the number of counted visits of `(x,u)` over all trials.
    pub fn visit_count(&self, state: usize, action: usize) -> u64 {
        self.stats.count(state, action)
    }

    /// Trials completed (one improvement each).
    pub fn trials(&self) -> usize {
        self.trials as usize
    }

    /// Steps observed.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

impl Agent<usize, usize> for OptimisticMcAgent {
    fn act(&mut self, state: &usize) -> usize {
        let counts = Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.state_visits[*state],
        };
        self.state_visits[*state] += 1;
        if self.exploring_starts && self.stats.trial_len() == 0 {
            self.rng.random_range(0..self.stats.num_actions())
        } else {
            self.exploration
                .choose(self.q.row(*state), counts, &mut self.rng)
                .action
        }
    }

    fn observe(&mut self, transition: &Transition<usize, usize>) {
        self.stats.record(transition);
        self.steps += 1;
    }

    fn end_trial(&mut self) {
        self.stats.accumulate();
        // Only the pairs of this trial changed their A and C.
        let values = self.q.values_mut();
        for pair in self.stats.trial_pairs() {
            if let Some(estimate) = self.stats.estimate(pair) {
                values[pair] = estimate;
            }
        }
        self.stats.clear_trial();
        self.trials += 1;
    }
}

impl TabularAgent for OptimisticMcAgent {
    /// The current estimate `Q = A/C` (0 for pairs never visited).
    fn q(&self) -> &QTable {
        &self.q
    }
}

impl crate::learning::TabularLearner for OptimisticMc {
    type Agent = OptimisticMcAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<OptimisticMcAgent> {
        self.agent(mdp, seed)
    }
}
