//! `VectorEnvironment`: `N` copies of a built-in system (or of a `FiniteMdp`) stepped together
//! by the library's [`VectorEnvironment`], the engine of the Gymnasium environments of
//! `rlcontrol.envs` (one copy, no step limit: Gymnasium's time limit truncates) and of
//! `rlcontrol.vector` (`N` copies, the step limit and next-step autoreset in Rust).
//!
//! A batch step reads the actions from a NumPy array and writes observations, rewards and
//! flags into arrays the caller allocated once, with the interpreter released. Environments
//! pickle and deep-copy with their generators, so a copy continues exactly as the original.
//!
//! | file | holds |
//! |---|---|
//! | `mod.rs` | the copies by kind of system, how first states are drawn, the class's fields |
//! | `build.rs` | building the copies from a specification or a `FiniteMdp` |
//! | `python.rs` | the class's Python methods (properties, reset, step, the model) |
//! | `stepping.rs` | actions and states read from Python; batch steps into NumPy buffers |
//! | `pickling.rs` | copies, pickles and their restoration |

mod build;
mod pickling;
mod python;
mod stepping;

use pyo3::prelude::*;
use rlcontrol::mdp::{ActionList, DiscreteActions, FiniteMdp, VectorEnvironment};
use rlcontrol::systems::{
    Acrobot, CarOnHill, CartPole, ContinuousPreset, DcMotor, DoubleIntegrator, Gridworld,
    MountainCar, Pendulum, RobotArm,
};

use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// The copies, by kind of system and action.
#[derive(Debug, Clone)]
enum Batch {
    Finite(VectorEnvironment<FiniteMdp>),
    Motor(VectorEnvironment<DcMotor>),
    MotorDiscrete(VectorEnvironment<DiscreteActions<DcMotor>>),
    Pendulum(VectorEnvironment<Pendulum>),
    PendulumDiscrete(VectorEnvironment<DiscreteActions<Pendulum>>),
    Car(VectorEnvironment<CarOnHill>),
    CarDiscrete(VectorEnvironment<DiscreteActions<CarOnHill>>),
    MountainCar(VectorEnvironment<MountainCar>),
    MountainCarDiscrete(VectorEnvironment<DiscreteActions<MountainCar>>),
    CartPole(VectorEnvironment<CartPole>),
    CartPoleDiscrete(VectorEnvironment<DiscreteActions<CartPole>>),
    Acrobot(VectorEnvironment<Acrobot>),
    AcrobotDiscrete(VectorEnvironment<DiscreteActions<Acrobot>>),
    Integrator(VectorEnvironment<DoubleIntegrator>),
    IntegratorDiscrete(VectorEnvironment<DiscreteActions<DoubleIntegrator>>),
    /// The robot arm with its two torques as a continuous action.
    Arm(VectorEnvironment<RobotArm>),
    /// The robot arm with discrete torque pairs.
    ArmDiscrete(VectorEnvironment<DiscreteActions<RobotArm>>),
}

/// Runs `$body` with `$v` bound to the vector environment of any continuous variant (its
/// states `[f64; D]`); `$finite` for the finite one.
macro_rules! continuous_or {
    ($batch:expr, $v:ident => $body:expr, $f:ident => $finite:expr) => {
        match $batch {
            Batch::Finite($f) => $finite,
            Batch::Motor($v) => $body,
            Batch::MotorDiscrete($v) => $body,
            Batch::Pendulum($v) => $body,
            Batch::PendulumDiscrete($v) => $body,
            Batch::Car($v) => $body,
            Batch::CarDiscrete($v) => $body,
            Batch::MountainCar($v) => $body,
            Batch::MountainCarDiscrete($v) => $body,
            Batch::CartPole($v) => $body,
            Batch::CartPoleDiscrete($v) => $body,
            Batch::Acrobot($v) => $body,
            Batch::AcrobotDiscrete($v) => $body,
            Batch::Integrator($v) => $body,
            Batch::IntegratorDiscrete($v) => $body,
            Batch::Arm($v) => $body,
            Batch::ArmDiscrete($v) => $body,
        }
    };
}
pub(crate) use continuous_or;

/// How an episode's first state is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Initial {
    /// The system's own initial-state distribution.
    Default,
    /// The system's test state.
    Test,
    /// Uniform over the preset's evaluation set (continuous systems).
    Evaluation,
}

impl Initial {
    fn parse(py: Python<'_>, text: &str) -> PyResult<Self> {
        match text {
            "default" => Ok(Initial::Default),
            "test" => Ok(Initial::Test),
            "evaluation" => Ok(Initial::Evaluation),
            other => Err(invalid(
                py,
                format!("initial = {other:?}; expected 'default', 'test' or 'evaluation'"),
            )),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Initial::Default => "default",
            Initial::Test => "test",
            Initial::Evaluation => "evaluation",
        }
    }
}

/// The system an environment was built from (kept for pickling).
#[derive(Debug)]
enum Source {
    Spec(String),
    Mdp(Py<PyFiniteMdp>),
}

/// `N` copies of a system of the library, stepped together in Rust.
///
/// `VectorEnvironment(system, num_envs=1, max_steps=None, discrete_actions=False,
/// actions=None, initial="default", seed=0)`: `system` is a built-in system's specification
/// (`"dc-motor"`, `"forest:states=10"`) or a `FiniteMdp`; copy `i` is seeded by `seed + i`.
#[pyclass(module = "rlcontrol", name = "VectorEnvironment")]
pub(crate) struct PyVectorEnvironment {
    batch: Batch,
    source: Source,
    max_steps: Option<usize>,
    discrete_actions: bool,
    /// The discrete actions of a continuous system (voltages, the arm's torque pairs).
    action_values: ActionList,
    initial: Initial,
    preset: Option<ContinuousPreset>,
    /// Discrete actions of a batch step, converted once per step without allocating.
    action_buffer: Vec<usize>,
}

impl PyVectorEnvironment {
    fn len(&self) -> usize {
        continuous_or!(&self.batch, v => v.len(), f => f.len())
    }

    fn finite_batch(&self) -> bool {
        matches!(self.batch, Batch::Finite(_))
    }

    /// Number of discrete actions, `None` for a continuous action.
    fn action_count(&self) -> Option<usize> {
        match &self.batch {
            Batch::Finite(v) => Some(v.system().num_actions()),
            Batch::MotorDiscrete(_)
            | Batch::PendulumDiscrete(_)
            | Batch::CarDiscrete(_)
            | Batch::MountainCarDiscrete(_)
            | Batch::CartPoleDiscrete(_)
            | Batch::AcrobotDiscrete(_)
            | Batch::IntegratorDiscrete(_)
            | Batch::ArmDiscrete(_) => Some(self.action_values.len()),
            Batch::Motor(_)
            | Batch::Pendulum(_)
            | Batch::Car(_)
            | Batch::MountainCar(_)
            | Batch::CartPole(_)
            | Batch::Acrobot(_)
            | Batch::Integrator(_)
            | Batch::Arm(_) => None,
        }
    }

    fn check_copy(&self, py: Python<'_>, i: usize) -> PyResult<()> {
        if i >= self.len() {
            return Err(invalid(
                py,
                format!("environment {i} of {}: index out of range", self.len()),
            ));
        }
        Ok(())
    }
}

/// The finite MDP of a gridworld given as map text (`S` start, `G` goal, `#` wall, `.` free).
#[pyfunction]
#[pyo3(signature = (text, reward=1.0, gamma=rlcontrol::systems::GRIDWORLD_GAMMA))]
pub(crate) fn gridworld_from_text(
    py: Python<'_>,
    text: &str,
    reward: f64,
    gamma: f64,
) -> PyResult<PyFiniteMdp> {
    let mdp = Gridworld::parse(text)
        .and_then(|world| world.to_mdp(reward, gamma))
        .py_err(py)?;
    Ok(PyFiniteMdp::new(mdp, Some("gridworld".into())))
}

/// Adds the class and functions to the module.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PyVectorEnvironment>()?;
    module.add_function(wrap_pyfunction!(
        pickling::restore_vector_environment,
        module
    )?)?;
    module.add_function(wrap_pyfunction!(gridworld_from_text, module)?)?;
    Ok(())
}
