//! Simulating learned policies on the built-in systems (`Policy.rollout`), the `Trajectory`
//! result, the plotting hook of results, and [`plotted_result!`], which defines the result
//! classes of the learners and fits: read-only fields as `result_class!` has them, plus
//! methods (their `plot()`).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rlcontrol::approx::SparseFeatures;
use rlcontrol::eval::{Trajectory, greedy_trajectory, rollout};
use rlcontrol::mdp::{ActionList, DiscreteActions, Embedded, System};

use crate::actions::rows_shape;
use crate::arrays::reals;
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;
use crate::policies::PolicyInner;
use crate::q_function::{QInner, read_states};
use crate::systems::PySystem;

/// Defines a frozen result class `$name` (Python name `$pyname`) with read-only fields, a
/// constructor taking every field (what unpickling calls), `to_dict()`, `repr`, `==`,
/// `__reduce__`, and the methods `$methods`.
macro_rules! plotted_result {
    (
        $(#[doc = $doc:literal])*
        $name:ident($pyname:literal) {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident: $ty:ty
            ),* $(,)?
        }
        methods { $($methods:tt)* }
    ) => {
        $(#[doc = $doc])*
        #[pyclass(module = "rlcontrol", name = $pyname, frozen)]
        pub(crate) struct $name {
            $(
                $(#[doc = $fdoc])*
                #[pyo3(get)]
                pub(crate) $field: $ty,
            )*
        }

        impl $name {
            const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];
        }

        #[pymethods]
        impl $name {
            #[new]
            #[pyo3(signature = ($($field),*))]
            #[allow(clippy::too_many_arguments)]
            fn new($($field: $ty),*) -> Self {
                $name { $($field),* }
            }

            /// The fields as a dict (arrays and objects as they are).
            fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                $crate::results::fields_dict(slf.as_any(), Self::FIELDS)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                $crate::results::fields_repr(slf.as_any(), $pyname, Self::FIELDS)
            }

            fn __eq__(slf: &Bound<'_, Self>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
                $crate::results::fields_equal(slf.as_any(), other, Self::FIELDS)
            }

            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, pyo3::types::PyType>, Bound<'py, pyo3::types::PyTuple>)> {
                Ok((slf.get_type(), $crate::results::fields_tuple(slf.as_any(), Self::FIELDS)?))
            }

            $($methods)*
        }
    };
}

pub(crate) use plotted_result;

/// Simulates `policy` on `system` (a continuous `System`, or a `FiniteMdp` seen as the
/// one-dimensional system of its state indices) from `initial` (default: the system's test
/// state) for `steps` steps (default: the test trajectory's length; 100 for a FiniteMdp).
pub(crate) fn rollout_policy(
    py: Python<'_>,
    policy: &PolicyInner,
    system: &Bound<'_, PyAny>,
    initial: Option<&Bound<'_, PyAny>>,
    steps: Option<usize>,
) -> PyResult<TrajectoryResult> {
    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
        let embedded = Embedded(mdp.get().inner.clone());
        let x0 = match initial {
            Some(x) => one_state::<1>(py, x)?,
            None => embedded.test_state(),
        };
        let gamma = embedded.gamma();
        let t = py.detach(|| simulate(&embedded, policy, x0, steps.unwrap_or(100)));
        return trajectory(py, t.py_err(py)?, policy.inputs(), gamma, f64::NAN);
    }
    let Ok(continuous) = system.cast::<PySystem>() else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "expected a System or a FiniteMdp, got {}",
            system.get_type().name()?
        )));
    };
    let continuous = continuous.get();
    let preset = continuous.system.preset();
    let steps = steps.unwrap_or(preset.test_steps);
    rlcontrol::with_continuous_system!(&continuous.system, s => {
        let x0 = match initial {
            Some(x) => one_state(py, x)?,
            None => s.test_state(),
        };
        let t = py.detach(|| simulate(s, policy, x0, steps));
        trajectory(py, t.py_err(py)?, policy.inputs(), s.gamma(), preset.sampling_time)
    })
}

/// One state of `D` finite numbers.
fn one_state<const D: usize>(py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<[f64; D]> {
    let states = read_states(py, state, D)?;
    if !states.single && states.count != 1 {
        return Err(invalid(
            py,
            format!("initial is not one state of {D} numbers"),
        ));
    }
    let mut x = [0.0; D];
    x.copy_from_slice(&states.values[..D]);
    Ok(x)
}

/// The trajectory of `policy` on `system`: a greedy policy on the system restricted to its
/// action values (as the library's evaluation does), an actor on the system itself. The
/// actions are flat: `PolicyInner::inputs` coordinates per step.
fn simulate<S: Rollouts>(
    system: &S,
    policy: &PolicyInner,
    x0: S::State,
    steps: usize,
) -> rlcontrol::Result<Trajectory<S::State, f64>> {
    match policy {
        PolicyInner::Greedy(q) => system.greedy_rollout(q, x0, steps),
        PolicyInner::Actor { actor, low, high } => {
            let mut scratch = SparseFeatures::default();
            system.actor_rollout(
                &mut |x: &[f64]| actor.value(x, &mut scratch).clamp(*low, *high),
                x0,
                steps,
            )
        }
    }
}

/// How a policy's actions reach a system.
trait Rollouts: System {
    /// The trajectory of the greedy policy of `q` (actions as values).
    fn greedy_rollout(
        &self,
        q: &QInner,
        x0: Self::State,
        steps: usize,
    ) -> rlcontrol::Result<Trajectory<Self::State, f64>>;

    /// The trajectory of a continuous-action policy.
    fn actor_rollout(
        &self,
        actor: &mut dyn FnMut(&[f64]) -> f64,
        x0: Self::State,
        steps: usize,
    ) -> rlcontrol::Result<Trajectory<Self::State, f64>>;
}

/// The trajectory with its action indices replaced by their values' coordinates, one after
/// the other.
fn with_values<X>(t: Trajectory<X, usize>, values: &ActionList) -> Trajectory<X, f64> {
    Trajectory {
        actions: t
            .actions
            .iter()
            .flat_map(|&u| values.get(u).iter().copied())
            .collect(),
        states: t.states,
        rewards: t.rewards,
        terminated: t.terminated,
    }
}

macro_rules! continuous_rollouts {
    ($($system:ty),*) => {$(
        impl Rollouts for $system {
            fn greedy_rollout(
                &self,
                q: &QInner,
                x0: <Self as System>::State,
                steps: usize,
            ) -> rlcontrol::Result<Trajectory<<Self as System>::State, f64>> {
                let discrete = DiscreteActions::from_list(self.clone(), &q.action_values)?;
                let t = greedy_trajectory(&discrete, &q.q, x0, steps);
                Ok(with_values(t, &q.action_values))
            }

            fn actor_rollout(
                &self,
                actor: &mut dyn FnMut(&[f64]) -> f64,
                x0: <Self as System>::State,
                steps: usize,
            ) -> rlcontrol::Result<Trajectory<<Self as System>::State, f64>> {
                let mut rng = rlcontrol::random::seeded(0);
                let scalar = rlcontrol::mdp::ScalarInput::new(self.clone())?;
                Ok(rollout(&scalar, |x: &<Self as System>::State| actor(x), x0, steps, &mut rng))
            }
        }
    )*};
}

continuous_rollouts!(
    rlcontrol::systems::DcMotor,
    rlcontrol::systems::Pendulum,
    rlcontrol::systems::CarOnHill,
    rlcontrol::systems::MountainCar,
    rlcontrol::systems::CartPole,
    rlcontrol::systems::Acrobot,
    rlcontrol::systems::DoubleIntegrator,
    rlcontrol::systems::RobotArm
);

impl Rollouts for Embedded {
    fn greedy_rollout(
        &self,
        q: &QInner,
        x0: [f64; 1],
        steps: usize,
    ) -> rlcontrol::Result<Trajectory<[f64; 1], f64>> {
        if q.action_values.len() != self.0.num_actions() || q.dimension() != 1 {
            return Err(rlcontrol::Error::Shape(format!(
                "a policy over {} actions of {}-dimensional states on a model with {} actions",
                q.action_values.len(),
                q.dimension(),
                self.0.num_actions()
            )));
        }
        Ok(with_values(
            greedy_trajectory(self, &q.q, x0, steps),
            &q.action_values,
        ))
    }

    fn actor_rollout(
        &self,
        _: &mut dyn FnMut(&[f64]) -> f64,
        _: [f64; 1],
        _: usize,
    ) -> rlcontrol::Result<Trajectory<[f64; 1], f64>> {
        Err(rlcontrol::Error::Unsupported(
            "an actor's continuous actions do not apply to a finite MDP".into(),
        ))
    }
}

plotted_result! {
    /// A simulated trajectory: what `Policy.rollout` and the online learners return.
    TrajectoryResult("Trajectory") {
        /// The states `x_0 … x_K`, float64 `(K+1, D)`.
        states: Py<PyAny>,
        /// The applied actions `u_0 … u_{K−1}` (action values), float64 `(K,)`; `(K, D)` for
        /// actions of `D` inputs (the robot arm's torque pairs).
        actions: Py<PyAny>,
        /// The rewards `r_1 … r_K`, float64 `(K,)`.
        rewards: Py<PyAny>,
        /// `Σ_k γ^k r_{k+1}` with the system's γ (NaN when it is not known).
        discounted_return: f64,
        /// Whether the last state is terminal.
        terminated: bool,
        /// The sampling time `Ts` (s) of the system for time axes (NaN for a finite MDP).
        sampling_time: f64,
    }
    methods {
        /// The states, actions and rewards against time, one panel each (a matplotlib Figure).
        #[pyo3(signature = (**kwargs))]
        fn plot<'py>(slf: &Bound<'py, Self>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
            plot_with(slf.as_any(), "plot_trajectory", kwargs)
        }
    }
}

/// A trajectory's result class (flat actions of `inputs` coordinates each), its return
/// discounted by `gamma`.
fn trajectory<const D: usize>(
    py: Python<'_>,
    t: Trajectory<[f64; D], f64>,
    inputs: usize,
    gamma: f64,
    sampling_time: f64,
) -> PyResult<TrajectoryResult> {
    let k = t.rewards.len();
    let states: Vec<f64> = t.states.iter().flatten().copied().collect();
    Ok(TrajectoryResult {
        states: reals(py, &[t.states.len(), D], states)?,
        discounted_return: t.discounted_return(gamma),
        actions: reals(py, &rows_shape(k, inputs), t.actions)?,
        rewards: reals(py, &[k], t.rewards)?,
        terminated: t.terminated,
        sampling_time,
    })
}

/// A trajectory from the library's flat record.
pub(crate) fn trajectory_of_record(
    py: Python<'_>,
    record: &rlcontrol::experiment::TrajectoryRecord,
    gamma: f64,
    sampling_time: f64,
    terminated: bool,
) -> PyResult<TrajectoryResult> {
    let d = record.dimension.max(1);
    let k = record.rewards.len();
    let inputs = record.action_dimension.max(1);
    Ok(TrajectoryResult {
        states: reals(py, &[record.states.len() / d, d], record.states.clone())?,
        actions: reals(py, &rows_shape(k, inputs), record.actions.clone())?,
        rewards: reals(py, &[k], record.rewards.clone())?,
        discounted_return: rlcontrol::eval::discounted_return(&record.rewards, gamma),
        terminated,
        sampling_time,
    })
}

/// Calls `rlcontrol.plotting.<function>(object, **kwargs)`.
pub(crate) fn plot_with<'py>(
    object: &Bound<'py, PyAny>,
    function: &str,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = object.py();
    let plotting = py.import("rlcontrol.plotting")?;
    plotting
        .getattr(function)?
        .call(PyTuple::new(py, [object])?, kwargs)
}
