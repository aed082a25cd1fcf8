//! Reading and writing every file format of the toolbox: finite MDPs (MDPToolbox-layout
//! `.npz` and a sparse JSON format), Q-tables, transition samples of continuous systems, logs
//! of transitions of finite MDPs, and TOML configuration files.
//!
//! [`read_mdp`] picks the reader from the file extension. Every error names the file and what
//! is wrong with it (a missing array, a wrong shape, a row whose probabilities do not sum to 1).

mod json;
mod npz;
mod q_table;
mod samples;
mod toml;
mod transitions;

use std::path::Path;

pub use json::{parse_json, read_json, to_json, write_json};
pub use npz::{MAX_DENSE_STATES, SINGLE_PRECISION_TOLERANCE, read_npz, read_npz_from, write_npz};
pub use q_table::{read_q_table, write_q_table};
pub use samples::{read_samples, write_samples};
pub use toml::{parse_toml, read_text, read_toml};
pub use transitions::{read_transitions, write_transitions_csv};

use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;

/// Whether `path` names a file format that [`read_mdp`] reads (`.npz` or `.json`).
pub fn is_mdp_file(path: &str) -> bool {
    let lower = path.to_ascii_lowercase();
    lower.ends_with(".npz") || lower.ends_with(".json")
}

/// Reads a finite MDP from a `.npz` or `.json` file; `gamma` overrides the file's discount.
pub fn read_mdp(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    let path = path.as_ref();
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".npz") {
        read_npz(path, gamma)
    } else if lower.ends_with(".json") {
        read_json(path, gamma)
    } else {
        Err(Error::Format(format!(
            "{}: unknown file type (expected .npz or .json)",
            path.display()
        )))
    }
}

/// Writes `contents` to `path` atomically: into a temporary file in the same directory, then
/// renamed over `path`, so that an interrupted write never leaves a truncated file and never
/// destroys an earlier complete one. The temporary file is removed on failure.
pub fn write_atomically(path: impl AsRef<Path>, contents: &[u8]) -> Result<()> {
    let path = path.as_ref();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let temporary = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = std::fs::write(&temporary, contents)
        .and_then(|()| std::fs::rename(&temporary, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        Error::io("write", path, e)
    })
}

/// Writes a finite MDP to a `.npz` or `.json` file, refusing to overwrite an existing file.
pub fn write_mdp(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    if path.exists() {
        return Err(Error::io_message(
            "write",
            path,
            std::io::ErrorKind::AlreadyExists,
            "the file exists (it is not overwritten)",
            ));
    }
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".npz") {
        write_npz(mdp, path)
    } else if lower.ends_with(".json") {
        write_json(mdp, path)
    } else {
        Err(Error::Format(format!(
            "{}: unknown file type (expected .npz or .json)",
            path.display()
        )))
    }
}
