//! Transition samples of continuous-state systems in files, so that data logged on a real
//! plant can be used by the batch algorithms.
//!
//! CSV: a header and one row per sample, columns `x0, …, x{D−1}, u, r, x_next0, …,
//! x_next{D−1}, terminal` (`terminal` is 0/1 or true/false). `.npz`: arrays `x` (n × D),
//! `u` (n), `r` (n), `x_next` (n × D), `terminal` (n, bool or 0/1).
//!
//! `u` holds the applied action *value* (e.g. the voltage); reading maps it to the index of
//! the matching discrete action (within `1e-9` relative), and an action that is not one of
//! them is an error naming the row.
//!
//! ```text
//! x0,x1,u,r,x_next0,x_next1,terminal
//! -3.14,0.0,10,-50.3,-3.12,8.5,0
//! ```

use std::fs::File;
use std::path::Path;

use ndarray::{Array1, Array2};
use ndarray_npy::{NpzReader, NpzWriter};

use crate::error::{Error, Result};
use crate::data::Samples;

fn action_index(value: f64, actions: &[f64]) -> Option<usize> {
    actions
        .iter()
        .position(|&a| (a - value).abs() <= 1e-9 * a.abs().max(1.0))
}

fn format_actions(actions: &[f64]) -> String {
    let text: Vec<String> = actions.iter().map(|a| a.to_string()).collect();
    format!("[{}]", text.join(", "))
}

/// Reads samples from a `.csv` or `.npz` file; `actions` are the discrete action values.
pub fn read_samples(path: impl AsRef<Path>, actions: &[f64]) -> Result<Samples> {
    let path = path.as_ref();
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let read = if lower.ends_with(".csv") {
        read_csv(path, actions)
    } else if lower.ends_with(".npz") {
        read_npz(path, actions)
    } else {
        Err(Error::Format(
            "unknown file type (expected .csv or .npz)".into(),
        ))
    };
    let samples = read.map_err(|e| e.in_file(path))?;
    samples.check(actions.len()).map_err(|e| e.in_file(path))?;
    Ok(samples)
}

fn parse_flag(text: &str) -> Option<bool> {
    match text.trim().to_ascii_lowercase().as_str() {
        "1" | "1.0" | "true" => Some(true),
        "0" | "0.0" | "false" => Some(false),
        _ => None,
    }
}

fn read_csv(path: &Path, actions: &[f64]) -> Result<Samples> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| Error::Format(format!("cannot read the CSV ({e})")))?;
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

fn read_npz(path: &Path, actions: &[f64]) -> Result<Samples> {
    let file = File::open(path).map_err(|e| Error::io("open", path, e))?;
    let mut npz =
        NpzReader::new(file).map_err(|e| Error::Format(format!("not a .npz archive ({e})")))?;
    fn matrix<R: std::io::Read + std::io::Seek>(
        npz: &mut NpzReader<R>,
        name: &str,
    ) -> Result<Array2<f64>> {
        npz.by_name::<ndarray::OwnedRepr<f64>, ndarray::Ix2>(name)
            .map_err(|e| Error::Format(format!("array '{name}' (float64, n × D): {e}")))
    }
    fn vector<R: std::io::Read + std::io::Seek>(
        npz: &mut NpzReader<R>,
        name: &str,
    ) -> Result<Array1<f64>> {
        npz.by_name::<ndarray::OwnedRepr<f64>, ndarray::Ix1>(name)
            .map_err(|e| Error::Format(format!("array '{name}' (float64, n): {e}")))
    }
    let x = matrix(&mut npz, "x")?;
    let x_next = matrix(&mut npz, "x_next")?;
    let u = vector(&mut npz, "u")?;
    let r = vector(&mut npz, "r")?;
    let terminal: Vec<bool> =
        match npz.by_name::<ndarray::OwnedRepr<bool>, ndarray::Ix1>("terminal") {
            Ok(t) => t.to_vec(),
            Err(_) => vector(&mut npz, "terminal")?
                .iter()
                .enumerate()
                .map(|(i, &v)| match v {
                    0.0 => Ok(false),
                    1.0 => Ok(true),
                    other => Err(Error::Format(format!(
                        "terminal[{i}] is {other}, not 0 or 1"
                    ))),
                })
                .collect::<Result<_>>()?,
        };
    let (n, dimension) = x.dim();
    if x_next.dim() != (n, dimension) || u.len() != n || r.len() != n || terminal.len() != n {
        return Err(Error::Format(format!(
            "x is {n} × {dimension} but x_next is {:?}, u has {}, r {}, terminal {} entries",
            x_next.dim(),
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
        let index = action_index(u[i], actions).ok_or_else(|| {
            Error::Format(format!(
                "u[{i}] = {} is not one of the discrete actions {}",
                u[i],
                format_actions(actions)
            ))
        })?;
        let xi: Vec<f64> = x.row(i).to_vec();
        let ni: Vec<f64> = x_next.row(i).to_vec();
        samples.push(&xi, index, r[i], &ni, terminal[i]);
    }
    Ok(samples)
}

/// Writes samples as `.csv` or `.npz` (refusing to overwrite an existing file); `actions`
/// gives the value written for each action index.
pub fn write_samples(path: impl AsRef<Path>, samples: &Samples, actions: &[f64]) -> Result<()> {
    let path = path.as_ref();
    if path.exists() {
        return Err(Error::io_message(
            "write",
            path,
            std::io::ErrorKind::AlreadyExists,
            "the file exists (it is not overwritten)",
            ));
    }
    samples.check(actions.len())?;
    let (n, d) = (samples.len(), samples.dimension);
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let failed = |e: &dyn std::fmt::Display| Error::io_message(
        "write",
        path,
        std::io::ErrorKind::Other,
        e,
        );
    if lower.ends_with(".csv") {
        let mut writer = csv::Writer::from_path(path).map_err(|e| failed(&e))?;
        let mut header: Vec<String> = (0..d).map(|k| format!("x{k}")).collect();
        header.extend(["u".to_string(), "r".to_string()]);
        header.extend((0..d).map(|k| format!("x_next{k}")));
        header.push("terminal".into());
        writer.write_record(&header).map_err(|e| failed(&e))?;
        for i in 0..n {
            let mut row: Vec<String> = samples.state(i).iter().map(|v| format!("{v:?}")).collect();
            row.push(format!("{:?}", actions[samples.actions[i]]));
            row.push(format!("{:?}", samples.rewards[i]));
            row.extend(samples.next_state(i).iter().map(|v| format!("{v:?}")));
            row.push(if samples.terminal[i] {
                "1".into()
            } else {
                "0".into()
            });
            writer.write_record(&row).map_err(|e| failed(&e))?;
        }
        writer.flush().map_err(|e| failed(&e))?;
        Ok(())
    } else if lower.ends_with(".npz") {
        let x = Array2::from_shape_vec((n, d), samples.states.clone()).map_err(|e| failed(&e))?;
        let x_next =
            Array2::from_shape_vec((n, d), samples.next_states.clone()).map_err(|e| failed(&e))?;
        let u: Array1<f64> = samples.actions.iter().map(|&a| actions[a]).collect();
        let r = Array1::from(samples.rewards.clone());
        let terminal = Array1::from(samples.terminal.clone());
        let file = File::create(path).map_err(|e| Error::io("create", path, e))?;
        let mut npz = NpzWriter::new_compressed(file);
        npz.add_array("x", &x).map_err(|e| failed(&e))?;
        npz.add_array("u", &u).map_err(|e| failed(&e))?;
        npz.add_array("r", &r).map_err(|e| failed(&e))?;
        npz.add_array("x_next", &x_next).map_err(|e| failed(&e))?;
        npz.add_array("terminal", &terminal)
            .map_err(|e| failed(&e))?;
        npz.finish().map_err(|e| failed(&e))?;
        Ok(())
    } else {
        Err(Error::Format(format!(
            "{}: unknown file type (expected .csv or .npz)",
            path.display()
        )))
    }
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
}
