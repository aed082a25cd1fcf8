//! [`FiniteMdp`]: a tabulated finite MDP in compressed sparse rows.
//!
//! For every state-action pair `(x, u)` the table holds a row of `(x', f̃(x,u,x'), ρ̃(x,u,x'))`
//! entries. A deterministic MDP has one entry per row with probability 1. Rows are stored
//! contiguously (row `x·|U| + u`), as three parallel arrays, so a Bellman sweep streams through
//! memory once. Building a table validates it; every error names the offending state and action.

use rand::RngExt;
use serde::Serialize;

use super::{Space, Step, System, TransitionTable};
use crate::error::{ModelError, Result};
use crate::random::Rng;

/// How far the probabilities of a row may sum from 1.
pub const PROBABILITY_TOLERANCE: f64 = 1e-9;

/// How an action is shown to a person: a numeric value (`−1`, `+10` V) or a name (`up`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ActionLabel {
    /// A numeric action value.
    Value(f64),
    /// A named action.
    Name(String),
}

impl std::fmt::Display for ActionLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ActionLabel::Value(v) if *v > 0.0 => write!(f, "+{v}"),
            ActionLabel::Value(v) => write!(f, "{v}"),
            ActionLabel::Name(n) => f.write_str(n),
        }
    }
}

/// A validated finite MDP with its discount factor, terminal states and display labels.
///
/// ```
/// use rlcontrol::mdp::FiniteMdpBuilder;
/// // Two states; action 0 stays, action 1 moves to the other state and earns 1.
/// let mut b = FiniteMdpBuilder::new(2, 2);
/// for x in 0..2 {
///     b.transition(x, 0, x, 1.0, 0.0);
///     b.transition(x, 1, 1 - x, 1.0, 1.0);
/// }
/// let mdp = b.build(0.9).unwrap();
/// assert!(mdp.is_deterministic());
/// assert_eq!(mdp.expected_reward(0, 1), 1.0);
/// ```
///
/// Two models are equal (`==`) when their tables, expected rewards, discount factors, terminal,
/// initial and test states and labels are.
#[derive(Debug, Clone, PartialEq)]
pub struct FiniteMdp {
    pub(crate) states: usize,
    pub(crate) actions: usize,
    pub(crate) row_start: Vec<usize>,
    pub(crate) next: Vec<u32>,
    pub(crate) probability: Vec<f64>,
    pub(crate) reward: Vec<f64>,
    /// `Σ_x' f̃(x,u,x') ρ̃(x,u,x')` per row.
    pub(crate) expected_reward: Vec<f64>,
    gamma: f64,
    terminal: Vec<bool>,
    initial_states: Vec<usize>,
    test_state: usize,
    state_names: Option<Vec<String>>,
    action_labels: Option<Vec<ActionLabel>>,
    deterministic: bool,
    reward_range: (f64, f64),
}

/// One row of a [`FiniteMdp`]: the successors of a state-action pair.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// Successor states.
    pub next: &'a [u32],
    /// Their probabilities.
    pub probability: &'a [f64],
    /// Their rewards.
    pub reward: &'a [f64],
}

impl FiniteMdp {
    /// Validates `table` and `gamma` and builds the MDP (no terminal states, every state initial).
    pub fn new(table: TransitionTable, gamma: f64) -> Result<Self> {
        let TransitionTable {
            states,
            actions,
            row_start,
            next,
            probability,
            reward,
        } = table;
        if states == 0 {
            return Err(ModelError::NoStates.into());
        }
        if actions == 0 {
            return Err(ModelError::NoActions.into());
        }
        if states > u32::MAX as usize {
            return Err(ModelError::TooManyStates {
                states,
                limit: u32::MAX as usize,
            }
            .into());
        }
        check_gamma(gamma)?;
        let rows = states
            .checked_mul(actions)
            .ok_or_else(|| ModelError::Malformed(format!("{states} × {actions} rows overflow")))?;
        if row_start.len() != rows + 1 {
            return Err(ModelError::Malformed(format!(
                "{} row offsets for {rows} rows (expected {})",
                row_start.len(),
                rows + 1
            ))
            .into());
        }
        let entries = next.len();
        if probability.len() != entries || reward.len() != entries {
            return Err(ModelError::Malformed(format!(
                "{entries} successors, {} probabilities and {} rewards",
                probability.len(),
                reward.len()
            ))
            .into());
        }
        if row_start[0] != 0 || row_start[rows] != entries {
            return Err(ModelError::Malformed(format!(
                "row offsets must run from 0 to {entries}, found {} to {}",
                row_start[0], row_start[rows]
            ))
            .into());
        }
        let mut expected_reward = Vec::with_capacity(rows);
        let mut deterministic = true;
        let mut reward_range = (f64::INFINITY, f64::NEG_INFINITY);
        for row in 0..rows {
            let (state, action) = (row / actions, row % actions);
            let (start, end) = (row_start[row], row_start[row + 1]);
            if end < start {
                return Err(ModelError::Malformed(format!(
                    "row offsets decrease at state {state}, action {action}"
                ))
                .into());
            }
            if end == start {
                return Err(ModelError::EmptyRow { state, action }.into());
            }
            let mut sum = 0.0;
            let mut mean = 0.0;
            let mut positive = 0;
            for j in start..end {
                let (x_next, p, r) = (next[j] as usize, probability[j], reward[j]);
                if x_next >= states {
                    return Err(ModelError::NextStateOutOfRange {
                        state,
                        action,
                        next: x_next,
                        states,
                    }
                    .into());
                }
                if !(p.is_finite() && (0.0..=1.0 + PROBABILITY_TOLERANCE).contains(&p)) {
                    return Err(ModelError::InvalidProbability {
                        state,
                        action,
                        next: x_next,
                        probability: p,
                    }
                    .into());
                }
                if !r.is_finite() {
                    return Err(ModelError::NonFiniteReward {
                        state,
                        action,
                        next: x_next,
                        reward: r,
                    }
                    .into());
                }
                sum += p;
                mean += p * r;
                if p > 0.0 {
                    positive += 1;
                    reward_range = (reward_range.0.min(r), reward_range.1.max(r));
                }
            }
            if (sum - 1.0).abs() > PROBABILITY_TOLERANCE {
                return Err(ModelError::RowNotStochastic {
                    state,
                    action,
                    sum,
                    tolerance: PROBABILITY_TOLERANCE,
                }
                .into());
            }
            deterministic &= positive == 1;
            expected_reward.push(mean);
        }
        check_value_range(reward_range, gamma)?;
        Ok(FiniteMdp {
            states,
            actions,
            row_start,
            next,
            probability,
            reward,
            expected_reward,
            gamma,
            terminal: vec![false; states],
            initial_states: (0..states).collect(),
            test_state: 0,
            state_names: None,
            action_labels: None,
            deterministic,
            reward_range,
        })
    }

    /// Replaces the expected rewards `r̄(x,u) = Σ_x' f̃ ρ̃` (row `x·|U| + u` of `expected`)
    /// by the given values, which must be what the sums compute up to their rounding: within
    /// [`PROBABILITY_TOLERANCE`] `· max(1, max |ρ̃|)` of them. For models whose rewards are given
    /// per state-action pair (MDPToolbox's `R[s, a]`, a shared reward of every successor), it
    /// keeps `r̄(x,u) = R[x, u]` exact instead of rounded by the sum.
    pub fn with_expected_rewards(mut self, expected: Vec<f64>) -> Result<Self> {
        if expected.len() != self.expected_reward.len() {
            return Err(ModelError::Malformed(format!(
                "{} expected rewards for {} state-action pairs",
                expected.len(),
                self.expected_reward.len()
            ))
            .into());
        }
        for (row, (&given, &computed)) in expected.iter().zip(&self.expected_reward).enumerate() {
            let (state, action) = (row / self.actions, row % self.actions);
            let range = self.row_start[row]..self.row_start[row + 1];
            let largest = self.reward[range]
                .iter()
                .fold(1.0f64, |m, r| m.max(r.abs()));
            if !given.is_finite() || (given - computed).abs() > PROBABILITY_TOLERANCE * largest {
                return Err(ModelError::ExpectedRewardMismatch {
                    state,
                    action,
                    given,
                    computed,
                }
                .into());
            }
        }
        self.expected_reward = expected;
        Ok(self)
    }

    /// Declares `terminal` states: each must be a zero-reward self-loop under every action.
    /// The initial states become the non-terminal ones (all states if every state is terminal),
    /// and the test state the first of them.
    pub fn with_terminal_states(mut self, terminal: &[usize]) -> Result<Self> {
        let mut flags = vec![false; self.states];
        for &state in terminal {
            self.check_state("terminal state", state)?;
            for action in 0..self.actions {
                let row = self.row(state, action);
                let absorbing = row
                    .next
                    .iter()
                    .zip(row.probability)
                    .zip(row.reward)
                    .all(|((&x, &p), &r)| p == 0.0 || (x as usize == state && r == 0.0));
                if !absorbing {
                    return Err(ModelError::TerminalNotAbsorbing { state, action }.into());
                }
            }
            flags[state] = true;
        }
        self.terminal = flags;
        let initial: Vec<usize> = (0..self.states).filter(|&x| !self.terminal[x]).collect();
        self.initial_states = if initial.is_empty() {
            (0..self.states).collect()
        } else {
            initial
        };
        self.test_state = self.initial_states[0];
        Ok(self)
    }

    /// Sets the states an episode starts in (drawn uniformly); the test state becomes the first.
    pub fn with_initial_states(mut self, initial: Vec<usize>) -> Result<Self> {
        if initial.is_empty() {
            return Err(ModelError::Malformed("the list of initial states is empty".into()).into());
        }
        for &state in &initial {
            self.check_state("initial state", state)?;
        }
        self.test_state = initial[0];
        self.initial_states = initial;
        Ok(self)
    }

    /// Sets the standard test state.
    pub fn with_test_state(mut self, state: usize) -> Result<Self> {
        self.check_state("test state", state)?;
        self.test_state = state;
        Ok(self)
    }

    /// Sets the discount factor (validated to lie in `[0, 1]`; `γ = 1` is the undiscounted
    /// model, which the solvers that need `γ < 1` refuse).
    pub fn with_gamma(mut self, gamma: f64) -> Result<Self> {
        check_gamma(gamma)?;
        check_value_range(self.reward_range, gamma)?;
        self.gamma = gamma;
        Ok(self)
    }

    /// Sets how states are shown (one name per state).
    pub fn with_state_names(mut self, names: Vec<String>) -> Result<Self> {
        if names.len() != self.states {
            return Err(ModelError::Malformed(format!(
                "{} state names for {} states",
                names.len(),
                self.states
            ))
            .into());
        }
        self.state_names = Some(names);
        Ok(self)
    }

    /// Sets how actions are shown (one label per action).
    pub fn with_action_labels(mut self, labels: Vec<ActionLabel>) -> Result<Self> {
        if labels.len() != self.actions {
            return Err(ModelError::Malformed(format!(
                "{} action labels for {} actions",
                labels.len(),
                self.actions
            ))
            .into());
        }
        self.action_labels = Some(labels);
        Ok(self)
    }

    fn check_state(&self, what: &str, state: usize) -> Result<()> {
        if state >= self.states {
            return Err(ModelError::StateOutOfRange {
                what: what.to_string(),
                state,
                states: self.states,
            }
            .into());
        }
        Ok(())
    }

    /// Number of states `|X|`.
    pub fn num_states(&self) -> usize {
        self.states
    }

    /// Number of actions `|U|`.
    pub fn num_actions(&self) -> usize {
        self.actions
    }

    /// Number of stored `(x, u, x')` entries.
    pub fn num_entries(&self) -> usize {
        self.next.len()
    }

    /// The discount factor `γ`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The successors of `(state, action)`.
    pub fn row(&self, state: usize, action: usize) -> Row<'_> {
        let r = state * self.actions + action;
        let range = self.row_start[r]..self.row_start[r + 1];
        Row {
            next: &self.next[range.clone()],
            probability: &self.probability[range.clone()],
            reward: &self.reward[range],
        }
    }

    /// The expected reward `Σ_x' f̃(x,u,x') ρ̃(x,u,x')` of `(state, action)`.
    pub fn expected_reward(&self, state: usize, action: usize) -> f64 {
        self.expected_reward[state * self.actions + action]
    }

    /// Whether every row has a single successor of positive probability.
    pub fn is_deterministic(&self) -> bool {
        self.deterministic
    }

    /// Terminal flags, one per state.
    pub fn terminal_states(&self) -> &[bool] {
        &self.terminal
    }

    /// The states episodes start in.
    pub fn initial_states(&self) -> &[usize] {
        &self.initial_states
    }

    /// The name of `state` (its index when no names are set).
    pub fn state_name(&self, state: usize) -> String {
        match &self.state_names {
            Some(names) => names[state].clone(),
            None => state.to_string(),
        }
    }

    /// The state names, if set.
    pub fn state_names(&self) -> Option<&[String]> {
        self.state_names.as_deref()
    }

    /// The action labels, if set.
    pub fn action_labels(&self) -> Option<&[ActionLabel]> {
        self.action_labels.as_deref()
    }

    /// The label of `action` (its index when no labels are set).
    pub fn action_label(&self, action: usize) -> String {
        match &self.action_labels {
            Some(labels) => labels[action].to_string(),
            None => action.to_string(),
        }
    }

    /// `max(|min ρ̃|, |max ρ̃|)` over the entries of positive probability: `‖ρ‖∞`.
    pub fn reward_bound(&self) -> f64 {
        self.reward_range.0.abs().max(self.reward_range.1.abs())
    }
}

/// The model's rule: `γ ∈ [0, 1]`. An undiscounted model (`γ = 1`) is valid; the solvers whose
/// formulas need `γ < 1` (the distance-to-optimum stopping rule of Q-iteration, the horizon
/// formula of policy search, ...) refuse it themselves, naming what needs it.
fn check_gamma(gamma: f64) -> Result<()> {
    if !(gamma.is_finite() && (0.0..=1.0).contains(&gamma)) {
        return Err(ModelError::InvalidGamma { gamma }.into());
    }
    Ok(())
}

/// The values of a discounted model, up to `‖ρ‖∞/(1−γ)`, and the differences and sums the
/// solvers form from them must stay finite: a bound above a quarter of the largest double is
/// refused ([`ModelError::ValuesOverflow`]). An undiscounted model has no such bound; its
/// solvers end with [`Termination::Diverged`](crate::Termination::Diverged) if values overflow.
fn check_value_range((low, high): (f64, f64), gamma: f64) -> Result<()> {
    let reward = low.abs().max(high.abs());
    if gamma < 1.0 && reward.is_finite() && reward > f64::MAX / 4.0 * (1.0 - gamma) {
        return Err(ModelError::ValuesOverflow { reward, gamma }.into());
    }
    Ok(())
}

impl System for FiniteMdp {
    type State = usize;
    type Action = usize;

    fn state_space(&self) -> Space {
        Space::Discrete { n: self.states }
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: self.actions }
    }

    /// Draws `x'` from the row of `(state, action)` by inverting its cumulative distribution.
    fn step(&self, state: &usize, action: &usize, rng: &mut Rng) -> Step<usize> {
        let r = *state * self.actions + *action;
        let (start, end) = (self.row_start[r], self.row_start[r + 1]);
        let mut chosen = start;
        if end - start > 1 {
            let draw: f64 = rng.random();
            let mut cumulative = 0.0;
            for j in start..end {
                if self.probability[j] > 0.0 {
                    chosen = j;
                    cumulative += self.probability[j];
                    if draw < cumulative {
                        break;
                    }
                }
            }
        }
        let next_state = self.next[chosen] as usize;
        Step {
            next_state,
            reward: self.reward[chosen],
            terminated: self.terminal[next_state],
        }
    }

    fn is_deterministic(&self) -> bool {
        self.deterministic
    }

    fn is_terminal(&self, state: &usize) -> bool {
        self.terminal[*state]
    }

    fn gamma(&self) -> f64 {
        self.gamma
    }

    fn initial_state(&self, rng: &mut Rng) -> usize {
        self.initial_states[rng.random_range(0..self.initial_states.len())]
    }

    fn test_state(&self) -> usize {
        self.test_state
    }

    fn reward_range(&self) -> (f64, f64) {
        self.reward_range
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::mdp::FiniteMdpBuilder;

    fn two_state() -> FiniteMdpBuilder {
        let mut b = FiniteMdpBuilder::new(2, 1);
        b.transition(0, 0, 1, 0.5, 1.0)
            .transition(0, 0, 0, 0.5, 0.0)
            .transition(1, 0, 1, 1.0, 0.0);
        b
    }

    #[test]
    fn builds_a_valid_model() {
        let mdp = two_state().build(0.9).unwrap();
        assert_eq!(mdp.num_entries(), 3);
        assert!(!mdp.is_deterministic());
        assert_eq!(mdp.expected_reward(0, 0), 0.5);
        let mdp = mdp.with_terminal_states(&[1]).unwrap();
        assert_eq!(mdp.initial_states(), &[0]);
    }

    #[test]
    fn names_the_offending_row() {
        let mut b = two_state();
        b.transition(1, 0, 0, 0.25, 0.0);
        let err = b.build(0.9).unwrap_err();
        assert_eq!(
            err,
            Error::InvalidModel(ModelError::RowNotStochastic {
                state: 1,
                action: 0,
                sum: 1.25,
                tolerance: PROBABILITY_TOLERANCE
            })
        );
        assert!(err.to_string().contains("state 1, action 0"));
    }

    #[test]
    fn accepts_gamma_one_and_rejects_above_one_and_nan() {
        assert_eq!(two_state().build(1.0).unwrap().gamma(), 1.0);
        assert_eq!(two_state().build(0.0).unwrap().gamma(), 0.0);
        for gamma in [1.0 + f64::EPSILON, 1.5, -0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                two_state().build(gamma),
                Err(Error::InvalidModel(ModelError::InvalidGamma { .. }))
            ));
        }
        let mdp = two_state().build(0.9).unwrap();
        assert_eq!(mdp.with_gamma(1.0).unwrap().gamma(), 1.0);
        let message = two_state().build(2.0).unwrap_err().to_string();
        assert!(message.contains("gamma = 2 is outside [0, 1]"), "{message}");
    }

    #[test]
    fn rejects_a_terminal_state_that_can_be_left() {
        let mdp = two_state().build(0.9).unwrap();
        assert!(matches!(
            mdp.with_terminal_states(&[0]),
            Err(Error::InvalidModel(ModelError::TerminalNotAbsorbing {
                state: 0,
                action: 0
            }))
        ));
    }

    #[test]
    fn sampling_follows_the_row() {
        let mdp = two_state().build(0.9).unwrap();
        let mut rng = crate::random::seeded(3);
        let moves = (0..10_000)
            .filter(|_| mdp.step(&0, &0, &mut rng).next_state == 1)
            .count();
        assert!((4_500..5_500).contains(&moves), "{moves}");
    }
}
