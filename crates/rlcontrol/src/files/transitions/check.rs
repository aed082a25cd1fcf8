//! Checking the values of one logged transition, wherever they were read from: the place of a
//! value (a CSV row or an `.npz` index), the raw values before they are checked ([`Raw`]), and
//! [`check_row`], which turns a row of them into a [`LoggedTransition`] or names the first
//! problem.

use std::fmt;

use super::NEXT_ACTION;
use crate::data::LoggedTransition;
use crate::error::{Error, Result};
use crate::files::npz_arrays::Element;

/// Where a value was found, for error messages.
#[derive(Debug, Clone, Copy)]
pub(super) enum Place {
    /// A CSV data row (1-based) and the line of the file it starts on.
    Row { row: usize, line: u64 },
    /// An index into the arrays of an `.npz` (0-based).
    Index(usize),
}

impl Place {
    /// What a column is called at this place.
    pub(super) fn column_word(self, plural: bool) -> &'static str {
        match (self, plural) {
            (Place::Row { .. }, false) => "column",
            (Place::Row { .. }, true) => "columns",
            (Place::Index(_), false) => "array",
            (Place::Index(_), true) => "arrays",
        }
    }

    /// The error `problem` with the value of `column` at this place.
    pub(super) fn error(self, column: &str, problem: impl fmt::Display) -> Error {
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
pub(super) enum Raw {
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
    pub(super) fn parse(text: &str) -> Raw {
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
    pub(super) fn parse_real(text: &str) -> Raw {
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

impl From<Element> for Raw {
    fn from(element: Element) -> Raw {
        match element {
            Element::Float(v) => Raw::Float(v),
            Element::Int(i) => Raw::Int(i),
            Element::Bool(b) => Raw::Bool(b),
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

/// The values of one transition, in the order of [`REQUIRED`](super::REQUIRED), then
/// `next_action`.
pub(super) struct RawRow {
    /// The required columns.
    pub(super) fields: [Raw; 6],
    /// The optional `next_action` column, if the file has it.
    pub(super) next_action: Option<Raw>,
}

/// Checks one row of values and builds its transition. `minus_one_is_none` says whether a
/// `next_action` of `-1` means "not recorded" (`.npz`) or is an error (CSV, where the field is
/// left empty instead).
pub(super) fn check_row(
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
    // Indices below `states` and `actions`, which the readers keep within u32.
    Ok(LoggedTransition {
        state: state as u32,
        action: action as u32,
        reward,
        next_state: next_state as u32,
        terminated,
        episode_end,
        next_action: next_action.map(|u| u as u32),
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
    }
}
