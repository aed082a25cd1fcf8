//! The settings tables of `docs/algorithms.md` are generated from the settings structs (their
//! fields, defaults and doc comments, through `rlcontrol::experiment::settings`): the committed
//! document must be what the generator writes, and every settings struct must have a table.
//!
//! Regenerate with `RLCONTROL_REGENERATE=1 cargo test -p rlcontrol --test integration settings_tables`
//! (`.venv/bin/python python/tools/regenerate.py` also rewrites the Python stubs).

use std::path::PathBuf;

use rlcontrol::experiment::{SettingInfo, algorithms, settings, settings_structs};
use serde_json::Value;

const BEGIN: &str = "<!-- settings ";
const END: &str = "<!-- end settings -->";

fn document() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/algorithms.md")
}

/// A value as written in TOML files (inline tables, `none` for a setting not set).
fn toml(value: &Value) -> String {
    match value {
        Value::Null => "none".into(),
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(toml).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Object(map) => {
            let entries: Vec<String> = map
                .iter()
                .map(|(k, v)| format!("{k} = {}", toml(v)))
                .collect();
            format!("{{ {} }}", entries.join(", "))
        }
        other => other.to_string(),
    }
}

/// Text in a table cell: `|` escaped (also inside code spans, as GitHub reads tables).
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The settings table of one algorithm or settings struct.
fn table(fields: &[SettingInfo]) -> String {
    let mut out = String::from("| setting | type | default | meaning |\n|---|---|---|---|\n");
    for field in fields {
        let default = match (&field.default, field.required) {
            (Value::Null, true) => "required".to_string(),
            (value, true) => format!("required in files (`Default`: `{}`)", toml(value)),
            (Value::Null, false) => "none".to_string(),
            (value, false) => format!("`{}`", toml(value)),
        };
        let mut meaning = field.description.clone();
        for (choice, description) in &field.choices {
            meaning.push_str(&format!(" `\"{choice}\"`: {description}"));
        }
        out.push_str(&format!(
            "| `{}` | `{}` | {} | {} |\n",
            field.name,
            cell(&field.kind),
            cell(&default),
            cell(&meaning)
        ));
    }
    out
}

/// The document with every table between `<!-- settings NAME -->` and `<!-- end settings -->`
/// written anew, and the names it has tables of.
fn regenerate(text: &str) -> Result<(String, Vec<String>), String> {
    let mut out = String::with_capacity(text.len());
    let mut names = Vec::new();
    let mut lines = text.split_inclusive('\n');
    while let Some(line) = lines.next() {
        out.push_str(line);
        let Some(rest) = line.trim_end().strip_prefix(BEGIN) else {
            continue;
        };
        let name = rest
            .strip_suffix("-->")
            .ok_or_else(|| format!("unclosed marker: {line}"))?
            .trim();
        let fields = settings(name).ok_or_else(|| format!("no settings named '{name}'"))?;
        names.push(name.to_string());
        out.push_str(&table(&fields));
        loop {
            match lines.next() {
                Some(l) if l.trim_end() == END => {
                    out.push_str(l);
                    break;
                }
                Some(l) if l.starts_with(BEGIN) => {
                    return Err(format!("'{name}': a table without '{END}'"));
                }
                Some(_) => {}
                None => return Err(format!("'{name}': a table without '{END}'")),
            }
        }
    }
    Ok((out, names))
}

#[test]
fn the_settings_tables_of_docs_algorithms_md_are_generated() {
    let path = document();
    let text = std::fs::read_to_string(&path).unwrap();
    let (generated, _) = regenerate(&text).unwrap();
    if std::env::var_os("RLCONTROL_REGENERATE").is_some() {
        if generated != text {
            std::fs::write(&path, &generated).unwrap();
        }
        return;
    }
    if generated != text {
        let first = text
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| text.lines().count().min(generated.lines().count()));
        panic!(
            "docs/algorithms.md differs from its settings structs from line {}:\n  committed: {}\n  generated: {}\n\
             Regenerate it with: RLCONTROL_REGENERATE=1 cargo test -p rlcontrol --test integration settings_tables",
            first + 1,
            text.lines().nth(first).unwrap_or(""),
            generated.lines().nth(first).unwrap_or("")
        );
    }
}

#[test]
fn every_settings_struct_has_a_table() {
    let text = std::fs::read_to_string(document()).unwrap();
    let (_, names) = regenerate(&text).unwrap();
    let catalog = algorithms();
    let struct_of = |name: &str| {
        catalog
            .iter()
            .find(|a| a.name == name)
            .map(|a| a.struct_name.clone())
            .unwrap_or_else(|| name.to_string())
    };
    let covered: Vec<String> = names.iter().map(|n| struct_of(n)).collect();
    for (name, _) in settings_structs() {
        assert!(
            covered.contains(&name),
            "docs/algorithms.md has no settings table of {name}: add `{BEGIN}NAME -->` and \
             `{END}` (NAME an algorithm of `rlcontrol list` or {name}) and regenerate"
        );
    }
}

#[test]
fn tables_show_defaults_as_in_files_and_choices_with_their_meaning() {
    let fields = settings("q-iteration").unwrap();
    let text = table(&fields);
    assert!(
        text.contains("| `tolerance` | `number` | `1e-9` | `ε_QI` of the stopping rule (≥ 0). |")
    );
    assert!(text.contains(r#"`"residual" \| "distance-to-optimum"`"#));
    let fields = settings("q-learning").unwrap();
    assert!(table(&fields).contains("`{ kind = \"constant\", value = 0.1 }`"));
    let broken = "<!-- settings q-iteration -->\n| old |\n";
    assert!(regenerate(broken).is_err());
    assert!(regenerate("<!-- settings no-such -->\n<!-- end settings -->\n").is_err());
}
