//! The library's online learners on a Python Gymnasium environment: tabular ones (a Q-table)
//! on `Discrete` observations, the same rules with a linear approximator `φ(x)ᵀθ_u` over a
//! basis of the observation box on `Box` observations. The library's
//! [`run_trials`](rlcontrol::learning::run_trials) drives the agent on an
//! [`Environment`](rlcontrol::mdp::Environment) of a [`GymSystem`].

use std::ops::ControlFlow;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::approx::{ApproximatorSpec, LinearQ};
use rlcontrol::experiment::{FittedQ, overrides, presets};
use rlcontrol::learning::{Agent, Trials, run_trials};
use rlcontrol::mdp::{Environment, System};
use rlcontrol::random::derive_seed;
use rlcontrol::tabular::QTable;
use rlcontrol::td::{ExpectedSarsa, QLambda, QLearning, Sarsa, SarsaLambda};
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::function::q_function;
use super::{GymSystem, Indices, ObservationKind, Points, Watch};
use crate::errors::{IntoPy, invalid};

/// The online learners `learn` runs, by name.
pub(crate) const ONLINE: &[&str] = &[
    "q-learning",
    "sarsa",
    "expected-sarsa",
    "q-lambda",
    "sarsa-lambda",
];

/// Settings of `T` from the JSON object `text` (unknown keys are errors naming them).
fn parse<T: DeserializeOwned>(py: Python<'_>, algorithm: &str, text: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| invalid(py, format!("{algorithm}: {e}")))
}

/// The settings of `algorithm` on a Gymnasium environment: the library's preset — the tabular
/// learner's on a table, its approximate form's (`approx-…`) on a basis — with the keywords
/// `given` (a JSON object) on top, as JSON.
fn resolved_settings(algorithm: &str, given: &str, tabular: bool) -> rlcontrol::Result<Value> {
    let as_json = |v: serde_json::Result<Value>| {
        v.map_err(|e| rlcontrol::Error::Format(format!("settings as JSON: {e}")))
    };
    let mut preset = if tabular || algorithm == "expected-sarsa" {
        as_json(serde_json::to_value(presets::tabular_algorithm(algorithm)?))?
    } else {
        let kind = format!("approx-{algorithm}");
        as_json(serde_json::to_value(presets::online_algorithm(&kind, 1.0)?))?
    };
    if let Value::Object(map) = &mut preset {
        map.remove("kind");
    }
    let given: Value = serde_json::from_str(given)
        .map_err(|e| rlcontrol::Error::Format(format!("{algorithm}: {e}")))?;
    overrides::merge(&mut preset, given);
    Ok(preset)
}

/// Runs the trials of `agent` on `env`, stopping at the environment's first exception.
fn drive<S: System<Action = usize>, A: Agent<S::State, usize>>(
    env: &mut Environment<S>,
    agent: &mut A,
    trials: usize,
    watch: &mut Watch,
) -> Trials {
    run_trials(env, agent, trials, watch, |_, _| ControlFlow::Continue(()))
}

/// Runs `algorithm` with `q` as its starting action-value function; evaluates to the trials
/// and the learned function.
macro_rules! learn_with {
    ($py:expr, $algorithm:expr, $settings:expr, $q:expr, $gamma:expr, $seed:expr, $env:expr, $trials:expr, $watch:expr) => {
        match $algorithm {
            "q-learning" => {
                let mut agent = parse::<QLearning>($py, $algorithm, $settings)?
                    .agent_with($q, $gamma, $seed)
                    .py_err($py)?;
                (drive($env, &mut agent, $trials, $watch), agent.q().clone())
            }
            "sarsa" => {
                let mut agent = parse::<Sarsa>($py, $algorithm, $settings)?
                    .agent_with($q, $gamma, $seed)
                    .py_err($py)?;
                (drive($env, &mut agent, $trials, $watch), agent.q().clone())
            }
            "expected-sarsa" => {
                let mut agent = parse::<ExpectedSarsa>($py, $algorithm, $settings)?
                    .agent_with($q, $gamma, $seed)
                    .py_err($py)?;
                (drive($env, &mut agent, $trials, $watch), agent.q().clone())
            }
            "q-lambda" => {
                let mut agent = parse::<QLambda>($py, $algorithm, $settings)?
                    .agent_with($q, $gamma, $seed)
                    .py_err($py)?;
                (drive($env, &mut agent, $trials, $watch), agent.q().clone())
            }
            "sarsa-lambda" => {
                let mut agent = parse::<SarsaLambda>($py, $algorithm, $settings)?
                    .agent_with($q, $gamma, $seed)
                    .py_err($py)?;
                (drive($env, &mut agent, $trials, $watch), agent.q().clone())
            }
            other => {
                return Err(invalid(
                    $py,
                    format!(
                        "unknown online algorithm {other:?}; expected one of {}",
                        ONLINE.join(", ")
                    ),
                ));
            }
        }
    };
}

/// What the environment is, as `learn` was told by the Python layer.
struct Setup<'py> {
    env: Py<PyAny>,
    actions: Vec<Py<PyAny>>,
    gamma: f64,
    max_steps: usize,
    seed: u64,
    reset_options: Option<Py<PyAny>>,
    py: Python<'py>,
}

impl Setup<'_> {
    fn system<K: ObservationKind>(&self, kind: K) -> GymSystem<K> {
        GymSystem::new(
            self.env.clone_ref(self.py),
            kind,
            self.actions.iter().map(|a| a.clone_ref(self.py)).collect(),
            self.gamma,
            self.max_steps,
            self.reset_options.as_ref().map(|o| o.clone_ref(self.py)),
            self.seed,
        )
    }
}

/// The trials as Python lists in a dict: `returns`, `lengths`, `terminated`, `truncated`,
/// and the total `steps`.
fn trial_record<'py>(py: Python<'py>, trials: &Trials) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let s = &trials.summaries;
    out.set_item(
        "returns",
        s.iter().map(|t| t.total_reward).collect::<Vec<_>>(),
    )?;
    out.set_item("lengths", s.iter().map(|t| t.steps).collect::<Vec<_>>())?;
    out.set_item(
        "terminated",
        s.iter().map(|t| t.terminated).collect::<Vec<_>>(),
    )?;
    out.set_item(
        "truncated",
        s.iter().map(|t| t.truncated).collect::<Vec<_>>(),
    )?;
    out.set_item("steps", trials.steps)?;
    Ok(out)
}

/// Runs an online learner of the library on a Gymnasium environment (see
/// `rlcontrol.gym.learn`): `states` for `Discrete(states)` observations (a Q-table starting
/// at `initial_q`), else `low`, `high` and the JSON `basis` of a linear approximator;
/// `actions[j]` is what action `j` passes to `env.step`. Returns a dict with `q` (an array
/// `(S, A)`, or a `GymQFunction`) and the trials' returns, lengths and flags.
#[pyfunction]
#[pyo3(name = "_gym_learn", signature = (env, algorithm, settings, *, gamma, trials, max_steps, seed, actions, states=None, initial_q=0.0, low=None, high=None, basis=None, reset_options=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gym_learn<'py>(
    py: Python<'py>,
    env: Py<PyAny>,
    algorithm: &str,
    settings: &str,
    gamma: f64,
    trials: usize,
    max_steps: usize,
    seed: u64,
    actions: Vec<Py<PyAny>>,
    states: Option<usize>,
    initial_q: f64,
    low: Option<Vec<f64>>,
    high: Option<Vec<f64>>,
    basis: Option<&str>,
    reset_options: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    rlcontrol::validate::gamma("gamma", gamma).py_err(py)?;
    rlcontrol::validate::at_least("trials", trials, 1).py_err(py)?;
    rlcontrol::validate::at_least("max_steps", max_steps, 1).py_err(py)?;
    if actions.is_empty() {
        return Err(invalid(py, "the action space has no action"));
    }
    let setup = Setup {
        env,
        actions,
        gamma,
        max_steps,
        seed,
        reset_options,
        py,
    };
    if !ONLINE.contains(&algorithm) {
        return Err(invalid(
            py,
            format!(
                "unknown algorithm {algorithm:?} (known: {})",
                ONLINE.join(", ")
            ),
        ));
    }
    let resolved = resolved_settings(algorithm, settings, states.is_some()).py_err(py)?;
    let settings = &resolved.to_string();
    let agent_seed = derive_seed(seed, 1);
    let m = setup.actions.len();
    let (record, q) = match (states, low, high) {
        (Some(n), _, _) => {
            if !initial_q.is_finite() {
                return Err(invalid(
                    py,
                    format!("initial_q = {initial_q} is not finite"),
                ));
            }
            let system = setup.system(Indices { n });
            let progress = system.progress();
            let mut watch = Watch(progress.clone());
            let table = QTable::from_values(n, m, vec![initial_q; n * m]).py_err(py)?;
            let mut env = Environment::new(system, max_steps, derive_seed(seed, 0));
            let (run, q) = learn_with!(
                py, algorithm, settings, table, gamma, agent_seed, &mut env, trials, &mut watch
            );
            if let Some(error) = progress.take_error() {
                return Err(error);
            }
            let values = crate::arrays::reals(py, &[n, m], q.values().to_vec())?;
            (trial_record(py, &run)?, values)
        }
        (None, Some(low), Some(high)) => {
            let spec: ApproximatorSpec = parse(py, "basis", basis.unwrap_or("null"))?;
            if !spec.is_linear() {
                return Err(invalid(
                    py,
                    format!("online learners need a linear basis, not {}", spec.name()),
                ));
            }
            let features = spec.build(&low, &high).py_err(py)?;
            let system = setup.system(Points {
                low: low.clone(),
                high: high.clone(),
            });
            let progress = system.progress();
            let mut watch = Watch(progress.clone());
            let start = LinearQ::zeros(features, m);
            let mut env = Environment::new(system, max_steps, derive_seed(seed, 0));
            let (run, q) = learn_with!(
                py, algorithm, settings, start, gamma, agent_seed, &mut env, trials, &mut watch
            );
            if let Some(error) = progress.take_error() {
                return Err(error);
            }
            (trial_record(py, &run)?, q_function(py, FittedQ::Linear(q))?)
        }
        _ => {
            return Err(invalid(
                py,
                "give states (Discrete observations) or low and high (Box observations)",
            ));
        }
    };
    record.set_item("q", q)?;
    record.set_item("settings", crate::settings::to_python(py, &resolved)?)?;
    Ok(record)
}
