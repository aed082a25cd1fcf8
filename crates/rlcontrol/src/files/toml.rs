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

/// The largest configuration file read: 64 MiB (experiment and fit files take kilobytes).
pub const MAX_CONFIGURATION_BYTES: u64 = 64 << 20;

/// Reads `path` as UTF-8 text (a leading byte-order mark is dropped); a file of more than
/// [`MAX_CONFIGURATION_BYTES`], or one that is not text, is refused before it is read whole.
pub fn read_text(path: &Path) -> Result<String> {
    crate::memory::read_bounded_text(
        path,
        MAX_CONFIGURATION_BYTES,
        "more than a configuration file holds",
    )
}

/// Reads `path` and deserializes it as TOML; errors name the file, line, column and key.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    parse_toml(&text).map_err(|e| e.in_file(path))
}
