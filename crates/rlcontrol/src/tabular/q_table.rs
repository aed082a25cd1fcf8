//! [`QTable`]: a Q-function over finite states and actions, stored row-major.

use serde::Serialize;

use crate::numeric::first_argmax;

/// `Q(x, u)` for `x < states`, `u < actions`, stored as one row of action values per state.
///
/// ```
/// use rlcontrol::tabular::QTable;
/// let q = QTable::from_rows(&[[0.0, 1.0], [2.0, 2.0]]);
/// assert_eq!(q.greedy_policy(), vec![1, 0]); // ties go to the first action
/// assert_eq!(q.state_values(), vec![1.0, 2.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(try_from = "QTableData")]
pub struct QTable {
    states: usize,
    actions: usize,
    values: Vec<f64>,
}

impl QTable {
    /// The table `Q ≡ 0`, for sizes known to fit (those of a model in memory); sizes given by
    /// a user or a file go through [`QTable::try_zeros`].
    ///
    /// # Panics
    ///
    /// If `states · actions` overflows.
    pub fn zeros(states: usize, actions: usize) -> Self {
        let len = states
            .checked_mul(actions)
            .expect("the size of a Q-table in memory fits a usize");
        QTable {
            states,
            actions,
            values: vec![0.0; len],
        }
    }

    /// The table `Q ≡ 0` after checking that it fits in the memory available: an
    /// [`Error::TooLarge`](crate::Error::TooLarge) naming `states × actions` otherwise.
    ///
    /// ```
    /// use rlcontrol::tabular::QTable;
    /// assert_eq!(QTable::try_zeros(3, 2).unwrap().values(), &[0.0; 6]);
    /// assert!(QTable::try_zeros(1 << 32, 1 << 32).is_err());
    /// ```
    pub fn try_zeros(states: usize, actions: usize) -> crate::Result<Self> {
        Self::ensure_fits(states, actions)?;
        Ok(Self::zeros(states, actions))
    }

    /// Checks that a table of `states × actions` values, with the two more of the same size
    /// that learners keep (visit counts, traces), fits in the memory available.
    pub fn ensure_fits(states: usize, actions: usize) -> crate::Result<()> {
        crate::memory::ensure(
            "states × actions",
            format!("{states} × {actions}"),
            crate::memory::Size::of(states, actions).times(3 * 8),
        )
    }

    /// A table from its row-major values; `values.len()` must be `states · actions`.
    pub fn from_values(states: usize, actions: usize, values: Vec<f64>) -> crate::Result<Self> {
        if states.checked_mul(actions) != Some(values.len()) {
            return Err(crate::Error::Format(format!(
                "{} Q-values for {states} states × {actions} actions",
                values.len()
            )));
        }
        Ok(QTable {
            states,
            actions,
            values,
        })
    }

    /// A table of `states × actions` entries all equal to `value`, its size checked first:
    /// a product that overflows, or more memory than is available, is an
    /// [`Error::TooLarge`](crate::Error::TooLarge) naming the states (never an overflowed,
    /// empty table or an aborted allocation).
    pub fn filled(states: usize, actions: usize, value: f64) -> crate::Result<Self> {
        let entries = crate::memory::Size::of(states, 8).times(actions);
        crate::memory::ensure("states", format!("{states} (× {actions} actions)"), entries)?;
        let len = states.saturating_mul(actions);
        Ok(QTable {
            states,
            actions,
            values: vec![value; len],
        })
    }

    /// A table from one array of action values per state.
    pub fn from_rows<const A: usize>(rows: &[[f64; A]]) -> Self {
        QTable {
            states: rows.len(),
            actions: A,
            values: rows.iter().flatten().copied().collect(),
        }
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states
    }

    /// Number of actions.
    pub fn num_actions(&self) -> usize {
        self.actions
    }

    /// `Q(state, action)`.
    pub fn get(&self, state: usize, action: usize) -> f64 {
        self.values[state * self.actions + action]
    }

    /// Sets `Q(state, action)`.
    pub fn set(&mut self, state: usize, action: usize, value: f64) {
        self.values[state * self.actions + action] = value;
    }

    /// The action values of `state`.
    pub fn row(&self, state: usize) -> &[f64] {
        &self.values[state * self.actions..(state + 1) * self.actions]
    }

    /// The action values of `state`, mutable.
    pub fn row_mut(&mut self, state: usize) -> &mut [f64] {
        &mut self.values[state * self.actions..(state + 1) * self.actions]
    }

    /// All values, row-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// All values, row-major, taken out of the table without a copy.
    ///
    /// ```
    /// use rlcontrol::tabular::QTable;
    /// let q = QTable::from_rows(&[[0.0, 1.0], [2.0, 3.0]]);
    /// assert_eq!(q.into_values(), vec![0.0, 1.0, 2.0, 3.0]);
    /// ```
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// All values, row-major, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// The rows as vectors (for serialization as an array over states of arrays over actions).
    pub fn to_rows(&self) -> Vec<Vec<f64>> {
        self.values
            .chunks(self.actions.max(1))
            .map(<[f64]>::to_vec)
            .collect()
    }

    /// `h(x) = argmax_u Q(x,u)`, ties to the first action.
    pub fn greedy_action(&self, state: usize) -> usize {
        first_argmax(self.row(state))
    }

    /// `max_u Q(x,u)`.
    pub fn max(&self, state: usize) -> f64 {
        self.row(state)
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The greedy policy of every state, ties to the first action.
    pub fn greedy_policy(&self) -> Vec<usize> {
        (0..self.states).map(|x| self.greedy_action(x)).collect()
    }

    /// `V(x) = max_u Q(x,u)` for every state.
    pub fn state_values(&self) -> Vec<f64> {
        (0..self.states).map(|x| self.max(x)).collect()
    }

    /// `V^h(x) = Q(x, h(x))` for every state.
    pub fn policy_values(&self, policy: &[usize]) -> Vec<f64> {
        policy
            .iter()
            .enumerate()
            .map(|(x, &u)| self.get(x, u))
            .collect()
    }

    /// `‖self − other‖∞`; tables must have the same shape.
    pub fn max_distance(&self, other: &QTable) -> f64 {
        debug_assert_eq!((self.states, self.actions), (other.states, other.actions));
        // NaN when a difference is NaN: a distance never hides a value that is not a number.
        crate::numeric::max_distance(&self.values, &other.values)
    }

    /// The action values of `state` as the notes' tables print them: `Q(x,u_1);Q(x,u_2);…`
    /// with [`compact`](crate::numeric::compact) numbers.
    pub fn row_text(&self, state: usize) -> String {
        self.row(state)
            .iter()
            .map(|v| crate::numeric::compact(*v))
            .collect::<Vec<_>>()
            .join(";")
    }

    /// Whether every action of `state` has the same value (the greedy action is arbitrary).
    pub fn all_tied(&self, state: usize) -> bool {
        let row = self.row(state);
        row.iter().all(|&v| v == row[0])
    }
}

/// The serialized form of a [`QTable`], checked when read back.
#[derive(serde::Deserialize)]
struct QTableData {
    states: usize,
    actions: usize,
    values: Vec<f64>,
}

impl TryFrom<QTableData> for QTable {
    type Error = crate::Error;

    fn try_from(data: QTableData) -> crate::Result<Self> {
        QTable::from_values(data.states, data.actions, data.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table too large for memory, or whose size overflows, is refused before allocating.
    #[test]
    fn a_gigantic_table_is_refused_by_its_states() {
        let error = QTable::filled(1 << 62, 4, 0.0).unwrap_err().to_string();
        assert!(
            error.contains("states") && error.contains("too large"),
            "{error}"
        );
        let error = QTable::filled(1_000_000_000_000, 4, 0.0)
            .unwrap_err()
            .to_string();
        assert!(error.contains("states = 1000000000000"), "{error}");
        assert_eq!(QTable::filled(3, 2, 1.5).unwrap().values(), &[1.5; 6]);
    }
}
