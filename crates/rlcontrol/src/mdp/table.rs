//! [`TransitionTable`]: the compressed rows a [`FiniteMdp`](super::FiniteMdp) is built from,
//! filled row by row ([`TransitionTable::push_row`]) or from MDPToolbox's dense arrays
//! ([`TransitionTable::from_dense`]), and the renormalization of single-precision rows.
//!
//! A float32 `P` cannot sum to 1 within the model's tolerance of 1e-9, so its rows are
//! accepted within [`SINGLE_PRECISION_TOLERANCE`] and rescaled to sum to 1 in double precision
//! ([`TransitionTable::renormalize_row`]); every reader of such arrays (the `.npz` files, the
//! Python package) uses this one rule.

use crate::error::{Error, Result};
use crate::memory::{self, Size};

/// How far the probabilities of a single-precision row may sum from 1 before renormalization.
pub const SINGLE_PRECISION_TOLERANCE: f64 = 1e-5;

/// The compressed transition table a [`FiniteMdp`](super::FiniteMdp) is built from.
///
/// Row `x·actions + u` holds the entries `row_start[r]..row_start[r+1]` of `next`,
/// `probability` and `reward`.
///
/// ```
/// use rlcontrol::mdp::{FiniteMdp, TransitionTable};
/// // Two states, one action: 0 moves to 1 or stays (reward 1 on the move), 1 stays.
/// let mut table = TransitionTable::new(2, 1);
/// table.push_row([(1, 0.5, 1.0), (0, 0.5, 0.0)]);
/// table.push_row([(1, 1.0, 0.0), (0, 0.0, 0.0)]); // zero probabilities are dropped
/// assert_eq!((table.rows(), table.next.len()), (2, 3));
/// let mdp = FiniteMdp::new(table, 0.9)?;
/// assert_eq!(mdp.expected_reward(0, 0), 0.5);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TransitionTable {
    /// Number of states `|X|`.
    pub states: usize,
    /// Number of actions `|U|`.
    pub actions: usize,
    /// Start of each row in the entry arrays; `states·actions + 1` offsets.
    pub row_start: Vec<usize>,
    /// Successor state of each entry.
    pub next: Vec<u32>,
    /// Probability `f̃(x,u,x')` of each entry.
    pub probability: Vec<f64>,
    /// Reward `ρ̃(x,u,x')` of each entry.
    pub reward: Vec<f64>,
}

/// The rewards of a model in one of MDPToolbox's dense layouts, row-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DenseRewards<'a> {
    /// `R[s]`, shape `(S,)`: the reward of leaving `s`, whatever the action and successor.
    State(&'a [f64]),
    /// `R[s, a]`, shape `(S, A)`: the expected reward of `(s, a)`.
    StateAction(&'a [f64]),
    /// `R[a, s, s']`, shape `(A, S, S)`: the reward of each transition.
    Transition(&'a [f64]),
}

impl DenseRewards<'_> {
    /// The number of values the layout holds for `states` and `actions`.
    fn expected_len(&self, states: usize, actions: usize) -> usize {
        match self {
            DenseRewards::State(_) => states,
            DenseRewards::StateAction(_) => states * actions,
            DenseRewards::Transition(_) => actions * states * states,
        }
    }

    fn values(&self) -> &[f64] {
        match self {
            DenseRewards::State(r) | DenseRewards::StateAction(r) | DenseRewards::Transition(r) => {
                r
            }
        }
    }

    /// The reward of `(s, a, t)`.
    fn get(&self, states: usize, actions: usize, s: usize, a: usize, t: usize) -> f64 {
        match self {
            DenseRewards::State(r) => r[s],
            DenseRewards::StateAction(r) => r[s * actions + a],
            DenseRewards::Transition(r) => r[(a * states + s) * states + t],
        }
    }

    /// The expected reward of every row (`x·actions + u`) where the layout gives it directly
    /// (`R[s]` and `R[s, a]`, as MDPToolbox uses them), for
    /// [`FiniteMdp::with_expected_rewards`](super::FiniteMdp::with_expected_rewards); `None`
    /// for `R[a, s, s']`, whose expectation is a sum.
    pub fn row_rewards(&self, states: usize, actions: usize) -> Option<Vec<f64>> {
        match self {
            DenseRewards::State(r) => Some(
                r.iter()
                    .take(states)
                    .flat_map(|&v| std::iter::repeat_n(v, actions))
                    .collect(),
            ),
            DenseRewards::StateAction(r) => Some(r.to_vec()),
            DenseRewards::Transition(_) => None,
        }
    }
}

/// Bytes a model keeps per state-action pair: its row offset and expected reward, and the three
/// values per pair (`Q`, its next iterate, the greedy or evaluated values) a solver keeps.
const BYTES_PER_PAIR: usize = 5 * 8;
/// Bytes per successor entry: the 32-bit index, the probability and the reward.
const BYTES_PER_ENTRY: usize = 4 + 8 + 8;
/// Bytes per state: the terminal flag, the initial-state list and the value `V(x)`.
const BYTES_PER_STATE: usize = 1 + 8 + 8;

impl TransitionTable {
    /// Checks, before anything is allocated, that a model of `states` states, `actions`
    /// actions and `entries` successor entries can be built and solved: the states fit the
    /// 32-bit indices of the table, and the model with the tables a solver keeps fits in the
    /// memory available ([`memory::ensure`](crate::memory::ensure)). The error names
    /// `name = value`, the setting the size came from.
    ///
    /// ```
    /// use rlcontrol::mdp::TransitionTable;
    /// assert!(TransitionTable::ensure_fits("states", 1000, 1000, 4, 8000).is_ok());
    /// let error = TransitionTable::ensure_fits("states", "10^12", 1_000_000_000_000, 2, 3)
    ///     .unwrap_err();
    /// assert!(error.to_string().starts_with("states = 10^12 is too large"), "{error}");
    /// ```
    pub fn ensure_fits(
        name: &str,
        value: impl std::fmt::Display,
        states: usize,
        actions: usize,
        entries: usize,
    ) -> Result<()> {
        if states > u32::MAX as usize {
            return Err(Error::TooLarge {
                what: format!("{name} = {value}"),
                detail: format!(
                    "a model holds at most {} states (32-bit state indices)",
                    u32::MAX
                ),
            });
        }
        memory::ensure(name, value, Self::model_size(states, actions, entries))
    }

    /// The bytes of a model of `states` states, `actions` actions and `entries` successor
    /// entries with the tables a solver keeps, as [`TransitionTable::ensure_fits`] estimates
    /// them.
    pub fn model_size(states: usize, actions: usize, entries: usize) -> Size {
        Size::of(states, actions)
            .times(BYTES_PER_PAIR)
            .plus(Size::of(entries, BYTES_PER_ENTRY))
            .plus(Size::of(states, BYTES_PER_STATE))
    }

    /// An empty table for `states` states and `actions` actions, to be filled by
    /// [`TransitionTable::push_row`] in row order (`x·actions + u`).
    pub fn new(states: usize, actions: usize) -> Self {
        TransitionTable {
            states,
            actions,
            row_start: vec![0],
            ..TransitionTable::default()
        }
    }

    /// The number of complete rows.
    pub fn rows(&self) -> usize {
        self.row_start.len().saturating_sub(1)
    }

    /// Appends the next row from its successors `(x', f̃(x,u,x'), ρ̃(x,u,x'))`; entries of
    /// probability 0 are dropped. Successors beyond the 32-bit indices are kept as out of
    /// range, for the validation of [`FiniteMdp::new`](super::FiniteMdp::new) to report.
    pub fn push_row(&mut self, successors: impl IntoIterator<Item = (usize, f64, f64)>) {
        if self.row_start.is_empty() {
            self.row_start.push(0);
        }
        for (next, probability, reward) in successors {
            if probability == 0.0 {
                continue;
            }
            self.next.push(u32::try_from(next).unwrap_or(u32::MAX));
            self.probability.push(probability);
            self.reward.push(reward);
        }
        self.row_start.push(self.next.len());
    }

    /// Rescales row `row` so that it sums to 1 in double precision when its probabilities
    /// sum to 1 within [`SINGLE_PRECISION_TOLERANCE`] (the rounding of float32 values); other
    /// rows are left for the validation to report. Returns whether the row was rescaled.
    pub fn renormalize_row(&mut self, row: usize) -> bool {
        let range = self.row_start[row]..self.row_start[row + 1];
        let probabilities = &mut self.probability[range];
        let sum: f64 = probabilities.iter().sum();
        let rescale = sum > 0.0 && sum != 1.0 && (sum - 1.0).abs() <= SINGLE_PRECISION_TOLERANCE;
        if rescale {
            probabilities.iter_mut().for_each(|p| *p /= sum);
        }
        rescale
    }

    /// The table of MDPToolbox's dense arrays: `p` is `P[a, s, s']` of shape `(A, S, S)`,
    /// row-major, and `rewards` one of the three layouts of `R`. Zero probabilities are
    /// dropped, so the table is sparse whatever the arrays hold.
    ///
    /// ```
    /// use rlcontrol::mdp::{DenseRewards, FiniteMdp, TransitionTable};
    /// // One action, two states: 0 → 1 with probability 0.75, 1 stays; R[s, a].
    /// let p = [0.25, 0.75, 0.0, 1.0];
    /// let r = [0.1, 0.0];
    /// let table = TransitionTable::from_dense(2, 1, &p, DenseRewards::StateAction(&r))?;
    /// let exact = DenseRewards::StateAction(&r).row_rewards(2, 1).unwrap();
    /// let mdp = FiniteMdp::new(table, 0.9)?.with_expected_rewards(exact)?;
    /// assert_eq!(mdp.expected_reward(0, 0), 0.1); // R[s, a] itself, not 0.25·0.1 + 0.75·0.1
    /// # Ok::<(), rlcontrol::Error>(())
    /// ```
    pub fn from_dense(
        states: usize,
        actions: usize,
        p: &[f64],
        rewards: DenseRewards<'_>,
    ) -> Result<Self> {
        let cells = actions
            .checked_mul(states)
            .and_then(|n| n.checked_mul(states))
            .ok_or_else(|| Error::Shape(format!("{actions} × {states} × {states} overflows")))?;
        if p.len() != cells {
            return Err(Error::Shape(format!(
                "P holds {} values; expected {actions} × {states} × {states}",
                p.len()
            )));
        }
        let expected = rewards.expected_len(states, actions);
        if rewards.values().len() != expected {
            return Err(Error::Shape(format!(
                "R holds {} values; expected {expected} for {states} states and {actions} actions",
                rewards.values().len()
            )));
        }
        let mut table = TransitionTable::new(states, actions);
        table.row_start.reserve(states * actions);
        for s in 0..states {
            for a in 0..actions {
                let row = &p[(a * states + s) * states..][..states];
                table.push_row(row.iter().enumerate().map(|(t, &probability)| {
                    (t, probability, rewards.get(states, actions, s, a, t))
                }));
            }
        }
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::FiniteMdp;

    #[test]
    fn dense_arrays_give_the_sparse_rows_in_order() {
        // Two actions, two states; R[a, s, s'].
        let p = [1.0, 0.0, 0.5, 0.5, 0.0, 1.0, 1.0, 0.0];
        let r = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
        let table = TransitionTable::from_dense(2, 2, &p, DenseRewards::Transition(&r)).unwrap();
        assert_eq!(table.row_start, vec![0, 1, 2, 4, 5]);
        assert_eq!(table.next, vec![0, 1, 0, 1, 0]);
        assert_eq!(table.reward, vec![1.0, 6.0, 3.0, 4.0, 7.0]);
        assert!(DenseRewards::Transition(&r).row_rewards(2, 2).is_none());
        let wrong = TransitionTable::from_dense(2, 2, &p[..7], DenseRewards::Transition(&r));
        assert!(matches!(wrong, Err(Error::Shape(_))));
        let state = DenseRewards::State(&[1.0, 2.0]).row_rewards(2, 3).unwrap();
        assert_eq!(state, vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    }

    #[test]
    fn single_precision_rows_are_rescaled_and_others_left_alone() {
        let third = f64::from(1.0f32 / 3.0);
        let mut table = TransitionTable::new(2, 1);
        table.push_row([(0, third, 0.0), (1, third, 0.0), (1, third, 0.0)]);
        table.push_row([(1, 0.5, 0.0)]);
        assert!(table.renormalize_row(0));
        assert!(!table.renormalize_row(1));
        assert_eq!(table.probability[..3].iter().sum::<f64>(), 1.0);
        assert_eq!(table.probability[3], 0.5);
    }

    #[test]
    fn exact_row_rewards_replace_the_rounded_sums() {
        let mut table = TransitionTable::new(3, 1);
        table.push_row([(0, 0.15, 0.1), (1, 0.05, 0.1), (2, 0.8, 0.1)]);
        table.push_row([(1, 1.0, 0.0)]);
        table.push_row([(2, 1.0, 0.0)]);
        let mdp = FiniteMdp::new(table, 0.5).unwrap();
        // Σ p r rounds to 0.10000000000000002; the given expected reward is kept exactly.
        assert_eq!(mdp.expected_reward(0, 0), 0.10000000000000002);
        let exact = mdp
            .clone()
            .with_expected_rewards(vec![0.1, 0.0, 0.0])
            .unwrap();
        assert_eq!(exact.expected_reward(0, 0), 0.1);
        assert_ne!(exact, mdp);
        let message = mdp
            .clone()
            .with_expected_rewards(vec![0.2, 0.0, 0.0])
            .unwrap_err();
        assert!(
            message.to_string().contains("state 0, action 0"),
            "{message}"
        );
        assert!(mdp.clone().with_expected_rewards(vec![0.1, 0.0]).is_err());
        assert!(mdp.with_expected_rewards(vec![f64::NAN, 0.0, 0.0]).is_err());
    }
}
