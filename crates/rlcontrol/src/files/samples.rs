//! Transition samples of continuous-state systems in files, so that data logged on a real
//! plant can be used by the batch algorithms.
//!
//! CSV: a header and one row per sample, columns `x0, …, x{D−1}, u, r, x_next0, …,
//! x_next{D−1}, terminal` (`terminal` is 0/1 or true/false). `.npz`: arrays `x` (n × D),
//! `u` (n), `r` (n), `x_next` (n × D), `terminal` (n, bool or 0/1); the numbers may be float64,
//! float32 or integers, and other arrays in the archive are ignored.
//!
//! `u` holds the applied action *value* (e.g. the voltage); reading maps it to the index of
//! the matching discrete action (within `1e-9` relative; for a float32 `u`, equal in single
//! precision), and an action that is not one of them is an error naming the row.
//!
//! Both forms are written atomically, and never over an existing file.
//!
//! ```text
//! x0,x1,u,r,x_next0,x_next1,terminal
//! -3.14,0.0,10,-50.3,-3.12,8.5,0
//! ```

use std::path::Path;

use ndarray::{Array1, Array2};

use super::npz_arrays::{ElementType, NpzArchive, NpzArray, compressed_npz, read_npz_file};
use super::{exists_error, write_new_atomically};
use crate::data::Samples;
use crate::error::{Error, Result};

/// The arrays of the `.npz` form.
const ARRAYS: [&str; 5] = ["x", "u", "r", "x_next", "terminal"];

/// The index of the discrete action of value `value`, within `1e-9` relative.
fn action_index(value: f64, actions: &[f64]) -> Option<usize> {
    actions
        .iter()
        .position(|&a| (a - value).abs() <= 1e-9 * a.abs().max(1.0))
}

/// The index of the discrete action whose value, in single precision, is `value` (a float32
/// `u` array holds the actions rounded to float32).
fn single_precision_action_index(value: f64, actions: &[f64]) -> Option<usize> {
    actions.iter().position(|&a| a as f32 == value as f32)
}

/// The action values as a list for messages: `[-10, 0, 10]`.
fn format_actions(actions: &[f64]) -> String {
    let text: Vec<String> = actions.iter().map(|a| a.to_string()).collect();
    format!("[{}]", text.join(", "))
}

/// Reads samples from a `.csv` or `.npz` file; `actions` are the discrete action values.
pub fn read_samples(path: impl AsRef<Path>, actions: &[f64]) -> Result<Samples> {
    let path = path.as_ref();
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let samples = if lower.ends_with(".csv") {
        read_csv(path, actions).map_err(|e| e.in_file(path))?
    } else if lower.ends_with(".npz") {
        read_npz_file(path, |archive| read_npz(archive, actions))?
    } else {
        return Err(
            Error::Format("unknown file type (expected .csv or .npz)".into()).in_file(path),
        );
    };
    samples.check(actions.len()).map_err(|e| e.in_file(path))?;
    Ok(samples)
}

/// A CSV `terminal` field: 0/1 (also `0.0`/`1.0`) or true/false in any letter case.
fn parse_flag(text: &str) -> Option<bool> {
    match text.trim().to_ascii_lowercase().as_str() {
        "1" | "1.0" | "true" => Some(true),
        "0" | "0.0" | "false" => Some(false),
        _ => None,
    }
}

/// Reads the CSV form; errors name the row and column, not the file.
fn read_csv(path: &Path, actions: &[f64]) -> Result<Samples> {
    let file = std::fs::File::open(path).map_err(|e| Error::io("read", path, e))?;
    let text = crate::memory::TextReader::new(file, super::json::text_limit());
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| Error::Format(format!("cannot read the header ({e})")))?
        .iter()
        .map(str::to_string)
        .collect();
    let dimension = header
        .iter()
        .filter(|h| h.starts_with('x') && !h.starts_with("x_next"))
        .count();
    let mut expected: Vec<String> = (0..dimension).map(|d| format!("x{d}")).collect();
    expected.extend(["u".to_string(), "r".to_string()]);
    expected.extend((0..dimension).map(|d| format!("x_next{d}")));
    expected.push("terminal".into());
    if dimension == 0 || header != expected {
        return Err(Error::Format(format!(
            "the header is '{}'; expected '{}'",
            header.join(","),
            if dimension == 0 {
                "x0,...,u,r,x_next0,...,terminal".to_string()
            } else {
                expected.join(",")
            }
        )));
    }
    let mut samples = Samples {
        dimension,
        ..Samples::default()
    };
    let mut x = vec![0.0; dimension];
    let mut next = vec![0.0; dimension];
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| Error::Format(format!("row {}: {e}", row + 1)))?;
        let number = |column: usize| -> Result<f64> {
            let text = &record[column];
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::Format(format!(
                        "row {}, column {}: '{text}' is not a finite number",
                        row + 1,
                        expected[column]
                    ))
                })
        };
        for d in 0..dimension {
            x[d] = number(d)?;
            next[d] = number(dimension + 2 + d)?;
        }
        let value = number(dimension)?;
        let u = action_index(value, actions).ok_or_else(|| {
            Error::Format(format!(
                "row {}, column u: {value} is not one of the discrete actions {}",
                row + 1,
                format_actions(actions)
            ))
        })?;
        let reward = number(dimension + 1)?;
        let flag = &record[2 * dimension + 2];
        let terminal = parse_flag(flag).ok_or_else(|| {
            Error::Format(format!(
                "row {}, column terminal: '{flag}' is not 0/1 or true/false",
                row + 1
            ))
        })?;
        samples.push(&x, u, reward, &next, terminal);
    }
    Ok(samples)
}

/// Reads the `.npz` form from an open archive; other arrays than the five are ignored.
fn read_npz<R: std::io::Read + std::io::Seek>(
    mut npz: NpzArchive<R>,
    actions: &[f64],
) -> Result<Samples> {
    npz.check_required(
        &ARRAYS,
        "expected x of shape (n, D), u, r and terminal of shape (n,), x_next of shape (n, D)",
    )?;
    let mut read = |name: &str, ndim: usize, expected: &str| -> Result<NpzArray> {
        let array = npz.array(name)?;
        array.expect_ndim(ndim, &format!("array '{name}'"), expected)?;
        Ok(array)
    };
    let x = read("x", 2, "(n, D)")?;
    let x_next = read("x_next", 2, "(n, D)")?;
    let u = read("u", 1, "(n,)")?;
    let r = read("r", 1, "(n,)")?;
    let terminal = read("terminal", 1, "(n,)")?;
    let terminal = terminal
        .flags()
        .map_err(|(i, other)| Error::Format(format!("terminal[{i}] is {other}, not 0 or 1")))?;
    let (n, dimension) = (x.shape[0], x.shape[1]);
    let next_dim = (x_next.shape[0], x_next.shape[1]);
    let u_single = u.element_type == ElementType::Float32;
    let (u, r) = (u.into_reals(), r.into_reals());
    let (x, x_next) = (x.into_reals(), x_next.into_reals());
    if next_dim != (n, dimension) || u.len() != n || r.len() != n || terminal.len() != n {
        return Err(Error::Shape(format!(
            "x is {n} × {dimension} but x_next is {next_dim:?}, u has {}, r {}, terminal {} entries",
            u.len(),
            r.len(),
            terminal.len()
        )));
    }
    let mut samples = Samples {
        dimension,
        ..Samples::default()
    };
    for i in 0..n {
        let index = if u_single {
            single_precision_action_index(u[i], actions)
        } else {
            action_index(u[i], actions)
        };
        let index = index.ok_or_else(|| {
            // A float32 value as it was written (`0.1`, not `0.10000000149011612`).
            let value = if u_single {
                (u[i] as f32).to_string()
            } else {
                u[i].to_string()
            };
            Error::Format(format!(
                "u[{i}] = {value} is not one of the discrete actions {}",
                format_actions(actions)
            ))
        })?;
        let row = i * dimension..(i + 1) * dimension;
        samples.push(&x[row.clone()], index, r[i], &x_next[row], terminal[i]);
    }
    Ok(samples)
}

/// Writes samples as `.csv` or `.npz`, atomically and refusing to overwrite an existing file;
/// `actions` gives the value written for each action index.
pub fn write_samples(path: impl AsRef<Path>, samples: &Samples, actions: &[f64]) -> Result<()> {
    let path = path.as_ref();
    if path.exists() {
        return Err(exists_error(path));
    }
    samples.check(actions.len()).map_err(|e| e.in_file(path))?;
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let failed =
        |e: &dyn std::fmt::Display| Error::io_message("write", path, std::io::ErrorKind::Other, e);
    let bytes = if lower.ends_with(".csv") {
        csv_bytes(samples, actions).map_err(|e| failed(&e))?
    } else if lower.ends_with(".npz") {
        npz_bytes(samples, actions).map_err(|e| failed(&e))?
    } else {
        return Err(
            Error::Format("unknown file type (expected .csv or .npz)".into()).in_file(path),
        );
    };
    write_new_atomically(path, &bytes)
}

/// The CSV form of checked samples: the header, then one row per sample with every number in
/// its shortest form that reads back to the same `f64`.
fn csv_bytes(samples: &Samples, actions: &[f64]) -> std::result::Result<Vec<u8>, csv::Error> {
    let d = samples.dimension;
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = (0..d).map(|k| format!("x{k}")).collect();
    header.extend(["u".to_string(), "r".to_string()]);
    header.extend((0..d).map(|k| format!("x_next{k}")));
    header.push("terminal".into());
    writer.write_record(&header)?;
    for i in 0..samples.len() {
        let mut row: Vec<String> = samples.state(i).iter().map(|v| format!("{v:?}")).collect();
        row.push(format!("{:?}", actions[samples.actions[i]]));
        row.push(format!("{:?}", samples.rewards[i]));
        row.extend(samples.next_state(i).iter().map(|v| format!("{v:?}")));
        row.push(if samples.terminal[i] { "1" } else { "0" }.into());
        writer.write_record(&row)?;
    }
    writer.into_inner().map_err(|e| e.into_error().into())
}

/// The compressed `.npz` form of checked samples.
fn npz_bytes(
    samples: &Samples,
    actions: &[f64],
) -> std::result::Result<Vec<u8>, Box<dyn std::error::Error>> {
    let (n, d) = (samples.len(), samples.dimension);
    let x = Array2::from_shape_vec((n, d), samples.states.clone())?;
    let x_next = Array2::from_shape_vec((n, d), samples.next_states.clone())?;
    let u: Array1<f64> = samples.actions.iter().map(|&a| actions[a]).collect();
    let r = Array1::from(samples.rewards.clone());
    let terminal = Array1::from(samples.terminal.clone());
    Ok(compressed_npz(|npz| {
        npz.add_array("x", &x)?;
        npz.add_array("u", &u)?;
        npz.add_array("r", &r)?;
        npz.add_array("x_next", &x_next)?;
        npz.add_array("terminal", &terminal)?;
        Ok(())
    })?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::DiscreteActions;
    use crate::systems::DcMotor;

    #[test]
    fn samples_round_trip_through_csv_and_npz() {
        let actions = vec![-10.0, 0.0, 10.0];
        let motor = DiscreteActions::new(DcMotor::default(), actions.clone()).unwrap();
        let samples = Samples::uniform(&motor, 50, 3).unwrap();
        let dir = std::env::temp_dir().join(format!("rlcontrol-samples-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["s.csv", "s.npz"] {
            let path = dir.join(name);
            let _ = std::fs::remove_file(&path);
            write_samples(&path, &samples, &actions).unwrap();
            assert_eq!(read_samples(&path, &actions).unwrap(), samples, "{name}");
            assert!(
                write_samples(&path, &samples, &actions).is_err(),
                "overwrote {name}"
            );
            let err = read_samples(&path, &[-10.0, 10.0]).unwrap_err().to_string();
            assert!(err.contains("not one of the discrete actions"), "{err}");
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn npz_samples_of_other_element_types_are_read_and_bad_ones_named() {
        let dir =
            std::env::temp_dir().join(format!("rlcontrol-samples-npz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let write = |name: &str, u: Array1<f32>, terminal: Array1<i64>| {
            let path = dir.join(name);
            let bytes = compressed_npz(|npz| {
                npz.add_array("x", &ndarray::array![[0.5f32], [1.0]])?;
                npz.add_array("x_next", &ndarray::array![[1i64], [2]])?;
                npz.add_array("u", &u)?;
                npz.add_array("r", &ndarray::array![1.0, -1.0])?;
                npz.add_array("terminal", &terminal)?;
                npz.add_array("time", &ndarray::array![0.0, 0.1])?;
                Ok(())
            })
            .unwrap();
            std::fs::write(&path, bytes).unwrap();
            path
        };
        let actions = [-0.1, 0.1];
        let good = write(
            "good.npz",
            ndarray::array![0.1f32, -0.1],
            ndarray::array![0, 1],
        );
        let samples = read_samples(&good, &actions).unwrap();
        assert_eq!(samples.actions, vec![1, 0]);
        assert_eq!(samples.states, vec![0.5, 1.0]);
        assert_eq!(samples.next_states, vec![1.0, 2.0]);
        assert_eq!(samples.terminal, vec![false, true]);

        let bad_u = write("u.npz", ndarray::array![0.1f32, 0.3], ndarray::array![0, 0]);
        let message = read_samples(&bad_u, &actions).unwrap_err().to_string();
        assert_eq!(
            message,
            format!(
                "{}: u[1] = 0.3 is not one of the discrete actions [-0.1, 0.1]",
                bad_u.display()
            )
        );
        let bad_flag = write("t.npz", ndarray::array![0.1f32, 0.1], ndarray::array![0, 2]);
        let message = read_samples(&bad_flag, &actions).unwrap_err().to_string();
        assert!(
            message.ends_with("terminal[1] is 2, not 0 or 1"),
            "{message}"
        );
        let absent = dir.join("absent.npz");
        let message = read_samples(&absent, &actions).unwrap_err().to_string();
        assert!(message.starts_with("cannot open"), "{message}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
