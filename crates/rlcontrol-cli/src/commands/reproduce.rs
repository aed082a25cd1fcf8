//! `rlcontrol reproduce`: every reference result of the literature, computed by the library
//! (`rlcontrol::reference`) and printed beside the literature's value.
//!
//! A line per finished check goes to standard error while the sections run; the table fits
//! 100 columns (long cells wrap); `--json` prints everything as one object. The exit status is
//! non-zero when an exact check fails (statistical figures of stochastic experiments are
//! reported as matches/differs and do not change it).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use rlcontrol::reference::{Check, Summary, select};

use crate::format::WrappedTable;

/// Options of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Run only one section: a chapter of the notes it covers (1, 3, 4, 5, 6, 7, 8 or 9, with or
    /// without §) or the start of its name (exact, classical, function, online).
    #[arg(long)]
    pub section: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ReproduceArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let sections = select(args.section.as_deref())?;
    let mut checks: Vec<Check> = Vec::new();
    for section in &sections {
        let begun = Instant::now();
        eprintln!("{section} ...");
        let found = section
            .run(&mut |c| eprintln!("  {:<7} {}: {}", c.verdict().as_str(), c.section, c.name))
            .with_context(|| format!("section {section}"))?;
        eprintln!(
            "{section}: {} checks in {:.1} s",
            found.len(),
            begun.elapsed().as_secs_f64()
        );
        checks.extend(found);
    }
    let summary = Summary::of(&checks);
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let out = serde_json::json!({
            "checks": checks,
            "passed": summary.passed,
            "failed": summary.failed(),
            "statistical_matching": summary.matching,
            "statistical_differing": summary.differing(),
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let mut table = WrappedTable::new(&[
            ("section", 18),
            ("check", 22),
            ("computed", 22),
            ("literature", 21),
            ("result", 7),
        ]);
        for c in &checks {
            table.row(&[
                c.section,
                &c.name,
                &c.computed,
                &c.literature,
                c.verdict().as_str(),
            ]);
        }
        print!("{}", table.render());
        println!(
            "{} of {} exact checks pass ({seconds:.2} s)",
            summary.passed, summary.exact
        );
        if summary.statistical > 0 {
            println!(
                "{} of {} statistical comparisons match the literature's figures",
                summary.matching, summary.statistical
            );
            println!("(stochastic experiments: they do not change the exit status)");
        }
    }
    Ok(if summary.all_exact_pass() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
