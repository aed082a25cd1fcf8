//! `rlcontrol reproduce`: every reference result of the literature, computed by the library
//! (`rlcontrol::reference`) and printed beside the literature's value.
//!
//! A line per finished check goes to standard error while the sections run; standard output
//! gets a line per section with its failures and statistical comparisons (every check with
//! `--verbose`), within 100 columns (`rlcontrol_report::text`); `--json` prints everything as one object; `--report DIR`
//! also writes the report page (`DIR/index.html` with the regenerated figures as SVGs beside
//! it, `rlcontrol_report::reproduction`), refusing an existing page unless `--overwrite`. The exit
//! status is non-zero when an exact check fails (statistical figures of stochastic
//! experiments — typical/atypical in the toolbox's distribution, claims that agree or differ,
//! the toolbox's own thresholds met or missed — are reported and do not change it).
//! `--thorough` adds the distributions that take minutes (Ex. 8.1, 8.2 over sample sets).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use rlcontrol::reference::{Check, Options, Summary, select};
use rlcontrol_report::page::check_page;
use rlcontrol_report::reproduction::{SectionRun, checks, summary_json, write_report};
use rlcontrol_report::text::{reproduction_text, wrap};

/// Options of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Run only some sections: chapters of the notes they cover (1, 3, 4, 5, 6, 7, 8 or 9, with
    /// or without §) or the start of their names (exact, classical, function, fitted, online,
    /// beyond), separated by commas (`--section 1,4`).
    #[arg(long)]
    pub section: Option<String>,
    /// Print every check (by default: a line per section, its failures and its statistical
    /// comparisons).
    #[arg(long)]
    pub verbose: bool,
    /// Also run the distributions that take minutes: fitted Q-iteration (Ex. 8.1) and LSPI
    /// (Ex. 8.2) replicated over 20 fresh sample sets each (sections 7-8).
    #[arg(long)]
    pub thorough: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the report page into DIR: index.html with every check and the notes' figures
    /// and tables regenerated (SVG files beside it; open it in any browser, no network needed).
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Replace the files of an existing report page in the --report directory.
    #[arg(long, requires = "report")]
    pub overwrite: bool,
}

pub fn run(args: &ReproduceArgs) -> Result<ExitCode> {
    let start = Instant::now();
    let sections = select(args.section.as_deref())?;
    if let (Some(directory), false) = (&args.report, args.overwrite) {
        check_page(directory).context("pass --overwrite to replace the report")?;
    }
    let mut runs: Vec<SectionRun> = Vec::new();
    for &section in &sections {
        eprintln!("{section} ...");
        let mut progress = |c: &Check| eprintln!("{}", progress_line(c));
        let options = Options {
            figures: args.report.is_some(),
            thorough: args.thorough,
        };
        let run = SectionRun::run_with(section, options, &mut progress)
            .with_context(|| format!("section {section}"))?;
        eprintln!(
            "{section}: {} checks in {:.1} s",
            run.outcome.checks.len(),
            run.seconds
        );
        runs.push(run);
    }
    if let Some(directory) = &args.report {
        let written = write_report(directory, &runs, args.overwrite)
            .context("pass --overwrite to replace the report")?;
        eprintln!(
            "report: {} ({} figures, {} tables)",
            written.index.display(),
            written.figures.len(),
            written.tables
        );
    }
    let checks = checks(&runs);
    let summary = Summary::of(&checks);
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let out = summary_json(&runs, seconds);
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print!("{}", reproduction_text(&runs, seconds, args.verbose));
    }
    Ok(if summary.all_exact_pass() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The width of the progress lines, as of the summary.
const WIDTH: usize = 100;

/// A finished check as `reproduce` reports it on standard error: its verdict, then its
/// section and name wrapped to [`WIDTH`] columns under the name.
fn progress_line(check: &Check) -> String {
    let indent = 2 + 8 + 1;
    let lines = wrap(
        &format!("{}: {}", check.section, check.name),
        WIDTH - indent,
    );
    let mut out = format!("  {:<8} {}", check.verdict().as_str(), lines[0]);
    for line in &lines[1..] {
        out.push('\n');
        out.push_str(&" ".repeat(indent));
        out.push_str(line);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rlcontrol::reference::Source;

    #[test]
    fn progress_lines_fit_the_width() {
        let sections = select(Some("4")).unwrap();
        let name = "reading 2 (Alg. 6.3), 10 samples after every step: all-runs-optimal trial, \
                    replay over Q(lambda), a name long enough to need a third line of its own";
        let check = Check::equal(sections[0].name, Source::Toolbox, name, "1", "1");
        let text = progress_line(&check);
        assert!(text.lines().count() >= 2, "{text}");
        assert!(text.lines().all(|l| l.chars().count() <= WIDTH), "{text}");
        assert!(text.starts_with("  pass     "), "{text}");
        let words: Vec<&str> = text.split_whitespace().skip(1).collect();
        assert_eq!(words.join(" "), format!("{}: {name}", sections[0].name));
    }
}
