//! The one place that opens NumPy `.npz` archives, shared by every `.npz` reader and writer of
//! [`files`](super) (finite MDPs, Q-tables, samples, logged transitions).
//!
//! - [`read_npz_file`] opens an archive on disk and makes every error name the file;
//!   [`NpzArchive::new`] opens one from any seekable reader.
//! - [`NpzArchive::check_names`] rejects missing arrays and arrays the reader does not know (so
//!   that a misspelt `terminals` is an error, not silently ignored); readers that allow other
//!   arrays use [`NpzArchive::check_required`].
//! - [`NpzArchive::array`] reads a named array of any float, integer or boolean element type;
//!   [`NpzArray`] converts it to reals, integers or flags and checks its shape
//!   ([`Error::Shape`]).
//! - [`compressed_npz`] builds the bytes of a compressed archive in memory, for the writers to
//!   store atomically.

use std::fmt;
use std::fs::File;
use std::io::{Cursor, Read, Seek};
use std::path::Path;

use ndarray::ArrayD;
use ndarray_npy::{NpzWriter, ReadNpyExt, ReadableElement, WriteNpzError};
use zip::ZipArchive;

use super::npy_header::{ElementKind, NpyHeader};
use crate::error::{Error, Result};
use crate::memory::{self, Size};

/// Opens the `.npz` archive at `path` and lets `read` take what it needs from it. Every error
/// names the file: the file cannot be opened, is not an archive, or `read` rejects its arrays.
pub(super) fn read_npz_file<T>(
    path: &Path,
    read: impl FnOnce(NpzArchive<File>) -> Result<T>,
) -> Result<T> {
    let file = File::open(path).map_err(|e| Error::io("open", path, e))?;
    NpzArchive::new(file)
        .and_then(read)
        .map_err(|e| e.in_file(path))
}

/// An open `.npz` archive and the names of the arrays in it.
pub(super) struct NpzArchive<R: Read + Seek> {
    zip: ZipArchive<R>,
    /// The array names (entry names without their `.npy`, as NumPy lists them).
    names: Vec<String>,
}

impl<R: Read + Seek> NpzArchive<R> {
    /// Opens the archive in `reader` and lists its arrays.
    pub(super) fn new(reader: R) -> Result<Self> {
        let zip = ZipArchive::new(reader)
            .map_err(|e| Error::Format(format!("not a .npz archive ({e})")))?;
        let names = zip
            .file_names()
            .map(|n| n.strip_suffix(".npy").unwrap_or(n).to_string())
            .collect();
        Ok(NpzArchive { zip, names })
    }

    /// Whether the archive holds an array called `name`.
    pub(super) fn has(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    /// Checks that the archive holds every `required` array and nothing but those and the
    /// `optional` ones. The error lists the unknown and the missing names, then `expected`:
    /// `unknown array 'terminals'; missing array 'R' (<expected>)`.
    pub(super) fn check_names(
        &self,
        required: &[&str],
        optional: &[&str],
        expected: &str,
    ) -> Result<()> {
        let unknown: Vec<&str> = self
            .names
            .iter()
            .map(String::as_str)
            .filter(|n| !required.contains(n) && !optional.contains(n))
            .collect();
        self.report(&unknown, required, expected)
    }

    /// Checks that the archive holds every `required` array; other arrays are allowed. The
    /// error is `missing array 'x' (<expected>)`.
    pub(super) fn check_required(&self, required: &[&str], expected: &str) -> Result<()> {
        self.report(&[], required, expected)
    }

    /// The error naming `unknown` arrays and the `required` ones that are missing, if any.
    fn report(&self, unknown: &[&str], required: &[&str], expected: &str) -> Result<()> {
        let missing: Vec<&str> = required.iter().copied().filter(|r| !self.has(r)).collect();
        let list = |kind: &str, names: &[&str]| {
            let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
            let plural = if names.len() == 1 { "" } else { "s" };
            format!("{kind} array{plural} {}", quoted.join(", "))
        };
        let mut problems = Vec::new();
        if !unknown.is_empty() {
            problems.push(list("unknown", unknown));
        }
        if !missing.is_empty() {
            problems.push(list("missing", &missing));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(Error::Format(format!(
                "{} ({expected})",
                problems.join("; ")
            )))
        }
    }

    /// Reads array `name`, whatever its element type: float64, float32, signed or unsigned
    /// integers of any width, or booleans. Its header is read and checked first: the elements
    /// its shape claims must be in the archive (a 600-byte file cannot hold 10¹² numbers) and
    /// fit in the memory available, before anything is allocated for them.
    pub(super) fn array(&mut self, name: &str) -> Result<NpzArray> {
        let entry = self.entry_name(name)?;
        let header = self.checked_header(name, &entry)?;
        let array = |element_type, shape, elements| NpzArray {
            name: name.to_string(),
            shape,
            element_type,
            elements,
        };
        match (header.kind, header.item_size) {
            (ElementKind::Float, 8) => self
                .elements::<f64>(name, &entry)
                .map(|(shape, v)| array(ElementType::Float64, shape, Elements::Float(v))),
            (ElementKind::Float, 4) => self.elements::<f32>(name, &entry).map(|(shape, v)| {
                let v = v.into_iter().map(f64::from).collect();
                array(ElementType::Float32, shape, Elements::Float(v))
            }),
            (ElementKind::Signed, 8) => self
                .elements::<i64>(name, &entry)
                .map(|(shape, v)| array(ElementType::Integer, shape, Elements::Signed(v))),
            (ElementKind::Unsigned, 8) => self
                .elements::<u64>(name, &entry)
                .map(|(shape, v)| array(ElementType::Integer, shape, Elements::Unsigned(v))),
            (ElementKind::Signed, 4) => self.narrow::<i32>(name, &entry),
            (ElementKind::Signed, 2) => self.narrow::<i16>(name, &entry),
            (ElementKind::Signed, 1) => self.narrow::<i8>(name, &entry),
            (ElementKind::Unsigned, 4) => self.narrow::<u32>(name, &entry),
            (ElementKind::Unsigned, 2) => self.narrow::<u16>(name, &entry),
            (ElementKind::Unsigned, 1) => self.narrow::<u8>(name, &entry),
            (ElementKind::Bool, 1) => self
                .elements::<bool>(name, &entry)
                .map(|(shape, v)| array(ElementType::Bool, shape, Elements::Bool(v))),
            _ => Err(Error::Format(format!(
                "array '{name}' has an unsupported element type ('{}'); expected integers, floats or booleans",
                header.descr
            ))),
        }
    }

    /// The archive entry of array `name`: `name` itself, else `name.npy` (as NumPy looks).
    fn entry_name(&self, name: &str) -> Result<String> {
        if self.zip.file_names().any(|n| n == name) {
            return Ok(name.to_string());
        }
        let with_suffix = format!("{name}.npy");
        if self.zip.file_names().any(|n| n == with_suffix) {
            return Ok(with_suffix);
        }
        Err(Error::Format(format!(
            "the archive holds no array '{name}'"
        )))
    }

    /// Reads the header of entry `entry` (array `name`) and checks what it claims against the
    /// entry's size and the memory available.
    fn checked_header(&mut self, name: &str, entry: &str) -> Result<NpyHeader> {
        let mut file = self
            .zip
            .by_name(entry)
            .map_err(|e| Error::Format(format!("cannot read array '{name}' ({e})")))?;
        let (stored, compressed, deflated) = (
            file.size(),
            file.compressed_size(),
            file.compression() != zip::CompressionMethod::Stored,
        );
        let header = NpyHeader::read(&mut file)
            .map_err(|e| Error::Format(format!("cannot read array '{name}': {e}")))?;
        let shape = shape_text(&header.shape);
        let need = header
            .shape
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .map_or(Size::of(usize::MAX, usize::MAX), |n| {
                Size::of(n, header.item_size)
            });
        // Deflate compresses at most about 1032 to 1: what a compressed entry can hold.
        let room = if deflated {
            stored.min(compressed.saturating_mul(1032))
        } else {
            stored
        };
        let room = room.saturating_sub(header.length as u64);
        if !need.fits(room) {
            return Err(Error::Format(format!(
                "array '{name}' claims shape {shape} ({need}), but the archive holds {} for it",
                memory::human_bytes(u128::from(room))
            )));
        }
        let available = memory::available();
        if !need.fits(available) {
            return Err(Error::TooLarge {
                what: format!("array '{name}' of shape {shape}"),
                detail: format!(
                    "it would need {need} of memory, {} are available",
                    memory::human_bytes(u128::from(available))
                ),
            });
        }
        Ok(header)
    }

    /// Reads array `name` (entry `entry`) as elements of type `T`, with its shape.
    fn elements<T: ReadableElement + Clone>(
        &mut self,
        name: &str,
        entry: &str,
    ) -> Result<(Vec<usize>, Vec<T>)> {
        let cannot =
            |e: &dyn fmt::Display| Error::Format(format!("cannot read array '{name}' ({e})"));
        let file = self.zip.by_name(entry).map_err(|e| cannot(&e))?;
        let a = ArrayD::<T>::read_npy(file).map_err(|e| cannot(&e))?;
        Ok((a.shape().to_vec(), logical_order(a)))
    }

    /// Reads array `name` of a narrow integer type, widened to `i64`.
    fn narrow<T: ReadableElement + Clone + Into<i64>>(
        &mut self,
        name: &str,
        entry: &str,
    ) -> Result<NpzArray> {
        let (shape, v) = self.elements::<T>(name, entry)?;
        Ok(NpzArray {
            name: name.to_string(),
            shape,
            element_type: ElementType::Integer,
            elements: Elements::Signed(v.into_iter().map(Into::into).collect()),
        })
    }
}

/// The elements of `a` in logical (C) order, whatever the memory order of the file; without a
/// copy when the file is in C order.
fn logical_order<T: Clone>(a: ArrayD<T>) -> Vec<T> {
    if !a.is_standard_layout() {
        return a.iter().cloned().collect();
    }
    // An array just read is built from its elements, so it starts at the first one.
    let (elements, offset) = a.into_raw_vec_and_offset();
    debug_assert!(matches!(offset, Some(0) | None));
    elements
}

/// The element type an array was stored with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ElementType {
    /// float64.
    Float64,
    /// float32, widened exactly to float64.
    Float32,
    /// Signed or unsigned integers of any width.
    Integer,
    /// Booleans.
    Bool,
}

/// The elements of an array, stored compactly.
#[derive(Debug, Clone, PartialEq)]
enum Elements {
    Float(Vec<f64>),
    Signed(Vec<i64>),
    Unsigned(Vec<u64>),
    Bool(Vec<bool>),
}

/// One element of an array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Element {
    /// A float64 or float32 element.
    Float(f64),
    /// An integer element of any width and sign.
    Int(i128),
    /// A boolean element.
    Bool(bool),
}

impl Element {
    /// The integer this element stands for: an integer, or a float with an integral value.
    pub(super) fn integer(self) -> Option<i128> {
        match self {
            Element::Int(i) => Some(i),
            // Beyond i128 a float would saturate: it is no integer the file could mean.
            Element::Float(v) if v.fract() == 0.0 && v.abs() < 2f64.powi(127) => Some(v as i128),
            Element::Float(_) | Element::Bool(_) => None,
        }
    }
}

impl fmt::Display for Element {
    /// Integers as such, floats in their shortest form that reads back the same (`4.0`, `1.5`),
    /// booleans as `true`/`false`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Element::Float(v) => write!(f, "{v:?}"),
            Element::Int(i) => write!(f, "{i}"),
            Element::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// An array read from an `.npz` archive: its name, shape, element type and elements in logical
/// (C) order.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct NpzArray {
    /// The name in the archive.
    pub(super) name: String,
    /// The shape (`[]` for a scalar).
    pub(super) shape: Vec<usize>,
    /// The element type of the file.
    pub(super) element_type: ElementType,
    elements: Elements,
}

impl NpzArray {
    /// The number of elements.
    pub(super) fn len(&self) -> usize {
        match &self.elements {
            Elements::Float(v) => v.len(),
            Elements::Signed(v) => v.len(),
            Elements::Unsigned(v) => v.len(),
            Elements::Bool(v) => v.len(),
        }
    }

    /// Element `k` in logical order (which must exist).
    pub(super) fn get(&self, k: usize) -> Element {
        match &self.elements {
            Elements::Float(v) => Element::Float(v[k]),
            Elements::Signed(v) => Element::Int(i128::from(v[k])),
            Elements::Unsigned(v) => Element::Int(i128::from(v[k])),
            Elements::Bool(v) => Element::Bool(v[k]),
        }
    }

    /// The elements in logical order.
    pub(super) fn elements(&self) -> impl Iterator<Item = Element> + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    /// The elements as float64: floats as they are (float32 widened exactly), integers rounded
    /// to the nearest float64, booleans as 0 and 1.
    pub(super) fn into_reals(self) -> Vec<f64> {
        match self.elements {
            Elements::Float(v) => v,
            Elements::Signed(v) => v.into_iter().map(|i| i as f64).collect(),
            Elements::Unsigned(v) => v.into_iter().map(|i| i as f64).collect(),
            Elements::Bool(v) => v.into_iter().map(|b| f64::from(u8::from(b))).collect(),
        }
    }

    /// The elements as integers: integers, and floats with integral values. Otherwise the
    /// index and the first element that is not an integer (a fraction, a NaN, a boolean).
    pub(super) fn integers(&self) -> std::result::Result<Vec<i128>, (usize, Element)> {
        self.elements()
            .enumerate()
            .map(|(k, e)| e.integer().ok_or((k, e)))
            .collect()
    }

    /// The elements as flags: booleans, or integers and floats equal to 0 or 1. Otherwise the
    /// index and the first element that is not a flag.
    pub(super) fn flags(&self) -> std::result::Result<Vec<bool>, (usize, Element)> {
        if let Elements::Bool(v) = &self.elements {
            return Ok(v.clone());
        }
        self.elements()
            .enumerate()
            .map(|(k, e)| match e.integer() {
                Some(0) => Ok(false),
                Some(1) => Ok(true),
                _ => Err((k, e)),
            })
            .collect()
    }

    /// Checks that the array has `ndim` dimensions; otherwise an [`Error::Shape`] that reads
    /// `<what> has shape (2, 3); expected <expected>`.
    pub(super) fn expect_ndim(&self, ndim: usize, what: &str, expected: &str) -> Result<()> {
        if self.shape.len() == ndim {
            Ok(())
        } else {
            Err(wrong_shape(
                what,
                &self.shape,
                format!("expected {expected}"),
            ))
        }
    }
}

/// The [`Error::Shape`] `<what> has shape (2, 3); <rest>`.
pub(super) fn wrong_shape(what: &str, shape: &[usize], rest: impl fmt::Display) -> Error {
    Error::Shape(format!("{what} has shape {}; {rest}", shape_text(shape)))
}

/// A shape as NumPy prints it: `(2, 3)` for `[2, 3]`, `(5,)` for `[5]`, `()` for a scalar.
pub(super) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The bytes of a compressed `.npz` archive (as `np.savez_compressed` writes) holding the
/// arrays that `add` puts in it, so that writers can store them with
/// [`write_atomically`](super::write_atomically).
pub(super) fn compressed_npz(
    add: impl FnOnce(&mut NpzWriter<Cursor<Vec<u8>>>) -> std::result::Result<(), WriteNpzError>,
) -> std::result::Result<Vec<u8>, WriteNpzError> {
    let mut npz = NpzWriter::new_compressed(Cursor::new(Vec::new()));
    add(&mut npz)?;
    Ok(npz.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{Array2, ShapeBuilder, array};

    fn archive(add: impl FnOnce(&mut NpzWriter<Cursor<Vec<u8>>>)) -> NpzArchive<Cursor<Vec<u8>>> {
        let bytes = compressed_npz(|npz| {
            add(npz);
            Ok(())
        })
        .unwrap();
        NpzArchive::new(Cursor::new(bytes)).unwrap()
    }

    #[test]
    fn arrays_of_every_element_type_are_read() {
        let mut npz = archive(|npz| {
            npz.add_array("f64", &array![0.5, -1.0]).unwrap();
            npz.add_array("f32", &array![0.1f32]).unwrap();
            npz.add_array("i8", &array![-3i8, 4]).unwrap();
            npz.add_array("u64", &array![u64::MAX]).unwrap();
            npz.add_array("bool", &array![true, false]).unwrap();
            npz.add_array(
                "fortran",
                &Array2::from_shape_vec((2, 2).f(), vec![1.0, 2.0, 3.0, 4.0]).unwrap(),
            )
            .unwrap();
        });
        let f64s = npz.array("f64").unwrap();
        assert_eq!(
            (f64s.element_type, f64s.shape.clone()),
            (ElementType::Float64, vec![2])
        );
        assert_eq!(f64s.into_reals(), vec![0.5, -1.0]);
        let f32s = npz.array("f32").unwrap();
        assert_eq!(f32s.element_type, ElementType::Float32);
        assert_eq!(f32s.into_reals(), vec![f64::from(0.1f32)]);
        assert_eq!(npz.array("i8").unwrap().integers(), Ok(vec![-3, 4]));
        assert_eq!(
            npz.array("u64").unwrap().integers(),
            Ok(vec![i128::from(u64::MAX)])
        );
        let flags = npz.array("bool").unwrap();
        assert_eq!(flags.flags(), Ok(vec![true, false]));
        assert_eq!(flags.integers(), Err((0, Element::Bool(true))));
        // Logical order whatever the memory order: [[1, 3], [2, 4]].
        assert_eq!(
            npz.array("fortran").unwrap().into_reals(),
            vec![1.0, 3.0, 2.0, 4.0]
        );
    }

    #[test]
    fn conversions_name_the_first_bad_element() {
        let mut npz = archive(|npz| {
            npz.add_array("a", &array![1.0, 2.5, 0.0]).unwrap();
        });
        let a = npz.array("a").unwrap();
        assert_eq!(a.integers(), Err((1, Element::Float(2.5))));
        assert_eq!(a.flags(), Err((1, Element::Float(2.5))));
        assert_eq!(Element::Float(4.0).to_string(), "4.0");
        let shape = a.expect_ndim(2, "a", "(S, A)").unwrap_err();
        assert_eq!(
            shape,
            Error::Shape("a has shape (3,); expected (S, A)".into())
        );
    }

    #[test]
    fn names_are_checked() {
        let npz = archive(|npz| {
            npz.add_array("P", &array![1.0]).unwrap();
            npz.add_array("terminals", &array![1i64]).unwrap();
        });
        let message = npz
            .check_names(
                &["P", "R"],
                &["terminal"],
                "expected P, R and optionally terminal",
            )
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "unknown array 'terminals'; missing array 'R' (expected P, R and optionally terminal)"
        );
        assert!(npz.check_required(&["P"], "").is_ok());
        assert!(npz.check_required(&["P", "R"], "").is_err());
    }

    #[test]
    fn shapes_are_printed_as_numpy_does() {
        assert_eq!(shape_text(&[5]), "(5,)");
        assert_eq!(shape_text(&[2, 3]), "(2, 3)");
        assert_eq!(shape_text(&[]), "()");
    }

    #[test]
    fn bytes_that_are_not_an_archive_are_rejected() {
        let err = NpzArchive::new(Cursor::new(b"P = 1".to_vec()))
            .err()
            .unwrap();
        assert!(err.to_string().starts_with("not a .npz archive"), "{err}");
    }
}
