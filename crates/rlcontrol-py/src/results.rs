//! The results of the solvers as Python classes: NumPy arrays and plain numbers, with
//! `to_dict()`, `repr`, `==` (contents, arrays element by element) and pickling;
//! [`plotted_result!`], which defines the result classes of the learners and fits (read-only
//! fields plus methods, their `plot()`), and the plotting hook of results ([`plot_with`]).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::is_ndarray;

/// `numpy.array_equal(a, b)`.
fn array_equal(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>) -> PyResult<bool> {
    static ARRAY_EQUAL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = a.py();
    ARRAY_EQUAL
        .import(py, "numpy", "array_equal")?
        .call1((a, b))?
        .is_truthy()
}

/// Whether two objects of the same result class hold equal fields.
pub(crate) fn fields_equal(
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    fields: &[&str],
) -> PyResult<bool> {
    if !a.get_type().is(b.get_type()) {
        return Ok(false);
    }
    for field in fields {
        let (x, y) = (a.getattr(*field)?, b.getattr(*field)?);
        let equal = if is_ndarray(&x) || is_ndarray(&y) {
            // The dtypes must agree too (an int64 policy is not a float array).
            let same_kind = x.getattr("dtype")?.eq(y.getattr("dtype")?)?;
            same_kind && array_equal(&x, &y)?
        } else {
            x.eq(&y)?
        };
        if !equal {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The fields as a dict.
pub(crate) fn fields_dict<'py>(
    object: &Bound<'py, PyAny>,
    fields: &[&str],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(object.py());
    for field in fields {
        dict.set_item(*field, object.getattr(*field)?)?;
    }
    Ok(dict)
}

/// `Name(field=value, ...)`, arrays shown by shape and type; a field per line when one line
/// would pass 100 columns.
pub(crate) fn fields_repr(
    object: &Bound<'_, PyAny>,
    name: &str,
    fields: &[&str],
) -> PyResult<String> {
    let mut parts = Vec::new();
    for field in fields {
        let value = object.getattr(*field)?;
        let shown = if is_ndarray(&value) {
            let shape: Vec<usize> = value.getattr("shape")?.extract()?;
            let dtype = value.getattr("dtype")?.str()?.to_string();
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            let comma = if dims.len() == 1 { "," } else { "" };
            format!("<{dtype} array ({}{comma})>", dims.join(", "))
        } else {
            value.repr()?.to_string()
        };
        parts.push(format!("{field}={shown}"));
    }
    Ok(call_text(name, &parts))
}

/// The width of `repr` text.
const REPR_WIDTH: usize = 100;

/// `Name(a=1, b=2)` on one line when it fits [`REPR_WIDTH`] columns, else a field per line
/// (`parts` are the `key=value` texts, their own lines indented under the key).
pub(crate) fn call_text(name: &str, parts: &[String]) -> String {
    let one_line = format!("{name}({})", parts.join(", "));
    if one_line.chars().count() <= REPR_WIDTH && !one_line.contains('\n') {
        return one_line;
    }
    let fields: Vec<String> = parts.iter().map(|p| p.replace('\n', "\n    ")).collect();
    format!("{name}(\n    {},\n)", fields.join(",\n    "))
}

/// `key=repr(value)`, the value laid out by `pprint` within what is left of the width after
/// the key and the indentation of [`call_text`]'s field lines.
pub(crate) fn field_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    static PFORMAT: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = value.py();
    let indent = 4 + key.chars().count() + 1;
    let width = REPR_WIDTH.saturating_sub(indent + 1).max(20);
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("width", width)?;
    kwargs.set_item("sort_dicts", false)?;
    let text: String = PFORMAT
        .import(py, "pprint", "pformat")?
        .call((value,), Some(&kwargs))?
        .extract()?;
    let padding = " ".repeat(key.chars().count() + 1);
    Ok(format!(
        "{key}={}",
        text.replace('\n', &format!("\n{padding}"))
    ))
}

/// A constructor's argument `value` for the field `name`, or an `InvalidInputError` naming the
/// field (`iterations = -1: expected a non-negative integer`) instead of PyO3's message, which
/// names nothing.
pub(crate) fn field<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    value: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<T> {
    value.extract::<T>().map_err(|error| {
        let py = value.py();
        let error: PyErr = error.into();
        let reason = if error.is_instance_of::<pyo3::exceptions::PyOverflowError>(py) {
            "expected a non-negative integer of at most 64 bits".to_string()
        } else {
            error.value(py).to_string()
        };
        let shown = value.repr().map(|r| r.to_string()).unwrap_or_default();
        crate::errors::invalid(py, format!("{name} = {shown}: {reason}"))
    })
}

/// The arguments that rebuild an object: its fields in order.
pub(crate) fn fields_tuple<'py>(
    object: &Bound<'py, PyAny>,
    fields: &[&str],
) -> PyResult<Bound<'py, PyTuple>> {
    let values: PyResult<Vec<Bound<'py, PyAny>>> =
        fields.iter().map(|f| object.getattr(*f)).collect();
    PyTuple::new(object.py(), values?)
}

/// Defines a frozen result class with read-only fields, a constructor taking every field
/// (what unpickling calls), `to_dict()`, `repr`, `==` and `__reduce__`.
macro_rules! result_class {
    (
        $(#[doc = $doc:literal])*
        $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident: $ty:ty
            ),* $(,)?
        }
    ) => {
        $(#[doc = $doc])*
        #[pyclass(module = "rlcontrol", frozen)]
        pub(crate) struct $name {
            $(
                $(#[doc = $fdoc])*
                #[pyo3(get)]
                pub(crate) $field: $ty,
            )*
        }

        impl $name {
            const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];
        }

        #[pymethods]
        impl $name {
            // The constructor takes every field, as unpickling passes them.
            #[new]
            #[pyo3(signature = ($($field),*))]
            #[allow(clippy::too_many_arguments)]
            fn new($($field: &Bound<'_, PyAny>),*) -> PyResult<Self> {
                Ok($name { $($field: $crate::results::field($field, stringify!($field))?),* })
            }

            /// The fields as a dict (arrays as they are).
            fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                $crate::results::fields_dict(slf.as_any(), Self::FIELDS)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                $crate::results::fields_repr(slf.as_any(), stringify!($name), Self::FIELDS)
            }

            fn __eq__(slf: &Bound<'_, Self>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
                $crate::results::fields_equal(slf.as_any(), other, Self::FIELDS)
            }

            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, pyo3::types::PyType>, Bound<'py, pyo3::types::PyTuple>)> {
                Ok((slf.get_type(), $crate::results::fields_tuple(slf.as_any(), Self::FIELDS)?))
            }
        }
    };
}

pub(crate) use result_class;

/// Defines a frozen result class `$name` (Python name `$pyname`) with read-only fields, a
/// constructor taking every field (what unpickling calls), `to_dict()`, `repr`, `==`,
/// `__reduce__`, and the methods `$methods`.
macro_rules! plotted_result {
    (
        $(#[doc = $doc:literal])*
        $name:ident($pyname:literal) {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident: $ty:ty
            ),* $(,)?
        }
        methods { $($methods:tt)* }
    ) => {
        $(#[doc = $doc])*
        #[pyclass(module = "rlcontrol", name = $pyname, frozen)]
        pub(crate) struct $name {
            $(
                $(#[doc = $fdoc])*
                #[pyo3(get)]
                pub(crate) $field: $ty,
            )*
        }

        impl $name {
            const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];
        }

        #[pymethods]
        impl $name {
            #[new]
            #[pyo3(signature = ($($field),*))]
            #[allow(clippy::too_many_arguments)]
            fn new($($field: &Bound<'_, PyAny>),*) -> PyResult<Self> {
                Ok($name { $($field: $crate::results::field($field, stringify!($field))?),* })
            }

            /// The fields as a dict (arrays and objects as they are).
            fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                $crate::results::fields_dict(slf.as_any(), Self::FIELDS)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                $crate::results::fields_repr(slf.as_any(), $pyname, Self::FIELDS)
            }

            fn __eq__(slf: &Bound<'_, Self>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
                $crate::results::fields_equal(slf.as_any(), other, Self::FIELDS)
            }

            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, pyo3::types::PyType>, Bound<'py, pyo3::types::PyTuple>)> {
                Ok((slf.get_type(), $crate::results::fields_tuple(slf.as_any(), Self::FIELDS)?))
            }

            $($methods)*
        }
    };
}

pub(crate) use plotted_result;

/// Calls `rlcontrol.plotting.<function>(object, **kwargs)`.
pub(crate) fn plot_with<'py>(
    object: &Bound<'py, PyAny>,
    function: &str,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = object.py();
    let plotting = py.import("rlcontrol.plotting")?;
    plotting
        .getattr(function)?
        .call(PyTuple::new(py, [object])?, kwargs)
}
