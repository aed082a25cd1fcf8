//! The CSV form of transition logs: parsing a file into checked transitions (the header, the
//! rows and their lines, the fields as raw values) and the text that
//! [`write_transitions_csv`](super::write_transitions_csv) writes.

use std::fmt::Write;

use super::check::{Place, Raw, RawRow, check_row};
use super::{HEADER, NEXT_ACTION, REQUIRED};
use crate::data::LoggedTransition;
use crate::error::{Error, Result};

/// Parses the CSV form (the bytes of a file).
pub(super) fn parse(bytes: &[u8], states: usize, actions: usize) -> Result<Vec<LoggedTransition>> {
    // Skip a UTF-8 byte-order mark (spreadsheet programs write one).
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header = reader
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
        match reader.read_record(&mut record) {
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

/// The CSV text of `transitions`: the header with all seven columns, then one line per
/// transition (flags as 0/1, an empty `next_action` for [`None`]).
pub(super) fn text(transitions: &[LoggedTransition]) -> String {
    let mut out = String::with_capacity(HEADER.len() + 1 + 24 * transitions.len());
    out.push_str(HEADER);
    out.push('\n');
    for t in transitions {
        // `{:?}` prints the shortest decimal that parses back to the same f64 (`-0.0`, `1e-300`).
        let _ = write!(
            out,
            "{},{},{:?},{},{},{},",
            t.state,
            t.action,
            t.reward,
            t.next_state,
            u8::from(t.terminated),
            u8::from(t.episode_end)
        );
        if let Some(a) = t.next_action {
            let _ = write!(out, "{a}");
        }
        out.push('\n');
    }
    out
}
