//! Transitions recorded on a plant: the data that offline (batch) learning starts from.
//!
//! [`read_transitions`] reads a log of transitions of a finite MDP from a CSV file (`.csv`) or a
//! NumPy archive (`.npz`), checks every value against the numbers of states and actions, and
//! returns one [`LoggedTransition`] per row. [`write_transitions_csv`] writes the CSV form.
//!
//! # Columns
//!
//! | column | values | meaning |
//! |---|---|---|
//! | `state` | integer in `[0, states)` | the state `x_k` |
//! | `action` | integer in `[0, actions)` | the action `u_k` applied in it |
//! | `reward` | finite number | the reward `r_{k+1}` |
//! | `next_state` | integer in `[0, states)` | the state `x_{k+1}` reached |
//! | `terminated` | flag | `x_{k+1}` is terminal: its value is 0, learners do not bootstrap from it |
//! | `episode_end` | flag | the episode ends with this transition (terminated, or cut by a time limit or the operator); the next row starts a new episode |
//! | `next_action` | optional integer in `[0, actions)` | the action applied in `x_{k+1}` (for SARSA-like learners); absent when not recorded |
//!
//! The first six columns are required, `next_action` is optional; any other column is an error
//! (so a misspelt name never goes unnoticed). A terminated transition must end its episode:
//! `terminated` implies `episode_end`. An episode cut by a time limit has `episode_end` without
//! `terminated`: its next state still has a value.
//!
//! # CSV
//!
//! Comma separated, UTF-8 (a leading byte-order mark is accepted), with a header row naming the
//! columns in any order; spaces around fields are ignored and empty lines are skipped.
//!
//! ```csv
//! state,action,reward,next_state,terminated,episode_end,next_action
//! 0,1,0.0,1,0,0,1
//! 1,1,-0.5,2,0,0,0
//! 2,0,5.0,3,1,1,
//! 4,1,1e-3,4,false,TRUE,
//! ```
//!
//! - integers are written as such (`3`); an integral number such as `3.0` (what pandas writes for
//!   a column with missing values) is accepted, `3.5` is an error;
//! - flags are `0` or `1` (also `0.0`, `1.0`) or `true`/`false` in any letter case;
//! - an empty `next_action` means "not recorded" ([`None`]); the column may be left out entirely.
//!
//! # NumPy `.npz`
//!
//! One 1-D array per column, named as the column and all of the same length (array index `k` is
//! transition `k`), for example from Python:
//!
//! ```python
//! np.savez_compressed("log.npz", state=s, action=a, reward=r, next_state=s2,
//!                     terminated=done, episode_end=done | truncated, next_action=a2)
//! ```
//!
//! Index arrays may hold any integer type (or floats with integral values), `reward` floats or
//! integers, the flags booleans or integers/floats equal to 0 or 1. In `next_action`, `-1` means
//! "not recorded". Compressed and uncompressed archives are read.
//!
//! # Errors
//!
//! Every problem is one line naming the file, the place and the column, for example
//!
//! ```text
//! log.csv: row 3 (line 4), column next_state: 7 is outside [0, 5) (the MDP has 5 states)
//! log.npz: index 2, array reward: NaN is not finite
//! log.csv: row 9 (line 10), columns terminated and episode_end: terminated is true but episode_end is false; a terminated transition ends its episode
//! ```
//!
//! CSV rows are counted from 1 (the first data row after the header) and the line of the file
//! is given too; `.npz` places are array indices, counted from 0 as in NumPy.
//!
//! # Code
//!
//! This file reads and writes files; `csv.rs` and `npz.rs` turn the two forms into rows of raw
//! values, which `check.rs` checks and turns into transitions, with the messages above.

mod check;
mod csv;
mod npz;

use std::path::Path;

use super::npz_arrays::read_npz_file;
use super::write_new_atomically;
use crate::data::LoggedTransition;
use crate::error::{Error, Result};

/// The required columns, in the order of the written files and of the checks.
const REQUIRED: [&str; 6] = [
    "state",
    "action",
    "reward",
    "next_state",
    "terminated",
    "episode_end",
];

/// The optional column.
const NEXT_ACTION: &str = "next_action";

/// The header row of the written CSV files.
const HEADER: &str = "state,action,reward,next_state,terminated,episode_end,next_action";

/// Reads logged transitions from a CSV (`.csv`) or NumPy (`.npz`) file, checking every value:
/// states in `[0, states)`, actions in `[0, actions)`, finite rewards, and that a terminated
/// transition ends its episode.
///
/// The columns are `state`, `action`, `reward`, `next_state`, `terminated`, `episode_end` (all
/// required) and `next_action` (optional; see [`LoggedTransition`] for their meaning); any other
/// column is an error.
///
/// - CSV: a header row naming the columns in any order, then one transition per row. Indices
///   are integers (`3`, or an integral `3.0`); flags are `0`/`1` or `true`/`false` in any case;
///   an empty `next_action` field means "not recorded". Spaces around fields, empty lines and a
///   leading byte-order mark are ignored.
/// - `.npz`: one 1-D array per column, all of the same length; integer, float (integral values)
///   or boolean (flags) arrays; `-1` in `next_action` means "not recorded".
///
/// ```csv
/// state,action,reward,next_state,terminated,episode_end,next_action
/// 0,1,0.0,1,0,0,1
/// 1,1,-0.5,2,0,0,0
/// 2,0,5.0,3,1,1,
/// ```
///
/// Errors are one line naming the file, the row (CSV: data rows from 1, with the line of the
/// file) or the array index (`.npz`, from 0) and the column, e.g.
/// `log.csv: row 3 (line 4), column next_state: 7 is outside [0, 5) (the MDP has 5 states)`.
pub fn read_transitions(
    path: impl AsRef<Path>,
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    let path = path.as_ref();
    if states == 0 {
        return Err(Error::setting("states", 0, "at least 1"));
    }
    if actions == 0 {
        return Err(Error::setting("actions", 0, "at least 1"));
    }
    // A logged transition keeps its indices as u32.
    const MOST: usize = u32::MAX as usize + 1;
    if states > MOST {
        return Err(Error::setting("states", states, "at most 2^32 in a log"));
    }
    if actions > MOST {
        return Err(Error::setting("actions", actions, "at most 2^32 in a log"));
    }
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".npz") {
        read_npz_file(path, |archive| npz::read_archive(archive, states, actions))
    } else if lower.ends_with(".csv") {
        let file = std::fs::File::open(path).map_err(|e| Error::io("read", path, e))?;
        // A log is read as it is parsed: at most what memory can hold, text only.
        let text = crate::memory::TextReader::new(file, super::json::text_limit());
        csv::read(text, states, actions).map_err(|e| e.in_file(path))
    } else {
        Err(Error::Format("unknown file type (expected .csv or .npz)".into()).in_file(path))
    }
}

/// Writes `transitions` as CSV with all seven columns (flags as 0/1, an empty `next_action` for
/// [`None`], rewards in their shortest form that reads back to the same `f64`), atomically: the
/// file is complete or absent. Refuses to overwrite an existing file, and to write a non-finite reward or a terminated transition that
/// does not end its episode (which [`read_transitions`] would reject).
pub fn write_transitions_csv(
    path: impl AsRef<Path>,
    transitions: &[LoggedTransition],
) -> Result<()> {
    let path = path.as_ref();
    for (k, t) in transitions.iter().enumerate() {
        if !t.reward.is_finite() {
            return Err(Error::Format(format!(
                "transition {k}: reward {:?} is not finite; only finite rewards are written",
                t.reward
            ))
            .in_file(path));
        }
        if t.terminated && !t.episode_end {
            return Err(Error::Format(format!(
                "transition {k}: terminated is true but episode_end is false; a terminated transition ends its episode"
            ))
            .in_file(path));
        }
    }
    write_new_atomically(path, csv::text(transitions).as_bytes())
}
