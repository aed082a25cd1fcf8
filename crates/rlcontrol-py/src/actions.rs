//! The discrete actions of a continuous system as Python gives and gets them: the `actions=`
//! keyword of every class ([`Actions`]: numbers for a one-input system, rows of numbers — a
//! list of lists or a 2-D array — for a system with several inputs, the robot arm's torque
//! pairs) and the arrays the classes return ([`action_array`], [`action_rows`]: `(M,)` for
//! scalar actions, `(M, D)` otherwise).

use pyo3::prelude::*;
use rlcontrol::mdp::ActionList;

use crate::arrays::reals;
use crate::errors::invalid;

/// The `actions=` keyword: a sequence of numbers (one input per action), or a sequence of
/// sequences / a 2-D array of numbers (one row per action, one column per input). A ragged
/// list, a mixture of numbers and rows, or a non-finite coordinate is an `InvalidInputError`
/// naming `actions`; an empty list is left to the library, which names what it needs.
#[derive(Debug, Clone)]
pub(crate) struct Actions(pub(crate) ActionList);

impl From<Actions> for ActionList {
    fn from(actions: Actions) -> Self {
        actions.0
    }
}

/// The text of a Python object, for messages.
fn repr(object: &Bound<'_, PyAny>) -> String {
    object
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

impl<'a, 'py> FromPyObject<'a, 'py> for Actions {
    type Error = PyErr;

    fn extract(object: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let py = object.py();
        let object = object.to_owned();
        let list = if let Ok(values) = object.extract::<Vec<f64>>() {
            ActionList::scalars(values)
        } else if let Ok(rows) = object.extract::<Vec<Vec<f64>>>() {
            ActionList::vectors(&rows).map_err(|_| {
                let lengths: Vec<usize> = rows.iter().map(Vec::len).collect();
                invalid(
                    py,
                    format!(
                        "actions {} are rows of {lengths:?} numbers; every action needs the same \
                         number (one per input of the system, at least 1)",
                        repr(&object)
                    ),
                )
            })?
        } else {
            return Err(invalid(
                py,
                format!(
                    "actions {} are neither numbers (one input) nor rows of numbers (one row per \
                     action, one column per input)",
                    repr(&object)
                ),
            ));
        };
        if let Some(v) = list.values().iter().find(|v| !v.is_finite()) {
            return Err(invalid(
                py,
                format!("actions must be finite numbers; {list} holds {v}"),
            ));
        }
        Ok(Actions(list))
    }
}

/// The actions as a float64 array: `(M,)` for scalar actions, `(M, D)` for actions of `D`
/// inputs.
pub(crate) fn action_array(py: Python<'_>, actions: &ActionList) -> PyResult<Py<PyAny>> {
    let shape = rows_shape(actions.len(), actions.dimension());
    reals(py, &shape, actions.values().to_vec())
}

/// The shape of `k` actions of `dimension` coordinates: `[k]` for scalars, else `[k, dimension]`.
pub(crate) fn rows_shape(k: usize, dimension: usize) -> Vec<usize> {
    if dimension <= 1 {
        vec![k]
    } else {
        vec![k, dimension]
    }
}

/// The actions as Python values: a list of floats for scalar actions, a list of lists of
/// floats otherwise.
pub(crate) fn action_rows(py: Python<'_>, actions: &ActionList) -> PyResult<Py<PyAny>> {
    match actions.as_scalars() {
        Some(values) => Ok(values.into_pyobject(py)?.into_any().unbind()),
        None => {
            let rows: Vec<Vec<f64>> = actions.iter().map(<[f64]>::to_vec).collect();
            Ok(rows.into_pyobject(py)?.into_any().unbind())
        }
    }
}

/// The scalar values of `actions` for what holds one number per action (`what`: the library's
/// sample files); an `InvalidInputError` naming `what` for actions of several inputs.
pub(crate) fn scalar_values<'a>(
    py: Python<'_>,
    actions: &'a ActionList,
    what: &str,
) -> PyResult<&'a [f64]> {
    actions.as_scalars().ok_or_else(|| {
        invalid(
            py,
            format!(
                "{what} hold one number per action; these actions {actions} have {} inputs each",
                actions.dimension()
            ),
        )
    })
}

/// The action values in a `repr`: `[-10.0, 0.0, 10.0]` for scalars, `[(-1.5, -1), …]` for
/// actions of several inputs.
pub(crate) fn values_text(actions: &ActionList) -> String {
    match actions.as_scalars() {
        Some(values) => format!("{values:?}"),
        None => actions.to_string(),
    }
}
