//! TOML configuration files (experiments, fits): parsed into typed settings with errors that
//! name the file, line, column and key.

use std::path::Path;

use crate::error::{Error, Result};

/// Deserializes TOML text; an error names the line, column and key (one line).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let place = e
            .span()
            .map(|span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("line {line}, column {column}: ")
            })
            .unwrap_or_default();
        Error::Format(format!("{place}{}", e.message().trim().replace('\n', " ")))
    })
}

/// Reads `path` as UTF-8 text (a leading byte-order mark is dropped).
pub fn read_text(path: &Path) -> Result<String> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("read", path, e))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// Reads `path` and deserializes it as TOML; errors name the file, line, column and key.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    parse_toml(&text).map_err(|e| e.in_file(path))
}
