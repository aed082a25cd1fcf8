//! [`AnyVectorEnvironment`]: a [`VectorEnvironment`] of any built-in system — a finite MDP,
//! or one of the continuous systems of [`ContinuousSystem`] with its own continuous action or
//! with discrete action values ([`DiscreteActions`]) — as one type, built from a
//! [`BuiltSystem`] and [`VectorOptions`], and the macros that run generic code on the copies
//! it holds: [`with_any_vector_environment!`](crate::with_any_vector_environment) (the
//! continuous-state copies, the finite ones apart) and
//! [`with_vector_environment_actions!`](crate::with_vector_environment_actions) (by kind of
//! action). It is the engine of the Python package's `VectorEnvironment` class, whose
//! Gymnasium environments it steps.
//!
//! As in [`with_continuous_system!`](crate::with_continuous_system), each system keeps its
//! own state and action types, so code written once, generic over `S: System`, is expanded
//! once per variant.

use super::{
    Acrobot, BuiltSystem, CarOnHill, CartPole, ContinuousPreset, ContinuousSystem, DcMotor,
    DoubleIntegrator, InitialChoice, MountainCar, Pendulum, RobotArm,
};
use crate::error::{Error, Result};
use crate::mdp::{ActionList, DiscreteActions, FiniteMdp, Space, System, VectorEnvironment};

/// The copies of a vector of environments, by kind of system and of action: a finite MDP, or
/// each continuous system with its continuous action (the plain variant) or with a list of
/// discrete action values (the `…Discrete` variant, action `j` applying value `j`).
#[derive(Debug, Clone)]
pub enum AnyVectorEnvironment {
    /// Copies of a finite MDP (states and actions are indices).
    Finite(VectorEnvironment<FiniteMdp>),
    /// Copies of the DC motor (`dc-motor`), the voltage as action.
    DcMotor(VectorEnvironment<DcMotor>),
    /// Copies of the DC motor with discrete voltages.
    DcMotorDiscrete(VectorEnvironment<DiscreteActions<DcMotor>>),
    /// Copies of the pendulum swing-up (`pendulum`), the voltage as action.
    Pendulum(VectorEnvironment<Pendulum>),
    /// Copies of the pendulum swing-up with discrete voltages.
    PendulumDiscrete(VectorEnvironment<DiscreteActions<Pendulum>>),
    /// Copies of the car on the hill (`car-on-hill`), the force as action.
    CarOnHill(VectorEnvironment<CarOnHill>),
    /// Copies of the car on the hill with discrete forces.
    CarOnHillDiscrete(VectorEnvironment<DiscreteActions<CarOnHill>>),
    /// Copies of Gymnasium's mountain car (`mountain-car`), the force as action.
    MountainCar(VectorEnvironment<MountainCar>),
    /// Copies of Gymnasium's mountain car with discrete forces.
    MountainCarDiscrete(VectorEnvironment<DiscreteActions<MountainCar>>),
    /// Copies of Gymnasium's cart-pole (`cart-pole`), the force as action.
    CartPole(VectorEnvironment<CartPole>),
    /// Copies of Gymnasium's cart-pole with discrete forces.
    CartPoleDiscrete(VectorEnvironment<DiscreteActions<CartPole>>),
    /// Copies of Gymnasium's acrobot (`acrobot`), the torque as action.
    Acrobot(VectorEnvironment<Acrobot>),
    /// Copies of Gymnasium's acrobot with discrete torques.
    AcrobotDiscrete(VectorEnvironment<DiscreteActions<Acrobot>>),
    /// Copies of the double integrator (`double-integrator`), the force as action.
    DoubleIntegrator(VectorEnvironment<DoubleIntegrator>),
    /// Copies of the double integrator with discrete forces.
    DoubleIntegratorDiscrete(VectorEnvironment<DiscreteActions<DoubleIntegrator>>),
    /// Copies of the two-link robot arm (`robot-arm`), its two torques as action.
    RobotArm(VectorEnvironment<RobotArm>),
    /// Copies of the two-link robot arm with discrete torque pairs.
    RobotArmDiscrete(VectorEnvironment<DiscreteActions<RobotArm>>),
}

/// Evaluates `$body` with `$v` bound to the [`VectorEnvironment`](crate::mdp::VectorEnvironment)
/// of any continuous-state variant of an
/// [`AnyVectorEnvironment`](crate::systems::AnyVectorEnvironment) (or of a reference to one),
/// whose states are coordinates (`S::State:` [`VectorState`](crate::data::VectorState)), and
/// `$finite` with `$f` bound to the copies of a finite MDP. The body is compiled once per
/// variant, so it may be generic code over `S: System`.
///
/// ```
/// use rlcontrol::systems::{AnyVectorEnvironment, VectorOptions, build_system};
/// use rlcontrol::with_any_vector_environment;
///
/// let built = build_system("pendulum").unwrap();
/// let options = VectorOptions { num_envs: 3, ..VectorOptions::default() };
/// let copies = AnyVectorEnvironment::new(built, &options).unwrap();
/// let dimension = with_any_vector_environment!(&copies,
///     v => v.states()[0].len(),
///     _f => 1);
/// assert_eq!(dimension, 2);
/// ```
#[macro_export]
macro_rules! with_any_vector_environment {
    ($value:expr, $v:ident => $body:expr, $f:ident => $finite:expr) => {
        match $value {
            $crate::systems::AnyVectorEnvironment::Finite($f) => $finite,
            $crate::systems::AnyVectorEnvironment::DcMotor($v) => $body,
            $crate::systems::AnyVectorEnvironment::DcMotorDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::Pendulum($v) => $body,
            $crate::systems::AnyVectorEnvironment::PendulumDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::CarOnHill($v) => $body,
            $crate::systems::AnyVectorEnvironment::CarOnHillDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::MountainCar($v) => $body,
            $crate::systems::AnyVectorEnvironment::MountainCarDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::CartPole($v) => $body,
            $crate::systems::AnyVectorEnvironment::CartPoleDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::Acrobot($v) => $body,
            $crate::systems::AnyVectorEnvironment::AcrobotDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::DoubleIntegrator($v) => $body,
            $crate::systems::AnyVectorEnvironment::DoubleIntegratorDiscrete($v) => $body,
            $crate::systems::AnyVectorEnvironment::RobotArm($v) => $body,
            $crate::systems::AnyVectorEnvironment::RobotArmDiscrete($v) => $body,
        }
    };
}

/// Evaluates one of three bodies by the kind of action of an
/// [`AnyVectorEnvironment`](crate::systems::AnyVectorEnvironment) (or of a reference to one):
/// `$finite` with `$f` bound to the copies of a finite MDP; `$discrete` with `$d` bound to
/// the copies of a continuous system with discrete action values
/// ([`DiscreteActions`](crate::mdp::DiscreteActions), action `usize`); `$continuous` with `$c`
/// bound to the copies of a continuous system with its own action (`S::Action:`
/// [`ActionValue`](crate::mdp::ActionValue): a voltage `f64`, the arm's torques `[f64; 2]`).
/// Each body is compiled once per variant of its kind.
///
/// ```
/// use rlcontrol::mdp::{ActionValue, System, VectorEnvironment};
/// use rlcontrol::systems::{AnyVectorEnvironment, VectorOptions, build_system};
/// use rlcontrol::with_vector_environment_actions;
///
/// /// Coordinates of a continuous action.
/// fn inputs<S: System>(_: &VectorEnvironment<S>) -> usize
/// where
///     S::Action: ActionValue,
/// {
///     S::Action::DIMENSION
/// }
/// let built = build_system("robot-arm").unwrap();
/// let arm = AnyVectorEnvironment::new(built, &VectorOptions::default()).unwrap();
/// let inputs = with_vector_environment_actions!(&arm,
///     finite _f => 1,
///     discrete _d => 1,
///     continuous c => inputs(c));
/// assert_eq!(inputs, 2); // the two torques
/// ```
#[macro_export]
macro_rules! with_vector_environment_actions {
    ($value:expr,
     finite $f:ident => $finite:expr,
     discrete $d:ident => $discrete:expr,
     continuous $c:ident => $continuous:expr $(,)?) => {
        match $value {
            $crate::systems::AnyVectorEnvironment::Finite($f) => $finite,
            $crate::systems::AnyVectorEnvironment::DcMotorDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::PendulumDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::CarOnHillDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::MountainCarDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::CartPoleDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::AcrobotDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::DoubleIntegratorDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::RobotArmDiscrete($d) => $discrete,
            $crate::systems::AnyVectorEnvironment::DcMotor($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::Pendulum($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::CarOnHill($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::MountainCar($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::CartPole($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::Acrobot($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::DoubleIntegrator($c) => $continuous,
            $crate::systems::AnyVectorEnvironment::RobotArm($c) => $continuous,
        }
    };
}

/// What a vector of environments is built with, besides its system: the keywords of the
/// Python package's `VectorEnvironment(system, num_envs=1, max_steps=None,
/// discrete_actions=False, actions=None, initial="default", seed=0)`, whose defaults
/// [`VectorOptions::default`] has.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorOptions {
    /// Number of copies `N` (at least 1).
    pub num_envs: usize,
    /// The step limit of an episode (at least 1); `None` for none (Gymnasium's time limit, if
    /// any, truncates).
    pub max_steps: Option<usize>,
    /// Whether a continuous system takes the discrete action values (action `j` applies
    /// value `j`) instead of its own continuous action; refused for a finite MDP.
    pub discrete_actions: bool,
    /// The discrete action values of a continuous system (voltages, the arm's torque pairs);
    /// `None` for its preset's ([`ContinuousPreset::actions`]); refused for a finite MDP.
    pub actions: Option<ActionList>,
    /// How first states are chosen.
    pub initial: InitialChoice,
    /// The seed: copy `i`'s generator is seeded by `seed + i`.
    pub seed: u64,
}

impl Default for VectorOptions {
    /// One copy, no step limit, the continuous action, the system's own first states, seed 0.
    fn default() -> Self {
        VectorOptions {
            num_envs: 1,
            max_steps: None,
            discrete_actions: false,
            actions: None,
            initial: InitialChoice::Default,
            seed: 0,
        }
    }
}

impl VectorOptions {
    /// The discrete action values of a system whose preset is `preset` (`None` for a finite
    /// MDP): the given [`VectorOptions::actions`], else the preset's; none for a finite MDP,
    /// for which giving some is an [`Error::Unsupported`].
    pub fn action_values(&self, preset: Option<&ContinuousPreset>) -> Result<ActionList> {
        match (preset, &self.actions) {
            (None, Some(_)) => Err(Error::Unsupported(
                "actions applies to continuous systems (a finite system's actions are its own)"
                    .into(),
            )),
            (None, None) => Ok(ActionList::default()),
            (Some(_), Some(values)) => Ok(values.clone()),
            (Some(preset), None) => Ok(preset.actions.clone()),
        }
    }
}

/// The copies of one continuous system, with its own action or with discrete action values.
enum Copies<S: System> {
    Plain(VectorEnvironment<S>),
    Discrete(VectorEnvironment<DiscreteActions<S>>),
}

/// The copies of the continuous `system` that `options` asks for, `values` the discrete
/// action values.
fn continuous_copies<S: System>(
    system: S,
    options: &VectorOptions,
    preset: Option<&ContinuousPreset>,
    values: &ActionList,
) -> Result<Copies<S>>
where
    S::State: crate::data::VectorState,
    S::Action: crate::mdp::ActionValue,
{
    VectorEnvironment::<S>::ensure_fits("num_envs", options.num_envs)?;
    let limit = options.max_steps.unwrap_or(usize::MAX);
    let start = options.initial.continuous_states(&system, preset)?;
    let (n, seed) = (options.num_envs, options.seed);
    if !options.discrete_actions {
        return Ok(Copies::Plain(VectorEnvironment::new(
            system, n, limit, start, seed,
        )?));
    }
    if values.is_empty() {
        return Err(Error::Format(
            "actions is empty; give at least one action value".into(),
        ));
    }
    let system = DiscreteActions::from_list(system, values)?;
    Ok(Copies::Discrete(VectorEnvironment::new(
        system, n, limit, start, seed,
    )?))
}

impl AnyVectorEnvironment {
    /// The copies of `built` that `options` asks for, every copy reset.
    ///
    /// The errors, in this order, worded as the Python package reports them: `num_envs = 0`
    /// and `max_steps = Some(0)` ([`Error::Format`]); more copies than the memory holds
    /// ([`Error::TooLarge`] naming `num_envs`); action values for a finite MDP and
    /// `discrete_actions` on one ([`Error::Unsupported`]); the first states of
    /// [`InitialChoice::continuous_states`] and [`InitialChoice::finite_states`]; an empty
    /// list of values with `discrete_actions` ([`Error::Format`]) and the values
    /// [`DiscreteActions::from_list`] refuses.
    ///
    /// ```
    /// use rlcontrol::systems::{AnyVectorEnvironment, VectorOptions, build_system};
    /// let options = VectorOptions { num_envs: 4, discrete_actions: true, ..Default::default() };
    /// let motors = AnyVectorEnvironment::new(build_system("dc-motor").unwrap(), &options).unwrap();
    /// assert_eq!((motors.len(), motors.action_count()), (4, Some(5))); // the preset's voltages
    /// let none = VectorOptions { num_envs: 0, ..Default::default() };
    /// let error = AnyVectorEnvironment::new(build_system("forest").unwrap(), &none).unwrap_err();
    /// assert_eq!(error.to_string(), "num_envs = 0; expected at least 1");
    /// ```
    pub fn new(built: BuiltSystem, options: &VectorOptions) -> Result<Self> {
        if options.num_envs == 0 {
            return Err(Error::Format("num_envs = 0; expected at least 1".into()));
        }
        if options.max_steps == Some(0) {
            return Err(Error::Format(
                "max_steps = 0; expected at least 1 or None".into(),
            ));
        }
        let preset = built.preset();
        let values = options.action_values(preset.as_ref())?;
        let preset = preset.as_ref();
        // The plain or the discrete-action variant of a continuous system.
        macro_rules! either {
            ($system:expr, $plain:ident, $discrete:ident) => {
                match continuous_copies($system, options, preset, &values)? {
                    Copies::Plain(v) => AnyVectorEnvironment::$plain(v),
                    Copies::Discrete(v) => AnyVectorEnvironment::$discrete(v),
                }
            };
        }
        Ok(match built {
            BuiltSystem::Finite(_, mdp) => {
                if options.discrete_actions {
                    return Err(Error::Unsupported(
                        "discrete_actions applies to continuous systems (a finite system's \
                         actions are discrete already)"
                            .into(),
                    ));
                }
                VectorEnvironment::<FiniteMdp>::ensure_fits("num_envs", options.num_envs)?;
                let start = options.initial.finite_states(&mdp)?;
                let limit = options.max_steps.unwrap_or(usize::MAX);
                let copies =
                    VectorEnvironment::new(mdp, options.num_envs, limit, start, options.seed)?;
                AnyVectorEnvironment::Finite(copies)
            }
            BuiltSystem::Continuous(system) => match system {
                ContinuousSystem::DcMotor(s) => either!(s, DcMotor, DcMotorDiscrete),
                ContinuousSystem::Pendulum(s) => either!(s, Pendulum, PendulumDiscrete),
                ContinuousSystem::CarOnHill(s) => either!(s, CarOnHill, CarOnHillDiscrete),
                ContinuousSystem::MountainCar(s) => either!(s, MountainCar, MountainCarDiscrete),
                ContinuousSystem::CartPole(s) => either!(s, CartPole, CartPoleDiscrete),
                ContinuousSystem::Acrobot(s) => either!(s, Acrobot, AcrobotDiscrete),
                ContinuousSystem::DoubleIntegrator(s) => {
                    either!(s, DoubleIntegrator, DoubleIntegratorDiscrete)
                }
                ContinuousSystem::RobotArm(s) => either!(s, RobotArm, RobotArmDiscrete),
            },
        })
    }

    /// Number of copies `N`.
    pub fn len(&self) -> usize {
        with_any_vector_environment!(self, v => v.len(), f => f.len())
    }

    /// Always `false`: there is at least one copy.
    pub fn is_empty(&self) -> bool {
        with_any_vector_environment!(self, v => v.is_empty(), f => f.is_empty())
    }

    /// Whether the copies are of a finite MDP (states are indices).
    pub fn is_finite(&self) -> bool {
        matches!(self, AnyVectorEnvironment::Finite(_))
    }

    /// The copies of a finite MDP, `None` for a continuous system.
    pub fn finite(&self) -> Option<&VectorEnvironment<FiniteMdp>> {
        match self {
            AnyVectorEnvironment::Finite(f) => Some(f),
            _ => None,
        }
    }

    /// Number of discrete actions (a finite MDP's, or the discrete action values of a
    /// continuous system), `None` for a continuous action.
    pub fn action_count(&self) -> Option<usize> {
        with_vector_environment_actions!(self,
            finite f => Some(f.system().num_actions()),
            discrete d => Some(d.system().actions().len()),
            continuous _c => None)
    }

    /// The continuous system's own action space (the voltage or force range, the arm's
    /// torque box), also for copies with discrete action values; `None` for a finite MDP.
    pub fn continuous_action_space(&self) -> Option<Space> {
        with_vector_environment_actions!(self,
            finite _f => None,
            discrete d => Some(d.system().inner().action_space()),
            continuous c => Some(c.system().action_space()))
    }

    /// The state space of the system ([`System::state_space`]).
    pub fn state_space(&self) -> Space {
        with_any_vector_environment!(self, v => v.system().state_space(), f => f.system().state_space())
    }

    /// The discount factor `γ` of the system.
    pub fn gamma(&self) -> f64 {
        with_any_vector_environment!(self, v => v.system().gamma(), f => f.system().gamma())
    }

    /// The bounds `(min, max)` of a step's reward.
    pub fn reward_range(&self) -> (f64, f64) {
        with_any_vector_environment!(self,
            v => v.system().reward_range(),
            f => f.system().reward_range())
    }

    /// The reward of every copy's last step ([`VectorEnvironment::rewards`]).
    pub fn rewards(&self) -> &[f64] {
        with_any_vector_environment!(self, v => v.rewards(), f => f.rewards())
    }

    /// Whether every copy's last step terminated ([`VectorEnvironment::terminated`]).
    pub fn terminated(&self) -> &[bool] {
        with_any_vector_environment!(self, v => v.terminated(), f => f.terminated())
    }

    /// Whether every copy's last step truncated ([`VectorEnvironment::truncated`]).
    pub fn truncated(&self) -> &[bool] {
        with_any_vector_environment!(self, v => v.truncated(), f => f.truncated())
    }

    /// Reseeds copy `i`'s generator with `seed` ([`VectorEnvironment::seed_copy`]).
    pub fn seed_copy(&mut self, i: usize, seed: u64) -> Result<()> {
        with_any_vector_environment!(self, v => v.seed_copy(i, seed), f => f.seed_copy(i, seed))
    }

    /// Resets copy `i` from the copies' own first-state distribution
    /// ([`VectorEnvironment::reset_copy`]).
    pub fn reset_copy(&mut self, i: usize) -> Result<()> {
        with_any_vector_environment!(self, v => v.reset_copy(i), f => f.reset_copy(i))
    }

    /// Resets copy `i` with a first state chosen as `initial` says (instead of the copies'
    /// own choice), `preset` the system's (for [`InitialChoice::Evaluation`]); the errors of
    /// [`InitialChoice::continuous_states`] and [`InitialChoice::finite_states`], before the
    /// copy is touched, and of [`VectorEnvironment::reset_copy_from`].
    pub fn reset_copy_as(
        &mut self,
        i: usize,
        initial: InitialChoice,
        preset: Option<&ContinuousPreset>,
    ) -> Result<()> {
        with_any_vector_environment!(self,
        v => {
            let start = initial.continuous_states(v.system(), preset)?;
            v.reset_copy_from(i, &start)
        },
        f => {
            let start = initial.finite_states(f.system())?;
            f.reset_copy_from(i, &start)
        })
    }
}
