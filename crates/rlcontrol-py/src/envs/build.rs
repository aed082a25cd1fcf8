//! Building the copies from a built-in system's specification or a `FiniteMdp`: the library's
//! [`AnyVectorEnvironment::new`] with the class's keywords as [`VectorOptions`].

use pyo3::prelude::*;
use rlcontrol::systems::{AnyVectorEnvironment, BuiltSystem, VectorOptions};

use super::stepping::repr;
use super::{PyVectorEnvironment, Source};
use crate::errors::{IntoPy, invalid};
use crate::mdp::PyFiniteMdp;

impl PyVectorEnvironment {
    /// The environment of `system` (a specification or a `FiniteMdp`).
    pub(super) fn from_python(
        py: Python<'_>,
        system: &Bound<'_, PyAny>,
        options: VectorOptions,
    ) -> PyResult<Self> {
        if let Ok(mdp) = system.cast::<PyFiniteMdp>() {
            let model = mdp.get().inner.clone();
            let name = mdp
                .get()
                .name
                .clone()
                .unwrap_or_else(|| "finite-mdp".into());
            let source = Source::Mdp(mdp.clone().unbind());
            return Self::build(py, source, BuiltSystem::Finite(name, model), options);
        }
        let spec: String = system.extract().map_err(|_| {
            invalid(
                py,
                format!(
                    "system {} is neither a specification ('dc-motor') nor a FiniteMdp",
                    repr(system)
                ),
            )
        })?;
        let built = py
            .detach(|| rlcontrol::systems::build_system(&spec))
            .py_err(py)?;
        Self::build(py, Source::Spec(spec), built, options)
    }

    fn build(
        py: Python<'_>,
        source: Source,
        built: BuiltSystem,
        options: VectorOptions,
    ) -> PyResult<Self> {
        let preset = built.preset();
        let batch = AnyVectorEnvironment::new(built, &options).py_err(py)?;
        // The copies were built, so the values are the ones they were built with.
        let action_values = options.action_values(preset.as_ref()).py_err(py)?;
        Ok(PyVectorEnvironment {
            batch,
            source,
            max_steps: options.max_steps,
            discrete_actions: options.discrete_actions,
            action_values,
            initial: options.initial,
            preset,
            action_buffer: vec![0; options.num_envs],
        })
    }
}
