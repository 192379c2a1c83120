//! No import cycle inside a crate: among the modules that share a parent
//! (the top-level modules of a crate, the files of one module directory),
//! the "uses" relation has no cycle. A cycle means two files that can only
//! be read, changed or tested together, which is one idea split in two.
//!
//! The check reads the sources, not the compiler's view: paths through
//! `crate::`, `super::`, `self::` and a module's own children, with `use`
//! groups and the re-exports (`pub use`) of each module followed to the
//! module that defines the item. Tests (`#[cfg(test)]` to the end of a file)
//! and comments are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type ModulePath = Vec<String>;

/// The module each `.rs` file under `src` is (`a/mod.rs` and `a.rs` are
/// `a`; `lib.rs` and `main.rs` the crate root), binaries under `src/bin`
/// left out: they are crates of their own.
fn module_files(src: &Path) -> BTreeMap<ModulePath, String> {
    fn walk(dir: &Path, src: &Path, out: &mut BTreeMap<ModulePath, String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for path in entries.flatten().map(|e| e.path()) {
            if path.is_dir() {
                if path != src.join("bin") {
                    walk(&path, src, out);
                }
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(src).expect("under src").with_extension("");
            let mut module: ModulePath = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
            if matches!(module.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                module.pop();
            }
            let text = std::fs::read_to_string(&path).expect("readable source");
            out.entry(module).or_default().push_str(&code_only(&text));
        }
    }
    let mut out = BTreeMap::new();
    walk(src, src, &mut out);
    out
}

/// `text` without its tests and comments.
fn code_only(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn skip_space(s: &[u8], mut i: usize) -> usize {
    while i < s.len() && s[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// One path read from `s[i..]` onto `prefix`, `{…}` groups expanded, an
/// `as` alias dropped (the alias names the same item). Returns where the
/// path ends.
fn read_path(s: &[u8], mut i: usize, mut prefix: ModulePath, out: &mut Vec<ModulePath>) -> usize {
    loop {
        i = skip_space(s, i);
        if s.get(i) == Some(&b'{') {
            i += 1;
            loop {
                i = skip_space(s, i);
                match s.get(i) {
                    Some(b'}') => return i + 1,
                    None => return i,
                    _ => {}
                }
                let before = i;
                i = read_path(s, i, prefix.clone(), out);
                i = skip_space(s, i);
                match s.get(i) {
                    Some(b',') => i += 1,
                    Some(b'}') => return i + 1,
                    _ if i == before => return i,
                    _ => {}
                }
            }
        }
        let start = i;
        while i < s.len() && is_ident(s[i]) {
            i += 1;
        }
        if start == i {
            if s.get(i) == Some(&b'*') {
                i += 1;
            }
            out.push(prefix);
            return i;
        }
        prefix.push(String::from_utf8_lossy(&s[start..i]).into_owned());
        let next = skip_space(s, i);
        if s[next..].starts_with(b"::") {
            i = next + 2;
            continue;
        }
        if s[next..].starts_with(b"as ") {
            let mut j = skip_space(s, next + 3);
            while j < s.len() && is_ident(s[j]) {
                j += 1;
            }
            i = j;
        }
        out.push(prefix);
        return i;
    }
}

/// Every path in `code` that starts with an identifier followed by `::`
/// (`crate::x::{a, b}`, `super::y`, `child::f(…)`), with `use` groups
/// expanded; `pub use` paths are also returned apart.
fn paths_in(code: &str) -> (Vec<ModulePath>, Vec<ModulePath>) {
    let s = code.as_bytes();
    let mut all = Vec::new();
    let mut exported = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let starts_word = is_ident(s[i]) && (i == 0 || !is_ident(s[i - 1]));
        let after_colons = i >= 2 && &s[i - 2..i] == b"::";
        if !starts_word || after_colons {
            i += 1;
            continue;
        }
        let mut end = i;
        while end < s.len() && is_ident(s[end]) {
            end += 1;
        }
        let word = &code[i..end];
        if word == "use" {
            let last_word = code[..i].split_whitespace().next_back().unwrap_or("");
            let public = last_word.starts_with("pub");
            let mut paths = Vec::new();
            let stop = read_path(s, end, Vec::new(), &mut paths);
            if public {
                exported.extend(paths.iter().cloned());
            }
            all.extend(paths);
            i = stop.max(end);
            continue;
        }
        if s[skip_space(s, end)..].starts_with(b"::") {
            let stop = read_path(s, i, Vec::new(), &mut all);
            i = stop.max(end);
            continue;
        }
        i = end;
    }
    (all, exported)
}

/// The module paths and the crate's module tree, resolved: where each path
/// written in module `from` points, as an absolute path, or `None` for an
/// external crate, a type's associated item and the like.
fn absolute(from: &[String], path: &[String], modules: &BTreeSet<ModulePath>) -> Option<ModulePath> {
    let first = path.first()?;
    match first.as_str() {
        "crate" => Some(path[1..].to_vec()),
        "self" => Some([from, &path[1..]].concat()),
        "super" => {
            let ups = path.iter().take_while(|s| *s == "super").count();
            let base = from.get(..from.len().checked_sub(ups)?)?;
            Some([base, &path[ups..]].concat())
        }
        _ => {
            let child = [from, &path[..1]].concat();
            modules.contains(&child).then(|| [from, path].concat())
        }
    }
}

/// What an absolute path names, as the module that defines it: the longest
/// prefix that is a module, followed through that module's re-exports.
fn defining_module(
    path: &[String],
    modules: &BTreeSet<ModulePath>,
    reexports: &BTreeMap<(ModulePath, String), ModulePath>,
) -> ModulePath {
    let mut len = path.len();
    while len > 0 && !modules.contains(&path[..len]) {
        len -= 1;
    }
    let mut module = path[..len].to_vec();
    let mut rest = &path[len..];
    for _ in 0..16 {
        let Some(item) = rest.first() else { break };
        let Some(target) = reexports.get(&(module.clone(), item.clone())) else {
            break;
        };
        if *target == module {
            break;
        }
        module = target.clone();
        rest = &rest[1..];
    }
    module
}

/// The cycles of one crate: for each parent module, the cycles among its
/// children, each as the chain of modules with, per step, a file's module
/// that makes it.
fn cycles(src: &Path) -> Vec<String> {
    let files = module_files(src);
    let modules: BTreeSet<ModulePath> = files.keys().cloned().collect();
    let parsed: BTreeMap<&ModulePath, (Vec<ModulePath>, Vec<ModulePath>)> =
        files.iter().map(|(m, code)| (m, paths_in(code))).collect();

    let mut reexports = BTreeMap::new();
    for (module, (_, exported)) in &parsed {
        for path in exported {
            let Some(abs) = absolute(module, path, &modules) else {
                continue;
            };
            let Some(item) = abs.last() else { continue };
            let mut target = abs.clone();
            while !target.is_empty() && !modules.contains(&target) {
                target.pop();
            }
            reexports.insert(((*module).clone(), item.clone()), target);
        }
    }

    // Sibling edges: (parent, from child, to child) → a module whose code makes it.
    let mut edges: BTreeMap<(ModulePath, String, String), (ModulePath, String)> = BTreeMap::new();
    for (module, (paths, _)) in &parsed {
        for path in paths {
            let Some(abs) = absolute(module, path, &modules) else {
                continue;
            };
            let target = defining_module(&abs, &modules, &reexports);
            let common = module.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < module.len() && common < target.len() {
                edges
                    .entry((
                        module[..common].to_vec(),
                        module[common].clone(),
                        target[common].clone(),
                    ))
                    .or_insert_with(|| ((*module).clone(), path.join("::")));
            }
        }
    }

    let mut graphs: BTreeMap<ModulePath, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (parent, from, to) in edges.keys() {
        graphs
            .entry(parent.clone())
            .or_default()
            .entry(from.clone())
            .or_default()
            .insert(to.clone());
    }
    let mut found = Vec::new();
    let mut reported = BTreeSet::new();
    for (parent, graph) in &graphs {
        for start in graph.keys() {
            if let Some(mut chain) = path_back(graph, start) {
                // One report per cycle, whichever member it was found from.
                chain.pop();
                let first = (0..chain.len()).min_by_key(|&i| &chain[i]).unwrap_or(0);
                chain.rotate_left(first);
                chain.push(chain[0].clone());
                if !reported.insert((parent.clone(), chain.clone())) {
                    continue;
                }
                let steps: Vec<String> = chain
                    .windows(2)
                    .map(|w| {
                        let (by, path) = &edges[&(parent.clone(), w[0].clone(), w[1].clone())];
                        format!("{} → {} ({} in {})", w[0], w[1], path, by.join("::"))
                    })
                    .collect();
                found.push(format!(
                    "{}/{}: {}",
                    src.display(),
                    if parent.is_empty() {
                        "crate root".to_string()
                    } else {
                        parent.join("::")
                    },
                    steps.join(", ")
                ));
            }
        }
    }
    found
}

/// A chain `start → … → start` in `graph`, if there is one (breadth first,
/// so the shortest).
fn path_back(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    let mut came_from: BTreeMap<&str, &str> = BTreeMap::new();
    let mut seen = BTreeSet::from([start]);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(node) = queue.pop_front() {
        for next in graph.get(node).into_iter().flatten() {
            if next == start {
                let mut chain = vec![start.to_string()];
                let mut at = node;
                loop {
                    chain.push(at.to_string());
                    if at == start {
                        break;
                    }
                    at = came_from[at];
                }
                chain.reverse();
                return Some(chain);
            }
            if seen.insert(next) {
                came_from.insert(next, node);
                queue.push_back(next);
            }
        }
    }
    None
}

fn source_dirs(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/")
        .flatten()
        .map(|e| e.path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    dirs.push(root.join("xtask/src"));
    dirs.sort();
    dirs
}

#[test]
fn no_crate_has_an_import_cycle_among_sibling_modules() {
    let dirs = source_dirs(&xtask::workspace_root());
    assert!(dirs.len() > 10, "found only {} crates", dirs.len());
    let found: Vec<String> = dirs.iter().flat_map(|d| cycles(d)).collect();
    assert!(found.is_empty(), "import cycles:\n{}", found.join("\n"));
}

/// The check finds a cycle when there is one: through a `use` group, a
/// re-export and `super::`, in a directory module.
#[test]
fn a_cycle_through_groups_reexports_and_super_is_found() {
    let dir = std::env::temp_dir().join(format!("wobble-cycles-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("site")).expect("temp dir");
    let write = |rel: &str, text: &str| std::fs::write(src.join(rel), text).expect("write");
    write("lib.rs", "mod objective;\nmod site;\npub use objective::Objective;\n");
    write("objective.rs", "use crate::{site::refine, x};\npub struct Objective;\n");
    write("site/mod.rs", "mod refine;\nmod solve;\npub use refine::refine;\n");
    write("site/refine.rs", "use super::solve::Solver;\npub fn refine() {}\n");
    write(
        "site/solve.rs",
        "// use super::refine::refine;  (a comment does not count)\npub struct Solver;\nfn f() { super::refine(); }\n#[cfg(test)]\nmod tests { use crate::Objective; }\n",
    );
    let found = cycles(&src);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found.iter().all(|c| c.contains("site: ")), "{found:?}");

    write(
        "site/solve.rs",
        "pub struct Solver;\nfn f() { let _ = crate::Objective; }\n",
    );
    let found = cycles(&src);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found.iter().all(|c| c.contains("crate root: ")), "{found:?}");

    write("site/solve.rs", "pub struct Solver;\n");
    assert!(cycles(&src).is_empty());
    std::fs::remove_dir_all(&dir).ok();
}
