//! `rlcontrol list`: the built-in systems, and every algorithm with its settings and defaults.

use std::process::ExitCode;

use anyhow::Result;
use rlcontrol::experiment::algorithms;
use rlcontrol::systems::{SYSTEMS, SystemKind};
use serde_json::{Value, json};

/// A JSON value as TOML writes it inline (`{ kind = "constant", value = 0.1 }`); `None`
/// settings (JSON null) are left out by the caller.
fn toml_inline(value: &Value) -> String {
    match value {
        Value::Object(map) => {
            let items: Vec<String> = map
                .iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| format!("{k} = {}", toml_inline(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(toml_inline).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// The lines of setting `key = value` as `list` prints them after `indent`: one inline line
/// while it fits the width, else a table's keys one per line as dotted keys
/// (`alpha.kind = "exponential"`, as TOML reads them too).
fn setting_lines(indent: &str, key: &str, value: &Value, note: &str) -> Vec<String> {
    let inline = format!("{indent}{key} = {}{note}", toml_inline(value));
    match value {
        Value::Object(map) if inline.chars().count() > crate::format::WIDTH => {
            let mut lines = Vec::new();
            for (sub, v) in map.iter().filter(|(_, v)| !v.is_null()) {
                lines.extend(setting_lines(indent, &format!("{key}.{sub}"), v, ""));
            }
            if let Some(first) = lines.first_mut() {
                first.push_str(note);
            }
            lines
        }
        _ => vec![inline],
    }
}

fn kind_name(kind: SystemKind) -> &'static str {
    match kind {
        SystemKind::Finite => "finite",
        SystemKind::Continuous => "continuous",
    }
}

pub fn run(as_json: bool) -> Result<ExitCode> {
    let algorithms = algorithms();
    if as_json {
        let systems: Vec<_> = SYSTEMS
            .iter()
            .map(|s| {
                json!({
                    "name": s.name,
                    "summary": s.summary,
                    "kind": kind_name(s.kind),
                    "parameters": s.parameters.iter().map(|p| json!({
                        "name": p.name, "default": p.default, "description": p.description
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let algorithms: Vec<_> = algorithms
            .iter()
            .map(|a| {
                json!({"name": a.name, "command": a.command, "summary": a.summary, "settings": a.settings, "required": a.required})
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"systems": systems, "algorithms": algorithms}))?
        );
        return Ok(ExitCode::SUCCESS);
    }
    let mut text = String::from("Systems (give parameters as name:key=value,...):\n\n");
    for s in SYSTEMS {
        text.push_str(&format!(
            "  {} ({}): {}\n",
            s.name,
            kind_name(s.kind),
            s.summary
        ));
        for p in s.parameters {
            text.push_str(&format!(
                "      {:<11} = {:<10} {}\n",
                p.name, p.default, p.description
            ));
        }
    }
    text.push_str(
        "\nAlgorithms (the command that runs them; settings with their defaults, as in\n",
    );
    text.push_str("experiment files):\n\n");
    for a in &algorithms {
        text.push_str(&format!("  {} ({}): {}\n", a.name, a.command, a.summary));
        if let Value::Object(settings) = &a.settings {
            for (key, value) in settings {
                let note = if a.required.contains(&key.as_str()) {
                    "   (required)"
                } else {
                    ""
                };
                if value.is_null() {
                    text.push_str(&format!("      {key} = (not set){note}\n"));
                } else {
                    for line in setting_lines("      ", key, value, note) {
                        text.push_str(&line);
                        text.push('\n');
                    }
                }
            }
        }
    }
    text.push_str("\nFiles: `solve` also reads .npz (MDPToolbox P, R) and .json sparse models.\n");
    print!("{}", crate::format::fit_width(&text));
    Ok(ExitCode::SUCCESS)
}
