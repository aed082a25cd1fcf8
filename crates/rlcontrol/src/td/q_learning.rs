//! Q-learning (Alg. 5.1; approximate, Alg. 9.1):
//! `Q(x_k,u_k) += α_k [r_{k+1} + γ max_u' Q(x_{k+1},u') − Q(x_k,u_k)]`, off-policy, with the
//! bootstrap term 0 when `x_{k+1}` is terminal. With an approximator the update moves θ along
//! `∇_θ Q(x_k,u_k)` ([`ActionValues`]).

use std::borrow::Borrow;

use serde::{Deserialize, Serialize};

use super::ActionValues;
use super::core::{TdCore, check_common};
use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

pub(crate) fn default_alpha() -> Schedule {
    Schedule::constant(0.1)
}

pub(crate) fn default_exploration() -> Exploration {
    Exploration::epsilon_greedy(Schedule::constant(0.1))
}

/// The Q-table a tabular learner starts from: `initial_q` in non-terminal states, 0 in
/// terminal ones (nothing is ever learned there); checks the model's γ, which may be 1 only
/// when the model has a terminal state (episodes end: [`validate::episodic_gamma`]).
pub(crate) fn initial_table(mdp: &FiniteMdp, initial_q: f64) -> Result<QTable> {
    validate::finite("initial_q", initial_q)?;
    validate::episodic_gamma("gamma", mdp.gamma(), mdp.terminal_states().contains(&true))?;
    let mut q = QTable::zeros(mdp.num_states(), mdp.num_actions());
    for x in (0..mdp.num_states()).filter(|&x| !mdp.terminal_states()[x]) {
        q.row_mut(x).fill(initial_q);
    }
    Ok(q)
}

/// The transition with its states seen as the action-value function's states.
pub(crate) fn view<X: Borrow<S>, S: ?Sized>(t: &Transition<X, usize>) -> Transition<&S, usize> {
    Transition {
        state: t.state.borrow(),
        action: t.action,
        reward: t.reward,
        next_state: t.next_state.borrow(),
        terminated: t.terminated,
        truncated: t.truncated,
    }
}

/// Settings of Q-learning (Alg. 5.1, 9.1):
/// `Q(x,u) += α [r + γ max_u' Q(x',u') − Q(x,u)]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QLearning {
    /// Learning-rate schedule `α_k ∈ [0, 1]` (per-pair visits for `Visit`).
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Initial value of `Q` in non-terminal states (tables; an approximator starts from its θ).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for QLearning {
    fn default() -> Self {
        QLearning {
            alpha: default_alpha(),
            exploration: default_exploration(),
            initial_q: 0.0,
        }
    }
}

impl Settings for QLearning {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        Ok(())
    }
}

impl QLearning {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLearningAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<QLearningAgent<Q>> {
        let settings = self.checked()?;
        Ok(QLearningAgent {
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
        })
    }
}

/// A running Q-learner.
#[derive(Debug, Clone)]
pub struct QLearningAgent<Q: ActionValues = QTable> {
    pub(crate) core: TdCore<Q>,
}

impl<Q: ActionValues> QLearningAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        self.core.trials += 1;
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// The Q-learning update of one transition.
    pub(crate) fn learn(&mut self, t: &Transition<&Q::State, usize>) {
        let alpha = self.core.alpha(t.state, t.action);
        let target = self.core.max_target(t.reward, t.next_state, t.terminated);
        self.core.update(t.state, t.action, alpha, target);
        self.core.count_update(self.core.q.num_actions());
        self.core.steps += 1;
    }

    /// Q-function evaluations so far in the notes' cost model: per step `1 + 2|U|` when the
    /// action was chosen greedily, `1 + |U|` when it was drawn at random (ε-greedy's
    /// exploration): the choice (`|U|` or none), `Q(x_k,u_k)` and `max_u' Q(x_{k+1},u')`.
    pub fn evaluations(&self) -> u64 {
        self.core.evaluations
    }
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for QLearningAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        self.core.choose(state.borrow()).action
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        self.learn(&view(t));
    }

    fn end_trial(&mut self) {
        QLearningAgent::end_trial(self);
    }
}

impl TabularAgent for QLearningAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

impl crate::learning::TabularLearner for QLearning {
    type Agent = QLearningAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<QLearningAgent> {
        self.agent(mdp, seed)
    }
}
