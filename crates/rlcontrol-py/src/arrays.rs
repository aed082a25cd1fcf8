//! Reading NumPy arrays of real numbers in place, and making arrays of results (vectors of
//! reals and indices, Q-tables), which every result class uses.
//!
//! [`Real`] borrows an array read-only, whatever its layout (strided and non-contiguous views
//! are read through their strides) and whichever of the accepted element types it has:
//! float64, float32 and the signed and unsigned integers of 8 to 64 bits. Other inputs
//! (lists, tuples, arrays of another byte order or precision) are converted once with
//! `numpy.asarray`; booleans, complex numbers, strings and objects are refused.

use numpy::ndarray::{ArrayD, ArrayViewD, Axis, Dimension, IxDyn};
use numpy::{
    Element, IntoPyArray, PyArrayDescrMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use rlcontrol::memory::{self, Size};

use crate::errors::{invalid, to_py};

/// An element type the arrays of a model may hold.
pub(crate) trait Number: Element + Copy {
    /// The value as a double.
    fn real(self) -> f64;
}

macro_rules! number {
    ($($t:ty),*) => {
        $(impl Number for $t {
            #[inline]
            fn real(self) -> f64 {
                self as f64
            }
        })*
    };
}

number!(f64, f32, i64, i32, i16, i8, u64, u32, u16, u8);

/// A read-only borrow of a NumPy array of real numbers.
pub(crate) enum Real<'py> {
    F64(PyReadonlyArrayDyn<'py, f64>),
    F32(PyReadonlyArrayDyn<'py, f32>),
    I64(PyReadonlyArrayDyn<'py, i64>),
    I32(PyReadonlyArrayDyn<'py, i32>),
    I16(PyReadonlyArrayDyn<'py, i16>),
    I8(PyReadonlyArrayDyn<'py, i8>),
    U64(PyReadonlyArrayDyn<'py, u64>),
    U32(PyReadonlyArrayDyn<'py, u32>),
    U16(PyReadonlyArrayDyn<'py, u16>),
    U8(PyReadonlyArrayDyn<'py, u8>),
}

/// Runs `$body` with `$view` bound to the typed `ArrayViewD` of `$array`.
macro_rules! with_view {
    ($array:expr, $view:ident => $body:expr) => {
        match $array {
            Real::F64(a) => {
                let $view = a.as_array();
                $body
            }
            Real::F32(a) => {
                let $view = a.as_array();
                $body
            }
            Real::I64(a) => {
                let $view = a.as_array();
                $body
            }
            Real::I32(a) => {
                let $view = a.as_array();
                $body
            }
            Real::I16(a) => {
                let $view = a.as_array();
                $body
            }
            Real::I8(a) => {
                let $view = a.as_array();
                $body
            }
            Real::U64(a) => {
                let $view = a.as_array();
                $body
            }
            Real::U32(a) => {
                let $view = a.as_array();
                $body
            }
            Real::U16(a) => {
                let $view = a.as_array();
                $body
            }
            Real::U8(a) => {
                let $view = a.as_array();
                $body
            }
        }
    };
}

/// `numpy.asarray`; a value NumPy cannot make an array of (ragged lists, objects that refuse)
/// is an `InvalidInputError` naming `name`.
fn asarray<'py>(object: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = object.py();
    ASARRAY
        .import(py, "numpy", "asarray")?
        .call1((object,))
        .map_err(|e| {
            let reason = e.value(py).to_string();
            let first = reason.lines().next().unwrap_or_default().to_string();
            invalid(py, format!("{name} is not an array of numbers: {first}"))
        })
}

/// Whether `object` is a NumPy array.
pub(crate) fn is_ndarray(object: &Bound<'_, PyAny>) -> bool {
    object.cast::<PyUntypedArray>().is_ok()
}

/// Whether `object` looks like a SciPy sparse matrix or array (it converts itself to CSR).
pub(crate) fn is_sparse(object: &Bound<'_, PyAny>) -> bool {
    !is_ndarray(object)
        && object.hasattr("tocsr").unwrap_or(false)
        && object.hasattr("format").unwrap_or(false)
}

impl<'py> Real<'py> {
    /// Borrows `object` (an array, or anything `numpy.asarray` converts) as an array of
    /// reals; `name` names it in errors.
    pub(crate) fn new(object: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        let py = object.py();
        if is_sparse(object) {
            return Err(invalid(
                py,
                format!("{name} is a sparse matrix where a dense array is expected"),
            ));
        }
        let array = if is_ndarray(object) {
            object.clone()
        } else {
            asarray(object, name)?
        };
        if let Ok(untyped) = array.cast::<PyUntypedArray>() {
            refuse_repeated(untyped, name)?;
        }
        if let Some(real) = Self::borrow(&array)? {
            return Ok(real);
        }
        let untyped = array.cast::<PyUntypedArray>()?;
        let dtype = untyped.dtype();
        let kind = dtype.kind();
        match kind {
            // Another byte order or precision: converted once to float64.
            b'f' | b'i' | b'u' => {
                static FLOAT64: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
                let float64 = FLOAT64.import(py, "numpy", "float64")?;
                let converted = py
                    .import("numpy")?
                    .getattr("asarray")?
                    .call1((&array, float64))?;
                Self::borrow(&converted)?
                    .ok_or_else(|| invalid(py, format!("{name} cannot be read as float64 values")))
            }
            _ => Err(invalid(
                py,
                format!(
                    "{name} has dtype {}; expected float64, float32 or integer values",
                    dtype.str()?
                ),
            )),
        }
    }

    /// The array borrowed with its own element type, if it is one of the accepted ones.
    fn borrow(array: &Bound<'py, PyAny>) -> PyResult<Option<Self>> {
        let py = array.py();
        let Ok(untyped) = array.cast::<PyUntypedArray>() else {
            return Ok(None);
        };
        let dtype = untyped.dtype();
        macro_rules! try_type {
            ($($variant:ident: $t:ty),*) => {
                $(if dtype.is_equiv_to(&numpy::dtype::<$t>(py)) {
                    return Ok(Some(Real::$variant(array.extract()?)));
                })*
            };
        }
        try_type!(
            F64: f64, F32: f32, I64: i64, I32: i32, I16: i16, I8: i8, U64: u64, U32: u32,
            U16: u16, U8: u8
        );
        Ok(None)
    }

    /// The shape of the array.
    pub(crate) fn shape(&self) -> Vec<usize> {
        with_view!(self, v => v.shape().to_vec())
    }

    /// Whether the elements are single-precision floats.
    pub(crate) fn is_single(&self) -> bool {
        matches!(self, Real::F32(_))
    }

    /// The element at `index` (one index per dimension, each in range).
    pub(crate) fn get(&self, index: &[usize]) -> f64 {
        with_view!(self, v => v[IxDyn(index)].real())
    }

    /// The lane along the last axis at `prefix` (the indices of the other axes), into `out`.
    pub(crate) fn lane(&self, prefix: &[usize], out: &mut Vec<f64>) {
        out.clear();
        with_view!(self, v => {
            let mut view = v.view();
            for &i in prefix {
                view = view.index_axis_move(Axis(0), i);
            }
            out.extend(view.iter().map(|x| x.real()));
        })
    }

    /// Elements `range` of a one-dimensional array, into `out`.
    pub(crate) fn range(&self, range: std::ops::Range<usize>, out: &mut Vec<f64>) {
        out.clear();
        with_view!(self, v => match v.as_slice() {
            // Contiguous (as SciPy's CSR arrays are): a slice of memory.
            Some(all) => out.extend(all[range].iter().map(|x| x.real())),
            None => out.extend(range.map(|j| v[IxDyn(&[j])].real())),
        })
    }

    /// The first element that is not a finite number, with its index.
    pub(crate) fn first_non_finite(&self) -> Option<(Vec<usize>, f64)> {
        with_view!(self, v => first_non_finite(&v))
    }

    /// Every element as a double, in row-major order.
    pub(crate) fn to_vec(&self) -> Vec<f64> {
        with_view!(self, v => v.iter().map(|x| x.real()).collect())
    }
}

/// Refuses a view that repeats its values (a stride of 0, as `numpy.broadcast_to` makes) with
/// more elements than the memory could hold as float64: such a shape costs nothing to give,
/// but reading or copying its elements would run out of memory or never end.
fn refuse_repeated(array: &Bound<'_, PyUntypedArray>, name: &str) -> PyResult<()> {
    let shape = array.shape();
    let strides = array.strides();
    if !shape
        .iter()
        .zip(strides)
        .any(|(&n, &stride)| n > 1 && stride == 0)
    {
        return Ok(());
    }
    let elements = shape.iter().try_fold(1usize, |all, &n| all.checked_mul(n));
    let need = elements.map_or(Size::of(usize::MAX, 16), |e| Size::of(e, 8));
    memory::ensure(
        name,
        format!("an array of shape {}", shape_text(shape)),
        need,
    )
    .map_err(|e| to_py(array.py(), e))
}

/// `(a, b, c)` or `(n,)`: a shape as NumPy prints it.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

fn first_non_finite<T: Number>(view: &ArrayViewD<'_, T>) -> Option<(Vec<usize>, f64)> {
    view.indexed_iter()
        .find(|(_, x)| !x.real().is_finite())
        .map(|(index, x)| (index.slice().to_vec(), x.real()))
}

/// Reads an array of non-negative integers (state or action indices); `name` names it.
pub(crate) fn indices(object: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<usize>, Vec<usize>)> {
    let py = object.py();
    let array = if is_ndarray(object) {
        object.clone()
    } else {
        asarray(object, name)?
    };
    let untyped = array.cast::<PyUntypedArray>()?;
    let kind = untyped.dtype().kind();
    if !(kind == b'i' || kind == b'u') {
        // An empty list converts to float64; it holds no index, so it is accepted.
        if untyped.len() == 0 {
            return Ok((untyped.shape().to_vec(), Vec::new()));
        }
        return Err(invalid(
            py,
            format!(
                "{name} has dtype {}; expected integer indices",
                untyped.dtype().str()?
            ),
        ));
    }
    let real = Real::new(&array, name)?;
    let shape = real.shape();
    let mut values = Vec::with_capacity(shape.iter().product());
    for value in real.to_vec() {
        if value < 0.0 {
            return Err(invalid(
                py,
                format!("{name} holds {value}, which is not an index (negative)"),
            ));
        }
        values.push(value as usize);
    }
    Ok((shape, values))
}

/// A new array of `shape` holding `values` (row-major), without copying them.
pub(crate) fn array<T: Element>(
    py: Python<'_>,
    shape: &[usize],
    values: Vec<T>,
) -> PyResult<Py<PyAny>> {
    let array = ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| invalid(py, format!("cannot shape an array as {shape:?}: {e}")))?;
    Ok(array.into_pyarray(py).into_any().unbind())
}

/// A float64 array of `shape` (row-major values).
pub(crate) fn reals(py: Python<'_>, shape: &[usize], values: Vec<f64>) -> PyResult<Py<PyAny>> {
    array(py, shape, values)
}

/// An int64 array of indices.
pub(crate) fn index_array(
    py: Python<'_>,
    shape: &[usize],
    values: impl IntoIterator<Item = usize>,
) -> PyResult<Py<PyAny>> {
    array(
        py,
        shape,
        values.into_iter().map(|u| u as i64).collect::<Vec<i64>>(),
    )
}

/// A Q-table as a `(S, A)` array (its values moved, not copied).
pub(crate) fn q_array(py: Python<'_>, q: rlcontrol::tabular::QTable) -> PyResult<Py<PyAny>> {
    let shape = [q.num_states(), q.num_actions()];
    reals(py, &shape, q.into_values())
}

/// A vector of reals as a 1-D array.
pub(crate) fn vector(py: Python<'_>, values: Vec<f64>) -> PyResult<Py<PyAny>> {
    let n = values.len();
    reals(py, &[n], values)
}

/// A vector of indices as a 1-D int64 array.
pub(crate) fn index_vector(py: Python<'_>, values: &[usize]) -> PyResult<Py<PyAny>> {
    index_array(py, &[values.len()], values.iter().copied())
}
