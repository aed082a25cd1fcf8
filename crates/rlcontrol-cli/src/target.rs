//! Resolving the `<system-or-file>` argument into a model.

use std::path::Path;

use anyhow::Result;
use rlcontrol::files::{is_mdp_file, read_mdp};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::systems::{BuiltSystem, build_system};

/// A finite MDP and the name it was given by.
pub struct FiniteTarget {
    /// The system specification or file path.
    pub name: String,
    /// Whether it came from a built-in system (action labels are then values or names).
    pub built_in: bool,
    /// The model.
    pub mdp: FiniteMdp,
}

/// Reads `spec` as a `.npz`/`.json` file or builds it as a built-in finite system; `gamma`
/// overrides the discount factor. `what` names the command for error messages.
pub fn finite_target(spec: &str, gamma: Option<f64>, what: &str) -> Result<FiniteTarget> {
    if is_mdp_file(spec) || (Path::new(spec).is_file() && !spec.contains(':')) {
        let mdp = read_mdp(spec, gamma)?;
        return Ok(FiniteTarget {
            name: spec.to_string(),
            built_in: false,
            mdp,
        });
    }
    let mut mdp = build_system(spec)?.into_finite(what)?;
    if let Some(gamma) = gamma {
        mdp = mdp.with_gamma(gamma)?;
    }
    Ok(FiniteTarget {
        name: spec.to_string(),
        built_in: true,
        mdp,
    })
}

/// Builds any built-in system (finite or continuous) from its specification.
pub fn any_system(spec: &str) -> Result<BuiltSystem> {
    Ok(build_system(spec)?)
}
