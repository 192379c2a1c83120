//! Running the `wobble` binary from the CLI tests (each test file uses a
//! part of it).
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// Runs `wobble ARGS`.
pub fn wobble(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wobble"))
        .args(args)
        .output()
        .expect("runs")
}

/// Runs `wobble ARGS`, which must succeed; its standard output.
pub fn ok(args: &[&str]) -> String {
    let out = wobble(args);
    assert!(
        out.status.success(),
        "wobble {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `wobble ARGS`, which must fail with `needle` in its error output.
pub fn refused(args: &[&str], needle: &str) {
    let out = wobble(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "wobble {args:?} succeeded");
    assert!(stderr.contains(needle), "wobble {args:?}: {stderr}");
}

/// A JSON file.
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("reads")).expect("json")
}
