//! `QFunction`: a fitted or learned `Q̂(x, u_j)` over discrete actions with their values —
//! the library's greedy [`Policy`] (a `FittedQ` and an `ActionList`), which the class and its
//! greedy `Policy` share.

use std::sync::Arc;

use pyo3::prelude::*;
use rlcontrol::approx::{FittedQ, Policy, QApproximator};
use rlcontrol::mdp::ActionList;
use rlcontrol::numeric::first_argmax;

use super::{PyPolicy, answer, detached, plain, read_actions, read_states, reduce};
use crate::actions::{action_array, values_text};
use crate::arrays::{index_array, reals};

/// A learned Q-function `Q̂(x, u_j)` over discrete actions.
#[pyclass(module = "rlcontrol", name = "QFunction", frozen)]
pub(crate) struct PyQFunction {
    /// Always a greedy policy (what the constructors and unpickling make).
    pub(crate) inner: Arc<Policy>,
}

impl PyQFunction {
    /// `q` with the values of its actions; errors unless there is one valid value per action.
    pub(crate) fn new(q: FittedQ, action_values: ActionList) -> rlcontrol::Result<Self> {
        Ok(PyQFunction {
            inner: Arc::new(Policy::greedy(q, action_values)?),
        })
    }

    fn q(&self) -> &FittedQ {
        match self.inner.q() {
            Some(q) => q,
            None => unreachable!("a QFunction holds a greedy policy"),
        }
    }

    fn values_of(&self) -> &ActionList {
        match self.inner.action_values() {
            Some(values) => values,
            None => unreachable!("a QFunction holds a greedy policy"),
        }
    }
}

#[pymethods]
impl PyQFunction {
    /// `Q̂(x, u)` for every action, float64 `(N, M)` (`(M,)` for one state); with `actions`
    /// (indices, or action values), `Q̂(x_i, u_i)`, float64 `(N,)`.
    #[pyo3(signature = (states, actions=None))]
    fn __call__(
        &self,
        py: Python<'_>,
        states: &Bound<'_, PyAny>,
        actions: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let q = self.q();
        let states = read_states(py, states, q.dimension())?;
        let chosen = match actions {
            Some(a) => Some(read_actions(py, a, self.values_of(), states.count)?),
            None => None,
        };
        let rows = detached(py, &states, |x| q.q_values_batch(x))?;
        let m = q.num_actions();
        match chosen {
            None => answer(py, rows, &states, &[m]),
            Some(chosen) => {
                let picked = chosen.iter().enumerate().map(|(i, &u)| rows[i * m + u]);
                answer(py, picked.collect(), &states, &[])
            }
        }
    }

    /// `V̂(x) = max_u Q̂(x, u)`, float64 `(N,)` (a float for one state).
    fn values(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let q = self.q();
        let states = read_states(py, states, q.dimension())?;
        let m = q.num_actions().max(1);
        let rows = detached(py, &states, |x| q.q_values_batch(x))?;
        let best = rows.chunks(m).map(|row| row[first_argmax(row)]).collect();
        answer(py, best, &states, &[])
    }

    /// Without `states`, the greedy policy `h(x) = argmax_u Q̂(x, u)` (ties to the first
    /// action); with `states`, its action indices, int64 `(N,)` (an int for one state).
    #[pyo3(signature = (states=None))]
    fn greedy(&self, py: Python<'_>, states: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
        let Some(states) = states else {
            return Ok(Py::new(py, self.policy())?.into_any());
        };
        let q = self.q();
        let states = read_states(py, states, q.dimension())?;
        let indices = detached(py, &states, |x| q.greedy_batch(x))?;
        if states.single {
            return Ok(indices[0].into_pyobject(py)?.into_any().unbind());
        }
        index_array(py, &[states.count], indices)
    }

    /// `linear`, `llr`, `extra-trees` or `rbf-policy`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.q().kind()
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.q().dimension()
    }

    /// The number of discrete actions `M`.
    #[getter]
    fn num_actions(&self) -> usize {
        self.q().num_actions()
    }

    /// The values of the discrete actions, float64 `(M,)`; `(M, D)` for actions of `D`
    /// inputs (the robot arm's torque pairs).
    #[getter]
    fn action_values(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        action_array(py, self.values_of())
    }

    /// The parameters `θ` of a linear approximator (`θ[j·N + i]` for basis function `i` and
    /// action `j`), float64 `(N·M,)`; None for the others.
    #[getter]
    fn theta(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        match self.q() {
            FittedQ::Linear(q) => Ok(Some(reals(py, &[q.theta.len()], q.theta.clone())?)),
            _ => Ok(None),
        }
    }

    /// Everything the Q-function holds, as plain Python values (the library's serde form).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        plain(py, &*self.inner)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyQFunction>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "QFunction(kind={:?}, dimension={}, action_values={})",
            self.q().kind(),
            self.q().dimension(),
            values_text(self.values_of())
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "QFunction", &*self.inner)
    }
}

impl PyQFunction {
    /// The greedy policy, sharing this function.
    pub(crate) fn policy(&self) -> PyPolicy {
        PyPolicy {
            inner: Arc::clone(&self.inner),
        }
    }
}
