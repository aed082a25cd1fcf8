//! The exact DP solvers: one settings class each (constructed from keywords that mirror the
//! library's settings and defaults) with a `solve` method that runs the library's solver with
//! the interpreter released and returns a result class of NumPy arrays.
//!
//! | file | holds |
//! |---|---|
//! | `exact.rs` | Q-iteration, policy evaluation and iteration, policy search |
//! | `value_methods.rs` | value iteration, relative value iteration, modified policy iteration, finite horizon |
//! | `evaluation_keywords.rs` | the flat keywords of an evaluation method |
//! | `mod.rs` | array helpers of the results, registration, unpickling of every settings class |

mod evaluation_keywords;
mod exact;
mod value_methods;

use pyo3::prelude::*;
use rlcontrol::tabular::QTable;
use serde_json::{Map, Value};

use crate::arrays::{index_array, indices, reals};
use crate::errors::invalid;

/// The serde object of `settings`.
pub(crate) fn serialized<S: serde::Serialize>(settings: &S) -> Map<String, Value> {
    match serde_json::to_value(settings) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    }
}

/// `view` with the keys in `order` first, in that order.
pub(crate) fn ordered(mut view: Map<String, Value>, order: &[&str]) -> Map<String, Value> {
    let mut out = Map::new();
    for key in order {
        if let Some(v) = view.remove(*key) {
            out.insert((*key).to_string(), v);
        }
    }
    out.extend(view);
    out
}

/// A Q-table as a `(S, A)` array (its values moved, not copied).
pub(crate) fn q_array(py: Python<'_>, q: QTable) -> PyResult<Py<PyAny>> {
    let shape = [q.num_states(), q.num_actions()];
    reals(py, &shape, q.into_values())
}

/// Q-tables as one `(L, S, A)` array.
pub(crate) fn q_stack(
    py: Python<'_>,
    tables: &[QTable],
    states: usize,
    actions: usize,
) -> PyResult<Py<PyAny>> {
    let mut values = Vec::with_capacity(tables.len() * states * actions);
    for q in tables {
        values.extend_from_slice(q.values());
    }
    reals(py, &[tables.len(), states, actions], values)
}

/// A vector of reals as a 1-D array.
pub(crate) fn vector(py: Python<'_>, values: Vec<f64>) -> PyResult<Py<PyAny>> {
    let n = values.len();
    reals(py, &[n], values)
}

/// A vector of indices as a 1-D int64 array.
pub(crate) fn index_vector(py: Python<'_>, values: &[usize]) -> PyResult<Py<PyAny>> {
    index_array(py, &[values.len()], values.iter().copied())
}

/// A policy given from Python: one action index per state of `mdp`.
fn policy_of(py: Python<'_>, policy: &Bound<'_, PyAny>, states: usize) -> PyResult<Vec<usize>> {
    let (shape, values) = indices(policy, "policy")?;
    if shape.len() != 1 {
        return Err(invalid(
            py,
            format!(
                "policy has {} dimensions; expected one action per state ({states},)",
                shape.len()
            ),
        ));
    }
    Ok(values)
}

/// Registers the solver classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    exact::register(module)?;
    value_methods::register(module)
}

/// Rebuilds pickled settings of any settings class of the package (what unpickling calls):
/// the class name, the library's JSON and the keywords the user gave (none for a pickle of an
/// older version, which did not say).
#[pyfunction]
#[pyo3(name = "_restore_settings", signature = (name, text, given=None))]
pub(crate) fn restore_settings(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: Option<Vec<String>>,
) -> PyResult<Py<PyAny>> {
    let given = &given.unwrap_or_default()[..];
    crate::planning::restore(py, name, text, given)
        .or_else(|| exact::restore(py, name, text, given))
        .or_else(|| value_methods::restore(py, name, text, given))
        .or_else(|| crate::learning::restore(py, name, text, given))
        .or_else(|| crate::online::restore(py, name, text, given))
        .or_else(|| crate::offline::restore(py, name, text, given))
        .unwrap_or_else(|| Err(invalid(py, format!("no settings class named {name:?}"))))
}
