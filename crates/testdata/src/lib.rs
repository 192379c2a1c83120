//! # wobble-testdata
//!
//! Test support only (a dev-dependency): where the real sonar files of
//! `../shared/data` are, and the one rule for tests that need them. They
//! are read in place, never copied into the repository. Outside CI a test
//! whose file is absent prints a note and passes; under `CI=true` it fails,
//! so CI cannot pass by skipping the real files.
//!
//! May depend on: `std` only.

use std::path::{Path, PathBuf};

/// The shared sample-data folder, beside the workspace.
pub const DATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// Whether the tests run under CI (`CI=true`).
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// Whether `path` is absent: said on stdout so that the test can skip it;
/// under `CI=true` an absent path fails the test instead.
pub fn missing(path: &Path) -> bool {
    if path.exists() {
        return false;
    }
    assert!(
        !in_ci(),
        "{} not found: CI needs the shared sample files",
        path.display()
    );
    println!("note: {} not found; skipping", path.display());
    true
}

/// A sample file by its path inside the data folder
/// (`"all/em2040_0077_20221109_123655_Belgica.all"`), or `None` when it is
/// absent outside CI.
pub fn sample(relative: &str) -> Option<PathBuf> {
    let p = Path::new(DATA_DIR).join(relative);
    (!missing(&p)).then_some(p)
}

/// Every file in every sub-folder of the data folder, sorted (the top level
/// holds only the notes), or `None` when the folder is absent outside CI. A
/// file added to the folder is a file the tests must handle.
pub fn sample_files() -> Option<Vec<PathBuf>> {
    let dir = PathBuf::from(DATA_DIR);
    if missing(&dir) {
        return None;
    }
    let mut out = Vec::new();
    let subs = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for sub in subs.flatten().map(|e| e.path()).filter(|p| p.is_dir()) {
        let files = std::fs::read_dir(&sub).unwrap_or_else(|e| panic!("{}: {e}", sub.display()));
        out.extend(files.flatten().map(|e| e.path()).filter(|p| p.is_file()));
    }
    out.sort();
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_present_path_is_not_missing() {
        assert!(!missing(Path::new(env!("CARGO_MANIFEST_DIR"))));
    }

    #[test]
    fn sample_files_lists_every_sub_folder() {
        let Some(files) = sample_files() else {
            return;
        };
        assert!(
            files
                .iter()
                .all(|f| f.parent().and_then(Path::parent) == Some(Path::new(DATA_DIR)))
        );
        assert!(files.windows(2).all(|w| w[0] < w[1]));
    }
}
