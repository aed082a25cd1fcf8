//! Learning from recorded transitions: a logged sequence is fed through a TD update once, in
//! the given order — what a control engineer does with data recorded on a plant. The updates
//! are those of the online learners ([`QLearning`], [`Sarsa`], ...), fed with the logged
//! next actions instead of chosen ones, so a log of an online run gives its Q bit for bit.
//!
//! - Q-learning: `Q(x,u) += α [r + γ max_u' Q(x',u') − Q(x,u)]`.
//! - SARSA: `Q(x,u) += α [r + γ Q(x',u') − Q(x,u)]` with `u'` the row's `next_action` where
//!   given, else the next row's action within the episode.
//! - Expected SARSA: the target averages `Q(x', ·)` under an ε-greedy policy of the current Q.
//! - Q(λ) and SARSA(λ): replacing traces decayed by `γλ`, cleared at every episode start;
//!   Q(λ) cuts them (Watkins) when the logged next action is not greedy.
//!
//! A terminated transition does not bootstrap. An episode that ends without termination
//! (truncated) bootstraps; SARSA then needs the row's `next_action`.

use serde::{Deserialize, Serialize};

use super::{ExpectedSarsa, QLambda, QLearning, Sarsa, SarsaLambda, TraceKind};
use crate::data::LoggedTransition;
use crate::error::{Error, Result};
use crate::explore::{Choice, Counts, Exploration, Schedule, is_greedy};
use crate::mdp::Transition;
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// The update fed with the logged data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoggedRule {
    /// Q-learning.
    QLearning,
    /// SARSA.
    Sarsa,
    /// Expected SARSA under ε-greedy.
    ExpectedSarsa,
    /// Watkins' Q(λ).
    QLambda,
    /// SARSA(λ).
    SarsaLambda,
}

/// Settings of learning from logged transitions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedLearning {
    /// The update rule.
    pub rule: LoggedRule,
    /// Constant learning rate `α ∈ [0, 1]`.
    pub alpha: f64,
    /// Discount factor `γ ∈ [0, 1)`.
    pub gamma: f64,
    /// Trace decay `λ ∈ [0, 1]` (Q(λ), SARSA(λ)).
    pub lambda: f64,
    /// `ε` of the target policy of expected SARSA.
    pub epsilon: f64,
}

impl Settings for LoggedLearning {
    fn check(&self) -> Result<()> {
        validate::unit_interval("alpha", self.alpha)?;
        validate::unit_interval("lambda", self.lambda)?;
        validate::unit_interval("epsilon", self.epsilon)?;
        validate::gamma("gamma", self.gamma)?;
        Ok(())
    }
}

impl LoggedLearning {
    /// Feeds `log` (for `states` × `actions`) through the update once, from `Q = 0`.
    ///
    /// ```
    /// use rlcontrol::data::LoggedTransition;
    /// use rlcontrol::td::{LoggedLearning, LoggedRule};
    /// let step = |x, u, r, next, end| LoggedTransition {
    ///     state: x, action: u, reward: r, next_state: next,
    ///     terminated: end, episode_end: end, next_action: None,
    /// };
    /// let log = [step(0, 0, 0.0, 1, false), step(1, 0, 1.0, 2, true)];
    /// let settings = LoggedLearning {
    ///     rule: LoggedRule::QLearning, alpha: 0.5, gamma: 0.9, lambda: 0.0, epsilon: 0.0,
    /// };
    /// let q = settings.learn(&log, 3, 1).unwrap();
    /// assert_eq!((q.get(0, 0), q.get(1, 0)), (0.0, 0.5));
    /// ```
    pub fn learn(&self, log: &[LoggedTransition], states: usize, actions: usize) -> Result<QTable> {
        let checked = self.checked()?;
        checked.check_log(log, states, actions)?;
        let q = QTable::try_zeros(states, actions)?;
        let alpha = Schedule::constant(checked.alpha);
        // The policy whose expectation expected SARSA takes; the other rules choose nothing.
        let exploration = Exploration::epsilon_greedy(Schedule::constant(checked.epsilon));
        let steps = log.iter().enumerate().map(|(i, t)| {
            let transition = Transition {
                state: t.state_index(),
                action: t.action_index(),
                reward: t.reward,
                next_state: t.next_state_index(),
                terminated: t.terminated,
                truncated: t.episode_end && !t.terminated,
            };
            (transition, next_action(log, i))
        });
        match checked.rule {
            LoggedRule::QLearning => {
                let settings = QLearning {
                    alpha,
                    exploration,
                    initial_q: 0.0,
                };
                let mut agent = settings.agent_with(q, checked.gamma, 0)?;
                for (t, _) in steps {
                    agent.learn(&borrowed(&t));
                }
                Ok(agent.core.q)
            }
            LoggedRule::Sarsa => {
                let settings = Sarsa {
                    alpha,
                    exploration,
                    initial_q: 0.0,
                };
                let mut agent = settings.agent_with(q, checked.gamma, 0)?;
                for (t, next) in steps {
                    agent.learn(&borrowed(&t), next);
                }
                Ok(agent.core.q)
            }
            LoggedRule::ExpectedSarsa => {
                let settings = ExpectedSarsa {
                    alpha,
                    exploration,
                    initial_q: 0.0,
                };
                let mut agent = settings.agent_with(q, checked.gamma, 0)?;
                for (t, _) in steps {
                    agent.learn(&borrowed(&t), Counts::default());
                }
                Ok(agent.core.q)
            }
            LoggedRule::QLambda => {
                let settings = QLambda {
                    alpha,
                    exploration,
                    lambda: checked.lambda,
                    traces: Some(TraceKind::Replacing),
                    watkins_reset: Some(true),
                    ..QLambda::default()
                };
                let mut agent = settings.agent_with(q, checked.gamma, 0)?;
                for (t, next) in steps {
                    agent.learn(&borrowed(&t));
                    if !t.episode_ends() {
                        // The logged next action cuts the traces when it is not greedy.
                        let row = agent.q().row(t.next_state);
                        let choice = match next {
                            Some(u) => Choice {
                                action: u,
                                greedy: is_greedy(row, u),
                                uniform: false,
                            },
                            None => Choice {
                                action: 0,
                                greedy: true,
                                uniform: false,
                            },
                        };
                        agent.continue_with(&t.next_state, choice);
                    }
                }
                Ok(agent.q().clone())
            }
            LoggedRule::SarsaLambda => {
                let settings = SarsaLambda {
                    alpha,
                    exploration,
                    lambda: checked.lambda,
                    traces: Some(TraceKind::Replacing),
                    ..SarsaLambda::default()
                };
                let mut agent = settings.agent_with(q, checked.gamma, 0)?;
                for (t, next) in steps {
                    agent.learn(&borrowed(&t), next);
                }
                Ok(agent.q().clone())
            }
        }
    }

    /// Checks every row against the model's `states × actions` and, for the SARSA-type rules,
    /// that a row ending its episode without termination records its next action; allocates
    /// nothing (the next actions are read from the log as the rows are fed, [`next_action`]).
    fn check_log(&self, log: &[LoggedTransition], states: usize, actions: usize) -> Result<()> {
        let sarsa = matches!(self.rule, LoggedRule::Sarsa | LoggedRule::SarsaLambda);
        for (i, t) in log.iter().enumerate() {
            if t.state_index() >= states
                || t.next_state_index() >= states
                || t.action_index() >= actions
            {
                return Err(Error::Format(format!(
                    "row {}: state, next state or action outside {states} states × {actions} actions",
                    i + 1
                )));
            }
            let next = next_action(log, i);
            if let Some(u) = next.filter(|&u| u >= actions) {
                return Err(Error::Format(format!(
                    "row {}: next action {u} out of range",
                    i + 1
                )));
            }
            if sarsa && !t.terminated && next.is_none() {
                return Err(Error::Format(format!(
                    "row {}: SARSA needs the next action of a transition that ends its episode without termination (give next_action)",
                    i + 1
                )));
            }
        }
        Ok(())
    }
}

/// The action applied in row `i`'s next state: the row's `next_action`, else the next row's
/// action within the episode.
fn next_action(log: &[LoggedTransition], i: usize) -> Option<usize> {
    let t = &log[i];
    match t.next_action_index() {
        Some(u) => Some(u),
        None if !t.episode_end => log.get(i + 1).map(LoggedTransition::action_index),
        None => None,
    }
}

fn borrowed(t: &Transition<usize, usize>) -> Transition<&usize, usize> {
    Transition {
        state: &t.state,
        action: t.action,
        reward: t.reward,
        next_state: &t.next_state,
        terminated: t.terminated,
        truncated: t.truncated,
    }
}
