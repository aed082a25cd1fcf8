//! The built-in systems: `build("name:key=value,...")`, `names()`, `info(name)`, and the
//! `System` class of the continuous ones (the DC motor, the pendulum swing-up, the car on the
//! hill).

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::mdp::{Space, System};
use rlcontrol::systems::{BuiltSystem, ContinuousSystem, SYSTEMS, SystemKind};
use rlcontrol::with_continuous_system;

use crate::arrays::reals;
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

/// A continuous-state built-in system (the DC motor, the pendulum swing-up, the car on the hill), as
/// `rlcontrol.systems.build` returns it.
#[pyclass(module = "rlcontrol", name = "System", frozen)]
pub(crate) struct PySystem {
    pub(crate) spec: String,
    pub(crate) name: String,
    pub(crate) system: ContinuousSystem,
}

#[pymethods]
impl PySystem {
    /// The name of the built-in system (`dc-motor`, `pendulum`, `car-on-hill`).
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// The specification it was built from (`pendulum:gamma=0.95`).
    #[getter]
    fn spec(&self) -> String {
        self.spec.clone()
    }

    /// The discount factor `γ`.
    #[getter]
    fn gamma(&self) -> f64 {
        self.system.gamma()
    }

    /// The state box as `(low, high)`, two float64 arrays.
    #[getter]
    fn state_bounds(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        match with_continuous_system!(&self.system, s => s.state_space()) {
            Space::Box(b) => {
                let d = b.dimension();
                Ok((reals(py, &[d], b.low)?, reals(py, &[d], b.high)?))
            }
            Space::Discrete { n } => Err(invalid(py, format!("a discrete state space of {n}"))),
        }
    }

    /// The standard test state of the literature, as a float64 array.
    #[getter]
    fn test_state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let x = self.system.test_state();
        reals(py, &[x.len()], x)
    }

    /// The discrete actions (voltages, forces) of the library's Q-based methods: a list of
    /// floats, or of lists of floats for a system of several inputs (the arm's torque pairs).
    #[getter]
    fn actions(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        crate::actions::action_rows(py, &self.system.preset().actions)
    }

    /// The sampling time `Ts` in seconds.
    #[getter]
    fn sampling_time(&self) -> f64 {
        self.system.preset().sampling_time
    }

    fn __repr__(&self) -> String {
        format!("System({:?}, gamma={})", self.spec, self.system.gamma())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PySystem>() {
            Ok(other) => other.get().system == self.system,
            Err(_) => false,
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let build = py.import("rlcontrol._rlcontrol")?.getattr("build_system")?;
        Ok((build, (self.spec.clone(),)))
    }
}

/// Builds the built-in system `spec` names (`name` or `name:key=value,...`): a `FiniteMdp`
/// for the finite ones, a `System` for the continuous ones.
#[pyfunction]
pub(crate) fn build_system(py: Python<'_>, spec: &str) -> PyResult<Py<PyAny>> {
    let built = py
        .detach(|| rlcontrol::systems::build_system(spec))
        .py_err(py)?;
    let name = spec.split(':').next().unwrap_or(spec).trim().to_string();
    let object = match built {
        BuiltSystem::Finite(name, mdp) => {
            Py::new(py, PyFiniteMdp::new(mdp, Some(name)))?.into_any()
        }
        BuiltSystem::Continuous(system) => Py::new(
            py,
            PySystem {
                spec: spec.to_string(),
                name,
                system,
            },
        )?
        .into_any(),
    };
    Ok(object)
}

/// The names of the built-in systems.
#[pyfunction]
pub(crate) fn system_names() -> Vec<&'static str> {
    SYSTEMS.iter().map(|s| s.name).collect()
}

/// What the catalog says of a built-in system: its summary, kind (`finite` or `continuous`)
/// and parameters with their defaults and descriptions.
#[pyfunction]
pub(crate) fn system_info<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let info = rlcontrol::systems::system_info(name).py_err(py)?;
    let dict = PyDict::new(py);
    dict.set_item("name", info.name)?;
    dict.set_item("summary", info.summary)?;
    let kind = match info.kind {
        SystemKind::Finite => "finite",
        SystemKind::Continuous => "continuous",
    };
    dict.set_item("kind", kind)?;
    let parameters = PyDict::new(py);
    for p in info.parameters {
        let entry = PyDict::new(py);
        entry.set_item("default", p.default)?;
        entry.set_item("description", p.description)?;
        parameters.set_item(p.name, entry)?;
    }
    dict.set_item("parameters", parameters)?;
    Ok(dict)
}
