//! `FiniteMdp`: the library's finite MDP, built from NumPy or SciPy arrays in MDPToolbox's
//! layouts ([`layouts`]), read from and written to the library's files, compared and pickled.
//!
//! The expected reward of `(s, a)` is `Σ_t P[a][s, t] R[a][s, t]`, or `R[s, a]` (`R[s]`)
//! itself. Zero probabilities are dropped, so the model is stored sparsely whatever the input;
//! a float32 `P` has its rows renormalized as the library's `.npz` reader does.

mod layouts;

use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};
use rlcontrol::mdp::{ActionLabel, FiniteMdp, TransitionTable};

use crate::arrays::{self, Real, index_array, indices, reals};
use crate::errors::{IntoPy, invalid, to_py};

/// Largest number of elements of the dense `P` the `P` property makes (2 GiB of float64).
const MAX_DENSE_ELEMENTS: usize = 1 << 28;

/// A finite MDP of the library.
///
/// Build one with `FiniteMdp.from_arrays(P, R, gamma)` (MDPToolbox's layouts),
/// `FiniteMdp.read(path)` (the library's `.npz` and JSON files) or
/// `rlcontrol.systems.build("forest:states=10")`.
#[pyclass(module = "rlcontrol", name = "FiniteMdp", frozen)]
pub(crate) struct PyFiniteMdp {
    pub(crate) inner: FiniteMdp,
    /// The name of the built-in system it came from.
    pub(crate) name: Option<String>,
}

impl PyFiniteMdp {
    pub(crate) fn new(inner: FiniteMdp, name: Option<String>) -> Self {
        PyFiniteMdp { inner, name }
    }
}

/// Action labels from Python: strings are names, numbers are values.
fn action_labels(py: Python<'_>, names: &Bound<'_, PyAny>) -> PyResult<Vec<ActionLabel>> {
    let mut labels = Vec::new();
    for item in names.try_iter()? {
        let item = item?;
        if let Ok(s) = item.cast::<PyString>() {
            labels.push(ActionLabel::Name(s.to_str()?.to_string()));
        } else if let Ok(v) = item.extract::<f64>() {
            labels.push(ActionLabel::Value(v));
        } else {
            return Err(invalid(
                py,
                format!(
                    "action name {} is neither a string nor a number",
                    item.repr()?
                ),
            ));
        }
    }
    Ok(labels)
}

/// Declares terminal states, names and labels on a model.
fn decorate(
    py: Python<'_>,
    mdp: FiniteMdp,
    terminal: Option<&Bound<'_, PyAny>>,
    state_names: Option<Vec<String>>,
    action_names: Option<&Bound<'_, PyAny>>,
) -> PyResult<FiniteMdp> {
    let mut mdp = mdp;
    if let Some(terminal) = terminal {
        let (_, states) = indices(terminal, "terminal")?;
        mdp = mdp.with_terminal_states(&states).py_err(py)?;
    }
    if let Some(names) = state_names {
        mdp = mdp.with_state_names(names).py_err(py)?;
    }
    if let Some(names) = action_names {
        mdp = mdp
            .with_action_labels(action_labels(py, names)?)
            .py_err(py)?;
    }
    Ok(mdp)
}

/// The state of a pickled model: sizes, discount, the compressed table and the decorations.
type State = (
    usize,
    usize,
    f64,
    Table,
    Vec<usize>,
    Vec<usize>,
    usize,
    Option<Vec<String>>,
    Option<Py<PyAny>>,
    Option<String>,
);

/// The pickled table: row offsets, successors, probabilities, rewards and the expected reward
/// of every row (which may be given exactly rather than summed).
type Table = (Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>);

#[pymethods]
impl PyFiniteMdp {
    /// A finite MDP from MDPToolbox-layout arrays (see the class documentation).
    #[staticmethod]
    #[pyo3(signature = (P, R, gamma, terminal=None, state_names=None, action_names=None))]
    #[allow(non_snake_case)]
    fn from_arrays(
        py: Python<'_>,
        P: &Bound<'_, PyAny>,
        R: &Bound<'_, PyAny>,
        gamma: crate::arguments::Gamma,
        terminal: Option<&Bound<'_, PyAny>>,
        state_names: Option<Vec<String>>,
        action_names: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mdp = layouts::model_from_arrays(py, P, R, gamma.0)?;
        let mdp = decorate(py, mdp, terminal, state_names, action_names)?;
        Ok(PyFiniteMdp::new(mdp, None))
    }

    /// Reads a model from a `.npz` (MDPToolbox layout) or `.json` (sparse) file; `gamma`
    /// overrides the file's discount factor.
    #[staticmethod]
    #[pyo3(signature = (path, gamma=None))]
    fn read(
        py: Python<'_>,
        path: std::path::PathBuf,
        gamma: Option<crate::arguments::Gamma>,
    ) -> PyResult<Self> {
        let gamma = gamma.map(|g| g.0);
        let mdp = py
            .detach(|| rlcontrol::files::read_mdp(&path, gamma))
            .py_err(py)?;
        Ok(PyFiniteMdp::new(mdp, None))
    }

    /// Writes the model to a `.npz` or `.json` file (by extension), atomically; an existing
    /// file is replaced only with `overwrite`.
    #[pyo3(signature = (path, overwrite=false))]
    fn write(&self, py: Python<'_>, path: std::path::PathBuf, overwrite: bool) -> PyResult<()> {
        py.detach(|| {
            rlcontrol::files::write_replacing(&path, overwrite, |p| {
                rlcontrol::files::write_mdp(&self.inner, p)
            })
        })
        .py_err(py)
    }

    /// The same model with discount factor `gamma`.
    fn with_gamma(&self, py: Python<'_>, gamma: crate::arguments::Gamma) -> PyResult<Self> {
        let gamma = gamma.0;
        let mdp = self.inner.clone().with_gamma(gamma).py_err(py)?;
        Ok(PyFiniteMdp::new(mdp, self.name.clone()))
    }

    /// Number of states `S`.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }

    /// Number of actions `A`.
    #[getter]
    fn num_actions(&self) -> usize {
        self.inner.num_actions()
    }

    /// Number of stored transitions `(s, a, s')` of positive probability.
    #[getter]
    fn num_transitions(&self) -> usize {
        self.inner.num_entries()
    }

    /// The discount factor `γ`.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma()
    }

    /// Whether every state-action pair has a single successor.
    #[getter]
    fn is_deterministic(&self) -> bool {
        self.inner.is_deterministic()
    }

    /// The name of the built-in system the model came from, or None.
    #[getter]
    fn name(&self) -> Option<String> {
        self.name.clone()
    }

    /// The transition probabilities as a new dense float64 array of shape `(A, S, S)`.
    #[getter]
    #[allow(non_snake_case)]
    fn P(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (s, a) = (self.inner.num_states(), self.inner.num_actions());
        let elements = a.checked_mul(s).and_then(|n| n.checked_mul(s));
        let elements = match elements {
            Some(n) if n <= MAX_DENSE_ELEMENTS => n,
            _ => {
                return Err(to_py(
                    py,
                    rlcontrol::Error::TooLarge {
                        what: "a dense P".into(),
                        detail: format!(
                            "{a} × {s} × {s} values exceed the limit of {MAX_DENSE_ELEMENTS}"
                        ),
                    },
                ));
            }
        };
        let mut p = vec![0.0; elements];
        for x in 0..s {
            for u in 0..a {
                let row = self.inner.row(x, u);
                for (&next, &probability) in row.next.iter().zip(row.probability) {
                    p[(u * s + x) * s + next as usize] += probability;
                }
            }
        }
        reals(py, &[a, s, s], p)
    }

    /// The expected rewards `Σ_s' P[a, s, s'] R[a, s, s']` as a new float64 array `(S, A)`.
    #[getter]
    #[allow(non_snake_case)]
    fn R(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (s, a) = (self.inner.num_states(), self.inner.num_actions());
        let mut r = Vec::with_capacity(s * a);
        for x in 0..s {
            for u in 0..a {
                r.push(self.inner.expected_reward(x, u));
            }
        }
        reals(py, &[s, a], r)
    }

    /// The indices of the terminal states (int64).
    #[getter]
    fn terminal(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let terminal: Vec<usize> = terminal_states(&self.inner);
        index_array(py, &[terminal.len()], terminal)
    }

    /// The indices of the states episodes start in (int64).
    #[getter]
    fn initial_states(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let initial = self.inner.initial_states();
        index_array(py, &[initial.len()], initial.iter().copied())
    }

    /// The state names, or None.
    #[getter]
    fn state_names(&self) -> Option<Vec<String>> {
        self.inner.state_names().map(<[String]>::to_vec)
    }

    /// The action names as shown (`'wait'`, `'-1'`, `'+1'`), or None.
    #[getter]
    fn action_names(&self) -> Option<Vec<String>> {
        self.inner
            .action_labels()
            .map(|labels| labels.iter().map(ToString::to_string).collect())
    }

    fn __repr__(&self) -> String {
        let kind = if self.inner.is_deterministic() {
            "deterministic"
        } else {
            "stochastic"
        };
        let name = match &self.name {
            Some(n) => format!("{n:?}, "),
            None => String::new(),
        };
        format!(
            "FiniteMdp({name}states={}, actions={}, transitions={}, gamma={}, {kind})",
            self.inner.num_states(),
            self.inner.num_actions(),
            self.inner.num_entries(),
            self.inner.gamma()
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyFiniteMdp>() {
            Ok(other) => other.get().inner == self.inner,
            Err(_) => false,
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (State,))> {
        let restore = py
            .import("rlcontrol._rlcontrol")?
            .getattr("_restore_finite_mdp")?;
        Ok((restore, (state(py, self)?,)))
    }
}

fn terminal_states(mdp: &FiniteMdp) -> Vec<usize> {
    (0..mdp.num_states())
        .filter(|&x| mdp.terminal_states()[x])
        .collect()
}

/// The pickled state of a model.
fn state(py: Python<'_>, mdp: &PyFiniteMdp) -> PyResult<State> {
    let m = &mdp.inner;
    let (s, a) = (m.num_states(), m.num_actions());
    let mut row_start = Vec::with_capacity(s * a + 1);
    let mut next = Vec::with_capacity(m.num_entries());
    let mut probability = Vec::with_capacity(m.num_entries());
    let mut reward = Vec::with_capacity(m.num_entries());
    for x in 0..s {
        for u in 0..a {
            row_start.push(next.len() as i64);
            let row = m.row(x, u);
            next.extend_from_slice(row.next);
            probability.extend_from_slice(row.probability);
            reward.extend_from_slice(row.reward);
        }
    }
    row_start.push(next.len() as i64);
    let entries = next.len();
    let labels = match m.action_labels() {
        Some(labels) => {
            let list = PyList::empty(py);
            for label in labels {
                match label {
                    ActionLabel::Value(v) => list.append(*v)?,
                    ActionLabel::Name(n) => list.append(n)?,
                }
            }
            Some(list.into_any().unbind())
        }
        None => None,
    };
    let expected: Vec<f64> = (0..s)
        .flat_map(|x| (0..a).map(move |u| (x, u)))
        .map(|(x, u)| m.expected_reward(x, u))
        .collect();
    let table = (
        arrays::array(py, &[s * a + 1], row_start)?,
        arrays::array(py, &[entries], next)?,
        reals(py, &[entries], probability)?,
        reals(py, &[entries], reward)?,
        reals(py, &[s * a], expected)?,
    );
    Ok((
        s,
        a,
        m.gamma(),
        table,
        terminal_states(m),
        m.initial_states().to_vec(),
        rlcontrol::mdp::System::test_state(m),
        m.state_names().map(<[String]>::to_vec),
        labels,
        mdp.name.clone(),
    ))
}

/// Rebuilds a pickled model (what unpickling calls).
#[pyfunction]
#[pyo3(name = "_restore_finite_mdp")]
pub(crate) fn restore_finite_mdp(py: Python<'_>, state: State) -> PyResult<PyFiniteMdp> {
    let (states, actions, gamma, table, terminal, initial, test_state, names, labels, name) = state;
    let (row_start, next, probability, reward, expected) = table;
    let (_, row_start) = indices(row_start.bind(py), "row_start")?;
    let (_, next) = indices(next.bind(py), "next")?;
    let table = TransitionTable {
        states,
        actions,
        row_start,
        next: next
            .into_iter()
            .map(|n| u32::try_from(n).unwrap_or(u32::MAX))
            .collect(),
        probability: Real::new(probability.bind(py), "probability")?.to_vec(),
        reward: Real::new(reward.bind(py), "reward")?.to_vec(),
    };
    let expected = Real::new(expected.bind(py), "expected")?.to_vec();
    let mut mdp = FiniteMdp::new(table, gamma)
        .and_then(|m| m.with_expected_rewards(expected))
        .and_then(|m| m.with_terminal_states(&terminal))
        .and_then(|m| m.with_initial_states(initial))
        .and_then(|m| m.with_test_state(test_state))
        .py_err(py)?;
    if let Some(names) = names {
        mdp = mdp.with_state_names(names).py_err(py)?;
    }
    if let Some(labels) = labels {
        mdp = mdp
            .with_action_labels(action_labels(py, labels.bind(py))?)
            .py_err(py)?;
    }
    Ok(PyFiniteMdp::new(mdp, name))
}
