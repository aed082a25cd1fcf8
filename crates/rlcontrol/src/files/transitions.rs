//! Transitions recorded on a plant: the data that offline (batch) learning starts from.
//!
//! [`read_transitions`] reads a log of transitions of a finite MDP from a CSV file (`.csv`) or a
//! NumPy archive (`.npz`), checks every value against the numbers of states and actions, and
//! returns one [`LoggedTransition`] per row. [`write_transitions_csv`] writes the CSV form.
//!
//! # Columns
//!
//! | column | values | meaning |
//! |---|---|---|
//! | `state` | integer in `[0, states)` | the state `x_k` |
//! | `action` | integer in `[0, actions)` | the action `u_k` applied in it |
//! | `reward` | finite number | the reward `r_{k+1}` |
//! | `next_state` | integer in `[0, states)` | the state `x_{k+1}` reached |
//! | `terminated` | flag | `x_{k+1}` is terminal: its value is 0, learners do not bootstrap from it |
//! | `episode_end` | flag | the episode ends with this transition (terminated, or cut by a time limit or the operator); the next row starts a new episode |
//! | `next_action` | optional integer in `[0, actions)` | the action applied in `x_{k+1}` (for SARSA-like learners); absent when not recorded |
//!
//! The first six columns are required, `next_action` is optional; any other column is an error
//! (so a misspelt name never goes unnoticed). A terminated transition must end its episode:
//! `terminated` implies `episode_end`. An episode cut by a time limit has `episode_end` without
//! `terminated`: its next state still has a value.
//!
//! # CSV
//!
//! Comma separated, UTF-8 (a leading byte-order mark is accepted), with a header row naming the
//! columns in any order; spaces around fields are ignored and empty lines are skipped.
//!
//! ```csv
//! state,action,reward,next_state,terminated,episode_end,next_action
//! 0,1,0.0,1,0,0,1
//! 1,1,-0.5,2,0,0,0
//! 2,0,5.0,3,1,1,
//! 4,1,1e-3,4,false,TRUE,
//! ```
//!
//! - integers are written as such (`3`); an integral number such as `3.0` (what pandas writes for
//!   a column with missing values) is accepted, `3.5` is an error;
//! - flags are `0` or `1` (also `0.0`, `1.0`) or `true`/`false` in any letter case;
//! - an empty `next_action` means "not recorded" ([`None`]); the column may be left out entirely.
//!
//! # NumPy `.npz`
//!
//! One 1-D array per column, named as the column and all of the same length (array index `k` is
//! transition `k`), for example from Python:
//!
//! ```python
//! np.savez_compressed("log.npz", state=s, action=a, reward=r, next_state=s2,
//!                     terminated=done, episode_end=done | truncated, next_action=a2)
//! ```
//!
//! Index arrays may hold any integer type (or floats with integral values), `reward` floats or
//! integers, the flags booleans or integers/floats equal to 0 or 1. In `next_action`, `-1` means
//! "not recorded". Compressed and uncompressed archives are read.
//!
//! # Errors
//!
//! Every problem is one line naming the file, the place and the column, for example
//!
//! ```text
//! log.csv: row 3 (line 4), column next_state: 7 is outside [0, 5) (the MDP has 5 states)
//! log.npz: index 2, array reward: NaN is not finite
//! log.csv: row 9 (line 10), columns terminated and episode_end: terminated is true but episode_end is false; a terminated transition ends its episode
//! ```
//!
//! CSV rows are counted from 1 (the first data row after the header) and the line of the file
//! is given too; `.npz` places are array indices, counted from 0 as in NumPy.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Seek, Write};
use std::path::Path;

use ndarray::IxDyn;
use ndarray_npy::{NpzReader, ReadNpyError, ReadNpzError};

use crate::data::LoggedTransition;
use crate::error::{Error, Result};

/// The required columns, in the order of the written files and of the checks.
const REQUIRED: [&str; 6] = [
    "state",
    "action",
    "reward",
    "next_state",
    "terminated",
    "episode_end",
];

/// The optional column.
const NEXT_ACTION: &str = "next_action";

/// The header row of the written CSV files.
const HEADER: &str = "state,action,reward,next_state,terminated,episode_end,next_action";

/// Where a value was found, for error messages.
#[derive(Debug, Clone, Copy)]
enum Place {
    /// A CSV data row (1-based) and the line of the file it starts on.
    Row { row: usize, line: u64 },
    /// An index into the arrays of an `.npz` (0-based).
    Index(usize),
}

impl Place {
    /// What a column is called at this place.
    fn column_word(self, plural: bool) -> &'static str {
        match (self, plural) {
            (Place::Row { .. }, false) => "column",
            (Place::Row { .. }, true) => "columns",
            (Place::Index(_), false) => "array",
            (Place::Index(_), true) => "arrays",
        }
    }

    /// The error `problem` with the value of `column` at this place.
    fn error(self, column: &str, problem: impl fmt::Display) -> Error {
        Error::Format(format!(
            "{self}, {} {column}: {problem}",
            self.column_word(false)
        ))
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Row { row, line } => write!(f, "row {row} (line {line})"),
            Place::Index(index) => write!(f, "index {index}"),
        }
    }
}

/// One value of a column, before it is checked: parsed from CSV text or taken from an array.
#[derive(Debug, Clone, PartialEq)]
enum Raw {
    /// An empty CSV field.
    Empty,
    /// An integer.
    Int(i128),
    /// A floating-point number (possibly integral, NaN or infinite).
    Float(f64),
    /// A boolean.
    Bool(bool),
    /// CSV text that is none of the above.
    Text(String),
}

impl Raw {
    /// A CSV field of an index or flag column.
    fn parse(text: &str) -> Raw {
        if text.is_empty() {
            Raw::Empty
        } else if text.eq_ignore_ascii_case("true") {
            Raw::Bool(true)
        } else if text.eq_ignore_ascii_case("false") {
            Raw::Bool(false)
        } else if let Ok(i) = text.parse::<i128>() {
            Raw::Int(i)
        } else if let Ok(v) = text.parse::<f64>() {
            Raw::Float(v)
        } else {
            Raw::Text(text.to_string())
        }
    }

    /// A CSV field of the reward column (parsed as a float directly, so `-0` keeps its sign).
    fn parse_real(text: &str) -> Raw {
        if text.is_empty() {
            Raw::Empty
        } else if let Ok(v) = text.parse::<f64>() {
            Raw::Float(v)
        } else {
            Raw::Text(text.to_string())
        }
    }

    /// The integer this value stands for, or why it is not one.
    fn integer(&self, expected: &str) -> std::result::Result<i128, String> {
        match *self {
            Raw::Int(i) => Ok(i),
            Raw::Float(v) if v.is_finite() && v.fract() == 0.0 => Ok(v as i128),
            Raw::Empty => Err(format!("the field is empty; expected {expected}")),
            _ => Err(format!("{self} is not an integer; expected {expected}")),
        }
    }

    /// A state or action index in `[0, count)`.
    fn index(&self, count: usize, noun: &str) -> std::result::Result<usize, String> {
        let i = self.integer(&format!("a{} {noun} index", article(noun)))?;
        usize::try_from(i)
            .ok()
            .filter(|&i| i < count)
            .ok_or_else(|| out_of_range(self, count, noun))
    }

    /// A finite reward.
    fn reward(&self) -> std::result::Result<f64, String> {
        match *self {
            Raw::Float(v) if v.is_finite() => Ok(v),
            Raw::Float(_) => Err(format!("{self} is not finite")),
            Raw::Int(i) => Ok(i as f64),
            Raw::Empty => Err("the field is empty; expected a number".into()),
            Raw::Bool(_) | Raw::Text(_) => Err(format!("{self} is not a number")),
        }
    }

    /// A flag: 0/1 (integer or float) or a boolean.
    fn flag(&self) -> std::result::Result<bool, String> {
        match *self {
            Raw::Bool(b) => Ok(b),
            Raw::Int(0) => Ok(false),
            Raw::Int(1) => Ok(true),
            Raw::Float(0.0) => Ok(false),
            Raw::Float(1.0) => Ok(true),
            Raw::Empty => Err("the field is empty; expected 0, 1, true or false".into()),
            _ => Err(format!(
                "{self} is not a flag; expected 0, 1, true or false"
            )),
        }
    }
}

impl fmt::Display for Raw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Raw::Empty => f.write_str("an empty field"),
            Raw::Int(i) => write!(f, "{i}"),
            Raw::Float(v) => write!(f, "{v:?}"),
            Raw::Bool(b) => write!(f, "{b}"),
            Raw::Text(t) => write!(f, "'{t}'"),
        }
    }
}

fn article(noun: &str) -> &'static str {
    if noun.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "n"
    } else {
        ""
    }
}

fn out_of_range(value: &Raw, count: usize, noun: &str) -> String {
    format!(
        "{value} is outside [0, {count}) (the MDP has {count} {noun}{})",
        if count == 1 { "" } else { "s" }
    )
}

/// The values of one transition, in the order of [`REQUIRED`], then `next_action`.
struct RawRow {
    fields: [Raw; 6],
    next_action: Option<Raw>,
}

/// Checks one row of values and builds its transition. `minus_one_is_none` says whether a
/// `next_action` of `-1` means "not recorded" (`.npz`) or is an error (CSV, where the field is
/// left empty instead).
fn check_row(
    raw: &RawRow,
    place: Place,
    states: usize,
    actions: usize,
    minus_one_is_none: bool,
) -> Result<LoggedTransition> {
    let [state, action, reward, next_state, terminated, episode_end] = &raw.fields;
    let state = state
        .index(states, "state")
        .map_err(|e| place.error("state", e))?;
    let action = action
        .index(actions, "action")
        .map_err(|e| place.error("action", e))?;
    let reward = reward.reward().map_err(|e| place.error("reward", e))?;
    let next_state = next_state
        .index(states, "state")
        .map_err(|e| place.error("next_state", e))?;
    let terminated = terminated
        .flag()
        .map_err(|e| place.error("terminated", e))?;
    let episode_end = episode_end
        .flag()
        .map_err(|e| place.error("episode_end", e))?;
    let next_action = match &raw.next_action {
        None | Some(Raw::Empty) => None,
        Some(value) if minus_one_is_none && value.integer("").ok() == Some(-1) => None,
        Some(value) => Some(value.index(actions, "action").map_err(|e| {
            let hint = if minus_one_is_none {
                "; -1 means no next action"
            } else {
                "; leave the field empty for no next action"
            };
            place.error(NEXT_ACTION, format!("{e}{hint}"))
        })?),
    };
    if terminated && !episode_end {
        return Err(Error::Format(format!(
            "{place}, {} terminated and episode_end: terminated is true but episode_end is false; \
             a terminated transition ends its episode",
            place.column_word(true)
        )));
    }
    Ok(LoggedTransition {
        state,
        action,
        reward,
        next_state,
        terminated,
        episode_end,
        next_action,
    })
}

/// Reads logged transitions from a CSV (`.csv`) or NumPy (`.npz`) file, checking every value:
/// states in `[0, states)`, actions in `[0, actions)`, finite rewards, and that a terminated
/// transition ends its episode.
///
/// The columns are `state`, `action`, `reward`, `next_state`, `terminated`, `episode_end` (all
/// required) and `next_action` (optional; see [`LoggedTransition`] for their meaning); any other
/// column is an error.
///
/// - CSV: a header row naming the columns in any order, then one transition per row. Indices
///   are integers (`3`, or an integral `3.0`); flags are `0`/`1` or `true`/`false` in any case;
///   an empty `next_action` field means "not recorded". Spaces around fields, empty lines and a
///   leading byte-order mark are ignored.
/// - `.npz`: one 1-D array per column, all of the same length; integer, float (integral values)
///   or boolean (flags) arrays; `-1` in `next_action` means "not recorded".
///
/// ```csv
/// state,action,reward,next_state,terminated,episode_end,next_action
/// 0,1,0.0,1,0,0,1
/// 1,1,-0.5,2,0,0,0
/// 2,0,5.0,3,1,1,
/// ```
///
/// Errors are one line naming the file, the row (CSV: data rows from 1, with the line of the
/// file) or the array index (`.npz`, from 0) and the column, e.g.
/// `log.csv: row 3 (line 4), column next_state: 7 is outside [0, 5) (the MDP has 5 states)`.
pub fn read_transitions(
    path: impl AsRef<Path>,
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    let path = path.as_ref();
    if states == 0 {
        return Err(Error::setting("states", 0, "at least 1"));
    }
    if actions == 0 {
        return Err(Error::setting("actions", 0, "at least 1"));
    }
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let npz = if lower.ends_with(".npz") {
        true
    } else if lower.ends_with(".csv") {
        false
    } else {
        return Err(
            Error::Format("unknown file type (expected .csv or .npz)".into()).in_file(path),
        );
    };
    let result = if npz {
        let file = File::open(path).map_err(|e| Error::io("open", path, e))?;
        read_transitions_npz(file, states, actions)
    } else {
        let bytes = std::fs::read(path).map_err(|e| Error::io("read", path, e))?;
        parse_transitions_csv(&bytes, states, actions)
    };
    result.map_err(|e| e.in_file(path))
}

/// Parses the CSV form.
fn parse_transitions_csv(
    bytes: &[u8],
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    // Skip a UTF-8 byte-order mark (spreadsheet programs write one).
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header = csv
        .headers()
        .map_err(|e| csv_error("the header row", &e))?
        .clone();
    let columns = header_columns(&header)?;
    let mut transitions = Vec::new();
    let mut record = csv::StringRecord::new();
    // The csv crate's positions point before skipped empty lines; lines are counted here.
    let (mut counted_to, mut line) = (0usize, 1u64);
    loop {
        let row = transitions.len() + 1;
        match csv.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(&format!("row {row}"), &e)),
        }
        let mut start = record
            .position()
            .map_or(counted_to, |p| {
                usize::try_from(p.byte()).unwrap_or(usize::MAX)
            })
            .clamp(counted_to, bytes.len());
        while start < bytes.len() && bytes[start].is_ascii_whitespace() {
            start += 1;
        }
        line += bytes[counted_to..start]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64;
        counted_to = start;
        if record.len() == 1 && record.get(0) == Some("") {
            continue; // a line of spaces
        }
        let place = Place::Row { row, line };
        if record.len() != header.len() {
            return Err(Error::Format(format!(
                "{place}: {} field{}, but the header has {} columns",
                record.len(),
                if record.len() == 1 { "" } else { "s" },
                header.len()
            )));
        }
        let field = |column: usize| record.get(column).unwrap_or("");
        let fields = std::array::from_fn(|k| {
            let text = field(columns.required[k]);
            if REQUIRED[k] == "reward" {
                Raw::parse_real(text)
            } else {
                Raw::parse(text)
            }
        });
        let raw = RawRow {
            fields,
            next_action: columns.next_action.map(|c| Raw::parse(field(c))),
        };
        transitions.push(check_row(&raw, place, states, actions, false)?);
    }
    Ok(transitions)
}

/// Where each column is in the CSV header.
struct Columns {
    required: [usize; 6],
    next_action: Option<usize>,
}

/// Finds the columns in the header row; names unknown, duplicate and missing columns.
fn header_columns(header: &csv::StringRecord) -> Result<Columns> {
    let expected = format!(
        "the columns are {} and optionally {NEXT_ACTION}",
        REQUIRED.join(", ")
    );
    if header.is_empty() || (header.len() == 1 && header.get(0) == Some("")) {
        return Err(Error::Format(format!(
            "the file is empty; the first line must name the columns ({expected})"
        )));
    }
    let known = |name: &str| REQUIRED.contains(&name) || name == NEXT_ACTION;
    if !header.iter().any(known) && header.iter().any(|f| f.parse::<f64>().is_ok()) {
        return Err(Error::Format(format!(
            "no header row: the first line holds data; it must name the columns ({expected})"
        )));
    }
    for (k, name) in header.iter().enumerate() {
        if header.iter().take(k).any(|other| other == name) {
            return Err(Error::Format(format!(
                "column '{name}' appears twice in the header"
            )));
        }
    }
    let unknown: Vec<String> = header
        .iter()
        .filter(|name| !known(name))
        .map(|name| format!("'{name}'"))
        .collect();
    let position = |name: &str| header.iter().position(|n| n == name);
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|name| position(name).is_none())
        .map(|name| format!("'{name}'"))
        .collect();
    let mut problems = Vec::new();
    if !unknown.is_empty() {
        problems.push(format!(
            "unknown column{} {}",
            if unknown.len() == 1 { "" } else { "s" },
            unknown.join(", ")
        ));
    }
    if !missing.is_empty() {
        problems.push(format!(
            "missing column{} {}",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        ));
    }
    if !problems.is_empty() {
        return Err(Error::Format(format!(
            "{} ({expected})",
            problems.join("; ")
        )));
    }
    Ok(Columns {
        required: REQUIRED.map(|name| position(name).unwrap_or(0)),
        next_action: position(NEXT_ACTION),
    })
}

/// A CSV reading error at `place` as one line.
fn csv_error(place: &str, error: &csv::Error) -> Error {
    match error.kind() {
        csv::ErrorKind::Utf8 { err, .. } => Error::Format(format!(
            "{place}: field {} is not valid UTF-8",
            err.field() + 1
        )),
        csv::ErrorKind::Io(e) => Error::Format(format!("{place}: cannot read the file ({e})")),
        _ => Error::Format(format!("{place}: {error}")),
    }
}

/// Reads the `.npz` form from `reader`.
fn read_transitions_npz<R: Read + Seek>(
    reader: R,
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    let mut npz =
        NpzReader::new(reader).map_err(|e| Error::Format(format!("not a .npz archive ({e})")))?;
    let names = npz
        .names()
        .map_err(|e| Error::Format(format!("cannot list the arrays ({e})")))?;
    let expected = format!(
        "the arrays are {} and optionally {NEXT_ACTION}",
        REQUIRED.join(", ")
    );
    let unknown: Vec<String> = names
        .iter()
        .filter(|n| !REQUIRED.contains(&n.as_str()) && n.as_str() != NEXT_ACTION)
        .map(|n| format!("'{n}'"))
        .collect();
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|r| !names.iter().any(|n| n == *r))
        .map(|r| format!("'{r}'"))
        .collect();
    let mut problems = Vec::new();
    if !unknown.is_empty() {
        problems.push(format!(
            "unknown array{} {}",
            if unknown.len() == 1 { "" } else { "s" },
            unknown.join(", ")
        ));
    }
    if !missing.is_empty() {
        problems.push(format!(
            "missing array{} {}",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        ));
    }
    if !problems.is_empty() {
        return Err(Error::Format(format!(
            "{} ({expected})",
            problems.join("; ")
        )));
    }
    let mut read_column = |name: &str| -> Result<NpzColumn> {
        let array = read_npz_array(&mut npz, name)?;
        if array.shape.len() != 1 {
            return Err(Error::Format(format!(
                "array '{name}' has shape {}; expected a 1-D array with one element per transition",
                shape_text(&array.shape)
            )));
        }
        Ok(array.data)
    };
    let mut required = Vec::with_capacity(REQUIRED.len());
    for name in REQUIRED {
        required.push(read_column(name)?);
    }
    let next_action = if names.iter().any(|n| n == NEXT_ACTION) {
        Some(read_column(NEXT_ACTION)?)
    } else {
        None
    };
    let len = required[0].len();
    for (name, column) in REQUIRED
        .iter()
        .zip(&required)
        .chain(next_action.iter().map(|c| (&NEXT_ACTION, c)))
    {
        if column.len() != len {
            return Err(Error::Format(format!(
                "array '{name}' has {} elements but 'state' has {len}; every array needs one element per transition",
                column.len()
            )));
        }
    }
    (0..len)
        .map(|k| {
            let raw = RawRow {
                fields: std::array::from_fn(|c| required[c].get(k)),
                next_action: next_action.as_ref().map(|c| c.get(k)),
            };
            check_row(&raw, Place::Index(k), states, actions, true)
        })
        .collect()
}

/// The elements of a numeric `.npz` array, in logical (C) order.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum NpzColumn {
    /// float64 or float32 elements.
    Float(Vec<f64>),
    /// Integer elements of any width and sign.
    Int(Vec<i128>),
    /// Boolean elements.
    Bool(Vec<bool>),
}

impl NpzColumn {
    fn len(&self) -> usize {
        match self {
            NpzColumn::Float(v) => v.len(),
            NpzColumn::Int(v) => v.len(),
            NpzColumn::Bool(v) => v.len(),
        }
    }

    /// Element `k` (which must exist).
    fn get(&self, k: usize) -> Raw {
        match self {
            NpzColumn::Float(v) => Raw::Float(v[k]),
            NpzColumn::Int(v) => Raw::Int(v[k]),
            NpzColumn::Bool(v) => Raw::Bool(v[k]),
        }
    }
}

/// A numeric `.npz` array: its shape and its elements.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct NpzArray {
    /// The shape.
    pub(super) shape: Vec<usize>,
    /// The elements, in logical (C) order whatever the memory order of the file.
    pub(super) data: NpzColumn,
}

/// Reads array `name` of any float, integer or boolean element type.
pub(super) fn read_npz_array<R: Read + Seek>(
    npz: &mut NpzReader<R>,
    name: &str,
) -> Result<NpzArray> {
    let describe = |e: ReadNpzError| Error::Format(format!("cannot read array '{name}' ({e})"));
    let wrong_type =
        |e: &ReadNpzError| matches!(e, ReadNpzError::Npy(ReadNpyError::WrongDescriptor(_)));
    macro_rules! attempt {
        ($t:ty, $variant:ident, $convert:expr) => {
            match npz.by_name::<ndarray::OwnedRepr<$t>, IxDyn>(name) {
                Ok(a) => {
                    return Ok(NpzArray {
                        shape: a.shape().to_vec(),
                        data: NpzColumn::$variant(a.iter().map($convert).collect()),
                    });
                }
                Err(e) if wrong_type(&e) => {}
                Err(e) => return Err(describe(e)),
            }
        };
    }
    attempt!(f64, Float, |&v| v);
    attempt!(f32, Float, |&v| f64::from(v));
    attempt!(i64, Int, |&v| i128::from(v));
    attempt!(i32, Int, |&v| i128::from(v));
    attempt!(i16, Int, |&v| i128::from(v));
    attempt!(i8, Int, |&v| i128::from(v));
    attempt!(u64, Int, |&v| i128::from(v));
    attempt!(u32, Int, |&v| i128::from(v));
    attempt!(u16, Int, |&v| i128::from(v));
    attempt!(u8, Int, |&v| i128::from(v));
    attempt!(bool, Bool, |&v| v);
    Err(Error::Format(format!(
        "array '{name}' has an unsupported element type; expected integers, floats or booleans"
    )))
}

/// `(2, 3)` for shape `[2, 3]`, `(5,)` for `[5]`.
pub(super) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Creates `path` for writing; refuses to replace an existing file.
pub(super) fn create_new_file(path: &Path) -> Result<File> {
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                Error::io_message(
                    "write",
                    path,
                    std::io::ErrorKind::AlreadyExists,
                    "the file exists (it is not overwritten)",
                    )
            } else {
                Error::io("create", path, e)
            }
        })
}

/// Creates `path` (which must not exist), lets `write` fill it and removes it again if that
/// fails, so that a failed write leaves no partial file behind.
pub(super) fn write_new_file(
    path: &Path,
    write: impl FnOnce(File) -> std::io::Result<()>,
) -> Result<()> {
    let file = create_new_file(path)?;
    write(file).map_err(|e| {
        let _ = std::fs::remove_file(path);
        Error::io("write", path, e)
    })
}

/// Writes `transitions` as CSV with all seven columns (flags as 0/1, an empty `next_action` for
/// [`None`], rewards in their shortest form that reads back to the same `f64`). Refuses to
/// overwrite an existing file, and to write a non-finite reward or a terminated transition that
/// does not end its episode (which [`read_transitions`] would reject).
pub fn write_transitions_csv(
    path: impl AsRef<Path>,
    transitions: &[LoggedTransition],
) -> Result<()> {
    let path = path.as_ref();
    for (k, t) in transitions.iter().enumerate() {
        if !t.reward.is_finite() {
            return Err(Error::Format(format!(
                "transition {k}: reward {:?} is not finite; only finite rewards are written",
                t.reward
            ))
            .in_file(path));
        }
        if t.terminated && !t.episode_end {
            return Err(Error::Format(format!(
                "transition {k}: terminated is true but episode_end is false; a terminated transition ends its episode"
            ))
            .in_file(path));
        }
    }
    write_new_file(path, |file| {
        let mut out = BufWriter::new(file);
        writeln!(out, "{HEADER}")?;
        for t in transitions {
            // `{:?}` prints the shortest decimal that parses back to the same f64 (`-0.0`, `1e-300`).
            write!(
                out,
                "{},{},{:?},{},{},{},",
                t.state,
                t.action,
                t.reward,
                t.next_state,
                u8::from(t.terminated),
                u8::from(t.episode_end)
            )?;
            if let Some(a) = t.next_action {
                write!(out, "{a}")?;
            }
            writeln!(out)?;
        }
        out.flush()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_values_are_parsed_and_checked() {
        assert_eq!(Raw::parse("3"), Raw::Int(3));
        assert_eq!(Raw::parse("3.0").index(5, "state"), Ok(3));
        assert!(Raw::parse("3.5").index(5, "state").is_err());
        assert!(Raw::parse("-1").index(5, "state").is_err());
        assert!(Raw::parse("5").index(5, "state").is_err());
        assert_eq!(Raw::parse("TRUE").flag(), Ok(true));
        assert_eq!(Raw::parse("0.0").flag(), Ok(false));
        assert!(Raw::parse("2").flag().is_err());
        assert!(Raw::parse_real("-0").reward().unwrap().is_sign_negative());
        assert!(Raw::parse_real("nan").reward().is_err());
        assert_eq!(shape_text(&[5]), "(5,)");
        assert_eq!(shape_text(&[2, 3]), "(2, 3)");
    }
}
