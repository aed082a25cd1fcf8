//! `QFunction`: a fitted or learned `Q̂(x, u_j)` over discrete actions — a linear
//! approximator, local linear regression or extra-trees — with the values of its actions,
//! callable on a batch of states in Rust with the interpreter released (on rayon for large
//! batches, with the same numbers), pickled through the library's serde JSON (exact floats)
//! and compared by contents; the reading of state and action batches that every learned
//! function shares.

use std::sync::Arc;

use pyo3::prelude::*;
use rayon::prelude::*;
use rlcontrol::approx::nonparametric::{ExtraTrees, Llr, LlrSettings};
use rlcontrol::approx::{
    AnyFeatures, ApproximatorSpec, Features, LinearQ, QApproximator, QRegressor, StateActions,
};
use rlcontrol::experiment::{FittedQ, FittedScratch};
use rlcontrol::mdp::ActionList;
use rlcontrol::numeric::first_argmax;
use serde::{Deserialize, Serialize};

use crate::actions::action_array;
use crate::arrays::{Real, reals};
use crate::errors::invalid;
use crate::policies::{PolicyInner, PyPolicy, json_value, reduce};
use crate::settings::to_python;

/// Batches of at least this many states are evaluated on rayon.
pub(crate) const PARALLEL_STATES: usize = 2048;

/// States per rayon task.
pub(crate) const CHUNK: usize = 256;

/// A linear basis as it was built: its specification over the state box `[low, high]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Basis {
    /// The approximator specification (a linear one).
    pub(crate) spec: ApproximatorSpec,
    /// Lower corner of the state box.
    pub(crate) low: Vec<f64>,
    /// Upper corner of the state box.
    pub(crate) high: Vec<f64>,
}

impl Basis {
    /// The features, built as the library builds them.
    pub(crate) fn build(&self) -> rlcontrol::Result<AnyFeatures> {
        self.spec.build(&self.low, &self.high)
    }
}

/// A Q-function as it is pickled.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum StoredQ {
    Linear {
        basis: Basis,
        actions: usize,
        theta: Vec<f64>,
    },
    Llr {
        settings: LlrSettings,
        dimension: usize,
        states: Vec<f64>,
        actions: Vec<usize>,
        values: Vec<f64>,
    },
    ExtraTrees {
        trees: ExtraTrees,
    },
    RbfPolicy {
        dimension: usize,
        num_actions: usize,
        centres: Vec<f64>,
        widths: Vec<f64>,
        actions: Vec<usize>,
    },
    /// An approximator this module cannot store (see `QInner::stored`).
    NotStorable {
        approximator: String,
    },
}

/// A fitted or learned Q-function with the values of its discrete actions.
#[derive(Debug, Clone)]
pub(crate) struct QInner {
    pub(crate) q: FittedQ,
    /// The basis of a linear approximator (what rebuilds its features).
    pub(crate) basis: Option<Basis>,
    /// The discrete actions `u_j` (one coordinate each for a one-input system).
    pub(crate) action_values: ActionList,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct StoredQFunction {
    q: StoredQ,
    action_values: ActionList,
}

impl QInner {
    pub(crate) fn dimension(&self) -> usize {
        self.q.dimension()
    }

    fn kind(&self) -> &'static str {
        self.q.kind()
    }

    pub(crate) fn stored(&self) -> StoredQFunction {
        let q = match &self.q {
            FittedQ::Linear(q) => StoredQ::Linear {
                basis: self.basis.clone().unwrap_or(Basis {
                    spec: ApproximatorSpec::OneHot,
                    low: Vec::new(),
                    high: Vec::new(),
                }),
                actions: q.actions,
                theta: q.theta.clone(),
            },
            FittedQ::Llr(llr) => {
                let inputs = llr.inputs();
                StoredQ::Llr {
                    settings: llr.settings().clone(),
                    dimension: inputs.dimension,
                    states: inputs.states.clone(),
                    actions: inputs.actions.clone(),
                    values: (0..llr.len())
                        .map(|i| llr.value(i).unwrap_or(0.0))
                        .collect(),
                }
            }
            FittedQ::Trees(trees) => StoredQ::ExtraTrees {
                trees: trees.clone(),
            },
            FittedQ::Policy(p) => StoredQ::RbfPolicy {
                dimension: p.dimension(),
                num_actions: rlcontrol::approx::QApproximator::num_actions(p),
                centres: p.centres().to_vec(),
                widths: p.widths().to_vec(),
                actions: p.actions().to_vec(),
            },
            // A network of the library's feature `neural`, which this module does not build
            // (the wheel is built without it): recorded by name, refused when restored.
            other => StoredQ::NotStorable {
                approximator: other.kind().to_string(),
            },
        };
        StoredQFunction {
            q,
            action_values: self.action_values.clone(),
        }
    }

    pub(crate) fn restore(stored: StoredQFunction) -> rlcontrol::Result<Self> {
        let (q, basis) = match stored.q {
            StoredQ::Linear {
                basis,
                actions,
                theta,
            } => {
                let features = basis.build()?;
                if features.len() * actions != theta.len() {
                    return Err(rlcontrol::Error::Shape(format!(
                        "{} parameters for {} features × {actions} actions",
                        theta.len(),
                        features.len()
                    )));
                }
                let q = LinearQ {
                    features,
                    actions,
                    theta,
                };
                (FittedQ::Linear(q), Some(basis))
            }
            StoredQ::Llr {
                settings,
                dimension,
                states,
                actions,
                values,
            } => {
                let mut llr = Llr::new(settings)?;
                let inputs = StateActions {
                    dimension,
                    states,
                    actions,
                };
                if !inputs.is_empty() {
                    llr.fit(&inputs, &values)?;
                }
                (FittedQ::Llr(llr), None)
            }
            StoredQ::ExtraTrees { trees } => (FittedQ::Trees(trees), None),
            StoredQ::RbfPolicy {
                dimension,
                num_actions,
                centres,
                widths,
                actions,
            } => {
                let policy = rlcontrol::offline::RbfPolicy::new(
                    dimension,
                    num_actions,
                    centres,
                    widths,
                    actions,
                )?;
                (FittedQ::Policy(policy), None)
            }
            StoredQ::NotStorable { approximator } => {
                return Err(rlcontrol::Error::Unsupported(format!(
                    "a stored {approximator} Q-function: this build cannot restore it"
                )));
            }
        };
        Ok(QInner {
            q,
            basis,
            action_values: stored.action_values,
        })
    }

    pub(crate) fn same(&self, other: &QInner) -> bool {
        let q = match (&self.q, &other.q) {
            (FittedQ::Linear(a), FittedQ::Linear(b)) => a == b,
            (FittedQ::Llr(a), FittedQ::Llr(b)) => a == b,
            (FittedQ::Trees(a), FittedQ::Trees(b)) => a == b,
            _ => false,
        };
        q && self.basis == other.basis && self.action_values == other.action_values
    }

    /// `Q̂(x_i, u_j)` for every state (rows of `dimension`) and action, row-major `(N, M)`.
    pub(crate) fn rows(&self, states: &[f64]) -> Vec<f64> {
        let (d, m) = (self.dimension().max(1), self.q.num_actions().max(1));
        let n = states.len() / d;
        let mut out = vec![0.0; n * m];
        let block = |out: &mut [f64], states: &[f64]| {
            let mut scratch = FittedScratch::default();
            for (row, x) in out.chunks_mut(m).zip(states.chunks(d)) {
                self.q.q_values(x, &mut scratch, row);
            }
        };
        if n >= PARALLEL_STATES {
            out.par_chunks_mut(m * CHUNK)
                .zip(states.par_chunks(d * CHUNK))
                .for_each(|(o, x)| block(o, x));
        } else {
            block(&mut out, states);
        }
        out
    }
}

/// States read from Python: `count` rows of the function's dimension.
pub(crate) struct States {
    pub(crate) values: Vec<f64>,
    pub(crate) count: usize,
    /// One state was given (not a batch): the answer drops the batch axis.
    pub(crate) single: bool,
}

/// Reads `(N, D)` states, one state `(D,)`, or for `D = 1` also `(N,)` and a scalar.
pub(crate) fn read_states(
    py: Python<'_>,
    states: &Bound<'_, PyAny>,
    dimension: usize,
) -> PyResult<States> {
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
pub(crate) fn answer(
    py: Python<'_>,
    values: Vec<f64>,
    states: &States,
    per: &[usize],
) -> PyResult<Py<PyAny>> {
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

/// A learned Q-function `Q̂(x, u_j)` over discrete actions.
#[pyclass(module = "rlcontrol", name = "QFunction", frozen)]
pub(crate) struct PyQFunction {
    pub(crate) inner: Arc<QInner>,
}

impl PyQFunction {
    /// Wraps a Q-function.
    pub(crate) fn new(q: FittedQ, basis: Option<Basis>, action_values: ActionList) -> Self {
        PyQFunction {
            inner: Arc::new(QInner {
                q,
                basis,
                action_values,
            }),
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
        let q = Arc::clone(&self.inner);
        let states = read_states(py, states, q.dimension())?;
        let m = q.q.num_actions();
        let chosen = match actions {
            Some(a) => Some(read_actions(py, a, &q.action_values, states.count)?),
            None => None,
        };
        let values = &states.values;
        let rows = py.detach(|| q.rows(values));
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
        let q = Arc::clone(&self.inner);
        let states = read_states(py, states, q.dimension())?;
        let m = q.q.num_actions().max(1);
        let values = &states.values;
        let best = py.detach(|| {
            q.rows(values)
                .chunks(m)
                .map(|row| row[first_argmax(row)])
                .collect::<Vec<f64>>()
        });
        answer(py, best, &states, &[])
    }

    /// The greedy policy `h(x) = argmax_u Q̂(x, u)` (ties to the first action).
    pub(crate) fn greedy(&self) -> PyPolicy {
        PyPolicy {
            inner: Arc::new(PolicyInner::Greedy(Arc::clone(&self.inner))),
        }
    }

    /// `linear`, `llr` or `extra-trees`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// The number of discrete actions `M`.
    #[getter]
    fn num_actions(&self) -> usize {
        self.inner.q.num_actions()
    }

    /// The values of the discrete actions, float64 `(M,)`; `(M, D)` for actions of `D`
    /// inputs (the robot arm's torque pairs).
    #[getter]
    fn action_values(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        action_array(py, &self.inner.action_values)
    }

    /// The parameters `θ` of a linear approximator (`θ[j·N + i]` for basis function `i` and
    /// action `j`), float64 `(N·M,)`; None for LLR and extra-trees.
    #[getter]
    fn theta(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        match &self.inner.q {
            FittedQ::Linear(q) => Ok(Some(reals(py, &[q.theta.len()], q.theta.clone())?)),
            _ => Ok(None),
        }
    }

    /// Everything the Q-function holds, as plain Python values.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &json_value(&self.inner.stored()))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyQFunction>()
            .is_ok_and(|o| o.get().inner.same(&self.inner))
    }

    fn __repr__(&self) -> String {
        format!(
            "QFunction(kind={:?}, dimension={}, action_values={})",
            self.inner.kind(),
            self.inner.dimension(),
            values_text(&self.inner.action_values)
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "QFunction", &self.inner.stored())
    }
}

/// The action values in a `repr`: `[-10.0, 0.0, 10.0]` as before for scalars,
/// `[(-1.5, -1), …]` for actions of several inputs.
pub(crate) fn values_text(actions: &ActionList) -> String {
    match actions.as_scalars() {
        Some(values) => format!("{values:?}"),
        None => actions.to_string(),
    }
}
