//! Every normal dependency a manifest names is used by that crate's own
//! sources: a dependency that only tests, examples or benches need belongs
//! in `[dev-dependencies]`, and one that nothing uses any more (its code
//! moved to another crate) only costs build time and blurs the layering.

use std::path::{Path, PathBuf};

/// The names in a manifest's `[dependencies]` table, as the code spells
/// them (`wobble-survey` → `wobble_survey`).
fn normal_dependencies(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if !in_deps || line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some(name) = line.split(['.', ' ', '=']).next().filter(|n| !n.is_empty()) {
            out.push(name.replace('-', "_"));
        }
    }
    out
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for path in entries.flatten().map(|e| e.path()) {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The text of `files` and of every file they pull in with
/// `#[path = "…"]` (xtask shares the formats test's comparison that way).
fn sources_with_included(files: &[PathBuf]) -> String {
    let mut pending = files.to_vec();
    let mut seen = Vec::new();
    let mut code = String::new();
    while let Some(file) = pending.pop() {
        if seen.contains(&file) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for rest in text.split("#[path = \"").skip(1) {
            if let (Some(end), Some(dir)) = (rest.find('"'), file.parent()) {
                pending.push(dir.join(&rest[..end]));
            }
        }
        code.push_str(&text);
        code.push('\n');
        seen.push(file);
    }
    code
}

/// Whether `code` names `ident` as a whole word (`serde::`, `use serde`,
/// `serde_json` does not count for `serde`).
fn names(code: &str, ident: &str) -> bool {
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    code.match_indices(ident).any(|(at, _)| {
        let before = code[..at].chars().next_back();
        let after = code[at + ident.len()..].chars().next();
        !before.is_some_and(word) && !after.is_some_and(word)
    })
}

/// The crates of the workspace: every `crates/*` with a manifest, and xtask.
fn crate_dirs(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.push(root.join("xtask"));
    dirs.sort();
    dirs
}

#[test]
fn every_normal_dependency_is_used_by_its_crate() {
    let root = xtask::workspace_root();
    let dirs = crate_dirs(&root);
    assert!(
        dirs.len() > 10,
        "found only {} crates under {}",
        dirs.len(),
        root.display()
    );
    let mut unused = Vec::new();
    for dir in dirs {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).expect("manifest");
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        files.push(dir.join("build.rs"));
        let code = sources_with_included(&files);
        for dep in normal_dependencies(&manifest) {
            if !names(&code, &dep) {
                unused.push(format!("{}: {dep}", dir.display()));
            }
        }
    }
    assert!(
        unused.is_empty(),
        "dependencies no source of their crate uses (move them to [dev-dependencies] or drop them):\n{}",
        unused.join("\n")
    );
}

#[test]
fn a_name_counts_only_as_a_whole_word() {
    assert!(names("use serde::Serialize;", "serde"));
    assert!(!names("use serde_json::Value;", "serde"));
    assert!(!names("my_serde::x", "serde"));
    assert_eq!(
        normal_dependencies(
            "[dependencies]\nwobble-survey.workspace = true\nfaer = { version = \"0.24\" }\n\n[dev-dependencies]\nproptest = \"1\"\n"
        ),
        ["wobble_survey", "faer"]
    );
}
