//! The library's presets as Python dicts: what every front end starts from
//! (`rlcontrol::experiment::presets`).

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rlcontrol::experiment::Experiment;
use rlcontrol::experiment::presets::GymPreset;

use crate::errors::IntoPy;
use crate::settings::to_python;

/// The experiment of `algorithm` on `system` at the library's defaults, as the dict an
/// experiment file would hold (`rlcontrol learn SYSTEM --algorithm ALGORITHM --show-settings`
/// prints the same settings).
#[pyfunction]
pub(crate) fn preset<'py>(
    py: Python<'py>,
    system: &str,
    algorithm: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let value = Experiment::preset(system, algorithm)
        .and_then(|e| e.to_json())
        .py_err(py)?;
    to_python(py, &value)
}

/// The defaults of `rlcontrol.gym` on any Gymnasium environment: trials, gamma, RBF centres
/// per observation coordinate, samples of the offline fits, seed.
#[pyfunction]
pub(crate) fn gym_preset(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let preset = GymPreset::default();
    let dict = PyDict::new(py);
    dict.set_item("trials", preset.trials)?;
    dict.set_item("gamma", preset.gamma)?;
    dict.set_item("rbf_centres", preset.rbf_centres)?;
    dict.set_item("samples", preset.samples)?;
    dict.set_item("seed", preset.seed)?;
    Ok(dict)
}
