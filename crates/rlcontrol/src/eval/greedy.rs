//! Evaluating an approximate Q-function on a continuous-state system: the greedy policy
//! `h(x) = argmax_j Q̂(x, u_j)` (ties to the first action), its trajectory from a state and its
//! discounted return, alone or averaged over a set of initial states.

use rayon::prelude::*;

use super::{Trajectory, rollout};
use crate::approx::QApproximator;
use crate::data::VectorState;
use crate::mdp::System;
use crate::numeric::first_argmax;
use crate::random::seeded;

/// The greedy action of `q` at `x`; `scratch` and `values` (`|U|` long) are reused buffers.
pub fn greedy_action<Q: QApproximator>(
    q: &Q,
    x: &[f64],
    scratch: &mut Q::Scratch,
    values: &mut [f64],
) -> usize {
    q.q_values(x, scratch, values);
    first_argmax(values)
}

/// The trajectory of the greedy policy of `q` for `steps` steps from `x0`.
pub fn greedy_trajectory<S, Q>(
    system: &S,
    q: &Q,
    x0: S::State,
    steps: usize,
) -> Trajectory<S::State, usize>
where
    S: System<Action = usize>,
    S::State: VectorState,
    Q: QApproximator,
{
    let mut scratch = Q::Scratch::default();
    let mut values = vec![0.0; q.num_actions()];
    let mut rng = seeded(0);
    rollout(
        system,
        |x: &S::State| greedy_action(q, x.as_slice(), &mut scratch, &mut values),
        x0,
        steps,
        &mut rng,
    )
}

/// `Σ_{k<steps} γ^k r_{k+1}` of the greedy policy from `x0`.
pub fn greedy_return<S, Q>(system: &S, q: &Q, x0: S::State, steps: usize) -> f64
where
    S: System<Action = usize>,
    S::State: VectorState,
    Q: QApproximator,
{
    greedy_trajectory(system, q, x0, steps).discounted_return(system.gamma())
}

/// The mean of [`greedy_return`] over `states`, computed in parallel.
pub fn mean_greedy_return<S, Q>(system: &S, q: &Q, states: &[S::State], steps: usize) -> f64
where
    S: System<Action = usize>,
    S::State: VectorState,
    Q: QApproximator,
{
    let total: f64 = states
        .par_iter()
        .map(|x| greedy_return(system, q, x.clone(), steps))
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    total / states.len().max(1) as f64
}
