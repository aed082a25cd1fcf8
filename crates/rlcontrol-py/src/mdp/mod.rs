//! `FiniteMdp`: the library's finite MDP, built from NumPy or SciPy arrays in MDPToolbox's
//! layouts, read from and written to the library's files, and pickled.
//!
//! `P` is a dense `(A, S, S)` array, or a sequence of `A` matrices of shape `(S, S)`, each a
//! dense array or a SciPy sparse matrix (read through its CSR arrays, never densified). `R` is
//! `(S, A)`, `(S,)` or `(A, S, S)` dense, or a sequence of `A` `(S, S)` dense or sparse
//! matrices, as MDPToolbox accepts them; the expected reward of `(s, a)` is
//! `Σ_t P[a][s, t] R[a][s, t]` (or `R[s, a]`, `R[s]`). Zero probabilities are dropped, so the
//! model is stored sparsely whatever the input; a float32 `P` has its rows renormalized as the
//! library's `.npz` reader does.

use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use rlcontrol::ModelError;
use rlcontrol::mdp::{ActionLabel, FiniteMdp, TransitionTable};

use crate::arrays::{self, Real, index_array, indices, is_ndarray, is_sparse, reals};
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

/// A matrix `(S, S)` of one action: dense or CSR.
enum Matrix<'py> {
    Dense(Real<'py>),
    Sparse(Csr<'py>),
}

/// The CSR arrays of a SciPy sparse matrix in canonical form (sorted, no duplicates).
struct Csr<'py> {
    shape: (usize, usize),
    indptr: Vec<usize>,
    indices: Real<'py>,
    data: Real<'py>,
}

impl<'py> Csr<'py> {
    fn new(matrix: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        let py = matrix.py();
        let format: String = matrix.getattr("format")?.extract()?;
        let mut csr = if format == "csr" {
            matrix.clone()
        } else {
            matrix.call_method0("tocsr")?
        };
        if !csr.getattr("has_canonical_format")?.is_truthy()? {
            // Duplicates are summed and indices sorted, on a copy: the caller's matrix stays.
            csr = csr.call_method0("copy")?;
            csr.call_method0("sum_duplicates")?;
        }
        let shape: (usize, usize) = csr.getattr("shape")?.extract()?;
        let (_, indptr) = indices(&csr.getattr("indptr")?, &format!("{name}.indptr"))?;
        let indices_array = Real::new(&csr.getattr("indices")?, &format!("{name}.indices"))?;
        let data = Real::new(&csr.getattr("data")?, name)?;
        let entries = data.shape().first().copied().unwrap_or(0);
        let consistent = indptr.len() == shape.0 + 1
            && indptr.first() == Some(&0)
            && indptr.last() == Some(&entries)
            && indptr.windows(2).all(|w| w[0] <= w[1])
            && indices_array.shape() == [entries];
        if !consistent {
            return Err(invalid(
                py,
                format!("{name} is a sparse matrix whose CSR arrays do not fit together"),
            ));
        }
        Ok(Csr {
            shape,
            indptr,
            indices: indices_array,
            data,
        })
    }

    /// The columns and values of row `s`.
    fn row(&self, s: usize, columns: &mut Vec<f64>, values: &mut Vec<f64>) {
        let range = self.indptr[s]..self.indptr[s + 1];
        self.indices.range(range.clone(), columns);
        self.data.range(range, values);
    }

    /// The value at `(s, t)` (0 where nothing is stored).
    fn get(&self, s: usize, t: usize) -> f64 {
        let (mut lo, mut hi) = (self.indptr[s], self.indptr[s + 1]);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            let column = self.indices.get(&[mid]) as usize;
            match column.cmp(&t) {
                std::cmp::Ordering::Less => lo = mid + 1,
                std::cmp::Ordering::Greater => hi = mid,
                std::cmp::Ordering::Equal => return self.data.get(&[mid]),
            }
        }
        0.0
    }
}

impl<'py> Matrix<'py> {
    fn new(object: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        if is_sparse(object) {
            Ok(Matrix::Sparse(Csr::new(object, name)?))
        } else {
            Ok(Matrix::Dense(Real::new(object, name)?))
        }
    }

    fn shape(&self) -> Vec<usize> {
        match self {
            Matrix::Dense(a) => a.shape(),
            Matrix::Sparse(c) => vec![c.shape.0, c.shape.1],
        }
    }

    fn is_single(&self) -> bool {
        match self {
            Matrix::Dense(a) => a.is_single(),
            Matrix::Sparse(c) => c.data.is_single(),
        }
    }

    fn get(&self, s: usize, t: usize) -> f64 {
        match self {
            Matrix::Dense(a) => a.get(&[s, t]),
            Matrix::Sparse(c) => c.get(s, t),
        }
    }

    /// The first value that is not finite, as `(s, t, value)`.
    fn first_non_finite(&self) -> Option<(usize, usize, f64)> {
        match self {
            Matrix::Dense(a) => a.first_non_finite().map(|(i, v)| (i[0], i[1], v)),
            Matrix::Sparse(c) => {
                let (index, value) = c.data.first_non_finite()?;
                let j = index[0];
                let s = c.indptr.partition_point(|&start| start <= j) - 1;
                Some((s, c.indices.get(&[j]) as usize, value))
            }
        }
    }
}

/// `P` as given.
enum Transitions<'py> {
    /// `(A, S, S)`.
    Dense(Real<'py>),
    /// `A` matrices `(S, S)`.
    PerAction(Vec<Matrix<'py>>),
}

/// `R` as given.
enum Rewards<'py> {
    /// `R[s]`.
    State(Real<'py>),
    /// `R[s, a]`.
    StateAction(Real<'py>),
    /// `R[a, s, t]`.
    Transition(Real<'py>),
    /// `R[a][s, t]`.
    PerAction(Vec<Matrix<'py>>),
}

/// The rewards of one row `(s, a)`, fetched once per row.
enum RowRewards {
    /// One reward for every successor (the `(S,)` and `(S, A)` layouts).
    Constant(f64),
    /// `R[a][s, t]` for every `t` (dense layouts).
    Lane(Vec<f64>),
    /// Looked up per successor (sparse matrices).
    Sparse,
}

impl Rewards<'_> {
    /// The rewards of row `(s, a)` into `lane` (reused between rows).
    fn row(&self, a: usize, s: usize, lane: &mut Vec<f64>) -> RowRewards {
        match self {
            Rewards::State(r) => RowRewards::Constant(r.get(&[s])),
            Rewards::StateAction(r) => RowRewards::Constant(r.get(&[s, a])),
            Rewards::Transition(r) => {
                r.lane(&[a, s], lane);
                RowRewards::Lane(std::mem::take(lane))
            }
            Rewards::PerAction(m) => match &m[a] {
                Matrix::Dense(r) => {
                    r.lane(&[s], lane);
                    RowRewards::Lane(std::mem::take(lane))
                }
                Matrix::Sparse(_) => RowRewards::Sparse,
            },
        }
    }

    /// The reward of `(s, a, t)` given the row's rewards.
    fn get(&self, row: &RowRewards, a: usize, s: usize, t: usize) -> f64 {
        match (row, self) {
            (RowRewards::Constant(r), _) => *r,
            (RowRewards::Lane(lane), _) => lane[t],
            (RowRewards::Sparse, Rewards::PerAction(m)) => m[a].get(s, t),
            (RowRewards::Sparse, _) => 0.0,
        }
    }
}

/// `(a, b, c)` with the dimensions of `shape`.
fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// Whether `object` is a sequence of per-action matrices rather than one array: a list, a
/// tuple or a NumPy array of objects.
fn is_sequence_of_matrices(object: &Bound<'_, PyAny>) -> PyResult<bool> {
    if object.is_instance_of::<PyList>() || object.is_instance_of::<PyTuple>() {
        return Ok(true);
    }
    if is_ndarray(object) {
        let array = object.cast::<numpy::PyUntypedArray>()?;
        return Ok(numpy::PyArrayDescrMethods::kind(&array.dtype()) == b'O');
    }
    Ok(false)
}

fn read_transitions<'py>(p: &Bound<'py, PyAny>) -> PyResult<(Transitions<'py>, usize, usize)> {
    let py = p.py();
    if is_sparse(p) {
        return Err(invalid(
            py,
            "P is one sparse matrix; give a list of A sparse matrices of shape (S, S), one per action",
        ));
    }
    if is_sequence_of_matrices(p)? {
        let mut matrices = Vec::new();
        for (a, item) in p.try_iter()?.enumerate() {
            matrices.push(Matrix::new(&item?, &format!("P[{a}]"))?);
        }
        let Some(first) = matrices.first() else {
            return Err(invalid(
                py,
                "P holds no matrix; expected one (S, S) matrix per action",
            ));
        };
        let states = match first.shape()[..] {
            [s, t] if s == t => s,
            _ => {
                return Err(invalid(
                    py,
                    format!(
                        "P[0] has shape {}; expected (S, S)",
                        shape_text(&first.shape())
                    ),
                ));
            }
        };
        for (a, m) in matrices.iter().enumerate() {
            if m.shape() != [states, states] {
                return Err(invalid(
                    py,
                    format!(
                        "P[{a}] has shape {}; expected ({states}, {states}) like P[0]",
                        shape_text(&m.shape())
                    ),
                ));
            }
        }
        let actions = matrices.len();
        return Ok((Transitions::PerAction(matrices), actions, states));
    }
    let dense = Real::new(p, "P")?;
    match dense.shape()[..] {
        [a, s, t] if s == t => Ok((Transitions::Dense(dense), a, s)),
        _ => Err(invalid(
            py,
            format!(
                "P has shape {}; expected (A, S, S), or a list of A (S, S) matrices",
                shape_text(&dense.shape())
            ),
        )),
    }
}

fn read_rewards<'py>(
    r: &Bound<'py, PyAny>,
    actions: usize,
    states: usize,
) -> PyResult<Rewards<'py>> {
    let py = r.py();
    let expected = format!(
        "expected ({states}, {actions}), ({actions}, {states}, {states}) or ({states},), \
         or a list of {actions} ({states}, {states}) matrices"
    );
    if is_sparse(r) {
        return Err(invalid(
            py,
            format!("R is one sparse matrix; {expected} (sparse ones in the list)"),
        ));
    }
    if is_sequence_of_matrices(r)? {
        // A list of per-action matrices, or nested lists of numbers.
        let items: Vec<Bound<'py, PyAny>> = r.try_iter()?.collect::<PyResult<_>>()?;
        let two_dimensional = |item: &Bound<'py, PyAny>| -> PyResult<bool> {
            if is_sparse(item) {
                return Ok(true);
            }
            let shape: Vec<usize> = if is_ndarray(item) {
                item.cast::<numpy::PyUntypedArray>()?.shape().to_vec()
            } else {
                Real::new(item, "R")?.shape()
            };
            Ok(shape.len() == 2)
        };
        if let Some(first) = items.first()
            && two_dimensional(first)?
        {
            if items.len() != actions {
                return Err(invalid(
                    py,
                    format!("R is a list of {} matrices; {expected}", items.len()),
                ));
            }
            let mut matrices = Vec::with_capacity(actions);
            for (a, item) in items.iter().enumerate() {
                let m = Matrix::new(item, &format!("R[{a}]"))?;
                if m.shape() != [states, states] {
                    return Err(invalid(
                        py,
                        format!(
                            "R[{a}] has shape {}; expected ({states}, {states})",
                            shape_text(&m.shape())
                        ),
                    ));
                }
                matrices.push(m);
            }
            return Ok(Rewards::PerAction(matrices));
        }
    }
    let dense = Real::new(r, "R")?;
    match dense.shape()[..] {
        [n] if n == states => Ok(Rewards::State(dense)),
        [n, m] if n == states && m == actions => Ok(Rewards::StateAction(dense)),
        [m, n, o] if m == actions && n == states && o == states => Ok(Rewards::Transition(dense)),
        _ => Err(invalid(
            py,
            format!(
                "R has shape {} with P for {actions} actions and {states} states; {expected}",
                shape_text(&dense.shape())
            ),
        )),
    }
}

/// The library's error for a reward that is not finite.
fn non_finite_reward(py: Python<'_>, a: usize, s: usize, t: usize, reward: f64) -> PyErr {
    to_py(
        py,
        ModelError::NonFiniteReward {
            state: s,
            action: a,
            next: t,
            reward,
        }
        .into(),
    )
}

/// Rejects rewards that are not finite even where no transition reads them (MDPToolbox's sum
/// `Σ_t P R` would turn them into NaN).
fn check_rewards(py: Python<'_>, rewards: &Rewards<'_>) -> PyResult<()> {
    match rewards {
        Rewards::Transition(r) => {
            if let Some((i, v)) = r.first_non_finite() {
                return Err(non_finite_reward(py, i[0], i[1], i[2], v));
            }
        }
        Rewards::PerAction(matrices) => {
            for (a, m) in matrices.iter().enumerate() {
                if let Some((s, t, v)) = m.first_non_finite() {
                    return Err(non_finite_reward(py, a, s, t, v));
                }
            }
        }
        // Every value is read by some row, where the library reports it.
        Rewards::State(_) | Rewards::StateAction(_) => {}
    }
    Ok(())
}

/// The compressed table of `P` and `R` (zero probabilities dropped).
fn build_table(
    transitions: &Transitions<'_>,
    rewards: &Rewards<'_>,
    actions: usize,
    states: usize,
) -> TransitionTable {
    let mut table = TransitionTable {
        states,
        actions,
        row_start: Vec::with_capacity(states * actions + 1),
        ..TransitionTable::default()
    };
    let single: Vec<bool> = match transitions {
        Transitions::Dense(p) => vec![p.is_single(); actions],
        Transitions::PerAction(m) => m.iter().map(Matrix::is_single).collect(),
    };
    let (mut columns, mut values, mut lane) = (Vec::new(), Vec::new(), Vec::new());
    for s in 0..states {
        for (a, &single) in single.iter().enumerate() {
            table.row_start.push(table.next.len());
            let start = table.next.len();
            match transitions {
                Transitions::Dense(p) => {
                    p.lane(&[a, s], &mut values);
                    columns.clear();
                }
                Transitions::PerAction(m) => match &m[a] {
                    Matrix::Dense(p) => {
                        p.lane(&[s], &mut values);
                        columns.clear();
                    }
                    Matrix::Sparse(c) => c.row(s, &mut columns, &mut values),
                },
            }
            let row_rewards = rewards.row(a, s, &mut lane);
            for (j, &probability) in values.iter().enumerate() {
                if probability == 0.0 {
                    continue;
                }
                let t = if columns.is_empty() {
                    j
                } else {
                    columns[j] as usize
                };
                // A column beyond u32 is reported by the validation as out of range.
                table.next.push(u32::try_from(t).unwrap_or(u32::MAX));
                table.probability.push(probability);
                table
                    .reward
                    .push(rewards.get(&row_rewards, a, s, t.min(states - 1)));
            }
            if let RowRewards::Lane(used) = row_rewards {
                lane = used;
            }
            if single {
                renormalize(&mut table.probability[start..]);
            }
        }
    }
    table.row_start.push(table.next.len());
    table
}

/// Rescales a row of single-precision probabilities that sums to 1 within float32 rounding so
/// that it sums to 1 in double precision; other rows are left for the validation to report.
fn renormalize(row: &mut [f64]) {
    let sum: f64 = row.iter().sum();
    let tolerance = rlcontrol::files::SINGLE_PRECISION_TOLERANCE;
    if sum > 0.0 && sum != 1.0 && (sum - 1.0).abs() <= tolerance {
        row.iter_mut().for_each(|p| *p /= sum);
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
    Py<PyAny>,
    Py<PyAny>,
    Py<PyAny>,
    Py<PyAny>,
    Vec<usize>,
    Vec<usize>,
    Option<Vec<String>>,
    Option<Py<PyAny>>,
    Option<String>,
);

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
        gamma: f64,
        terminal: Option<&Bound<'_, PyAny>>,
        state_names: Option<Vec<String>>,
        action_names: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (transitions, actions, states) = read_transitions(P)?;
        let rewards = read_rewards(R, actions, states)?;
        check_rewards(py, &rewards)?;
        if states == 0 {
            return Err(to_py(py, ModelError::NoStates.into()));
        }
        let table = build_table(&transitions, &rewards, actions, states);
        let mdp = py.detach(|| FiniteMdp::new(table, gamma)).py_err(py)?;
        let mdp = decorate(py, mdp, terminal, state_names, action_names)?;
        Ok(PyFiniteMdp::new(mdp, None))
    }

    /// Reads a model from a `.npz` (MDPToolbox layout) or `.json` (sparse) file; `gamma`
    /// overrides the file's discount factor.
    #[staticmethod]
    #[pyo3(signature = (path, gamma=None))]
    fn read(py: Python<'_>, path: std::path::PathBuf, gamma: Option<f64>) -> PyResult<Self> {
        let mdp = py
            .detach(|| rlcontrol::files::read_mdp(&path, gamma))
            .py_err(py)?;
        Ok(PyFiniteMdp::new(mdp, None))
    }

    /// Writes the model to a `.npz` or `.json` file (by extension); an existing file is not
    /// overwritten.
    fn write(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        py.detach(|| rlcontrol::files::write_mdp(&self.inner, &path))
            .py_err(py)
    }

    /// The same model with discount factor `gamma`.
    fn with_gamma(&self, py: Python<'_>, gamma: f64) -> PyResult<Self> {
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
            Ok(other) => same_model(&self.inner, &other.get().inner),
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

/// Whether two models hold the same table, discount, terminal and initial states and labels.
fn same_model(a: &FiniteMdp, b: &FiniteMdp) -> bool {
    let (s, u) = (a.num_states(), a.num_actions());
    if (s, u, a.num_entries()) != (b.num_states(), b.num_actions(), b.num_entries())
        || a.gamma().to_bits() != b.gamma().to_bits()
        || a.terminal_states() != b.terminal_states()
        || a.initial_states() != b.initial_states()
        || a.state_names() != b.state_names()
        || a.action_labels() != b.action_labels()
    {
        return false;
    }
    (0..s).all(|x| {
        (0..u).all(|y| {
            let (r, q) = (a.row(x, y), b.row(x, y));
            r.next == q.next
                && r.probability == q.probability
                && r.reward == q.reward
                && a.expected_reward(x, y).to_bits() == b.expected_reward(x, y).to_bits()
        })
    })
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
    Ok((
        s,
        a,
        m.gamma(),
        arrays::array(py, &[s * a + 1], row_start)?,
        arrays::array(py, &[entries], next)?,
        reals(py, &[entries], probability)?,
        reals(py, &[entries], reward)?,
        terminal_states(m),
        m.initial_states().to_vec(),
        m.state_names().map(<[String]>::to_vec),
        labels,
        mdp.name.clone(),
    ))
}

/// Rebuilds a pickled model (what unpickling calls).
#[pyfunction]
#[pyo3(name = "_restore_finite_mdp")]
pub(crate) fn restore_finite_mdp(py: Python<'_>, state: State) -> PyResult<PyFiniteMdp> {
    let (
        states,
        actions,
        gamma,
        row_start,
        next,
        probability,
        reward,
        terminal,
        initial,
        names,
        labels,
        name,
    ) = state;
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
    let mut mdp = FiniteMdp::new(table, gamma)
        .and_then(|m| m.with_terminal_states(&terminal))
        .and_then(|m| m.with_initial_states(initial))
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
