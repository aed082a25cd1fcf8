//! Running the reference sections of the literature and writing their report page — one
//! implementation behind `rlcontrol reproduce` and the Python package's `rlcontrol.reproduce`.
//!
//! A front end selects sections ([`rlcontrol::reference::select`]), runs each with
//! [`SectionRun::run`] (it can stop between sections, e.g. on Ctrl-C), then writes the page
//! with [`write_report`] and prints [`summary_json`] or a table of [`checks`].
//!
//! ```
//! use rlcontrol::reference::select;
//! use rlcontrol_report::reproduction::{SectionRun, checks, summary_json};
//!
//! let runs = vec![SectionRun::run(select(Some("3"))?[0], false, &mut |_| {})?];
//! let json = summary_json(&runs, 0.5);
//! assert_eq!(json["failed"], 0);
//! assert_eq!(json["checks"].as_array().unwrap().len(), checks(&runs).len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};
use std::time::Instant;

use rlcontrol::reference::{Check, Content, Options, Outcome, Section, Summary};

use crate::Result;
use crate::page::{INDEX, PageSection, write_page};

/// One reference section run: its checks and (when asked for) its figures, and the time it
/// took.
#[derive(Debug, Clone)]
pub struct SectionRun {
    /// The section.
    pub section: &'static Section,
    /// Its checks and figures.
    pub outcome: Outcome,
    /// The seconds it took.
    pub seconds: f64,
}

impl SectionRun {
    /// Runs `section`, regenerating its figures and tables when `figures` is set (a report
    /// page needs them), calling `progress` once per finished check.
    pub fn run(
        section: &'static Section,
        figures: bool,
        progress: &mut dyn FnMut(&Check),
    ) -> rlcontrol::Result<Self> {
        let options = Options {
            figures,
            thorough: false,
        };
        SectionRun::run_with(section, options, progress)
    }

    /// Runs `section` as `options` ask (figures; the slow distributions of `--thorough`),
    /// calling `progress` once per finished check.
    pub fn run_with(
        section: &'static Section,
        options: Options,
        progress: &mut dyn FnMut(&Check),
    ) -> rlcontrol::Result<Self> {
        let begun = Instant::now();
        let outcome = section.run_with(options, progress)?;
        Ok(SectionRun {
            section,
            outcome,
            seconds: begun.elapsed().as_secs_f64(),
        })
    }

    /// The section as the report page shows it.
    pub fn page(&self) -> PageSection<'_> {
        PageSection {
            title: self.section.title(),
            outcome: &self.outcome,
            seconds: self.seconds,
        }
    }
}

/// What [`write_report`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenReport {
    /// The page, `DIR/index.html`.
    pub index: PathBuf,
    /// The figures' SVG files beside it.
    pub figures: Vec<PathBuf>,
    /// The number of tables (drawn in the page itself).
    pub tables: usize,
}

/// Writes the report page of `runs` into `directory` ([`write_page`]: atomically, never
/// replacing a file without `overwrite`).
pub fn write_report(
    directory: &Path,
    runs: &[SectionRun],
    overwrite: bool,
) -> Result<WrittenReport> {
    let page: Vec<PageSection<'_>> = runs.iter().map(SectionRun::page).collect();
    let figures = write_page(directory, &page, overwrite)?;
    let tables = runs
        .iter()
        .flat_map(|r| &r.outcome.figures)
        .filter(|f| matches!(f.content, Content::Table { .. }))
        .count();
    Ok(WrittenReport {
        index: directory.join(INDEX),
        figures,
        tables,
    })
}

/// Every check of `runs`, in order.
pub fn checks(runs: &[SectionRun]) -> Vec<Check> {
    runs.iter()
        .flat_map(|r| r.outcome.checks.iter().cloned())
        .collect()
}

/// A check as JSON: its fields (`reference` for what the source reports) and its `verdict`.
pub fn check_json(check: &Check) -> serde_json::Value {
    let mut json = serde_json::to_value(check).unwrap_or_default();
    json["verdict"] = serde_json::json!(check.verdict().as_str());
    json
}

/// The machine-readable summary (`rlcontrol reproduce --json`): every check ([`check_json`],
/// with its `source` and, for a distribution, its `distribution`), the counts of exact checks passed
/// and failed, of statistical checks agreeing with their source and not, the full
/// [`Summary`] (`summary`: by source, the literature's apart from the toolbox's own
/// thresholds), its three lines (`lines`) and the total seconds.
pub fn summary_json(runs: &[SectionRun], seconds: f64) -> serde_json::Value {
    let checks = checks(runs);
    let summary = Summary::of(&checks);
    let listed: Vec<serde_json::Value> = checks.iter().map(check_json).collect();
    serde_json::json!({
        "checks": listed,
        "passed": summary.passed,
        "failed": summary.failed(),
        "statistical_matching": summary.matching,
        "statistical_differing": summary.differing(),
        "summary": summary,
        "lines": summary.lines(),
        "seconds": seconds,
    })
}
