//! The text and JSON report of a solve: header, solution tables, value and residual lines.

use super::*;

/// What a solve prints: text for people and the JSON fields. The fields that grow with the
/// model (Q, V, policies, iterates) are built only when `--json` asks for them, so a solve in
/// text mode never holds a second copy of the solution as JSON values.
pub(super) struct Report {
    pub(super) text: String,
    pub(super) json: Map<String, Value>,
    /// Whether the JSON fields are printed (`--json`).
    pub(super) wants_json: bool,
    /// `V` of the solution, for `--plot`.
    pub(super) values: Vec<f64>,
}

pub(super) fn header(target: &FiniteTarget, algorithm: &str, wants_json: bool) -> Report {
    let mdp = &target.mdp;
    let kind = if mdp.is_deterministic() {
        "deterministic"
    } else {
        "stochastic"
    };
    let text = format!(
        "{}: {}, {}, {}, gamma = {}, {kind}\n",
        target.name,
        crate::format::plural(mdp.num_states(), "state"),
        crate::format::plural(mdp.num_actions(), "action"),
        crate::format::plural(mdp.num_entries(), "transition"),
        mdp.gamma()
    );
    let mut json = Map::new();
    json.insert("system".into(), json!(target.name));
    json.insert("algorithm".into(), json!(algorithm));
    json.insert("states".into(), json!(mdp.num_states()));
    json.insert("actions".into(), json!(mdp.num_actions()));
    json.insert("transitions".into(), json!(mdp.num_entries()));
    json.insert("gamma".into(), json!(mdp.gamma()));
    json.insert("deterministic".into(), json!(mdp.is_deterministic()));
    if target.built_in || mdp.action_labels().is_some() {
        let labels: Vec<Value> = (0..mdp.num_actions())
            .map(|u| action_json(mdp, u))
            .collect();
        json.insert("action_labels".into(), json!(labels));
    }
    Report {
        text,
        json,
        wants_json,
        values: Vec::new(),
    }
}

impl Report {
    /// Adds `q`, `v`, `policy` and `policy_indices` to the JSON fields (with `--json`) and
    /// keeps `V` for the plot.
    pub(super) fn insert_solution(&mut self, mdp: &FiniteMdp, q: &QTable, policy: &[usize]) {
        self.values = q.policy_values(policy);
        if self.wants_json {
            self.json.insert("q".into(), json!(q.to_rows()));
            self.json.insert("v".into(), json!(self.values));
            self.insert_policy(mdp, policy);
        }
    }

    /// Adds `v`, `policy` and `policy_indices` to the JSON fields of a solver without a
    /// Q-table (with `--json`) and keeps `V` for the plot.
    pub(super) fn insert_values(&mut self, mdp: &FiniteMdp, v: &[f64], policy: &[usize]) {
        self.values = v.to_vec();
        if self.wants_json {
            self.json.insert("v".into(), json!(v));
            self.insert_policy(mdp, policy);
        }
    }

    fn insert_policy(&mut self, mdp: &FiniteMdp, policy: &[usize]) {
        self.json
            .insert("policy".into(), Value::Array(policy_json(mdp, policy)));
        self.json.insert("policy_indices".into(), json!(policy));
    }

    /// Adds field `key` with `--json` only, building its value only then (the fields that
    /// grow with the model or the iterations).
    pub(super) fn insert_large(&mut self, key: &str, value: impl FnOnce() -> Value) {
        if self.wants_json {
            self.json.insert(key.into(), value());
        }
    }

    /// Adds the small JSON fields `(key, value)` in the order given (the JSON keeps it).
    pub(super) fn insert_fields(
        &mut self,
        fields: impl IntoIterator<Item = (&'static str, Value)>,
    ) {
        for (key, value) in fields {
            self.json.insert(key.into(), value);
        }
    }

    /// Adds the fields every solve but policy search reports on its run, in this order:
    /// `iterations`, `evaluations` (where the solver counts them), `termination`, `residuals`.
    pub(super) fn insert_run(
        &mut self,
        iterations: usize,
        evaluations: Option<u64>,
        termination: Termination,
        residuals: &[f64],
    ) {
        self.json.insert("iterations".into(), json!(iterations));
        if let Some(evaluations) = evaluations {
            self.json.insert("evaluations".into(), json!(evaluations));
        }
        self.json.insert("termination".into(), json!(termination));
        self.json.insert("residuals".into(), json!(residuals));
    }

    /// Adds the text line `cost: {what}; {seconds} s` that ends every solve.
    pub(super) fn push_cost(&mut self, what: impl std::fmt::Display, seconds: f64) {
        self.text
            .push_str(&format!("cost: {what}; {seconds:.3} s\n"));
    }
}

/// The actions of `policy` as JSON, one a state (labels where the model has them).
pub(super) fn policy_json(mdp: &FiniteMdp, policy: &[usize]) -> Vec<Value> {
    policy.iter().map(|&u| action_json(mdp, u)).collect()
}

/// A list of policies as JSON, each as [`policy_json`] writes it.
pub(super) fn policies_json(mdp: &FiniteMdp, policies: &[Vec<usize>]) -> Value {
    json!(
        policies
            .iter()
            .map(|policy| policy_json(mdp, policy))
            .collect::<Vec<_>>()
    )
}

/// A list of Q-tables as JSON, each as its rows.
pub(super) fn q_tables_json(tables: &[QTable]) -> Value {
    json!(tables.iter().map(QTable::to_rows).collect::<Vec<_>>())
}

/// The last residual of a run, 0 when it made no iteration.
pub(super) fn last_residual(residuals: &[f64]) -> f64 {
    residuals.last().copied().unwrap_or(0.0)
}

/// Counts written as `3, 1, 2` (evaluation sweeps per policy).
pub(super) fn joined_counts(counts: &[usize]) -> String {
    let counts: Vec<String> = counts.iter().map(usize::to_string).collect();
    counts.join(", ")
}

/// A table row of Q-values: `label`, then the cell of each state (all actions).
pub(super) fn q_row(mdp: &FiniteMdp, label: String, q: &QTable) -> (String, Vec<String>) {
    (label, (0..mdp.num_states()).map(|x| q_cell(q, x)).collect())
}

/// A table row of actions: `label`, then the action of each shown state.
pub(super) fn policy_row(
    mdp: &FiniteMdp,
    label: String,
    policy: &[usize],
) -> (String, Vec<String>) {
    (
        label,
        policy
            .iter()
            .take(LONG_ROWS)
            .map(|&u| mdp.action_label(u))
            .collect(),
    )
}

/// A table with the states as columns: one row a `(label, cells)`, a cell a state.
pub(super) fn wide_table(mdp: &FiniteMdp, rows: &[(String, Vec<String>)]) -> String {
    let mut table = Table::new(state_header(mdp, ""));
    for (label, cells) in rows {
        let mut row = vec![label.clone()];
        row.extend(cells.iter().cloned());
        table.row(row);
    }
    table.render()
}

/// A table with one line a state: `state` and `columns` as header, then the name and
/// `cells(x)` of the first [`LONG_ROWS`] states, and a line counting the states left out.
pub(super) fn long_table(
    mdp: &FiniteMdp,
    columns: impl IntoIterator<Item = String>,
    cells: impl Fn(usize) -> Vec<String>,
) -> String {
    let mut header = vec!["state".to_string()];
    header.extend(columns);
    let mut table = Table::new(header);
    for x in 0..mdp.num_states().min(LONG_ROWS) {
        let mut row = vec![mdp.state_name(x)];
        row.extend(cells(x));
        table.row(row);
    }
    let mut text = table.render();
    if mdp.num_states() > LONG_ROWS {
        text.push_str(&format!(
            "... {} more states (--json prints all)\n",
            mdp.num_states() - LONG_ROWS
        ));
    }
    text
}

/// The table of a solution: rows of Q-tables (`label`, Q), then `h` and `V`.
pub(super) fn solution_table(
    mdp: &FiniteMdp,
    rows: &[(String, &QTable)],
    final_q: &QTable,
    policy: &[usize],
    policy_label: &str,
    value_label: &str,
) -> String {
    let values = final_q.policy_values(policy);
    let long = || {
        let columns = (0..mdp.num_actions())
            .map(|u| format!("Q(x,{})", mdp.action_label(u)))
            .chain([format!("{policy_label}(x)"), format!("{value_label}(x)")]);
        long_table(mdp, columns, |x| {
            let mut cells: Vec<String> = final_q.row(x).iter().map(|v| number(*v)).collect();
            cells.push(greedy_cell(mdp, final_q, x, policy[x]));
            cells.push(number(values[x]));
            cells
        })
    };
    if mdp.num_states() <= WIDE_STATES {
        let mut table_rows: Vec<(String, Vec<String>)> = rows
            .iter()
            .map(|(label, q)| q_row(mdp, label.clone(), q))
            .collect();
        table_rows.push((
            policy_label.to_string(),
            (0..mdp.num_states())
                .map(|x| greedy_cell(mdp, final_q, x, policy[x]))
                .collect(),
        ));
        table_rows.push((
            value_label.to_string(),
            values.iter().map(|v| number(*v)).collect(),
        ));
        let actions: Vec<String> = (0..mdp.num_actions())
            .map(|u| mdp.action_label(u))
            .collect();
        let wide = wide_table(mdp, &table_rows);
        // States as columns while they fit the width; one line per state otherwise.
        if crate::format::text_width(&wide) > crate::format::WIDTH {
            return long();
        }
        format!("cells are Q(x,{})\n{wide}", actions.join(");Q(x,"))
    } else {
        long()
    }
}

/// The table of a solution given by vectors over the states (`h`, `V`, one row each): states
/// as columns for small models, one line per state otherwise.
pub(super) fn vector_table(mdp: &FiniteMdp, rows: &[(String, Vec<String>)]) -> String {
    if mdp.num_states() <= WIDE_STATES {
        let wide = wide_table(mdp, rows);
        if crate::format::text_width(&wide) <= crate::format::WIDTH {
            return wide;
        }
    }
    long_table(
        mdp,
        rows.iter().map(|(label, _)| format!("{label}(x)")),
        |x| rows.iter().map(|(_, cells)| cells[x].clone()).collect(),
    )
}

/// The rows `h` and `V` of [`vector_table`].
pub(super) fn policy_rows(
    mdp: &FiniteMdp,
    policy: &[usize],
    values: &[f64],
    suffix: &str,
) -> Vec<(String, Vec<String>)> {
    vec![
        policy_row(mdp, format!("h{suffix}"), policy),
        (
            format!("V{suffix}"),
            values.iter().take(LONG_ROWS).map(|&v| number(v)).collect(),
        ),
    ]
}

/// The text of a value-based solution: the residual of each iteration with `--trace`, then
/// the table of `h` and `V`.
pub(super) fn value_solution_text(
    mdp: &FiniteMdp,
    trace: bool,
    residuals: &[f64],
    policy: &[usize],
    values: &[f64],
) -> String {
    let mut text = String::new();
    if trace {
        text.push_str(&residual_lines(residuals));
    }
    text.push_str(&vector_table(mdp, &policy_rows(mdp, policy, values, "")));
    text
}

/// The table of the residual of each iteration.
pub(super) fn residual_lines(residuals: &[f64]) -> String {
    let mut table = Table::new(vec!["iteration".into(), "residual".into()]);
    for (i, r) in residuals.iter().enumerate() {
        table.row(vec![(i + 1).to_string(), number(*r)]);
    }
    table.render()
}
