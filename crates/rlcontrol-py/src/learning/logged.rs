//! Learning from logged transitions given as arrays, and the library's mean and confidence
//! interval across runs.

use pyo3::prelude::*;
use rlcontrol::data::LoggedTransition;
use rlcontrol::td::{LoggedLearning, LoggedRule};
use serde_json::Value;

use crate::arguments::{Alpha, Epsilon, Gamma, Lambda, NumActions, NumStates};
use crate::arrays::{Real, indices, reals};
use crate::arrays::{index_vector, q_array, vector};
use crate::errors::{IntoPy, invalid, to_py};
use crate::results::plotted_result;

plotted_result! {
    /// What `learn_from_transitions` returns.
    LoggedLearningResult("LoggedLearningResult") {
        /// The Q-table after the log, float64 `(S, A)`.
        q: Py<PyAny>,
        /// `V(x) = max_u Q(x, u)`, float64 `(S,)`.
        v: Py<PyAny>,
        /// The greedy policy (ties to the first action), int64 `(S,)`.
        policy: Py<PyAny>,
        /// The transitions fed.
        transitions: usize,
    }
    methods {}
}

/// One index array of `n` entries.
fn index_column(
    py: Python<'_>,
    values: &Bound<'_, PyAny>,
    name: &str,
    n: Option<usize>,
) -> PyResult<Vec<usize>> {
    let (shape, values) = indices(values, name)?;
    if shape.len() != 1 || n.is_some_and(|n| values.len() != n) {
        return Err(invalid(
            py,
            format!(
                "{name} has shape {shape:?}; expected one entry per transition{}",
                n.map(|n| format!(" ({n},)")).unwrap_or_default()
            ),
        ));
    }
    Ok(values)
}

/// One flag per transition (booleans or 0/1 numbers).
fn flag_column(
    py: Python<'_>,
    values: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
) -> PyResult<Vec<bool>> {
    let values = real_column(py, values, name, n)?;
    values
        .iter()
        .map(|&v| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            other => Err(invalid(
                py,
                format!("{name} holds {other}; expected booleans (or 0 and 1)"),
            )),
        })
        .collect()
}

/// One real number per transition.
fn real_column(
    py: Python<'_>,
    values: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
) -> PyResult<Vec<f64>> {
    // Booleans (lists or arrays) are read as 0 and 1.
    let values = py.import("numpy")?.getattr("asarray")?.call1((values,))?;
    let kind: String = values.getattr("dtype")?.getattr("kind")?.extract()?;
    let values = if kind == "b" {
        values.call_method1("astype", ("float64",))?
    } else {
        values
    };
    let array = Real::new(&values, name)?;
    let shape = array.shape();
    if shape.len() != 1 || shape[0] != n {
        return Err(invalid(
            py,
            format!("{name} has shape {shape:?}; expected ({n},), one entry per transition"),
        ));
    }
    if let Some((index, value)) = array.first_non_finite() {
        return Err(invalid(
            py,
            format!("{name}{index:?} is {value}, not a finite number"),
        ));
    }
    Ok(array.to_vec())
}

/// Feeds logged transitions, given as arrays, once through a TD rule from `Q = 0`: what
/// `rlcontrol learn --transitions` does with a file.
///
/// `rule` is `q-learning`, `sarsa`, `expected-sarsa`, `q-lambda` or `sarsa-lambda`;
/// `episode_end` (default: `terminal`) marks the last transition of each episode;
/// `next_actions` (-1 where not recorded) gives the action applied in each next state (by
/// default the next row's action within the episode). `num_states` and `num_actions` default
/// to one more than the largest index seen.
#[pyfunction]
#[pyo3(signature = (states, actions, rewards, next_states, terminal, *, alpha, gamma, rule="q-learning", lambda_=Lambda(0.0), epsilon=Epsilon(0.0), episode_end=None, next_actions=None, num_states=None, num_actions=None))]
#[pyo3(
    text_signature = "(states, actions, rewards, next_states, terminal, *, alpha, gamma, rule=\"q-learning\", lambda_=0.0, epsilon=0.0, episode_end=None, next_actions=None, num_states=None, num_actions=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn learn_from_transitions(
    py: Python<'_>,
    states: &Bound<'_, PyAny>,
    actions: &Bound<'_, PyAny>,
    rewards: &Bound<'_, PyAny>,
    next_states: &Bound<'_, PyAny>,
    terminal: &Bound<'_, PyAny>,
    alpha: Alpha,
    gamma: Gamma,
    rule: &str,
    lambda_: Lambda,
    epsilon: Epsilon,
    episode_end: Option<&Bound<'_, PyAny>>,
    next_actions: Option<&Bound<'_, PyAny>>,
    num_states: Option<NumStates>,
    num_actions: Option<NumActions>,
) -> PyResult<LoggedLearningResult> {
    let (num_states, num_actions) = (num_states.map(|s| s.0), num_actions.map(|a| a.0));
    let rule: LoggedRule = serde_json::from_value(Value::from(rule)).map_err(|_| {
        to_py(
            py,
            rlcontrol::Error::setting(
                "rule",
                rule,
                "q-learning, sarsa, expected-sarsa, q-lambda or sarsa-lambda",
            ),
        )
    })?;
    let x = index_column(py, states, "states", None)?;
    let n = x.len();
    if n == 0 {
        return Err(invalid(py, "no transitions"));
    }
    let u = index_column(py, actions, "actions", Some(n))?;
    let next = index_column(py, next_states, "next_states", Some(n))?;
    let r = real_column(py, rewards, "rewards", n)?;
    let terminated = flag_column(py, terminal, "terminal", n)?;
    let ends = match episode_end {
        Some(e) => flag_column(py, e, "episode_end", n)?,
        None => terminated.clone(),
    };
    if let Some(i) = (0..n).find(|&i| terminated[i] && !ends[i]) {
        return Err(invalid(
            py,
            format!("transition {i} is terminal but does not end its episode"),
        ));
    }
    let next_u: Vec<Option<usize>> = match next_actions {
        None => vec![None; n],
        Some(a) => real_column(py, a, "next_actions", n)?
            .into_iter()
            .map(|v| match v {
                -1.0 => Ok(None),
                v if v >= 0.0 && v.fract() == 0.0 => Ok(Some(v as usize)),
                v => Err(invalid(
                    py,
                    format!("next_actions holds {v}; expected action indices or -1"),
                )),
            })
            .collect::<PyResult<_>>()?,
    };
    let states_count =
        num_states.unwrap_or_else(|| x.iter().chain(&next).max().map_or(0, |m| m + 1));
    let actions_count = num_actions.unwrap_or_else(|| u.iter().max().map_or(0, |m| m + 1));
    // A logged transition keeps its indices as u32.
    let narrow = |v: usize, what: &str| {
        u32::try_from(v)
            .map_err(|_| invalid(py, format!("{what} holds {v}; indices must be below 2^32")))
    };
    let log: Vec<LoggedTransition> = (0..n)
        .map(|i| {
            Ok(LoggedTransition {
                state: narrow(x[i], "states")?,
                action: narrow(u[i], "actions")?,
                reward: r[i],
                next_state: narrow(next[i], "next_states")?,
                terminated: terminated[i],
                episode_end: ends[i],
                next_action: next_u[i].map(|a| narrow(a, "next_actions")).transpose()?,
            })
        })
        .collect::<PyResult<_>>()?;
    let settings = LoggedLearning {
        rule,
        alpha: alpha.0,
        gamma: gamma.0,
        lambda: lambda_.0,
        epsilon: epsilon.0,
    };
    let q = py
        .detach(|| settings.learn(&log, states_count, actions_count))
        .py_err(py)?;
    Ok(LoggedLearningResult {
        v: vector(py, q.state_values())?,
        policy: index_vector(py, &q.greedy_policy())?,
        q: q_array(py, q)?,
        transitions: n,
    })
}

/// The mean and 95% confidence interval across runs (the library's, as in the CLI's curves):
/// `values` float `(R, T)` gives float64 `(T, 3)` (mean, lower, upper per column); `(R,)` gives
/// `(3,)`. No run (`R = 0`: NumPy's mean would be NaN) or a value that is not finite is an
/// `InvalidInputError` naming `values`.
#[pyfunction]
pub(crate) fn mean_interval(py: Python<'_>, values: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let array = Real::new(values, "values")?;
    let shape = array.shape();
    let (runs, columns) = match shape[..] {
        [r] => (r, 1),
        [r, t] => (r, t),
        _ => {
            return Err(invalid(
                py,
                format!("values of shape {shape:?}; expected (R,) or (R, T)"),
            ));
        }
    };
    // The mean of no run is undefined (NumPy's would be NaN with a warning).
    if runs == 0 {
        return Err(invalid(
            py,
            format!(
                "values of shape {} holds no run; expected at least one row (R ≥ 1)",
                crate::arrays::shape_text(&shape)
            ),
        ));
    }
    if let Some((index, value)) = array.first_non_finite() {
        return Err(invalid(
            py,
            format!("values{index:?} = {value}; expected finite numbers"),
        ));
    }
    let all = array.to_vec();
    let mut out = Vec::with_capacity(columns * 3);
    for c in 0..columns {
        let column: Vec<f64> = (0..runs).map(|r| all[r * columns + c]).collect();
        let m = rlcontrol::eval::mean_interval(&column);
        out.extend([m.mean, m.lower, m.upper]);
    }
    if shape.len() == 1 {
        return reals(py, &[3], out);
    }
    reals(py, &[columns, 3], out)
}
