//! [`DiscreteActions`]: a system restricted to a finite set of chosen actions.

use super::{ActionList, ActionValue, Space, Step, System};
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

impl<S: System> DiscreteActions<S>
where
    S::Action: ActionValue,
{
    /// Restricts `system` to `actions`: at least one, each with finite coordinates inside the
    /// system's action box (the voltage limits of a motor, the torque limits of an arm) and
    /// none twice, since an action outside the box would be clipped by the system without a
    /// word and a repeated one only skews exploration. The error names the first bad action
    /// and the range.
    ///
    /// ```
    /// use rlcontrol::mdp::DiscreteActions;
    /// use rlcontrol::systems::{DcMotor, RobotArm};
    /// let outside = DiscreteActions::new(DcMotor::default(), vec![1e300]).unwrap_err();
    /// assert!(outside.to_string().contains("1e300 is outside [-10, 10]"), "{outside}");
    /// let twice = DiscreteActions::new(DcMotor::default(), vec![1.0, 1.0]).unwrap_err();
    /// assert!(twice.to_string().contains("1 is given twice"), "{twice}");
    /// let arm = DiscreteActions::new(RobotArm::default(), vec![[1.5, 0.0], [0.0, 2.0]]);
    /// let message = arm.unwrap_err().to_string();
    /// assert!(message.contains("(0, 2) is outside [-1.5, 1.5] × [-1, 1]"), "{message}");
    /// ```
    pub fn new(system: S, actions: Vec<S::Action>) -> crate::Result<Self> {
        use crate::validate::number_text;
        let text = |a: &S::Action| {
            let values: Vec<String> = a.coordinates().iter().map(|&v| number_text(v)).collect();
            if values.len() == 1 {
                values.concat()
            } else {
                format!("({})", values.join(", "))
            }
        };
        let list = || ActionList::of(&actions).to_string();
        if actions.is_empty() {
            return Err(crate::Error::setting(
                "actions",
                "[]",
                "at least one discrete action",
            ));
        }
        let range = match system.action_space() {
            Space::Box(b) if b.low.len() == S::Action::DIMENSION => Some(b),
            _ => None,
        };
        let range_text = |b: &crate::mdp::BoxSpace| {
            let sides: Vec<String> = b
                .low
                .iter()
                .zip(&b.high)
                .map(|(&l, &h)| format!("[{}, {}]", number_text(l), number_text(h)))
                .collect();
            sides.join(" × ")
        };
        for (j, u) in actions.iter().enumerate() {
            let c = u.coordinates();
            let problem = if c.iter().any(|v| !v.is_finite()) {
                Some(format!("{} is not a finite value", text(u)))
            } else if let Some(b) = range.as_ref().filter(|b| !b.contains(c)) {
                Some(format!(
                    "{} is outside {}, the system's action range",
                    text(u),
                    range_text(b)
                ))
            } else if actions[..j].contains(u) {
                Some(format!("{} is given twice", text(u)))
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(crate::Error::setting(
                    "actions",
                    list(),
                    &format!("distinct finite values in the action range: {problem}"),
                ));
            }
        }
        Ok(DiscreteActions { system, actions })
    }

    /// Restricts `system` to the actions of a front end's list, which must have one
    /// coordinate per input of the system (see [`DiscreteActions::new`] for the rest).
    pub fn from_list(system: S, actions: &ActionList) -> crate::Result<Self> {
        DiscreteActions::new(system, actions.to_values()?)
    }

    /// The chosen actions as a front end's list.
    pub fn action_list(&self) -> ActionList {
        ActionList::of(&self.actions)
    }
}

impl<S: System> DiscreteActions<S> {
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

    forward_to_inner!();
}
