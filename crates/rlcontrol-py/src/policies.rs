//! The learned functions besides Q (in `q_function.rs`): `ValueFunction` (a critic's
//! `V̂(x) = φ(x)ᵀθ`) and `Policy` (greedy in a Q-function, or an actor `sat(φ(x)ᵀϑ)`). Each is
//! callable on a batch of states, evaluated in Rust with the interpreter released (on rayon
//! for large batches, with the same numbers); each pickles through the library's serde JSON
//! (exact floats) and compares by contents. `Policy.rollout` simulates a policy on a built-in
//! system (`rollouts.rs`).

use std::sync::Arc;

use pyo3::prelude::*;
use rayon::prelude::*;
use rlcontrol::approx::{AnyFeatures, Features, QApproximator, SparseFeatures};
use rlcontrol::numeric::first_argmax;
use serde::{Deserialize, Serialize};

use crate::arrays::{index_array, reals};
use crate::errors::{IntoPy, invalid};
use crate::q_function::{
    Basis, CHUNK, PARALLEL_STATES, PyQFunction, QInner, StoredQFunction, answer, read_states,
};
use crate::settings::to_python;

/// `(restore, (kind, json))` for pickling.
pub(crate) fn reduce<'py, T: Serialize>(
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

pub(crate) fn json_value<T: Serialize>(value: &T) -> serde_json::Value {
    serde_json::to_value(value).unwrap_or(serde_json::Value::Null)
}

/// A linear function `φ(x)ᵀθ` of one output (an actor's output or a critic's value).
#[derive(Debug, Clone)]
pub(crate) struct LinearFunction {
    pub(crate) basis: Basis,
    pub(crate) features: AnyFeatures,
    pub(crate) theta: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct StoredLinear {
    basis: Basis,
    theta: Vec<f64>,
}

impl LinearFunction {
    /// `φ(x)ᵀθ` on `basis` (its features built here).
    pub(crate) fn new(basis: Basis, theta: Vec<f64>) -> rlcontrol::Result<Self> {
        let features = basis.build()?;
        if features.len() != theta.len() {
            return Err(rlcontrol::Error::Shape(format!(
                "{} parameters for {} features",
                theta.len(),
                features.len()
            )));
        }
        Ok(LinearFunction {
            basis,
            features,
            theta,
        })
    }

    fn stored(&self) -> StoredLinear {
        StoredLinear {
            basis: self.basis.clone(),
            theta: self.theta.clone(),
        }
    }

    fn same(&self, other: &LinearFunction) -> bool {
        self.basis == other.basis && self.theta == other.theta
    }

    fn dimension(&self) -> usize {
        self.features.dimension()
    }

    pub(crate) fn value(&self, x: &[f64], scratch: &mut SparseFeatures) -> f64 {
        self.features.eval(x, scratch);
        scratch.dot(&self.theta, 0)
    }

    /// `φ(x_i)ᵀθ`, then `map`, for every state.
    fn values(&self, states: &[f64], map: impl Fn(f64) -> f64 + Sync) -> Vec<f64> {
        let d = self.dimension().max(1);
        let n = states.len() / d;
        let mut out = vec![0.0; n];
        let block = |out: &mut [f64], states: &[f64]| {
            let mut scratch = SparseFeatures::default();
            for (slot, x) in out.iter_mut().zip(states.chunks(d)) {
                *slot = map(self.value(x, &mut scratch));
            }
        };
        if n >= PARALLEL_STATES {
            out.par_chunks_mut(CHUNK)
                .zip(states.par_chunks(d * CHUNK))
                .for_each(|(o, x)| block(o, x));
        } else {
            block(&mut out, states);
        }
        out
    }
}

/// A learned state-value function `V̂(x) = φ(x)ᵀθ` (actor-critic's critic).
#[pyclass(module = "rlcontrol", name = "ValueFunction", frozen)]
pub(crate) struct PyValueFunction {
    pub(crate) inner: Arc<LinearFunction>,
}

#[pymethods]
impl PyValueFunction {
    /// `V̂(x)`, float64 `(N,)` (a float for one state).
    fn __call__(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let v = Arc::clone(&self.inner);
        let states = read_states(py, states, v.dimension())?;
        let values = &states.values;
        let out = py.detach(|| v.values(values, |y| y));
        answer(py, out, &states, &[])
    }

    /// The parameters `θ`, float64 `(N,)`.
    #[getter]
    fn theta(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        reals(py, &[self.inner.theta.len()], self.inner.theta.clone())
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// The basis and parameters as plain Python values.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &json_value(&self.inner.stored()))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyValueFunction>()
            .is_ok_and(|o| o.get().inner.same(&self.inner))
    }

    fn __repr__(&self) -> String {
        format!("ValueFunction(basis={:?})", self.inner.basis.spec.name())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "ValueFunction", &self.inner.stored())
    }
}

/// What a policy computes.
#[derive(Debug)]
pub(crate) enum PolicyInner {
    /// `h(x) = argmax_j Q̂(x, u_j)` (ties to the first action), applied as its action value.
    Greedy(Arc<QInner>),
    /// `h(x) = sat(φ(x)ᵀϑ)` into `[low, high]`.
    Actor {
        actor: Box<LinearFunction>,
        low: f64,
        high: f64,
    },
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum StoredPolicy {
    Greedy {
        q: StoredQFunction,
    },
    Actor {
        actor: StoredLinear,
        low: f64,
        high: f64,
    },
}

impl PolicyInner {
    fn stored(&self) -> StoredPolicy {
        match self {
            PolicyInner::Greedy(q) => StoredPolicy::Greedy { q: q.stored() },
            PolicyInner::Actor { actor, low, high } => StoredPolicy::Actor {
                actor: actor.stored(),
                low: *low,
                high: *high,
            },
        }
    }

    fn restore(stored: StoredPolicy) -> rlcontrol::Result<Self> {
        Ok(match stored {
            StoredPolicy::Greedy { q } => PolicyInner::Greedy(Arc::new(QInner::restore(q)?)),
            StoredPolicy::Actor { actor, low, high } => PolicyInner::Actor {
                actor: Box::new(LinearFunction::new(actor.basis, actor.theta)?),
                low,
                high,
            },
        })
    }

    fn same(&self, other: &PolicyInner) -> bool {
        match (self, other) {
            (PolicyInner::Greedy(a), PolicyInner::Greedy(b)) => a.same(b),
            (
                PolicyInner::Actor { actor, low, high },
                PolicyInner::Actor {
                    actor: a,
                    low: l,
                    high: h,
                },
            ) => actor.same(a) && low == l && high == h,
            _ => false,
        }
    }

    fn dimension(&self) -> usize {
        match self {
            PolicyInner::Greedy(q) => q.dimension(),
            PolicyInner::Actor { actor, .. } => actor.dimension(),
        }
    }

    /// The greedy action indices of every state.
    fn indices(q: &QInner, states: &[f64]) -> Vec<usize> {
        let m = q.q.num_actions().max(1);
        q.rows(states).chunks(m).map(first_argmax).collect()
    }

    /// Coordinates of each action the policy applies (1 for an actor).
    pub(crate) fn inputs(&self) -> usize {
        match self {
            PolicyInner::Greedy(q) => q.action_values.dimension(),
            PolicyInner::Actor { .. } => 1,
        }
    }

    /// The applied action of every state, coordinates one after the other.
    fn actions(&self, states: &[f64]) -> Vec<f64> {
        match self {
            PolicyInner::Greedy(q) => Self::indices(q, states)
                .into_iter()
                .flat_map(|u| q.action_values.get(u).iter().copied())
                .collect(),
            PolicyInner::Actor { actor, low, high } => {
                actor.values(states, |y| y.clamp(*low, *high))
            }
        }
    }
}

/// A policy learned by an approximate method: greedy in a Q-function, or an actor.
#[pyclass(module = "rlcontrol", name = "Policy", frozen)]
pub(crate) struct PyPolicy {
    pub(crate) inner: Arc<PolicyInner>,
}

impl PyPolicy {
    /// The actor `sat(φ(x)ᵀϑ)` into `[low, high]`.
    pub(crate) fn actor(actor: LinearFunction, low: f64, high: f64) -> Self {
        PyPolicy {
            inner: Arc::new(PolicyInner::Actor {
                actor: Box::new(actor),
                low,
                high,
            }),
        }
    }
}

#[pymethods]
impl PyPolicy {
    /// The action the policy applies in each state (an action value), float64 `(N,)` (a
    /// float for one state); `(N, D)` (`(D,)` for one state) for actions of `D` inputs.
    fn __call__(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let policy = Arc::clone(&self.inner);
        let states = read_states(py, states, policy.dimension())?;
        let values = &states.values;
        let actions = py.detach(|| policy.actions(values));
        let inputs = match policy.inputs() {
            1 => Vec::new(),
            d => vec![d],
        };
        answer(py, actions, &states, &inputs)
    }

    /// The greedy action indices, int64 `(N,)` (an int for one state); only for a greedy
    /// policy (an actor's actions are continuous).
    fn indices(&self, py: Python<'_>, states: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let PolicyInner::Greedy(q) = &*self.inner else {
            return Err(invalid(
                py,
                "an actor's actions are continuous: it has no action indices",
            ));
        };
        let q = Arc::clone(q);
        let states = read_states(py, states, q.dimension())?;
        let values = &states.values;
        let indices = py.detach(|| PolicyInner::indices(&q, values));
        if states.single {
            return Ok(indices[0].into_pyobject(py)?.into_any().unbind());
        }
        index_array(py, &[states.count], indices)
    }

    /// `greedy` or `actor`.
    #[getter]
    fn kind(&self) -> &'static str {
        match &*self.inner {
            PolicyInner::Greedy(_) => "greedy",
            PolicyInner::Actor { .. } => "actor",
        }
    }

    /// The state dimension `D`.
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    /// The Q-function a greedy policy maximizes (None for an actor).
    #[getter]
    fn q(&self) -> Option<PyQFunction> {
        match &*self.inner {
            PolicyInner::Greedy(q) => Some(PyQFunction {
                inner: Arc::clone(q),
            }),
            PolicyInner::Actor { .. } => None,
        }
    }

    /// Simulates the policy on `system` (a continuous `System`, or a `FiniteMdp` seen as the
    /// one-dimensional system of its state indices) from `initial` (default: the system's test
    /// state) for `steps` steps (default: the test trajectory's length; 100 for a FiniteMdp),
    /// stopping at a terminal state.
    #[pyo3(signature = (system, initial=None, steps=None))]
    fn rollout(
        &self,
        py: Python<'_>,
        system: &Bound<'_, PyAny>,
        initial: Option<&Bound<'_, PyAny>>,
        steps: Option<usize>,
    ) -> PyResult<crate::rollouts::TrajectoryResult> {
        crate::rollouts::rollout_policy(py, &self.inner, system, initial, steps)
    }

    /// Everything the policy holds, as plain Python values.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &json_value(&self.inner.stored()))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyPolicy>()
            .is_ok_and(|o| o.get().inner.same(&self.inner))
    }

    fn __repr__(&self) -> String {
        match &*self.inner {
            PolicyInner::Greedy(q) => {
                format!(
                    "Policy(greedy, action_values={})",
                    crate::q_function::values_text(&q.action_values)
                )
            }
            PolicyInner::Actor { low, high, .. } => {
                format!("Policy(actor, bounds=({low}, {high}))")
            }
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        reduce(py, "Policy", &self.inner.stored())
    }
}

/// Rebuilds a pickled `QFunction`, `ValueFunction` or `Policy` from its JSON.
#[pyfunction]
#[pyo3(name = "_restore_learned")]
pub(crate) fn restore_learned(py: Python<'_>, kind: &str, text: &str) -> PyResult<Py<PyAny>> {
    let bad = |e: serde_json::Error| invalid(py, format!("invalid state of {kind}: {e}"));
    match kind {
        "QFunction" => {
            let stored: StoredQFunction = serde_json::from_str(text).map_err(bad)?;
            let inner = Arc::new(QInner::restore(stored).py_err(py)?);
            Ok(Py::new(py, PyQFunction { inner })?.into_any())
        }
        "ValueFunction" => {
            let stored: StoredLinear = serde_json::from_str(text).map_err(bad)?;
            let inner = Arc::new(LinearFunction::new(stored.basis, stored.theta).py_err(py)?);
            Ok(Py::new(py, PyValueFunction { inner })?.into_any())
        }
        "Policy" => {
            let stored: StoredPolicy = serde_json::from_str(text).map_err(bad)?;
            let inner = Arc::new(PolicyInner::restore(stored).py_err(py)?);
            Ok(Py::new(py, PyPolicy { inner })?.into_any())
        }
        other => Err(invalid(py, format!("no learned object named {other:?}"))),
    }
}

/// Registers the classes.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PyQFunction>()?;
    module.add_class::<PyValueFunction>()?;
    module.add_class::<PyPolicy>()?;
    module.add_class::<crate::rollouts::TrajectoryResult>()?;
    module.add_function(wrap_pyfunction!(restore_learned, module)?)?;
    Ok(())
}
