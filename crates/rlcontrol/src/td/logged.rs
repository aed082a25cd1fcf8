//! Learning from recorded transitions: a logged sequence is fed through a TD update once, in
//! the given order — what a control engineer does with data recorded on a plant.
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

use super::{SparseTraces, TRACE_THRESHOLD, TraceKind};
use crate::error::{Error, Result};
use crate::files::LoggedTransition;
use crate::tabular::QTable;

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

impl LoggedLearning {
    /// Feeds `log` (for `states` × `actions`) through the update once, from `Q = 0`.
    ///
    /// ```
    /// use rlcontrol::files::LoggedTransition;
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
        self.check()?;
        let mut q = QTable::zeros(states, actions);
        let mut traces = SparseTraces::new(states * actions, TRACE_THRESHOLD);
        let mut episode_start = true;
        for (i, t) in log.iter().enumerate() {
            if t.state >= states || t.next_state >= states || t.action >= actions {
                return Err(Error::Format(format!(
                    "row {}: state, next state or action outside {states} states × {actions} actions",
                    i + 1
                )));
            }
            if episode_start {
                traces.clear();
            }
            let next_action = match t.next_action {
                Some(u) => Some(u),
                None if !t.episode_end => log.get(i + 1).map(|n| n.action),
                None => None,
            };
            if let Some(u) = next_action.filter(|&u| u >= actions) {
                return Err(Error::Format(format!(
                    "row {}: next action {u} out of range",
                    i + 1
                )));
            }
            let bootstrap = if t.terminated {
                0.0
            } else {
                match self.rule {
                    LoggedRule::QLearning | LoggedRule::QLambda => q.max(t.next_state),
                    LoggedRule::ExpectedSarsa => {
                        let row = q.row(t.next_state);
                        let mean = row.iter().sum::<f64>() / actions as f64;
                        self.epsilon * mean + (1.0 - self.epsilon) * q.max(t.next_state)
                    }
                    LoggedRule::Sarsa | LoggedRule::SarsaLambda => match next_action {
                        Some(u) => q.get(t.next_state, u),
                        None => {
                            return Err(Error::Format(format!(
                                "row {}: SARSA needs the next action of a transition that ends its episode without termination (give next_action)",
                                i + 1
                            )));
                        }
                    },
                }
            };
            let target = t.reward + self.gamma * bootstrap;
            let current = q.get(t.state, t.action);
            let delta = target - current;
            match self.rule {
                LoggedRule::QLearning | LoggedRule::Sarsa | LoggedRule::ExpectedSarsa => {
                    q.set(t.state, t.action, current + self.alpha * delta);
                }
                LoggedRule::QLambda | LoggedRule::SarsaLambda => {
                    traces.visit(t.state * actions + t.action, TraceKind::Replacing);
                    let values = q.values_mut();
                    for &(pair, e) in traces.entries() {
                        values[pair as usize] += self.alpha * delta * e;
                    }
                    let cut = self.rule == LoggedRule::QLambda
                        && next_action.is_some_and(|u| {
                            let row = q.row(t.next_state);
                            row.iter().any(|&v| v > row[u])
                        });
                    if cut || t.episode_end {
                        traces.clear();
                    } else {
                        traces.decay(self.gamma * self.lambda);
                    }
                }
            }
            episode_start = t.episode_end;
        }
        Ok(q)
    }

    fn check(&self) -> Result<()> {
        let unit = |name: &str, v: f64| {
            if v.is_finite() && (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(Error::setting(name, v, "a number in [0, 1]"))
            }
        };
        unit("alpha", self.alpha)?;
        unit("lambda", self.lambda)?;
        unit("epsilon", self.epsilon)?;
        if !(self.gamma.is_finite() && (0.0..1.0).contains(&self.gamma)) {
            return Err(Error::setting("gamma", self.gamma, "a number in [0, 1)"));
        }
        Ok(())
    }
}
