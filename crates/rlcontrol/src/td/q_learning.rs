//! Q-learning (Alg. 5.1): `Q(x_k,u_k) += α_k [r_{k+1} + γ max_u' Q(x_{k+1},u') − Q(x_k,u_k)]`,
//! off-policy, with the bootstrap term 0 when `x_{k+1}` is terminal.

use serde::{Deserialize, Serialize};

use super::core::TabularCore;
use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;

/// Settings of Q-learning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QLearning {
    /// Learning-rate schedule `α_k` (per-pair visits for `Visit`).
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl QLearning {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLearningAgent> {
        Ok(QLearningAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
        })
    }
}

/// A running Q-learner.
#[derive(Debug, Clone)]
pub struct QLearningAgent {
    pub(crate) core: TabularCore,
}

impl Agent<usize, usize> for QLearningAgent {
    fn act(&mut self, state: &usize) -> usize {
        self.core.choose(*state).action
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = self.core.max_target(t.reward, t.next_state, t.terminated);
        self.core.update(t.state, t.action, alpha, target);
        self.core.steps += 1;
    }

    fn end_trial(&mut self) {
        self.core.trials += 1;
    }
}

impl TabularAgent for QLearningAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}
