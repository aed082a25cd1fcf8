//! Text output: compact numbers, aligned tables, action labels.

use rlcontrol::mdp::{ActionLabel, FiniteMdp};
use rlcontrol::tabular::QTable;

pub use rlcontrol::numeric::compact as number;

/// The width text output fits in (columns).
pub const WIDTH: usize = 100;

/// Whether `line` is a row of an aligned table: cells separated by two spaces or more after
/// its indentation.
fn is_table_row(line: &str) -> bool {
    line.trim_start().contains("  ")
}

/// `text` with every line of prose longer than [`WIDTH`] broken at spaces (never inside a
/// word), its continuation lines indented four columns deeper than the line itself; table
/// rows and lines without a space to break at are left as they are.
pub fn fit_width(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let (body, newline) = match line.strip_suffix('\n') {
            Some(body) => (body, "\n"),
            None => (line, ""),
        };
        if body.chars().count() <= WIDTH || is_table_row(body) {
            out.push_str(line);
            continue;
        }
        let indent = body.len() - body.trim_start().len();
        let continuation = " ".repeat(indent + 4);
        let mut current = String::from(&body[..indent]);
        let mut width = indent;
        let mut first_word = true;
        for word in body[indent..].split(' ') {
            let length = word.chars().count();
            if !first_word && width + 1 + length > WIDTH {
                out.push_str(current.trim_end());
                out.push('\n');
                current = continuation.clone();
                width = continuation.len();
            } else if !first_word {
                current.push(' ');
                width += 1;
            }
            current.push_str(word);
            width += length;
            first_word = false;
        }
        out.push_str(&current);
        out.push_str(newline);
    }
    out
}

/// The widest line of `text`, in characters.
pub fn text_width(text: &str) -> usize {
    text.lines().map(|l| l.chars().count()).max().unwrap_or(0)
}

/// Rows of cells printed with aligned columns.
pub struct Table {
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table whose first row is `header`.
    pub fn new(header: Vec<String>) -> Self {
        Table { rows: vec![header] }
    }

    /// Appends a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// The aligned text, one line per row, a rule under the header.
    pub fn render(&self) -> String {
        let columns = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let widths: Vec<usize> = (0..columns)
            .map(|c| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for (i, row) in self.rows.iter().enumerate() {
            let line: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(c, cell)| format!("{cell:<width$}", width = widths[c]))
                .collect();
            out.push_str(line.join("  ").trim_end());
            out.push('\n');
            if i == 0 {
                let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
                out.push_str(&rule.join("  "));
                out.push('\n');
            }
        }
        out
    }
}

/// The JSON value of an action: its label (number or name) when the model has labels, else
/// its index.
pub fn action_json(mdp: &FiniteMdp, action: usize) -> serde_json::Value {
    match mdp.action_labels() {
        Some(labels) => match &labels[action] {
            ActionLabel::Value(v) => serde_json::json!(v),
            ActionLabel::Name(n) => serde_json::json!(n),
        },
        None => serde_json::json!(action),
    }
}

/// The greedy action of `state` for display: `any` when all actions tie.
pub fn greedy_cell(mdp: &FiniteMdp, q: &QTable, state: usize, action: usize) -> String {
    if mdp.num_actions() > 1 && q.all_tied(state) {
        "any".into()
    } else {
        mdp.action_label(action)
    }
}

/// States at most this many are printed as columns (the literature's layout).
pub const WIDE_STATES: usize = 12;

/// States printed in the long (one row per state) layout before eliding the rest.
pub const LONG_ROWS: usize = 30;

/// The Q-table cell of `state`: `Q(x,u_1);Q(x,u_2);…`.
pub fn q_cell(q: &QTable, state: usize) -> String {
    q.row_text(state)
}

/// Header of the wide layout: `x=0`, `x=1`, … (state names when the model has them).
pub fn state_header(mdp: &FiniteMdp, first: &str) -> Vec<String> {
    let mut header = vec![first.to_string()];
    header.extend((0..mdp.num_states()).map(|x| match mdp.state_names() {
        Some(_) => mdp.state_name(x),
        None => format!("x={x}"),
    }));
    header
}

/// `n` and the noun, singular for one: "1 action", "5 actions".
pub fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// The supported plot formats as the messages name them: `.svg, .png`.
fn plot_formats() -> String {
    rlcontrol_plot::EXTENSIONS
        .map(|e| format!(".{e}"))
        .join(", ")
}

/// The extension of `path` when it has one and is not an existing directory: a `--plot`
/// directory named like a file, which is never created.
fn file_like(path: &std::path::Path) -> Option<String> {
    path.extension()
        .filter(|_| !path.is_dir())
        .map(|e| e.to_string_lossy().into_owned())
}

/// The files a `--plot PATH` option writes: `PATH` itself when it names a file of a supported
/// format (`.svg` or `.png`), otherwise `NAME.svg` and `NAME.png` in the directory `PATH`
/// (created). Another extension is refused before anything is created (it is neither a plot
/// format nor a directory name), and so are existing files (nothing the user had is
/// overwritten).
pub fn plot_files(
    path: &std::path::Path,
    name: &str,
    overwrite: bool,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let files = match extension.as_deref() {
        Some(e) if rlcontrol_plot::EXTENSIONS.contains(&e) => vec![path.to_path_buf()],
        _ => {
            if let Some(extension) = file_like(path) {
                anyhow::bail!(
                    "--plot {}: .{extension} is not a supported plot format (supported: {}); give such a file, or a directory without an extension (or an existing one) to receive {name}.svg and {name}.png",
                    path.display(),
                    plot_formats()
                );
            }
            std::fs::create_dir_all(path)
                .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?;
            rlcontrol_plot::EXTENSIONS
                .map(|e| path.join(format!("{name}.{e}")))
                .to_vec()
        }
    };
    if !overwrite {
        if let Some(existing) = files.iter().find(|f| f.exists()) {
            anyhow::bail!(
                "{} exists; it is not overwritten (--overwrite replaces it)",
                existing.display()
            );
        }
    }
    // Checked before the work starts: each new file can be created where it goes.
    for file in files.iter().filter(|f| !f.exists()) {
        rlcontrol::files::check_new_file(file)?;
    }
    Ok(files)
}

/// Creates the directory of a `--plot DIR` option that takes a directory only (its plots are
/// several files, in every supported format); a path with an extension that is not an
/// existing directory is refused before anything is created.
pub fn create_plot_directory(path: &std::path::Path) -> anyhow::Result<()> {
    if let Some(extension) = file_like(path) {
        anyhow::bail!(
            "--plot {}: a directory is needed (the plots are several {} files), not a name with the extension .{extension}; give a directory without an extension (or an existing one)",
            path.display(),
            plot_formats()
        );
    }
    std::fs::create_dir_all(path)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prose is broken at spaces within the width, continuation lines indented; table rows
    /// and short lines are left alone.
    #[test]
    fn long_prose_fits_the_width_and_tables_stay() {
        let prose = format!("  {}\n", ["word"; 40].join(" "));
        let fitted = fit_width(&prose);
        assert!(text_width(&fitted) <= WIDTH, "{fitted}");
        assert!(
            fitted.lines().skip(1).all(|l| l.starts_with("      word")),
            "{fitted}"
        );
        assert_eq!(fitted.split_whitespace().count(), 40);
        let table = format!("{}\n", ["cell"; 40].join("  "));
        assert_eq!(fit_width(&table), table);
        assert_eq!(fit_width("short\nlines"), "short\nlines");
    }
}
