//! The [`System`] trait: a simulation model of a controlled process.

use crate::error::{Error, Result};
use crate::random::Rng;

use super::Space;

/// The result of applying one action: `x_{k+1}`, `r_{k+1}` and whether `x_{k+1}` is terminal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<X> {
    /// The next state `x_{k+1}`.
    pub next_state: X,
    /// The reward `r_{k+1}` of the transition.
    pub reward: f64,
    /// Whether `x_{k+1}` is terminal.
    pub terminated: bool,
}

/// A controlled process `x_{k+1} = f(x_k, u_k)` (or drawn from `f̃(x_k, u_k, ·)`) with reward
/// `r_{k+1} = ρ(x_k, u_k)` (or `ρ̃(x_k, u_k, x_{k+1})`).
///
/// Systems are the *model* for dynamic programming and the *simulator* for reinforcement
/// learning. States and actions are plain values (`usize` indices for finite systems, fixed-size
/// arrays or `f64` for continuous ones), so simulating a step allocates nothing.
///
/// Deterministic systems ignore the generator passed to [`System::step`] and say so through
/// [`System::is_deterministic`]; model-based planners such as optimistic planning require it.
pub trait System: Send + Sync {
    /// The state type.
    type State: Clone + std::fmt::Debug + Send + Sync;
    /// The action type.
    type Action: Clone + std::fmt::Debug + Send + Sync;

    /// The state space (its bounds).
    fn state_space(&self) -> Space;

    /// The action space (its bounds).
    fn action_space(&self) -> Space;

    /// Applies `action` in `state`.
    fn step(&self, state: &Self::State, action: &Self::Action, rng: &mut Rng) -> Step<Self::State>;

    /// Whether [`System::step`] ignores its generator.
    fn is_deterministic(&self) -> bool;

    /// Whether `state` is terminal (never left, every reward there 0).
    fn is_terminal(&self, state: &Self::State) -> bool {
        let _ = state;
        false
    }

    /// The system's default discount factor `γ`.
    fn gamma(&self) -> f64;

    /// A state drawn from the default initial-state distribution.
    fn initial_state(&self, rng: &mut Rng) -> Self::State;

    /// The standard test state of the literature (e.g. `[−π, 0]` for the DC motor).
    fn test_state(&self) -> Self::State;

    /// Bounds `(min, max)` of the reward; `max(|min|, |max|)` is `‖ρ‖∞`.
    fn reward_range(&self) -> (f64, f64);
}

/// The bounds `(low, high)` of a system's box-shaped state space; an error for a discrete one.
pub fn state_box<S: System>(system: &S) -> Result<(Vec<f64>, Vec<f64>)> {
    match system.state_space() {
        Space::Box(b) => Ok((b.low, b.high)),
        Space::Discrete { .. } => Err(Error::Unsupported(
            "the approximate methods need a continuous (box) state space".into(),
        )),
    }
}

/// The number of discrete actions of a system; an error for a continuous action space.
pub fn action_count<S: System>(system: &S) -> Result<usize> {
    match system.action_space() {
        Space::Discrete { n } if n > 0 => Ok(n),
        _ => Err(Error::Unsupported(
            "the batch methods need a finite action set (wrap the system in DiscreteActions)"
                .into(),
        )),
    }
}
