//! The CSV form of transition logs: parsing a file into checked transitions (the header, the
//! rows and their lines, the fields as raw values) and the text that
//! [`write_transitions_csv`](super::write_transitions_csv) writes.

use std::fmt::Write;

use super::check::{Place, Raw, RawRow, check_row};
use super::{HEADER, NEXT_ACTION, REQUIRED};
use crate::data::LoggedTransition;
use crate::error::{Error, Result};

/// Bytes of the file parsed at a time: the file is read in blocks of whole lines, so that
/// reading a log takes its transitions and one block, never the whole text beside them.
const BLOCK_BYTES: usize = 8 << 20;

/// Reads and parses the CSV form from `file`, block by block.
pub(super) fn read(
    mut file: impl std::io::Read,
    states: usize,
    actions: usize,
) -> Result<Vec<LoggedTransition>> {
    let mut parser: Option<Parser> = None;
    let mut transitions = Vec::new();
    let mut block: Vec<u8> = Vec::with_capacity(BLOCK_BYTES);
    let mut chunk = vec![0u8; 1 << 16];
    let mut first = true;
    let mut line = 1u64;
    loop {
        let read = loop {
            match file.read(&mut chunk) {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(Error::Format(format!("cannot read the file ({e})"))),
            }
        };
        block.extend_from_slice(&chunk[..read]);
        let end = read == 0;
        if !end && block.len() < BLOCK_BYTES {
            continue;
        }
        // Parse up to the last complete line (everything at the end of the file).
        let cut = if end {
            block.len()
        } else {
            match block.iter().rposition(|&b| b == b'\n') {
                Some(k) => k + 1,
                None => continue, // one line longer than a block: read on
            }
        };
        let mut text: &[u8] = &block[..cut];
        if first {
            // Skip a UTF-8 byte-order mark (spreadsheet programs write one).
            text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(text);
            parser = Some(Parser::new(text)?);
            first = false;
        }
        if let Some(parser) = parser.as_mut() {
            line = parser.parse(text, line, states, actions, &mut transitions)?;
        }
        block.drain(..cut);
        if end {
            break;
        }
    }
    Ok(transitions)
}

/// The parsing state carried from block to block: the header and where its columns are.
struct Parser {
    header: csv::StringRecord,
    columns: Columns,
    /// Whether the header row is still to be skipped (in the first block).
    header_pending: bool,
}

impl Parser {
    /// The parser of a file whose first block is `text`: reads and checks the header row.
    fn new(text: &[u8]) -> Result<Self> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text);
        let header = reader
            .headers()
            .map_err(|e| csv_error("the header row", &e))?
            .clone();
        let columns = header_columns(&header)?;
        Ok(Parser {
            header,
            columns,
            header_pending: true,
        })
    }

    /// Parses the rows of `text` (whole lines; the first starts on line `line` of the file,
    /// or is the header), appending the checked transitions; returns the line after the block.
    fn parse(
        &mut self,
        bytes: &[u8],
        line: u64,
        states: usize,
        actions: usize,
        transitions: &mut Vec<LoggedTransition>,
    ) -> Result<u64> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(self.header_pending)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(bytes);
        let mut counted_to = 0usize;
        let mut line = line;
        if self.header_pending {
            reader
                .headers()
                .map_err(|e| csv_error("the header row", &e))?;
            self.header_pending = false;
        }
        let header = &self.header;
        let columns = &self.columns;
        let mut record = csv::StringRecord::new();
        // The csv crate's positions point before skipped empty lines; lines are counted here.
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
        Ok(line + bytes[counted_to..].iter().filter(|&&b| b == b'\n').count() as u64)
    }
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
