//! Finite MDPs in a sparse JSON format.
//!
//! ```json
//! {
//!   "states": 3,
//!   "actions": 2,
//!   "gamma": 0.9,
//!   "terminal": [2],
//!   "state_names": ["low", "high", "done"],
//!   "action_names": ["wait", "go"],
//!   "transitions": [
//!     {"state": 0, "action": 0, "next": 0, "probability": 1.0, "reward": 0.0},
//!     {"state": 0, "action": 1, "next": 1, "probability": 0.7, "reward": 1.0},
//!     {"state": 0, "action": 1, "next": 0, "probability": 0.3, "reward": 0.0}
//!   ]
//! }
//! ```
//!
//! `gamma`, `terminal`, `initial_states` (where episodes start; default: the non-terminal
//! states), `state_names` and `action_names` are optional (`gamma` must then be given
//! separately); `action_values` (numbers) may replace `action_names`. In a transition,
//! `probability` defaults to 1. Every state-action pair needs at least one transition; the
//! probabilities of each pair must sum to 1. Unknown keys are rejected, so a misspelt key is an
//! error rather than silently ignored.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mdp::{ActionLabel, FiniteMdp, FiniteMdpBuilder};

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MdpFile {
    states: usize,
    actions: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gamma: Option<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    terminal: Vec<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    initial_states: Option<Vec<usize>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    state_names: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    action_names: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    action_values: Option<Vec<f64>>,
    transitions: Vec<TransitionEntry>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransitionEntry {
    state: usize,
    action: usize,
    next: usize,
    #[serde(default = "one")]
    probability: f64,
    reward: f64,
}

fn one() -> f64 {
    1.0
}

/// Reads the sparse JSON format from a file. `gamma` overrides the file's `gamma`.
pub fn read_json(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("read", path, e))?;
    parse_json(&text, gamma).map_err(|e| e.in_file(path))
}

/// Parses the sparse JSON format. `gamma` overrides the text's `gamma`.
///
/// ```
/// let text = r#"{"states": 1, "actions": 1, "gamma": 0.5,
///                "transitions": [{"state": 0, "action": 0, "next": 0, "reward": 1}]}"#;
/// let mdp = rlcontrol::files::parse_json(text, None).unwrap();
/// assert_eq!(mdp.expected_reward(0, 0), 1.0);
/// assert!(rlcontrol::files::parse_json(r#"{"states": 1}"#, None).is_err());
/// ```
pub fn parse_json(text: &str, gamma: Option<f64>) -> Result<FiniteMdp> {
    let file: MdpFile = serde_json::from_str(text).map_err(|e| Error::Format(format!("{e}")))?;
    let gamma = gamma.or(file.gamma).ok_or_else(|| {
        Error::Format("no \"gamma\" key; give the discount factor (--gamma)".into())
    })?;
    let mut builder = FiniteMdpBuilder::new(file.states, file.actions);
    for (i, t) in file.transitions.iter().enumerate() {
        if t.state >= file.states || t.action >= file.actions {
            return Err(Error::Format(format!(
                "transition {i}: state {} or action {} is outside {} states × {} actions",
                t.state, t.action, file.states, file.actions
            )));
        }
        builder.transition(t.state, t.action, t.next, t.probability, t.reward);
    }
    let mut mdp = builder.build(gamma)?.with_terminal_states(&file.terminal)?;
    if let Some(initial) = file.initial_states {
        mdp = mdp.with_initial_states(initial)?;
    }
    if let Some(names) = file.state_names {
        mdp = mdp.with_state_names(names)?;
    }
    match (file.action_names, file.action_values) {
        (Some(_), Some(_)) => {
            return Err(Error::Format(
                "give either \"action_names\" or \"action_values\", not both".into(),
            ));
        }
        (Some(names), None) => {
            mdp = mdp.with_action_labels(names.into_iter().map(ActionLabel::Name).collect())?;
        }
        (None, Some(values)) => {
            mdp = mdp.with_action_labels(values.into_iter().map(ActionLabel::Value).collect())?;
        }
        (None, None) => {}
    }
    Ok(mdp)
}

/// The sparse JSON text of `mdp` (every stored transition, its terminal states and labels).
pub fn to_json(mdp: &FiniteMdp) -> String {
    let mut transitions = Vec::with_capacity(mdp.num_entries());
    for state in 0..mdp.num_states() {
        for action in 0..mdp.num_actions() {
            let row = mdp.row(state, action);
            for ((&next, &probability), &reward) in
                row.next.iter().zip(row.probability).zip(row.reward)
            {
                transitions.push(TransitionEntry {
                    state,
                    action,
                    next: next as usize,
                    probability,
                    reward,
                });
            }
        }
    }
    let labels = mdp.action_labels();
    let file = MdpFile {
        states: mdp.num_states(),
        actions: mdp.num_actions(),
        gamma: Some(mdp.gamma()),
        terminal: (0..mdp.num_states())
            .filter(|&x| mdp.terminal_states()[x])
            .collect(),
        initial_states: Some(mdp.initial_states().to_vec()),
        state_names: mdp.state_names().map(<[String]>::to_vec),
        action_names: labels
            .filter(|l| l.iter().any(|a| matches!(a, ActionLabel::Name(_))))
            .map(|l| l.iter().map(ToString::to_string).collect()),
        action_values: labels
            .filter(|l| l.iter().all(|a| matches!(a, ActionLabel::Value(_))))
            .map(|l| {
                l.iter()
                    .map(|a| match a {
                        ActionLabel::Value(v) => *v,
                        ActionLabel::Name(_) => unreachable!("filtered above"),
                    })
                    .collect()
            }),
        transitions,
    };
    // Header keys pretty-printed, then one transition per line.
    let mut header = serde_json::to_value(&file).expect("the MDP serializes");
    let transitions = header
        .as_object_mut()
        .and_then(|o| o.remove("transitions"))
        .expect("the file object has transitions");
    let header = serde_json::to_string_pretty(&header).expect("the header serializes");
    let lines: Vec<String> = transitions
        .as_array()
        .expect("transitions are an array")
        .iter()
        .map(|t| format!("    {t}"))
        .collect();
    let body = header.trim_end().trim_end_matches('}').trim_end();
    format!(
        "{body},\n  \"transitions\": [\n{}\n  ]\n}}\n",
        lines.join(",\n")
    )
}

/// Writes `mdp` in the sparse JSON format, replacing an existing file atomically.
pub fn write_json(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    super::write_atomically(path, to_json(mdp).as_bytes())
}
