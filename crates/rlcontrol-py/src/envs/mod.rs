//! `VectorEnvironment`: `N` copies of a built-in system (or of a `FiniteMdp`) stepped together
//! by the library's [`AnyVectorEnvironment`], the engine of the Gymnasium environments of
//! `rlcontrol.envs` (one copy, no step limit: Gymnasium's time limit truncates) and of
//! `rlcontrol.vector` (`N` copies, the step limit and next-step autoreset in Rust).
//!
//! A batch step reads the actions from a NumPy array and writes observations, rewards and
//! flags into arrays the caller allocated once, with the interpreter released. Environments
//! pickle and deep-copy with their generators, so a copy continues exactly as the original.
//!
//! | file | holds |
//! |---|---|
//! | `mod.rs` | the class's fields (the copies are the library's `AnyVectorEnvironment`) |
//! | `build.rs` | building the copies from a specification or a `FiniteMdp` |
//! | `python.rs` | the class's Python methods (properties, reset, step, the model) |
//! | `stepping.rs` | actions and states read from Python; batch steps into NumPy buffers |
//! | `pickling.rs` | copies, pickles and their restoration |

mod build;
mod pickling;
mod python;
mod stepping;

use pyo3::prelude::*;
use rlcontrol::mdp::ActionList;
use rlcontrol::systems::{AnyVectorEnvironment, ContinuousPreset, Gridworld, InitialChoice};

use crate::arguments::{Gamma, Reward};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// How first states are chosen, from its name (`default`, `test`, `evaluation`); an unknown
/// name is an `InvalidInputError` naming the three.
fn initial_choice(py: Python<'_>, text: &str) -> PyResult<InitialChoice> {
    text.parse::<InitialChoice>()
        .map_err(rlcontrol::Error::from)
        .py_err(py)
}

/// The system an environment was built from (kept for pickling).
#[derive(Debug)]
enum Source {
    Spec(String),
    Mdp(Py<PyFiniteMdp>),
}

/// `N` copies of a system of the library, stepped together in Rust.
///
/// `VectorEnvironment(system, num_envs=1, max_steps=None, discrete_actions=False,
/// actions=None, initial="default", seed=0)`: `system` is a built-in system's specification
/// (`"dc-motor"`, `"forest:states=10"`) or a `FiniteMdp`; copy `i` is seeded by `seed + i`.
#[pyclass(module = "rlcontrol", name = "VectorEnvironment")]
pub(crate) struct PyVectorEnvironment {
    batch: AnyVectorEnvironment,
    source: Source,
    max_steps: Option<usize>,
    discrete_actions: bool,
    /// The discrete actions of a continuous system (voltages, the arm's torque pairs).
    action_values: ActionList,
    initial: InitialChoice,
    preset: Option<ContinuousPreset>,
    /// Discrete actions of a batch step, converted once per step without allocating.
    action_buffer: Vec<usize>,
}

impl PyVectorEnvironment {
    fn len(&self) -> usize {
        self.batch.len()
    }

    fn check_copy(&self, py: Python<'_>, i: usize) -> PyResult<()> {
        if i >= self.len() {
            return Err(invalid(
                py,
                format!("environment {i} of {}: index out of range", self.len()),
            ));
        }
        Ok(())
    }
}

/// The finite MDP of a gridworld given as map text (`S` start, `G` goal, `#` wall, `.` free).
#[pyfunction]
#[pyo3(signature = (text, reward=Reward(1.0), gamma=Gamma(rlcontrol::systems::GRIDWORLD_GAMMA)))]
#[pyo3(text_signature = "(text, reward=1.0, gamma=...)")]
pub(crate) fn gridworld_from_text(
    py: Python<'_>,
    text: &str,
    reward: Reward,
    gamma: Gamma,
) -> PyResult<PyFiniteMdp> {
    let mdp = Gridworld::parse(text)
        .and_then(|world| world.to_mdp(reward.0, gamma.0))
        .py_err(py)?;
    Ok(PyFiniteMdp::new(mdp, Some("gridworld".into())))
}

/// Adds the class and functions to the module.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PyVectorEnvironment>()?;
    module.add_function(wrap_pyfunction!(
        pickling::restore_vector_environment,
        module
    )?)?;
    module.add_function(wrap_pyfunction!(gridworld_from_text, module)?)?;
    Ok(())
}
