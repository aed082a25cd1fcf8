//! Every figure and table whose title or caption names the notes cites only figure, table,
//! example, algorithm and section numbers that the notes have: those of
//! [`crate::reference::notes`], whose own test holds them to the notes' text when it is at
//! hand. Captions are taken from the figures of the fast sections as computed (ranges such as
//! `Figs. 6.3-6.4` included) and, for the slow ones, from the string literals of
//! `src/reference/` that mention the notes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::reference::notes::Kind;
use crate::reference::{Figure, select};

/// The words that introduce a citation, longest first.
const WORDS: [(&str, Kind); 11] = [
    ("Figures ", Kind::Figure),
    ("Figure ", Kind::Figure),
    ("Figs. ", Kind::Figure),
    ("Fig. ", Kind::Figure),
    ("Tables ", Kind::Table),
    ("Table ", Kind::Table),
    ("Example ", Kind::Example),
    ("Ex. ", Kind::Example),
    ("Algorithm ", Kind::Algorithm),
    ("Alg. ", Kind::Algorithm),
    ("§", Kind::Section),
];

/// The citations of `text`: each word of [`WORDS`] followed by numbers `c.n` joined by `, `,
/// ` and `, ` or `, `-`, `–` or `/` (`Figs. 6.3-6.4`, `Alg. 3.4/3.5`). A chapter alone (`§3`)
/// is not a citation of a number.
fn citations(text: &str) -> Vec<(Kind, String)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some((at, word, kind)) = WORDS
        .iter()
        .filter_map(|&(w, k)| rest.find(w).map(|i| (i, w, k)))
        .min_by_key(|&(i, w, _)| (i, usize::MAX - w.len()))
    {
        rest = &rest[at + word.len()..];
        loop {
            let digits: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let number = digits.trim_end_matches('.');
            if number.contains('.') {
                out.push((kind, number.to_string()));
            }
            if number.is_empty() {
                break;
            }
            rest = &rest[number.len()..];
            let rest_trimmed =
                rest.trim_start_matches(|c: char| c == '(' || c.is_ascii_lowercase() || c == ')');
            let next = [", ", " and ", " or ", "-", "–", "/"].iter().find(|sep| {
                rest_trimmed
                    .strip_prefix(**sep)
                    .is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()))
            });
            match next {
                Some(sep) => rest = &rest_trimmed[sep.len()..],
                None => break,
            }
        }
    }
    out
}

/// The places the notes have ([`crate::reference::notes`]'s lists, which its own test holds
/// to the notes' text when it is at hand).
fn known_places() -> BTreeSet<(Kind, String)> {
    [
        Kind::Figure,
        Kind::Table,
        Kind::Example,
        Kind::Algorithm,
        Kind::Section,
    ]
    .into_iter()
    .flat_map(|kind| kind.known().iter().map(move |n| (kind, n.to_string())))
    .collect()
}

/// The string literals of a Rust source (roughly: `"…"` with escapes and line continuations).
fn string_literals(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = source.chars().peekable();
    let mut in_comment = false;
    let mut previous = ' ';
    while let Some(c) = chars.next() {
        if in_comment {
            in_comment = c != '\n';
        } else if c == '/' && chars.peek() == Some(&'/') {
            in_comment = true;
        } else if c == '"' && previous != '\'' {
            let mut literal = String::new();
            while let Some(d) = chars.next() {
                match d {
                    '\\' => match chars.next() {
                        Some('\n') => {
                            while chars.peek().is_some_and(|c| c.is_whitespace()) {
                                chars.next();
                            }
                        }
                        Some(e) => literal.push(e),
                        None => break,
                    },
                    '"' => break,
                    d => literal.push(d),
                }
            }
            out.push(literal);
        }
        previous = c;
    }
    out
}

fn sources(dir: &Path, out: &mut Vec<(PathBuf, String)>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs")
            && !path.ends_with("caption_numbers.rs")
        {
            out.push((path.clone(), std::fs::read_to_string(&path).unwrap()));
        }
    }
}

fn names_the_notes(text: &str) -> bool {
    text.contains("notes")
}

/// The citations of `text` that are not in `known`.
fn unknown(text: &str, known: &BTreeSet<(Kind, String)>) -> Vec<(Kind, String)> {
    citations(text)
        .into_iter()
        .filter(|c| !known.contains(c))
        .collect()
}

#[test]
fn citations_are_read_and_unknown_numbers_are_caught() {
    let found = citations(
        "Figs. 6.3-6.4 and Table 2.1, Ex. 8.1-8.2; Alg. 3.4/3.5, §8.3, §3 and Fig. 7.2(a)",
    );
    let expected = [
        (Kind::Figure, "6.3"),
        (Kind::Figure, "6.4"),
        (Kind::Table, "2.1"),
        (Kind::Example, "8.1"),
        (Kind::Example, "8.2"),
        (Kind::Algorithm, "3.4"),
        (Kind::Algorithm, "3.5"),
        (Kind::Section, "8.3"),
        (Kind::Figure, "7.2"),
    ];
    let expected: Vec<(Kind, String)> = expected.iter().map(|(k, n)| (*k, n.to_string())).collect();
    assert_eq!(found, expected);
    let known = known_places();
    assert!(unknown("Fig. 6.1 and Table 2.1 of the notes", &known).is_empty());
    assert_eq!(
        unknown("the notes' Fig. 6.9, Table 4.2 and Ex. 9.1", &known).len(),
        3
    );
    assert_eq!(
        string_literals("let a = \"x \\\n    y\"; // \"no\"\nlet b = '\"';"),
        ["x y"]
    );
}

#[test]
fn every_caption_naming_the_notes_cites_numbers_the_notes_have() {
    let known = known_places();
    // The figures of the fast sections, as computed.
    let mut figures: Vec<Figure> = Vec::new();
    for spec in ["1", "4"] {
        for section in select(Some(spec)).unwrap() {
            figures.extend(section.run_with_figures(&mut |_| {}).unwrap().figures);
        }
    }
    let mut ignore = |_: &crate::reference::Check| {};
    let mut report = crate::reference::Report::with_figures(&mut ignore);
    super::basis_shape_figures(&mut report).unwrap();
    figures.extend(report.outcome().figures);
    let mut checked = 0;
    let mut wrong = Vec::new();
    for figure in &figures {
        let text = format!("{} {}", figure.title, figure.caption);
        if names_the_notes(&text) {
            checked += 1;
            for c in unknown(&text, &known) {
                wrong.push(format!("{}: {c:?}", figure.id));
            }
        }
    }
    assert!(checked >= 15, "only {checked} figures name the notes");
    // The captions of the slow sections, from the sources' string literals.
    let mut files = Vec::new();
    sources(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src/reference"),
        &mut files,
    );
    for (path, source) in &files {
        for literal in string_literals(source) {
            if names_the_notes(&literal) {
                for c in unknown(&literal, &known) {
                    wrong.push(format!("{}: {c:?} in {literal:?}", path.display()));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "citations the notes do not have:\n{}",
        wrong.join("\n")
    );
}
