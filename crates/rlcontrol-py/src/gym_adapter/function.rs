//! The Q-functions of the Gymnasium adapter: the package's `QFunction` (also known as
//! `GymQFunction`) over the action indices of a `Discrete` action space, learned online
//! (`learn.rs`) or fitted here offline (fitted Q-iteration, LSPI) to samples collected from an
//! environment.

use numpy::{PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::approx::ApproximatorSpec;
use rlcontrol::data::Samples;
use rlcontrol::experiment::{FitAlgorithm, FitDomain, FitExperiment, FittedQ};
use rlcontrol::mdp::ActionList;

use crate::arrays::Real;
use crate::errors::{IntoPy, invalid};
use crate::learned::PyQFunction;
use crate::observer::run_detached;

/// The actions `0 … n−1` as the values of their indices.
fn indices(n: usize) -> ActionList {
    ActionList::scalars((0..n).map(|a| a as f64).collect())
}

/// `q` as the Python class, its actions the indices `0 … M−1`.
pub(crate) fn q_function(py: Python<'_>, q: FittedQ) -> PyResult<Py<PyAny>> {
    let m = rlcontrol::approx::QApproximator::num_actions(&q);
    let function = PyQFunction::new(q, indices(m)).py_err(py)?;
    Ok(Bound::new(py, function)?.into_any().unbind())
}

/// Reads an array of `n·width` reals named `name`.
fn reals_of(py: Python<'_>, x: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let values = Real::new(x, name)?.to_vec();
    if values.len() != len {
        return Err(invalid(
            py,
            format!("{name} has {} values; expected {len}", values.len()),
        ));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(invalid(py, format!("{name} holds {v}")));
    }
    Ok(values)
}

/// Fits a Q-function to samples `(x, u, r, x', terminal)` by fitted Q-iteration or LSPI (the
/// JSON `algorithm`, with its `kind`) with the JSON `approximator` over the box `[low, high]`,
/// detached from the interpreter (Ctrl-C stops it). Returns a dict with `q` (a `QFunction`),
/// `iterations`, `residuals` and `termination`.
#[pyfunction]
#[pyo3(name = "_gym_fit", signature = (x, u, r, x_next, terminal, *, algorithm, approximator, low, high, gamma, num_actions))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gym_fit<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    x_next: &Bound<'py, PyAny>,
    terminal: &Bound<'py, PyAny>,
    algorithm: &str,
    approximator: &str,
    low: Vec<f64>,
    high: Vec<f64>,
    gamma: f64,
    num_actions: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let dimension = low.len();
    if dimension == 0 || high.len() != dimension {
        return Err(invalid(
            py,
            "low and high must have the same positive length",
        ));
    }
    let actions: PyReadonlyArrayDyn<'_, i64> = u
        .extract()
        .map_err(|_| invalid(py, "u must be an int64 array of action indices"))?;
    let actions = actions
        .to_vec()
        .map_err(|_| invalid(py, "u must be contiguous"))?;
    let n = actions.len();
    if let Some(a) = actions
        .iter()
        .find(|&&a| a < 0 || a as usize >= num_actions)
    {
        return Err(invalid(
            py,
            format!("u holds {a}, outside Discrete({num_actions})"),
        ));
    }
    let terminal: PyReadonlyArrayDyn<'_, bool> = terminal
        .extract()
        .map_err(|_| invalid(py, "terminal must be a bool array"))?;
    let terminal = terminal
        .to_vec()
        .map_err(|_| invalid(py, "terminal must be contiguous"))?;
    if terminal.len() != n {
        return Err(invalid(
            py,
            format!("terminal has {} values; expected {n}", terminal.len()),
        ));
    }
    let samples = Samples {
        dimension,
        states: reals_of(py, x, "x", n * dimension)?,
        actions: actions.iter().map(|&a| a as usize).collect(),
        rewards: reals_of(py, r, "r", n)?,
        next_states: reals_of(py, x_next, "x_next", n * dimension)?,
        terminal,
    };
    let algorithm: FitAlgorithm =
        serde_json::from_str(algorithm).map_err(|e| invalid(py, format!("algorithm: {e}")))?;
    let approximator: ApproximatorSpec = serde_json::from_str(approximator)
        .map_err(|e| invalid(py, format!("approximator: {e}")))?;
    let experiment = FitExperiment {
        name: None,
        system: "gymnasium".into(),
        actions: indices(num_actions),
        algorithm,
        approximator,
        samples: Default::default(),
        evaluation_steps: 1,
    };
    let domain = FitDomain {
        low,
        high,
        gamma,
        actions: num_actions,
    };
    let fitted = run_detached(py, None, |watcher| {
        experiment.fit_samples(samples, &domain, watcher)
    })?
    .py_err(py)?;
    let out = PyDict::new(py);
    out.set_item("q", q_function(py, fitted.q)?)?;
    out.set_item("iterations", fitted.iterations)?;
    out.set_item("residuals", fitted.residuals)?;
    out.set_item("termination", fitted.termination.name())?;
    Ok(out)
}
