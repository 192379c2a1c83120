//! Files that are never left half-written: written under a temporary name
//! beside the target, flushed, then renamed over it.

use crate::SurveyError;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporaries of one process (threads may write at once).
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A file written under a temporary name beside its target, not yet
/// renamed. Dropping it without [`Staged::commit`] removes the temporary.
#[derive(Debug)]
pub(crate) struct Staged {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staged {
    /// Writes `bytes` to a new temporary file beside `target` and flushes
    /// it to disk. Fails early (creating nothing) when `target` is a
    /// directory, which the rename could not replace.
    pub(crate) fn new(target: &Path, bytes: &[u8]) -> Result<Self, SurveyError> {
        if std::fs::symlink_metadata(target).is_ok_and(|m| m.is_dir()) {
            return Err(SurveyError::io(
                target,
                std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "is a directory, cannot replace it with a file",
                ),
            ));
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let count = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temporary = dir.join(format!(".{name}.tmp-{}-{count}", std::process::id()));
        // `create_new`: never truncate (or later remove) a file this call did
        // not create.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)
            .map_err(|e| SurveyError::io(target, e))?;
        let staged = Self {
            temporary,
            target: target.to_path_buf(),
            committed: false,
        };
        // On an error `staged` is dropped, which removes the temporary.
        file.write_all(bytes)
            .and_then(|()| file.sync_all())
            .map_err(|e| SurveyError::io(target, e))?;
        Ok(staged)
    }

    /// Renames the temporary over the target.
    fn commit(mut self) -> Result<(), SurveyError> {
        std::fs::rename(&self.temporary, &self.target).map_err(|e| SurveyError::io(&self.target, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Renames every staged file in order; on the first failure the remaining
/// temporaries are removed and the error returned.
pub(crate) fn commit_all(staged: Vec<Staged>) -> Result<(), SurveyError> {
    for file in staged {
        file.commit()?;
    }
    Ok(())
}

/// Writes `bytes` to `path` without ever leaving a half-written file: the
/// data go to a temporary file in the same directory, are flushed to disk,
/// then renamed over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SurveyError> {
    Staged::new(path, bytes)?.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("read_dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn a_failed_rename_removes_the_remaining_temporaries() {
        let dir = tempfile::tempdir().expect("tempdir");
        let a = Staged::new(&dir.path().join("a.txt"), b"a").expect("stage a");
        let b = Staged::new(&dir.path().join("b.txt"), b"b").expect("stage b");
        let c = Staged::new(&dir.path().join("c.txt"), b"c").expect("stage c");
        assert_eq!(temporaries(dir.path()).len(), 3);
        // Make the second rename fail: its temporary disappears.
        std::fs::remove_file(&b.temporary).expect("remove");
        let error = commit_all(vec![a, b, c]).expect_err("rename must fail");
        assert!(
            matches!(error, SurveyError::Io { ref path, .. } if path.ends_with("b.txt")),
            "{error}"
        );
        assert!(temporaries(dir.path()).is_empty());
        assert_eq!(std::fs::read(dir.path().join("a.txt")).expect("a"), b"a");
        assert!(!dir.path().join("c.txt").exists());
    }

    #[test]
    fn write_atomically_replaces_and_refuses_directories() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("x.json");
        write_atomically(&path, b"one").expect("first");
        write_atomically(&path, b"two").expect("second");
        assert_eq!(std::fs::read(&path).expect("read"), b"two");
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).expect("mkdir");
        assert!(write_atomically(&sub, b"x").is_err());
        assert!(temporaries(dir.path()).is_empty());
    }
}
