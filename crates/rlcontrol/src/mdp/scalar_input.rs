//! [`ScalarInput`]: a one-input system seen with `f64` actions, for the methods that act with
//! a real number (actor-critic's Gaussian exploration around `ĥ(x)`).

use super::{ActionValue, Space, Step, System};
use crate::random::Rng;

/// `system`, whose action type has one coordinate, with `f64` actions: action `u` applies
/// the system's action of coordinate `u`.
///
/// ```
/// use rlcontrol::mdp::{ScalarInput, System};
/// use rlcontrol::systems::{DcMotor, RobotArm};
/// let motor = ScalarInput::new(DcMotor::default()).unwrap();
/// let x0 = motor.test_state();
/// assert!(motor.step(&x0, &10.0, &mut rlcontrol::random::seeded(0)).next_state[1] > 0.0);
/// let arm = ScalarInput::new(RobotArm::default()).unwrap_err().to_string();
/// assert!(arm.contains("one input; this system has 2"), "{arm}");
/// ```
#[derive(Debug, Clone)]
pub struct ScalarInput<S: System> {
    system: S,
}

impl<S: System> ScalarInput<S>
where
    S::Action: ActionValue,
{
    /// `system` with `f64` actions; an error when its actions have more than one coordinate.
    pub fn new(system: S) -> crate::Result<Self> {
        let inputs = S::Action::DIMENSION;
        if inputs != 1 {
            return Err(crate::Error::Unsupported(format!(
                "this method acts with one input; this system has {inputs} (use a Q-based \
                 learner over discrete actions)"
            )));
        }
        Ok(ScalarInput { system })
    }

    /// The wrapped system.
    pub fn inner(&self) -> &S {
        &self.system
    }
}

impl<S: System> System for ScalarInput<S>
where
    S::Action: ActionValue,
{
    type State = S::State;
    type Action = f64;

    fn state_space(&self) -> Space {
        self.system.state_space()
    }

    fn action_space(&self) -> Space {
        self.system.action_space()
    }

    fn step(&self, state: &S::State, action: &f64, rng: &mut Rng) -> Step<S::State> {
        self.system
            .step(state, &S::Action::from_scalar(*action), rng)
    }

    forward_to_inner!();
}
