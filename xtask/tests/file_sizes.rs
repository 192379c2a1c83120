//! No source file outside tests holds more than one subsystem's worth of
//! code: at most [`MAX_CODE_LINES`] lines before its tests (`#[cfg(test)]`
//! at the start of a line). A file that grows past it has grown a second
//! idea, which wants a module of its own.

use std::path::{Path, PathBuf};

const MAX_CODE_LINES: usize = 800;

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for path in entries.flatten().map(|e| e.path()) {
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Lines of `text` before its tests.
fn code_lines(text: &str) -> usize {
    text.lines().take_while(|l| !l.starts_with("#[cfg(test)]")).count()
}

#[test]
fn no_source_file_is_over_the_size_of_one_idea() {
    let root = xtask::workspace_root();
    let mut files = Vec::new();
    for entry in std::fs::read_dir(root.join("crates")).expect("crates/").flatten() {
        sources(&entry.path().join("src"), &mut files);
    }
    sources(&root.join("xtask/src"), &mut files);
    assert!(files.len() > 100, "found only {} source files", files.len());
    let mut large: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = code_lines(&std::fs::read_to_string(f).expect("readable"));
            (n > MAX_CODE_LINES).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    large.sort();
    assert!(
        large.is_empty(),
        "files over {MAX_CODE_LINES} lines of code (split them into modules):\n{}",
        large.join("\n")
    );
}

#[test]
fn tests_at_the_end_do_not_count() {
    assert_eq!(code_lines("a\nb\n#[cfg(test)]\nmod tests {\n}\n"), 2);
    assert_eq!(code_lines("a\n    #[cfg(test)]\nb\n"), 3);
}
