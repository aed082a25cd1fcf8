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
    println!("Systems (give parameters as name:key=value,...):\n");
    for s in SYSTEMS {
        println!("  {} ({}): {}", s.name, kind_name(s.kind), s.summary);
        for p in s.parameters {
            println!("      {:<11} = {:<10} {}", p.name, p.default, p.description);
        }
    }
    println!("\nAlgorithms (the command that runs them; settings with their defaults, as in");
    println!("experiment files):\n");
    for a in &algorithms {
        println!("  {} ({}): {}", a.name, a.command, a.summary);
        if let Value::Object(settings) = &a.settings {
            for (key, value) in settings {
                let note = if a.required.contains(&key.as_str()) {
                    "   (required)"
                } else {
                    ""
                };
                let shown = if value.is_null() {
                    "(not set)".to_string()
                } else {
                    toml_inline(value)
                };
                println!("      {key} = {shown}{note}");
            }
        }
    }
    println!("\nFiles: `solve` also reads .npz (MDPToolbox P, R) and .json sparse models.");
    Ok(ExitCode::SUCCESS)
}
