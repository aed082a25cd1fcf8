//! `rlcontrol reproduce`: every reference result, computed and compared with the literature.
//!
//! Each section module returns a list of [`Check`]s; this module runs them, prints a table
//! (or JSON) and exits non-zero when any check fails.

mod approximation;
mod classical_rl;
mod exact_dp;
mod online;

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use serde::Serialize;

use crate::format::Table;

/// Options of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Run only the sections whose name starts with this (e.g. `3` or `§3`).
    #[arg(long)]
    pub section: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One compared result.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// The section of SPEC.md (`§3 Q-iteration`).
    pub section: &'static str,
    /// What is compared.
    pub name: String,
    /// What this toolbox computes.
    pub computed: String,
    /// What the literature reports.
    pub reference: String,
    /// Whether they agree.
    pub pass: bool,
    /// An exact reference (a mismatch is an error) or a statistical figure of the literature
    /// (a stochastic experiment whose exact outcome depends on the random numbers).
    pub exact: bool,
}

impl Check {
    /// A check that passes when `computed == reference` as text.
    pub fn equal(
        section: &'static str,
        name: impl Into<String>,
        computed: String,
        reference: &str,
    ) -> Self {
        Check {
            section,
            name: name.into(),
            pass: computed == reference,
            computed,
            reference: reference.to_string(),
            exact: true,
        }
    }

    /// A check with its own verdict.
    pub fn new(
        section: &'static str,
        name: impl Into<String>,
        computed: String,
        reference: String,
        pass: bool,
    ) -> Self {
        Check {
            section,
            name: name.into(),
            computed,
            reference,
            pass,
            exact: true,
        }
    }

    /// A comparison with a statistical figure of the literature.
    pub fn statistical(
        section: &'static str,
        name: impl Into<String>,
        computed: String,
        reference: String,
        matches: bool,
    ) -> Self {
        Check {
            exact: false,
            ..Check::new(section, name, computed, reference, matches)
        }
    }

    fn verdict(&self) -> &'static str {
        match (self.exact, self.pass) {
            (true, true) => "pass",
            (true, false) => "FAIL",
            (false, true) => "matches",
            (false, false) => "differs",
        }
    }
}

/// A section: its name and the function computing its checks.
type Section = (&'static str, fn() -> Result<Vec<Check>>);

/// Every section, in SPEC order.
const SECTIONS: &[Section] = &[
    ("§1, §3 exact dynamic programming", exact_dp::checks),
    (
        "§4-§6 classical reinforcement learning",
        classical_rl::checks,
    ),
    (
        "§7-§8 function approximation and offline approximate RL",
        approximation::checks,
    ),
    ("§9 online approximate RL", online::checks),
];

pub fn run(args: &ReproduceArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let wanted = |name: &str| match &args.section {
        None => true,
        Some(prefix) => {
            let prefix = prefix.trim_start_matches('§');
            name.trim_start_matches('§').starts_with(prefix)
        }
    };
    let mut checks = Vec::new();
    for (name, section) in SECTIONS.iter().filter(|(name, _)| wanted(name)) {
        checks.extend(section().map_err(|e| e.context(format!("section {name}")))?);
    }
    if checks.is_empty() {
        anyhow::bail!(
            "no section matches --section {}",
            args.section.as_deref().unwrap_or("")
        );
    }
    let exact = checks.iter().filter(|c| c.exact).count();
    let passed = checks.iter().filter(|c| c.exact && c.pass).count();
    let statistical = checks.len() - exact;
    let matching = checks.iter().filter(|c| !c.exact && c.pass).count();
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let out = serde_json::json!({
            "checks": checks,
            "passed": passed,
            "failed": exact - passed,
            "statistical_matching": matching,
            "statistical_differing": statistical - matching,
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let mut table = Table::new(vec![
            "section".into(),
            "check".into(),
            "computed".into(),
            "literature".into(),
            "result".into(),
        ]);
        for c in &checks {
            table.row(vec![
                c.section.to_string(),
                c.name.clone(),
                c.computed.clone(),
                c.reference.clone(),
                c.verdict().into(),
            ]);
        }
        print!("{}", table.render());
        println!("{passed} of {exact} exact checks pass ({seconds:.2} s)");
        if statistical > 0 {
            println!(
                "{matching} of {statistical} statistical comparisons match the literature's figures \
                 (stochastic experiments; they do not change the exit status)"
            );
        }
    }
    Ok(if passed == exact {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
