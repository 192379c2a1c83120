//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::PathBuf;

/// The shared sample-data folder (read-only, never copied into the repo).
pub const DATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// Every sample file in the data folder's sub-folders (sorted), or `None` with a printed note when the
/// folder is absent outside CI. Under `CI=true` a missing folder fails the
/// test: CI must not pass by skipping the real files.
pub fn sample_files() -> Option<Vec<PathBuf>> {
    let dir = PathBuf::from(DATA_DIR);
    if !dir.is_dir() {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "{} not found: CI needs the shared sample files",
            dir.display()
        );
        println!("note: {} not found; skipping tests on real files", dir.display());
        return None;
    }
    // Every file in every sub-folder: a file added to the folder is a file
    // the tests must handle (the top level holds only the notes).
    let mut out = Vec::new();
    let subs = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for sub in subs.flatten().map(|e| e.path()).filter(|p| p.is_dir()) {
        let files = std::fs::read_dir(&sub).unwrap_or_else(|e| panic!("{}: {e}", sub.display()));
        out.extend(files.flatten().map(|e| e.path()).filter(|p| p.is_file()));
    }
    out.sort();
    Some(out)
}

/// Whether `path` is absent (said on stdout, so the test can skip it); under
/// `CI=true` an absent path fails the test instead.
pub fn missing(path: &std::path::Path) -> bool {
    if path.exists() {
        return false;
    }
    assert!(
        std::env::var("CI").map_or(true, |v| v != "true"),
        "{} not found: CI needs the shared sample files",
        path.display()
    );
    println!("note: {} not found; skipping", path.display());
    true
}

/// A small seeded PRNG (SplitMix64) so the tests need no extra dependency.
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}
