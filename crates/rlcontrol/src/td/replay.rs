//! Experience replay (Alg. 6.3) for Q-learning and SARSA.
//!
//! Every transition is stored; after each normal update (or only at trial ends) `N` stored
//! samples are replayed with the same update rule: single samples (random: `N` drawn
//! uniformly; forward/backward: the `N` most recent, oldest or newest first) or whole trials
//! (`N` stored trials drawn uniformly, each replayed forward, backward or in random order).
//! SARSA replays use the next action recorded with each sample. The buffer holds at most
//! `capacity` samples; when full, the oldest sample is evicted (and trials lose their oldest
//! samples with it). With `N = 0` the learner is exactly plain Q-learning or SARSA.

use std::collections::VecDeque;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::core::TabularCore;
use crate::error::{Error, Result};
use crate::explore::{Exploration, Schedule};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::tabular::QTable;

/// The update rule that is replayed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayRule {
    /// Q-learning's `r + γ max Q(x', ·)`.
    #[default]
    QLearning,
    /// SARSA's `r + γ Q(x', u')` with the recorded `u'`.
    Sarsa,
}

/// What a replay takes from the buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayUnit {
    /// `N` samples.
    #[default]
    Samples,
    /// `N` whole trials.
    Trials,
}

/// In which order samples are replayed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReplayOrder {
    /// Oldest first.
    Forward,
    /// Newest first.
    #[default]
    Backward,
    /// Uniformly at random.
    Random,
}

/// When replays happen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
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

/// Settings of experience-replay Q-learning or SARSA.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperienceReplay {
    /// Learning-rate schedule (replayed updates use the current value without counting visits).
    pub alpha: Schedule,
    /// How actions are chosen.
    pub exploration: Exploration,
    /// Q-learning or SARSA updates.
    #[serde(default)]
    pub rule: ReplayRule,
    /// `N`: samples or trials per replay.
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
    /// Most samples kept; the oldest is evicted first.
    #[serde(default = "default_capacity")]
    pub capacity: usize,
    /// Initial value of `Q` in non-terminal states.
    #[serde(default)]
    pub initial_q: f64,
}

impl ExperienceReplay {
    /// A learner for `mdp` with its generator seeded by `seed`.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<ReplayAgent> {
        if self.capacity == 0 {
            return Err(Error::setting("capacity", 0, "at least 1 sample"));
        }
        Ok(ReplayAgent {
            core: TabularCore::new(mdp, self.alpha, self.exploration, self.initial_q, seed)?,
            settings: *self,
            buffer: VecDeque::with_capacity(self.capacity.min(1 << 20)),
            evicted: 0,
            trials: VecDeque::new(),
            trial_start: 0,
            pending: None,
        })
    }
}

/// One stored transition.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    state: usize,
    action: usize,
    reward: f64,
    next_state: usize,
    terminated: bool,
    next_action: Option<usize>,
}

/// A running experience-replay learner.
#[derive(Debug, Clone)]
pub struct ReplayAgent {
    core: TabularCore,
    settings: ExperienceReplay,
    buffer: VecDeque<Sample>,
    /// Samples evicted so far: sample `i` (global index) is at `buffer[i − evicted]`.
    evicted: usize,
    /// Completed trials as global `[start, end)` ranges.
    trials: VecDeque<(usize, usize)>,
    /// Global index where the current trial started.
    trial_start: usize,
    pending: Option<(usize, usize)>,
}

impl ReplayAgent {
    /// Number of stored samples.
    pub fn stored(&self) -> usize {
        self.buffer.len()
    }

    fn learn(&mut self, s: &Sample, alpha: f64) {
        let target = match self.settings.rule {
            ReplayRule::QLearning => self.core.max_target(s.reward, s.next_state, s.terminated),
            ReplayRule::Sarsa => {
                self.core
                    .action_target(s.reward, s.next_state, s.next_action, s.terminated)
            }
        };
        self.core.update(s.state, s.action, alpha, target);
    }

    fn replay_global(&mut self, index: usize) {
        let s = self.buffer[index - self.evicted];
        let alpha = self.core.alpha_peek(s.state, s.action);
        self.learn(&s, alpha);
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
        }
    }

    fn replay(&mut self) {
        let n = self.settings.replays;
        if n == 0 || self.buffer.is_empty() {
            return;
        }
        let (first, end) = (self.evicted, self.evicted + self.buffer.len());
        match self.settings.unit {
            ReplayUnit::Samples => match self.settings.order {
                ReplayOrder::Random => {
                    for _ in 0..n {
                        let i = self.core.rng.random_range(first..end);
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

    fn store(&mut self, sample: Sample) {
        if self.buffer.len() == self.settings.capacity {
            self.buffer.pop_front();
            self.evicted += 1;
            while let Some(&(_, stop)) = self.trials.front() {
                if stop <= self.evicted {
                    self.trials.pop_front();
                } else {
                    break;
                }
            }
        }
        self.buffer.push_back(sample);
    }
}

impl Agent<usize, usize> for ReplayAgent {
    fn act(&mut self, state: &usize) -> usize {
        match self.pending.take() {
            Some((x, u)) if x == *state => u,
            _ => self.core.choose(*state).action,
        }
    }

    fn observe(&mut self, t: &Transition<usize, usize>) {
        let next_action = match self.settings.rule {
            ReplayRule::Sarsa if !t.terminated => Some(self.core.choose(t.next_state).action),
            _ => None,
        };
        let sample = Sample {
            state: t.state,
            action: t.action,
            reward: t.reward,
            next_state: t.next_state,
            terminated: t.terminated,
            next_action,
        };
        let alpha = self.core.alpha(t.state, t.action);
        self.learn(&sample, alpha);
        self.core.steps += 1;
        self.store(sample);
        self.pending = match next_action {
            Some(u) if !t.truncated => Some((t.next_state, u)),
            _ => None,
        };
        if self.settings.when == ReplayWhen::EveryStep {
            self.replay();
        }
    }

    fn end_trial(&mut self) {
        let end = self.evicted + self.buffer.len();
        if end > self.trial_start {
            self.trials
                .push_back((self.trial_start.max(self.evicted), end));
        }
        self.trial_start = end;
        if self.settings.when == ReplayWhen::TrialEnd {
            self.replay();
        }
        self.core.trials += 1;
        self.pending = None;
    }
}

impl TabularAgent for ReplayAgent {
    fn q(&self) -> &QTable {
        &self.core.q
    }
}
