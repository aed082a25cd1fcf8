//! The library's top-level modules form layers that only point down: a module may refer
//! (`crate::X`, in code or doc links) only to the modules of lower layers and to those its
//! row of [`ALLOWED`] names in its own layer. The table is the architecture; changing it is a
//! design decision, reviewed like one.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// Every top-level module, its layer (0 at the bottom), and the modules of the same layer it
/// may use.
const ALLOWED: &[(&str, u32, &[&str])] = &[
    // Vocabulary: errors, random numbers, numeric helpers, validation, observers, the solver
    // protocol, shared data.
    ("error", 0, &[]),
    ("random", 0, &[]),
    ("numeric", 0, &[]),
    // Sizes against the memory: its errors are the library's.
    ("memory", 0, &["error"]),
    ("validate", 1, &[]),
    ("observe", 1, &[]),
    ("data", 1, &[]),
    ("solver", 2, &[]),
    // The problem side.
    ("mdp", 3, &[]),
    // Parts that solvers are built from, and the problems themselves.
    ("tabular", 4, &[]),
    ("approx", 4, &[]),
    ("explore", 4, &[]),
    ("systems", 4, &[]),
    ("learning", 5, &[]),
    ("eval", 5, &[]),
    ("files", 5, &[]),
    // Solvers.
    ("dp", 6, &[]),
    ("mc", 6, &[]),
    ("td", 6, &[]),
    ("offline", 7, &[]),
    ("online", 8, &[]),
    // Experiments and the literature's reference results.
    ("experiment", 9, &[]),
    ("reference", 10, &[]),
];

fn source_files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        let mut entries: Vec<_> = fs::read_dir(path)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for entry in entries {
            source_files(&entry, out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

/// The top-level modules a module's files refer to, unit tests (`#[cfg(test)]` and what
/// follows it) excluded.
fn references(files: &[PathBuf], names: &BTreeSet<&str>) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for file in files {
        let text = fs::read_to_string(file).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let mut push = |name: &str| {
            if names.contains(name) {
                found.insert(name.to_string());
            }
        };
        for (i, _) in code.match_indices("crate::") {
            let rest = &code[i + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                // `use crate::{a::X, b};`: every path that starts the group's items.
                let group = &group[..group.find('}').unwrap_or(group.len())];
                for item in group.split(',') {
                    let head = item.trim().split("::").next().unwrap_or("");
                    push(head.trim());
                }
            } else {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                push(&name);
            }
        }
    }
    found
}

fn violations(src: &Path) -> Vec<String> {
    let names: BTreeSet<&str> = ALLOWED.iter().map(|(n, _, _)| *n).collect();
    let mut problems = Vec::new();
    for entry in fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if matches!(stem.as_str(), "lib" | "main") {
            continue;
        }
        if !names.contains(stem.as_str()) {
            problems.push(format!("module `{stem}` is not in the layer table"));
        }
    }
    for &(module, layer, same_layer) in ALLOWED {
        let dir = src.join(module);
        let mut files = Vec::new();
        if dir.is_dir() {
            source_files(&dir, &mut files);
        } else {
            files.push(src.join(format!("{module}.rs")));
        }
        if !files.iter().all(|f| f.exists()) {
            problems.push(format!("module `{module}` has no source file"));
            continue;
        }
        for used in references(&files, &names) {
            if used == module {
                continue;
            }
            let (_, used_layer, _) = ALLOWED.iter().find(|(n, _, _)| *n == used).unwrap();
            let allowed = *used_layer < layer || same_layer.contains(&used.as_str());
            if !allowed {
                problems.push(format!(
                    "`{module}` (layer {layer}) uses `{used}` (layer {used_layer})"
                ));
            }
        }
    }
    problems
}

#[test]
fn layers_only_point_down() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let problems = violations(&src);
    assert!(
        problems.is_empty(),
        "layer violations:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_check_sees_an_upward_reference() {
    // A scratch copy of two modules where the bottom one refers to the top one.
    let root = std::env::temp_dir().join(format!("rlcontrol-layers-{}", std::process::id()));
    let src = root.join("src");
    fs::create_dir_all(src.join("dp")).unwrap();
    let real = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for entry in fs::read_dir(&real).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_owned();
        if path.is_dir() {
            fs::create_dir_all(src.join(&name)).unwrap();
            fs::write(src.join(&name).join("mod.rs"), "").unwrap();
        } else {
            fs::write(src.join(&name), "").unwrap();
        }
    }
    fs::write(src.join("error.rs"), "use crate::experiment::Experiment;\n").unwrap();
    fs::write(src.join("dp").join("mod.rs"), "//! [`crate::reference`]\n").unwrap();
    let problems = violations(&src);
    fs::remove_dir_all(&root).unwrap();
    assert!(
        problems
            .iter()
            .any(|p| p.contains("`error` (layer 0) uses `experiment`")),
        "{problems:?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| p.contains("`dp` (layer 6) uses `reference`")),
        "{problems:?}"
    );
}
