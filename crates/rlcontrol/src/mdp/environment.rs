//! [`Environment`]: the online interface of a [`System`], with episodes and a step limit.

use super::{System, Transition};
use crate::random::{Rng, seeded};

/// A [`System`] run online: `reset` starts an episode from the initial-state distribution,
/// `step` applies an action and reports a [`Transition`].
///
/// The episode *terminates* when a terminal state is reached and is *truncated* when
/// `max_steps` steps have been taken without reaching one; a truncated transition keeps
/// `terminated = false`, so learners bootstrap from its next state. The environment owns its
/// seeded generator: the same seed gives the same episodes.
///
/// ```
/// use rlcontrol::mdp::Environment;
/// use rlcontrol::systems::cleaning_robot;
/// let mut env = Environment::new(cleaning_robot(), 100, 1);
/// env.reset_to(4);
/// let t = env.step(1); // right from 4 reaches the terminal state 5 with reward 5
/// assert_eq!((t.next_state, t.reward, t.terminated, t.truncated), (5, 5.0, true, false));
/// ```
#[derive(Debug, Clone)]
pub struct Environment<S: System> {
    system: S,
    max_steps: usize,
    rng: Rng,
    state: Option<S::State>,
    steps: usize,
}

impl<S: System> Environment<S> {
    /// Wraps `system` with episodes of at most `max_steps` steps and a generator seeded by `seed`.
    pub fn new(system: S, max_steps: usize, seed: u64) -> Self {
        Environment {
            system,
            max_steps,
            rng: seeded(seed),
            state: None,
            steps: 0,
        }
    }

    /// The wrapped system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The step limit of an episode.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Steps taken in the current episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The current state, `None` before the first reset.
    pub fn state(&self) -> Option<&S::State> {
        self.state.as_ref()
    }

    /// Starts an episode in a state drawn from the system's initial-state distribution.
    pub fn reset(&mut self) -> S::State {
        let state = self.system.initial_state(&mut self.rng);
        self.reset_to(state.clone());
        state
    }

    /// Starts an episode in `state`.
    pub fn reset_to(&mut self, state: S::State) {
        self.state = Some(state);
        self.steps = 0;
    }

    /// Applies `action` in the current state.
    ///
    /// Calling `step` before `reset`, or after the episode ended, starts a new episode first
    /// (from the initial-state distribution); the returned transition never crosses a reset.
    pub fn step(&mut self, action: S::Action) -> Transition<S::State, S::Action> {
        let state = match self.state.take() {
            Some(state) if self.steps < self.max_steps && !self.system.is_terminal(&state) => state,
            _ => {
                let state = self.system.initial_state(&mut self.rng);
                self.steps = 0;
                state
            }
        };
        let outcome = self.system.step(&state, &action, &mut self.rng);
        self.steps += 1;
        let terminated = outcome.terminated;
        let truncated = !terminated && self.steps >= self.max_steps;
        self.state = Some(outcome.next_state.clone());
        Transition {
            state,
            action,
            reward: outcome.reward,
            next_state: outcome.next_state,
            terminated,
            truncated,
        }
    }

    /// The environment's generator (for policies that explore with the same stream).
    pub fn rng(&mut self) -> &mut Rng {
        &mut self.rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::cleaning_robot;

    #[test]
    fn truncation_is_not_termination() {
        let mut env = Environment::new(cleaning_robot(), 3, 0);
        env.reset_to(2);
        // Left, right, left: stays inside {1, 2, 3} and is cut after 3 steps.
        let moves = [0, 1, 0].map(|u| env.step(u));
        assert!(moves[..2].iter().all(|t| !t.episode_ends()));
        assert!(moves[2].truncated && !moves[2].terminated);
        assert_eq!(moves[2].next_state, 1);
    }

    #[test]
    fn never_steps_from_a_terminal_state() {
        let mut env = Environment::new(cleaning_robot(), 10, 0);
        env.reset_to(1);
        assert!(env.step(0).terminated);
        let t = env.step(0);
        assert!((1..=4).contains(&t.state), "restarted in {}", t.state);
    }
}
