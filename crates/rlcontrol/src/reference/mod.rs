//! The literature's reference results, recomputed by the library and compared with the
//! published figures.
//!
//! Each [`Section`] of [`SECTIONS`] covers chapters of the lecture notes (exact DP of
//! chapters 1 and 3, classical RL of chapters 4–6, approximation and offline approximate RL of
//! chapters 7–8, online approximate RL of chapter 9) and computes a list of [`Check`]s: what
//! the toolbox computes next to what the literature reports, and whether they agree. A check
//! is *exact* (a table entry, a cost count, a policy: a mismatch is an error) or *statistical*
//! (a figure of a stochastic experiment, which depends on the random numbers of the
//! literature's own runs: a mismatch is reported, not an error). The checks call the library's
//! solvers and experiments — the same ones users run — on the files of `experiments/`.
//!
//! ```
//! use rlcontrol::reference::{Summary, select};
//!
//! let sections = select(Some("3")).unwrap(); // chapters 1 and 3: exact DP
//! let mut finished = 0;
//! let checks = sections[0].run(&mut |_check| finished += 1).unwrap();
//! assert_eq!(finished, checks.len());
//! let summary = Summary::of(&checks);
//! assert!(summary.all_exact_pass() && summary.exact == checks.len());
//! ```

/// `(name, text)` of a file of `experiments/`, built into the library.
macro_rules! experiment_file {
    ($file:literal) => {
        (
            $file,
            include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../experiments/",
                $file
            )),
        )
    };
}

pub mod approximation;
mod benchmarks;
pub mod beyond;
mod check;
pub mod classical_rl;
pub mod distribution;
pub mod exact_dp;
pub mod figures;
pub mod notes;
pub mod notes_figures;
pub mod online;

pub use check::{BySource, Check, Source, Summary, Tally, Verdict};
pub use distribution::Distribution;
pub use figures::{Content, Curve, Figure, MazeArrow, MazePanel, MazePath};

use std::fmt;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::experiment::Experiment;
use crate::numeric::compact as number;
use crate::tabular::QTable;

/// What computes a section's checks (and, when the [`Report`] wants them, its figures): it
/// pushes every check into the report as soon as it is finished.
pub type SectionChecks = fn(&mut Report<'_>) -> Result<()>;

/// Everything a section computed: its checks, in order, and the figures and tables of the
/// literature it regenerated (empty unless asked for).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The checks, in order.
    pub checks: Vec<Check>,
    /// The regenerated figures and tables, in order.
    pub figures: Vec<Figure>,
}

/// A group of reference results: the chapters of the lecture notes it covers, its name and
/// the function computing its checks.
#[derive(Debug, Clone, Copy)]
pub struct Section {
    /// The chapters of the lecture notes it covers, e.g. `[1, 3]`.
    pub numbers: &'static [u32],
    /// Its name, e.g. `exact dynamic programming`.
    pub name: &'static str,
    /// Computes its checks.
    pub checks: SectionChecks,
}

impl Section {
    /// Computes the section's checks, calling `progress` once per finished check.
    pub fn run(&self, progress: &mut dyn FnMut(&Check)) -> Result<Vec<Check>> {
        let mut report = Report::new(progress);
        (self.checks)(&mut report)?;
        Ok(report.finish())
    }

    /// Computes the section's checks and regenerates its figures and tables, calling
    /// `progress` once per finished check.
    pub fn run_with_figures(&self, progress: &mut dyn FnMut(&Check)) -> Result<Outcome> {
        self.run_with(
            Options {
                figures: true,
                thorough: false,
            },
            progress,
        )
    }

    /// Computes the section's checks as `options` ask (figures, the slow distributions),
    /// calling `progress` once per finished check.
    pub fn run_with(&self, options: Options, progress: &mut dyn FnMut(&Check)) -> Result<Outcome> {
        let mut report = Report::new(progress);
        if options.figures {
            report.figures = Some(Vec::new());
        }
        report.thorough = options.thorough;
        (self.checks)(&mut report)?;
        Ok(report.outcome())
    }

    /// The chapters and the name: `§1, §3 exact dynamic programming`, `§4-§6 classical
    /// reinforcement learning` (consecutive chapters as a range, as printed before the
    /// section's checks).
    pub fn title(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut i = 0;
        while i < self.numbers.len() {
            let mut j = i;
            while j + 1 < self.numbers.len() && self.numbers[j + 1] == self.numbers[j] + 1 {
                j += 1;
            }
            parts.push(if j > i {
                format!("§{}-§{}", self.numbers[i], self.numbers[j])
            } else {
                format!("§{}", self.numbers[i])
            });
            i = j + 1;
        }
        if parts.is_empty() {
            return self.name.to_string();
        }
        format!("{} {}", parts.join(", "), self.name)
    }

    /// Whether `spec` names this section: one of its chapter numbers (`3` or `§3`) or a
    /// case-insensitive prefix of its name (`exact`, `Online`).
    pub fn is_named_by(&self, spec: &str) -> bool {
        let spec = spec.trim();
        let number = spec.trim_start_matches('§').trim();
        if let Ok(n) = number.parse::<u32>() {
            return self.numbers.contains(&n);
        }
        !spec.is_empty() && self.name.to_lowercase().starts_with(&spec.to_lowercase())
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.title())
    }
}

/// Every section, in the order of the lecture notes.
pub const SECTIONS: &[Section] = &[
    Section {
        numbers: &[1, 3],
        name: "exact dynamic programming",
        checks: exact_dp::checks,
    },
    Section {
        numbers: &[4, 5, 6],
        name: "classical reinforcement learning",
        checks: classical_rl::checks,
    },
    Section {
        numbers: &[7, 8],
        name: "function approximation and offline approximate RL",
        checks: approximation::checks,
    },
    Section {
        numbers: &[8],
        name: "fitted Q-iteration with LLR over K",
        checks: approximation::k_sweep_checks,
    },
    Section {
        numbers: &[9],
        name: "online approximate RL",
        checks: online::checks,
    },
    Section {
        numbers: &[],
        name: "beyond the notes: the book's benchmarks and methods",
        checks: beyond::checks,
    },
];

/// The sections `spec` names (see [`Section::is_named_by`]; several separated by commas), in
/// the order of [`SECTIONS`]; every section when `spec` is `None`. A spec (or a part of it)
/// that names none is an [`Error::UnknownName`] listing the accepted numbers and names.
///
/// ```
/// use rlcontrol::reference::select;
/// assert_eq!(select(Some("§5")).unwrap()[0].name, "classical reinforcement learning");
/// assert_eq!(select(Some("online")).unwrap()[0].numbers, &[9]);
/// assert_eq!(select(None).unwrap().len(), 6); // and the section beyond the notes
/// assert_eq!(select(Some("8")).unwrap().len(), 2); // chapters 7-8 and the sweep over K
/// assert_eq!(select(Some("4, 1,3")).unwrap().len(), 2); // §1-§3 and §4-§6, in order
/// assert!(select(Some("2")).is_err());
/// assert!(select(Some("1,2")).is_err());
/// ```
pub fn select(spec: Option<&str>) -> Result<Vec<&'static Section>> {
    let Some(spec) = spec else {
        return Ok(SECTIONS.iter().collect());
    };
    let parts: Vec<&str> = spec.split(',').collect();
    let unknown = parts
        .iter()
        .find(|part| !SECTIONS.iter().any(|s| s.is_named_by(part)));
    let chosen: Vec<&'static Section> = SECTIONS
        .iter()
        .filter(|s| parts.iter().any(|part| s.is_named_by(part)))
        .collect();
    if let Some(part) = unknown.filter(|_| parts.len() > 1) {
        return Err(Error::UnknownName {
            kind: "section".into(),
            name: part.trim().to_string(),
            known: known_sections(),
        });
    }
    if chosen.is_empty() {
        return Err(Error::UnknownName {
            kind: "section".into(),
            name: spec.to_string(),
            known: known_sections(),
        });
    }
    Ok(chosen)
}

/// The sections' numbers and names, for errors.
fn known_sections() -> String {
    SECTIONS
        .iter()
        .map(|s| {
            let numbers: Vec<String> = s.numbers.iter().map(u32::to_string).collect();
            let first_word = s.name.split(' ').next().unwrap_or(s.name);
            match numbers.is_empty() {
                true => format!("{first_word} ({})", s.name),
                false => format!("{} or {first_word} ({})", numbers.join(", "), s.name),
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// What a section computes beyond its default checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Regenerate the figures and tables (a report page needs them).
    pub figures: bool,
    /// Also the distributions that take minutes in an optimized build (`reproduce
    /// --thorough`): the fits of Ex. 8.1 and 8.2 replicated over fresh sample sets.
    pub thorough: bool,
}

/// Collects a section's checks, reporting each one to a progress callback as it is finished,
/// and, when asked for, its figures.
pub struct Report<'a> {
    checks: Vec<Check>,
    figures: Option<Vec<Figure>>,
    thorough: bool,
    progress: &'a mut dyn FnMut(&Check),
}

impl<'a> Report<'a> {
    /// A report of checks only.
    pub fn new(progress: &'a mut dyn FnMut(&Check)) -> Self {
        Report {
            checks: Vec::new(),
            figures: None,
            thorough: false,
            progress,
        }
    }

    /// A report of checks and figures.
    pub fn with_figures(progress: &'a mut dyn FnMut(&Check)) -> Self {
        Report {
            figures: Some(Vec::new()),
            ..Report::new(progress)
        }
    }

    /// Records a finished check and reports it.
    pub fn push(&mut self, check: Check) {
        (self.progress)(&check);
        self.checks.push(check);
    }

    /// Whether figures are wanted (sections skip the work of those that are not).
    pub fn wants_figures(&self) -> bool {
        self.figures.is_some()
    }

    /// Whether the slow distributions are wanted ([`Options::thorough`]).
    pub fn thorough(&self) -> bool {
        self.thorough
    }

    /// Records a figure (dropped unless figures are wanted).
    pub fn figure(&mut self, figure: Figure) {
        if let Some(figures) = &mut self.figures {
            figures.push(figure);
        }
    }

    /// The checks so far.
    pub fn checks(&self) -> &[Check] {
        &self.checks
    }

    /// The checks, in order.
    pub fn finish(self) -> Vec<Check> {
        self.checks
    }

    /// The checks and figures, in order.
    pub fn outcome(self) -> Outcome {
        Outcome {
            checks: self.checks,
            figures: self.figures.unwrap_or_default(),
        }
    }
}

/// The experiment of a built-in file of `experiments/` (see `experiment_file!`); errors name
/// the file.
fn experiment((name, text): (&str, &str)) -> Result<Experiment> {
    Experiment::from_toml(text).map_err(|e| e.in_file(format!("experiments/{name}")))
}

/// The error of an experiment file of another kind than a section expects.
fn wrong_kind(name: &str, expected: &str) -> Error {
    Error::Unsupported(format!("experiments/{name} is not {expected}"))
}

/// Numbers separated by spaces.
fn numbers(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| number(*v))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Q-table cell of `state`: `Q(x,u_1);Q(x,u_2);…`.
fn q_cell(q: &QTable, state: usize) -> String {
    q.row_text(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_number_of_every_section_selects_it() {
        for section in SECTIONS {
            for n in section.numbers {
                for spec in [n.to_string(), format!("§{n}"), format!(" § {n} ")] {
                    let chosen = select(Some(&spec)).unwrap();
                    assert!(chosen.iter().any(|s| s.name == section.name), "{spec}");
                    assert!(chosen.iter().all(|s| s.numbers.contains(n)), "{spec}");
                }
            }
        }
        let all: Vec<u32> = SECTIONS
            .iter()
            .flat_map(|s| s.numbers.iter().copied())
            .collect();
        assert_eq!(all, [1, 3, 4, 5, 6, 7, 8, 8, 9]);
        // Chapter 7 alone is the section of chapters 7-8 (what CI runs in a debug build).
        assert_eq!(select(Some("7")).unwrap().len(), 1);
    }

    #[test]
    fn names_and_their_prefixes_select() {
        for section in SECTIONS {
            for spec in [
                section.name.to_string(),
                section.name.to_uppercase(),
                section.name[..3].to_string(),
            ] {
                let chosen = select(Some(&spec)).unwrap();
                assert_eq!(chosen.len(), 1, "{spec}");
                assert_eq!(chosen[0].name, section.name, "{spec}");
            }
        }
        assert_eq!(select(Some("Exact")).unwrap()[0].numbers, &[1, 3]);
        assert_eq!(
            select(Some("function approximation")).unwrap()[0].numbers,
            &[7, 8]
        );
        assert_eq!(select(None).unwrap().len(), SECTIONS.len());
    }

    #[test]
    fn unknown_specs_are_errors_listing_what_is_accepted() {
        for spec in ["2", "x", "§10", "", "exact dynamic programming!"] {
            let err = select(Some(spec)).unwrap_err();
            let Error::UnknownName { kind, name, known } = &err else {
                panic!("{err:?}");
            };
            assert_eq!((kind.as_str(), name.as_str()), ("section", spec));
            for section in SECTIONS {
                assert!(known.contains(section.name), "{known}");
            }
            assert!(known.contains("4, 5, 6"), "{known}");
        }
    }

    #[test]
    fn titles_name_the_chapters() {
        let titles: Vec<String> = SECTIONS.iter().map(Section::title).collect();
        assert_eq!(
            titles,
            [
                "§1, §3 exact dynamic programming",
                "§4-§6 classical reinforcement learning",
                "§7-§8 function approximation and offline approximate RL",
                "§8 fitted Q-iteration with LLR over K",
                "§9 online approximate RL",
                "beyond the notes: the book's benchmarks and methods",
            ]
        );
    }

    #[test]
    fn verdicts_and_summaries() {
        let notes = Source::notes("Ex. 5.1");
        let typical = Distribution::of(&[1.0, 2.0, 3.0], 0, 2.0);
        let atypical = Distribution::of(&[1.0, 2.0, 3.0], 0, 9.0);
        let checks = [
            Check::equal("s", notes, "a", "1", "1"),
            Check::equal("s", Source::Toolbox, "b", "1", "2"),
            Check::distribution("s", notes, "c", "", "about 2", typical),
            Check::distribution("s", notes, "d", "", "about 9", atypical),
            Check::claim("s", notes, "e", "3", "about 3", true),
            Check::claim("s", Source::Toolbox, "f", "9", "below 3", false),
        ];
        let verdicts: Vec<&str> = checks.iter().map(|c| c.verdict().as_str()).collect();
        assert_eq!(
            verdicts,
            ["pass", "FAIL", "typical", "ATYPICAL", "agrees", "misses"]
        );
        let summary = Summary::of(&checks);
        assert_eq!((summary.exact, summary.passed, summary.failed()), (2, 1, 1));
        assert_eq!(
            summary.literature,
            Tally {
                checks: 3,
                agreeing: 2
            }
        );
        assert_eq!(
            summary.distributions,
            Tally {
                checks: 2,
                agreeing: 1
            }
        );
        assert_eq!(
            summary.own,
            Tally {
                checks: 1,
                agreeing: 0
            }
        );
        assert_eq!((summary.statistical, summary.matching), (4, 2));
        assert!(!summary.all_exact_pass());
        assert_eq!(
            summary.lines(),
            [
                "exact checks 1/2 pass (notes 1/1, own 0/1)",
                "comparisons with the literature 2/3 typical (notes 2/3; in distributions 1/2)",
                "own thresholds 0/1 met",
            ]
        );
        let json = serde_json::to_value(&checks[2]).unwrap();
        assert_eq!(json["source"]["kind"], "notes");
        assert_eq!(json["source"]["at"], "Ex. 5.1");
        assert_eq!(json["distribution"]["percentile"], 50.0);
        assert!(
            serde_json::to_value(&checks[0])
                .unwrap()
                .get("distribution")
                .is_none()
        );
    }

    #[test]
    fn numbers_print_like_the_tables() {
        assert_eq!(number(0.625), "0.625");
        assert_eq!(number(5.0), "5");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(26.244000000000014), "26.244");
        assert_eq!(number(1e-9), "1.000e-9");
        assert_eq!(number(-1.5), "-1.5");
    }
}
