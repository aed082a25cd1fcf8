//! One observed transition of an environment.

/// The transition from `state` under `action` to `next_state` with `reward`.
///
/// `terminated` says that `next_state` is terminal: nothing is learned beyond it and its value
/// is 0. `truncated` says the episode was cut by a step limit *without* reaching a terminal state:
/// the next state still has a value and learners bootstrap from it. At most one of the two is
/// true.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition<X, U> {
    /// The state `x_k`.
    pub state: X,
    /// The action `u_k`.
    pub action: U,
    /// The reward `r_{k+1}`.
    pub reward: f64,
    /// The state `x_{k+1}`.
    pub next_state: X,
    /// `x_{k+1}` is terminal.
    pub terminated: bool,
    /// The episode was cut by the step limit at `x_{k+1}`, which is not terminal.
    pub truncated: bool,
}

impl<X, U> Transition<X, U> {
    /// Whether the episode ends with this transition (terminated or truncated).
    pub fn episode_ends(&self) -> bool {
        self.terminated || self.truncated
    }
}
