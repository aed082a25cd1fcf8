//! `rlcontrol list`: the built-in systems and the algorithms.

use std::process::ExitCode;

use anyhow::Result;
use rlcontrol::systems::{SYSTEMS, SystemKind};
use serde_json::json;

/// The algorithms, the command that runs them and a one-line description.
pub const ALGORITHMS: &[(&str, &str, &str)] = &[
    (
        "q-iteration",
        "solve",
        "Q-iteration, deterministic and stochastic (Alg. 3.1/3.2)",
    ),
    (
        "policy-iteration",
        "solve",
        "policy iteration with iterative (Alg. 3.4/3.5) or exact policy evaluation (Alg. 3.3)",
    ),
    (
        "policy-search",
        "solve",
        "exhaustive search over all |U|^|X| policies with K-step returns",
    ),
    (
        "optimistic-planning",
        "plan",
        "online look-ahead tree for deterministic systems (Alg. 3.6)",
    ),
];

pub fn run(as_json: bool) -> Result<ExitCode> {
    if as_json {
        let systems: Vec<_> = SYSTEMS
            .iter()
            .map(|s| {
                json!({
                    "name": s.name,
                    "summary": s.summary,
                    "kind": match s.kind { SystemKind::Finite => "finite", SystemKind::Continuous => "continuous" },
                    "parameters": s.parameters.iter().map(|p| json!({
                        "name": p.name, "default": p.default, "description": p.description
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let algorithms: Vec<_> = ALGORITHMS
            .iter()
            .map(|(name, command, summary)| json!({"name": name, "command": command, "summary": summary}))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"systems": systems, "algorithms": algorithms}))?
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!("Systems (give parameters as name:key=value,...):\n");
    for s in SYSTEMS {
        let kind = match s.kind {
            SystemKind::Finite => "finite",
            SystemKind::Continuous => "continuous",
        };
        println!("  {} ({kind}): {}", s.name, s.summary);
        for p in s.parameters {
            println!("      {:<11} = {:<10} {}", p.name, p.default, p.description);
        }
    }
    println!("\nAlgorithms:\n");
    for (name, command, summary) in ALGORITHMS {
        println!("  {name:<20} ({command}) {summary}");
    }
    println!("\nFiles: `solve` also reads .npz (MDPToolbox P, R) and .json sparse models.");
    Ok(ExitCode::SUCCESS)
}
