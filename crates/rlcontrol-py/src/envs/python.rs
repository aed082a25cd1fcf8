//! The Python methods of `VectorEnvironment`: construction, what the system says about
//! itself, seeding and resets, single and batch steps, the finite model, copies and pickles.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rlcontrol::data::VectorState;
use rlcontrol::mdp::{ActionList, Space, System};
use rlcontrol::systems::VectorOptions;
use rlcontrol::with_any_vector_environment;

use super::stepping::StateValue;
use super::{PyVectorEnvironment, Source, initial_choice};
use crate::arguments::{CopyIndex, MaxSteps, NumEnvs, Seed};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

#[pymethods]
impl PyVectorEnvironment {
    #[new]
    #[pyo3(signature = (system, num_envs=NumEnvs(1), max_steps=None, discrete_actions=false, actions=None, initial="default", seed=Seed(0)))]
    #[pyo3(
        text_signature = "(system, num_envs=1, max_steps=None, discrete_actions=False, actions=None, initial=\"default\", seed=0)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        system: &Bound<'_, PyAny>,
        num_envs: NumEnvs,
        max_steps: Option<MaxSteps>,
        discrete_actions: bool,
        actions: Option<crate::actions::Actions>,
        initial: &str,
        seed: Seed,
    ) -> PyResult<Self> {
        let options = VectorOptions {
            num_envs: num_envs.0,
            max_steps: max_steps.map(|m| m.0),
            discrete_actions,
            actions: actions.map(ActionList::from),
            initial: initial_choice(py, initial)?,
            seed: seed.0,
        };
        Self::from_python(py, system, options)
    }

    /// Number of copies `N`.
    #[getter]
    fn num_envs(&self) -> usize {
        self.len()
    }

    /// Whether the system is a finite MDP (observations are state indices).
    #[getter]
    fn is_finite(&self) -> bool {
        self.batch.is_finite()
    }

    /// The step limit of an episode, `None` for none.
    #[getter]
    fn max_steps(&self) -> Option<usize> {
        self.max_steps
    }

    /// Whether a continuous system takes discrete actions (the voltages `action_values`).
    #[getter]
    fn discrete_actions(&self) -> bool {
        self.discrete_actions
    }

    /// How first states are chosen: `default`, `test` or `evaluation`.
    #[getter]
    fn initial(&self) -> &'static str {
        self.initial.name()
    }

    /// The specification of the built-in system, `None` for a `FiniteMdp` given directly.
    #[getter]
    fn spec(&self) -> Option<String> {
        match &self.source {
            Source::Spec(s) => Some(s.clone()),
            Source::Mdp(_) => None,
        }
    }

    /// Number of discrete actions, `None` for a continuous action.
    #[getter]
    fn num_actions(&self) -> Option<usize> {
        self.batch.action_count()
    }

    /// The discrete actions of a continuous system (empty for a finite one): a list of
    /// floats (voltages), a list of lists for a system of several inputs (the arm's pairs).
    #[getter]
    fn action_values(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        crate::actions::action_rows(py, &self.action_values)
    }

    /// The bounds `(low, high)` of a continuous action (the voltage or force range): two
    /// floats, or two lists of floats for a system of several inputs (the arm's torques).
    #[getter]
    fn action_bounds(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let Some(Space::Box(range)) = self.batch.continuous_action_space() else {
            return Ok(None);
        };
        let bounds = if range.high.len() == 1 {
            let max = range.high[0];
            (-max, max).into_pyobject(py)?.into_any().unbind()
        } else {
            (range.low, range.high)
                .into_pyobject(py)?
                .into_any()
                .unbind()
        };
        Ok(Some(bounds))
    }

    /// Number of states of a finite system, `None` for a continuous one.
    #[getter]
    fn num_states(&self) -> Option<usize> {
        self.batch.finite().map(|f| f.system().num_states())
    }

    /// The state box `(low, high)` of a continuous system (lists of two floats).
    #[getter]
    fn state_bounds(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        (!self.batch.is_finite()).then(|| self.bounds())
    }

    /// The discount factor `γ` of the system.
    #[getter]
    fn gamma(&self) -> f64 {
        self.batch.gamma()
    }

    /// The bounds `(min, max)` of a step's reward.
    #[getter]
    fn reward_range(&self) -> (f64, f64) {
        self.batch.reward_range()
    }

    /// The test state: an int (finite) or a list `[angle, velocity]`.
    #[getter]
    fn test_state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        with_any_vector_environment!(&self.batch,
            v => Ok(v.system().test_state().to_vec().into_pyobject(py)?.into_any().unbind()),
            f => Ok(f.system().test_state().into_pyobject(py)?.into_any().unbind()))
    }

    /// The terminal flags of a finite system's states (empty for a continuous one).
    #[getter]
    fn terminal_states(&self) -> Vec<bool> {
        self.batch
            .finite()
            .map(|f| f.system().terminal_states().to_vec())
            .unwrap_or_default()
    }

    /// The preset's sampling time `Ts` (s) of a continuous system.
    #[getter]
    fn sampling_time(&self) -> Option<f64> {
        self.preset.as_ref().map(|p| p.sampling_time)
    }

    /// The preset's step limit of a learning trial of a continuous system.
    #[getter]
    fn trial_steps(&self) -> Option<usize> {
        self.preset.as_ref().map(|p| p.trial_steps)
    }

    /// The preset's evaluation set of a continuous system, a list of states (each a list of
    /// its coordinates, `[angle, velocity]` for the DC motor).
    #[getter]
    fn evaluation_states(&self) -> Vec<Vec<f64>> {
        self.preset
            .as_ref()
            .map(|p| p.evaluation_states.clone())
            .unwrap_or_default()
    }

    /// Reseeds copy `i`'s generator with `seed`.
    fn seed(&mut self, py: Python<'_>, i: CopyIndex, seed: Seed) -> PyResult<()> {
        self.batch.seed_copy(i.0, seed.0).py_err(py)
    }

    /// Resets copy `i` and returns its observation: from `state` if given, else drawn from
    /// `initial` (`default`, `test`, `evaluation`; the environment's own if `None`).
    #[pyo3(signature = (i, initial=None, state=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        i: CopyIndex,
        initial: Option<&str>,
        state: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let i = i.0;
        self.check_copy(py, i)?;
        if let Some(state) = state {
            let reset = match self.state_from(py, state)? {
                StateValue::Index(x) => with_any_vector_environment!(&mut self.batch,
                    _v => Ok(()),
                    f => f.reset_copy_to(i, x)),
                StateValue::Point(x) => with_any_vector_environment!(&mut self.batch,
                    v => v.reset_copy_to(i, VectorState::from_slice(&x)),
                    _f => Ok(())),
            };
            reset.py_err(py)?;
        } else if let Some(mode) = initial {
            let mode = initial_choice(py, mode)?;
            self.batch
                .reset_copy_as(i, mode, self.preset.as_ref())
                .py_err(py)?;
        } else {
            self.batch.reset_copy(i).py_err(py)?;
        }
        self.observation_of(py, i)
    }

    /// Copy `i`'s observation: an int (finite) or a new float64 array `[angle, velocity]`.
    fn observation(&self, py: Python<'_>, i: CopyIndex) -> PyResult<Py<PyAny>> {
        self.check_copy(py, i.0)?;
        self.observation_of(py, i.0)
    }

    /// Steps the one copy of a single environment: `(observation, reward, terminated,
    /// truncated)` (the observation a new object).
    fn step_one(&mut self, py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<Py<PyTuple>> {
        self.step_single(py, action)
    }

    /// Writes every copy's observation into `observations` (int64 `(N,)` for a finite system,
    /// float64 `(N, 2)` otherwise).
    fn observations(&self, py: Python<'_>, observations: &Bound<'_, PyAny>) -> PyResult<()> {
        self.write_observations(py, observations)
    }

    /// Steps every copy with `actions` (int64 `(N,)` for discrete actions, float64 `(N,)` or
    /// `(N, 1)` for voltages, `(N, 2)` for the robot arm's torques) and writes the outcome into the given arrays (observations as
    /// in `observations`, rewards float64 `(N,)`, flags bool `(N,)`), with the interpreter
    /// released. A copy whose last step ended its episode is reset instead (next-step autoreset).
    fn step(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        observations: &Bound<'_, PyAny>,
        rewards: &Bound<'_, PyAny>,
        terminated: &Bound<'_, PyAny>,
        truncated: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        self.step_batch(py, actions, observations, [rewards, terminated, truncated])
    }

    /// The finite MDP the environment simulates (finite systems).
    fn finite_mdp(&self, py: Python<'_>) -> PyResult<PyFiniteMdp> {
        match (self.batch.finite(), &self.source) {
            (Some(_), Source::Mdp(mdp)) => {
                let mdp = mdp.get();
                Ok(PyFiniteMdp::new(mdp.inner.clone(), mdp.name.clone()))
            }
            (Some(f), Source::Spec(spec)) => Ok(PyFiniteMdp::new(
                f.system().clone(),
                Some(spec.split(':').next().unwrap_or(spec).trim().to_string()),
            )),
            (None, _) => Err(invalid(py, "a continuous system has no finite model")),
        }
    }

    /// The model in Gymnasium's toy-text format: `{s: {a: [(p, s', r, terminated)]}}`
    /// (finite systems; `terminated` says that `s'` is terminal).
    fn toy_text_model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let Some(f) = self.batch.finite() else {
            return Err(invalid(py, "a continuous system has no finite model"));
        };
        let mdp = f.system();
        let terminal = mdp.terminal_states();
        let model = PyDict::new(py);
        for x in 0..mdp.num_states() {
            let actions = PyDict::new(py);
            for u in 0..mdp.num_actions() {
                let row = mdp.row(x, u);
                let entries = PyList::empty(py);
                for ((&next, &p), &r) in row.next.iter().zip(row.probability).zip(row.reward) {
                    entries.append((p, next as usize, r, terminal[next as usize]))?;
                }
                actions.set_item(u, entries)?;
            }
            model.set_item(x, actions)?;
        }
        Ok(model)
    }

    fn __repr__(&self) -> String {
        let what = match &self.source {
            Source::Spec(s) => format!("{s:?}"),
            Source::Mdp(_) => "FiniteMdp".into(),
        };
        format!(
            "VectorEnvironment({what}, num_envs={}, discrete_actions={})",
            self.len(),
            if self.discrete_actions {
                "True"
            } else {
                "False"
            }
        )
    }

    fn __copy__(&self, py: Python<'_>) -> Self {
        self.duplicate(py)
    }

    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> Self {
        self.duplicate(py)
    }

    /// Pickles the system, the settings and every copy's state and generator.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        self.reduce(py)
    }
}
