//! `reproduce`: the literature's reference results from Python, and their report page — the
//! same sections, checks and page as `rlcontrol reproduce` (`rlcontrol_report::reproduction`).
//!
//! Each section runs with the interpreter released. An optional callback sees every finished
//! check; Ctrl-C (or an exception the callback raises) is noticed at the next check and stops
//! the run after the section in progress, before any page is written.

use std::path::PathBuf;

use pyo3::prelude::*;
use rlcontrol::reference::{Check, Options, select};
use rlcontrol_report::page::check_page;
use rlcontrol_report::reproduction::{SectionRun, summary_json, write_report};
use rlcontrol_report::text::reproduction_text;

use crate::errors::{IntoPy, report_error};

/// A check as the callback and the result see it: a JSON object.
fn check_json(check: &Check) -> String {
    rlcontrol_report::reproduction::check_json(check).to_string()
}

/// Runs the reference sections named by `section` (as `rlcontrol reproduce --section`; all
/// when `None`) and, when `report` is a directory, writes the report page there (never
/// replacing an existing page unless `overwrite`). `progress(check_json)` is called after
/// every check; `thorough` adds the distributions that take minutes (`--thorough`). Returns
/// the summary of `rlcontrol reproduce --json` as a JSON string, with
/// `report` (the page's path or null), `figures` (its SVG files) and the CLI's text (`text`,
/// `text_verbose`) added.
#[pyfunction]
#[pyo3(signature = (section=None, report=None, overwrite=false, progress=None, thorough=false))]
pub(crate) fn reproduce(
    py: Python<'_>,
    section: Option<String>,
    report: Option<PathBuf>,
    overwrite: bool,
    progress: Option<Py<PyAny>>,
    thorough: bool,
) -> PyResult<String> {
    let begun = std::time::Instant::now();
    let sections = select(section.as_deref()).py_err(py)?;
    if let (Some(directory), false) = (&report, overwrite) {
        py.detach(|| check_page(directory))
            .map_err(|e| report_error(py, e, "the report page"))?;
    }
    let mut runs = Vec::with_capacity(sections.len());
    for &section in &sections {
        let mut stopped: Option<PyErr> = None;
        let run = py.detach(|| {
            let mut on_check = |check: &Check| {
                if stopped.is_some() {
                    return;
                }
                Python::attach(|py| {
                    let outcome = match &progress {
                        Some(callback) => callback.call1(py, (check_json(check),)).map(|_| ()),
                        None => Ok(()),
                    };
                    if let Err(e) = outcome.and_then(|()| py.check_signals()) {
                        stopped = Some(e);
                    }
                });
            };
            let options = Options {
                figures: report.is_some(),
                thorough,
            };
            SectionRun::run_with(section, options, &mut on_check)
        });
        if let Some(error) = stopped {
            return Err(error);
        }
        runs.push(run.py_err(py)?);
        py.check_signals()?;
    }
    let written = match &report {
        Some(directory) => Some(
            py.detach(|| write_report(directory, &runs, overwrite))
                .map_err(|e| report_error(py, e, "the report page"))?,
        ),
        None => None,
    };
    let seconds = begun.elapsed().as_secs_f64();
    let mut summary = summary_json(&runs, seconds);
    // The text of `rlcontrol reproduce`, short and with every check (`str()`, `text()`).
    summary["text"] = serde_json::json!(reproduction_text(&runs, seconds, false));
    summary["text_verbose"] = serde_json::json!(reproduction_text(&runs, seconds, true));
    summary["report"] = serde_json::json!(written.as_ref().map(|w| w.index.clone()));
    summary["figures"] = serde_json::json!(written.map(|w| w.figures).unwrap_or_default());
    Ok(summary.to_string())
}
