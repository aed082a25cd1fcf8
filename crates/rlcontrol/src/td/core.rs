//! What every TD learner shares: the action-value function, the counters the schedules read,
//! exploration, the seeded generator and the buffers of one step — and the one-step update
//! `θ ← θ + α δ ∇_θ Q(x,u)` with `δ = target − Q(x,u)`.

use crate::approx::SparseFeatures;
use crate::error::Result;
use crate::explore::{Choice, Counts, Exploration, Schedule};
use crate::random::{Rng, seeded};
use crate::validate;

use super::ActionValues;

/// The settings every TD learner has: `α ∈ [0, 1]`, a valid exploration, a finite `initial_q`.
pub(crate) fn check_common(
    alpha: &Schedule,
    exploration: &Exploration,
    initial_q: f64,
) -> Result<()> {
    alpha.check("alpha", 0.0, 1.0)?;
    exploration.check()?;
    validate::finite("initial_q", initial_q)?;
    Ok(())
}

/// Action values, counters, exploration and buffers of a TD learner.
#[derive(Debug, Clone)]
pub(crate) struct TdCore<Q: ActionValues> {
    pub(crate) q: Q,
    pub(crate) gamma: f64,
    alpha: Schedule,
    pub(crate) exploration: Exploration,
    /// Visits per state-action pair (empty when states are not countable).
    pair_visits: Vec<u64>,
    /// Visits per state (empty when states are not countable).
    state_visits: Vec<u64>,
    pub(crate) steps: u64,
    pub(crate) trials: u64,
    /// Q-function evaluations in the notes' cost model (see [`TdCore::count_update`]).
    pub(crate) evaluations: u64,
    pub(crate) rng: Rng,
    /// `Q(x, ·)` of the last evaluation.
    pub(crate) values: Vec<f64>,
    pub(crate) scratch: Q::Scratch,
    /// `∇_θ Q(x, u)` of the last update.
    pub(crate) gradient: SparseFeatures,
}

impl<Q: ActionValues> TdCore<Q> {
    /// Validates the schedules and γ (`γ ∈ [0, 1]`: the one-step update needs no `γ < 1`;
    /// whoever knows the task refuses `γ = 1` on a continuing one, as
    /// [`initial_table`](super::q_learning::initial_table) does for a model without terminal
    /// states); the learner starts from `q`.
    pub(crate) fn new(
        q: Q,
        gamma: f64,
        alpha: Schedule,
        exploration: Exploration,
        seed: u64,
    ) -> Result<Self> {
        alpha.check("alpha", 0.0, 1.0)?;
        exploration.check()?;
        validate::episodic_gamma("gamma", gamma, true)?;
        validate::at_least("actions", q.num_actions(), 1)?;
        let (states, actions) = (q.num_states(), q.num_actions());
        Ok(TdCore {
            values: vec![0.0; actions],
            scratch: Q::Scratch::default(),
            gradient: SparseFeatures::default(),
            pair_visits: vec![0; states * actions],
            state_visits: vec![0; states],
            q,
            gamma,
            alpha,
            exploration,
            steps: 0,
            trials: 0,
            evaluations: 0,
            rng: seeded(seed),
        })
    }

    fn state_visits(&self, x: &Q::State) -> u64 {
        self.q.state_index(x).map_or(0, |i| self.state_visits[i])
    }

    fn pair(&self, x: &Q::State, u: usize) -> Option<usize> {
        self.q.state_index(x).map(|i| i * self.q.num_actions() + u)
    }

    /// The exploring choice in `x`; counts the visit of the state.
    pub(crate) fn choose(&mut self, x: &Q::State) -> Choice {
        let counts = Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.state_visits(x),
        };
        if let Some(i) = self.q.state_index(x) {
            self.state_visits[i] += 1;
        }
        self.q.values(x, &mut self.scratch, &mut self.values);
        let choice = self.exploration.choose(&self.values, counts, &mut self.rng);
        if !choice.uniform {
            self.evaluations += self.q.num_actions() as u64;
        }
        choice
    }

    /// Counts the Q-function evaluations of an update in the notes' cost model: `Q(x_k,u_k)`
    /// and `bootstrap` more (`|U|` for `max_u' Q(x_{k+1},u')`, 1 for `Q(x_{k+1},u_{k+1})`).
    /// With the choice of an action (`|U|` evaluations when greedy or Boltzmann, none when drawn
    /// uniformly, counted by [`TdCore::choose`]) a step of Q-learning costs `1 + 2|U|`
    /// (greedy) or `1 + |U|` (exploring), one of SARSA `2 + |U|` or `2`.
    pub(crate) fn count_update(&mut self, bootstrap: usize) {
        self.evaluations += 1 + bootstrap as u64;
    }

    /// The counts the next decision in `x` will use (after the current step).
    pub(crate) fn next_counts(&self, x: &Q::State) -> Counts {
        Counts {
            steps: self.steps + 1,
            trials: self.trials,
            visits: self.state_visits(x),
        }
    }

    /// `α` for an update of `(x, u)`; counts the visit of the pair.
    pub(crate) fn alpha(&mut self, x: &Q::State, u: usize) -> f64 {
        let value = self.alpha_peek(x, u);
        if let Some(pair) = self.pair(x, u) {
            self.pair_visits[pair] += 1;
        }
        value
    }

    /// `α` at the current counts without counting a visit (replayed or simulated updates).
    pub(crate) fn alpha_peek(&self, x: &Q::State, u: usize) -> f64 {
        self.alpha.value(Counts {
            steps: self.steps,
            trials: self.trials,
            visits: self.pair(x, u).map_or(0, |pair| self.pair_visits[pair]),
        })
    }

    /// `r + γ max_u' Q(x', u')`, with 0 bootstrap when `x'` is terminal.
    pub(crate) fn max_target(&mut self, reward: f64, next: &Q::State, terminated: bool) -> f64 {
        if terminated {
            reward
        } else {
            reward + self.gamma * self.q.max_value(next, &mut self.scratch, &mut self.values)
        }
    }

    /// `r + γ Q(x', u')`, with 0 bootstrap when `x'` is terminal or `u'` unknown.
    pub(crate) fn action_target(
        &mut self,
        reward: f64,
        next: &Q::State,
        next_action: Option<usize>,
        terminated: bool,
    ) -> f64 {
        match next_action {
            Some(u) if !terminated => {
                reward + self.gamma * self.q.value(next, u, &mut self.scratch)
            }
            _ => reward,
        }
    }

    /// `δ = target − Q(x, u)`; leaves `∇_θ Q(x, u)` in `self.gradient`.
    pub(crate) fn error(&mut self, x: &Q::State, u: usize, target: f64) -> f64 {
        let delta = target - self.q.value(x, u, &mut self.scratch);
        self.q.gradient(x, u, &mut self.scratch, &mut self.gradient);
        delta
    }

    /// `θ ← θ + α δ ∇_θ Q(x,u)`; returns `δ`.
    pub(crate) fn update(&mut self, x: &Q::State, u: usize, alpha: f64, target: f64) -> f64 {
        let delta = self.error(x, u, target);
        let theta = self.q.parameters_mut();
        for (i, g) in self.gradient.iter() {
            theta[i] += alpha * delta * g;
        }
        delta
    }
}
