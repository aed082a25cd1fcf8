//! SARSA (Alg. 5.2) and expected SARSA.
//!
//! SARSA: `Q(x_k,u_k) += α_k [r_{k+1} + γ Q(x_{k+1},u_{k+1}) − Q(x_k,u_k)]`, where `u_{k+1}`
//! is chosen (by the exploring policy) before the update and then applied: on-policy.
//! Expected SARSA replaces `Q(x_{k+1},u_{k+1})` by its expectation under the exploring policy,
//! `Σ_u' π(u'|x_{k+1}) Q(x_{k+1},u')`. A terminal `x_{k+1}` bootstraps 0.

use serde::{Deserialize, Serialize};

use super::core::TabularCore;
use crate::error::Result;
use crate::explore::{Counts, Exploration, Schedule, boltzmann_probabilities};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;

/// Settings of SARSA.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sarsa {
    /// Learning-rate schedule.
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl Sarsa {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<SarsaAgent> {
        Ok(SarsaAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
            pending: None,
        })
    }
}

/// A running SARSA learner.
#[derive(Debug, Clone)]
pub struct SarsaAgent {
    pub(crate) core: TabularCore,
    /// `(x_{k+1}, u_{k+1})` chosen during the last update.
    pub(crate) pending: Option<(usize, usize)>,
}

impl Agent<usize, usize> for SarsaAgent {
    fn act(&mut self, state: &usize) -> usize {
        match self.pending.take() {
            Some((x, u)) if x == *state => u,
            _ => self.core.choose(*state).action,
        }
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        // u_{k+1} is chosen before the update (also on truncation, to bootstrap from it).
        let next_action = (!t.terminated).then(|| self.core.choose(t.next_state).action);
        let alpha = self.core.alpha(t.state, t.action);
        let target = self
            .core
            .action_target(t.reward, t.next_state, next_action, t.terminated);
        self.core.update(t.state, t.action, alpha, target);
        self.core.steps += 1;
        self.pending = match next_action {
            Some(u) if !t.truncated => Some((t.next_state, u)),
            _ => None,
        };
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
        self.pending = None;
    }
}

impl TabularAgent for SarsaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

/// Settings of expected SARSA.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectedSarsa {
    /// Learning-rate schedule.
    pub alpha: Schedule,
    /// How actions are chosen; the expectation is taken under this policy.
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl ExpectedSarsa {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ExpectedSarsaAgent> {
        Ok(ExpectedSarsaAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
            scratch: vec![0.0; mdp.num_actions()],
        })
    }
}

/// A running expected-SARSA learner.
#[derive(Debug, Clone)]
pub struct ExpectedSarsaAgent {
    pub(crate) core: TabularCore,
    scratch: Vec<f64>,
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

impl ExpectedSarsaAgent {
    /// The expected-SARSA update of one transition (shared with learning from logged data).
    pub(crate) fn learn(&mut self, t: &Transition<usize, usize>, counts_next: Counts) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = if t.terminated {
            t.reward
        } else {
            let values = self.core.q.row(t.next_state);
            let expected = expected_value(
                &self.core.exploration,
                values,
                counts_next,
                &mut self.scratch,
            );
            t.reward + self.core.gamma * expected
        };
        self.core.update(t.state, t.action, alpha, target);
        self.core.steps += 1;
    }
}

impl Agent<usize, usize> for ExpectedSarsaAgent {
    fn act(&mut self, state: &usize) -> usize {
        self.core.choose(*state).action
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        // The expectation is under the policy of the next decision in x_{k+1}.
        let counts = self.core.next_counts(t.next_state);
        self.learn(t, counts);
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
    }
}

impl TabularAgent for ExpectedSarsaAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}
