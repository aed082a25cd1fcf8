//! Settings given on top of a preset: the one way every front end changes a default.
//!
//! An experiment is resolved as a JSON value: its [preset](super::presets) serialized, then
//! what the user gave merged over it ([`merge`]) — an experiment file's tables, Python
//! keywords, command-line flags — and single settings set by their dotted path ([`set`]:
//! `--set algorithm.ridge=1e-6`, the cells of a sweep). The result is deserialized into the
//! typed experiment, so an unknown name or an ill-typed value is refused by serde with the
//! setting's name, and then checked.
//!
//! ```
//! use rlcontrol::experiment::overrides::{assignment, merge, set};
//! use serde_json::json;
//! let mut preset = json!({"algorithm": {"kind": "lspi", "ridge": 0.0, "tolerance": 1e-6}});
//! merge(&mut preset, json!({"algorithm": {"kind": "lspi", "tolerance": 1e-3}}));
//! let (path, value) = assignment("algorithm.ridge=1e-6").unwrap();
//! set(&mut preset, &path, value).unwrap();
//! assert_eq!(preset, json!({"algorithm": {"kind": "lspi", "ridge": 1e-6, "tolerance": 1e-3}}));
//! ```

use serde_json::{Map, Value};

use crate::error::{Error, Result};

/// Merges `given` into `base`: objects key by key, recursively; anything else replaces. An
/// object whose `kind` differs from the base's replaces it whole (another schedule, basis or
/// reference has other keys).
pub fn merge(base: &mut Value, given: Value) {
    merge_at(base, given, "", &mut Vec::new());
}

/// [`merge`], collecting the JSON pointers of the objects that received keys they did not
/// have (where a key given under an alias of a setting now stands beside the setting).
pub(crate) fn merge_at(base: &mut Value, given: Value, at: &str, grown: &mut Vec<String>) {
    match (base, given) {
        (Value::Object(base), Value::Object(given)) => {
            let kinds_differ = matches!(
                (base.get("kind"), given.get("kind")),
                (Some(a), Some(b)) if a != b
            );
            if kinds_differ {
                *base = given;
                return;
            }
            for (key, value) in given {
                match base.get_mut(&key) {
                    Some(slot) => merge_at(slot, value, &format!("{at}/{key}"), grown),
                    None => {
                        base.insert(key, value);
                        if !grown.iter().any(|p| p == at) {
                            grown.push(at.to_string());
                        }
                    }
                }
            }
        }
        (base, given) => *base = given,
    }
}

/// Drops the settings of the preset that a given alias shadows: while deserializing `value`
/// as `T` fails with serde's "duplicate field `X`", `X` is removed from the objects in `grown`
/// that hold it (the preset's spelling; the user's, under the alias, stays).
pub(crate) fn drop_shadowed<T: serde::de::DeserializeOwned>(value: &mut Value, grown: &[String]) {
    for _ in 0..16 {
        let Err(error) = serde_json::from_value::<T>(value.clone()) else {
            return;
        };
        let message = error.to_string();
        let Some(field) = message
            .strip_prefix("duplicate field `")
            .and_then(|rest| rest.split('`').next())
        else {
            return;
        };
        let mut removed = false;
        for pointer in grown {
            if let Some(Value::Object(map)) = value.pointer_mut(pointer) {
                removed |= map.remove(field).is_some();
            }
        }
        if !removed {
            return;
        }
    }
}

/// Sets the setting at the dotted `path` (`algorithm.alpha.value`) of `value` to `setting`.
/// Every part but the last must name a table of the experiment; the last may be new (serde
/// refuses it when the setting does not exist).
pub fn set(value: &mut Value, path: &str, setting: Value) -> Result<()> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(Error::setting(
            "path",
            format!("\"{path}\""),
            "dotted names such as algorithm.ridge",
        ));
    }
    let (last, parents) = keys.split_last().expect("split yields one item at least");
    let mut current = value;
    for (depth, key) in parents.iter().enumerate() {
        current = match current.get_mut(*key) {
            Some(inner @ Value::Object(_)) => inner,
            _ => {
                return Err(Error::setting(
                    "path",
                    format!("\"{path}\""),
                    &format!(
                        "a path whose part `{}` is a table of the experiment",
                        keys[..=depth].join(".")
                    ),
                ));
            }
        };
    }
    match current {
        Value::Object(map) => {
            map.insert((*last).to_string(), setting);
            Ok(())
        }
        _ => Err(Error::setting(
            "path",
            format!("\"{path}\""),
            "a path into a table of the experiment",
        )),
    }
}

/// `base` with the settings named `keys` taken from `from` (two values of one settings type):
/// the settings a user gave, put on a preset. A key that `from` does not have is skipped.
///
/// ```
/// use rlcontrol::experiment::overrides::pick;
/// use rlcontrol::td::QLearning;
/// use rlcontrol::explore::Schedule;
/// let preset = QLearning { alpha: Schedule::constant(0.2), ..QLearning::default() };
/// let given = QLearning { alpha: Schedule::constant(0.5), initial_q: 3.0, ..QLearning::default() };
/// let merged = pick(&preset, &given, &["alpha"]).unwrap();
/// assert_eq!((merged.alpha, merged.initial_q), (Schedule::constant(0.5), 0.0));
/// ```
pub fn pick<T>(base: &T, from: &T, keys: &[&str]) -> Result<T>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    let json = |v: &T| {
        serde_json::to_value(v).map_err(|e| Error::Format(format!("settings as JSON: {e}")))
    };
    let (mut merged, from) = (json(base)?, json(from)?);
    for key in keys {
        if let (Some(value), Value::Object(map)) = (from.get(*key), &mut merged) {
            map.insert((*key).to_string(), value.clone());
        }
    }
    serde_json::from_value(merged).map_err(|e| Error::Format(e.to_string()))
}

/// `value` as `T`; an error names the setting's path (`algorithm.model: unknown variant
/// `tree`, expected `llr` or `linear``).
pub fn deserialize<T: serde::de::DeserializeOwned>(value: Value) -> Result<T> {
    serde_path_to_error::deserialize(value).map_err(|error| {
        let path = error.path().to_string();
        let inner = error.into_inner();
        if path.is_empty() || path == "." {
            Error::Format(inner.to_string())
        } else {
            Error::Format(format!("{path}: {inner}"))
        }
    })
}

/// `path=value` parsed: the value as TOML (`1e-6`, `[9, 9]`, `true`,
/// `{ kind = "constant", value = 0.3 }`, `"text"`), or as a bare string when it is not TOML
/// (`algorithm.model=linear`).
pub fn assignment(text: &str) -> Result<(String, Value)> {
    let Some((path, value)) = text.split_once('=') else {
        return Err(Error::setting(
            "--set",
            format!("\"{text}\""),
            "PATH=VALUE, e.g. algorithm.ridge=1e-6",
        ));
    };
    let path = path.trim().to_string();
    let value = value.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("value = {value}"))
        .ok()
        .and_then(|mut t| t.remove("value"))
        .map(toml_to_json)
        .unwrap_or_else(|| Value::String(value.to_string()));
    Ok((path, parsed))
}

/// The first number of `value` that is not finite (NaN or ±inf), with its dotted path: such a
/// number is no setting of an experiment (JSON has none), and is refused by name.
pub fn non_finite(value: &toml::Value, path: &str) -> Option<(String, f64)> {
    match value {
        toml::Value::Float(f) if !f.is_finite() => Some((path.to_string(), *f)),
        toml::Value::Array(items) => items.iter().find_map(|v| non_finite(v, path)),
        toml::Value::Table(table) => table.iter().find_map(|(k, v)| {
            let inner = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            non_finite(v, &inner)
        }),
        _ => None,
    }
}

/// A TOML value as JSON (tables as objects, datetimes as their text; a number that is not
/// finite becomes `null`, see [`non_finite`]).
pub fn toml_to_json(value: toml::Value) -> Value {
    match value {
        toml::Value::String(s) => Value::String(s),
        toml::Value::Integer(i) => Value::from(i),
        toml::Value::Float(f) => serde_json::Number::from_f64(f)
            .map(Value::Number)
            .unwrap_or(Value::Null),
        toml::Value::Boolean(b) => Value::Bool(b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(items) => Value::Array(items.into_iter().map(toml_to_json).collect()),
        toml::Value::Table(table) => Value::Object(
            table
                .into_iter()
                .map(|(k, v)| (k, toml_to_json(v)))
                .collect::<Map<String, Value>>(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn another_kind_replaces_a_table_and_the_same_kind_merges() {
        let mut base = json!({"alpha": {"kind": "exponential", "initial": 0.2, "decay": 0.995}});
        merge(
            &mut base,
            json!({"alpha": {"kind": "exponential", "decay": 0.9}}),
        );
        assert_eq!(
            base,
            json!({"alpha": {"kind": "exponential", "initial": 0.2, "decay": 0.9}})
        );
        merge(
            &mut base,
            json!({"alpha": {"kind": "constant", "value": 0.5}}),
        );
        assert_eq!(base, json!({"alpha": {"kind": "constant", "value": 0.5}}));
        merge(&mut base, json!({"alpha": 0.3}));
        assert_eq!(base, json!({"alpha": 0.3}));
    }

    #[test]
    fn paths_need_their_tables() {
        let mut value = json!({"algorithm": {"kind": "lspi"}, "runs": 3});
        set(&mut value, "algorithm.ridge", json!(0.5)).unwrap();
        assert_eq!(value["algorithm"]["ridge"], json!(0.5));
        let error = set(&mut value, "runs.x", json!(1)).unwrap_err().to_string();
        assert!(error.contains("`runs` is a table"), "{error}");
        let error = set(&mut value, "algorithm..x", json!(1))
            .unwrap_err()
            .to_string();
        assert!(error.contains("dotted names"), "{error}");
    }

    #[test]
    fn assignments_read_toml_values_or_bare_words() {
        assert_eq!(
            assignment("algorithm.ridge=1e-6").unwrap(),
            ("algorithm.ridge".into(), json!(1e-6))
        );
        assert_eq!(
            assignment("approximator.centres = [9, 9]").unwrap().1,
            json!([9, 9])
        );
        assert_eq!(
            assignment("algorithm.model=linear").unwrap().1,
            json!("linear")
        );
        assert_eq!(
            assignment(r#"algorithm.alpha={ kind = "constant", value = 0.3 }"#)
                .unwrap()
                .1,
            json!({"kind": "constant", "value": 0.3})
        );
        assert!(assignment("ridge").is_err());
    }
}
