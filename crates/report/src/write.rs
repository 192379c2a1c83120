//! Writing files so that a failure leaves nothing half-written: every file
//! goes to a temporary name in the target directory first, then all are
//! renamed into place, with the old versions kept aside until the last
//! rename succeeded (and put back if one fails).

use crate::ReportError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Prefix of every temporary or backup file this crate makes.
pub const TEMP_PREFIX: &str = ".wobble-report-";

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn nonce() -> String {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!("{}-{}-{t}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed))
}

/// One file of a report: its name in the report directory and its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportFile {
    /// File name (no directory part).
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// Writes `bytes` to `path` through a temporary file in the same directory
/// and a rename; the temporary is removed on failure.
pub(crate) fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| ReportError::Input(format!("{} is not a file path", path.display())))?
        .to_string_lossy()
        .into_owned();
    let tmp = dir.join(format!("{TEMP_PREFIX}{}-{name}.tmp", nonce()));
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError::io(&tmp, e));
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError::io(path, e));
    }
    Ok(())
}

type RenameFn<'a> = &'a mut dyn FnMut(&Path, &Path) -> std::io::Result<()>;

/// Writes `files` into `dir` (created if missing) all or nothing, and
/// removes the files named in `stale` (our own names from an earlier
/// report that this one does not write). Files of other names are not
/// touched.
pub(crate) fn commit_files(dir: &Path, files: &[ReportFile], stale: &[&str]) -> Result<(), ReportError> {
    commit_files_with(dir, files, stale, &mut |a, b| std::fs::rename(a, b))
}

pub(crate) fn commit_files_with(
    dir: &Path,
    files: &[ReportFile],
    stale: &[&str],
    rename: RenameFn<'_>,
) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
    let tag = nonce();
    // Phase 1: everything under temporary names.
    let mut temps: Vec<PathBuf> = Vec::with_capacity(files.len());
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for f in files {
        if f.name.contains(['/', '\\']) || f.name.is_empty() {
            cleanup(&temps);
            return Err(ReportError::Input(format!("bad file name `{}`", f.name)));
        }
        let tmp = dir.join(format!("{TEMP_PREFIX}{tag}-{}.tmp", f.name));
        temps.push(tmp.clone());
        if let Err(e) = std::fs::write(&tmp, &f.bytes) {
            cleanup(&temps);
            return Err(ReportError::io(&tmp, e));
        }
    }
    // Phase 2: every target must be a file or absent.
    let targets: Vec<PathBuf> = files.iter().map(|f| dir.join(&f.name)).collect();
    let stale: Vec<PathBuf> = stale
        .iter()
        .filter(|s| !files.iter().any(|f| f.name == **s))
        .map(|s| dir.join(s))
        .filter(|p| p.is_file())
        .collect();
    for t in &targets {
        if let Ok(m) = std::fs::symlink_metadata(t) {
            if !m.is_file() {
                cleanup(&temps);
                return Err(ReportError::io(
                    t,
                    std::io::Error::other("exists and is not a regular file"),
                ));
            }
        }
    }
    // Phase 3: keep the old versions aside.
    let mut backups: Vec<(PathBuf, PathBuf)> = Vec::new();
    let restore = |backups: &[(PathBuf, PathBuf)]| {
        for (original, backup) in backups.iter().rev() {
            let _ = std::fs::rename(backup, original);
        }
    };
    for (k, t) in targets.iter().chain(&stale).enumerate() {
        if !t.is_file() {
            continue;
        }
        let name = t
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let backup = dir.join(format!("{TEMP_PREFIX}{tag}-{k}-{name}.old"));
        if let Err(e) = rename(t, &backup) {
            restore(&backups);
            cleanup(&temps);
            return Err(ReportError::io(t, e));
        }
        backups.push((t.clone(), backup));
    }
    // Phase 4: move the new files in.
    for (k, (tmp, t)) in temps.iter().zip(&targets).enumerate() {
        if let Err(e) = rename(tmp, t) {
            for placed in &targets[..k] {
                let _ = std::fs::remove_file(placed);
            }
            restore(&backups);
            cleanup(&temps);
            return Err(ReportError::io(t, e));
        }
    }
    // Phase 5: drop the old versions.
    for (_, backup) in &backups {
        let _ = std::fs::remove_file(backup);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("wobble-report-unit-{name}-{}", nonce()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn file(name: &str, text: &str) -> ReportFile {
        ReportFile {
            name: name.into(),
            bytes: text.as_bytes().to_vec(),
        }
    }

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(TEMP_PREFIX))
            .collect()
    }

    #[test]
    fn a_failed_rename_rolls_everything_back() {
        let dir = scratch("rollback");
        commit_files(&dir, &[file("a", "old a"), file("b", "old b"), file("c", "old c")], &[]).expect("first");
        let mut calls = 0;
        let mut failing = |a: &Path, b: &Path| {
            calls += 1;
            // 3 backups succeed, then the second install fails.
            if calls == 5 {
                Err(std::io::Error::other("induced"))
            } else {
                std::fs::rename(a, b)
            }
        };
        let new = [file("a", "new a"), file("b", "new b"), file("c", "new c")];
        assert!(commit_files_with(&dir, &new, &[], &mut failing).is_err());
        for n in ["a", "b", "c"] {
            let text = std::fs::read_to_string(dir.join(n)).expect("kept");
            assert_eq!(text, format!("old {n}"));
        }
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        // Stale own files go, foreign ones stay.
        std::fs::write(dir.join("foreign"), "x").expect("write");
        commit_files(&dir, &[file("a", "newer")], &["b", "c"]).expect("commit");
        assert!(!dir.join("b").exists() && !dir.join("c").exists());
        assert!(dir.join("foreign").exists());
        assert!(temporaries(&dir).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
