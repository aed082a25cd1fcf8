//! The top-level modules of the front ends form no cycle: in the CLI (`src/`) and in the
//! Python binding (`../rlcontrol-py/src/`, whose crate has no Rust tests of its own: its test
//! harness would link the Python library), the `crate::X` references (code and doc links, unit
//! tests excluded) between top-level modules must form a directed acyclic graph, so that
//! shared pieces sit below the modules that use them. The library's stricter rule (a layer
//! table) is `crates/rlcontrol/tests/integration/layers.rs`; this is its approach without the table.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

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

/// Every top-level module of `src` (a `name.rs` file or a `name/` folder; the crate root and
/// `prelude` excluded) and its files.
fn modules(src: &Path) -> BTreeMap<String, Vec<PathBuf>> {
    let mut out = BTreeMap::new();
    for entry in fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let is_rs = path.extension().is_some_and(|e| e == "rs");
        if !(path.is_dir() || is_rs) {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if matches!(name.as_str(), "lib" | "main" | "prelude") {
            continue;
        }
        let mut files = Vec::new();
        source_files(&path, &mut files);
        if !files.is_empty() {
            out.insert(name, files);
        }
    }
    out
}

/// The top-level modules named by `crate::X` (and `crate::{X, ...}`) in `files`, unit tests
/// (`#[cfg(test)]` and what follows it) excluded.
fn references(files: &[PathBuf], names: &BTreeSet<String>) -> BTreeSet<String> {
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
                let group = &group[..group.find('}').unwrap_or(group.len())];
                for item in group.split(',') {
                    push(item.trim().split("::").next().unwrap_or("").trim());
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

/// The cycles among the top-level modules of `src`: each strongly connected component of
/// more than one module, its modules sorted.
fn cycles(src: &Path) -> Vec<Vec<String>> {
    let modules = modules(src);
    let names: BTreeSet<String> = modules.keys().cloned().collect();
    let edges: BTreeMap<String, BTreeSet<String>> = modules
        .iter()
        .map(|(m, files)| {
            let mut used = references(files, &names);
            used.remove(m);
            (m.clone(), used)
        })
        .collect();
    // Two modules are in one cycle when each reaches the other.
    let reach = |from: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(m) = stack.pop() {
            for next in &edges[&m] {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        names.iter().map(|m| (m, reach(m))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    let mut placed = BTreeSet::new();
    for m in &names {
        if placed.contains(m) {
            continue;
        }
        let component: Vec<String> = names
            .iter()
            .filter(|n| *n == m || (reached[m].contains(*n) && reached[*n].contains(m)))
            .cloned()
            .collect();
        if component.len() > 1 {
            placed.extend(component.iter().cloned());
            out.push(component);
        }
    }
    out
}

fn assert_acyclic(src: &Path) {
    let found = cycles(src);
    assert!(
        found.is_empty(),
        "module cycles in {}:\n{}",
        src.display(),
        found
            .iter()
            .map(|c| c.join(" <-> "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn the_cli_modules_form_no_cycle() {
    assert_acyclic(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
}

#[test]
fn the_binding_modules_form_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rlcontrol-py/src");
    assert!(src.join("lib.rs").exists(), "{}", src.display());
    assert_acyclic(&src);
}

#[test]
fn the_check_sees_a_cycle() {
    let root = std::env::temp_dir().join(format!("rlcontrol-cycles-{}", std::process::id()));
    let src = root.join("src");
    fs::create_dir_all(src.join("b")).unwrap();
    fs::write(src.join("lib.rs"), "mod a;\nmod b;\nmod c;\nmod d;\n").unwrap();
    fs::write(src.join("a.rs"), "use crate::{b::X, d};\n").unwrap();
    fs::write(src.join("b").join("mod.rs"), "mod inner;\n").unwrap();
    fs::write(src.join("b").join("inner.rs"), "//! [`crate::c::Y`]\n").unwrap();
    fs::write(src.join("c.rs"), "fn f() { crate::a::g() }\n").unwrap();
    fs::write(
        src.join("d.rs"),
        "#[cfg(test)]\nmod tests { use crate::a; }\n",
    )
    .unwrap();
    let found = cycles(&src);
    fs::remove_dir_all(&root).unwrap();
    assert_eq!(found, vec![vec!["a".to_string(), "b".into(), "c".into()]]);
}
