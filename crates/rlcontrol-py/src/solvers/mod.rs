//! The exact DP solvers: one settings class each (constructed from keywords that mirror the
//! library's settings and defaults) with a `solve` method that runs the library's solver with
//! the interpreter released and returns a result class of NumPy arrays.
//!
//! | file | holds |
//! |---|---|
//! | `exact.rs` | Q-iteration, policy evaluation and iteration, policy search |
//! | `value_methods.rs` | value iteration, relative value iteration, modified policy iteration, finite horizon |
//! | `evaluation_keywords.rs` | the flat keywords of an evaluation method |
//! | `mod.rs` | array helpers of the results, registration, unpickling of these classes |

mod evaluation_keywords;
mod exact;
mod value_methods;

use pyo3::prelude::*;
use rlcontrol::tabular::QTable;
use serde_json::{Map, Value};

use crate::arrays::{index_vector, q_array, vector};
use crate::arrays::{indices, reals};
use crate::errors::invalid;
use crate::settings::serialized;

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

/// Rebuilds pickled settings of these classes.
pub(crate) fn restore(
    py: Python<'_>,
    name: &str,
    text: &str,
    given: &[String],
) -> Option<PyResult<Py<PyAny>>> {
    exact::restore(py, name, text, given).or_else(|| value_methods::restore(py, name, text, given))
}
