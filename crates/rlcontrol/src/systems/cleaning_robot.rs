//! The cleaning robot of the literature, deterministic and stochastic.
//!
//! States `X = {0, …, 5}`, actions `U = {−1, +1}` (left, right, in this order); 0 and 5 are
//! terminal. Deterministic: `f(x,u) = x+u` for `1 ≤ x ≤ 4`; `ρ(x,u) = 5` for `x=4, u=+1`, `1`
//! for `x=1, u=−1`, 0 otherwise. Stochastic: the intended move succeeds with probability 0.8,
//! the robot stays with 0.15 and moves the opposite way with 0.05; `ρ̃(x,u,x') = 5` on reaching
//! 5 and `1` on reaching 0. Both use `γ = 0.5`; episodes start uniformly in `{1, …, 4}`, and the
//! test state is 2.

use crate::error::Result;
use crate::mdp::{ActionLabel, FiniteMdp, FiniteMdpBuilder};

/// Default discount factor of the cleaning robot.
pub const CLEANING_ROBOT_GAMMA: f64 = 0.5;

/// The deterministic cleaning robot with `γ = 0.5`.
///
/// ```
/// let robot = rlcontrol::systems::cleaning_robot();
/// assert_eq!(robot.num_states(), 6);
/// assert_eq!(robot.expected_reward(4, 1), 5.0);
/// ```
pub fn cleaning_robot() -> FiniteMdp {
    let mut b = FiniteMdpBuilder::new(6, 2);
    for x in 0..6 {
        for (u, direction) in [(0usize, -1i64), (1, 1)] {
            if x == 0 || x == 5 {
                b.transition(x, u, x, 1.0, 0.0);
            } else {
                let next = (x as i64 + direction) as usize;
                let reward = match (x, direction) {
                    (4, 1) => 5.0,
                    (1, -1) => 1.0,
                    _ => 0.0,
                };
                b.transition(x, u, next, 1.0, reward);
            }
        }
    }
    finish(b, CLEANING_ROBOT_GAMMA).expect("the cleaning robot is a valid model")
}

/// The stochastic cleaning robot with the literature's probabilities (0.8, 0.15, 0.05), `γ = 0.5`.
pub fn stochastic_cleaning_robot() -> FiniteMdp {
    stochastic_cleaning_robot_with(0.8, 0.15, CLEANING_ROBOT_GAMMA)
        .expect("the stochastic cleaning robot is a valid model")
}

/// The stochastic cleaning robot where the intended move succeeds with probability `success`,
/// the robot stays with `stay` and moves the opposite way with `1 − success − stay`.
pub fn stochastic_cleaning_robot_with(success: f64, stay: f64, gamma: f64) -> Result<FiniteMdp> {
    let opposite = 1.0 - success - stay;
    for (name, value) in [
        ("success", success),
        ("stay", stay),
        ("1 - success - stay", opposite),
    ] {
        crate::validate::unit_interval(name, value)?;
    }
    let reward = |x: usize, next: usize| match next {
        5 if x != 5 => 5.0,
        0 if x != 0 => 1.0,
        _ => 0.0,
    };
    let mut b = FiniteMdpBuilder::new(6, 2);
    for x in 0..6 {
        for (u, direction) in [(0usize, -1i64), (1, 1)] {
            if x == 0 || x == 5 {
                b.transition(x, u, x, 1.0, 0.0);
                continue;
            }
            let intended = (x as i64 + direction) as usize;
            let reverse = (x as i64 - direction) as usize;
            for (next, p) in [(intended, success), (x, stay), (reverse, opposite)] {
                b.transition(x, u, next, p, reward(x, next));
            }
        }
    }
    finish(b, gamma)
}

fn finish(b: FiniteMdpBuilder, gamma: f64) -> Result<FiniteMdp> {
    b.build(gamma)?
        .with_terminal_states(&[0, 5])?
        .with_test_state(2)?
        .with_action_labels(vec![ActionLabel::Value(-1.0), ActionLabel::Value(1.0)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_transitions_follow_the_definition() {
        let robot = cleaning_robot();
        assert!(robot.is_deterministic());
        assert_eq!(robot.row(3, 0).next, &[2]);
        assert_eq!(robot.row(3, 1).next, &[4]);
        assert_eq!(robot.expected_reward(1, 0), 1.0);
        assert_eq!(robot.expected_reward(1, 1), 0.0);
        assert_eq!(
            robot.terminal_states(),
            &[true, false, false, false, false, true]
        );
        assert_eq!(robot.initial_states(), &[1, 2, 3, 4]);
    }

    #[test]
    fn stochastic_rewards_depend_on_the_state_reached() {
        let robot = stochastic_cleaning_robot();
        assert!(!robot.is_deterministic());
        // From 4 going left, the opposite move (0.05) reaches 5 and earns 5.
        assert!((robot.expected_reward(4, 0) - 0.25).abs() < 1e-15);
        // From 1 going right, the opposite move reaches 0 and earns 1.
        assert!((robot.expected_reward(1, 1) - 0.05).abs() < 1e-15);
        assert!(stochastic_cleaning_robot_with(0.9, 0.2, 0.5).is_err());
    }
}
