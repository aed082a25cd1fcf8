//! State shared by the tabular TD learners: the Q-table, the counters the schedules read,
//! exploration, and the seeded generator.

use crate::error::Result;
use crate::explore::{Choice, Counts, Exploration, Schedule};
use crate::mdp::FiniteMdp;
use crate::random::{Rng, seeded};
use crate::tabular::QTable;

/// Q-table, counters and exploration of a tabular learner.
#[derive(Debug, Clone)]
pub(crate) struct TabularCore {
    pub(crate) q: QTable,
    pub(crate) gamma: f64,
    alpha: Schedule,
    pub(crate) exploration: Exploration,
    pair_visits: Vec<u64>,
    state_visits: Vec<u64>,
    pub(crate) steps: u64,
    pub(crate) trials: u64,
    pub(crate) rng: Rng,
}

impl TabularCore {
    pub(crate) fn new(
        mdp: &FiniteMdp,
        alpha: Schedule,
        exploration: Exploration,
        initial_q: f64,
        seed: u64,
    ) -> Result<Self> {
        alpha.check("alpha", 0.0, 1.0)?;
        exploration.check()?;
        if !initial_q.is_finite() {
            return Err(crate::Error::setting(
                "initial_q",
                initial_q,
                "a finite number",
            ));
        }
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let mut q = QTable::zeros(states, actions);
        // Terminal states keep Q = 0: nothing is ever learned there.
        for x in (0..states).filter(|&x| !mdp.terminal_states()[x]) {
            q.row_mut(x).fill(initial_q);
        }
        Ok(TabularCore {
            q,
            gamma: mdp.gamma(),
            alpha,
            exploration,
            pair_visits: vec![0; states * actions],
            state_visits: vec![0; states],
            steps: 0,
            trials: 0,
            rng: seeded(seed),
        })
    }

    /// The exploring choice in `state`; counts the visit of the state.
    pub(crate) fn choose(&mut self, state: usize) -> Choice {
        let counts = Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.state_visits[state],
        };
        self.state_visits[state] += 1;
        self.exploration
            .choose(self.q.row(state), counts, &mut self.rng)
    }

    /// The counts the next decision in `state` will use (after the current step).
    pub(crate) fn next_counts(&self, state: usize) -> Counts {
        Counts {
            steps: self.steps + 1,
            trials: self.trials,
            visits: self.state_visits[state],
        }
    }

    /// `α` for an update of `(state, action)`; counts the visit of the pair.
    pub(crate) fn alpha(&mut self, state: usize, action: usize) -> f64 {
        let pair = state * self.q.num_actions() + action;
        let value = self.alpha.value(Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.pair_visits[pair],
        });
        self.pair_visits[pair] += 1;
        value
    }

    /// `α` at the current counts without counting a visit (for replayed or simulated updates).
    pub(crate) fn alpha_peek(&self, state: usize, action: usize) -> f64 {
        let pair = state * self.q.num_actions() + action;
        self.alpha.value(Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.pair_visits[pair],
        })
    }

    /// `r + γ max_u' Q(x', u')`, with 0 bootstrap when `x'` is terminal.
    pub(crate) fn max_target(&self, reward: f64, next: usize, terminated: bool) -> f64 {
        if terminated {
            reward
        } else {
            reward + self.gamma * self.q.max(next)
        }
    }

    /// `r + γ Q(x', u')`, with 0 bootstrap when `x'` is terminal (`next_action` is then unused).
    pub(crate) fn action_target(
        &self,
        reward: f64,
        next: usize,
        next_action: Option<usize>,
        terminated: bool,
    ) -> f64 {
        match next_action {
            Some(u) if !terminated => reward + self.gamma * self.q.get(next, u),
            _ => reward,
        }
    }

    /// `Q(x,u) += α (target − Q(x,u))`; returns the TD error `δ = target − Q(x,u)`.
    pub(crate) fn update(&mut self, state: usize, action: usize, alpha: f64, target: f64) -> f64 {
        let current = self.q.get(state, action);
        let delta = target - current;
        self.q.set(state, action, current + alpha * delta);
        delta
    }
}
