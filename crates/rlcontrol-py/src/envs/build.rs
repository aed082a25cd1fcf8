//! Building the copies: from a built-in system's specification or a `FiniteMdp`, with the
//! first states drawn as `initial` says and, for continuous systems, continuous or discrete
//! actions.

use pyo3::prelude::*;
use rlcontrol::mdp::{
    ActionList, DiscreteActions, FiniteMdp, InitialStates, System, VectorEnvironment,
};
use rlcontrol::systems::{BuiltSystem, ContinuousPreset, ContinuousSystem};

use super::stepping::repr;
use super::{Batch, Initial, PyVectorEnvironment, Source};
use crate::actions::Actions;
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// The first-state distribution of a continuous system for `initial`.
pub(super) fn continuous_initial<S: System>(
    py: Python<'_>,
    system: &S,
    preset: Option<&ContinuousPreset>,
    initial: Initial,
) -> PyResult<InitialStates<S::State>>
where
    S::State: rlcontrol::data::VectorState,
{
    match (initial, preset) {
        (Initial::Default, _) => Ok(InitialStates::SystemDefault),
        (Initial::Test, _) => InitialStates::uniform(vec![system.test_state()]).py_err(py),
        (Initial::Evaluation, Some(preset)) => {
            InitialStates::uniform(preset.evaluation_set()).py_err(py)
        }
        (Initial::Evaluation, None) => Err(invalid(
            py,
            "initial = 'evaluation' needs a system with a preset evaluation set",
        )),
    }
}

/// The first-state distribution of a finite system for `initial`.
pub(super) fn finite_initial(
    py: Python<'_>,
    mdp: &FiniteMdp,
    initial: Initial,
) -> PyResult<InitialStates<usize>> {
    match initial {
        Initial::Default => Ok(InitialStates::SystemDefault),
        Initial::Test => InitialStates::uniform(vec![mdp.test_state()]).py_err(py),
        Initial::Evaluation => Err(invalid(
            py,
            "initial = 'evaluation' needs a continuous system (finite ones start from their \
             initial states: 'default')",
        )),
    }
}

/// What the constructor was given, besides the system.
pub(super) struct Options {
    pub(super) num_envs: usize,
    pub(super) max_steps: Option<usize>,
    pub(super) discrete_actions: bool,
    pub(super) actions: Option<Actions>,
    pub(super) initial: Initial,
    pub(super) seed: u64,
}

/// `copies` of a continuous system, with the discrete actions `values` (voltages, the arm's
/// torque pairs) if asked.
macro_rules! continuous_batch {
    ($py:expr, $system:expr, $options:expr, $preset:expr, $values:expr, $plain:ident, $discrete:ident) => {{
        let limit = $options.max_steps.unwrap_or(usize::MAX);
        let start = continuous_initial($py, &$system, $preset, $options.initial)?;
        let (n, seed) = ($options.num_envs, $options.seed);
        if $options.discrete_actions {
            if $values.is_empty() {
                return Err(invalid(
                    $py,
                    "actions is empty; give at least one action value",
                ));
            }
            let system = DiscreteActions::from_list($system, &$values).py_err($py)?;
            Batch::$discrete(VectorEnvironment::new(system, n, limit, start, seed).py_err($py)?)
        } else {
            Batch::$plain(VectorEnvironment::new($system, n, limit, start, seed).py_err($py)?)
        }
    }};
}

impl PyVectorEnvironment {
    /// The environment of `system` (a specification or a `FiniteMdp`).
    pub(super) fn from_python(
        py: Python<'_>,
        system: &Bound<'_, PyAny>,
        options: Options,
    ) -> PyResult<Self> {
        if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
            let model = mdp.get().inner.clone();
            let name = mdp
                .get()
                .name
                .clone()
                .unwrap_or_else(|| "finite-mdp".into());
            let source = Source::Mdp(mdp.clone().unbind());
            return Self::build(py, source, BuiltSystem::Finite(name, model), options);
        }
        let spec: String = system.extract().map_err(|_| {
            invalid(
                py,
                format!(
                    "system {} is neither a specification ('dc-motor') nor a FiniteMdp",
                    repr(system)
                ),
            )
        })?;
        let built = py
            .detach(|| rlcontrol::systems::build_system(&spec))
            .py_err(py)?;
        Self::build(py, Source::Spec(spec), built, options)
    }

    fn build(
        py: Python<'_>,
        source: Source,
        built: BuiltSystem,
        options: Options,
    ) -> PyResult<Self> {
        if options.num_envs == 0 {
            return Err(invalid(py, "num_envs = 0; expected at least 1"));
        }
        if options.max_steps == Some(0) {
            return Err(invalid(py, "max_steps = 0; expected at least 1 or None"));
        }
        let preset = built.preset();
        let action_values = match (&preset, options.actions.clone()) {
            (None, Some(_)) => {
                return Err(invalid(
                    py,
                    "actions applies to continuous systems (a finite system's actions are its own)",
                ));
            }
            (None, None) => ActionList::default(),
            (Some(_), Some(values)) => values.0,
            (Some(p), None) => p.actions.clone(),
        };
        let batch = match built {
            BuiltSystem::Finite(_, mdp) => {
                if options.discrete_actions {
                    return Err(invalid(
                        py,
                        "discrete_actions applies to continuous systems (a finite system's \
                         actions are discrete already)",
                    ));
                }
                let start = finite_initial(py, &mdp, options.initial)?;
                let limit = options.max_steps.unwrap_or(usize::MAX);
                Batch::Finite(
                    VectorEnvironment::new(mdp, options.num_envs, limit, start, options.seed)
                        .py_err(py)?,
                )
            }
            BuiltSystem::Continuous(ContinuousSystem::DcMotor(motor)) => continuous_batch!(
                py,
                motor,
                options,
                preset.as_ref(),
                action_values,
                Motor,
                MotorDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::Pendulum(pendulum)) => continuous_batch!(
                py,
                pendulum,
                options,
                preset.as_ref(),
                action_values,
                Pendulum,
                PendulumDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::CarOnHill(car)) => continuous_batch!(
                py,
                car,
                options,
                preset.as_ref(),
                action_values,
                Car,
                CarDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::MountainCar(car)) => continuous_batch!(
                py,
                car,
                options,
                preset.as_ref(),
                action_values,
                MountainCar,
                MountainCarDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::CartPole(pole)) => continuous_batch!(
                py,
                pole,
                options,
                preset.as_ref(),
                action_values,
                CartPole,
                CartPoleDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::Acrobot(acrobot)) => continuous_batch!(
                py,
                acrobot,
                options,
                preset.as_ref(),
                action_values,
                Acrobot,
                AcrobotDiscrete
            ),
            BuiltSystem::Continuous(ContinuousSystem::DoubleIntegrator(integrator)) => {
                continuous_batch!(
                    py,
                    integrator,
                    options,
                    preset.as_ref(),
                    action_values,
                    Integrator,
                    IntegratorDiscrete
                )
            }
            BuiltSystem::Continuous(ContinuousSystem::RobotArm(arm)) => continuous_batch!(
                py,
                arm,
                options,
                preset.as_ref(),
                action_values,
                Arm,
                ArmDiscrete
            ),
        };
        Ok(PyVectorEnvironment {
            batch,
            source,
            max_steps: options.max_steps,
            discrete_actions: options.discrete_actions,
            action_values,
            initial: options.initial,
            preset,
            action_buffer: vec![0; options.num_envs],
        })
    }
}
