//! Simulating a learned [`Policy`] on a system from a state: [`rollout_policy`] on a built-in
//! continuous system, [`rollout_policy_on`] on any system with continuous actions and
//! [`rollout_policy_discrete`] on one with discrete actions (a finite MDP seen as a
//! one-dimensional system). A greedy policy runs on the system restricted to its action values
//! (as [`greedy_trajectory`] does), an actor on the system's one input; states and actions
//! come back as coordinates.

use super::{Trajectory, greedy_trajectory, rollout};
use crate::approx::{Policy, PolicyScratch};
use crate::data::VectorState;
use crate::error::{Error, Result};
use crate::mdp::{ActionValue, DiscreteActions, ScalarInput, System, state_box};
use crate::memory::{self, Size};
use crate::random::seeded;
use crate::systems::ContinuousSystem;

/// A trajectory as coordinates: each state and each applied action a vector.
pub type PolicyTrajectory = Trajectory<Vec<f64>, Vec<f64>>;

/// The trajectory of `policy` on `system` from `initial` for at most `steps` steps
/// (stopping at a terminal state): [`rollout_policy_on`] on whichever system it holds.
///
/// Errors: a start of another dimension than the system's, or outside its state box
/// ([`Error::OutsideStateBox`]); more `steps` than a trajectory in memory can hold
/// ([`Error::TooLarge`]); a greedy policy whose action values do not fit the system,
/// an actor on a system of several inputs.
///
/// ```
/// use rlcontrol::approx::{ApproximatorSpec, FittedQ, LinearQ, Policy};
/// use rlcontrol::eval::rollout_policy;
/// use rlcontrol::mdp::ActionList;
/// use rlcontrol::systems::{ContinuousSystem, DcMotor};
/// let motor = ContinuousSystem::DcMotor(DcMotor::default());
/// let features = ApproximatorSpec::Triangular { centres: vec![3, 3] }
///     .build(&[-std::f64::consts::PI, -16.0 * std::f64::consts::PI], &[std::f64::consts::PI, 16.0 * std::f64::consts::PI])?;
/// let q = LinearQ::zeros(features, 3);
/// let h = Policy::greedy(FittedQ::Linear(q), ActionList::scalars(vec![-10.0, 0.0, 10.0]))?;
/// let t = rollout_policy(&motor, &h, &[-1.0, 0.0], 5)?;
/// assert_eq!((t.states.len(), t.actions[0].as_slice()), (6, &[-10.0][..])); // ties: the first
/// let outside = rollout_policy(&motor, &h, &[-4.0, 0.0], 5).unwrap_err();
/// assert!(outside.to_string().starts_with("the state [-4.0, 0.0] is outside the state box"));
/// # Ok::<(), rlcontrol::Error>(())
/// ```
pub fn rollout_policy(
    system: &ContinuousSystem,
    policy: &Policy,
    initial: &[f64],
    steps: usize,
) -> Result<PolicyTrajectory> {
    crate::with_continuous_system!(system, s => rollout_policy_on(s, policy, initial, steps))
}

/// The trajectory of `policy` on a system with continuous actions: a greedy policy on
/// [`DiscreteActions`] of its action values (the trajectory of [`greedy_trajectory`], its
/// indices replaced by their values), an actor through [`ScalarInput`]. Errors as
/// [`rollout_policy`].
pub fn rollout_policy_on<S>(
    system: &S,
    policy: &Policy,
    initial: &[f64],
    steps: usize,
) -> Result<PolicyTrajectory>
where
    S: System + Clone,
    S::State: VectorState,
    S::Action: ActionValue,
{
    check_start(system, initial)?;
    ensure_steps(steps, initial.len(), policy.inputs())?;
    let x0 = S::State::from_slice(initial);
    match (policy.q(), policy.action_values(), policy.actor_parts()) {
        (Some(q), Some(values), _) => {
            let discrete = DiscreteActions::from_list(system.clone(), values)?;
            let t = greedy_trajectory(&discrete, q, x0, steps);
            Ok(coordinates(t, |u| values.get(*u).to_vec()))
        }
        _ => {
            let scalar = ScalarInput::new(system.clone())?;
            let mut scratch = PolicyScratch::default();
            let mut u = [0.0];
            let t = rollout(
                &scalar,
                |x: &S::State| {
                    policy.action_into(x.as_slice(), &mut scratch, &mut u);
                    u[0]
                },
                x0,
                steps,
                &mut seeded(0),
            );
            Ok(coordinates(t, |u| vec![*u]))
        }
    }
}

/// The trajectory of a greedy `policy` on a system of discrete actions (a finite MDP as an
/// [`Embedded`](crate::mdp::Embedded) system), its action values applied by index; errors
/// for an actor, for a policy over another number of actions, and as [`rollout_policy`].
pub fn rollout_policy_discrete<S>(
    system: &S,
    policy: &Policy,
    initial: &[f64],
    steps: usize,
) -> Result<PolicyTrajectory>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    let (Some(q), Some(values)) = (policy.q(), policy.action_values()) else {
        return Err(Error::Unsupported(
            "an actor's continuous actions do not apply to a system of discrete actions".into(),
        ));
    };
    let actions = crate::mdp::action_count(system)?;
    let (low, _) = state_box(system)?;
    if values.len() != actions || policy.dimension() != low.len() {
        return Err(Error::Shape(format!(
            "a policy over {} actions of {}-dimensional states on a system of {actions} actions and {}-dimensional states",
            values.len(),
            policy.dimension(),
            low.len()
        )));
    }
    check_start(system, initial)?;
    ensure_steps(steps, initial.len(), policy.inputs())?;
    let t = greedy_trajectory(system, q, S::State::from_slice(initial), steps);
    Ok(coordinates(t, |u| values.get(*u).to_vec()))
}

/// Refuses a start of the wrong dimension ([`Error::Shape`]) or outside the system's state box
/// ([`Error::OutsideStateBox`]): what every rollout from a given state checks first (the
/// rollouts of a policy here, the closed loops of the planners in the Python package).
///
/// ```
/// use rlcontrol::eval::check_start;
/// use rlcontrol::systems::DcMotor;
/// assert!(check_start(&DcMotor::default(), &[0.5, 0.0]).is_ok());
/// let outside = check_start(&DcMotor::default(), &[100.0, 0.0]).unwrap_err();
/// assert!(matches!(outside, rlcontrol::Error::OutsideStateBox { .. }));
/// ```
pub fn check_start<S: System>(system: &S, initial: &[f64]) -> Result<()> {
    let (low, high) = state_box(system)?;
    if initial.len() != low.len() {
        return Err(Error::Shape(format!(
            "an initial state of {} coordinates for a system of {} state variables",
            initial.len(),
            low.len()
        )));
    }
    let inside = initial
        .iter()
        .zip(low.iter().zip(&high))
        .all(|(x, (l, h))| l <= x && x <= h);
    if !inside {
        return Err(Error::OutsideStateBox {
            state: format!("{initial:?}"),
            low: format!("{low:?}"),
            high: format!("{high:?}"),
        });
    }
    Ok(())
}

/// Checks that a trajectory of `steps` steps fits in memory (states of `dimension` and actions
/// of `inputs` coordinates, kept typed and as coordinate vectors), before it is run: a step
/// count too large is an error naming `steps`, not a trajectory growing until memory runs out.
fn ensure_steps(steps: usize, dimension: usize, inputs: usize) -> Result<()> {
    let coordinates = 2 * std::mem::size_of::<Vec<f64>>() + 8 * (dimension + inputs);
    let typed = 8 * (dimension + inputs) + 8;
    let need = Size::of(steps.saturating_add(1), coordinates + typed);
    memory::ensure("steps", steps, need)
}

/// The trajectory with its states and actions as coordinate vectors.
fn coordinates<X: VectorState, U>(
    t: Trajectory<X, U>,
    action: impl Fn(&U) -> Vec<f64>,
) -> PolicyTrajectory {
    Trajectory {
        states: t.states.iter().map(|x| x.as_slice().to_vec()).collect(),
        actions: t.actions.iter().map(action).collect(),
        rewards: t.rewards,
        terminated: t.terminated,
    }
}
