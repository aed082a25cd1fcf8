//! Saving learned Q-tables and their greedy policies, as JSON or as NumPy `.npz`.
//!
//! [`write_q_table`] and [`read_q_table`] pick the format from the extension (`.json` or
//! `.npz`). Every value is kept exactly: a table read back is bit-for-bit the table written
//! (`-0.0`, subnormal numbers and all), so it gives the same greedy action in every state.
//! Only finite values are written or read; [`write_q_table`] writes atomically (the file is
//! complete or absent) and never replaces an existing file.
//!
//! # JSON
//!
//! ```json
//! {
//!   "states": 3,
//!   "actions": 2,
//!   "q": [
//!     [0.0, 1.0],
//!     [2.5, -0.5],
//!     [1e-300, 0.30000000000000004]
//!   ],
//!   "policy": [1, 0, 1]
//! }
//! ```
//!
//! - `states` and `actions` (both at least 1) and `q`, an array over states of arrays over
//!   actions, `q[x][u] = Q(x, u)`, are required.
//! - `policy` is the greedy action of every state, `argmax_u Q(x, u)` with ties to the first
//!   action. It is written for the reader's convenience and is optional on reading; when present
//!   it must equal the greedy policy of `q`, otherwise the file is inconsistent (for example
//!   `q` was edited but `policy` was not) and is rejected.
//! - Numbers are written in the shortest form that reads back to the same `f64`, and are read
//!   with correct rounding, so any JSON writer that prints shortest round-trip forms (Python's
//!   `json`, JavaScript) round-trips exactly too. Unknown keys are errors.
//!
//! # NumPy `.npz`
//!
//! | array | shape | type | meaning |
//! |---|---|---|---|
//! | `Q` | `(S, A)` | float64 | `Q[x, u]` |
//! | `policy` | `(S,)` | int64 | greedy action of every state (optional on reading; checked as above) |
//!
//! The archive is written compressed. On reading, `Q` may also be float32 or integer and
//! `policy` any integer type; other arrays are errors. From Python:
//!
//! ```python
//! data = np.load("q.npz"); Q, policy = data["Q"], data["policy"]
//! assert (Q.argmax(axis=1) == policy).all()
//! ```
//!
//! # Example
//!
//! ```
//! use rlcontrol::files::{read_q_table, write_q_table};
//! use rlcontrol::tabular::QTable;
//!
//! let dir = std::env::temp_dir().join(format!("rlcontrol-q-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let q = QTable::from_rows(&[[0.0, 1.0], [0.1 + 0.2, -0.0]]);
//! let path = dir.join("q.json");
//! write_q_table(&q, &path)?;
//! assert_eq!(read_q_table(&path)?, q);
//! assert!(write_q_table(&q, &path).is_err()); // never overwrites
//! std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::io::{Read, Seek};
use std::path::Path;

use ndarray::{Array1, Array2};
use serde::Deserialize;

use super::npz_arrays::{ElementType, NpzArchive, compressed_npz, read_npz_file, shape_text};
use super::write_new_atomically;
use crate::error::{Error, Result};
use crate::tabular::QTable;

/// The two formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Json,
    Npz,
}

/// The format named by the extension of `path`.
fn format_of(path: &Path) -> Result<Format> {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".json") {
        Ok(Format::Json)
    } else if lower.ends_with(".npz") {
        Ok(Format::Npz)
    } else {
        Err(Error::Format("unknown file type (expected .json or .npz)".into()).in_file(path))
    }
}

/// Checks that the table has states and actions and that every value is finite.
fn check_values(q: &QTable) -> Result<()> {
    if q.num_states() == 0 {
        return Err(Error::Format("the Q-table has no states".into()));
    }
    if q.num_actions() == 0 {
        return Err(Error::Format("the Q-table has no actions".into()));
    }
    for x in 0..q.num_states() {
        for (u, &v) in q.row(x).iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::Format(format!(
                    "state {x}, action {u}: Q is {v}, not finite"
                )));
            }
        }
    }
    Ok(())
}

/// Checks a stored policy against the greedy policy of `q`.
fn check_policy(q: &QTable, policy: &[i128]) -> Result<()> {
    if policy.len() != q.num_states() {
        return Err(Error::Format(format!(
            "the file is inconsistent: policy has {} entries but Q has {} states",
            policy.len(),
            q.num_states()
        )));
    }
    for (x, &stored) in policy.iter().enumerate() {
        let greedy = q.greedy_action(x);
        if stored != greedy as i128 {
            return Err(Error::Format(format!(
                "the file is inconsistent: policy gives action {stored} in state {x}, but the \
                 greedy action of Q there is {greedy} (the first action of largest value)"
            )));
        }
    }
    Ok(())
}

/// Writes `q` and its greedy policy to a `.json` or `.npz` file (by extension). Refuses to
/// overwrite an existing file, and to write a table without states or actions or with a value
/// that is not finite (the error names the state and action).
///
/// - JSON: `{"states": S, "actions": A, "q": [[Q(0,0), ...], ...], "policy": [h(0), ...]}`,
///   one line per state, every number in the shortest form that reads back to the same `f64`;
/// - `.npz` (compressed): `Q`, float64 of shape `(S, A)`, and `policy`, int64 of shape `(S,)`,
///   so that `np.load(path)["Q"]` works.
///
/// `policy` is the greedy action of every state (ties to the first action). [`read_q_table`]
/// gives back the identical table, bit for bit.
pub fn write_q_table(q: &QTable, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let format = format_of(path)?;
    check_values(q).map_err(|e| e.in_file(path))?;
    let bytes = match format {
        Format::Json => to_json_text(q).into_bytes(),
        Format::Npz => {
            let values =
                Array2::from_shape_vec((q.num_states(), q.num_actions()), q.values().to_vec())
                    .map_err(|e| Error::Format(format!("cannot shape Q ({e})")).in_file(path))?;
            let policy: Array1<i64> = q.greedy_policy().iter().map(|&u| u as i64).collect();
            compressed_npz(|npz| {
                npz.add_array("Q", &values)?;
                npz.add_array("policy", &policy)?;
                Ok(())
            })
            .map_err(|e| Error::io_message("write", path, std::io::ErrorKind::Other, e))?
        }
    };
    write_new_atomically(path, &bytes)
}

/// The JSON text of a checked table: one line per state.
fn to_json_text(q: &QTable) -> String {
    // serde_json prints the shortest decimal that reads back to the same f64 (ryu).
    let number = |v: f64| {
        serde_json::Number::from_f64(v).map_or_else(|| "null".to_string(), |n| n.to_string())
    };
    let rows: Vec<String> = (0..q.num_states())
        .map(|x| {
            let values: Vec<String> = q.row(x).iter().map(|&v| number(v)).collect();
            format!("    [{}]", values.join(", "))
        })
        .collect();
    let policy: Vec<String> = q.greedy_policy().iter().map(usize::to_string).collect();
    format!(
        "{{\n  \"states\": {},\n  \"actions\": {},\n  \"q\": [\n{}\n  ],\n  \"policy\": [{}]\n}}\n",
        q.num_states(),
        q.num_actions(),
        rows.join(",\n"),
        policy.join(", ")
    )
}

/// Reads a Q-table from a `.json` or `.npz` file (by extension), in the layouts written by
/// [`write_q_table`]. `policy` is optional; when present it must be the greedy policy of the
/// values (ties to the first action), else the file is reported as inconsistent. JSON numbers
/// are converted with correct rounding and unknown keys are errors; in `.npz`, `Q` may also be
/// float32 or integer and `policy` any integer type, and other arrays are errors.
///
/// Errors are one line naming the file and the problem: a value that is not finite (with its
/// state and action), a shape that does not fit, an inconsistent policy (with the state).
pub fn read_q_table(path: impl AsRef<Path>) -> Result<QTable> {
    let path = path.as_ref();
    match format_of(path)? {
        Format::Json => {
            let text = crate::memory::read_bounded_text(
                path,
                super::json::text_limit(),
                "more than a Q-table in memory can hold",
            )?;
            parse_json_text(&text).map_err(|e| e.in_file(path))
        }
        Format::Npz => read_npz_file(path, read_npz_archive),
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct QFile {
    states: usize,
    actions: usize,
    q: Vec<Vec<f64>>,
    #[serde(default)]
    policy: Option<Vec<usize>>,
}

/// Parses the JSON form.
fn parse_json_text(text: &str) -> Result<QTable> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let file: QFile = serde_json::from_str(text).map_err(|e| Error::Format(e.to_string()))?;
    if file.states == 0 || file.actions == 0 {
        return Err(Error::Format(format!(
            "\"states\" is {} and \"actions\" is {}; both must be at least 1",
            file.states, file.actions
        )));
    }
    if file.q.len() != file.states {
        return Err(Error::Format(format!(
            "\"q\" has {} rows but \"states\" is {}",
            file.q.len(),
            file.states
        )));
    }
    if let Some((x, row)) = file
        .q
        .iter()
        .enumerate()
        .find(|(_, row)| row.len() != file.actions)
    {
        return Err(Error::Format(format!(
            "row {x} of \"q\" (state {x}) has {} values but \"actions\" is {}",
            row.len(),
            file.actions
        )));
    }
    // serde_json is built with `float_roundtrip`: every f64 reads back bit-exactly.
    let values: Vec<f64> = file.q.into_iter().flatten().collect();
    let q = QTable::from_values(file.states, file.actions, values)?;
    check_values(&q)?;
    if let Some(policy) = &file.policy {
        let policy: Vec<i128> = policy.iter().map(|&u| u as i128).collect();
        check_policy(&q, &policy)?;
    }
    Ok(q)
}

/// Reads the `.npz` form from an open archive.
fn read_npz_archive<R: Read + Seek>(mut npz: NpzArchive<R>) -> Result<QTable> {
    npz.check_names(
        &["Q"],
        &["policy"],
        "expected Q of shape (S, A) and optionally policy of shape (S,)",
    )?;
    let q = npz.array("Q")?;
    q.expect_ndim(2, "Q", "(S, A)")?;
    let [states, actions] = q.shape[..] else {
        unreachable!("two dimensions checked above")
    };
    if states == 0 || actions == 0 {
        return Err(Error::Shape(format!(
            "Q has shape {}; expected at least one state and one action",
            shape_text(&q.shape)
        )));
    }
    if q.element_type == ElementType::Bool {
        return Err(Error::Format(
            "Q holds booleans; expected float64 values".into(),
        ));
    }
    let q_table = QTable::from_values(states, actions, q.into_reals())?;
    check_values(&q_table)?;
    if npz.has("policy") {
        let policy = npz.array("policy")?;
        if policy.shape != [states] {
            return Err(Error::Shape(format!(
                "the file is inconsistent: policy has shape {} but Q has shape ({states}, {actions}); expected ({states},)",
                shape_text(&policy.shape)
            )));
        }
        if policy.element_type == ElementType::Bool {
            return Err(Error::Format(
                "policy holds booleans; expected int64 action indices".into(),
            ));
        }
        let policy = policy.integers().map_err(|(x, u)| {
            Error::Format(format!("policy, state {x}: {u} is not an action index"))
        })?;
        check_policy(&q_table, &policy)?;
    }
    Ok(q_table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn awkward_numbers_read_back_exactly() {
        let text = r#"{"states": 2, "actions": 1, "q": [[-0.0], [3.9661064030103885]]}"#;
        let q = parse_json_text(text).unwrap();
        assert_eq!(q.get(1, 0).to_bits(), 3.9661064030103885f64.to_bits());
        assert!(q.get(0, 0).is_sign_negative());
    }
}
