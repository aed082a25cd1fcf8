//! Reading `P` and `R` in MDPToolbox's layouts, in place.
//!
//! `P` is a dense `(A, S, S)` array, or a sequence of `A` matrices of shape `(S, S)`, each a
//! dense array or a SciPy sparse matrix (read through its CSR arrays, never densified). `R` is
//! `(S, A)`, `(S,)` or `(A, S, S)` dense, or a sequence of `A` `(S, S)` dense or sparse
//! matrices. The rows go into the library's [`TransitionTable`] one by one; the library's rules
//! drop zero probabilities, renormalize float32 rows and keep `R[s, a]` (or `R[s]`) as the
//! expected reward exactly.

use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use rlcontrol::ModelError;
use rlcontrol::mdp::{FiniteMdp, TransitionTable};

use crate::arrays::{Real, indices, is_ndarray, is_sparse, shape_text};
use crate::errors::{IntoPy, invalid, to_py};

/// A matrix `(S, S)` of one action: dense or CSR.
enum Matrix<'py> {
    Dense(Real<'py>),
    Sparse(Csr<'py>),
}

/// The CSR arrays of a SciPy sparse matrix in canonical form (sorted, no duplicates); the
/// column indices read as non-negative integers (a negative or fractional one is refused, not
/// cast to a state).
struct Csr<'py> {
    shape: (usize, usize),
    indptr: Vec<usize>,
    columns: Vec<usize>,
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
        // Integer column indices, checked before SciPy sorts them (which fails on others).
        let kind = csr.getattr("indices")?.getattr("dtype")?.getattr("kind")?;
        if !matches!(kind.extract::<String>()?.as_str(), "i" | "u") {
            return Err(invalid(
                py,
                format!(
                    "{name}.indices has dtype {}; expected integer column indices",
                    csr.getattr("indices")?.getattr("dtype")?.str()?
                ),
            ));
        }
        if !csr.getattr("has_canonical_format")?.is_truthy()? {
            // Duplicates are summed and indices sorted, on a copy: the caller's matrix stays.
            csr = csr.call_method0("copy")?;
            csr.call_method0("sum_duplicates")?;
        }
        let shape: (usize, usize) = csr.getattr("shape")?.extract()?;
        let (_, indptr) = indices(&csr.getattr("indptr")?, &format!("{name}.indptr"))?;
        let (columns_shape, columns) =
            indices(&csr.getattr("indices")?, &format!("{name}.indices"))?;
        let data = Real::new(&csr.getattr("data")?, name)?;
        let entries = data.shape().first().copied().unwrap_or(0);
        let consistent = indptr.len() == shape.0 + 1
            && indptr.first() == Some(&0)
            && indptr.last() == Some(&entries)
            && indptr.windows(2).all(|w| w[0] <= w[1])
            && columns_shape == [entries];
        if !consistent {
            return Err(invalid(
                py,
                format!("{name} is a sparse matrix whose CSR arrays do not fit together"),
            ));
        }
        Ok(Csr {
            shape,
            indptr,
            columns,
            data,
        })
    }

    /// The columns and values of row `s`.
    fn row(&self, s: usize, columns: &mut Vec<usize>, values: &mut Vec<f64>) {
        let range = self.indptr[s]..self.indptr[s + 1];
        columns.clear();
        columns.extend_from_slice(&self.columns[range.clone()]);
        self.data.range(range, values);
    }

    /// The value at `(s, t)` (0 where nothing is stored).
    fn get(&self, s: usize, t: usize) -> f64 {
        let (mut lo, mut hi) = (self.indptr[s], self.indptr[s + 1]);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            let column = self.columns[mid];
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
                Some((s, c.columns[j], value))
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
        let items: Vec<Bound<'py, PyAny>> = p.try_iter()?.collect::<PyResult<_>>()?;
        let Some(item) = items.first() else {
            return Err(invalid(
                py,
                "P holds no matrix; expected one (S, S) matrix per action",
            ));
        };
        let first = Matrix::new(item, "P[0]")?;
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
        // Before the other matrices are read (a list may repeat one large matrix).
        ensure_model_fits(py, items.len(), states)?;
        let mut matrices = vec![first];
        for (a, item) in items.iter().enumerate().skip(1) {
            matrices.push(Matrix::new(item, &format!("P[{a}]"))?);
        }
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

/// The compressed table of `P` and `R` (zero probabilities dropped, float32 rows
/// renormalized by the library's rule), and the expected reward of every row when `R` gives it
/// per state or per state-action pair (MDPToolbox uses those values as they are).
fn build_table(
    py: Python<'_>,
    transitions: &Transitions<'_>,
    rewards: &Rewards<'_>,
    actions: usize,
    states: usize,
) -> PyResult<(TransitionTable, Option<Vec<f64>>)> {
    let mut table = TransitionTable::new(states, actions);
    table.row_start.reserve(states * actions);
    let single: Vec<bool> = match transitions {
        Transitions::Dense(p) => vec![p.is_single(); actions],
        Transitions::PerAction(m) => m.iter().map(Matrix::is_single).collect(),
    };
    let constant = matches!(rewards, Rewards::State(_) | Rewards::StateAction(_));
    let mut expected = Vec::with_capacity(if constant { states * actions } else { 0 });
    let (mut columns, mut values, mut lane) = (Vec::new(), Vec::new(), Vec::new());
    for s in 0..states {
        if s % 1024 == 1023 {
            // A large model takes a while to read: Ctrl-C stops it.
            py.check_signals()?;
        }
        for (a, &single) in single.iter().enumerate() {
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
            if let RowRewards::Constant(r) = row_rewards {
                expected.push(r);
            }
            let successors = values.iter().enumerate().map(|(j, &probability)| {
                let t = if columns.is_empty() { j } else { columns[j] };
                // A column beyond the states is reported by the validation as out of range.
                let reward = if probability == 0.0 {
                    0.0
                } else {
                    rewards.get(&row_rewards, a, s, t.min(states - 1))
                };
                (t, probability, reward)
            });
            table.push_row(successors);
            if let RowRewards::Lane(used) = row_rewards {
                lane = used;
            }
            if single {
                table.renormalize_row(table.rows() - 1);
            }
        }
    }
    Ok((table, constant.then_some(expected)))
}

/// Refuses a model of `actions` × `states` rows (each with at least one successor) that the
/// memory cannot hold, before its rows are read: a list repeating one large sparse matrix, or a
/// broadcast view, is cheap to give.
fn ensure_model_fits(py: Python<'_>, actions: usize, states: usize) -> PyResult<()> {
    let shape = format!("{actions} actions × {states} states");
    let entries = states.saturating_mul(actions);
    TransitionTable::ensure_fits("P", shape, states, actions, entries).py_err(py)
}

/// The finite MDP of `P` and `R` in MDPToolbox's layouts (see the module documentation).
pub(super) fn model_from_arrays(
    py: Python<'_>,
    p: &Bound<'_, PyAny>,
    r: &Bound<'_, PyAny>,
    gamma: f64,
) -> PyResult<FiniteMdp> {
    let (transitions, actions, states) = read_transitions(p)?;
    let rewards = read_rewards(r, actions, states)?;
    check_rewards(py, &rewards)?;
    if states == 0 {
        return Err(to_py(py, ModelError::NoStates.into()));
    }
    ensure_model_fits(py, actions, states)?;
    let (table, expected) = build_table(py, &transitions, &rewards, actions, states)?;
    py.detach(|| {
        let mdp = FiniteMdp::new(table, gamma)?;
        match expected {
            Some(expected) => mdp.with_expected_rewards(expected),
            None => Ok(mdp),
        }
    })
    .py_err(py)
}
