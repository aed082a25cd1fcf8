//! [`ActionValues`]: the one interface the TD rules update, implemented by the Q-table (a
//! parameter per state-action pair) and by the linear approximator `φ(x,u)ᵀθ` (Eq. 7.5).
//!
//! A TD rule computes the error `δ = target − Q(x,u)` and moves the parameters along the
//! gradient, `θ ← θ + α δ ∇_θ Q(x,u)` (with traces, `θ ← θ + α δ e`). For a table the
//! gradient is the indicator of the pair, so the rule is the tabular update
//! `Q(x,u) ← Q(x,u) + α δ`; for a linear approximator it is `φ(x,u)`. With one-hot features
//! both give the same numbers.
//!
//! A step of approximate Q-learning needs `φ(x_k)` for the choice of `u_k`, for `Q(x_k,u_k)`
//! and for the gradient, and `φ(x_{k+1})` for the target and the next choice: the linear
//! approximator's scratch, a [`FeatureCache`] of the last two states evaluated, makes that
//! one evaluation of the features per distinct state.

use crate::approx::{Features, LinearQ, SparseFeatures};
use crate::numeric::max;
use crate::tabular::QTable;

use super::TraceKind;

/// An action-value function over discrete actions whose parameters TD learning updates.
pub trait ActionValues: Send + Sync {
    /// What a state is to this function: `usize` for a table, `[f64]` for continuous states.
    type State: ?Sized + PartialEq + ToOwned<Owned: Clone + std::fmt::Debug + Send + Sync>;
    /// Buffers of the evaluations, kept by the learner between steps (`()` for a table, a
    /// [`FeatureCache`] for a linear approximator). One scratch serves one function: it may
    /// keep what was computed from the function's fixed structure (its features), never θ.
    type Scratch: Default + Clone + Send + std::fmt::Debug;

    /// Number of discrete actions.
    fn num_actions(&self) -> usize;

    /// `Q(x, u)` for every action `u` into `out` (`out.len() == num_actions()`).
    fn values(&self, x: &Self::State, scratch: &mut Self::Scratch, out: &mut [f64]);

    /// `Q(x, u)`.
    fn value(&self, x: &Self::State, u: usize, scratch: &mut Self::Scratch) -> f64;

    /// `∇_θ Q(x, u)` as sparse `(parameter, value)` entries into `out`: the direction of the
    /// TD update `θ ← θ + α δ ∇_θ Q(x,u)` (`φ(x,u)` for a linear approximator).
    fn gradient(
        &self,
        x: &Self::State,
        u: usize,
        scratch: &mut Self::Scratch,
        out: &mut SparseFeatures,
    );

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

    fn gradient(&self, x: &usize, u: usize, _: &mut (), out: &mut SparseFeatures) {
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
    type Scratch = FeatureCache;

    fn num_actions(&self) -> usize {
        self.actions
    }

    /// `Q(x, u_j) = φ(x)ᵀθ_j` for every `j`, with `φ(x)` from the cache.
    fn values(&self, x: &[f64], scratch: &mut FeatureCache, out: &mut [f64]) {
        let phi = scratch.eval(&self.features, x);
        let n = self.features.len();
        for (j, q) in out.iter_mut().enumerate() {
            *q = phi.dot(&self.theta, j * n);
        }
    }

    /// `Q(x, u_j) = φ(x)ᵀθ_j`, with `φ(x)` from the cache.
    fn value(&self, x: &[f64], u: usize, scratch: &mut FeatureCache) -> f64 {
        let offset = u * self.features.len();
        scratch.eval(&self.features, x).dot(&self.theta, offset)
    }

    /// `φ(x, u_j)`: `φ(x)` (from the cache) in block `j`.
    fn gradient(&self, x: &[f64], u: usize, scratch: &mut FeatureCache, out: &mut SparseFeatures) {
        let offset = u * self.features.len();
        let phi = scratch.eval(&self.features, x);
        out.clear();
        out.indices.extend(phi.indices.iter().map(|&i| i + offset));
        out.values.extend_from_slice(&phi.values);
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

/// `φ(x)` of the last two states evaluated, each compared bit for bit, so that a TD step
/// `θ ← θ + α δ φ(x_k,u_k)`, `δ = r_{k+1} + γ max_u' φ(x_{k+1},u')ᵀθ − φ(x_k,u_k)ᵀθ` (or
/// SARSA's `γ φ(x_{k+1},u_{k+1})ᵀθ`), evaluates the features of `x_k` and `x_{k+1}` once: the
/// choice of `u_k`, `Q(x_k,u_k)` and the gradient share `φ(x_k)`, and the next step's `x_k` is
/// this step's `x_{k+1}`. The scratch of [`LinearQ`] as [`ActionValues`].
///
/// It keeps features only (never θ), so results are those of evaluating every time. It belongs
/// to one basis: use one cache per basis, and [`FeatureCache::clear`] it if the basis changes.
/// After the first evaluations it allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct FeatureCache {
    slots: [CachedState; 2],
    /// The slot of the earlier of the two evaluations, which the next miss overwrites.
    victim: usize,
}

#[derive(Debug, Clone, Default)]
struct CachedState {
    state: Vec<f64>,
    phi: SparseFeatures,
    valid: bool,
}

impl CachedState {
    fn holds(&self, x: &[f64]) -> bool {
        self.valid
            && self.state.len() == x.len()
            && self
                .state
                .iter()
                .zip(x)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

impl FeatureCache {
    /// `φ(x)` of `features` (the `φ` of `Q(x,u_j) = φ(x)ᵀθ_j`), evaluated unless `x` is, bit for
    /// bit, one of the last two states evaluated.
    pub fn eval<F: Features + ?Sized>(&mut self, features: &F, x: &[f64]) -> &SparseFeatures {
        // The two last evaluated, not the two last used: SARSA uses x_{k+1} before x_k in a
        // step, and the next step needs x_{k+1} again after evaluating x_{k+2}.
        let slot = match self.slots.iter().position(|s| s.holds(x)) {
            Some(hit) => hit,
            None => {
                let miss = self.victim;
                let cached = &mut self.slots[miss];
                cached.valid = false;
                features.eval(x, &mut cached.phi);
                cached.state.clear();
                cached.state.extend_from_slice(x);
                cached.valid = true;
                self.victim = 1 - miss;
                miss
            }
        };
        &self.slots[slot].phi
    }

    /// Forgets the cached states (keeping the buffers), e.g. after the basis changed.
    pub fn clear(&mut self) {
        for slot in &mut self.slots {
            slot.valid = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::approx::QApproximator;
    use crate::learning::Agent;
    use crate::mdp::Transition;
    use crate::td::{ExpectedSarsa, QLambda, QLearning, Sarsa, SarsaLambda};

    /// `φ(x) = (x_0, 2 x_0)` at indices `(0, 2)` of 3, counting its evaluations.
    #[derive(Debug, Default)]
    struct Counted(AtomicUsize);

    impl Features for Counted {
        fn len(&self) -> usize {
            3
        }

        fn dimension(&self) -> usize {
            1
        }

        fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
            self.0.fetch_add(1, Ordering::Relaxed);
            out.clear();
            out.push(0, x[0]);
            out.push(2, 2.0 * x[0]);
        }
    }

    #[test]
    fn the_cache_evaluates_each_of_the_last_two_states_once() {
        let features = Counted::default();
        let mut cache = FeatureCache::default();
        let evals = |f: &Counted| f.0.load(Ordering::Relaxed);
        assert_eq!(cache.eval(&features, &[1.0]).values, [1.0, 2.0]);
        assert_eq!(cache.eval(&features, &[3.0]).values, [3.0, 6.0]);
        assert_eq!(cache.eval(&features, &[1.0]).values, [1.0, 2.0]);
        assert_eq!(evals(&features), 2);
        // A third state replaces the earlier evaluated, [1.0], however recently it was used.
        assert_eq!(cache.eval(&features, &[5.0]).values, [5.0, 10.0]);
        assert_eq!(cache.eval(&features, &[3.0]).values, [3.0, 6.0]);
        assert_eq!(evals(&features), 3);
        assert_eq!(cache.eval(&features, &[1.0]).values, [1.0, 2.0]);
        assert_eq!(cache.eval(&features, &[5.0]).values, [5.0, 10.0]);
        assert_eq!(evals(&features), 4);
        // Bit for bit: −0 is not 0.
        cache.eval(&features, &[0.0]);
        cache.eval(&features, &[-0.0]);
        assert_eq!(evals(&features), 6);
        cache.clear();
        cache.eval(&features, &[-0.0]);
        assert_eq!(evals(&features), 7);
    }

    #[test]
    fn cached_values_and_gradients_are_those_of_fresh_evaluations() {
        let mut q = LinearQ::zeros(Counted::default(), 2);
        q.theta = vec![0.5, 7.0, -1.25, 3.0, 11.0, 0.1];
        let mut cache = FeatureCache::default();
        let (mut values, mut fresh) = ([0.0; 2], [0.0; 2]);
        let (mut gradient, mut expected) = (SparseFeatures::default(), SparseFeatures::default());
        for x in [0.3, -1.7, 0.3, 0.3, 2.9, -1.7] {
            ActionValues::values(&q, &[x], &mut cache, &mut values);
            q.q_values(&[x], &mut SparseFeatures::default(), &mut fresh);
            assert_eq!(values.map(f64::to_bits), fresh.map(f64::to_bits));
            for (u, expected_value) in fresh.iter().enumerate() {
                let value = ActionValues::value(&q, &[x], u, &mut cache);
                assert_eq!(value.to_bits(), expected_value.to_bits());
                q.gradient(&[x], u, &mut cache, &mut gradient);
                q.state_action_features(&[x], u, &mut expected);
                assert_eq!(gradient, expected);
            }
        }
    }

    /// Runs `agent` on 3 trials of 5 transitions between distinct states; returns the feature
    /// evaluations per distinct state visited.
    fn evaluations_per_state<A: Agent<Vec<f64>, usize>>(
        agent: &mut A,
        counter: impl Fn(&A) -> usize,
    ) -> f64 {
        let mut states = 0;
        for trial in 0..3 {
            let mut x = vec![trial as f64 + 0.5];
            states += 1;
            for k in 0..5 {
                let u = agent.act(&x);
                let next = vec![x[0] + 10.0 + k as f64];
                states += 1;
                agent.observe(&Transition {
                    state: x,
                    action: u,
                    reward: 1.0,
                    next_state: next.clone(),
                    terminated: false,
                    truncated: k == 4,
                });
                x = next;
            }
            agent.end_trial();
        }
        counter(agent) as f64 / states as f64
    }

    #[test]
    fn a_td_step_evaluates_the_features_of_each_state_once() {
        let q = || LinearQ::zeros(Counted::default(), 2);
        let evals = |q: &LinearQ<Counted>| q.features.0.load(Ordering::Relaxed);
        let mut agent = QLearning::default().agent_with(q(), 0.9, 1).unwrap();
        assert_eq!(evaluations_per_state(&mut agent, |a| evals(a.q())), 1.0);
        let mut agent = Sarsa::default().agent_with(q(), 0.9, 1).unwrap();
        assert_eq!(evaluations_per_state(&mut agent, |a| evals(a.q())), 1.0);
        let mut agent = QLambda::default().agent_with(q(), 0.9, 1).unwrap();
        assert_eq!(evaluations_per_state(&mut agent, |a| evals(a.q())), 1.0);
        let mut agent = SarsaLambda::default().agent_with(q(), 0.9, 1).unwrap();
        assert_eq!(evaluations_per_state(&mut agent, |a| evals(a.q())), 1.0);
        let mut agent = ExpectedSarsa::default().agent_with(q(), 0.9, 1).unwrap();
        assert_eq!(evaluations_per_state(&mut agent, |a| evals(a.q())), 1.0);
    }
}
