//! `GymQFunction`: a Q-function over a continuous observation and discrete actions, learned
//! online on a Gymnasium environment or fitted offline (fitted Q-iteration, LSPI) to samples
//! collected from one, callable from Python on one observation or a batch.

use numpy::{PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::approx::{ApproximatorSpec, QApproximator};
use rlcontrol::data::Samples;
use rlcontrol::experiment::{FitAlgorithm, FitDomain, FitExperiment, FittedQ, FittedScratch};
use rlcontrol::numeric::first_argmax;

use crate::arrays::{Real, array, reals};
use crate::errors::{IntoPy, invalid};
use crate::observer::run_detached;

/// A learned Q-function `Q(x, u)` of observations `x ∈ R^D` and discrete actions `u`.
#[pyclass(module = "rlcontrol", name = "GymQFunction", frozen)]
pub(crate) struct PyGymQFunction {
    q: FittedQ,
    dimension: usize,
}

impl PyGymQFunction {
    /// The function `q` of `dimension`-dimensional observations.
    pub(crate) fn new(q: FittedQ, dimension: usize) -> Self {
        PyGymQFunction { q, dimension }
    }

    /// The observations of `x` (one `(D,)` or a batch `(n, D)`) as rows, and whether it was one.
    fn rows(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, usize, bool)> {
        let values = Real::new(x, "x")?;
        let shape = values.shape();
        let d = self.dimension;
        let (n, single) = match shape[..] {
            [k] if k == d => (1, true),
            [n, k] if k == d => (n, false),
            _ => {
                return Err(invalid(
                    py,
                    format!("x has shape {shape:?}; expected ({d},) or (n, {d})"),
                ));
            }
        };
        let flat = values.to_vec();
        if let Some(v) = flat.iter().find(|v| !v.is_finite()) {
            return Err(invalid(py, format!("x holds {v}")));
        }
        Ok((flat, n, single))
    }

    fn all_values(&self, flat: &[f64], n: usize) -> Vec<f64> {
        let m = self.q.num_actions();
        let mut out = vec![0.0; n * m];
        let mut scratch = FittedScratch::default();
        if self.dimension == 0 {
            return out;
        }
        for (x, o) in flat
            .chunks_exact(self.dimension)
            .zip(out.chunks_exact_mut(m))
        {
            self.q.q_values(x, &mut scratch, o);
        }
        out
    }
}

#[pymethods]
impl PyGymQFunction {
    /// Number of discrete actions.
    #[getter]
    fn num_actions(&self) -> usize {
        self.q.num_actions()
    }

    /// Dimension `D` of the observations.
    #[getter]
    fn dimension(&self) -> usize {
        self.dimension
    }

    /// The kind of approximator: `linear`, `llr`, `extra-trees` or `rbf-policy`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.q.kind()
    }

    /// The parameters θ of a linear approximator (`θ[j·N + i]` for basis function `i` and
    /// action `j`), `None` for the others.
    #[getter]
    fn theta(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        match &self.q {
            FittedQ::Linear(q) => Ok(Some(reals(py, &[q.theta.len()], q.theta.clone())?)),
            _ => Ok(None),
        }
    }

    /// `Q(x, u)` for every action: `(A,)` for one observation `(D,)`, `(n, A)` for `(n, D)`.
    fn __call__(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let (flat, n, single) = self.rows(py, x)?;
        let m = self.q.num_actions();
        let values = py.detach(|| self.all_values(&flat, n));
        if single {
            reals(py, &[m], values)
        } else {
            reals(py, &[n, m], values)
        }
    }

    /// The greedy action (ties to the first): an int for one observation, int64 `(n,)` for a
    /// batch.
    fn greedy(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let (flat, n, single) = self.rows(py, x)?;
        let m = self.q.num_actions().max(1);
        let values = py.detach(|| self.all_values(&flat, n));
        let actions: Vec<i64> = values.chunks(m).map(|v| first_argmax(v) as i64).collect();
        if single {
            Ok(actions[0].into_pyobject(py)?.into_any().unbind())
        } else {
            array(py, &[n], actions)
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "GymQFunction(kind={:?}, dimension={}, num_actions={})",
            self.kind(),
            self.dimension,
            self.q.num_actions()
        )
    }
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
/// detached from the interpreter (Ctrl-C stops it). Returns a dict with `q` (a `GymQFunction`),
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
        actions: rlcontrol::mdp::ActionList::scalars((0..num_actions).map(|a| a as f64).collect()),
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
    out.set_item(
        "q",
        Bound::new(py, PyGymQFunction::new(fitted.q, dimension))?,
    )?;
    out.set_item("iterations", fitted.iterations)?;
    out.set_item("residuals", fitted.residuals)?;
    out.set_item("termination", fitted.termination.name())?;
    Ok(out)
}
