//! A compared result ([`Check`]), what it is compared with ([`Source`]), its outcome
//! ([`Verdict`]) and the counts of a list of checks ([`Summary`]).
//!
//! Every check names its source: a place in the lecture notes (`Ex. 5.1`, `Table 3.1`,
//! `Alg. 3.6`, `§8.2`), the book the notes follow, a paper, another toolbox, or the toolbox's
//! own threshold — a criterion the literature does not give (a margin, an equivalence, a
//! sanity bound). The summary counts them apart: exact checks, comparisons with the
//! literature (by source) and the toolbox's own thresholds.

use std::fmt;

use serde::Serialize;

use super::distribution::Distribution;

/// What a check compares with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Source {
    /// The lecture notes, at places separated by `, `: `Ex. N.M`, `Fig. N.M`, `Table N.M`,
    /// `Alg. N.M`, `Eq. (N.M)` or `§N.M` (see [`super::notes::citations`]).
    Notes {
        /// The places, e.g. `Ex. 3.1, Table 3.1`.
        at: &'static str,
    },
    /// The book the notes follow (Buşoniu, Babuška, De Schutter & Ernst 2010).
    Book {
        /// The place in the book.
        at: &'static str,
    },
    /// A paper.
    Paper {
        /// Its citation (authors, year).
        citation: &'static str,
    },
    /// Another toolbox's published results (e.g. MDPToolbox's documented examples).
    Software {
        /// The toolbox.
        name: &'static str,
    },
    /// The toolbox's own threshold: a criterion the literature does not give.
    Toolbox,
}

impl Source {
    /// The lecture notes at `at` (`Ex. 5.1, Fig. 5.1`).
    pub const fn notes(at: &'static str) -> Self {
        Source::Notes { at }
    }

    /// Whether the source is the literature (the notes, the book, a paper or another
    /// toolbox), not the toolbox's own threshold.
    pub fn is_literature(&self) -> bool {
        !matches!(self, Source::Toolbox)
    }

    /// The kind, as in JSON: `notes`, `book`, `paper`, `software` or `toolbox`.
    pub fn kind(&self) -> &'static str {
        match self {
            Source::Notes { .. } => "notes",
            Source::Book { .. } => "book",
            Source::Paper { .. } => "paper",
            Source::Software { .. } => "software",
            Source::Toolbox => "toolbox",
        }
    }
}

impl fmt::Display for Source {
    /// `notes Ex. 5.1`, `book §3.4`, `paper Ernst et al. 2005`, `MDPToolbox`, `own threshold`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Notes { at } => write!(f, "notes {at}"),
            Source::Book { at } => write!(f, "book {at}"),
            Source::Paper { citation } => write!(f, "paper {citation}"),
            Source::Software { name } => f.write_str(name),
            Source::Toolbox => f.write_str("own threshold"),
        }
    }
}

/// One compared result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The group of results it belongs to, with its chapter (`§3 Q-iteration`).
    pub section: &'static str,
    /// What it is compared with.
    pub source: Source,
    /// What is compared.
    pub name: String,
    /// What this toolbox computes.
    pub computed: String,
    /// What the source reports or requires (`reference` in JSON output, as before).
    #[serde(rename = "reference")]
    pub literature: String,
    /// An exact reference (a mismatch is an error) or a statistical figure (a stochastic
    /// experiment whose exact outcome depends on the random numbers).
    pub exact: bool,
    /// Whether the computed result agrees with the source (for a distribution: whether the
    /// literature's value is typical of it, [`Distribution::typical`]).
    pub pass: bool,
    /// For a statistical figure located in the toolbox's distribution of replications: that
    /// distribution and the literature's value's percentile in it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distribution: Option<Distribution>,
}

impl Check {
    /// An exact check that passes when `computed == literature` as text.
    pub fn equal(
        section: &'static str,
        source: Source,
        name: impl Into<String>,
        computed: impl Into<String>,
        literature: impl Into<String>,
    ) -> Self {
        let (computed, literature) = (computed.into(), literature.into());
        let pass = computed == literature;
        Check::new(section, source, name, computed, literature, pass)
    }

    /// An exact check with its own verdict.
    pub fn new(
        section: &'static str,
        source: Source,
        name: impl Into<String>,
        computed: impl Into<String>,
        literature: impl Into<String>,
        pass: bool,
    ) -> Self {
        Check {
            section,
            source,
            name: name.into(),
            computed: computed.into(),
            literature: literature.into(),
            exact: true,
            pass,
            distribution: None,
        }
    }

    /// A statistical claim judged on the toolbox's run: `holds` says whether the computed
    /// result satisfies it (a qualitative claim of the literature, or the toolbox's own
    /// threshold when `source` is [`Source::Toolbox`]).
    pub fn claim(
        section: &'static str,
        source: Source,
        name: impl Into<String>,
        computed: impl Into<String>,
        literature: impl Into<String>,
        holds: bool,
    ) -> Self {
        Check {
            exact: false,
            ..Check::new(section, source, name, computed, literature, holds)
        }
    }

    /// The literature's value located in the toolbox's distribution of `distribution`'s
    /// replications; it passes when the value is typical ([`Distribution::typical`]). The
    /// computed text starts with the distribution's description.
    pub fn distribution(
        section: &'static str,
        source: Source,
        name: impl Into<String>,
        computed: impl Into<String>,
        literature: impl Into<String>,
        distribution: Distribution,
    ) -> Self {
        let computed: String = computed.into();
        let described = match computed.is_empty() {
            true => distribution.describe(),
            false => format!("{}; {computed}", distribution.describe()),
        };
        Check {
            pass: distribution.typical(),
            distribution: Some(distribution),
            ..Check::claim(section, source, name, described, literature, false)
        }
    }

    /// The outcome (see [`Verdict`]).
    pub fn verdict(&self) -> Verdict {
        match (self.exact, self.source.is_literature(), &self.distribution) {
            (true, _, _) if self.pass => Verdict::Pass,
            (true, _, _) => Verdict::Fail,
            (false, false, _) if self.pass => Verdict::Meets,
            (false, false, _) => Verdict::Misses,
            (false, true, Some(_)) if self.pass => Verdict::Typical,
            (false, true, Some(_)) => Verdict::Atypical,
            (false, true, None) if self.pass => Verdict::Agrees,
            (false, true, None) => Verdict::Differs,
        }
    }
}

/// The outcome of a [`Check`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// An exact reference, reproduced.
    Pass,
    /// An exact reference, not reproduced: an error.
    Fail,
    /// The literature's value lies inside the central 95% of the toolbox's distribution
    /// (neither tail beyond it holds less than 2.5% of the replications).
    Typical,
    /// The literature's value lies in a 2.5% tail of the toolbox's distribution, or beyond.
    Atypical,
    /// A qualitative claim of the literature holds in the toolbox's run.
    Agrees,
    /// A qualitative claim of the literature does not hold in the toolbox's run.
    Differs,
    /// A statistical result meets the toolbox's own threshold.
    Meets,
    /// A statistical result misses the toolbox's own threshold.
    Misses,
}

impl Verdict {
    /// As printed in the table: `pass`, `FAIL`, `typical`, `ATYPICAL`, `agrees`, `differs`,
    /// `meets` or `misses`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Typical => "typical",
            Verdict::Atypical => "ATYPICAL",
            Verdict::Agrees => "agrees",
            Verdict::Differs => "differs",
            Verdict::Meets => "meets",
            Verdict::Misses => "misses",
        }
    }

    /// Whether the check agrees with its source (pass, typical, agrees, meets).
    pub fn agrees(self) -> bool {
        matches!(
            self,
            Verdict::Pass | Verdict::Typical | Verdict::Agrees | Verdict::Meets
        )
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Checks and how many of them agree with their source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Tally {
    /// Checks.
    pub checks: usize,
    /// Checks that agree (pass, typical, agree or meet).
    pub agreeing: usize,
}

impl Tally {
    fn add(&mut self, agrees: bool) {
        self.checks += 1;
        self.agreeing += usize::from(agrees);
    }
}

/// Tallies by [`Source`] kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct BySource {
    /// The lecture notes.
    pub notes: Tally,
    /// The book.
    pub book: Tally,
    /// Papers.
    pub papers: Tally,
    /// Other toolboxes.
    pub software: Tally,
    /// The toolbox's own thresholds.
    pub toolbox: Tally,
}

impl BySource {
    fn tally(&mut self, source: &Source) -> &mut Tally {
        match source {
            Source::Notes { .. } => &mut self.notes,
            Source::Book { .. } => &mut self.book,
            Source::Paper { .. } => &mut self.papers,
            Source::Software { .. } => &mut self.software,
            Source::Toolbox => &mut self.toolbox,
        }
    }

    /// The non-empty tallies with their names: `notes 33/33, MDPToolbox 2/2, own 14/14`.
    pub fn describe(&self) -> String {
        [
            ("notes", self.notes),
            ("book", self.book),
            ("papers", self.papers),
            ("other toolboxes", self.software),
            ("own", self.toolbox),
        ]
        .iter()
        .filter(|(_, t)| t.checks > 0)
        .map(|(name, t)| format!("{name} {}/{}", t.agreeing, t.checks))
        .collect::<Vec<_>>()
        .join(", ")
    }
}

/// The counts of a list of checks: exact checks, comparisons with the literature (by source;
/// those located in a distribution apart) and the toolbox's own statistical thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Summary {
    /// Exact checks.
    pub exact: usize,
    /// Exact checks that pass.
    pub passed: usize,
    /// Exact checks by source.
    pub exact_by_source: BySource,
    /// Statistical comparisons with the literature (any source but the toolbox).
    pub literature: Tally,
    /// Of those, the ones located in a distribution of replications (agreeing: typical).
    pub distributions: Tally,
    /// Statistical checks by source (the literature's and the toolbox's own thresholds).
    pub statistical_by_source: BySource,
    /// Statistical checks against the toolbox's own thresholds.
    pub own: Tally,
    /// Every statistical check (the literature's and the toolbox's own).
    pub statistical: usize,
    /// Statistical checks that agree with their source.
    pub matching: usize,
}

impl Summary {
    /// Counts `checks`.
    pub fn of(checks: &[Check]) -> Self {
        let mut s = Summary::default();
        for c in checks {
            let agrees = c.verdict().agrees();
            if c.exact {
                s.exact += 1;
                s.passed += usize::from(agrees);
                s.exact_by_source.tally(&c.source).add(agrees);
                continue;
            }
            s.statistical += 1;
            s.matching += usize::from(agrees);
            s.statistical_by_source.tally(&c.source).add(agrees);
            if !c.source.is_literature() {
                s.own.add(agrees);
                continue;
            }
            s.literature.add(agrees);
            if c.distribution.is_some() {
                s.distributions.add(agrees);
            }
        }
        s
    }

    /// Exact checks that fail.
    pub fn failed(&self) -> usize {
        self.exact - self.passed
    }

    /// Statistical checks that do not agree with their source.
    pub fn differing(&self) -> usize {
        self.statistical - self.matching
    }

    /// Whether every exact check passes (what decides the exit status of `reproduce`).
    pub fn all_exact_pass(&self) -> bool {
        self.passed == self.exact
    }

    /// The three summary lines: `exact checks 51/51 pass (notes 33/33, own 18/18)`,
    /// `comparisons with the literature: 5/11 typical (notes 5/11; 3/8 distributions)`,
    /// `own thresholds: 20/36 met`.
    pub fn lines(&self) -> [String; 3] {
        let literature = self.statistical_by_source;
        let literature = BySource {
            toolbox: Tally::default(),
            ..literature
        };
        [
            format!(
                "exact checks {}/{} pass ({})",
                self.passed,
                self.exact,
                self.exact_by_source.describe()
            ),
            format!(
                "comparisons with the literature {}/{} typical ({}; in distributions {}/{})",
                self.literature.agreeing,
                self.literature.checks,
                if literature.describe().is_empty() {
                    "none".to_string()
                } else {
                    literature.describe()
                },
                self.distributions.agreeing,
                self.distributions.checks
            ),
            format!(
                "own thresholds {}/{} met",
                self.own.agreeing, self.own.checks
            ),
        ]
    }
}
