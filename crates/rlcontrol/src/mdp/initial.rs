//! [`InitialStates`]: where an episode starts — the system's own initial-state distribution,
//! or a uniform draw from a list of states (the test state, an evaluation set).

use rand::RngExt;

use super::System;
use crate::error::{Error, Result};
use crate::random::Rng;

/// The distribution an episode's first state is drawn from.
///
/// ```
/// use rlcontrol::mdp::InitialStates;
/// use rlcontrol::systems::DcMotor;
/// let motor = DcMotor::default();
/// let mut rng = rlcontrol::random::seeded(1);
/// let test = InitialStates::uniform(vec![[-std::f64::consts::PI, 0.0]]).unwrap();
/// assert_eq!(test.draw(&motor, &mut rng), [-std::f64::consts::PI, 0.0]);
/// let box_draw = InitialStates::SystemDefault.draw(&motor, &mut rng); // uniform over the box
/// assert!(box_draw[0].abs() <= std::f64::consts::PI);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum InitialStates<X> {
    /// [`System::initial_state`]: the system's default distribution (uniform over the DC
    /// motor's state box, the pendulum hanging down, a finite MDP's initial states).
    SystemDefault,
    /// Uniform over a non-empty list of states (one state: always that state). A draw uses one
    /// number of the generator when the list has more than one state, none otherwise.
    Uniform(Vec<X>),
}

impl<X: Clone> InitialStates<X> {
    /// Uniform over `states`; an error for an empty list.
    pub fn uniform(states: Vec<X>) -> Result<Self> {
        if states.is_empty() {
            return Err(Error::setting("initial states", "[]", "at least one state"));
        }
        Ok(InitialStates::Uniform(states))
    }

    /// A first state for `system`, drawn with `rng`.
    pub fn draw<S: System<State = X>>(&self, system: &S, rng: &mut Rng) -> X {
        match self {
            // An empty list (only possible by building the variant directly) falls back to
            // the system's distribution instead of panicking.
            InitialStates::SystemDefault => system.initial_state(rng),
            InitialStates::Uniform(states) if states.is_empty() => system.initial_state(rng),
            InitialStates::Uniform(states) if states.len() == 1 => states[0].clone(),
            InitialStates::Uniform(states) => states[rng.random_range(0..states.len())].clone(),
        }
    }
}
