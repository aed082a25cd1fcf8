//! State shared by the Monte Carlo learners: the recorded trial, the sums of returns `A(x,u)`
//! and the visit counts `C(x,u)`.
//!
//! Recording pushes one entry per step into a vector kept across trials (cleared, never
//! reallocated once it has grown to the longest trial). First visits are detected while
//! recording with a per-pair stamp holding the number of the last trial that visited the pair,
//! so no per-trial set or allocation is needed.

use serde::{Deserialize, Serialize};

use crate::mdp::Transition;

/// Which visits of a state-action pair in a trial contribute a return.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Visits {
    /// Only the first visit of `(x,u)` in each trial adds its return to `A(x,u)` and 1 to
    /// `C(x,u)`.
    #[default]
    FirstVisit,
    /// Every visit of `(x,u)` adds its return (returns of one trial overlap).
    EveryVisit,
}

/// One recorded step: the pair `x_k·|U| + u_k`, the reward `r_{k+1}`, and whether it is the
/// first visit of the pair in the trial.
#[derive(Debug, Clone, Copy)]
struct Step {
    pair: usize,
    reward: f64,
    first: bool,
}

/// The recorded trial and the return statistics `A`, `C`.
#[derive(Debug, Clone)]
pub(crate) struct ReturnStats {
    states: usize,
    actions: usize,
    gamma: f64,
    visits: Visits,
    /// `A(x,u)`: the sum of the returns observed after the counted visits.
    sums: Vec<f64>,
    /// `C(x,u)`: the number of counted visits.
    counts: Vec<u64>,
    /// The steps of the trial in progress.
    trial: Vec<Step>,
    /// `seen[pair] == stamp` iff the pair was visited in the trial in progress.
    seen: Vec<u64>,
    /// The stamp of the trial in progress (from 1; `seen` starts at 0).
    stamp: u64,
}

impl ReturnStats {
    /// The statistics of `states × actions` pairs, returns discounted by `gamma`.
    pub(crate) fn new(states: usize, actions: usize, gamma: f64, visits: Visits) -> Self {
        let pairs = states * actions;
        ReturnStats {
            states,
            actions,
            gamma,
            visits,
            sums: vec![0.0; pairs],
            counts: vec![0; pairs],
            trial: Vec::new(),
            seen: vec![0; pairs],
            stamp: 1,
        }
    }

    pub(crate) fn num_actions(&self) -> usize {
        self.actions
    }

    fn pair(&self, state: usize, action: usize) -> usize {
        assert!(
            state < self.states && action < self.actions,
            "state {state}, action {action} outside the {} × {} table",
            self.states,
            self.actions
        );
        state * self.actions + action
    }

    /// Appends the step `(x_k, u_k, r_{k+1})` of `t` to the trial in progress.
    pub(crate) fn record(&mut self, t: &Transition<usize, usize>) {
        let pair = self.pair(t.state, t.action);
        let first = self.seen[pair] != self.stamp;
        self.seen[pair] = self.stamp;
        self.trial.push(Step {
            pair,
            reward: t.reward,
            first,
        });
    }

    /// Computes the returns of the trial backwards, `G_k = r_{k+1} + γ G_{k+1}` (from
    /// `G_K = 0` after the last recorded step), and adds them to `A` and `C` for the counted
    /// visits.
    pub(crate) fn accumulate(&mut self) {
        let every = self.visits == Visits::EveryVisit;
        let mut g = 0.0;
        for step in self.trial.iter().rev() {
            g = step.reward + self.gamma * g;
            if every || step.first {
                self.sums[step.pair] += g;
                self.counts[step.pair] += 1;
            }
        }
    }

    /// The distinct pairs visited in the trial in progress (each once, at its first visit).
    pub(crate) fn trial_pairs(&self) -> impl Iterator<Item = usize> + '_ {
        self.trial.iter().filter(|s| s.first).map(|s| s.pair)
    }

    /// Forgets the trial in progress (keeps the capacity) and starts the next one.
    pub(crate) fn clear_trial(&mut self) {
        self.trial.clear();
        self.stamp += 1;
    }

    /// Sets `A ≡ 0` and `C ≡ 0` (a fresh evaluation).
    pub(crate) fn reset(&mut self) {
        self.sums.fill(0.0);
        self.counts.fill(0);
    }

    /// `A(x,u)`.
    pub(crate) fn sum(&self, state: usize, action: usize) -> f64 {
        self.sums[self.pair(state, action)]
    }

    /// `C(x,u)`.
    pub(crate) fn count(&self, state: usize, action: usize) -> u64 {
        self.counts[self.pair(state, action)]
    }

    /// `A/C` of a pair index, `None` when `C = 0`.
    pub(crate) fn estimate(&self, pair: usize) -> Option<f64> {
        let c = self.counts[pair];
        (c > 0).then(|| self.sums[pair] / c as f64)
    }

    /// Steps recorded in the trial in progress.
    pub(crate) fn trial_len(&self) -> usize {
        self.trial.len()
    }
}
