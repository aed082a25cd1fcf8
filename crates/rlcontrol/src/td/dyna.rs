//! Dyna-Q (Alg. 6.4): Q-learning plus planning with a learned model.
//!
//! After each real step the model records the transition and `N` simulated Q-learning updates
//! are performed on previously observed state-action pairs (drawn uniformly). The model is
//! either deterministic (the last observed next state and reward of each pair) or stochastic
//! (the empirical distribution of next states with the mean reward of each `(x, u, x')`).
//! With `N = 0` the learner is exactly plain Q-learning.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::core::{TdCore, check_common};
use super::q_learning::{default_alpha, default_exploration, initial_table};
use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// The kind of model Dyna-Q learns.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum DynaModel {
    /// Last observed outcome per pair.
    #[default]
    Deterministic,
    /// Empirical next-state distribution and mean rewards.
    Stochastic,
}

/// The most planning updates per real step a Dyna learner takes (a larger count would run
/// for hours between two observer reports).
pub const MAX_PLANNING_STEPS: usize = 100_000;

fn default_planning_steps() -> usize {
    10
}

/// Settings of Dyna-Q (Alg. 6.4): Q-learning on each real transition, then `N` Q-learning
/// updates on transitions drawn from the learned model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DynaQ {
    /// Learning-rate schedule (simulated updates use the current value without counting visits).
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// `N`: simulated updates per real step.
    #[serde(default = "default_planning_steps")]
    pub planning_steps: usize,
    /// Deterministic or stochastic model.
    #[serde(default)]
    pub model: DynaModel,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

/// One observed outcome of a pair: next state, count, sum of rewards, terminal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Outcome {
    next: usize,
    count: u64,
    reward_sum: f64,
    terminated: bool,
}

impl Default for DynaQ {
    fn default() -> Self {
        DynaQ {
            alpha: default_alpha(),
            exploration: default_exploration(),
            planning_steps: default_planning_steps(),
            model: DynaModel::default(),
            initial_q: 0.0,
        }
    }
}

impl Settings for DynaQ {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        // Each real step runs this many model updates, with no report in between.
        validate::count_between("planning_steps", self.planning_steps, 0, MAX_PLANNING_STEPS)?;
        Ok(())
    }
}

impl DynaQ {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<DynaAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner starting from the table `q` (its model empty), with discount `gamma` (`γ = 1`
    /// for episodic tasks only: [`validate::episodic_gamma`](crate::validate::episodic_gamma)),
    /// on states and actions known only through the transitions it observes (an environment
    /// without a model, as a Gymnasium one).
    pub fn agent_with(&self, q: QTable, gamma: f64, seed: u64) -> Result<DynaAgent> {
        let settings = self.checked()?;
        let pairs = q.num_states() * q.num_actions();
        Ok(DynaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            settings: *self,
            outcomes: vec![Vec::new(); pairs],
            observed: Vec::new(),
        })
    }
}

/// A running Dyna-Q learner.
#[derive(Debug, Clone)]
pub struct DynaAgent {
    core: TdCore<QTable>,
    settings: DynaQ,
    /// Model: outcomes per pair.
    outcomes: Vec<Vec<Outcome>>,
    /// Pairs observed at least once, in order of first observation.
    observed: Vec<usize>,
}

impl DynaAgent {
    /// The model's prediction for `(state, action)`: `(next, probability, mean reward,
    /// terminated)` per observed outcome.
    pub fn model(&self, state: usize, action: usize) -> Vec<(usize, f64, f64, bool)> {
        let outcomes = &self.outcomes[state * self.core.q.num_actions() + action];
        let total: u64 = outcomes.iter().map(|o| o.count).sum();
        outcomes
            .iter()
            .map(|o| {
                (
                    o.next,
                    o.count as f64 / total as f64,
                    o.reward_sum / o.count as f64,
                    o.terminated,
                )
            })
            .collect()
    }

    fn record(&mut self, t: &Transition<usize, usize>) {
        let pair = t.state * self.core.q.num_actions() + t.action;
        let outcomes = &mut self.outcomes[pair];
        if outcomes.is_empty() {
            self.observed.push(pair);
        }
        let fresh = Outcome {
            next: t.next_state,
            count: 1,
            reward_sum: t.reward,
            terminated: t.terminated,
        };
        match self.settings.model {
            DynaModel::Deterministic => {
                outcomes.clear();
                outcomes.push(fresh);
            }
            DynaModel::Stochastic => match outcomes.iter_mut().find(|o| o.next == t.next_state) {
                Some(o) => {
                    o.count += 1;
                    o.reward_sum += t.reward;
                    o.terminated = t.terminated;
                }
                None => outcomes.push(fresh),
            },
        }
    }

    fn plan(&mut self) {
        let actions = self.core.q.num_actions();
        for _ in 0..self.settings.planning_steps {
            let pair = self.observed[self.core.rng.random_range(0..self.observed.len())];
            let outcomes = &self.outcomes[pair];
            let outcome = if outcomes.len() == 1 {
                outcomes[0]
            } else {
                let total: u64 = outcomes.iter().map(|o| o.count).sum();
                let mut draw = self.core.rng.random_range(0..total);
                let mut chosen = outcomes[outcomes.len() - 1];
                for o in outcomes {
                    if draw < o.count {
                        chosen = *o;
                        break;
                    }
                    draw -= o.count;
                }
                chosen
            };
            let (state, action) = (pair / actions, pair % actions);
            let reward = outcome.reward_sum / outcome.count as f64;
            let alpha = self.core.alpha_peek(&state, action);
            let target = self
                .core
                .max_target(reward, &outcome.next, outcome.terminated);
            self.core.update(&state, action, alpha, target);
        }
    }
}

impl Agent<usize, usize> for DynaAgent {
    fn act(&mut self, state: &usize) -> usize {
        self.core.choose(state).action
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        let alpha = self.core.alpha(&t.state, t.action);
        let target = self.core.max_target(t.reward, &t.next_state, t.terminated);
        self.core.update(&t.state, t.action, alpha, target);
        self.core.steps += 1;
        self.record(t);
        self.plan();
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
    }
}

impl TabularAgent for DynaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

impl crate::learning::TabularLearner for DynaQ {
    type Agent = DynaAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<DynaAgent> {
        self.agent(mdp, seed)
    }
}
