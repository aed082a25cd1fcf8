//! Experience replay (Alg. 6.3; approximate ER Q-learning, Alg. 10.2) for Q-learning and
//! SARSA, on a table or an approximator.
//!
//! Every transition is stored; after each normal update (or only at trial ends) `N` stored
//! samples are replayed with the same update rule: single samples (random: `N` drawn
//! uniformly; forward/backward: the `N` most recent, oldest or newest first) or whole trials
//! (`N` stored trials drawn uniformly, each replayed forward, backward or in random order).
//! SARSA replays use the next action recorded with each sample. The buffer holds at most
//! `capacity` samples; when full, the oldest sample is evicted (and trials lose their oldest
//! samples with it). With `N = 0` the learner is exactly plain Q-learning or SARSA.
//!
//! Two variants favour what the current policy does: the order `recent` draws each replayed
//! sample at random with a probability halving every `half_life` samples of age
//! (`P(age = k) ∝ 2^{−k/half_life}`, truncated to the buffer), so ER-SARSA learns mostly
//! from samples of the current policy; and `replay_only` skips the update of the fresh
//! sample, learning from replays alone (with `N = 0` it learns nothing).

use std::borrow::Borrow;
use std::collections::VecDeque;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::ActionValues;
use super::core::{TdCore, check_common};
use super::q_learning::{default_alpha, default_exploration, initial_table, view};
use super::sarsa::Pending;
use crate::error::Result;
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// The update rule that is replayed.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayRule {
    /// Q-learning's `r + γ max Q(x', ·)`.
    #[default]
    QLearning,
    /// SARSA's `r + γ Q(x', u')` with the recorded `u'`.
    Sarsa,
}

/// What a replay takes from the buffer.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayUnit {
    /// `N` samples.
    #[default]
    Samples,
    /// `N` whole trials.
    Trials,
}

/// In which order samples are replayed.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayOrder {
    /// Oldest first.
    Forward,
    /// Newest first.
    #[default]
    Backward,
    /// Uniformly at random.
    Random,
    /// At random, favouring recent samples: `P(age = k) ∝ 2^{−k/half_life}` (ER-SARSA learning
    /// mostly from the current policy's samples).
    Recent,
}

/// When replays happen.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayWhen {
    /// After every normal update.
    #[default]
    EveryStep,
    /// Only at the end of each trial.
    TrialEnd,
}

fn default_capacity() -> usize {
    100_000
}

fn default_replays() -> usize {
    10
}

fn default_half_life() -> f64 {
    1000.0
}

/// The age `k ∈ [0, len)` drawn from `P(k) ∝ 2^{−k/half_life}` by inverting its distribution
/// function at `u ∈ [0, 1)`: `x = 1 − u (1 − q^len)`, `k = ⌊ln x / ln q⌋` with
/// `q = 2^{−1/half_life}`.
pub(crate) fn recent_age(u: f64, len: usize, half_life: f64) -> usize {
    let log_q = -std::f64::consts::LN_2 / half_life;
    let tail = (log_q * len as f64).exp(); // q^len
    let x = 1.0 - u * (1.0 - tail);
    ((x.ln() / log_q).floor() as usize).min(len.saturating_sub(1))
}

/// Settings of experience-replay Q-learning or SARSA (Alg. 6.3, 10.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExperienceReplay {
    /// Learning-rate schedule (replayed updates use the current value without counting visits).
    #[serde(default = "default_alpha")]
    pub alpha: Schedule,
    /// How actions are chosen.
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// Q-learning or SARSA updates.
    #[serde(default)]
    pub rule: ReplayRule,
    /// `N`: samples or trials per replay.
    #[serde(default = "default_replays")]
    pub replays: usize,
    /// Samples or whole trials.
    #[serde(default)]
    pub unit: ReplayUnit,
    /// Forward, backward or random order.
    #[serde(default)]
    pub order: ReplayOrder,
    /// After every step or at trial ends.
    #[serde(default)]
    pub when: ReplayWhen,
    /// Most samples kept (≥ 1); the oldest is evicted first.
    #[serde(default = "default_capacity")]
    pub capacity: usize,
    /// With the order `recent`: the age (in samples, > 0) at which a sample is half as likely
    /// to be replayed as the newest.
    #[serde(default = "default_half_life")]
    pub half_life: f64,
    /// Learn from replays only: the fresh sample is stored but not used for an update
    /// (`replays = 0` then learns nothing; tested).
    #[serde(default)]
    pub replay_only: bool,
    /// Initial value of `Q` in non-terminal states (tables).
    #[serde(default)]
    pub initial_q: f64,
}

impl Default for ExperienceReplay {
    fn default() -> Self {
        ExperienceReplay {
            alpha: default_alpha(),
            exploration: default_exploration(),
            rule: ReplayRule::default(),
            replays: default_replays(),
            unit: ReplayUnit::default(),
            order: ReplayOrder::default(),
            when: ReplayWhen::default(),
            capacity: default_capacity(),
            half_life: default_half_life(),
            replay_only: false,
            initial_q: 0.0,
        }
    }
}

impl Settings for ExperienceReplay {
    fn check(&self) -> Result<()> {
        check_common(&self.alpha, &self.exploration, self.initial_q)?;
        validate::at_least("capacity", self.capacity, 1)?;
        if !(self.half_life.is_finite() && self.half_life > 0.0) {
            return Err(crate::error::Error::setting(
                "half_life",
                self.half_life,
                "a finite number of samples > 0",
            ));
        }
        Ok(())
    }
}

impl ExperienceReplay {
    /// A tabular learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ReplayAgent> {
        self.agent_with(initial_table(mdp, self.initial_q)?, mdp.gamma(), seed)
    }

    /// A learner updating `q` (a Q-table or a linear approximator) with discount `gamma`.
    pub fn agent_with<Q: ActionValues>(
        &self,
        q: Q,
        gamma: f64,
        seed: u64,
    ) -> Result<ReplayAgent<Q>> {
        let settings = self.checked()?;
        let width = q.state_width();
        Ok(ReplayAgent {
            buffer: Buffer::new(width, settings.capacity),
            core: TdCore::new(q, gamma, settings.alpha, settings.exploration, seed)?,
            settings: *self,
            trials: VecDeque::new(),
            trial_start: 0,
            pending: Pending::default(),
        })
    }
}

/// The stored samples in flat arrays (states as reals), the oldest overwritten when full;
/// sample `i` (global index, counted since the start) is kept while `i ≥ evicted`.
#[derive(Debug, Clone)]
struct Buffer {
    width: usize,
    capacity: usize,
    states: Vec<f64>,
    next_states: Vec<f64>,
    actions: Vec<usize>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    next_actions: Vec<Option<usize>>,
    /// Samples evicted so far.
    evicted: usize,
}

impl Buffer {
    fn new(width: usize, capacity: usize) -> Self {
        Buffer {
            width,
            capacity,
            states: Vec::new(),
            next_states: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            terminated: Vec::new(),
            next_actions: Vec::new(),
            evicted: 0,
        }
    }

    fn len(&self) -> usize {
        self.actions.len()
    }

    /// The slot of global sample `i`.
    fn slot(&self, i: usize) -> usize {
        i % self.capacity
    }

    /// Stores a sample; returns whether the oldest was evicted.
    fn push<Q: ActionValues>(
        &mut self,
        q: &Q,
        t: &Transition<&Q::State, usize>,
        next_action: Option<usize>,
    ) -> bool {
        let w = self.width;
        let full = self.len() == self.capacity;
        let slot = if full {
            self.evicted += 1;
            self.slot(self.evicted + self.capacity - 1)
        } else {
            self.states.resize(self.states.len() + w, 0.0);
            self.next_states.resize(self.next_states.len() + w, 0.0);
            self.actions.push(0);
            self.rewards.push(0.0);
            self.terminated.push(false);
            self.next_actions.push(None);
            self.len() - 1
        };
        q.store_state(t.state, &mut self.states[slot * w..(slot + 1) * w]);
        q.store_state(
            t.next_state,
            &mut self.next_states[slot * w..(slot + 1) * w],
        );
        self.actions[slot] = t.action;
        self.rewards[slot] = t.reward;
        self.terminated[slot] = t.terminated;
        self.next_actions[slot] = next_action;
        full
    }
}

/// A running experience-replay learner.
#[derive(Debug, Clone)]
pub struct ReplayAgent<Q: ActionValues = QTable> {
    core: TdCore<Q>,
    settings: ExperienceReplay,
    buffer: Buffer,
    /// Completed trials as global `[start, end)` ranges.
    trials: VecDeque<(usize, usize)>,
    /// Global index where the current trial started.
    trial_start: usize,
    pending: Pending<Q::State>,
}

impl<Q: ActionValues> ReplayAgent<Q> {
    /// Ends the current trial (counts it, clears what a trial keeps); what
    /// [`Agent::end_trial`] does, callable without naming the state type.
    pub fn end_trial(&mut self) {
        let end = self.buffer.evicted + self.buffer.len();
        if end > self.trial_start {
            self.trials
                .push_back((self.trial_start.max(self.buffer.evicted), end));
        }
        self.trial_start = end;
        if self.settings.when == ReplayWhen::TrialEnd {
            self.replay();
        }
        self.core.trials += 1;
        self.pending.clear();
    }

    /// Number of stored samples.
    pub fn stored(&self) -> usize {
        self.buffer.len()
    }

    /// The current action-value function.
    pub fn q(&self) -> &Q {
        &self.core.q
    }

    /// Replays global sample `index` with the current learning rate (no visit counted).
    fn replay_global(&mut self, index: usize) {
        let (buffer, core, rule) = (&self.buffer, &mut self.core, self.settings.rule);
        let slot = buffer.slot(index);
        let w = buffer.width;
        Q::with_stored(&buffer.states[slot * w..(slot + 1) * w], |state| {
            Q::with_stored(
                &buffer.next_states[slot * w..(slot + 1) * w],
                |next_state| {
                    let t = Transition {
                        state,
                        action: buffer.actions[slot],
                        reward: buffer.rewards[slot],
                        next_state,
                        terminated: buffer.terminated[slot],
                        truncated: false,
                    };
                    let alpha = core.alpha_peek(state, t.action);
                    learn(core, rule, &t, buffer.next_actions[slot], alpha);
                },
            )
        });
    }

    fn replay_range(&mut self, start: usize, end: usize) {
        match self.settings.order {
            ReplayOrder::Forward => (start..end).for_each(|i| self.replay_global(i)),
            ReplayOrder::Backward => (start..end).rev().for_each(|i| self.replay_global(i)),
            ReplayOrder::Random => {
                for _ in start..end {
                    let i = self.core.rng.random_range(start..end);
                    self.replay_global(i);
                }
            }
            ReplayOrder::Recent => {
                for _ in start..end {
                    let u: f64 = self.core.rng.random();
                    let i = end - 1 - recent_age(u, end - start, self.settings.half_life);
                    self.replay_global(i);
                }
            }
        }
    }

    fn replay(&mut self) {
        let n = self.settings.replays;
        if n == 0 || self.buffer.len() == 0 {
            return;
        }
        let (first, end) = (self.buffer.evicted, self.buffer.evicted + self.buffer.len());
        match self.settings.unit {
            ReplayUnit::Samples => match self.settings.order {
                ReplayOrder::Random => {
                    for _ in 0..n {
                        let i = self.core.rng.random_range(first..end);
                        self.replay_global(i);
                    }
                }
                ReplayOrder::Recent => {
                    for _ in 0..n {
                        let u: f64 = self.core.rng.random();
                        let i = end - 1 - recent_age(u, end - first, self.settings.half_life);
                        self.replay_global(i);
                    }
                }
                _ => self.replay_range(end.saturating_sub(n).max(first), end),
            },
            ReplayUnit::Trials => {
                if self.trials.is_empty() {
                    return;
                }
                for _ in 0..n {
                    let k = self.core.rng.random_range(0..self.trials.len());
                    let (start, stop) = self.trials[k];
                    self.replay_range(start.max(first), stop);
                }
            }
        }
    }

    fn store(&mut self, t: &Transition<&Q::State, usize>, next_action: Option<usize>) {
        if self.buffer.push(&self.core.q, t, next_action) {
            while let Some(&(_, stop)) = self.trials.front() {
                if stop <= self.buffer.evicted {
                    self.trials.pop_front();
                } else {
                    break;
                }
            }
        }
    }
}

/// The rule's update of one sample with learning rate `alpha`.
fn learn<Q: ActionValues>(
    core: &mut TdCore<Q>,
    rule: ReplayRule,
    t: &Transition<&Q::State, usize>,
    next_action: Option<usize>,
    alpha: f64,
) {
    let target = match rule {
        ReplayRule::QLearning => core.max_target(t.reward, t.next_state, t.terminated),
        ReplayRule::Sarsa => core.action_target(t.reward, t.next_state, next_action, t.terminated),
    };
    core.update(t.state, t.action, alpha, target);
}

impl<Q: ActionValues, X: Borrow<Q::State>> Agent<X, usize> for ReplayAgent<Q> {
    fn act(&mut self, state: &X) -> usize {
        let state = state.borrow();
        match self.pending.take(state) {
            Some(u) => u,
            None => self.core.choose(state).action,
        }
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let t = view(t);
        let next_action = match self.settings.rule {
            ReplayRule::Sarsa if !t.terminated => Some(self.core.choose(t.next_state).action),
            _ => None,
        };
        if !self.settings.replay_only {
            let alpha = self.core.alpha(t.state, t.action);
            learn(&mut self.core, self.settings.rule, &t, next_action, alpha);
        }
        self.core.steps += 1;
        self.store(&t, next_action);
        match next_action {
            Some(u) if !t.truncated => self.pending.set(t.next_state, u),
            _ => self.pending.clear(),
        }
        if self.settings.when == ReplayWhen::EveryStep {
            self.replay();
        }
    }

    fn end_trial(&mut self) {
        ReplayAgent::end_trial(self);
    }
}

impl TabularAgent for ReplayAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}

impl crate::learning::TabularLearner for ExperienceReplay {
    type Agent = ReplayAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ReplayAgent> {
        self.agent(mdp, seed)
    }
}

#[cfg(test)]
mod tests {
    use super::recent_age;

    #[test]
    fn recent_ages_follow_the_halving_distribution() {
        // half_life 1: q = 1/2; over len 3, P(0, 1, 2) = (4, 2, 1)/7, the distribution
        // function 4/7, 6/7, 1: u below 4/7 gives age 0, below 6/7 age 1, above age 2.
        assert_eq!(recent_age(0.0, 3, 1.0), 0);
        assert_eq!(recent_age(4.0 / 7.0 - 1e-9, 3, 1.0), 0);
        assert_eq!(recent_age(4.0 / 7.0 + 1e-9, 3, 1.0), 1);
        assert_eq!(recent_age(6.0 / 7.0 - 1e-9, 3, 1.0), 1);
        assert_eq!(recent_age(6.0 / 7.0 + 1e-9, 3, 1.0), 2);
        assert_eq!(recent_age(1.0 - 1e-15, 3, 1.0), 2);
        assert_eq!(recent_age(0.5, 1, 5.0), 0);
        // A long half-life is nearly uniform: the median age of 1000 samples is near 500.
        let median = recent_age(0.5, 1000, 1e9);
        assert!((495..=505).contains(&median), "{median}");
    }
}
