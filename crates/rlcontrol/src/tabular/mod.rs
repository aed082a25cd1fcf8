//! Tabular value functions: [`QTable`], greedy policies, `V` from `Q`, and the [`QFunction`]
//! trait that every Q-function (tabular or approximate) implements.

mod q_table;

pub use q_table::QTable;

/// A Q-function over a finite set of actions: all action values of a state at once, which is
/// what the max, the argmax and ε-greedy exploration need.
pub trait QFunction<X: ?Sized> {
    /// Number of actions.
    fn num_actions(&self) -> usize;

    /// Writes `Q(state, u)` for every action `u` into `out` (`out.len() == num_actions()`).
    fn values(&self, state: &X, out: &mut [f64]);

    /// The greedy action `argmax_u Q(state, u)`, ties to the first; `scratch` holds the values.
    fn greedy_action_with(&self, state: &X, scratch: &mut [f64]) -> usize {
        self.values(state, scratch);
        first_argmax(scratch)
    }
}

/// Index of the first maximum of `values` (0 for an empty slice).
///
/// ```
/// assert_eq!(rlcontrol::tabular::first_argmax(&[1.0, 3.0, 3.0]), 1);
/// ```
pub fn first_argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}
