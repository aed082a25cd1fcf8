//! The header of a NumPy `.npy` array (the entries of an `.npz` archive), read before the
//! array so that its shape can be checked against the archive and the memory available before
//! anything is allocated for its elements.
//!
//! A header is the magic `\x93NUMPY`, a version, a length and a Python dictionary literal such
//! as `{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }`. This parser reads the
//! dictionaries NumPy writes for plain element types (a string `descr`, a boolean
//! `fortran_order`, a tuple of integers `shape`, in any order) without recursion, and refuses
//! headers longer than NumPy's own reading limit.

use std::io::Read;

/// The longest header read (NumPy's default `max_header_size`).
const MAX_HEADER_BYTES: usize = 10_000;

/// The kind of the elements of an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ElementKind {
    /// `f`: floating point.
    Float,
    /// `i`: signed integers.
    Signed,
    /// `u`: unsigned integers.
    Unsigned,
    /// `b`: booleans.
    Bool,
    /// Any other type code (complex numbers, strings, objects, structured types).
    Other,
}

/// What the header of an array says.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct NpyHeader {
    /// The type descriptor as written (`<f8`, `|b1`).
    pub(super) descr: String,
    /// The kind of its elements.
    pub(super) kind: ElementKind,
    /// Bytes per element.
    pub(super) item_size: usize,
    /// The shape (`[]` for a scalar).
    pub(super) shape: Vec<usize>,
    /// Bytes of the header, before the elements.
    pub(super) length: usize,
}

impl NpyHeader {
    /// Reads the header at the start of `reader`; the error says what is wrong, in a few words.
    pub(super) fn read(reader: &mut impl Read) -> Result<Self, String> {
        let mut start = [0u8; 8];
        reader
            .read_exact(&mut start)
            .map_err(|_| "the array ends before its header".to_string())?;
        if &start[..6] != b"\x93NUMPY" {
            return Err("not a NumPy array (no \\x93NUMPY magic)".into());
        }
        let (size_bytes, prefix) = match start[6] {
            1 => (2, 10),
            2 | 3 => (4, 12),
            major => return Err(format!("unknown .npy format version {major}")),
        };
        let mut size = [0u8; 4];
        reader
            .read_exact(&mut size[..size_bytes])
            .map_err(|_| "the array ends before its header".to_string())?;
        let text_length = u32::from_le_bytes(size) as usize;
        if text_length > MAX_HEADER_BYTES {
            return Err(format!(
                "its header claims {text_length} bytes; at most {MAX_HEADER_BYTES} are read"
            ));
        }
        let mut text = vec![0u8; text_length];
        reader
            .read_exact(&mut text)
            .map_err(|_| "the array ends inside its header".to_string())?;
        let text = String::from_utf8(text).map_err(|_| "its header is not text".to_string())?;
        let (descr, shape) = parse_dictionary(&text)?;
        let (kind, item_size) = element_type(&descr);
        Ok(NpyHeader {
            descr,
            kind,
            item_size,
            shape,
            length: prefix + text_length,
        })
    }
}

/// The kind and size of a descriptor such as `<f8`, `>i4`, `|u1`, `|b1`.
fn element_type(descr: &str) -> (ElementKind, usize) {
    let code = descr.trim_start_matches(['<', '>', '|', '=']);
    let mut chars = code.chars();
    let kind = match chars.next() {
        Some('f') => ElementKind::Float,
        Some('i') => ElementKind::Signed,
        Some('u') => ElementKind::Unsigned,
        Some('b') => ElementKind::Bool,
        _ => ElementKind::Other,
    };
    match chars.as_str().parse::<usize>() {
        Ok(size) if size > 0 && size <= 16 => (kind, size),
        _ => (ElementKind::Other, 1),
    }
}

/// A cursor over the dictionary text.
struct Cursor<'a> {
    text: &'a str,
    at: usize,
}

impl Cursor<'_> {
    fn rest(&self) -> &str {
        &self.text[self.at..]
    }

    fn skip_space(&mut self) {
        let rest = self.rest();
        self.at += rest.len() - rest.trim_start().len();
    }

    /// Consumes `token` (after spaces) if it comes next.
    fn eat(&mut self, token: &str) -> bool {
        self.skip_space();
        if self.rest().starts_with(token) {
            self.at += token.len();
            true
        } else {
            false
        }
    }

    fn expect(&mut self, token: &str) -> Result<(), String> {
        if self.eat(token) {
            Ok(())
        } else {
            Err(format!(
                "its header has no '{token}' at byte {} ({})",
                self.at,
                self.text.trim_end()
            ))
        }
    }

    /// A quoted string without escapes.
    fn string(&mut self) -> Result<String, String> {
        self.skip_space();
        let quote = match self.rest().chars().next() {
            Some(q @ ('\'' | '"')) => q,
            _ => return Err(format!("its header has no string at byte {}", self.at)),
        };
        let body = &self.rest()[1..];
        let end = body
            .find(quote)
            .ok_or_else(|| "its header has an unterminated string".to_string())?;
        let value = body[..end].to_string();
        self.at += end + 2;
        Ok(value)
    }

    /// A tuple of non-negative integers: `()`, `(5,)`, `(2, 3)`.
    fn shape(&mut self) -> Result<Vec<usize>, String> {
        self.expect("(")?;
        let mut shape = Vec::new();
        loop {
            if self.eat(")") {
                return Ok(shape);
            }
            self.skip_space();
            let digits = self.rest().len()
                - self
                    .rest()
                    .trim_start_matches(|c: char| c.is_ascii_digit())
                    .len();
            if digits == 0 {
                return Err(format!(
                    "its shape is not a tuple of integers ({})",
                    self.text.trim_end()
                ));
            }
            let number = &self.rest()[..digits];
            let value = number
                .parse::<usize>()
                .map_err(|_| format!("its shape holds {number}, more than any memory"))?;
            self.at += digits;
            shape.push(value);
            if !self.eat(",") {
                self.expect(")")?;
                return Ok(shape);
            }
        }
    }
}

/// The `descr` and `shape` of a header dictionary (which must also hold a boolean
/// `fortran_order`, and nothing else).
fn parse_dictionary(text: &str) -> Result<(String, Vec<usize>), String> {
    let mut cursor = Cursor { text, at: 0 };
    cursor.expect("{")?;
    let (mut descr, mut fortran, mut shape) = (None, None, None);
    loop {
        if cursor.eat("}") {
            break;
        }
        let key = cursor.string()?;
        cursor.expect(":")?;
        match key.as_str() {
            "descr" => descr = Some(cursor.string()?),
            "fortran_order" => {
                fortran = Some(if cursor.eat("True") {
                    true
                } else if cursor.eat("False") {
                    false
                } else {
                    return Err("its fortran_order is not True or False".into());
                })
            }
            "shape" => shape = Some(cursor.shape()?),
            other => return Err(format!("its header has an unknown key '{other}'")),
        }
        if !cursor.eat(",") {
            cursor.expect("}")?;
            break;
        }
    }
    if !cursor.rest().trim().is_empty() {
        return Err("its header holds more than one dictionary".into());
    }
    match (descr, fortran, shape) {
        (Some(descr), Some(_), Some(shape)) => Ok((descr, shape)),
        (None, _, _) => Err("its header has no descr".into()),
        (_, None, _) => Err("its header has no fortran_order".into()),
        (_, _, None) => Err("its header has no shape".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(dictionary: &str) -> Vec<u8> {
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(dictionary.len() as u16).to_le_bytes());
        bytes.extend_from_slice(dictionary.as_bytes());
        bytes
    }

    #[test]
    fn headers_numpy_writes_are_read() {
        let bytes = header(
            "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1000000, 1000000), }    \n",
        );
        let h = NpyHeader::read(&mut bytes.as_slice()).unwrap();
        assert_eq!((h.kind, h.item_size), (ElementKind::Float, 8));
        assert_eq!(h.shape, [1, 1_000_000, 1_000_000]);
        assert_eq!(h.length, bytes.len());
        let scalar = header("{'shape': (), 'descr': '|b1', 'fortran_order': True}");
        let h = NpyHeader::read(&mut scalar.as_slice()).unwrap();
        assert_eq!(
            (h.kind, h.item_size, h.shape.clone()),
            (ElementKind::Bool, 1, vec![])
        );
        let one = header("{'descr': '>i4', 'fortran_order': False, 'shape': (5,)}");
        assert_eq!(NpyHeader::read(&mut one.as_slice()).unwrap().shape, [5]);
        let complex = header("{'descr': '<c16', 'fortran_order': False, 'shape': (5,)}");
        assert_eq!(
            NpyHeader::read(&mut complex.as_slice()).unwrap().kind,
            ElementKind::Other
        );
    }

    #[test]
    fn malformed_headers_are_refused_in_words() {
        let cases = [
            ("{'descr': '<f8', 'shape': (2,)}", "no fortran_order"),
            (
                "{'descr': '<f8', 'fortran_order': False, 'shape': (2, x)}",
                "not a tuple of integers",
            ),
            (
                "{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999999,)}",
                "more than any memory",
            ),
            (
                "{'descr': '<f8', 'fortran_order': 0, 'shape': (2,)}",
                "True or False",
            ),
            (
                "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), 'extra': 1}",
                "unknown key 'extra'",
            ),
            (
                "{'descr': '<f8', 'fortran_order': False, 'shape': (2,)} {}",
                "more than one",
            ),
            ("{'descr: '<f8'", "no ':'"),
        ];
        for (dictionary, words) in cases {
            let error = NpyHeader::read(&mut header(dictionary).as_slice()).unwrap_err();
            assert!(error.contains(words), "{dictionary}: {error}");
        }
        assert!(
            NpyHeader::read(&mut &b"\x93NUMPY"[..])
                .unwrap_err()
                .contains("ends before")
        );
        assert!(
            NpyHeader::read(&mut &b"PK\x03\x04 not npy"[..])
                .unwrap_err()
                .contains("magic")
        );
        let long = b"\x93NUMPY\x02\x00\xff\xff\xff\xff";
        assert!(
            NpyHeader::read(&mut &long[..])
                .unwrap_err()
                .contains("at most 10000")
        );
    }
}
