//! Copies and pickles: an environment saves its system, settings and every copy's state,
//! step count, pending reset and generator, so a restored or copied environment continues
//! exactly as the original would.

use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlcontrol::data::VectorState;
use rlcontrol::mdp::{ActionList, System, VectorEnvironment};
use rlcontrol::random::Rng;
use rlcontrol::systems::VectorOptions;
use rlcontrol::with_any_vector_environment;
use serde::{Deserialize, Serialize};

use super::{PyVectorEnvironment, Source, initial_choice};
use crate::errors::{IntoPy, invalid};

/// A copy as saved by pickling: its state, steps, pending reset and generator.
#[derive(Debug, Serialize, Deserialize)]
struct SavedCopy {
    state: Vec<f64>,
    steps: usize,
    pending_reset: bool,
    rng: Rng,
}

fn saved<S: System>(
    v: &VectorEnvironment<S>,
    state: impl Fn(&S::State) -> Vec<f64>,
) -> Vec<SavedCopy> {
    (0..v.len())
        .map(|i| SavedCopy {
            state: state(&v.states()[i]),
            steps: v.steps()[i],
            pending_reset: v.pending_reset()[i],
            rng: v.generators()[i].clone(),
        })
        .collect()
}

impl PyVectorEnvironment {
    /// An independent copy that continues as this environment would.
    pub(super) fn duplicate(&self, py: Python<'_>) -> Self {
        PyVectorEnvironment {
            batch: self.batch.clone(),
            source: match &self.source {
                Source::Spec(s) => Source::Spec(s.clone()),
                Source::Mdp(m) => Source::Mdp(m.clone_ref(py)),
            },
            max_steps: self.max_steps,
            discrete_actions: self.discrete_actions,
            action_values: self.action_values.clone(),
            initial: self.initial,
            preset: self.preset.clone(),
            action_buffer: self.action_buffer.clone(),
        }
    }

    /// What `__reduce__` returns: the restoring function and its arguments.
    pub(super) fn reduce<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py
            .import("rlcontrol._rlcontrol")?
            .getattr("_restore_vector_environment")?;
        let system: Py<PyAny> = match &self.source {
            Source::Spec(s) => s.into_pyobject(py)?.into_any().unbind(),
            Source::Mdp(m) => m.clone_ref(py).into_any(),
        };
        let copies: Vec<SavedCopy> = with_any_vector_environment!(&self.batch,
            v => saved(v, |x| x.to_vec()),
            f => saved(f, |x| vec![*x as f64]));
        let state = serde_json::to_string(&copies)
            .map_err(|e| invalid(py, format!("cannot save the environment: {e}")))?;
        let actions = match self.action_values.is_empty() {
            true => py.None(),
            false => crate::actions::action_rows(py, &self.action_values)?,
        };
        let args = PyTuple::new(
            py,
            [
                system,
                self.len().into_pyobject(py)?.into_any().unbind(),
                self.max_steps.into_pyobject(py)?.into_any().unbind(),
                self.discrete_actions
                    .into_pyobject(py)?
                    .to_owned()
                    .into_any()
                    .unbind(),
                actions.into_pyobject(py)?.into_any().unbind(),
                self.initial.name().into_pyobject(py)?.into_any().unbind(),
                state.into_pyobject(py)?.into_any().unbind(),
            ],
        )?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled `VectorEnvironment`.
#[pyfunction]
#[pyo3(name = "_restore_vector_environment")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn restore_vector_environment(
    py: Python<'_>,
    system: &Bound<'_, PyAny>,
    num_envs: usize,
    max_steps: Option<usize>,
    discrete_actions: bool,
    actions: Option<crate::actions::Actions>,
    initial: &str,
    state: &str,
) -> PyResult<PyVectorEnvironment> {
    let options = VectorOptions {
        num_envs,
        max_steps,
        discrete_actions,
        actions: actions.map(ActionList::from),
        initial: initial_choice(py, initial)?,
        seed: 0,
    };
    let mut env = PyVectorEnvironment::from_python(py, system, options)?;
    let copies: Vec<SavedCopy> = serde_json::from_str(state)
        .map_err(|e| invalid(py, format!("cannot restore the environment: {e}")))?;
    if copies.len() != num_envs {
        return Err(invalid(
            py,
            "cannot restore the environment: wrong number of copies",
        ));
    }
    for (i, c) in copies.into_iter().enumerate() {
        let restored = with_any_vector_environment!(&mut env.batch,
        v => {
            if c.state.len() != v.system().state_space().dimension() {
                return Err(invalid(py, "cannot restore the environment: bad state"));
            }
            v.restore_copy(
                i,
                VectorState::from_slice(&c.state),
                c.steps,
                c.rng,
                c.pending_reset,
            )
        },
        f => match c.state[..] {
            [x] if x >= 0.0 && (x as usize) < f.system().num_states() => {
                f.restore_copy(i, x as usize, c.steps, c.rng, c.pending_reset)
            }
            _ => return Err(invalid(py, "cannot restore the environment: bad state")),
        });
        restored.py_err(py)?;
    }
    Ok(env)
}
