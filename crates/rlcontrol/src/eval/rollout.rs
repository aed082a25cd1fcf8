//! Simulating a policy on a system.

use crate::mdp::System;
use crate::random::Rng;

use super::discounted_return;

/// A simulated trajectory: states `x_0 … x_K`, actions and rewards `r_1 … r_K`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory<X, U> {
    /// `x_0, …, x_K` (one more than the actions).
    pub states: Vec<X>,
    /// `u_0, …, u_{K−1}`.
    pub actions: Vec<U>,
    /// `r_1, …, r_K`.
    pub rewards: Vec<f64>,
    /// Whether `x_K` is terminal.
    pub terminated: bool,
}

impl<X, U> Trajectory<X, U> {
    /// `Σ_k γ^k r_{k+1}`.
    pub fn discounted_return(&self, gamma: f64) -> f64 {
        discounted_return(&self.rewards, gamma)
    }
}

/// Applies `policy` for at most `steps` steps from `initial`, stopping at a terminal state.
///
/// ```
/// use rlcontrol::eval::rollout;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let right = |_: &usize| 1usize;
/// let t = rollout(&robot, right, 2, 10, &mut rlcontrol::random::seeded(0));
/// assert_eq!(t.states, vec![2, 3, 4, 5]);
/// assert_eq!(t.discounted_return(0.5), 1.25);
/// ```
pub fn rollout<S: System>(
    system: &S,
    mut policy: impl FnMut(&S::State) -> S::Action,
    initial: S::State,
    steps: usize,
    rng: &mut Rng,
) -> Trajectory<S::State, S::Action> {
    // Reserved for the common lengths; a trajectory that ends early (or a limit given far
    // beyond what a system needs) takes only what it visits.
    let reserve = steps.min(1 << 16);
    let mut trajectory = Trajectory {
        states: Vec::with_capacity(reserve + 1),
        actions: Vec::with_capacity(reserve),
        rewards: Vec::with_capacity(reserve),
        terminated: system.is_terminal(&initial),
    };
    let mut state = initial;
    while trajectory.actions.len() < steps && !trajectory.terminated {
        let action = policy(&state);
        let step = system.step(&state, &action, rng);
        trajectory
            .states
            .push(std::mem::replace(&mut state, step.next_state));
        trajectory.actions.push(action);
        trajectory.rewards.push(step.reward);
        trajectory.terminated = step.terminated || system.is_terminal(&state);
    }
    trajectory.states.push(state);
    trajectory
}
