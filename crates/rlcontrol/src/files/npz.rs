//! Finite MDPs in NumPy `.npz` files, in the layout of MDPToolbox.
//!
//! - `P`: transition probabilities, shape `(A, S, S)`: `P[a, s, s']`.
//! - `R`: rewards, shape `(S, A)` (`R[s, a]`), `(A, S, S)` (`R[a, s, s']`) or `(S,)` (`R[s]`).
//! - optional `gamma`: the discount factor, a scalar or one-element array.
//! - optional `terminal`: indices of terminal states (each must be a zero-reward self-loop).
//! - optional `initial`: indices of the states episodes start in (default: non-terminal ones).
//!
//! State indices are integers (or floats with integral values), not boolean masks.
//! Any other array is an error, so that a misspelt name (`terminals`) does not go unnoticed.
//! Arrays may be float64, float32 or integer, and compressed (`np.savez_compressed`) or not.
//! Zero entries of `P` are dropped, so the model is stored sparsely whatever the file holds.
//! A float32 `P` cannot sum to 1 within the model's 1e-9 tolerance, so its rows are accepted
//! within [`SINGLE_PRECISION_TOLERANCE`] and renormalized to sum to 1 in double precision
//! ([`TransitionTable::renormalize_row`]). With `R` of shape `(S, A)` or `(S,)` the expected
//! reward of `(s, a)` is `R[s, a]` (or `R[s]`) itself, as in MDPToolbox, not its sum over the
//! successors.

use std::io::{Read, Seek};
use std::path::Path;

use ndarray::{Array1, Array3};

use super::npz_arrays::{
    ElementType, NpzArchive, NpzArray, compressed_npz, read_npz_file, shape_text, wrong_shape,
};
use super::write_atomically;
use crate::error::{Error, Result};
pub use crate::mdp::SINGLE_PRECISION_TOLERANCE;
use crate::mdp::{DenseRewards, FiniteMdp, TransitionTable};

/// Largest number of states [`write_npz`] writes as dense `(A, S, S)` arrays.
pub const MAX_DENSE_STATES: usize = 4096;

/// The arrays a model file must hold.
const REQUIRED: [&str; 2] = ["P", "R"];
/// The arrays a model file may hold besides.
const OPTIONAL: [&str; 3] = ["gamma", "terminal", "initial"];

/// Reads an MDPToolbox-layout `.npz` file. `gamma` overrides the file's `gamma`; one of the two
/// must be given. Errors name the file and the problem.
pub fn read_npz(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    read_npz_file(path.as_ref(), |archive| read_model(archive, gamma))
}

/// Reads an MDPToolbox-layout `.npz` archive from any seekable reader.
pub fn read_npz_from<R: Read + Seek>(reader: R, gamma: Option<f64>) -> Result<FiniteMdp> {
    read_model(NpzArchive::new(reader)?, gamma)
}

/// Reads the model from an open archive.
fn read_model<R: Read + Seek>(mut npz: NpzArchive<R>, gamma: Option<f64>) -> Result<FiniteMdp> {
    npz.check_names(
        &REQUIRED,
        &OPTIONAL,
        "expected P of shape (A, S, S) and R of shape (S, A), (A, S, S) or (S,), \
         and optionally gamma, terminal and initial",
    )?;
    let p = npz.array("P")?;
    let r = npz.array("R")?;
    let file_gamma = if npz.has("gamma") {
        let g = npz.array("gamma")?;
        if g.len() != 1 {
            return Err(Error::Shape(format!(
                "'gamma' has {} elements; expected a scalar",
                g.len()
            )));
        }
        g.into_reals().first().copied()
    } else {
        None
    };
    let mut state_list = |name: &str| -> Result<Option<Vec<usize>>> {
        if !npz.has(name) {
            return Ok(None);
        }
        let list = npz.array(name)?;
        let not_a_state = |v: &dyn std::fmt::Display| {
            Error::Format(format!("'{name}' holds {v}, not a state index"))
        };
        let integers = list.integers().map_err(|(_, v)| not_a_state(&v))?;
        integers
            .into_iter()
            .map(|i| usize::try_from(i).map_err(|_| not_a_state(&i)))
            .collect::<Result<Vec<_>>>()
            .map(Some)
    };
    let terminal = state_list("terminal")?.unwrap_or_default();
    let initial = state_list("initial")?;
    let gamma = gamma.or(file_gamma).ok_or_else(|| {
        Error::Format("the file has no 'gamma' array; give the discount factor (--gamma)".into())
    })?;
    let single_precision = p.element_type == ElementType::Float32;
    let (mut table, row_rewards) = table_from_dense(p, r)?;
    if single_precision {
        for row in 0..table.rows() {
            table.renormalize_row(row);
        }
    }
    let mut mdp = FiniteMdp::new(table, gamma)?;
    if let Some(expected) = row_rewards {
        mdp = mdp.with_expected_rewards(expected)?;
    }
    let mdp = mdp.with_terminal_states(&terminal)?;
    match initial {
        Some(initial) => mdp.with_initial_states(initial),
        None => Ok(mdp),
    }
}

/// Converts dense MDPToolbox arrays into a sparse table (zero probabilities dropped), with
/// the expected reward of every row where `R` gives it (`(S, A)` and `(S,)`).
fn table_from_dense(p: NpzArray, r: NpzArray) -> Result<(TransitionTable, Option<Vec<f64>>)> {
    let p_shape = p.shape.clone();
    let (actions, states) = match p_shape[..] {
        [a, s, t] if s == t => (a, s),
        _ => return Err(wrong_shape("P", &p_shape, "expected (A, S, S)")),
    };
    let r_shape = r.shape.clone();
    let (p, r) = (p.into_reals(), r.into_reals());
    let rewards = match r_shape[..] {
        [n] if n == states => DenseRewards::State(&r),
        [n, m] if n == states && m == actions => DenseRewards::StateAction(&r),
        [m, n, o] if m == actions && n == states && o == states => DenseRewards::Transition(&r),
        _ => {
            return Err(wrong_shape(
                "R",
                &r_shape,
                format!(
                    "with P of shape {} expected ({states}, {actions}), ({actions}, {states}, {states}) or ({states},)",
                    shape_text(&p_shape)
                ),
            ));
        }
    };
    let table = TransitionTable::from_dense(states, actions, &p, rewards)?;
    Ok((table, rewards.row_rewards(states, actions)))
}

/// Writes `mdp` as an MDPToolbox-layout `.npz` (dense `P` and `R` of shape `(A, S, S)`, plus
/// `gamma`, `terminal` and `initial`), replacing an existing file atomically. Refuses models
/// above [`MAX_DENSE_STATES`] states, whose dense arrays would not be practical; use the JSON
/// format for those.
pub fn write_npz(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    write_atomically(path, &npz_bytes(mdp, path)?)
}

/// The bytes of the compressed `.npz` archive of `mdp` that [`write_npz`] writes to `path`.
pub(super) fn npz_bytes(mdp: &FiniteMdp, path: &Path) -> Result<Vec<u8>> {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    if states > MAX_DENSE_STATES {
        return Err(Error::TooLarge {
            what: "a dense .npz".into(),
            detail: format!(
                "{states} states exceed {MAX_DENSE_STATES}; write the sparse JSON format instead"
            ),
        });
    }
    let mut p = Array3::<f64>::zeros((actions, states, states));
    let mut r = Array3::<f64>::zeros((actions, states, states));
    for s in 0..states {
        for a in 0..actions {
            let row = mdp.row(s, a);
            for ((&t, &prob), &reward) in row.next.iter().zip(row.probability).zip(row.reward) {
                let t = t as usize;
                // Merge duplicate successors: probabilities add, rewards average by weight.
                let total = p[[a, s, t]] + prob;
                if total > 0.0 {
                    r[[a, s, t]] = (r[[a, s, t]] * p[[a, s, t]] + reward * prob) / total;
                }
                p[[a, s, t]] = total;
            }
        }
    }
    let initial: Array1<i64> = mdp.initial_states().iter().map(|&x| x as i64).collect();
    let terminal: Array1<i64> = mdp
        .terminal_states()
        .iter()
        .enumerate()
        .filter(|(_, t)| **t)
        .map(|(x, _)| x as i64)
        .collect();
    compressed_npz(|npz| {
        npz.add_array("P", &p)?;
        npz.add_array("R", &r)?;
        npz.add_array("gamma", &ndarray::arr0(mdp.gamma()))?;
        npz.add_array("terminal", &terminal)?;
        npz.add_array("initial", &initial)?;
        Ok(())
    })
    .map_err(|e| Error::io_message("write", path, std::io::ErrorKind::Other, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{arr0, array};
    use std::io::Cursor;

    #[test]
    fn a_misspelt_array_is_named_with_the_accepted_ones() {
        let bytes = compressed_npz(|npz| {
            npz.add_array("P", &array![[[1.0]]])?;
            npz.add_array("R", &array![0.0])?;
            npz.add_array("gamma", &arr0(0.9))?;
            npz.add_array("terminals", &array![0i64])?;
            Ok(())
        })
        .unwrap();
        let message = read_npz_from(Cursor::new(bytes), None)
            .unwrap_err()
            .to_string();
        assert!(
            message.starts_with("unknown array 'terminals' ("),
            "{message}"
        );
        for name in ["P", "R", "gamma", "terminal", "initial"] {
            assert!(message.contains(name), "{message}");
        }
    }

    #[test]
    fn a_boolean_state_list_is_not_read_as_indices() {
        let bytes = compressed_npz(|npz| {
            npz.add_array("P", &array![[[1.0, 0.0], [0.0, 1.0]]])?;
            npz.add_array("R", &array![0.0, 0.0])?;
            npz.add_array("terminal", &array![false, true])?;
            Ok(())
        })
        .unwrap();
        let message = read_npz_from(Cursor::new(bytes), Some(0.9))
            .unwrap_err()
            .to_string();
        assert_eq!(message, "'terminal' holds false, not a state index");
    }
}
