//! The crate's error type: every failure is a value with a one-line message.

use std::fmt::Display;
use std::path::PathBuf;

/// Why a figure could not be drawn or written.
///
/// Every message is a single line. Problems with the input data are found before anything is
/// drawn or written, so they never leave a file behind.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The file name's extension names no supported format (`.svg` and `.png` are).
    #[error(
        "cannot write plot {}: unknown file type (use a .svg or .png extension)",
        path.display()
    )]
    UnsupportedFormat {
        /// The path that was asked for.
        path: PathBuf,
    },
    /// The figure's data cannot be drawn: lengths that differ, nothing finite to plot, a range
    /// too wide for the axes, centres that are not monotonic, ...
    #[error("{0}")]
    InvalidData(String),
    /// The bundled font could not be registered with the drawing library.
    #[error("the bundled DejaVu Sans font could not be loaded")]
    Font,
    /// The drawing backend or the PNG encoder failed; the message is one line.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// The operating system refused to create, write or rename the file.
    #[error("cannot write plot {}: {source}", path.display())]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// The result of the crate's functions.
pub type Result<T> = std::result::Result<T, PlotError>;

/// Returns early with [`PlotError::InvalidData`] and a `format!` message.
macro_rules! invalid {
    ($($message:tt)*) => {
        return Err($crate::PlotError::InvalidData(format!($($message)*)))
    };
}
pub(crate) use invalid;

/// A drawing-backend error as a [`PlotError::Drawing`] with a one-line message.
pub(crate) fn drawing<E: Display>(error: E) -> PlotError {
    PlotError::Drawing(one_line(&error.to_string()))
}

/// `text` with its lines trimmed and joined by spaces.
pub(crate) fn one_line(text: &str) -> String {
    text.lines().map(str::trim).collect::<Vec<_>>().join(" ")
}
