//! Approximate TD learning with a linear discrete-action approximator
//! `Q̂(x, u_j) = φ(x)ᵀ θ_j` (Eq. 7.5) — approximate Q-learning (Alg. 9.1), approximate SARSA
//! (Alg. 9.2), approximate Q(λ) (Alg. 10.1) and approximate experience-replay Q-learning
//! (Alg. 10.2):
//!
//! - Q-learning: `θ += α [r + γ max_u' φ(x',u')ᵀθ − φ(x,u)ᵀθ] φ(x,u)`;
//! - SARSA: the same with `φ(x',u')ᵀθ` for the action `u'` chosen next (before the update);
//! - Q(λ): `e ← γλ e + φ(x,u)`, `θ += α δ e` with Q-learning's `δ`; the trace vector is sparse
//!   where φ is sparse, cleared at each episode start and (optionally, Watkins) after an
//!   exploratory action;
//! - replay: every sample is stored (bounded buffer, oldest evicted) and after each normal
//!   update `N` stored samples are replayed with the Q-learning update, forward, backward (the
//!   `N` most recent) or at random.
//!
//! A terminated transition bootstraps 0; a truncated one bootstraps normally. With one-hot
//! features these are exactly the tabular methods.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::approx::{Features, LinearQ, QApproximator, SparseFeatures};
use crate::error::{Error, Result};
use crate::explore::{Counts, Exploration, Schedule};
use crate::learning::Agent;
use crate::mdp::Transition;
use crate::offline::VectorState;
use crate::random::{Rng, seeded};
use crate::td::{ReplayOrder, SparseTraces, TRACE_THRESHOLD};

/// Which approximate TD method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ApproximateRule {
    /// Approximate Q-learning (Alg. 9.1).
    QLearning,
    /// Approximate SARSA (Alg. 9.2).
    Sarsa,
    /// Approximate Q(λ) (Alg. 10.1).
    QLambda {
        /// Trace decay `λ ∈ [0, 1]`.
        lambda: f64,
        /// Clear the traces after an exploratory action (Watkins).
        #[serde(default = "yes")]
        watkins_reset: bool,
    },
    /// Approximate experience-replay Q-learning (Alg. 10.2).
    Replay {
        /// `N`: samples replayed after each update.
        replays: usize,
        /// Forward, backward (the most recent first) or random.
        #[serde(default)]
        order: ReplayOrder,
        /// Most samples kept.
        #[serde(default = "capacity")]
        capacity: usize,
    },
}

fn yes() -> bool {
    true
}

fn capacity() -> usize {
    100_000
}

/// Settings of an approximate TD learner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApproximateTd {
    /// Learning-rate schedule (counts steps or trials).
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// The method.
    #[serde(flatten)]
    pub rule: ApproximateRule,
}

impl ApproximateTd {
    /// A learner over `features` × `actions` discrete actions with discount `gamma`, its
    /// generator seeded by `seed`, from `θ = 0`.
    pub fn agent<F: Features>(
        &self,
        features: F,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> Result<ApproximateTdAgent<F>> {
        self.alpha.check("alpha", 0.0, 1.0)?;
        self.exploration.check()?;
        if actions == 0 {
            return Err(Error::setting("actions", 0, "at least 1"));
        }
        if !(gamma.is_finite() && (0.0..1.0).contains(&gamma)) {
            return Err(Error::setting("gamma", gamma, "a number in [0, 1)"));
        }
        match self.rule {
            ApproximateRule::QLambda { lambda, .. } if !(0.0..=1.0).contains(&lambda) => {
                return Err(Error::setting("lambda", lambda, "a number in [0, 1]"));
            }
            ApproximateRule::Replay { capacity: 0, .. } => {
                return Err(Error::setting("capacity", 0, "at least 1 sample"));
            }
            _ => {}
        }
        let dimension = features.dimension();
        let parameters = features.len() * actions;
        Ok(ApproximateTdAgent {
            q: LinearQ::zeros(features, actions),
            settings: *self,
            gamma,
            rng: seeded(seed),
            steps: 0,
            trials: 0,
            phi: SparseFeatures::default(),
            values: vec![0.0; actions],
            traces: SparseTraces::new(parameters, TRACE_THRESHOLD),
            pending: None,
            pending_state: Vec::with_capacity(dimension),
            buffer: ReplayBuffer::new(dimension),
            replay_state: vec![0.0; dimension],
            replay_next: vec![0.0; dimension],
        })
    }
}

/// Stored samples of the replay variant: flat arrays, the oldest overwritten when full.
#[derive(Debug, Clone)]
struct ReplayBuffer {
    dimension: usize,
    states: Vec<f64>,
    next_states: Vec<f64>,
    actions: Vec<usize>,
    rewards: Vec<f64>,
    terminal: Vec<bool>,
    /// Index of the oldest sample once the buffer is full.
    oldest: usize,
}

impl ReplayBuffer {
    fn new(dimension: usize) -> Self {
        ReplayBuffer {
            dimension,
            states: Vec::new(),
            next_states: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            terminal: Vec::new(),
            oldest: 0,
        }
    }

    fn len(&self) -> usize {
        self.actions.len()
    }

    fn push(&mut self, t: &Transition<&[f64], usize>, capacity: usize) {
        let d = self.dimension;
        if self.len() < capacity {
            self.states.extend_from_slice(t.state);
            self.next_states.extend_from_slice(t.next_state);
            self.actions.push(t.action);
            self.rewards.push(t.reward);
            self.terminal.push(t.terminated);
        } else {
            let i = self.oldest;
            self.states[i * d..(i + 1) * d].copy_from_slice(t.state);
            self.next_states[i * d..(i + 1) * d].copy_from_slice(t.next_state);
            self.actions[i] = t.action;
            self.rewards[i] = t.reward;
            self.terminal[i] = t.terminated;
            self.oldest = (self.oldest + 1) % capacity;
        }
    }

    /// The storage index of the `k`-th most recent sample (`k = 0` newest).
    fn recent(&self, k: usize) -> usize {
        let n = self.len();
        (self.oldest + n - 1 - k) % n
    }
}

/// A running approximate TD learner.
#[derive(Debug, Clone)]
pub struct ApproximateTdAgent<F> {
    q: LinearQ<F>,
    settings: ApproximateTd,
    gamma: f64,
    rng: Rng,
    steps: u64,
    trials: u64,
    phi: SparseFeatures,
    values: Vec<f64>,
    traces: SparseTraces,
    /// The action chosen for `pending_state` during the last update (SARSA, Q(λ)).
    pending: Option<usize>,
    pending_state: Vec<f64>,
    buffer: ReplayBuffer,
    replay_state: Vec<f64>,
    replay_next: Vec<f64>,
}

impl<F: Features> ApproximateTdAgent<F> {
    /// The current approximator.
    pub fn q(&self) -> &LinearQ<F> {
        &self.q
    }

    /// The current parameters θ.
    pub fn theta(&self) -> &[f64] {
        &self.q.theta
    }

    fn counts(&self) -> Counts {
        Counts {
            steps: self.steps,
            trials: self.trials,
            visits: 0,
        }
    }

    fn choose(&mut self, x: &[f64]) -> crate::explore::Choice {
        self.q.q_values(x, &mut self.phi, &mut self.values);
        let counts = self.counts();
        self.settings
            .exploration
            .choose(&self.values, counts, &mut self.rng)
    }

    fn max_q(&mut self, x: &[f64]) -> f64 {
        self.q.q_values(x, &mut self.phi, &mut self.values);
        self.values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn q_of(&mut self, x: &[f64], u: usize) -> f64 {
        self.q.state_action_features(x, u, &mut self.phi);
        self.phi.dot(&self.q.theta, 0)
    }

    /// `θ += α δ φ(x,u)` with Q-learning's target; returns δ.
    fn q_learning_update(
        &mut self,
        x: &[f64],
        u: usize,
        r: f64,
        next: &[f64],
        terminated: bool,
        alpha: f64,
    ) -> f64 {
        let bootstrap = if terminated { 0.0 } else { self.max_q(next) };
        let delta = r + self.gamma * bootstrap - self.q_of(x, u);
        self.q.state_action_features(x, u, &mut self.phi);
        for (i, v) in self.phi.iter() {
            self.q.theta[i] += alpha * delta * v;
        }
        delta
    }

    fn replay(&mut self, alpha: f64) {
        let ApproximateRule::Replay { replays, order, .. } = self.settings.rule else {
            return;
        };
        let n = self.buffer.len();
        if replays == 0 || n == 0 {
            return;
        }
        let count = replays.min(n);
        let mut x = std::mem::take(&mut self.replay_state);
        let mut next = std::mem::take(&mut self.replay_next);
        for k in 0..replays {
            let i = match order {
                ReplayOrder::Random => self.rng.random_range(0..n),
                ReplayOrder::Backward => self.buffer.recent(k % count),
                ReplayOrder::Forward => self.buffer.recent(count - 1 - k % count),
            };
            let d = self.buffer.dimension;
            x.copy_from_slice(&self.buffer.states[i * d..(i + 1) * d]);
            next.copy_from_slice(&self.buffer.next_states[i * d..(i + 1) * d]);
            let (u, r, terminal) = (
                self.buffer.actions[i],
                self.buffer.rewards[i],
                self.buffer.terminal[i],
            );
            self.q_learning_update(&x, u, r, &next, terminal, alpha);
        }
        self.replay_state = x;
        self.replay_next = next;
    }

    fn set_pending(&mut self, state: &[f64], action: usize) {
        self.pending_state.clear();
        self.pending_state.extend_from_slice(state);
        self.pending = Some(action);
    }
}

impl<X: VectorState, F: Features> Agent<X, usize> for ApproximateTdAgent<F> {
    fn act(&mut self, state: &X) -> usize {
        if let Some(u) = self.pending.take() {
            if self.pending_state.as_slice() == state.as_slice() {
                return u;
            }
        }
        self.choose(state.as_slice()).action
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let (x, next) = (t.state.as_slice(), t.next_state.as_slice());
        let alpha = self.settings.alpha.value(self.counts());
        match self.settings.rule {
            ApproximateRule::QLearning => {
                self.q_learning_update(x, t.action, t.reward, next, t.terminated, alpha);
                self.steps += 1;
            }
            ApproximateRule::Sarsa => {
                let next_action = (!t.terminated).then(|| self.choose(next).action);
                let bootstrap = match next_action {
                    Some(u) => self.q_of(next, u),
                    None => 0.0,
                };
                let delta = t.reward + self.gamma * bootstrap - self.q_of(x, t.action);
                self.q.state_action_features(x, t.action, &mut self.phi);
                for (i, v) in self.phi.iter() {
                    self.q.theta[i] += alpha * delta * v;
                }
                self.steps += 1;
                match next_action {
                    Some(u) if !t.truncated => self.set_pending(next, u),
                    _ => self.pending = None,
                }
            }
            ApproximateRule::QLambda {
                lambda,
                watkins_reset,
            } => {
                let bootstrap = if t.terminated { 0.0 } else { self.max_q(next) };
                let delta = t.reward + self.gamma * bootstrap - self.q_of(x, t.action);
                self.q.state_action_features(x, t.action, &mut self.phi);
                for (i, v) in self.phi.iter() {
                    self.traces.add(i, v);
                }
                for &(i, e) in self.traces.entries() {
                    self.q.theta[i as usize] += alpha * delta * e;
                }
                self.steps += 1;
                if t.episode_ends() {
                    self.traces.clear();
                    self.pending = None;
                    return;
                }
                // The next action is chosen after the update, as Q-learning would choose it.
                let choice = self.choose(next);
                self.set_pending(next, choice.action);
                if watkins_reset && !choice.greedy {
                    self.traces.clear();
                } else {
                    self.traces.decay(self.gamma * lambda);
                }
            }
            ApproximateRule::Replay { capacity, .. } => {
                self.q_learning_update(x, t.action, t.reward, next, t.terminated, alpha);
                self.steps += 1;
                let stored = Transition {
                    state: x,
                    action: t.action,
                    reward: t.reward,
                    next_state: next,
                    terminated: t.terminated,
                    truncated: t.truncated,
                };
                self.buffer.push(&stored, capacity);
                self.replay(alpha);
            }
        }
    }

    fn end_trial(&mut self) {
        self.trials += 1;
        self.traces.clear();
        self.pending = None;
    }
}
