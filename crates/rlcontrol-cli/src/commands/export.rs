//! `rlcontrol export`: write a built-in finite system to a file (an existing one is replaced
//! only with `--overwrite`, and checked before the model is built).

use std::process::ExitCode;

use anyhow::Result;
use std::path::Path;

use rlcontrol::files::{check_output, write_mdp, write_replacing};

use crate::target::finite_target;

pub fn run(system: &str, output: &str, overwrite: bool) -> Result<ExitCode> {
    let path = Path::new(output);
    check_output(path, overwrite)?;
    let target = finite_target(system, None, "export")?;
    write_replacing(path, overwrite, |p| write_mdp(&target.mdp, p))?;
    eprintln!(
        "wrote {output}: {}, {}, {}",
        crate::format::plural(target.mdp.num_states(), "state"),
        crate::format::plural(target.mdp.num_actions(), "action"),
        crate::format::plural(target.mdp.num_entries(), "transition")
    );
    Ok(ExitCode::SUCCESS)
}
