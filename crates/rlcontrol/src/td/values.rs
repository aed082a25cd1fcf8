//! [`ActionValues`]: the one interface the TD rules update, implemented by the Q-table (a
//! parameter per state-action pair) and by the linear approximator `φ(x,u)ᵀθ` (Eq. 7.5).
//!
//! A TD rule computes the error `δ = target − Q(x,u)` and moves the parameters along the
//! gradient, `θ ← θ + α δ ∇_θ Q(x,u)` (with traces, `θ ← θ + α δ e`). For a table the
//! gradient is the indicator of the pair, so the rule is the tabular update
//! `Q(x,u) ← Q(x,u) + α δ`; for a linear approximator it is `φ(x,u)`. With one-hot features
//! both give the same numbers.

use crate::approx::{Features, LinearQ, QApproximator, SparseFeatures};
use crate::numeric::max;
use crate::tabular::QTable;

use super::TraceKind;

/// An action-value function over discrete actions whose parameters TD learning updates.
pub trait ActionValues: Send + Sync {
    /// What a state is to this function: `usize` for a table, `[f64]` for continuous states.
    type State: ?Sized + PartialEq + ToOwned<Owned: Clone + std::fmt::Debug + Send + Sync>;
    /// Buffers of one evaluation (a feature vector), kept by the learner between steps.
    type Scratch: Default + Clone + Send + std::fmt::Debug;

    /// Number of discrete actions.
    fn num_actions(&self) -> usize;

    /// `Q(x, u)` for every action `u` into `out` (`out.len() == num_actions()`).
    fn values(&self, x: &Self::State, scratch: &mut Self::Scratch, out: &mut [f64]);

    /// `Q(x, u)`.
    fn value(&self, x: &Self::State, u: usize, scratch: &mut Self::Scratch) -> f64;

    /// `∇_θ Q(x, u)` as sparse `(parameter, value)` entries into `out`.
    fn gradient(&self, x: &Self::State, u: usize, out: &mut SparseFeatures);

    /// The parameters θ (a table's values, row-major; a linear approximator's θ).
    fn parameters(&self) -> &[f64];

    /// The parameters θ, mutable.
    fn parameters_mut(&mut self) -> &mut [f64];

    /// The index of a state that schedules counting visits use (`None`: states are not
    /// countable, visit counts stay 0).
    fn state_index(&self, x: &Self::State) -> Option<usize>;

    /// The number of countable states (0 when states are not countable).
    fn num_states(&self) -> usize;

    /// The traces the literature uses with this kind of function: replacing for tables
    /// (Alg. 6.1–6.2), accumulating `e ← γλe + φ` for approximators (Alg. 10.1).
    fn default_traces(&self) -> TraceKind;

    /// Whether Q(λ) clears its traces after an exploratory action by default: yes on a table
    /// (Watkins' Q(λ), Alg. 6.1), no with an approximator (Alg. 10.1 has no reset).
    fn default_watkins_reset(&self) -> bool {
        self.default_traces() == TraceKind::Replacing
    }

    /// How many reals a stored state takes (1 for a table's index, `D` for a state in `R^D`).
    fn state_width(&self) -> usize;

    /// Writes `x` as `state_width()` reals (experience replay stores states this way, in flat
    /// arrays that need no allocation per sample).
    fn store_state(&self, x: &Self::State, out: &mut [f64]);

    /// Calls `f` with the state stored as `stored` by [`ActionValues::store_state`].
    fn with_stored<R>(stored: &[f64], f: impl FnOnce(&Self::State) -> R) -> R;

    /// `max_u Q(x, u)`, using `out` for the values.
    fn max_value(&self, x: &Self::State, scratch: &mut Self::Scratch, out: &mut [f64]) -> f64 {
        self.values(x, scratch, out);
        max(out)
    }
}

impl ActionValues for QTable {
    type State = usize;
    type Scratch = ();

    fn num_actions(&self) -> usize {
        QTable::num_actions(self)
    }

    fn values(&self, x: &usize, _: &mut (), out: &mut [f64]) {
        out.copy_from_slice(self.row(*x));
    }

    fn value(&self, x: &usize, u: usize, _: &mut ()) -> f64 {
        self.get(*x, u)
    }

    fn gradient(&self, x: &usize, u: usize, out: &mut SparseFeatures) {
        out.clear();
        out.push(*x * QTable::num_actions(self) + u, 1.0);
    }

    fn parameters(&self) -> &[f64] {
        QTable::values(self)
    }

    fn parameters_mut(&mut self) -> &mut [f64] {
        self.values_mut()
    }

    fn state_index(&self, x: &usize) -> Option<usize> {
        Some(*x)
    }

    fn num_states(&self) -> usize {
        QTable::num_states(self)
    }

    fn default_traces(&self) -> TraceKind {
        TraceKind::Replacing
    }

    fn state_width(&self) -> usize {
        1
    }

    fn store_state(&self, x: &usize, out: &mut [f64]) {
        out[0] = *x as f64;
    }

    fn with_stored<R>(stored: &[f64], f: impl FnOnce(&usize) -> R) -> R {
        f(&(stored[0] as usize))
    }

    fn max_value(&self, x: &usize, _: &mut (), _: &mut [f64]) -> f64 {
        self.max(*x)
    }
}

impl<F: Features> ActionValues for LinearQ<F> {
    type State = [f64];
    type Scratch = SparseFeatures;

    fn num_actions(&self) -> usize {
        self.actions
    }

    fn values(&self, x: &[f64], scratch: &mut SparseFeatures, out: &mut [f64]) {
        self.q_values(x, scratch, out);
    }

    fn value(&self, x: &[f64], u: usize, scratch: &mut SparseFeatures) -> f64 {
        self.state_action_features(x, u, scratch);
        scratch.dot(&self.theta, 0)
    }

    fn gradient(&self, x: &[f64], u: usize, out: &mut SparseFeatures) {
        self.state_action_features(x, u, out);
    }

    fn parameters(&self) -> &[f64] {
        &self.theta
    }

    fn parameters_mut(&mut self) -> &mut [f64] {
        &mut self.theta
    }

    fn state_index(&self, _: &[f64]) -> Option<usize> {
        None
    }

    fn num_states(&self) -> usize {
        0
    }

    fn default_traces(&self) -> TraceKind {
        TraceKind::Accumulating
    }

    fn state_width(&self) -> usize {
        self.features.dimension()
    }

    fn store_state(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }

    fn with_stored<R>(stored: &[f64], f: impl FnOnce(&[f64]) -> R) -> R {
        f(stored)
    }
}
