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
//!
//! `expected_rewards` (optional, `states × actions` numbers, row `x·actions + u`) gives the
//! expected rewards `r̄(x,u)` where they are not the sums `Σ_x' f̃ ρ̃` as computed but the
//! values a model was given (MDPToolbox's `R[s, a]`, kept exact instead of rounded by the sum);
//! each must agree with its sum up to rounding. [`to_json`] writes it only for such models, so
//! a model read back from its file is the same model, bit for bit.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, ModelError, Result};
use crate::mdp::{ActionLabel, FiniteMdp, FiniteMdpBuilder};
use crate::memory::read_bounded_text;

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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    expected_rewards: Option<Vec<f64>>,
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

/// Reads the sparse JSON format from a file. `gamma` overrides the file's `gamma`. A leading
/// byte-order mark is dropped; a file that is not text, or larger than a model that fits in
/// memory could be, is refused before it is read whole.
pub fn read_json(path: impl AsRef<Path>, gamma: Option<f64>) -> Result<FiniteMdp> {
    let path = path.as_ref();
    let text = read_bounded_text(path, text_limit(), "more than a model in memory can hold")?;
    parse_json(&text, gamma).map_err(|e| e.in_file(path))
}

/// The largest JSON or CSV text file worth reading: its parsed entries and the model built
/// from them take about three times its bytes, so a quarter of the available memory.
pub(super) fn text_limit() -> u64 {
    crate::memory::available() / 4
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
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    not_an_object(text)?;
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
        // Checked here, where the number is still the file's (the table holds 32-bit indices).
        if t.next >= file.states {
            return Err(ModelError::NextStateOutOfRange {
                state: t.state,
                action: t.action,
                next: t.next,
                states: file.states,
            }
            .into());
        }
        builder.transition(t.state, t.action, t.next, t.probability, t.reward);
    }
    let mut mdp = builder.build(gamma)?;
    if let Some(expected) = file.expected_rewards {
        mdp = mdp.with_expected_rewards(expected)?;
    }
    let mut mdp = mdp.with_terminal_states(&file.terminal)?;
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

/// The keys of a model file: the required ones, then the optional ones.
const REQUIRED_KEYS: [&str; 3] = ["states", "actions", "transitions"];
const OPTIONAL_KEYS: [&str; 7] = [
    "gamma",
    "terminal",
    "initial_states",
    "state_names",
    "action_names",
    "action_values",
    "expected_rewards",
];

/// Refuses a text whose JSON value is not an object (an array, a number, ...) in words that
/// say what the file must hold, where the JSON reader would speak of its struct's fields.
fn not_an_object(text: &str) -> Result<()> {
    let found = match text.trim_start().chars().next() {
        Some('{') => return Ok(()),
        Some('[') => "an array",
        Some('"') => "a string",
        Some('t' | 'f') => "a boolean",
        Some('n') => "null",
        Some(c) if c == '-' || c.is_ascii_digit() => "a number",
        Some(_) => "text that is not JSON",
        None => "nothing",
    };
    let quoted = |keys: &[&str]| {
        keys.iter()
            .map(|k| format!("\"{k}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Err(Error::Format(format!(
        "a model file must hold a JSON object with the keys {} (and optionally {}), not {found}",
        quoted(&REQUIRED_KEYS),
        quoted(&OPTIONAL_KEYS)
    )))
}

/// The sparse JSON text of `mdp` (every stored transition, its terminal states and labels).
pub fn to_json(mdp: &FiniteMdp) -> String {
    let mut bytes = Vec::new();
    write_json_to(mdp, &mut bytes).expect("writing into memory does not fail");
    String::from_utf8(bytes).expect("JSON text is UTF-8")
}

/// Writes the sparse JSON text of `mdp` to `out`, one transition at a time: the writing holds
/// no more than one line beside the model, whatever its size.
pub(super) fn write_json_to(
    mdp: &FiniteMdp,
    out: &mut (impl std::io::Write + ?Sized),
) -> std::io::Result<()> {
    let mut expected_rewards = Vec::with_capacity(mdp.num_states() * mdp.num_actions());
    let mut given_rewards = false;
    for state in 0..mdp.num_states() {
        for action in 0..mdp.num_actions() {
            let row = mdp.row(state, action);
            // The sum as FiniteMdp::new computes it, in entry order.
            let sum = row
                .probability
                .iter()
                .zip(row.reward)
                .fold(0.0, |mean, (p, r)| mean + p * r);
            let expected = mdp.expected_reward(state, action);
            given_rewards |= expected.to_bits() != sum.to_bits();
            expected_rewards.push(expected);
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
        expected_rewards: given_rewards.then_some(expected_rewards),
        transitions: Vec::new(),
    };
    // Header keys pretty-printed, then one transition per line.
    let mut header = serde_json::to_value(&file).map_err(std::io::Error::other)?;
    if let Some(object) = header.as_object_mut() {
        object.remove("transitions");
    }
    let header = serde_json::to_string_pretty(&header).map_err(std::io::Error::other)?;
    let body = header.trim_end().trim_end_matches('}').trim_end();
    write!(out, "{body},\n  \"transitions\": [\n")?;
    let mut first = true;
    for state in 0..mdp.num_states() {
        for action in 0..mdp.num_actions() {
            let row = mdp.row(state, action);
            for ((&next, &probability), &reward) in
                row.next.iter().zip(row.probability).zip(row.reward)
            {
                let entry = TransitionEntry {
                    state,
                    action,
                    next: next as usize,
                    probability,
                    reward,
                };
                if !first {
                    out.write_all(b",\n")?;
                }
                first = false;
                out.write_all(b"    ")?;
                serde_json::to_writer(&mut *out, &entry).map_err(std::io::Error::other)?;
            }
        }
    }
    out.write_all(b"\n  ]\n}\n")
}

/// Writes `mdp` in the sparse JSON format, replacing an existing file atomically.
pub fn write_json(mdp: &FiniteMdp, path: impl AsRef<Path>) -> Result<()> {
    super::write_atomically_with(path.as_ref(), false, |out| write_json_to(mdp, out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::TransitionTable;

    #[test]
    fn given_expected_rewards_survive_a_round_trip_and_others_are_not_written() {
        // Three successors of probability 0.6, 0.3, 0.1 sharing reward 0.3: Σ p·r rounds to
        // 0.30000000000000004, where a model given R[s, a] = 0.3 keeps 0.3.
        let mut table = TransitionTable::new(3, 1);
        for _ in 0..3 {
            table.push_row([(0, 0.6, 0.3), (1, 0.3, 0.3), (2, 0.1, 0.3)]);
        }
        let computed = FiniteMdp::new(table.clone(), 0.9).unwrap();
        assert_ne!(computed.expected_reward(0, 0).to_bits(), 0.3f64.to_bits());
        assert!(!to_json(&computed).contains("expected_rewards"));

        let given = computed.with_expected_rewards(vec![0.3; 3]).unwrap();
        let text = to_json(&given);
        assert!(text.contains("expected_rewards"), "{text}");
        let read = parse_json(&text, None).unwrap();
        assert_eq!(read.expected_reward(0, 0).to_bits(), 0.3f64.to_bits());
        assert_eq!(read, given);

        let wrong = text.replacen("    0.3,\n", "    0.5,\n", 1);
        let message = parse_json(&wrong, None).unwrap_err().to_string();
        assert!(message.contains("expected reward 0.5"), "{message}");
    }

    #[test]
    fn a_file_that_is_not_an_object_is_told_what_to_hold() {
        // Every key of the format is listed, the required ones first.
        let file = MdpFile {
            states: 1,
            actions: 1,
            gamma: Some(0.5),
            terminal: vec![0],
            initial_states: Some(vec![0]),
            state_names: Some(vec![]),
            action_names: Some(vec![]),
            action_values: Some(vec![]),
            expected_rewards: Some(vec![]),
            transitions: vec![],
        };
        let keys = serde_json::to_value(&file).unwrap();
        let keys: Vec<&String> = keys.as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), REQUIRED_KEYS.len() + OPTIONAL_KEYS.len());
        for (text, found) in [
            (
                "[2, 1, 0.9, [], null, null, null, null, null, []]",
                "not an array",
            ),
            ("  42", "not a number"),
            ("", "not nothing"),
        ] {
            let message = parse_json(text, None).unwrap_err().to_string();
            assert!(message.contains("must hold a JSON object"), "{message}");
            assert!(message.ends_with(found), "{message}");
            for key in &keys {
                assert!(message.contains(&format!("\"{key}\"")), "{key}: {message}");
            }
        }
    }

    #[test]
    fn a_next_state_out_of_range_is_the_number_in_the_file() {
        let text = r#"{"states": 2, "actions": 1, "gamma": 0.5, "transitions": [
            {"state": 0, "action": 0, "next": 1099511627776, "reward": 0},
            {"state": 1, "action": 0, "next": 1, "reward": 0}]}"#;
        let message = parse_json(text, None).unwrap_err().to_string();
        assert!(
            message.contains("next state 1099511627776 is out of range (the model has 2 states)"),
            "{message}"
        );
    }
}
