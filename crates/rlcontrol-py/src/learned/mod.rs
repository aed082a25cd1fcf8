//! The learned functions of the library as Python classes: `QFunction` (a `FittedQ` with
//! its action values), `Policy` (greedy or an actor) and `ValueFunction` (a critic). The
//! library holds and evaluates them (`rlcontrol::approx`: batches on rayon, the same bits for
//! any thread count; `rlcontrol::eval::rollout_policy`); this module reads the arrays, drops
//! the GIL around the work, and pickles each class through the library's serde JSON (exact
//! floats).
//!
//! | file | holds |
//! |---|---|
//! | `q_function.rs` | `QFunction` (also `GymQFunction`, its old name in `rlcontrol.gym`) |
//! | `policies.rs` | `Policy` (with `rollout`) and `ValueFunction` |
//! | `mod.rs` | reading states and actions, answers, pickling, registration |

mod policies;
mod q_function;

use std::sync::Arc;

use pyo3::prelude::*;
use rlcontrol::approx::{LinearFunction, Policy};
use rlcontrol::mdp::ActionList;
use serde::Serialize;

pub(crate) use policies::{PyPolicy, PyValueFunction};
pub(crate) use q_function::PyQFunction;

use crate::actions::values_text;
use crate::arrays::{Real, reals};
use crate::errors::{IntoPy, invalid};
use crate::settings::to_python;

/// States read from Python: `count` rows of the function's dimension.
struct States {
    values: Vec<f64>,
    count: usize,
    /// One state was given (not a batch): the answer drops the batch axis.
    single: bool,
}

/// Reads `(N, D)` states, one state `(D,)`, or for `D = 1` also `(N,)` and a scalar.
fn read_states(py: Python<'_>, states: &Bound<'_, PyAny>, dimension: usize) -> PyResult<States> {
    let array = Real::new(states, "states")?;
    let shape = array.shape();
    let (count, single) = match shape[..] {
        [] if dimension == 1 => (1, true),
        [n] if dimension == 1 => (n, false),
        [d] if d == dimension => (1, true),
        [n, d] if d == dimension => (n, false),
        _ => {
            return Err(invalid(
                py,
                format!(
                    "states of shape {shape:?}; expected (N, {dimension}) or one state ({dimension},)"
                ),
            ));
        }
    };
    if let Some((index, value)) = array.first_non_finite() {
        return Err(invalid(
            py,
            format!("states{index:?} is {value}, not a finite number"),
        ));
    }
    Ok(States {
        values: array.to_vec(),
        count,
        single,
    })
}

/// Action indices from Python for `count` states: integers index the actions, floats are
/// action values (each must be one of `action_values`; rows `(N, D)` for actions of `D`
/// inputs).
fn read_actions(
    py: Python<'_>,
    actions: &Bound<'_, PyAny>,
    action_values: &ActionList,
    count: usize,
) -> PyResult<Vec<usize>> {
    let array = Real::new(actions, "actions")?;
    let shape = array.shape();
    let by_value = matches!(array, Real::F64(_) | Real::F32(_));
    let d = action_values.dimension();
    let expected = if by_value && d > 1 {
        vec![count, d]
    } else {
        vec![count]
    };
    let n: usize = shape.iter().product();
    let fits = if expected.len() == 1 {
        shape.len() <= 1 && n == count
    } else {
        shape == expected || (count == 1 && shape == [d])
    };
    if !fits {
        return Err(invalid(
            py,
            format!("actions of shape {shape:?} for {count} states; expected {expected:?}"),
        ));
    }
    let values = array.to_vec();
    let m = action_values.len();
    if by_value {
        return values
            .chunks(d)
            .map(|a| {
                action_values.iter().position(|v| v == a).ok_or_else(|| {
                    let shown = match a {
                        [one] => format!("{one}"),
                        many => format!("{many:?}"),
                    };
                    let known = values_text(action_values);
                    invalid(py, format!("action value {shown} is not one of {known}"))
                })
            })
            .collect();
    }
    values
        .iter()
        .map(|&a| {
            (a >= 0.0 && (a as usize) < m)
                .then_some(a as usize)
                .ok_or_else(|| {
                    invalid(
                        py,
                        format!("action index {a} is out of range ({m} actions)"),
                    )
                })
        })
        .collect()
}

/// A float64 answer: `(N, per...)`, or without the batch axis for one state.
fn answer(py: Python<'_>, values: Vec<f64>, states: &States, per: &[usize]) -> PyResult<Py<PyAny>> {
    if states.single && per.is_empty() {
        return Ok(values[0].into_pyobject(py)?.into_any().unbind());
    }
    let mut shape = if states.single {
        Vec::new()
    } else {
        vec![states.count]
    };
    shape.extend_from_slice(per);
    reals(py, &shape, values)
}

/// `f(states)` on the values read, with the interpreter released; the library's error as the
/// Python exception.
fn detached<T: Send>(
    py: Python<'_>,
    states: &States,
    f: impl FnOnce(&[f64]) -> rlcontrol::Result<T> + Send,
) -> PyResult<T> {
    let values = &states.values;
    py.detach(|| f(values)).py_err(py)
}

/// The library's serde form as plain Python values (what `to_dict()` gives).
fn plain<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| invalid(py, e.to_string()))?;
    to_python(py, &json)
}

/// `(restore, (kind, json))` for pickling: the library's serde JSON (exact floats).
fn reduce<'py, T: Serialize>(
    py: Python<'py>,
    kind: &str,
    value: &T,
) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
    let restore = py
        .import("rlcontrol._rlcontrol")?
        .getattr("_restore_learned")?;
    let text = serde_json::to_string(value).map_err(|e| invalid(py, e.to_string()))?;
    Ok((restore, (kind.to_string(), text)))
}

/// Rebuilds a pickled `QFunction`, `ValueFunction` or `Policy` from the library's JSON.
#[pyfunction]
#[pyo3(name = "_restore_learned")]
fn restore_learned(py: Python<'_>, kind: &str, text: &str) -> PyResult<Py<PyAny>> {
    let bad = |e: serde_json::Error| invalid(py, format!("invalid state of {kind}: {e}"));
    match kind {
        "QFunction" | "Policy" => {
            let policy: Policy = serde_json::from_str(text).map_err(bad)?;
            let inner = Arc::new(policy);
            if kind == "Policy" {
                Ok(Py::new(py, PyPolicy { inner })?.into_any())
            } else if inner.q().is_some() {
                Ok(Py::new(py, PyQFunction { inner })?.into_any())
            } else {
                Err(invalid(py, "invalid state of QFunction: an actor"))
            }
        }
        "ValueFunction" => {
            let v: LinearFunction = serde_json::from_str(text).map_err(bad)?;
            Ok(Py::new(py, PyValueFunction { inner: Arc::new(v) })?.into_any())
        }
        other => Err(invalid(py, format!("no learned object named {other:?}"))),
    }
}

/// Registers the classes (and `GymQFunction`, the name `rlcontrol.gym` knows the Q-function
/// class by).
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PyQFunction>()?;
    module.add("GymQFunction", module.getattr("QFunction")?)?;
    module.add_class::<PyValueFunction>()?;
    module.add_class::<PyPolicy>()?;
    module.add_class::<crate::rollouts::TrajectoryResult>()?;
    module.add_function(wrap_pyfunction!(restore_learned, module)?)?;
    Ok(())
}
