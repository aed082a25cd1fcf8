//! [`DiscreteActions`]: a system restricted to a finite set of chosen actions.

use super::{Space, Step, System};
use crate::random::Rng;

/// `system` with its action set replaced by the finite list `actions` (action `j` applies
/// `actions[j]`), e.g. a DC motor driven by the voltages `{−10, 0, 10}`. Planners and learners
/// that need a finite action set take this wrapper.
///
/// ```
/// use rlcontrol::mdp::{DiscreteActions, System};
/// use rlcontrol::systems::DcMotor;
/// let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0]).unwrap();
/// let x0 = motor.test_state();
/// let step = motor.step(&x0, &2, &mut rlcontrol::random::seeded(0));
/// assert!(step.next_state[1] > 0.0); // +10 V accelerates the shaft
/// ```
#[derive(Debug, Clone)]
pub struct DiscreteActions<S: System> {
    system: S,
    actions: Vec<S::Action>,
}

impl<S: System> DiscreteActions<S> {
    /// Restricts `system` to `actions`; the list must not be empty.
    pub fn new(system: S, actions: Vec<S::Action>) -> crate::Result<Self> {
        if actions.is_empty() {
            return Err(crate::Error::setting(
                "actions",
                "[]",
                "at least one discrete action",
            ));
        }
        Ok(DiscreteActions { system, actions })
    }

    /// The wrapped system.
    pub fn inner(&self) -> &S {
        &self.system
    }

    /// The chosen actions, in index order.
    pub fn actions(&self) -> &[S::Action] {
        &self.actions
    }
}

impl<S: System> System for DiscreteActions<S> {
    type State = S::State;
    type Action = usize;

    fn state_space(&self) -> Space {
        self.system.state_space()
    }

    fn action_space(&self) -> Space {
        Space::Discrete {
            n: self.actions.len(),
        }
    }

    fn step(&self, state: &S::State, action: &usize, rng: &mut Rng) -> Step<S::State> {
        self.system.step(state, &self.actions[*action], rng)
    }

    fn is_deterministic(&self) -> bool {
        self.system.is_deterministic()
    }

    fn is_terminal(&self, state: &S::State) -> bool {
        self.system.is_terminal(state)
    }

    fn gamma(&self) -> f64 {
        self.system.gamma()
    }

    fn initial_state(&self, rng: &mut Rng) -> S::State {
        self.system.initial_state(rng)
    }

    fn test_state(&self) -> S::State {
        self.system.test_state()
    }

    fn reward_range(&self) -> (f64, f64) {
        self.system.reward_range()
    }
}
