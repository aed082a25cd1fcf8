//! Finite MDPs in NumPy `.npz` files, in the layout of MDPToolbox.
//!
//! - `P`: transition probabilities, shape `(A, S, S)`: `P[a, s, s']`.
//! - `R`: rewards, shape `(S, A)` (`R[s, a]`), `(A, S, S)` (`R[a, s, s']`) or `(S,)` (`R[s]`).
//! - optional `gamma`: the discount factor, a scalar or one-element array.
//! - optional `terminal`: indices of terminal states (each must be a zero-reward self-loop).
//! - optional `initial`: indices of the states episodes start in (default: non-terminal ones).
//!
//! Arrays may be float64, float32 or integer, and compressed (`np.savez_compressed`) or not.
//! Zero entries of `P` are dropped, so the model is stored sparsely whatever the file holds.
//! A float32 `P` cannot sum to 1 within the model's 1e-9 tolerance, so its rows are accepted
//! within [`SINGLE_PRECISION_TOLERANCE`] and renormalized to sum to 1 in double precision.

use std::fs::File;
use std::io::{Read, Seek};
use std::path::Path;

use ndarray::{ArrayD, Ix3, IxDyn, s};
use ndarray_npy::{NpzReader, NpzWriter, ReadNpyError, ReadNpzError};

use crate::error::{Error, Result};
use crate::mdp::{FiniteMdp, TransitionTable};

/// How far the rows of a float32 `P` may sum from 1 before renormalization.
pub const SINGLE_PRECISION_TOLERANCE: f64 = 1e-5;

/// Largest number of states [`write_npz`] writes as dense `(A, S, S)` arrays.
pub const MAX_DENSE_STATES: usize = 4096;

/// Reads an MDPToolbox-layout `.npz` file. `gamma` overrides the file's `gamma`; one of the two
/// must be given. Errors name the file and the problem.
pub fn read_npz(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|e| Error::io("open", path, e))?;
    read_npz_from(file, gamma).map_err(|e| e.in_file(path))
}

/// Reads an MDPToolbox-layout `.npz` archive from any seekable reader.
pub fn read_npz_from<R: Read + Seek>(reader: R, gamma: Option<f64>) -> Result<FiniteMdp> {
    let mut npz =
        NpzReader::new(reader).map_err(|e| Error::Format(format!("not a .npz archive ({e})")))?;
    let names = npz
        .names()
        .map_err(|e| Error::Format(format!("cannot list the arrays ({e})")))?;
    let has = |name: &str| names.iter().any(|n| n == name);
    for required in ["P", "R"] {
        if !has(required) {
            return Err(Error::Format(format!(
                "no array '{required}' (found: {}); expected P of shape (A, S, S) and R of shape (S, A), (A, S, S) or (S,)",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )));
        }
    }
    let (p, p_single) = read_array(&mut npz, "P")?;
    let (r, _) = read_array(&mut npz, "R")?;
    let file_gamma = if has("gamma") {
        let (g, _) = read_array(&mut npz, "gamma")?;
        if g.len() != 1 {
            return Err(Error::Format(format!(
                "'gamma' has {} elements; expected a scalar",
                g.len()
            )));
        }
        g.iter().next().copied()
    } else {
        None
    };
    let mut state_list = |name: &str| -> Result<Option<Vec<usize>>> {
        if !has(name) {
            return Ok(None);
        }
        let (t, _) = read_array(&mut npz, name)?;
        t.iter()
            .map(|&v| {
                if v >= 0.0 && v.fract() == 0.0 {
                    Ok(v as usize)
                } else {
                    Err(Error::Format(format!(
                        "'{name}' holds {v}, not a state index"
                    )))
                }
            })
            .collect::<Result<Vec<_>>>()
            .map(Some)
    };
    let terminal = state_list("terminal")?.unwrap_or_default();
    let initial = state_list("initial")?;
    let gamma = gamma.or(file_gamma).ok_or_else(|| {
        Error::Format("the file has no 'gamma' array; give the discount factor (--gamma)".into())
    })?;
    let mut table = table_from_dense(&p, &r)?;
    if p_single {
        renormalize_rows(&mut table);
    }
    let mdp = FiniteMdp::new(table, gamma)?.with_terminal_states(&terminal)?;
    match initial {
        Some(initial) => mdp.with_initial_states(initial),
        None => Ok(mdp),
    }
}

/// Rescales every row whose probabilities sum to 1 within single-precision rounding so that it
/// sums to 1 in double precision; other rows are left for validation to report.
fn renormalize_rows(table: &mut TransitionTable) {
    for r in 0..table.row_start.len() - 1 {
        let row = &mut table.probability[table.row_start[r]..table.row_start[r + 1]];
        let sum: f64 = row.iter().sum();
        if sum > 0.0 && (sum - 1.0).abs() <= SINGLE_PRECISION_TOLERANCE && sum != 1.0 {
            row.iter_mut().for_each(|p| *p /= sum);
        }
    }
}

/// Reads array `name` as float64, converting from float32 and integer types; the flag says
/// whether the file held float32 values.
fn read_array<R: Read + Seek>(npz: &mut NpzReader<R>, name: &str) -> Result<(ArrayD<f64>, bool)> {
    let describe = |e: ReadNpzError| Error::Format(format!("cannot read array '{name}' ({e})"));
    let wrong_type =
        |e: &ReadNpzError| matches!(e, ReadNpzError::Npy(ReadNpyError::WrongDescriptor(_)));
    macro_rules! attempt {
        ($t:ty) => {
            match npz.by_name::<ndarray::OwnedRepr<$t>, IxDyn>(name) {
                Ok(a) => return Ok((a.mapv(|v| v as f64), stringify!($t) == "f32")),
                Err(e) if wrong_type(&e) => {}
                Err(e) => return Err(describe(e)),
            }
        };
    }
    attempt!(f64);
    attempt!(f32);
    attempt!(i64);
    attempt!(i32);
    attempt!(u8);
    match npz.by_name::<ndarray::OwnedRepr<bool>, IxDyn>(name) {
        Ok(a) => Ok((a.mapv(|v| if v { 1.0 } else { 0.0 }), false)),
        Err(e) => Err(describe(e)),
    }
}

fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    format!("({})", parts.join(", "))
}

/// Converts dense MDPToolbox arrays into a sparse table (zero probabilities dropped).
fn table_from_dense(p: &ArrayD<f64>, r: &ArrayD<f64>) -> Result<TransitionTable> {
    let shape = p.shape();
    if shape.len() != 3 || shape[1] != shape[2] {
        return Err(Error::Format(format!(
            "P has shape {}; expected (A, S, S)",
            shape_text(shape)
        )));
    }
    let (actions, states) = (shape[0], shape[1]);
    let reward_shape = r.shape();
    let reward_kind = match reward_shape {
        [s] if *s == states => 1,
        [s, a] if *s == states && *a == actions => 2,
        [a, s, t] if *a == actions && *s == states && *t == states => 3,
        _ => {
            return Err(Error::Format(format!(
                "R has shape {}; with P of shape {} expected ({states}, {actions}), ({actions}, {states}, {states}) or ({states},)",
                shape_text(reward_shape),
                shape_text(shape)
            )));
        }
    };
    let p = p
        .view()
        .into_dimensionality::<Ix3>()
        .expect("shape checked above");
    let mut table = TransitionTable {
        states,
        actions,
        row_start: Vec::with_capacity(states * actions + 1),
        ..TransitionTable::default()
    };
    for s in 0..states {
        for a in 0..actions {
            table.row_start.push(table.next.len());
            for (t, &probability) in p.slice(s![a, s, ..]).iter().enumerate() {
                if probability == 0.0 {
                    continue;
                }
                let reward = match reward_kind {
                    1 => r[[s].as_slice()],
                    2 => r[[s, a].as_slice()],
                    _ => r[[a, s, t].as_slice()],
                };
                table.next.push(t as u32);
                table.probability.push(probability);
                table.reward.push(reward);
            }
        }
    }
    table.row_start.push(table.next.len());
    Ok(table)
}

/// Writes `mdp` as an MDPToolbox-layout `.npz` (dense `P` and `R` of shape `(A, S, S)`, plus
/// `gamma`, `terminal` and `initial`). Refuses models above [`MAX_DENSE_STATES`] states, whose dense
/// arrays would not be practical; use the JSON format for those.
pub fn write_npz(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    if states > MAX_DENSE_STATES {
        return Err(Error::TooLarge {
            what: "a dense .npz".into(),
            detail: format!(
                "{states} states exceed {MAX_DENSE_STATES}; write the sparse JSON format instead"
            ),
        });
    }
    let mut p = ndarray::Array3::<f64>::zeros((actions, states, states));
    let mut r = ndarray::Array3::<f64>::zeros((actions, states, states));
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
    let initial: ndarray::Array1<i64> = mdp.initial_states().iter().map(|&x| x as i64).collect();
    let terminal: ndarray::Array1<i64> = mdp
        .terminal_states()
        .iter()
        .enumerate()
        .filter(|(_, t)| **t)
        .map(|(x, _)| x as i64)
        .collect();
    let write = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let file = File::create(path)?;
        let mut npz = NpzWriter::new_compressed(file);
        npz.add_array("P", &p)?;
        npz.add_array("R", &r)?;
        npz.add_array("gamma", &ndarray::arr0(mdp.gamma()))?;
        npz.add_array("terminal", &terminal)?;
        npz.add_array("initial", &initial)?;
        npz.finish()?;
        Ok(())
    };
    write().map_err(|e| Error::io_message(
        "write",
        path,
        std::io::ErrorKind::Other,
        e,
        ))
}
