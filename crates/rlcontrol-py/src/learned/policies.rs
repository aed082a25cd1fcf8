//! `Policy` (the library's [`Policy`]: greedy in a Q-function, or an actor `sat(φ(x)ᵀϑ)`),
//! with `rollout` (the library's [`rollout_policy`]), and `ValueFunction` (a critic's
//! `V̂(x) = φ(x)ᵀθ`, the library's [`LinearFunction`]).

use std::sync::Arc;

use pyo3::prelude::*;
use rlcontrol::approx::{LinearFunction, Policy};
use rlcontrol::eval::{rollout_policy, rollout_policy_discrete};
use rlcontrol::mdp::{Embedded, System};

use super::{PyQFunction, answer, detached, plain, read_states, reduce};
use crate::actions::values_text;
use crate::arrays::{index_array, reals};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;
use crate::rollouts::{TrajectoryResult, trajectory};
use crate::systems::PySystem;

/// A learned state-value function `V̂(x) = φ(x)ᵀθ` (actor-critic's critic).
#[pyclass(module = "rlcontrol", name = "ValueFunction", frozen)]
pub(crate) struct PyValueFunction {
    pub(crate) inner: Arc<LinearFunction>,
}

#[pymethods]
impl PyValueFunction {
    /// `V̂(x)`, float64 `(N,)` (a float for one state).
    fn __call__(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let v = &self.inner;
        let states = read_states(py, states, v.dimension())?;
        let out = detached(py, &states, |x| v.values_batch(x))?;
        answer(py, out, &states, &[])
    }

    /// The parameters `θ`, float64 `(N,)`.
    #[getter]
    fn theta(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        reals(py, &[self.inner.theta().len()], self.inner.theta().to_vec())
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// The basis and parameters as plain Python values.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        plain(py, &*self.inner)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyValueFunction>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!("ValueFunction(basis={:?})", self.inner.features().kind())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "ValueFunction", &*self.inner)
    }
}

/// A policy learned by an approximate method: greedy in a Q-function, or an actor.
#[pyclass(module = "rlcontrol", name = "Policy", frozen)]
pub(crate) struct PyPolicy {
    pub(crate) inner: Arc<Policy>,
}

impl PyPolicy {
    /// The actor `sat(φ(x)ᵀϑ)` into `[low, high]`.
    pub(crate) fn actor(actor: LinearFunction, low: f64, high: f64) -> rlcontrol::Result<Self> {
        Ok(PyPolicy {
            inner: Arc::new(Policy::actor(actor, low, high)?),
        })
    }
}

#[pymethods]
impl PyPolicy {
    /// The action the policy applies in each state (an action value), float64 `(N,)` (a
    /// float for one state); `(N, D)` (`(D,)` for one state) for actions of `D` inputs.
    fn __call__(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let policy = &self.inner;
        let states = read_states(py, states, policy.dimension())?;
        let actions = detached(py, &states, |x| policy.actions_batch(x))?;
        let inputs = match policy.inputs() {
            1 => Vec::new(),
            d => vec![d],
        };
        answer(py, actions, &states, &inputs)
    }

    /// The greedy action indices, int64 `(N,)` (an int for one state); only for a greedy
    /// policy (an actor's actions are continuous).
    fn indices(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let policy = &self.inner;
        if policy.q().is_none() {
            return Err(invalid(
                py,
                "an actor's actions are continuous: it has no action indices",
            ));
        }
        let states = read_states(py, states, policy.dimension())?;
        let indices = detached(py, &states, |x| policy.indices_batch(x))?;
        if states.single {
            return Ok(indices[0].into_pyobject(py)?.into_any().unbind());
        }
        index_array(py, &[states.count], indices)
    }

    /// `greedy` or `actor`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// The Q-function a greedy policy maximizes (None for an actor).
    #[getter]
    fn q(&self) -> Option<PyQFunction> {
        self.inner.q().map(|_| PyQFunction {
            inner: Arc::clone(&self.inner),
        })
    }

    /// Simulates the policy on `system` (a continuous `System`, or a `FiniteMdp` seen as the
    /// one-dimensional system of its state indices) from `initial` (default: the system's test
    /// state; inside the state box) for `steps` steps (default: the test trajectory's length;
    /// 100 for a FiniteMdp), stopping at a terminal state.
    #[pyo3(signature = (system, initial=None, steps=None))]
    fn rollout(
        &self,
        py: Python<'_>,
        system: &Bound<'_, PyAny>,
        initial: Option<&Bound<'_, PyAny>>,
        steps: Option<crate::arguments::Steps>,
    ) -> PyResult<TrajectoryResult> {
        let steps = steps.map(|s| s.0);
        let policy = &self.inner;
        let inputs = policy.inputs();
        if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
            let embedded = Embedded(mdp.get().inner.clone());
            let x0 = match initial {
                Some(x) => one_state(py, x, 1)?,
                None => embedded.test_state().to_vec(),
            };
            let steps = steps.unwrap_or(100);
            let t = py.detach(|| rollout_policy_discrete(&embedded, policy, &x0, steps));
            return trajectory(py, t.py_err(py)?, 1, inputs, embedded.gamma(), f64::NAN);
        }
        let Ok(continuous) = system.cast::<PySystem>() else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "system is a {}; expected a System (rlcontrol.systems.build(name)) or a FiniteMdp",
                system.get_type().name()?
            )));
        };
        let system = &continuous.get().system;
        let preset = system.preset();
        let dimension = system.dimension();
        let x0 = match initial {
            Some(x) => one_state(py, x, dimension)?,
            None => system.test_state(),
        };
        let steps = steps.unwrap_or(preset.test_steps);
        let t = py.detach(|| rollout_policy(system, policy, &x0, steps));
        let gamma = system.gamma();
        trajectory(
            py,
            t.py_err(py)?,
            dimension,
            inputs,
            gamma,
            preset.sampling_time,
        )
    }

    /// Everything the policy holds, as plain Python values (the library's serde form).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        plain(py, &*self.inner)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyPolicy>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        match (self.inner.action_values(), self.inner.actor_parts()) {
            (Some(values), _) => {
                format!("Policy(greedy, action_values={})", values_text(values))
            }
            (_, Some((_, low, high))) => format!("Policy(actor, bounds=({low}, {high}))"),
            _ => "Policy()".to_string(),
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "Policy", &*self.inner)
    }
}

/// One state of `dimension` finite numbers.
fn one_state(py: Python<'_>, state: &Bound<'_, PyAny>, dimension: usize) -> PyResult<Vec<f64>> {
    let states = read_states(py, state, dimension)?;
    if !states.single && states.count != 1 {
        return Err(invalid(
            py,
            format!("initial is not one state of {dimension} numbers"),
        ));
    }
    Ok(states.values)
}
