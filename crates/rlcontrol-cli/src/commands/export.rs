//! `rlcontrol export`: write a built-in finite system to a file.

use std::process::ExitCode;

use anyhow::Result;
use rlcontrol::files::write_mdp;

use crate::target::finite_target;

pub fn run(system: &str, output: &str) -> Result<ExitCode> {
    let target = finite_target(system, None, "export")?;
    write_mdp(&target.mdp, output)?;
    eprintln!(
        "wrote {output}: {}, {}, {}",
        crate::format::plural(target.mdp.num_states(), "state"),
        crate::format::plural(target.mdp.num_actions(), "action"),
        crate::format::plural(target.mdp.num_entries(), "transition")
    );
    Ok(ExitCode::SUCCESS)
}
