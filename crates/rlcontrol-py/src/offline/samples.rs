//! Transition samples as a Python class (`Samples`: arrays in and out, the library's files,
//! pickling) and `collect_samples` on the built-in systems.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rlcontrol::data::Samples;
use rlcontrol::mdp::{ActionList, DiscreteActions, Embedded, System};

use super::continuous;
use crate::actions::{Actions, action_array, scalar_values};
use crate::arguments::{SampleCount, Seed, TrajectoryLength};
use crate::arrays::{Real, array, indices, reals};
use crate::arrays::{index_vector, vector};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// Transition samples `(x_i, u_i, r_i, x'_i, terminal_i)` with the values of the discrete
/// actions the indices `u_i` stand for.
#[pyclass(module = "rlcontrol", name = "Samples", frozen)]
pub(crate) struct PySamples {
    pub(crate) inner: Samples,
    /// The discrete actions the indices stand for.
    pub(crate) action_values: ActionList,
}

/// The arrays of the samples, in the order of the constructor's arguments.
const FIELDS: &[&str] = &[
    "states",
    "actions",
    "rewards",
    "next_states",
    "terminal",
    "action_values",
];

/// Samples from arrays: `actions` as indices (integers) or as action values (floats, each one
/// of `action_values`, which then must be given; rows `(N, D)` for actions of `D` inputs).
pub(crate) fn samples_from_arrays(
    py: Python<'_>,
    arrays: [&Bound<'_, PyAny>; 5],
    action_values: Option<ActionList>,
) -> PyResult<PySamples> {
    let [x, u, r, x_next, terminal] = arrays;
    let states = Real::new(x, "states")?;
    let shape = states.shape();
    let (n, d) = match shape[..] {
        [n, d] => (n, d),
        [n] => (n, 1),
        _ => {
            return Err(invalid(
                py,
                format!("states of shape {shape:?}; expected (N, D)"),
            ));
        }
    };
    let next = Real::new(x_next, "next_states")?;
    let next_shape = next.shape();
    if next_shape.iter().product::<usize>() != n * d || next_shape.first() != Some(&n) {
        return Err(invalid(
            py,
            format!("next_states of shape {next_shape:?} for states of shape {shape:?}"),
        ));
    }
    let column = |object: &Bound<'_, PyAny>, name: &str| -> PyResult<Vec<f64>> {
        let a = Real::new(object, name)?;
        if a.shape() != [n] {
            return Err(invalid(
                py,
                format!(
                    "{name} of shape {:?}; expected ({n},), one per sample",
                    a.shape()
                ),
            ));
        }
        Ok(a.to_vec())
    };
    let rewards = column(r, "rewards")?;
    let terminal: Vec<bool> = match terminal.extract::<Vec<bool>>() {
        Ok(flags) if flags.len() == n => flags,
        _ => column(terminal, "terminal")?
            .iter()
            .map(|&t| match t {
                0.0 => Ok(false),
                1.0 => Ok(true),
                other => Err(invalid(
                    py,
                    format!("terminal holds {other}; expected booleans (or 0 and 1)"),
                )),
            })
            .collect::<PyResult<_>>()?,
    };
    let by_value = matches!(Real::new(u, "actions")?, Real::F64(_) | Real::F32(_));
    let (actions, values) = if by_value {
        let Some(values) = action_values else {
            return Err(invalid(
                py,
                "actions are values (floats): give action_values, the discrete actions they are",
            ));
        };
        let dimension = values.dimension();
        let given = if dimension == 1 {
            column(u, "actions")?
        } else {
            let a = Real::new(u, "actions")?;
            if a.shape() != [n, dimension] {
                return Err(invalid(
                    py,
                    format!(
                        "actions of shape {:?}; expected ({n}, {dimension}), one row per sample",
                        a.shape()
                    ),
                ));
            }
            a.to_vec()
        };
        let indices: PyResult<Vec<usize>> = given
            .chunks(dimension)
            .map(|a| {
                values.iter().position(|v| v == a).ok_or_else(|| {
                    let shown = match a {
                        [one] => format!("{one}"),
                        many => format!("{many:?}"),
                    };
                    invalid(
                        py,
                        format!(
                            "action {shown} is not one of the action values {}",
                            crate::actions::values_text(&values)
                        ),
                    )
                })
            })
            .collect();
        (indices?, values)
    } else {
        let (shape, indices) = indices(u, "actions")?;
        if shape != [n] {
            return Err(invalid(
                py,
                format!("actions of shape {shape:?}; expected ({n},)"),
            ));
        }
        let values = action_values.unwrap_or_else(|| {
            ActionList::scalars(
                (0..indices.iter().max().map_or(1, |m| m + 1))
                    .map(|j| j as f64)
                    .collect(),
            )
        });
        (indices, values)
    };
    let inner = Samples {
        dimension: d,
        states: states.to_vec(),
        actions,
        rewards,
        next_states: next.to_vec(),
        terminal,
    };
    inner.check(values.len()).py_err(py)?;
    Ok(PySamples {
        inner,
        action_values: values,
    })
}

#[pymethods]
impl PySamples {
    /// Samples from arrays: `states` and `next_states` float `(N, D)`, `actions` `(N,)` as
    /// action indices (integers) or action values (floats, each one of `action_values`; rows
    /// `(N, K)` for actions of `K` inputs), `rewards` `(N,)`, `terminal` `(N,)` booleans.
    /// `action_values` (default `0 … M−1`) are the values of the discrete actions: numbers, or
    /// rows of numbers (an `(M, K)` array) for a system of `K` inputs.
    #[new]
    #[pyo3(signature = (states, actions, rewards, next_states, terminal, action_values=None))]
    fn new(
        py: Python<'_>,
        states: &Bound<'_, PyAny>,
        actions: &Bound<'_, PyAny>,
        rewards: &Bound<'_, PyAny>,
        next_states: &Bound<'_, PyAny>,
        terminal: &Bound<'_, PyAny>,
        action_values: Option<Actions>,
    ) -> PyResult<Self> {
        let arrays = [states, actions, rewards, next_states, terminal];
        samples_from_arrays(py, arrays, action_values.map(ActionList::from))
    }

    /// Reads samples from a `.csv` or `.npz` file of the library (actions written as values,
    /// one number each: the files hold the samples of one-input systems).
    #[staticmethod]
    fn read(py: Python<'_>, path: std::path::PathBuf, action_values: Actions) -> PyResult<Self> {
        let action_values = action_values.0;
        let scalars = scalar_values(py, &action_values, "sample files")?;
        let inner = py
            .detach(|| rlcontrol::files::read_samples(&path, scalars))
            .py_err(py)?;
        Ok(PySamples {
            inner,
            action_values,
        })
    }

    /// Writes the samples to a `.csv` or `.npz` file, atomically; an existing file is
    /// replaced only with `overwrite`.
    /// Samples of a system with several inputs have no file format (an `InvalidInputError`).
    #[pyo3(signature = (path, overwrite=false))]
    fn write(&self, py: Python<'_>, path: std::path::PathBuf, overwrite: bool) -> PyResult<()> {
        let scalars = scalar_values(py, &self.action_values, "sample files")?;
        py.detach(|| {
            rlcontrol::files::write_replacing(&path, overwrite, |p| {
                rlcontrol::files::write_samples(p, &self.inner, scalars)
            })
        })
        .py_err(py)
    }

    /// The states `x_i`, float64 `(N, D)`.
    #[getter]
    fn states(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.inner;
        reals(py, &[s.len(), s.dimension], s.states.clone())
    }

    /// The action indices `u_i`, int64 `(N,)`.
    #[getter]
    fn actions(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        index_vector(py, &self.inner.actions)
    }

    /// The rewards `r_i`, float64 `(N,)`.
    #[getter]
    fn rewards(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        vector(py, self.inner.rewards.clone())
    }

    /// The next states `x'_i`, float64 `(N, D)`.
    #[getter]
    fn next_states(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.inner;
        reals(py, &[s.len(), s.dimension], s.next_states.clone())
    }

    /// Whether each `x'_i` is terminal, bool `(N,)`.
    #[getter]
    fn terminal(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        array(py, &[self.inner.len()], self.inner.terminal.clone())
    }

    /// The values of the discrete actions, float64 `(M,)`; `(M, K)` for actions of `K`
    /// inputs.
    #[getter]
    fn action_values(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        action_array(py, &self.action_values)
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The arrays as a dict.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        crate::results::fields_dict(slf.as_any(), FIELDS)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PySamples>().is_ok_and(|o| {
            let o = o.get();
            o.inner == self.inner && o.action_values == self.action_values
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Samples({} samples of dimension {}, action_values={})",
            self.inner.len(),
            self.inner.dimension,
            crate::actions::values_text(&self.action_values)
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, pyo3::types::PyType>, Bound<'py, PyTuple>)> {
        let arguments = crate::results::fields_tuple(slf.as_any(), FIELDS)?;
        Ok((slf.get_type(), arguments))
    }
}

/// Transition samples of `system` (a continuous `System` with the discrete `actions`, default
/// the system's; or a `FiniteMdp` seen as the one-dimensional system of its state indices):
/// `n` samples uniform over the state box × actions, or with `trajectory_length`, `n`
/// trajectories of the uniformly random policy from the initial-state distribution. The
/// default seed 0 is the library's (`rlcontrol fit --seed`).
#[pyfunction]
#[pyo3(signature = (system, n, *, seed=Seed(0), actions=None, trajectory_length=None))]
#[pyo3(text_signature = "(system, n, *, seed=0, actions=None, trajectory_length=None)")]
pub(crate) fn collect_samples(
    py: Python<'_>,
    system: &Bound<'_, PyAny>,
    n: SampleCount,
    seed: Seed,
    actions: Option<Actions>,
    trajectory_length: Option<TrajectoryLength>,
) -> PyResult<PySamples> {
    let (n, seed, trajectory_length) = (n.0, seed.0, trajectory_length.map(|t| t.0));
    fn draw<S>(s: &S, n: usize, seed: u64, length: Option<usize>) -> rlcontrol::Result<Samples>
    where
        S: System<Action = usize> + Sync,
        S::State: rlcontrol::data::VectorState,
    {
        match length {
            Some(length) => Samples::trajectories(s, n, length, seed),
            None => Samples::uniform(s, n, seed),
        }
    }
    if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
        if actions.is_some() {
            return Err(invalid(py, "actions applies to continuous systems"));
        }
        let embedded = Embedded(mdp.get().inner.clone());
        let values = ActionList::scalars((0..embedded.0.num_actions()).map(|j| j as f64).collect());
        let inner = py
            .detach(|| draw(&embedded, n, seed, trajectory_length))
            .py_err(py)?;
        return Ok(PySamples {
            inner,
            action_values: values,
        });
    }
    let continuous = continuous(system)?;
    let values = match actions {
        Some(values) => values.0,
        None => continuous.system.preset().actions,
    };
    let inner = rlcontrol::with_continuous_system!(&continuous.system, s => {
        let d = DiscreteActions::from_list(s.clone(), &values).py_err(py)?;
        py.detach(|| draw(&d, n, seed, trajectory_length))
    })
    .py_err(py)?;
    Ok(PySamples {
        inner,
        action_values: values,
    })
}
