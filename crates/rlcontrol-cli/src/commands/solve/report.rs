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
        let labels: Vec<Value> = policy.iter().map(|&u| action_json(mdp, u)).collect();
        self.json.insert("policy".into(), json!(labels));
        self.json.insert("policy_indices".into(), json!(policy));
    }

    /// Adds field `key` with `--json` only, building its value only then (the fields that
    /// grow with the model or the iterations).
    pub(super) fn insert_large(&mut self, key: &str, value: impl FnOnce() -> Value) {
        if self.wants_json {
            self.json.insert(key.into(), value());
        }
    }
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
    if mdp.num_states() <= WIDE_STATES {
        let mut table = Table::new(state_header(mdp, ""));
        for (label, q) in rows {
            let mut cells = vec![label.clone()];
            cells.extend((0..mdp.num_states()).map(|x| q_cell(q, x)));
            table.row(cells);
        }
        let mut h = vec![policy_label.to_string()];
        h.extend((0..mdp.num_states()).map(|x| greedy_cell(mdp, final_q, x, policy[x])));
        table.row(h);
        let mut v = vec![value_label.to_string()];
        v.extend(values.iter().map(|v| number(*v)));
        table.row(v);
        let actions: Vec<String> = (0..mdp.num_actions())
            .map(|u| mdp.action_label(u))
            .collect();
        format!(
            "cells are Q(x,{})\n{}",
            actions.join(");Q(x,"),
            table.render()
        )
    } else {
        let mut header = vec!["state".to_string()];
        header.extend((0..mdp.num_actions()).map(|u| format!("Q(x,{})", mdp.action_label(u))));
        header.push(format!("{policy_label}(x)"));
        header.push(format!("{value_label}(x)"));
        let mut table = Table::new(header);
        for x in 0..mdp.num_states().min(LONG_ROWS) {
            let mut cells = vec![mdp.state_name(x)];
            cells.extend(final_q.row(x).iter().map(|v| number(*v)));
            cells.push(greedy_cell(mdp, final_q, x, policy[x]));
            cells.push(number(values[x]));
            table.row(cells);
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
}

/// The table of a solution given by vectors over the states (`h`, `V`, one row each): states
/// as columns for small models, one line per state otherwise.
pub(super) fn vector_table(mdp: &FiniteMdp, rows: &[(String, Vec<String>)]) -> String {
    if mdp.num_states() <= WIDE_STATES {
        let mut table = Table::new(state_header(mdp, ""));
        for (label, cells) in rows {
            let mut row = vec![label.clone()];
            row.extend(cells.iter().cloned());
            table.row(row);
        }
        return table.render();
    }
    let mut header = vec!["state".to_string()];
    header.extend(rows.iter().map(|(label, _)| format!("{label}(x)")));
    let mut table = Table::new(header);
    for x in 0..mdp.num_states().min(LONG_ROWS) {
        let mut row = vec![mdp.state_name(x)];
        row.extend(rows.iter().map(|(_, cells)| cells[x].clone()));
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

/// The rows `h` and `V` of [`vector_table`].
pub(super) fn policy_rows(
    mdp: &FiniteMdp,
    policy: &[usize],
    values: &[f64],
    suffix: &str,
) -> Vec<(String, Vec<String>)> {
    vec![
        (
            format!("h{suffix}"),
            policy
                .iter()
                .take(LONG_ROWS)
                .map(|&u| mdp.action_label(u))
                .collect(),
        ),
        (
            format!("V{suffix}"),
            values.iter().take(LONG_ROWS).map(|&v| number(v)).collect(),
        ),
    ]
}

pub(super) fn residual_lines(residuals: &[f64]) -> String {
    let mut table = Table::new(vec!["iteration".into(), "residual".into()]);
    for (i, r) in residuals.iter().enumerate() {
        table.row(vec![(i + 1).to_string(), number(*r)]);
    }
    table.render()
}
