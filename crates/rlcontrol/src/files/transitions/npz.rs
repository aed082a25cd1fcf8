//! The NumPy `.npz` form of transition logs: one 1-D array per column, all of the same length,
//! read into checked transitions.

use std::io::{Read, Seek};

use super::check::{Place, RawRow, check_row};
use super::{NEXT_ACTION, REQUIRED};
use crate::data::LoggedTransition;
use crate::error::{Error, Result};
use crate::files::npz_arrays::{NpzArchive, NpzArray};

/// Reads the transitions of an open archive.
pub(super) fn read_archive<R: Read + Seek>(
    mut npz: NpzArchive<R>,
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    let expected = format!(
        "the arrays are {} and optionally {NEXT_ACTION}",
        REQUIRED.join(", ")
    );
    npz.check_names(&REQUIRED, &[NEXT_ACTION], &expected)?;
    let has_next_action = npz.has(NEXT_ACTION);
    let mut read_column = |name: &str| -> Result<NpzArray> {
        let array = npz.array(name)?;
        array.expect_ndim(
            1,
            &format!("array '{name}'"),
            "a 1-D array with one element per transition",
        )?;
        Ok(array)
    };
    let mut required = Vec::with_capacity(REQUIRED.len());
    for name in REQUIRED {
        required.push(read_column(name)?);
    }
    let next_action = if has_next_action {
        Some(read_column(NEXT_ACTION)?)
    } else {
        None
    };
    let len = required[0].len();
    for column in required.iter().chain(&next_action) {
        if column.len() != len {
            return Err(Error::Shape(format!(
                "array '{}' has {} elements but 'state' has {len}; every array needs one element per transition",
                column.name,
                column.len()
            )));
        }
    }
    (0..len)
        .map(|k| {
            let raw = RawRow {
                fields: std::array::from_fn(|c| required[c].get(k).into()),
                next_action: next_action.as_ref().map(|c| c.get(k).into()),
            };
            check_row(&raw, Place::Index(k), states, actions, true)
        })
        .collect()
}
