//! Result files put in place whole: the files of one result are written into a staging
//! directory inside their output directory (`.rlcontrol-tmp-<process id>-<count>`, on the
//! same file system) and renamed into place only when every one of them is complete, so that
//! earlier results stay untouched until the new ones are.
//!
//! A second Ctrl-C ends the process through [`abandon`], which removes the staging
//! directories (waiting for renames under way, so that a result is never half in place): an
//! interrupted write leaves neither a truncated file nor a temporary one.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use anyhow::{Context, Result};

/// A staging directory that exists now, and the output directory it made (removed with it
/// when it is abandoned while still empty).
struct Staged {
    staging: PathBuf,
    created: Option<PathBuf>,
}

/// The staging directories of the process; held while files are renamed into place.
static STAGED: Mutex<Vec<Staged>> = Mutex::new(Vec::new());

fn staged() -> MutexGuard<'static, Vec<Staged>> {
    STAGED.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes a staging directory; a file created in it meanwhile (by a writer of this process,
/// while it is being removed) is removed on the next attempt.
fn remove(entry: &Staged) {
    for _ in 0..5 {
        if std::fs::remove_dir_all(&entry.staging).is_ok() || !entry.staging.exists() {
            break;
        }
    }
    if let Some(directory) = &entry.created {
        // Only an empty directory is removed: nothing else was put there.
        let _ = std::fs::remove_dir(directory);
    }
}

/// Removes every staging directory of the process, after the renames under way: what a
/// process ending now leaves is earlier results and complete new ones, nothing in between.
/// Returns with the renames stopped (the caller ends the process).
pub fn abandon() {
    let mut list = staged();
    for entry in list.drain(..) {
        remove(&entry);
    }
    // The guard is kept (leaked) so that no rename starts before the process ends.
    std::mem::forget(list);
}

/// The staging directory of one result, removed with what it holds unless
/// [`Staging::commit`] put its files in place.
pub struct Staging {
    directory: PathBuf,
    staging: PathBuf,
}

impl Staging {
    /// A new, empty staging directory in `directory` (created with its parents if needed).
    pub fn new(directory: &Path) -> Result<Staging> {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let created = (!directory.exists()).then(|| directory.to_path_buf());
        std::fs::create_dir_all(directory)
            .with_context(|| format!("cannot create {}", directory.display()))?;
        let staging = directory.join(format!(
            ".rlcontrol-tmp-{}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let mut list = staged();
        std::fs::create_dir(&staging)
            .with_context(|| format!("cannot create {}", staging.display()))?;
        list.push(Staged {
            staging: staging.clone(),
            created,
        });
        Ok(Staging {
            directory: directory.to_path_buf(),
            staging,
        })
    }

    /// Where the files are written before they are put in place.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Renames every file of the staging directory into the output directory (replacing
    /// earlier files of the same names) and removes the staging directory. The writers must
    /// have finished every file: this is called only with a whole result.
    pub fn commit(self) -> Result<()> {
        let mut list = staged();
        let mut names: Vec<_> = std::fs::read_dir(&self.staging)
            .with_context(|| format!("cannot read {}", self.staging.display()))?
            .map(|entry| entry.map(|e| e.file_name()))
            .collect::<std::io::Result<_>>()
            .with_context(|| format!("cannot read {}", self.staging.display()))?;
        names.sort();
        for name in names {
            let target = self.directory.join(&name);
            std::fs::rename(self.staging.join(&name), &target)
                .with_context(|| format!("cannot write {}", target.display()))?;
        }
        list.retain(|entry| entry.staging != self.staging);
        let _ = std::fs::remove_dir(&self.staging);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        let mut list = staged();
        if let Some(k) = list.iter().position(|e| e.staging == self.staging) {
            remove(&list.remove(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("rlcontrol-staging-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn files_are_put_in_place_on_commit_only() {
        let dir = scratch("commit");
        std::fs::write(dir.join("a.csv"), "earlier").unwrap();
        let staging = Staging::new(&dir).unwrap();
        std::fs::write(staging.path().join("a.csv"), "new").unwrap();
        std::fs::write(staging.path().join("b.csv"), "new").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("a.csv")).unwrap(),
            "earlier"
        );
        staging.commit().unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(dir.join("b.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);

        // Dropped without a commit: the earlier files stay, nothing else is left.
        let staging = Staging::new(&dir).unwrap();
        std::fs::write(staging.path().join("a.csv"), "partial").unwrap();
        drop(staging);
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);

        // An output directory made for a result that is dropped is removed with it.
        let fresh = dir.join("fresh").join("out");
        drop(Staging::new(&fresh).unwrap());
        assert!(!fresh.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
