//! The forest-management problem of MDPToolbox (`mdptoolbox.example.forest`).
//!
//! States `0 … S−1` are the age classes of a forest; action 0 `wait`, action 1 `cut`. Each
//! year a fire burns the forest with probability `p` (back to state 0). Waiting: with
//! probability `p` to 0, otherwise one class older (the oldest class stays). Cutting: back to 0
//! with probability 1. Rewards depend on the state and action only: waiting in the oldest state
//! earns `r1`, cutting earns 1 in states `1 … S−2` and `r2` in the oldest state, 0 otherwise.

use crate::error::{Error, Result};
use crate::mdp::{ActionLabel, FiniteMdp, TransitionTable};

/// Default parameters, as in MDPToolbox: `S = 3`, `r1 = 4`, `r2 = 2`, `p = 0.1`; `γ = 0.9`.
pub const FOREST_DEFAULTS: (usize, f64, f64, f64, f64) = (3, 4.0, 2.0, 0.1, 0.9);

/// The forest MDP with `states` age classes.
///
/// ```
/// let forest = rlcontrol::systems::forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
/// assert_eq!(forest.expected_reward(2, 0), 4.0);
/// assert_eq!(forest.expected_reward(2, 1), 2.0);
/// ```
pub fn forest(states: usize, r1: f64, r2: f64, p: f64, gamma: f64) -> Result<FiniteMdp> {
    if states < 2 {
        return Err(Error::setting("states", states, "at least 2"));
    }
    crate::validate::unit_interval("p", p)?;
    crate::validate::finite("r1", r1)?;
    crate::validate::finite("r2", r2)?;
    TransitionTable::ensure_fits("states", states, states, 2, states.saturating_mul(3))?;
    let last = states - 1;
    let mut table = TransitionTable {
        states,
        actions: 2,
        row_start: Vec::with_capacity(2 * states + 1),
        next: Vec::with_capacity(3 * states),
        probability: Vec::with_capacity(3 * states),
        reward: Vec::with_capacity(3 * states),
    };
    let push = |table: &mut TransitionTable, next: usize, probability: f64, reward: f64| {
        table.next.push(next as u32);
        table.probability.push(probability);
        table.reward.push(reward);
    };
    for x in 0..states {
        let wait_reward = if x == last { r1 } else { 0.0 };
        let cut_reward = match x {
            0 => 0.0,
            x if x == last => r2,
            _ => 1.0,
        };
        table.row_start.push(table.next.len());
        push(&mut table, 0, p, wait_reward);
        push(&mut table, (x + 1).min(last), 1.0 - p, wait_reward);
        table.row_start.push(table.next.len());
        push(&mut table, 0, 1.0, cut_reward);
    }
    table.row_start.push(table.next.len());
    FiniteMdp::new(table, gamma)?.with_action_labels(vec![
        ActionLabel::Name("wait".into()),
        ActionLabel::Name("cut".into()),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_match_mdptoolbox() {
        let f = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        assert_eq!(f.row(0, 0).next, &[0, 1]);
        assert_eq!(f.row(2, 0).next, &[0, 2]);
        assert_eq!(f.row(2, 0).probability, &[0.1, 0.9]);
        assert_eq!(f.row(1, 1).next, &[0]);
        assert_eq!(f.expected_reward(1, 1), 1.0);
        assert_eq!(f.expected_reward(0, 1), 0.0);
        assert!(forest(1, 4.0, 2.0, 0.1, 0.9).is_err());
        assert!(forest(3, 4.0, 2.0, 1.5, 0.9).is_err());
    }
}
