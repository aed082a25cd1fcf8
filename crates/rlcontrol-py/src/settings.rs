//! Keyword arguments onto the library's settings structs, through serde.
//!
//! The keywords become a JSON object that is deserialized into the settings struct (whose
//! fields all have defaults), so an unknown keyword or a value of the wrong type is an error
//! that names it, and [`Settings::check`](rlcontrol::validate::Settings::check) then rejects
//! values outside their domain with the library's message. Each settings class shows its
//! settings as a flat mapping of keywords (its *view*): the same names it is constructed with.
//!
//! Every keyword is described by the library's schema of the struct (its field's type and doc
//! comment) with the view's default: `settings_schema(name)` gives them to the Python layer,
//! which sets each class's `__signature__` and the keyword section of its docstring from them,
//! and the tests hold the type stubs to them.
//! The `approximator=` keyword of every class ([`approximator_spec`]) is read here too.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use crate::arrays::is_ndarray;
use crate::errors::{IntoPy, invalid, to_py};

/// One keyword of a settings class: its default as the class shows it, and the type and doc
/// comment of the library's setting behind it.
pub(crate) struct Keyword {
    /// The keyword.
    pub(crate) name: String,
    /// Its default in the view.
    pub(crate) default: Value,
    /// Its type in short (the library's `SettingInfo::kind`).
    pub(crate) kind: String,
    /// One line on what it is (the field's doc comment).
    pub(crate) description: String,
    /// The names it takes with their meaning, for a choice of names.
    pub(crate) choices: Vec<(String, String)>,
}

/// A keyword of a view that stands for part of a nested setting (the evaluation method's
/// tolerance and sweep limit of `PolicyEvaluation` and `PolicyIteration`): its type and
/// description, which the library's struct has under another shape.
pub(crate) struct FlatKeyword {
    /// The keyword.
    pub(crate) key: &'static str,
    /// Its type in short.
    pub(crate) kind: &'static str,
    /// One line on what it is.
    pub(crate) description: &'static str,
}

/// A settings struct of the library as a Python class sees it.
pub(crate) trait SettingsView:
    Serialize
    + DeserializeOwned
    + Default
    + Clone
    + PartialEq
    + rlcontrol::validate::Settings
    + schemars::JsonSchema
{
    /// The Python class name.
    const NAME: &'static str;

    /// The keywords of the view that are described here rather than by a field of the struct.
    const FLAT: &'static [FlatKeyword] = &[];

    /// The library's field behind keyword `key` (the default: the keyword itself).
    fn field_name(key: &str) -> &str {
        key
    }

    /// Every keyword of the class in the order of its view, with its default, type and
    /// description.
    fn keywords() -> Vec<Keyword> {
        let defaults = Self::default();
        let fields = rlcontrol::experiment::settings_of(&defaults);
        defaults
            .view()
            .into_iter()
            .map(|(key, default)| {
                if let Some(flat) = Self::FLAT.iter().find(|f| f.key == key) {
                    return Keyword {
                        name: key,
                        default,
                        kind: flat.kind.to_string(),
                        description: flat.description.to_string(),
                        choices: Vec::new(),
                    };
                }
                match fields.iter().find(|f| f.name == Self::field_name(&key)) {
                    Some(field) => Keyword {
                        name: key,
                        default,
                        kind: field.kind.clone(),
                        description: field.description.clone(),
                        choices: field.choices.clone(),
                    },
                    // A keyword without a setting behind it: the Python tests refuse it.
                    None => Keyword {
                        name: key,
                        default,
                        kind: "any".into(),
                        description: String::new(),
                        choices: Vec::new(),
                    },
                }
            })
            .collect()
    }

    /// The keywords and their values.
    fn view(&self) -> Map<String, Value> {
        match serde_json::to_value(self) {
            Ok(Value::Object(map)) => map,
            _ => Map::new(),
        }
    }

    /// The view `base` with the keywords `given` (all known) applied; the default replaces
    /// their values.
    fn merge(
        mut base: Map<String, Value>,
        given: Map<String, Value>,
    ) -> rlcontrol::Result<Map<String, Value>> {
        base.extend(given);
        Ok(base)
    }

    /// The library's JSON object of the settings from a view (keywords already checked to be
    /// known); the default passes the view through.
    fn unview(view: Map<String, Value>) -> rlcontrol::Result<Map<String, Value>> {
        Ok(view)
    }
}

/// Python object → JSON value (None, bools, integers, floats, strings, sequences, arrays and
/// dicts); `name` names the keyword in errors.
pub(crate) fn to_json(py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<Value> {
    let bad = |what: &str| -> PyResult<Value> {
        let shown = value.repr().map(|r| r.to_string()).unwrap_or_default();
        Err(to_py(py, rlcontrol::Error::setting(name, shown, what)))
    };
    if value.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if is_ndarray(value) {
        let listed = value.call_method0("tolist")?;
        return to_json(py, name, &listed);
    }
    if let Some(integer) = as_integer(value) {
        if let Ok(u) = integer.extract::<u64>() {
            return Ok(Value::from(u));
        }
        if let Ok(i) = integer.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return bad("an integer of at most 64 bits");
    }
    if value.is_instance_of::<PyFloat>() {
        let x: f64 = value.extract()?;
        return match serde_json::Number::from_f64(x) {
            Some(n) => Ok(Value::Number(n)),
            None => bad("a finite number"),
        };
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let inner = to_json(py, &format!("{name}.{key}"), &v)?;
            map.insert(key, inner);
        }
        return Ok(Value::Object(map));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<Value>> = value
            .try_iter()?
            .map(|item| to_json(py, name, &item?))
            .collect();
        return Ok(Value::Array(items?));
    }
    if let Ok(x) = value.extract::<f64>() {
        // Scalars of NumPy and other numeric types that convert to a float.
        return match serde_json::Number::from_f64(x) {
            Some(n) => Ok(Value::Number(n)),
            None => bad("a finite number"),
        };
    }
    bad("a number, a string, a boolean, None or a list of those")
}

/// `value` as a Python int when it is one, or an integer of another type (a NumPy integer
/// scalar) that converts itself with `__index__`; floats are not integers here.
fn as_integer<'py>(value: &Bound<'py, PyAny>) -> Option<Bound<'py, PyAny>> {
    if value.cast::<PyInt>().is_ok() {
        return Some(value.clone());
    }
    if value.is_instance_of::<PyFloat>() || !value.hasattr("__index__").unwrap_or(false) {
        return None;
    }
    value.call_method0("__index__").ok()
}

/// JSON value → Python object.
pub(crate) fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The settings of `S` from keyword arguments on top of `base`'s view: unknown keywords and
/// ill-typed values are errors naming them; the result is checked.
pub(crate) fn from_kwargs<S: SettingsView>(
    py: Python<'_>,
    base: &S,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<S> {
    let view = base.view();
    let mut given = Map::new();
    if let Some(kwargs) = kwargs {
        for (key, value) in kwargs.iter() {
            let key: String = key.extract()?;
            if !view.contains_key(&key) {
                let known: Vec<&str> = view.keys().map(String::as_str).collect();
                return Err(to_py(
                    py,
                    rlcontrol::Error::UnknownName {
                        kind: format!("keyword of {}", S::NAME),
                        name: key,
                        known: known.join(", "),
                    },
                ));
            }
            let json = to_json(py, &key, &value)?;
            given.insert(key, json);
        }
    }
    let merged = S::merge(view, given.clone()).py_err(py)?;
    let object = S::unview(merged).py_err(py)?;
    let settings: S = match serde_json::from_value(Value::Object(object)) {
        Ok(s) => s,
        Err(error) => return Err(name_the_bad_value::<S>(py, &given, error)),
    };
    settings.check().py_err(py)?;
    Ok(settings)
}

/// The error of keywords that do not deserialize: the first keyword whose value alone (on the
/// defaults) fails, with serde's reason.
fn name_the_bad_value<S: SettingsView>(
    py: Python<'_>,
    given: &Map<String, Value>,
    error: serde_json::Error,
) -> PyErr {
    for (key, value) in given {
        let mut alone = Map::new();
        alone.insert(key.clone(), value.clone());
        let Ok(object) = S::merge(S::default().view(), alone).and_then(S::unview) else {
            continue;
        };
        if let Err(e) = serde_json::from_value::<S>(Value::Object(object)) {
            let reason = plain_reason(&e.to_string());
            return to_py(py, rlcontrol::Error::setting(key, value, &reason));
        }
    }
    invalid(py, format!("invalid settings of {}: {error}", S::NAME))
}

/// serde's reason in Python's words: `expected usize` is `expected a non-negative integer`,
/// `expected f64` is `expected a number`.
fn plain_reason(reason: &str) -> String {
    const WORDS: [(&str, &str); 6] = [
        ("expected usize", "expected a non-negative integer"),
        ("expected u64", "expected a non-negative integer"),
        (
            "expected u32",
            "expected a non-negative integer below 2**32",
        ),
        ("expected i64", "expected an integer"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
    ];
    let mut text = reason.to_string();
    for (rust, python) in WORDS {
        text = text.replace(rust, python);
    }
    text
}

/// The error of an assignment to an attribute of a settings object, which is immutable:
/// `QIteration settings are immutable; s.replace(tolerance=5) is a copy with tolerance = 5`
/// (for a keyword of the class; otherwise the keywords it has).
pub(crate) fn immutable<S: SettingsView>(
    settings: &S,
    name: &str,
    value: Option<&Bound<'_, PyAny>>,
) -> PyErr {
    let view = settings.view();
    let message = if view.contains_key(name) {
        let shown = value
            .and_then(|v| v.repr().ok())
            .map_or_else(|| "...".to_string(), |r| r.to_string());
        format!(
            "{} settings are immutable: {name} cannot be changed in place; s.replace({name}={shown}) \
             gives a copy with {name} = {shown}",
            S::NAME
        )
    } else {
        let known: Vec<&str> = view.keys().map(String::as_str).collect();
        format!(
            "{} settings are immutable and have no setting '{name}' (known: {}); s.replace(...) \
             gives a copy with settings changed",
            S::NAME,
            known.join(", ")
        )
    };
    pyo3::exceptions::PyAttributeError::new_err(message)
}

/// The keywords given so far: `before` and the keys of `kwargs`, in order, once each.
pub(crate) fn given_keys(
    before: &[String],
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<String>> {
    let mut given = before.to_vec();
    if let Some(kwargs) = kwargs {
        for key in kwargs.keys() {
            let key: String = key.extract()?;
            if !given.contains(&key) {
                given.push(key);
            }
        }
    }
    Ok(given)
}

/// `Name(key=value, ...)` with Python's reprs of the values.
pub(crate) fn repr<S: SettingsView>(py: Python<'_>, settings: &S) -> PyResult<String> {
    let mut parts = Vec::new();
    for (key, value) in settings.view() {
        parts.push(crate::results::field_text(&key, &to_python(py, &value)?)?);
    }
    Ok(crate::results::call_text(S::NAME, &parts))
}

/// The view as a dict.
pub(crate) fn to_dict<'py, S: SettingsView>(
    py: Python<'py>,
    settings: &S,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (key, value) in settings.view() {
        dict.set_item(key, to_python(py, &value)?)?;
    }
    Ok(dict)
}

/// The library's JSON text of the settings (what pickling stores).
pub(crate) fn to_text<S: SettingsView>(settings: &S) -> String {
    serde_json::to_string(settings).unwrap_or_default()
}

/// The settings from the library's JSON text.
pub(crate) fn from_text<S: SettingsView>(py: Python<'_>, text: &str) -> PyResult<S> {
    let settings: S = serde_json::from_str(text)
        .map_err(|e| invalid(py, format!("invalid state of {}: {e}", S::NAME)))?;
    settings.check().py_err(py)?;
    Ok(settings)
}

/// Defines a settings class: a frozen Python class around the library struct `$inner`,
/// constructed from keywords, with attributes for its settings, `to_dict()`, `replace()`,
/// `repr`, `==` and pickling. `$methods` are the class's further methods.
macro_rules! settings_class {
    (
        $(#[doc = $doc:literal])*
        $name:ident($inner:ty) { $($methods:tt)* }
    ) => {
        $(#[doc = $doc])*
        #[pyclass(module = "rlcontrol", frozen)]
        pub(crate) struct $name {
            pub(crate) inner: $inner,
            /// The keywords the user gave (the others are defaults, which a preset of the
            /// problem may replace: an online learner on a continuous system).
            pub(crate) given: Vec<String>,
        }

        #[pymethods]
        impl $name {
            #[new]
            #[pyo3(signature = (**kwargs))]
            fn new(py: Python<'_>, kwargs: Option<&Bound<'_, ::pyo3::types::PyDict>>) -> PyResult<Self> {
                let inner = $crate::settings::from_kwargs(py, &<$inner>::default(), kwargs)?;
                let given = $crate::settings::given_keys(&[], kwargs)?;
                Ok($name { inner, given })
            }

            /// A copy with the given settings changed.
            #[pyo3(signature = (**changes))]
            fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, ::pyo3::types::PyDict>>) -> PyResult<Self> {
                let inner = $crate::settings::from_kwargs(py, &self.inner, changes)?;
                let given = $crate::settings::given_keys(&self.given, changes)?;
                Ok($name { inner, given })
            }

            /// The settings as a dict of keywords (what the constructor accepts).
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, ::pyo3::types::PyDict>> {
                $crate::settings::to_dict(py, &self.inner)
            }

            fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
                match $crate::settings::SettingsView::view(&self.inner).get(name) {
                    Some(value) => $crate::settings::to_python(py, value),
                    None => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                        "'{}' object has no attribute '{name}'",
                        <$inner as $crate::settings::SettingsView>::NAME
                    ))),
                }
            }

            /// Refused: settings are immutable (`replace` gives a changed copy).
            fn __setattr__(&self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
                Err($crate::settings::immutable(&self.inner, name, Some(value)))
            }

            /// Refused: settings are immutable.
            fn __delattr__(&self, name: &str) -> PyResult<()> {
                Err($crate::settings::immutable(&self.inner, name, None))
            }

            fn __dir__(slf: &Bound<'_, Self>) -> PyResult<Vec<String>> {
                let mut names: Vec<String> =
                    $crate::settings::SettingsView::view(&slf.get().inner).keys().cloned().collect();
                let class = slf.get_type();
                for name in class.dir()? {
                    names.push(name.extract()?);
                }
                names.sort();
                names.dedup();
                Ok(names)
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                $crate::settings::repr(py, &self.inner)
            }

            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                match other.cast::<$name>() {
                    Ok(other) => other.get().inner == self.inner,
                    Err(_) => false,
                }
            }

            fn __hash__(&self) -> u64 {
                use std::hash::{Hash, Hasher};
                let mut hasher = std::collections::hash_map::DefaultHasher::new();
                $crate::settings::to_text(&self.inner).hash(&mut hasher);
                hasher.finish()
            }

            fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String, Vec<String>))> {
                let restore = py.import("rlcontrol._rlcontrol")?.getattr("_restore_settings")?;
                Ok((
                    restore,
                    (
                        <$inner as $crate::settings::SettingsView>::NAME.to_string(),
                        $crate::settings::to_text(&self.inner),
                        self.given.clone(),
                    ),
                ))
            }

            $($methods)*
        }
    };
}

pub(crate) use settings_class;

/// The settings class among `$class($inner)` whose name is `$name`, rebuilt from the library's
/// JSON `$text` (what unpickling calls), or `None` when no class here has that name.
macro_rules! restore_classes {
    ($py:expr, $name:expr, $text:expr, $given:expr; $($class:ident($inner:ty)),* $(,)?) => {
        match $name {
            $(n if n == <$inner as $crate::settings::SettingsView>::NAME => Some(
                $crate::settings::from_text::<$inner>($py, $text)
                    .and_then(|inner| Ok(::pyo3::Py::new($py, $class { inner, given: $given.to_vec() })?.into_any())),
            ),)*
            _ => None,
        }
    };
}

pub(crate) use restore_classes;

/// The serde object of `settings`.
pub(crate) fn serialized<S: serde::Serialize>(settings: &S) -> Map<String, Value> {
    match serde_json::to_value(settings) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    }
}

/// An approximator from Python: a name (`'llr'`, with its defaults) or a dict such as
/// `{'kind': 'rbf', 'centres': [15, 9]}`, read as the library's `ApproximatorSpec`.
pub(crate) fn approximator_spec(
    py: Python<'_>,
    value: &Bound<'_, PyAny>,
) -> PyResult<rlcontrol::approx::ApproximatorSpec> {
    let json = match to_json(py, "approximator", value)? {
        Value::String(kind) => serde_json::json!({ "kind": kind }),
        other => other,
    };
    if !json.is_object() {
        // serde would say "expected internally tagged enum": say what is accepted instead.
        let kinds = serde_json::from_value::<rlcontrol::approx::ApproximatorSpec>(
            serde_json::json!({ "kind": "" }),
        )
        .err()
        .map(|e| e.to_string())
        .and_then(|e| e.split_once("expected one of ").map(|(_, k)| k.to_string()))
        .unwrap_or_default();
        let what = format!("a name or a dict with its `kind`, one of {kinds}");
        return Err(to_py(
            py,
            rlcontrol::Error::setting("approximator", json, &what),
        ));
    }
    serde_json::from_value(json.clone()).map_err(|e| {
        to_py(
            py,
            rlcontrol::Error::setting("approximator", json, &format!("an approximator ({e})")),
        )
    })
}
