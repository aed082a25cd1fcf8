//! The numbered places of the lecture notes that a [`Source::Notes`](super::Source) may cite,
//! and the parser of a citation (`Ex. 5.1, Fig. 5.1`) into them ([`citations`]).
//!
//! The lists are the notes' own (their examples, figures, tables, algorithms, equations cited
//! and sections), read off their text; a test checks every citation of the `reference`
//! module's sources against them, and — when the notes' text is at hand (`../shared/notes/`
//! beside the repository, or the directory `RLCONTROL_NOTES_DIR`) — the lists against the
//! text itself.

/// The notes' examples.
pub const EXAMPLES: &[&str] = &[
    "2.1", "2.2", "2.3", "3.1", "3.2", "3.3", "4.1", "5.1", "6.1", "6.2", "6.3", "6.4", "7.1",
    "7.2", "7.3", "8.1", "8.2",
];

/// The notes' figures.
pub const FIGURES: &[&str] = &[
    "1.1", "1.2", "1.3", "1.4", "1.5", "2.1", "2.2", "2.3", "2.4", "2.5", "3.1", "3.2", "5.1",
    "6.1", "6.2", "6.3", "6.4", "6.5", "6.6", "6.7", "7.1", "7.2", "7.3", "7.4", "7.5", "7.6",
    "8.1", "8.2", "8.3", "8.4",
];

/// The notes' tables.
pub const TABLES: &[&str] = &["2.1", "3.1", "3.2", "4.1"];

/// The notes' algorithms.
pub const ALGORITHMS: &[&str] = &[
    "3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "4.1", "4.2", "5.1", "5.2", "6.1", "6.2", "6.3",
    "6.4", "8.1", "8.2", "8.3", "8.4", "9.1", "9.2", "9.3", "10.1", "10.2",
];

/// The notes' chapters and sections.
pub const SECTIONS: &[&str] = &[
    "1", "1.1", "1.2", "1.3", "1.4", "1.5", "2", "2.1", "2.2", "2.3", "2.4", "3", "3.1", "3.2",
    "3.3", "3.4", "3.5", "3.6", "4", "4.1", "4.2", "4.3", "5", "5.1", "5.2", "6", "6.1", "6.2",
    "6.3", "6.4", "7", "7.1", "7.2", "7.3", "8", "8.1", "8.2", "8.3", "8.4", "9", "9.1", "9.2",
    "9.3", "9.4", "10", "10.1", "10.2",
];

/// The notes' equations that the toolbox cites.
pub const EQUATIONS: &[&str] = &["2.1", "3.11", "7.5", "8.4", "8.5"];

/// The kind of a numbered place of the notes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `Ex. N.M` (`Example N.M` in the notes).
    Example,
    /// `Fig. N.M` (`Figure N.M`).
    Figure,
    /// `Table N.M`.
    Table,
    /// `Alg. N.M` (`Algorithm N.M`).
    Algorithm,
    /// `Eq. (N.M)`.
    Equation,
    /// `§N` or `§N.M`.
    Section,
}

impl Kind {
    /// The numbers the notes have of this kind.
    pub fn known(self) -> &'static [&'static str] {
        match self {
            Kind::Example => EXAMPLES,
            Kind::Figure => FIGURES,
            Kind::Table => TABLES,
            Kind::Algorithm => ALGORITHMS,
            Kind::Equation => EQUATIONS,
            Kind::Section => SECTIONS,
        }
    }

    /// How the notes' text names the place `number` at the start of its caption or heading
    /// (`Example 5.1`, `Figure 5.1:`, `Table 3.1:`, `Algorithm 3.6`, `(3.11)`, `8.2 `).
    pub fn in_text(self, number: &str) -> String {
        match self {
            Kind::Example => format!("Example {number} "),
            Kind::Figure => format!("Figure {number}:"),
            Kind::Table => format!("Table {number}:"),
            Kind::Algorithm => format!("Algorithm {number} "),
            Kind::Equation => format!("({number})"),
            Kind::Section => format!("{number} "),
        }
    }
}

/// A place of the notes: its kind and number (`Ex. 5.1` is `(Example, "5.1")`).
pub type Place = (Kind, String);

/// The places of a citation such as `Ex. 3.1, Table 3.1` or `§8.3`: each part one of
/// `Ex. N.M`, `Fig. N.M`, `Table N.M`, `Alg. N.M`, `Eq. (N.M)`, `§N[.M]`, its number among
/// those the notes have; otherwise the part that is not, as the error.
///
/// ```
/// use rlcontrol::reference::notes::{Kind, citations};
/// let places = citations("Ex. 6.2, Fig. 6.2").unwrap();
/// assert_eq!(places, [(Kind::Example, "6.2".to_string()), (Kind::Figure, "6.2".to_string())]);
/// assert!(citations("Ex. 9.1").is_err()); // the notes have no experiments in chapter 9
/// assert!(citations("Example 5.1").is_err()); // the abbreviated form only
/// ```
pub fn citations(text: &str) -> Result<Vec<Place>, String> {
    text.split(", ")
        .map(|part| {
            let (kind, number) = if let Some(n) = part.strip_prefix("Ex. ") {
                (Kind::Example, n)
            } else if let Some(n) = part.strip_prefix("Fig. ") {
                (Kind::Figure, n)
            } else if let Some(n) = part.strip_prefix("Table ") {
                (Kind::Table, n)
            } else if let Some(n) = part.strip_prefix("Alg. ") {
                (Kind::Algorithm, n)
            } else if let Some(n) = part.strip_prefix("Eq. (").and_then(|n| n.strip_suffix(')')) {
                (Kind::Equation, n)
            } else if let Some(n) = part.strip_prefix('§') {
                (Kind::Section, n)
            } else {
                return Err(format!(
                    "`{part}` is not Ex./Fig./Table/Alg./Eq./§ and a number"
                ));
            };
            let well_formed = !number.is_empty()
                && number.split('.').count() <= 2
                && number
                    .split('.')
                    .all(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()));
            if !well_formed || !kind.known().contains(&number) {
                return Err(format!("the notes have no `{part}`"));
            }
            Ok((kind, number.to_string()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn citations_parse_into_the_notes_places() {
        assert_eq!(
            citations("§3.3, Eq. (3.11)").unwrap(),
            [
                (Kind::Section, "3.3".to_string()),
                (Kind::Equation, "3.11".to_string())
            ]
        );
        for bad in [
            "",
            "Ex. 5",
            "Fig. 9.1",
            "Table 4.2",
            "Alg. 7.1",
            "§11",
            "§3.x",
            "Ex. 5.1,Fig. 5.1",
        ] {
            assert!(citations(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_lists_are_numbered_like_the_notes() {
        for kind in [
            Kind::Example,
            Kind::Figure,
            Kind::Table,
            Kind::Algorithm,
            Kind::Equation,
            Kind::Section,
        ] {
            for number in kind.known() {
                let parts: Vec<&str> = number.split('.').collect();
                assert!(parts.len() <= 2, "{number}");
                let chapter: u32 = parts[0].parse().unwrap();
                assert!((1..=10).contains(&chapter), "{number}");
            }
        }
    }

    /// The text of the notes when at hand: the first file of `RLCONTROL_NOTES_DIR`, else of
    /// `../shared/notes/` beside the repository.
    fn notes_text() -> Option<(std::path::PathBuf, String)> {
        let directory = std::env::var_os("RLCONTROL_NOTES_DIR")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| {
                std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/notes")
            });
        let mut files: Vec<_> = std::fs::read_dir(&directory)
            .ok()?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "txt"))
            .collect();
        files.sort();
        let file = files.into_iter().next()?;
        let text = std::fs::read_to_string(&file).ok()?;
        Some((file, text))
    }

    /// Every `.rs` file under `directory`, with its text.
    fn sources(directory: &std::path::Path, out: &mut Vec<(String, String)>) {
        for entry in std::fs::read_dir(directory).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                sources(&path, out);
            } else if path.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((path.display().to_string(), text));
            }
        }
    }

    /// The numbers `N.M` that follow `prefix` in `text` (a trailing full stop dropped).
    fn numbers_after<'t>(text: &'t str, prefix: &str) -> Vec<&'t str> {
        text.match_indices(prefix)
            .filter_map(|(at, _)| {
                let rest = &text[at + prefix.len()..];
                let end = rest
                    .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                    .unwrap_or(rest.len());
                let number = rest[..end].trim_end_matches('.');
                number.contains('.').then_some(number)
            })
            .collect()
    }

    /// Every place of the notes that the reference module names — the `Source::notes`
    /// citations and any `Ex.`, `Example`, `Fig.`, `Figure`, `Table`, `Alg.`, `Algorithm`
    /// followed by a number in its code, captions and docs — is one the notes have.
    #[test]
    fn every_citation_of_the_reference_module_is_a_place_of_the_notes() {
        let mut files = Vec::new();
        sources(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/reference"),
            &mut files,
        );
        let mut cited = 0;
        for (path, text) in &files {
            for (at, _) in text.match_indices("notes(\"") {
                let rest = &text[at + "notes(\"".len()..];
                let citation = &rest[..rest.find('"').unwrap()];
                cited += 1;
                if let Err(e) = citations(citation) {
                    // The parser's own doc examples and tests cite places that do not exist.
                    let is_example = path.ends_with("notes.rs");
                    assert!(is_example, "{path}: {e}");
                }
            }
            for (prefixes, kind) in [
                (&["Ex. ", "Example "][..], Kind::Example),
                (&["Fig. ", "Figure ", "Figs. "], Kind::Figure),
                (&["Table "], Kind::Table),
                (&["Alg. ", "Algorithm "], Kind::Algorithm),
            ] {
                for prefix in prefixes {
                    for number in numbers_after(text, prefix) {
                        // The citation checkers' own tests cite places that do not exist.
                        if path.ends_with("notes.rs") || path.ends_with("caption_numbers.rs") {
                            continue;
                        }
                        assert!(
                            kind.known().contains(&number),
                            "{path}: `{prefix}{number}` is not in the notes"
                        );
                    }
                }
            }
        }
        assert!(cited > 20, "only {cited} citations of the notes found");
    }

    /// The lists are the notes' own: each place is in the notes' text, and every example,
    /// figure, table and algorithm of the text is in the lists. Skipped, with a note, when the
    /// notes' text is not at hand (CI); the list-based check above runs regardless.
    #[test]
    fn the_lists_are_the_notes_places() {
        let Some((file, text)) = notes_text() else {
            println!(
                "note: the notes' text is not at ../shared/notes/ (nor RLCONTROL_NOTES_DIR): \
                 only the list-based check of the citations ran"
            );
            return;
        };
        for kind in [
            Kind::Example,
            Kind::Figure,
            Kind::Table,
            Kind::Algorithm,
            Kind::Equation,
        ] {
            for number in kind.known() {
                assert!(
                    text.contains(&kind.in_text(number)),
                    "{}: no `{}`",
                    file.display(),
                    kind.in_text(number)
                );
            }
        }
        for number in SECTIONS {
            let heading = format!("{number} ");
            assert!(
                text.lines().any(|line| line
                    .strip_prefix(&heading)
                    .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_uppercase()))),
                "{}: no section {number}",
                file.display()
            );
        }
        for (word, kind) in [
            ("Example ", Kind::Example),
            ("Figure ", Kind::Figure),
            ("Table ", Kind::Table),
            ("Algorithm ", Kind::Algorithm),
        ] {
            for line in text.lines().filter(|l| l.starts_with(word)) {
                for number in numbers_after(line, word).into_iter().take(1) {
                    assert!(
                        kind.known().contains(&number),
                        "{word}{number} is not listed"
                    );
                }
            }
        }
    }
}
