//! Actions and states read from Python, and the batch step that writes every copy's outcome
//! into NumPy buffers with the interpreter released.

use numpy::{PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rlcontrol::data::VectorState;
use rlcontrol::mdp::{ActionValue, Space, System, VectorEnvironment};
use rlcontrol::{with_any_vector_environment, with_vector_environment_actions};

use super::PyVectorEnvironment;
use crate::arrays::reals;
use crate::errors::{IntoPy, invalid};

/// A state given to `reset`.
pub(super) enum StateValue {
    Index(usize),
    Point(Vec<f64>),
}

/// The `repr` of a Python object, for messages.
pub(super) fn repr(object: &Bound<'_, PyAny>) -> String {
    object
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The one element of an array-like of size 1 (`np.array([0.5])`, `[3]`).
fn single_element<'py>(object: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = object.py();
    let array = py.import("numpy")?.getattr("asarray")?.call1((object,))?;
    let size: usize = array.getattr("size")?.extract()?;
    if size != 1 {
        return Err(invalid(
            py,
            format!("action {} has {size} values; expected one", repr(object)),
        ));
    }
    array.call_method1("item", (0,))
}

/// The outcome buffers of a batch step: rewards and flags, one value per copy.
struct Outcome<'a> {
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
}

impl Outcome<'_> {
    fn write<S: System>(&mut self, v: &VectorEnvironment<S>) {
        self.rewards.copy_from_slice(v.rewards());
        self.terminated.copy_from_slice(v.terminated());
        self.truncated.copy_from_slice(v.truncated());
    }
}

/// Writes copy states of `D` coordinates into a float64 buffer of `D N` values.
fn write_points<X: VectorState>(states: &[X], out: &mut [f64]) {
    let d = states.first().map_or(1, |x| x.as_slice().len());
    for (x, o) in states.iter().zip(out.chunks_exact_mut(d)) {
        o.copy_from_slice(x.as_slice());
    }
}

/// Writes finite states into an int64 buffer of `N` values.
fn write_indices(states: &[usize], out: &mut [i64]) {
    for (o, x) in out.iter_mut().zip(states) {
        *o = *x as i64;
    }
}

/// A writable, contiguous buffer of `len` elements.
fn buffer<'a, T: numpy::Element>(
    py: Python<'_>,
    array: &'a mut PyReadwriteArrayDyn<'_, T>,
    len: usize,
    name: &str,
) -> PyResult<&'a mut [T]> {
    let slice = array
        .as_slice_mut()
        .map_err(|_| invalid(py, format!("{name} must be a contiguous array")))?;
    if slice.len() != len {
        return Err(invalid(
            py,
            format!("{name} has {} values; expected {len}", slice.len()),
        ));
    }
    Ok(slice)
}

/// Reads a writable array of `T`, naming its expected dtype when it is another one.
fn writable<'py, T: numpy::Element>(
    object: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
) -> PyResult<PyReadwriteArrayDyn<'py, T>> {
    object.extract().map_err(|_| {
        invalid(
            object.py(),
            format!("{name} must be a writable {dtype} array"),
        )
    })
}

/// Steps copies of a continuous system and writes their states into `observations`.
fn step_points<S: System>(
    py: Python<'_>,
    v: &mut VectorEnvironment<S>,
    actions: &[S::Action],
    observations: &Bound<'_, PyAny>,
    outcome: &mut Outcome<'_>,
) -> PyResult<()>
where
    S::State: VectorState,
{
    let d = v.system().state_space().dimension();
    let mut array = writable::<f64>(observations, "observations", "float64")?;
    let out = buffer(py, &mut array, d * v.len(), "observations")?;
    py.detach(|| {
        v.step(actions)?;
        write_points(v.states(), out);
        outcome.write(v);
        Ok(())
    })
    .py_err(py)
}

/// Steps copies of a continuous system with its own action: `actions` a float64 array of one
/// coordinate per input (the arm's two torques, one voltage or force otherwise) per copy.
fn step_continuous<S: System>(
    py: Python<'_>,
    v: &mut VectorEnvironment<S>,
    actions: &Bound<'_, PyAny>,
    observations: &Bound<'_, PyAny>,
    outcome: &mut Outcome<'_>,
) -> PyResult<()>
where
    S::State: VectorState,
    S::Action: ActionValue,
{
    let n = v.len();
    let inputs = S::Action::DIMENSION;
    let voltages: PyReadonlyArrayDyn<'_, f64> = actions
        .extract()
        .map_err(|_| invalid(py, "actions must be a float64 array for continuous actions"))?;
    let voltages = voltages
        .as_slice()
        .map_err(|_| invalid(py, "actions must be a contiguous array"))?;
    if voltages.len() != n * inputs {
        let message = match inputs {
            1 => format!("{} actions for {n} environments", voltages.len()),
            _ => format!(
                "{} action values for {n} environments of {inputs} inputs; expected ({n}, {inputs})",
                voltages.len()
            ),
        };
        return Err(invalid(py, message));
    }
    if let Some(k) = voltages.iter().position(|a| !a.is_finite()) {
        return Err(invalid(
            py,
            format!(
                "action {} of environment {} is not a finite number",
                voltages[k],
                k / inputs
            ),
        ));
    }
    // The voltages themselves for one input; the arm's torque pairs copied out.
    let actions = S::Action::slice_from_coordinates(voltages);
    step_points(py, v, &actions, observations, outcome)
}

impl PyVectorEnvironment {
    /// Copy `i`'s observation: an int (finite) or a new float64 array of shape (D,).
    pub(super) fn observation_of(&self, py: Python<'_>, i: usize) -> PyResult<Py<PyAny>> {
        with_any_vector_environment!(&self.batch,
            v => {
                let x = v.states()[i].as_slice();
                reals(py, &[x.len()], x.to_vec())
            },
            f => Ok(f.states()[i].into_pyobject(py)?.into_any().unbind()))
    }

    /// A discrete action from Python, checked against the action count.
    fn discrete_action(&self, py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<usize> {
        let n = self.batch.action_count().unwrap_or(0);
        let value: i64 = match action.extract::<i64>() {
            Ok(v) => v,
            Err(_) => single_element(action)?
                .extract::<i64>()
                .map_err(|_| invalid(py, format!("action {} is not an integer", repr(action))))?,
        };
        if value < 0 || value as usize >= n {
            return Err(invalid(
                py,
                format!("action {value} is outside Discrete({n})"),
            ));
        }
        Ok(value as usize)
    }

    /// A continuous action (a voltage) from Python: a number or an array of one number.
    fn continuous_action(py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<f64> {
        let value: f64 = match action.extract::<f64>() {
            Ok(v) => v,
            Err(_) => single_element(action)?
                .extract::<f64>()
                .map_err(|_| invalid(py, format!("action {} is not a number", repr(action))))?,
        };
        if !value.is_finite() {
            return Err(invalid(
                py,
                format!("action {value} is not a finite number"),
            ));
        }
        Ok(value)
    }

    /// A continuous action of `d` inputs (the arm's torques) from Python: `d` finite numbers.
    fn vector_action(py: Python<'_>, action: &Bound<'_, PyAny>, d: usize) -> PyResult<Vec<f64>> {
        let values = crate::arrays::Real::new(action, "action")?.to_vec();
        if values.len() != d {
            return Err(invalid(
                py,
                format!(
                    "action {} has {} values; expected {d}, one per input",
                    repr(action),
                    values.len()
                ),
            ));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(invalid(
                py,
                format!("action {} holds {v}, not a finite number", repr(action)),
            ));
        }
        Ok(values)
    }

    /// A continuous action of the system's type from Python: a number (or an array of one
    /// number) for one input, one number per input otherwise.
    fn continuous_value<A: ActionValue>(py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<A> {
        match A::DIMENSION {
            1 => Ok(A::from_scalar(Self::continuous_action(py, action)?)),
            d => Ok(A::from_coordinates(&Self::vector_action(py, action, d)?)),
        }
    }

    /// A state from Python for `reset(state=...)`.
    pub(super) fn state_from(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
    ) -> PyResult<StateValue> {
        if let Some(v) = self.batch.finite() {
            let n = v.system().num_states();
            let x: i64 = state
                .extract()
                .or_else(|_| single_element(state)?.extract())
                .map_err(|_| invalid(py, format!("state {} is not an integer", repr(state))))?;
            if x < 0 || x as usize >= n {
                return Err(invalid(py, format!("state {x} is outside Discrete({n})")));
            }
            return Ok(StateValue::Index(x as usize));
        }
        let values: Vec<f64> = crate::arrays::Real::new(state, "state")?.to_vec();
        let (low, high) = self.bounds();
        if values.len() != low.len() {
            return Err(invalid(
                py,
                format!(
                    "state has {} values; expected {} (the system's state coordinates)",
                    values.len(),
                    low.len()
                ),
            ));
        }
        for (k, &value) in values.iter().enumerate() {
            if !(value.is_finite() && low[k] <= value && value <= high[k]) {
                return Err(invalid(
                    py,
                    format!("state[{k}] = {value} is outside [{}, {}]", low[k], high[k]),
                ));
            }
        }
        Ok(StateValue::Point(values))
    }

    /// The state box (continuous systems; empty bounds for a finite one).
    pub(super) fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self.batch.state_space() {
            Space::Box(b) => (b.low, b.high),
            Space::Discrete { .. } => (Vec::new(), Vec::new()),
        }
    }

    /// Steps the one copy of a single environment: `(observation, reward, terminated,
    /// truncated)`.
    pub(super) fn step_single(
        &mut self,
        py: Python<'_>,
        action: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyTuple>> {
        if self.len() != 1 {
            return Err(invalid(
                py,
                format!("step_one needs one environment, not {}", self.len()),
            ));
        }
        let index = match self.batch.action_count() {
            Some(_) => Some(self.discrete_action(py, action)?),
            None => None,
        };
        let needs_index = || invalid(py, "a discrete environment needs a discrete action");
        let stepped = with_vector_environment_actions!(&mut self.batch,
            finite f => f.step(&[index.ok_or_else(needs_index)?]),
            discrete d => d.step(&[index.ok_or_else(needs_index)?]),
            continuous c => c.step(&[Self::continuous_value(py, action)?]));
        stepped.py_err(py)?;
        let observation = self.observation_of(py, 0)?;
        let batch = &self.batch;
        let (reward, terminated, truncated) = (
            batch.rewards()[0],
            batch.terminated()[0],
            batch.truncated()[0],
        );
        PyTuple::new(
            py,
            [
                observation,
                reward.into_pyobject(py)?.into_any().unbind(),
                terminated.into_pyobject(py)?.to_owned().into_any().unbind(),
                truncated.into_pyobject(py)?.to_owned().into_any().unbind(),
            ],
        )
        .map(Bound::unbind)
    }

    /// Writes every copy's observation into `observations`.
    pub(super) fn write_observations(
        &self,
        py: Python<'_>,
        observations: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let n = self.len();
        if let Some(f) = self.batch.finite() {
            let mut array = writable::<i64>(observations, "observations", "int64")?;
            write_indices(f.states(), buffer(py, &mut array, n, "observations")?);
            return Ok(());
        }
        let d = self.bounds().0.len();
        let mut array = writable::<f64>(observations, "observations", "float64")?;
        let out = buffer(py, &mut array, d * n, "observations")?;
        with_any_vector_environment!(&self.batch, v => write_points(v.states(), out), _f => ());
        Ok(())
    }

    /// Checks the discrete actions of a batch step into `self.action_buffer`.
    fn read_discrete_actions(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        count: usize,
    ) -> PyResult<()> {
        let n = self.len();
        let actions: PyReadonlyArrayDyn<'_, i64> = actions
            .extract()
            .map_err(|_| invalid(py, "actions must be an int64 array for discrete actions"))?;
        let actions = actions
            .as_slice()
            .map_err(|_| invalid(py, "actions must be a contiguous array"))?;
        if actions.len() != n {
            return Err(invalid(
                py,
                format!("{} actions for {n} environments", actions.len()),
            ));
        }
        for (i, (&a, slot)) in actions
            .iter()
            .zip(self.action_buffer.iter_mut())
            .enumerate()
        {
            if a < 0 || a as usize >= count {
                return Err(invalid(
                    py,
                    format!("action {a} of environment {i} is outside Discrete({count})"),
                ));
            }
            *slot = a as usize;
        }
        Ok(())
    }

    /// The batch step (see the Python method `step`).
    pub(super) fn step_batch(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        observations: &Bound<'_, PyAny>,
        buffers: [&Bound<'_, PyAny>; 3],
    ) -> PyResult<()> {
        let n = self.len();
        let mut rewards = writable::<f64>(buffers[0], "rewards", "float64")?;
        let mut terminated = writable::<bool>(buffers[1], "terminated", "bool")?;
        let mut truncated = writable::<bool>(buffers[2], "truncated", "bool")?;
        let mut outcome = Outcome {
            rewards: buffer(py, &mut rewards, n, "rewards")?,
            terminated: buffer(py, &mut terminated, n, "terminated")?,
            truncated: buffer(py, &mut truncated, n, "truncated")?,
        };
        if let Some(count) = self.batch.action_count() {
            self.read_discrete_actions(py, actions, count)?;
        }
        let chosen = &self.action_buffer;
        with_vector_environment_actions!(&mut self.batch,
            finite f => {
                let mut array = writable::<i64>(observations, "observations", "int64")?;
                let out = buffer(py, &mut array, n, "observations")?;
                py.detach(|| {
                    f.step(chosen)?;
                    write_indices(f.states(), out);
                    outcome.write(f);
                    Ok(())
                })
                .py_err(py)
            },
            discrete d => step_points(py, d, chosen, observations, &mut outcome),
            continuous c => step_continuous(py, c, actions, observations, &mut outcome))
    }
}
