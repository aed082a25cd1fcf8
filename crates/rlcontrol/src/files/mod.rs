//! Reading and writing every file format of the toolbox: finite MDPs (MDPToolbox-layout
//! `.npz` and a sparse JSON format), Q-tables, transition samples of continuous systems, logs
//! of transitions of finite MDPs, and TOML configuration files.
//!
//! [`read_mdp`] picks the reader from the file extension. Every error names the file and what
//! is wrong with it (a missing array, a wrong shape, a row whose probabilities do not sum to 1).
//! Every writer writes atomically ([`write_atomically`]): a file is either complete or absent.
//!
//! | file | holds |
//! |---|---|
//! | `json.rs` | finite MDPs in the sparse JSON format |
//! | `npz.rs` | finite MDPs in `.npz` files of the MDPToolbox layout |
//! | `q_table.rs` | Q-tables and their greedy policies (JSON or `.npz`) |
//! | `samples.rs` | transition samples of continuous-state systems (CSV or `.npz`) |
//! | `transitions/` | logs of transitions of finite MDPs (CSV or `.npz`) |
//! | `toml.rs` | TOML configuration files |
//! | `npz_arrays.rs` | the `.npz` archive reading and writing that the formats above share |
//! | `npy_header.rs` | the header of each array, checked before the array is read |
//! | `mod.rs` | choosing the MDP format by extension, and atomic writing |

mod json;
mod npy_header;
mod npz;
mod npz_arrays;
mod q_table;
mod samples;
mod toml;
mod transitions;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

pub use json::{parse_json, read_json, to_json, write_json};
pub use npz::{MAX_DENSE_STATES, SINGLE_PRECISION_TOLERANCE, read_npz, read_npz_from, write_npz};
pub use q_table::{read_q_table, write_q_table};
pub use samples::{read_samples, write_samples};
pub use toml::{MAX_CONFIGURATION_BYTES, parse_toml, read_text, read_toml};
pub use transitions::{read_transitions, write_transitions_csv};

use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;

/// Whether `path` names a file format that [`read_mdp`] reads (`.npz` or `.json`).
pub fn is_mdp_file(path: &str) -> bool {
    let lower = path.to_ascii_lowercase();
    lower.ends_with(".npz") || lower.ends_with(".json")
}

/// Reads a finite MDP from a `.npz` or `.json` file; `gamma` overrides the file's discount.
pub fn read_mdp(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    let path = path.as_ref();
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".npz") {
        read_npz(path, gamma)
    } else if lower.ends_with(".json") {
        read_json(path, gamma)
    } else {
        Err(Error::Format(format!(
            "{}: unknown file type (expected .npz or .json)",
            path.display()
        )))
    }
}

/// Writes a finite MDP to a `.npz` or `.json` file (by extension), refusing to overwrite an
/// existing file.
pub fn write_mdp(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    if path.exists() {
        return Err(exists_error(path));
    }
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".npz") {
        write_new_atomically(path, &npz::npz_bytes(mdp, path)?)
    } else if lower.ends_with(".json") {
        write_atomically_with(path, true, |out| json::write_json_to(mdp, out))
    } else {
        Err(Error::Format(format!(
            "{}: unknown file type (expected .npz or .json)",
            path.display()
        )))
    }
}

/// Checks, before any work, that a new file can be written at `path`: it does not exist, its
/// directory exists and a file can be created in it (a probe file is created there and removed
/// at once). The error names the path and the reason.
///
/// ```
/// let dir = std::env::temp_dir();
/// assert!(rlcontrol::files::check_new_file(&dir.join("no-such-dir/out.json")).is_err());
/// ```
pub fn check_new_file(path: &Path) -> Result<()> {
    check_output(path, false)
}

/// Checks, before any work, that `path` can be written: without `overwrite` as
/// [`check_new_file`] does; with it, an existing file is allowed (a directory is not), and its
/// directory must exist and take a new file.
pub fn check_output(path: &Path, overwrite: bool) -> Result<()> {
    if path.is_dir() {
        return Err(Error::io_message(
            "write",
            path,
            std::io::ErrorKind::InvalidInput,
            "it is a directory",
        ));
    }
    if !overwrite && path.exists() {
        return Err(exists_error(path));
    }
    let directory = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !directory.is_dir() {
        return Err(Error::io_message(
            "write",
            path,
            std::io::ErrorKind::NotFound,
            format!("the directory {} does not exist", directory.display()),
        ));
    }
    let probe = write_temporary(path, |_| Ok(()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Runs `write`, a writer of this module that refuses existing files ([`write_mdp`],
/// [`write_q_table`], [`write_samples`] …), so that with `overwrite` an existing `path` is
/// replaced atomically: the new file is written beside it under a temporary name with the same
/// extension (`.<name>.replace-<process id>-<count>.<extension>`), then renamed over it. On
/// failure the temporary file is removed and `path` is left as it was.
///
/// ```
/// use rlcontrol::files::{read_q_table, write_q_table, write_replacing};
/// use rlcontrol::tabular::QTable;
///
/// let path = std::env::temp_dir().join(format!("rlcontrol-replace-{}.json", std::process::id()));
/// write_q_table(&QTable::from_values(1, 2, vec![1.0, 2.0])?, &path)?;
/// let newer = QTable::from_values(1, 2, vec![3.0, 4.0])?;
/// assert!(write_replacing(&path, false, |p| write_q_table(&newer, p)).is_err());
/// write_replacing(&path, true, |p| write_q_table(&newer, p))?;
/// assert_eq!(read_q_table(&path)?.values(), newer.values());
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_replacing(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    if !overwrite || !path.exists() {
        return write(path);
    }
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let Some(name) = name else {
        return Err(Error::io_message(
            "write",
            path,
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        ));
    };
    let extension = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let temporary = path.with_file_name(format!(
        ".{name}.replace-{}-{}{extension}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ));
    let placed = write(&temporary)
        .and_then(|()| std::fs::rename(&temporary, path).map_err(|e| Error::io("write", path, e)));
    if placed.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    placed
}

/// Writes `contents` to `path` atomically: into a temporary file in the same directory
/// (`.<name>.tmp-<process id>-<count>`), then renamed over `path`, so that readers see the old
/// file or the new one, never a part of one, and an interrupted write never destroys an earlier
/// complete file. An existing file is replaced; on failure the temporary file is removed and
/// `path` is left as it was.
pub fn write_atomically(path: impl AsRef<Path>, contents: &[u8]) -> Result<()> {
    write_atomically_with(path.as_ref(), false, |out| out.write_all(contents))
}

/// Writes `contents` to `path` atomically as [`write_atomically`] does, but refuses to replace
/// an existing file, even one created while `contents` was being written.
fn write_new_atomically(path: &Path, contents: &[u8]) -> Result<()> {
    write_atomically_with(path, true, |out| out.write_all(contents))
}

/// Writes what `write` puts out to `path` atomically, streamed through a buffer into the
/// temporary file (so a large file is never held in memory whole); with `new`, refuses to
/// replace an existing file, even one created meanwhile.
pub(crate) fn write_atomically_with(
    path: &Path,
    new: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    if new && path.exists() {
        return Err(exists_error(path));
    }
    let temporary = write_temporary(path, write)?;
    if !new {
        return std::fs::rename(&temporary, path).map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            Error::io("write", path, e)
        });
    }
    // A hard link puts the complete file in place and fails if `path` exists meanwhile.
    let placed = match std::fs::hard_link(&temporary, path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(exists_error(path)),
        // File systems without hard links: rename, after looking again.
        Err(_) if path.exists() => Err(exists_error(path)),
        Err(_) => std::fs::rename(&temporary, path).map_err(|e| Error::io("write", path, e)),
    };
    // After the link the temporary name is removed; after a rename it is already gone.
    let _ = std::fs::remove_file(&temporary);
    placed
}

/// The error of a writer that does not overwrite `path`, which exists.
fn exists_error(path: &Path) -> Error {
    Error::io_message(
        "write",
        path,
        std::io::ErrorKind::AlreadyExists,
        "the file exists (it is not overwritten)",
    )
}

/// Writes what `write` puts out into a new temporary file next to `path` and flushes it to
/// the disk; returns its name. On failure nothing is left behind and the error names `path`.
fn write_temporary(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<PathBuf> {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let name = path.file_name().ok_or_else(|| {
        Error::io_message(
            "write",
            path,
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        )
    })?;
    let temporary = path.with_file_name(format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ));
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temporary)
        .and_then(|file| {
            let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
            write(&mut out)?;
            out.into_inner().map_err(|e| e.into_error())?.sync_all()
        });
    match written {
        Ok(()) => Ok(temporary),
        Err(e) => {
            // The file may not exist (creating it failed); there is nothing else to do.
            let _ = std::fs::remove_file(&temporary);
            Err(Error::io("write", path, e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names of the files in `dir`.
    fn listing(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn atomic_writes_replace_or_refuse_and_leave_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("rlcontrol-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        write_atomically(&path, b"one").unwrap();
        write_atomically(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let message = write_new_atomically(&path, b"three")
            .unwrap_err()
            .to_string();
        assert!(message.contains("not overwritten"), "{message}");
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        write_new_atomically(&dir.join("new.txt"), b"four").unwrap();
        assert_eq!(std::fs::read(dir.join("new.txt")).unwrap(), b"four");
        assert_eq!(listing(&dir), ["new.txt", "out.txt"]);
        // A directory that does not exist: the error names the file, nothing is created.
        let absent = dir.join("absent").join("out.txt");
        let message = write_atomically(&absent, b"five").unwrap_err().to_string();
        assert!(
            message.starts_with(&format!("cannot write {}", absent.display())),
            "{message}"
        );
        assert_eq!(listing(&dir), ["new.txt", "out.txt"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
