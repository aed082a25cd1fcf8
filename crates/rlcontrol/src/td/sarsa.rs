//! SARSA (Alg. 5.2; approximate, Alg. 9.2) and expected SARSA.
//!
//! SARSA: `Q(x_k,u_k) += α_k [r_{k+1} + γ Q(x_{k+1},u_{k+1}) − Q(x_k,u_k)]`, where `u_{k+1}`
//! is chosen (by the exploring policy) before the update and then applied: on-policy.
//! Expected SARSA replaces `Q(x_{k+1},u_{k+1})` by its expectation under the exploring policy,
//! `Σ_u' π(u'|x_{k+1}) Q(x_{k+1},u')`. A terminal `x_{k+1}` bootstraps 0.

use std::borrow::Borrow;

use serde::{Deserialize, Serialize};

use super::ActionValues;
use super::core::{TdCore, check_common};
use super::q_learning::{default_alpha, default_exploration, initial_table, view};
use crate::error::Result;
use crate::explore::{Counts, Exploration, Schedule, boltzmann_probabilities};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;
use crate::validate::Settings;

/// Settings of SARSA (Alg. 5.2, 9.2): `Q(x,u) += α [r + γ Q(x',u') − Q(x,u)]` with `u'`
/// chosen before the update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sarsa {
    /// Learning-rate schedule `α_k ∈ [0, 1]`.
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states (tables).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for Sarsa {
    fn default() -> Self {
        Sarsa {
            alpha: default_alpha(),
            exploration: default_exploration(),
            initial_q: 0.0,
        }
    }
}

impl Settings for Sarsa {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        Ok(())
    }
}

impl Sarsa {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<SarsaAgent<Q>> {
        let settings = self.checked()?;
        Ok(SarsaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            pending: Pending::default(),
        })
    }
}

/// The action chosen for the next state during the last update (SARSA, Q(λ)): the next
/// `act` in that state returns it.
#[derive(Debug, Clone)]
pub(crate) struct Pending<S: ?Sized + ToOwned<Owned: Clone + std::fmt::Debug>> {
    state: Option<S::Owned>,
    action: usize,
}

impl<S: ?Sized + ToOwned<Owned: Clone + std::fmt::Debug>> Default for Pending<S> {
    fn default() -> Self {
        Pending {
            state: None,
            action: 0,
        }
    }
}

impl<S: ?Sized + ToOwned<Owned: Clone + std::fmt::Debug> + PartialEq> Pending<S> {
    /// Remembers `action` for `state` (reusing the stored state's allocation).
    pub(crate) fn set(&mut self, state: &S, action: usize) {
        match &mut self.state {
            Some(stored) => state.clone_into(stored),
            None => self.state = Some(state.to_owned()),
        }
        self.action = action;
    }

    /// Forgets the pending action.
    pub(crate) fn clear(&mut self) {
        self.state = None;
    }

    /// The pending action if it was chosen for `state`; forgets it either way.
    pub(crate) fn take(&mut self, state: &S) -> Option<usize> {
        let hit = self
            .state
            .as_ref()
            .is_some_and(|stored| stored.borrow() == state);
        self.state = None;
        hit.then_some(self.action)
    }
}

/// A running SARSA learner.
#[derive(Debug, Clone)]
pub struct SarsaAgent<Q: ActionValues = QTable> {
    pub(crate) core: TdCore<Q>,
    pending: Pending<Q::State>,
}

impl<Q: ActionValues> SarsaAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
        self.pending.clear();
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The SARSA update of one transition with the next action `u'` (`None` at a terminal
    /// next state).
    pub(crate) fn learn(&mut self, t: &Transition<&Q::State, usize>, next_action: Option<usize>) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = self
            .core
            .action_target(t.reward, t.next_state, next_action, t.terminated);
        self.core.update(t.state, t.action, alpha, target);
        self.core.count_update(1);
        self.core.steps += 1;
    }

    /// Q-function evaluations so far in the notes' cost model: per step `2 + |U|` when the next
    /// action was chosen greedily, `2` when it was drawn at random (ε-greedy's exploration):
    /// the choice of `u_{k+1}` (`|U|` or none), `Q(x_k,u_k)` and `Q(x_{k+1},u_{k+1})`. The
    /// choice of a trial's first action is counted too (`|U|` or none).
    pub fn evaluations(&self) -> u64 {
        self.core.evaluations
    }
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for SarsaAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        let state = state.borrow();
        match self.pending.take(state) {
            Some(u) => u,
            None => self.core.choose(state).action,
        }
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        // u_{k+1} is chosen before the update (also on truncation, to bootstrap from it).
        let next_action = (!t.terminated).then(|| self.core.choose(t.next_state).action);
        self.learn(&t, next_action);
        match next_action {
            Some(u) if !t.truncated => self.pending.set(t.next_state, u),
            _ => self.pending.clear(),
        }
    }

    fn end_trial(&mut self) {
        SarsaAgent::end_trial(self);
    }
}

impl TabularAgent for SarsaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

/// Settings of expected SARSA: `Q(x,u) += α [r + γ Σ_u' π(u'|x') Q(x',u') − Q(x,u)]` under
/// the exploring policy `π`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExpectedSarsa {
    /// Learning-rate schedule `α_k ∈ [0, 1]`.
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen; the expectation is taken under this policy.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states (tables).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for ExpectedSarsa {
    fn default() -> Self {
        ExpectedSarsa {
            alpha: default_alpha(),
            exploration: default_exploration(),
            initial_q: 0.0,
        }
    }
}

impl Settings for ExpectedSarsa {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        Ok(())
    }
}

impl ExpectedSarsa {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ExpectedSarsaAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<ExpectedSarsaAgent<Q>> {
        let settings = self.checked()?;
        let actions = q.num_actions();
        Ok(ExpectedSarsaAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            probabilities: vec![0.0; actions],
        })
    }
}

/// A running expected-SARSA learner.
#[derive(Debug, Clone)]
pub struct ExpectedSarsaAgent<Q: ActionValues = QTable> {
    pub(crate) core: TdCore<Q>,
    probabilities: Vec<f64>,
}

/// `Σ_u π(u|x) Q(x,u)` of the exploring policy at `counts`; `scratch` holds `|U|` values.
pub(crate) fn expected_value(
    exploration: &Exploration,
    values: &[f64],
    counts: Counts,
    scratch: &mut [f64],
) -> f64 {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match exploration {
        Exploration::Greedy { .. } => max,
        Exploration::EpsilonGreedy { epsilon, .. } => {
            let epsilon = epsilon.value(counts);
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            epsilon * mean + (1.0 - epsilon) * max
        }
        Exploration::Boltzmann { temperature } => {
            boltzmann_probabilities(values, temperature.value(counts), scratch);
            scratch.iter().zip(values).map(|(p, v)| p * v).sum()
        }
    }
}

impl<Q: ActionValues> ExpectedSarsaAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The expected-SARSA update of one transition, the expectation under the exploring
    /// policy at `counts_next` (shared with learning from logged data).
    pub(crate) fn learn(&mut self, t: &Transition<&Q::State, usize>, counts_next: Counts) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = if t.terminated {
            t.reward
        } else {
            let core = &mut self.core;
            core.q
                .values(t.next_state, &mut core.scratch, &mut core.values);
            let expected = expected_value(
                &core.exploration,
                &core.values,
                counts_next,
                &mut self.probabilities,
            );
            t.reward + core.gamma * expected
        };
        self.core.update(t.state, t.action, alpha, target);
        self.core.steps += 1;
    }
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for ExpectedSarsaAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        self.core.choose(state.borrow()).action
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        // The expectation is under the policy of the next decision in x_{k+1}.
        let counts = self.core.next_counts(t.next_state);
        self.learn(&t, counts);
    }

    fn end_trial(&mut self) {
        ExpectedSarsaAgent::end_trial(self);
    }
}

impl TabularAgent for ExpectedSarsaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

impl crate::learning::TabularLearner for Sarsa {
    type Agent = SarsaAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaAgent> {
        self.agent(mdp, seed)
    }
}

impl crate::learning::TabularLearner for ExpectedSarsa {
    type Agent = ExpectedSarsaAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ExpectedSarsaAgent> {
        self.agent(mdp, seed)
    }
}
