//! Any Gymnasium environment as a [`System`] of the library, so that the library's learners
//! drive it unchanged: [`GymSystem`] calls the Python environment's `reset` and `step` (holding
//! the interpreter) and hands its observations to the learners as state indices (`Discrete`
//! observations) or points of `R^D` (`Box` observations).
//!
//! A Gymnasium environment steps from its own current state, so [`System::step`] ignores the
//! state it is given: it is only ever called by an [`Environment`](rlcontrol::mdp::Environment)
//! with the state the last call returned. The step limit is the environment's `TimeLimit`,
//! repeated as the `Environment`'s `max_steps`; a truncation the environment reports at
//! another step is an error (the learners would otherwise bootstrap across a reset). A Python
//! exception or Ctrl-C is kept, ends the trial ([`watch::Watch`] stops the loop) and is raised
//! when the run returns.
//!
//! | file | holds |
//! |---|---|
//! | `mod.rs` | `GymSystem`, observation kinds, the progress shared with the observer |
//! | `watch.rs` | the observer: Ctrl-C and exceptions, the per-episode callback, the step budget |
//! | `learn.rs` | the online learners (tabular and linear) run on a `GymSystem` |
//! | `function.rs` | the adapter's Q-functions (the package's `QFunction`, alias `GymQFunction`); fits on samples |

mod function;
mod learn;
mod watch;

use std::sync::{Arc, Mutex};

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::data::VectorState;
use rlcontrol::mdp::{BoxSpace, Space, Step, System};
use rlcontrol::random::Rng;

use crate::errors::invalid;

/// A point of `R^D`: the state of a `Box` observation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Point(Vec<f64>);

impl std::borrow::Borrow<[f64]> for Point {
    fn borrow(&self) -> &[f64] {
        &self.0
    }
}

impl VectorState for Point {
    fn as_slice(&self) -> &[f64] {
        &self.0
    }

    fn from_slice(x: &[f64]) -> Self {
        Point(x.to_vec())
    }
}

/// How observations become the learners' states.
pub(crate) trait ObservationKind: Send + Sync {
    /// The state type.
    type State: Clone + std::fmt::Debug + Send + Sync;
    /// The state of an observation.
    fn read(&self, observation: &Bound<'_, PyAny>) -> PyResult<Self::State>;
    /// A state returned after an error (the run is abandoned).
    fn placeholder(&self) -> Self::State;
    /// The state space.
    fn space(&self) -> Space;
}

/// `Discrete(n)` observations: state indices.
pub(crate) struct Indices {
    pub(crate) n: usize,
}

impl ObservationKind for Indices {
    type State = usize;

    fn read(&self, observation: &Bound<'_, PyAny>) -> PyResult<usize> {
        let py = observation.py();
        let x: i64 = observation
            .extract()
            .map_err(|_| invalid(py, "a Discrete observation is not an integer"))?;
        if x < 0 || x as usize >= self.n {
            return Err(invalid(
                py,
                format!("observation {x} is outside Discrete({})", self.n),
            ));
        }
        Ok(x as usize)
    }

    fn placeholder(&self) -> usize {
        0
    }

    fn space(&self) -> Space {
        Space::Discrete { n: self.n }
    }
}

/// `Box` observations: points of `R^D` (any real dtype, read as float64).
pub(crate) struct Points {
    pub(crate) low: Vec<f64>,
    pub(crate) high: Vec<f64>,
}

impl ObservationKind for Points {
    type State = Point;

    fn read(&self, observation: &Bound<'_, PyAny>) -> PyResult<Point> {
        let py = observation.py();
        let values = crate::arrays::Real::new(observation, "observation")?.to_vec();
        if values.len() != self.low.len() {
            return Err(invalid(
                py,
                format!(
                    "an observation has {} values; the observation space has {}",
                    values.len(),
                    self.low.len()
                ),
            ));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(invalid(py, format!("an observation holds {v}")));
        }
        Ok(Point(values))
    }

    fn placeholder(&self) -> Point {
        Point(self.low.clone())
    }

    fn space(&self) -> Space {
        Space::Box(BoxSpace::new(self.low.clone(), self.high.clone()))
    }
}

/// What a run has seen of the environment.
#[derive(Default)]
struct Progress {
    /// The seed of the next reset (the first one only, as Gymnasium's convention is).
    seed: Option<u64>,
    /// Steps of the current episode.
    steps: usize,
    /// The first exception raised by the environment (or Ctrl-C).
    error: Option<PyErr>,
}

/// The progress of a run, shared by the system and its observer.
#[derive(Clone, Default)]
pub(crate) struct Shared(Arc<Mutex<Progress>>);

impl Shared {
    fn with<R>(&self, f: impl FnOnce(&mut Progress) -> R) -> R {
        match self.0.lock() {
            Ok(mut progress) => f(&mut progress),
            Err(poisoned) => f(&mut poisoned.into_inner()),
        }
    }

    /// Whether an exception stopped the run.
    pub(crate) fn failed(&self) -> bool {
        self.with(|p| p.error.is_some())
    }

    /// Keeps `error` unless an earlier one is kept.
    fn fail(&self, error: PyErr) {
        self.with(|p| {
            p.error.get_or_insert(error);
        });
    }

    /// The exception that stopped the run, if any.
    pub(crate) fn take_error(&self) -> Option<PyErr> {
        self.with(|p| p.error.take())
    }
}

/// A Gymnasium environment as a [`System`] with discrete actions (`action j` passes
/// `actions[j]` to the environment's `step`).
pub(crate) struct GymSystem<K> {
    env: Py<PyAny>,
    kind: K,
    actions: Vec<Py<PyAny>>,
    gamma: f64,
    max_steps: usize,
    reset_options: Option<Py<PyAny>>,
    progress: Shared,
}

impl<K: ObservationKind> GymSystem<K> {
    /// The environment `env` with its actions, discount, step limit and reset options; the
    /// first reset is seeded with `seed`.
    pub(crate) fn new(
        env: Py<PyAny>,
        kind: K,
        actions: Vec<Py<PyAny>>,
        gamma: f64,
        max_steps: usize,
        reset_options: Option<Py<PyAny>>,
        seed: u64,
    ) -> Self {
        GymSystem {
            env,
            kind,
            actions,
            gamma,
            max_steps,
            reset_options,
            progress: Shared(Arc::new(Mutex::new(Progress {
                seed: Some(seed),
                ..Progress::default()
            }))),
        }
    }

    /// The run's progress (for its observer and for the exception that stopped it).
    pub(crate) fn progress(&self) -> Shared {
        self.progress.clone()
    }

    fn reset(&self, py: Python<'_>) -> PyResult<K::State> {
        let seed = self.progress.with(|p| {
            p.steps = 0;
            p.seed.take()
        });
        let kwargs = PyDict::new(py);
        kwargs.set_item("seed", seed)?;
        if let Some(options) = &self.reset_options {
            kwargs.set_item("options", options.bind(py))?;
        }
        let outcome = self.env.bind(py).call_method("reset", (), Some(&kwargs))?;
        self.kind.read(&outcome.get_item(0)?)
    }

    fn step_python(&self, py: Python<'_>, action: usize) -> PyResult<Step<K::State>> {
        let chosen = self
            .actions
            .get(action)
            .ok_or_else(|| invalid(py, format!("action {action} of {}", self.actions.len())))?;
        let outcome = self.env.bind(py).call_method1("step", (chosen.bind(py),))?;
        let next_state = self.kind.read(&outcome.get_item(0)?)?;
        let reward: f64 = outcome.get_item(1)?.extract()?;
        let terminated: bool = outcome.get_item(2)?.is_truthy()?;
        let truncated: bool = outcome.get_item(3)?.is_truthy()?;
        if !reward.is_finite() {
            return Err(invalid(
                py,
                format!("the environment returned the reward {reward}"),
            ));
        }
        let steps = self.progress.with(|p| {
            p.steps += 1;
            p.steps
        });
        if truncated && !terminated && steps != self.max_steps {
            return Err(invalid(
                py,
                format!(
                    "the environment truncated its episode after {steps} steps, but the step \
                     limit is {}; give max_steps={steps} (or the environment's TimeLimit)",
                    self.max_steps
                ),
            ));
        }
        Ok(Step {
            next_state,
            reward,
            terminated,
        })
    }

    /// The step returned once the run has failed: terminal, so the trial ends.
    fn abandoned(&self) -> Step<K::State> {
        Step {
            next_state: self.kind.placeholder(),
            reward: 0.0,
            terminated: true,
        }
    }
}

impl<K: ObservationKind> System for GymSystem<K> {
    type State = K::State;
    type Action = usize;

    fn state_space(&self) -> Space {
        self.kind.space()
    }

    fn action_space(&self) -> Space {
        Space::Discrete {
            n: self.actions.len(),
        }
    }

    /// Steps the Python environment from its current state (`state` is that state).
    fn step(&self, _state: &K::State, action: &usize, _rng: &mut Rng) -> Step<K::State> {
        if self.progress.failed() {
            return self.abandoned();
        }
        Python::attach(|py| match self.step_python(py, *action) {
            Ok(step) => step,
            Err(error) => {
                self.progress.fail(error);
                self.abandoned()
            }
        })
    }

    fn is_deterministic(&self) -> bool {
        false
    }

    fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Resets the Python environment (seeded on the first reset) and returns its observation.
    fn initial_state(&self, _rng: &mut Rng) -> K::State {
        if self.progress.failed() {
            return self.kind.placeholder();
        }
        Python::attach(|py| match self.reset(py) {
            Ok(state) => state,
            Err(error) => {
                self.progress.fail(error);
                self.kind.placeholder()
            }
        })
    }

    fn test_state(&self) -> K::State {
        self.kind.placeholder()
    }

    fn reward_range(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// Adds the functions and classes to the module.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_function(wrap_pyfunction!(learn::gym_learn, module)?)?;
    module.add_function(wrap_pyfunction!(function::gym_fit, module)?)?;
    Ok(())
}
