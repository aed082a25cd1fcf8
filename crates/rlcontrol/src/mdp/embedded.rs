//! [`Embedded`]: a finite MDP seen as a one-dimensional continuous system, so that the
//! approximate methods can be checked against the tabular ones (with one-hot features they
//! must coincide).

use super::{BoxSpace, FiniteMdp, Space, Step, System};
use crate::random::Rng;

/// The finite MDP with state `[x]`, `x ∈ {0, …, |X|−1}` as a real number; steps, rewards,
/// terminal states, γ and the initial distribution are those of the MDP.
///
/// ```
/// use rlcontrol::mdp::{Embedded, System};
/// let robot = Embedded(rlcontrol::systems::cleaning_robot());
/// let step = robot.step(&[4.0], &1, &mut rlcontrol::random::seeded(0));
/// assert_eq!((step.next_state, step.reward, step.terminated), ([5.0], 5.0, true));
/// ```
#[derive(Debug, Clone)]
pub struct Embedded(pub FiniteMdp);

impl Embedded {
    fn index(&self, x: &[f64; 1]) -> usize {
        (x[0].round().max(0.0) as usize).min(self.0.num_states() - 1)
    }
}

impl System for Embedded {
    type State = [f64; 1];
    type Action = usize;

    fn state_space(&self) -> Space {
        Space::Box(BoxSpace::new(
            vec![0.0],
            vec![(self.0.num_states() - 1) as f64],
        ))
    }

    fn action_space(&self) -> Space {
        self.0.action_space()
    }

    fn step(&self, x: &[f64; 1], u: &usize, rng: &mut Rng) -> Step<[f64; 1]> {
        let step = self.0.step(&self.index(x), u, rng);
        Step {
            next_state: [step.next_state as f64],
            reward: step.reward,
            terminated: step.terminated,
        }
    }

    fn is_deterministic(&self) -> bool {
        self.0.is_deterministic()
    }

    fn is_terminal(&self, x: &[f64; 1]) -> bool {
        self.0.terminal_states()[self.index(x)]
    }

    fn gamma(&self) -> f64 {
        self.0.gamma()
    }

    fn initial_state(&self, rng: &mut Rng) -> [f64; 1] {
        [self.0.initial_state(rng) as f64]
    }

    fn test_state(&self) -> [f64; 1] {
        [self.0.test_state() as f64]
    }

    fn reward_range(&self) -> (f64, f64) {
        self.0.reward_range()
    }
}
