//! The text of `rlcontrol reproduce` and of `str()` of the Python package's `Reproduction`,
//! within [`WIDTH`] columns: by default one line per section with its counts and the checks
//! worth reading (every failure and every comparison with the literature), with `verbose` the table
//! of every check. Cells wrap at spaces, never inside a word ([`WrappedTable`]).

use rlcontrol::reference::{Check, Summary, Verdict};

use crate::reproduction::SectionRun;

/// The width the text fits in (columns).
pub const WIDTH: usize = 100;

/// A table whose cells wrap at spaces so that a row fits [`WIDTH`]: each column starts as
/// wide as its longest cell and the widest columns give way first, but never below their
/// longest word (a word is not cut; a table of long words may exceed the width).
#[derive(Debug, Clone, Default)]
pub struct WrappedTable {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    width: usize,
}

impl WrappedTable {
    /// A table with the column names `header`.
    pub fn new(header: &[&str]) -> Self {
        WrappedTable {
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
            width: WIDTH,
        }
    }

    /// The same table fitted to `width` columns instead of [`WIDTH`] (an indented table).
    pub fn within(mut self, width: usize) -> Self {
        self.width = width;
        self
    }

    /// Appends a row (one cell per column).
    pub fn row(&mut self, cells: &[&str]) {
        self.rows
            .push(cells.iter().map(|c| c.to_string()).collect());
    }

    /// The column widths: as wide as the content, the widest shrunk one column at a time
    /// (never below a column's longest word) until the row fits [`WIDTH`].
    fn widths(&self) -> Vec<usize> {
        let columns = self.header.len();
        let cells = || std::iter::once(&self.header).chain(&self.rows);
        let longest = |j: usize, f: &dyn Fn(&str) -> usize| {
            cells()
                .map(|r| r.get(j).map_or(0, |c| f(c)))
                .max()
                .unwrap_or(0)
        };
        let mut widths: Vec<usize> = (0..columns)
            .map(|j| longest(j, &|c| c.chars().count()))
            .collect();
        let minimum: Vec<usize> = (0..columns)
            .map(|j| {
                longest(j, &|c| {
                    c.split(' ').map(|w| w.chars().count()).max().unwrap_or(0)
                })
            })
            .collect();
        let total = |w: &[usize]| w.iter().sum::<usize>() + 2 * w.len().saturating_sub(1);
        while total(&widths) > self.width {
            let Some(j) = (0..columns)
                .filter(|&j| widths[j] > minimum[j])
                .max_by_key(|&j| (widths[j], std::cmp::Reverse(j)))
            else {
                break;
            };
            widths[j] -= 1;
        }
        widths
    }

    /// The aligned text: the header, a rule, then every row, its cells wrapped to their
    /// column.
    pub fn render(&self) -> String {
        let widths = self.widths();
        let mut out = String::new();
        let mut line = |cells: &[String]| {
            let text: Vec<String> = cells
                .iter()
                .zip(&widths)
                .map(|(c, &w)| format!("{c:<w$}"))
                .collect();
            out.push_str(text.join("  ").trim_end());
            out.push('\n');
        };
        line(&self.header);
        line(&widths.iter().map(|&w| "-".repeat(w)).collect::<Vec<_>>());
        for row in &self.rows {
            let wrapped: Vec<Vec<String>> = row
                .iter()
                .zip(&widths)
                .map(|(cell, &w)| wrap(cell, w))
                .collect();
            let height = wrapped.iter().map(Vec::len).max().unwrap_or(1);
            for k in 0..height {
                let cells: Vec<String> = wrapped
                    .iter()
                    .map(|lines| lines.get(k).cloned().unwrap_or_default())
                    .collect();
                line(&cells);
            }
        }
        out
    }
}

/// `text` in lines of at most `width` characters, broken at spaces (a longer word stays whole
/// on its own line).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut current = String::new();
    for word in text.split_whitespace() {
        let needed =
            current.chars().count() + usize::from(!current.is_empty()) + word.chars().count();
        if needed > width && !current.is_empty() {
            lines.push(std::mem::take(&mut current));
        }
        if !current.is_empty() {
            current.push(' ');
        }
        current.push_str(word);
    }
    if !current.is_empty() || lines.is_empty() {
        lines.push(current);
    }
    lines
}

/// The counts of `checks` as one line: `exact 29/29; literature 2/6 typical; own 1/3 met`.
fn counts(checks: &[Check]) -> String {
    let s = Summary::of(checks);
    let mut parts = vec![format!("exact {}/{}", s.passed, s.exact)];
    if s.literature.checks > 0 {
        parts.push(format!(
            "literature {}/{} typical",
            s.literature.agreeing, s.literature.checks
        ));
    }
    if s.own.checks > 0 {
        parts.push(format!("own {}/{} met", s.own.agreeing, s.own.checks));
    }
    parts.join("; ")
}

/// The verdict rule of the statistical comparisons, as printed under the totals.
pub const VERDICT_RULE: &str = "typical: the literature's value has at least 2.5% of the \
     toolbox's seeded replications on either side (inside the central 95%); a claim without a \
     distribution agrees or differs on the toolbox's run; own thresholds are the toolbox's, not \
     the literature's. Statistical results do not change the exit status.";

/// `text` wrapped to [`WIDTH`], its first line indented by `indent` spaces, the following
/// ones by 4 more.
fn wrapped(out: &mut String, indent: usize, text: &str) {
    let lines = wrap(text, WIDTH - indent);
    let (head, rest) = lines.split_first().expect("wrap gives a line");
    out.push_str(&" ".repeat(indent));
    out.push_str(head);
    out.push('\n');
    let rest = rest.join(" ");
    if !rest.is_empty() {
        for line in wrap(&rest, WIDTH - indent - 4) {
            out.push_str(&" ".repeat(indent + 4));
            out.push_str(&line);
            out.push('\n');
        }
    }
}

/// The text of a reproduction: by default a line per section (its counts and seconds)
/// followed by its failures and its comparisons with the literature, then the totals (exact checks,
/// comparisons with the literature by source, own thresholds) and every literature value the
/// toolbox's distribution does not reproduce; with `verbose` the table of every check instead
/// of the selection. Fits [`WIDTH`] columns.
pub fn reproduction_text(runs: &[SectionRun], seconds: f64, verbose: bool) -> String {
    let mut out = String::new();
    for run in runs {
        let checks = &run.outcome.checks;
        let heading = format!("{} ({:.1} s): {}", run.section, run.seconds, counts(checks));
        wrapped(&mut out, 0, &heading);
        // By default: failures and the comparisons with the literature (the toolbox's own
        // thresholds are counted in the heading, listed with --verbose).
        let shown: Vec<&Check> = checks
            .iter()
            .filter(|c| {
                verbose || c.verdict() == Verdict::Fail || (!c.exact && c.source.is_literature())
            })
            .collect();
        if shown.is_empty() {
            continue;
        }
        let mut table =
            WrappedTable::new(&["check", "computed", "compared with", "result"]).within(WIDTH - 2);
        for c in shown {
            let name = format!("{}: {}", c.section, c.name);
            let against = format!("{}: {}", c.source, c.literature);
            table.row(&[&name, &c.computed, &against, c.verdict().as_str()]);
        }
        for line in table.render().lines() {
            out.push_str("  ");
            out.push_str(line);
            out.push('\n');
        }
    }
    let all: Vec<Check> = runs
        .iter()
        .flat_map(|r| r.outcome.checks.iter().cloned())
        .collect();
    let summary = Summary::of(&all);
    out.push_str(&format!("totals ({seconds:.1} s):\n"));
    for line in summary.lines() {
        wrapped(&mut out, 2, &line);
    }
    for c in all.iter().filter(|c| c.verdict() == Verdict::Atypical) {
        let Some(d) = &c.distribution else { continue };
        wrapped(
            &mut out,
            2,
            &format!("not reproduced, {} ({}): {}", c.source, c.name, d.located()),
        );
    }
    if summary.statistical > 0 {
        wrapped(&mut out, 0, VERDICT_RULE);
    }
    if !verbose {
        out.push_str(
            "every check, the own thresholds too: --verbose (Python: r.text(verbose=True)); \
             figures: --report DIR\n",
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells wrap at spaces within the width and a long word is never cut.
    #[test]
    fn rows_fit_the_width_and_words_stay_whole() {
        let mut table = WrappedTable::new(&["section", "check", "computed"]);
        let long = ["word"; 30].join(" ");
        table.row(&[
            "§9 online",
            "dc_motor_approx_q_learning_with_a_long_name",
            &long,
        ]);
        let text = table.render();
        assert!(text.lines().all(|l| l.chars().count() <= WIDTH), "{text}");
        assert!(
            text.contains("dc_motor_approx_q_learning_with_a_long_name"),
            "{text}"
        );
        let words: usize = text
            .lines()
            .skip(2)
            .map(|l| l.matches("word").count())
            .sum();
        assert_eq!(words, 30);
        assert_eq!(wrap("a bb ccc", 4), ["a bb", "ccc"]);
        assert_eq!(wrap("unbreakable", 3), ["unbreakable"]);
    }
}
