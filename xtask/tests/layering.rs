//! Layering is law: each crate may depend only on the wobble crates its row
//! of docs/ARCHITECTURE.md allows (normal dependencies; dev-dependencies may
//! reach higher for tests).

use std::collections::BTreeMap;

fn allowed() -> BTreeMap<&'static str, &'static [&'static str]> {
    BTreeMap::from([
        ("frames", &[][..]),
        ("beam", &["wobble-frames"][..]),
        ("motion", &["wobble-frames"][..]),
        ("survey", &["wobble-frames", "wobble-motion", "wobble-beam"][..]),
        (
            "formats",
            &["wobble-frames", "wobble-motion", "wobble-beam", "wobble-survey"][..],
        ),
        (
            "sim",
            &["wobble-frames", "wobble-beam", "wobble-motion", "wobble-survey"][..],
        ),
        (
            "fitness",
            &["wobble-frames", "wobble-beam", "wobble-motion", "wobble-survey"][..],
        ),
        ("evolve", &[][..]),
        (
            "calibrate",
            &[
                "wobble-frames",
                "wobble-motion",
                "wobble-survey",
                "wobble-fitness",
                "wobble-evolve",
            ][..],
        ),
        ("report", &["wobble-survey", "wobble-fitness", "wobble-motion"][..]),
        (
            "app",
            &[
                "wobble-motion",
                "wobble-survey",
                "wobble-formats",
                "wobble-sim",
                "wobble-fitness",
                "wobble-calibrate",
            ][..],
        ),
    ])
}

/// The wobble crates named in the `[dependencies]` table of a manifest.
fn normal_wobble_deps(manifest: &str) -> Vec<String> {
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if in_deps && t.starts_with("wobble-") {
            if let Some(name) = t.split(['.', ' ', '=']).next() {
                out.push(name.to_string());
            }
        }
    }
    out
}

#[test]
fn lower_crates_never_import_higher_ones() {
    let root = xtask::workspace_root();
    for (dir, allowed) in allowed() {
        let path = root.join("crates").join(dir).join("Cargo.toml");
        let Ok(manifest) = std::fs::read_to_string(&path) else {
            panic!("{} is missing", path.display());
        };
        for dep in normal_wobble_deps(&manifest) {
            assert!(
                allowed.contains(&dep.as_str()),
                "crates/{dir} depends on {dep}, which its layer may not use"
            );
        }
    }
}

#[test]
fn the_engine_knows_nothing_of_sonar() {
    let root = xtask::workspace_root();
    for entry in std::fs::read_dir(root.join("crates/evolve/src")).expect("evolve sources") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("source");
        for word in [
            "wobble_survey",
            "wobble_beam",
            "wobble_frames",
            "wobble_fitness",
            "ping",
            "sonar",
        ] {
            let lower = text.to_lowercase();
            let code: String = lower
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n");
            assert!(!code.contains(word), "{} mentions `{word}`", path.display());
        }
    }
}

#[test]
fn the_application_layer_knows_neither_clap_nor_pyo3() {
    let root = xtask::workspace_root();
    let manifest = std::fs::read_to_string(root.join("crates/app/Cargo.toml")).expect("crates/app/Cargo.toml");
    for line in manifest.lines().map(str::trim) {
        for face in ["clap", "pyo3", "numpy", "anyhow"] {
            assert!(
                !line.starts_with(face),
                "crates/app depends on {face}: the faces' syntax stays in the CLI and the Python module"
            );
        }
    }
}
