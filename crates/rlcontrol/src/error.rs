//! The one error type of the library.
//!
//! Every fallible public function returns [`Result`]. Each variant carries what is needed to name
//! the problem in one line (the offending state and action, the setting and its value, the file),
//! so the command-line tool can print `error: <message>` and exit without a panic.

use std::fmt;

/// Result of the library's fallible functions.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the library.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A finite MDP failed validation; the inner error names the state/action.
    #[error("invalid model: {0}")]
    InvalidModel(#[from] ModelError),
    /// A solver or system setting is out of its domain.
    #[error("invalid setting {name} = {value}: {expected}")]
    InvalidSetting {
        /// The setting's name, as the user spells it (`gamma`, `tolerance`, ...).
        name: String,
        /// The value that was given.
        value: String,
        /// What would have been accepted.
        expected: String,
    },
    /// A name (system, algorithm, parameter) that is not known.
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// What kind of name it is (`system`, `parameter of forest`, ...).
        kind: String,
        /// The name that was given.
        name: String,
        /// The accepted names, comma separated.
        known: String,
    },
    /// The content of a file or text does not have the expected form.
    #[error("{0}")]
    Format(String),
    /// Arrays or tables whose shapes do not fit together (a Q-table for another model, samples
    /// whose arrays differ in length).
    #[error("{0}")]
    Shape(String),
    /// A problem found while reading a file: the path and the inner problem.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        source: Box<Error>,
    },
    /// The operating system refused an operation on a file.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// `read`, `write`, `open`, ...
        action: String,
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: IoSource,
    },
    /// A linear system could not be solved.
    #[error("singular linear system: {0}")]
    Singular(String),
    /// The requested computation exceeds a size limit.
    #[error("{what} is too large: {detail}")]
    TooLarge {
        /// What is too large.
        what: String,
        /// The size and the limit.
        detail: String,
    },
    /// The operation does not apply to the given problem.
    #[error("{0}")]
    Unsupported(String),
    /// A state outside the state box of its system (the start of a rollout).
    #[error("the state {state} is outside the state box {low} to {high}")]
    OutsideStateBox {
        /// The state's coordinates.
        state: String,
        /// The lower corner of the box.
        low: String,
        /// The upper corner of the box.
        high: String,
    },
    /// An iterative method broke down or reached its iteration limit before its tolerance.
    #[error("{method} did not converge: {detail}")]
    NotConverged {
        /// The method.
        method: String,
        /// Why it stopped: the breakdown or the residual at the limit.
        detail: String,
    },
}

/// `n` and the noun, singular for one: "1 action", "5 actions".
pub(crate) fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

impl Error {
    /// An [`Error::InvalidSetting`] from its parts.
    pub fn setting(name: &str, value: impl fmt::Display, expected: &str) -> Self {
        Error::InvalidSetting {
            name: name.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    /// Wraps this error with the file it was found in.
    pub fn in_file(self, path: impl AsRef<std::path::Path>) -> Self {
        Error::InFile {
            path: path.as_ref().display().to_string(),
            source: Box::new(self),
        }
    }

    /// An [`Error::Io`] from an operating-system error.
    pub fn io(action: &str, path: impl AsRef<std::path::Path>, error: std::io::Error) -> Self {
        Error::Io {
            action: action.to_string(),
            path: path.as_ref().display().to_string(),
            source: IoSource(std::sync::Arc::new(error)),
        }
    }

    /// An [`Error::Io`] of kind `kind` with a message of the library's (a file that exists and
    /// is not overwritten, a write that a library reports as text).
    pub fn io_message(
        action: &str,
        path: impl AsRef<std::path::Path>,
        kind: std::io::ErrorKind,
        message: impl fmt::Display,
    ) -> Self {
        Error::io(action, path, std::io::Error::new(kind, message.to_string()))
    }
}

/// The operating-system error inside an [`Error::Io`], shared so that errors stay `Clone`;
/// two are equal when their kinds and messages are.
#[derive(Debug, Clone)]
pub struct IoSource(pub std::sync::Arc<std::io::Error>);

impl IoSource {
    /// The kind of the operating-system error.
    pub fn kind(&self) -> std::io::ErrorKind {
        self.0.kind()
    }
}

impl PartialEq for IoSource {
    fn eq(&self, other: &Self) -> bool {
        self.0.kind() == other.0.kind() && self.0.to_string() == other.0.to_string()
    }
}

impl fmt::Display for IoSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for IoSource {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.0)
    }
}

/// Why a finite MDP is not valid. Every variant names the offending state and action.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The model has no states.
    #[error("the model has no states")]
    NoStates,
    /// The model has no actions.
    #[error("the model has no actions")]
    NoActions,
    /// The number of states does not fit the 32-bit state indices of the tables.
    #[error("{states} states exceed the limit of {limit}")]
    TooManyStates {
        /// Requested number of states.
        states: usize,
        /// Largest supported number of states.
        limit: usize,
    },
    /// The discount factor of a finite model is outside `[0, 1]` (or not a number).
    #[error("gamma = {gamma} is outside [0, 1]")]
    InvalidGamma {
        /// The offending discount factor.
        gamma: f64,
    },
    /// A state-action pair has no successor.
    #[error("state {state}, action {action}: no transitions")]
    EmptyRow {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
    },
    /// A successor index is not a state of the model.
    #[error(
        "state {state}, action {action}: next state {next} is out of range (the model has {states} states)"
    )]
    NextStateOutOfRange {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
        /// The offending successor.
        next: usize,
        /// Number of states of the model.
        states: usize,
    },
    /// A transition probability is negative, NaN or infinite.
    #[error(
        "state {state}, action {action}: probability of next state {next} is {probability}, not in [0, 1]"
    )]
    InvalidProbability {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
        /// Successor index.
        next: usize,
        /// The offending value.
        probability: f64,
    },
    /// The probabilities of a row do not sum to 1 within the tolerance. The message prints the
    /// sum with at most 12 significant digits (`0.9`, not `0.8999999999999999`), or in full
    /// where fewer digits would not show how far it is from 1.
    #[error(
        "state {state}, action {action}: probabilities sum to {}, not 1 (tolerance {tolerance:e})",
        row_sum_text(*.sum, *.tolerance)
    )]
    RowNotStochastic {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
        /// The sum of the row.
        sum: f64,
        /// The accepted distance to 1.
        tolerance: f64,
    },
    /// A reward is NaN or infinite.
    #[error("state {state}, action {action}: reward of next state {next} is {reward}, not finite")]
    NonFiniteReward {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
        /// Successor index.
        next: usize,
        /// The offending value.
        reward: f64,
    },
    /// A state declared terminal can be left or earns a non-zero reward.
    #[error("state {state} is terminal but action {action} leaves it or earns a non-zero reward")]
    TerminalNotAbsorbing {
        /// The terminal state.
        state: usize,
        /// The action whose row is not a zero-reward self-loop.
        action: usize,
    },
    /// A state index given outside the transition table (terminal or initial state) is out of range.
    #[error("{what} {state} is out of range (the model has {states} states)")]
    StateOutOfRange {
        /// Which list held it (`terminal state`, `initial state`).
        what: String,
        /// The offending index.
        state: usize,
        /// Number of states of the model.
        states: usize,
    },
    /// An expected reward given for a state-action pair is not finite or not what its row's
    /// transitions give.
    #[error(
        "state {state}, action {action}: expected reward {given} differs from Σ p·r = {computed}"
    )]
    ExpectedRewardMismatch {
        /// State index.
        state: usize,
        /// Action index.
        action: usize,
        /// The value given.
        given: f64,
        /// `Σ_x' f̃ ρ̃` of the row.
        computed: f64,
    },
    /// The rewards are so large for the discount factor that values (up to `‖ρ‖∞/(1−γ)`)
    /// would overflow double precision: every solver would end on infinities.
    #[error(
        "rewards up to {} with gamma = {gamma} give values up to ‖ρ‖∞/(1−γ) = {}, beyond the range of double precision (scale the rewards down)",
        exact_text(*.reward),
        exact_text(*.reward / (1.0 - *.gamma))
    )]
    ValuesOverflow {
        /// The largest reward magnitude `‖ρ‖∞`.
        reward: f64,
        /// The discount factor.
        gamma: f64,
    },
    /// The arrays of the compressed table do not fit together.
    #[error("malformed transition table: {0}")]
    Malformed(String),
}

/// `value` exactly (the shortest decimal that reads back to it), with an exponent for very
/// large and very small magnitudes: `0.25`, `-3`, `1e300` (not 301 digits).
pub(crate) fn exact_text(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-5..1e16).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// `value` with at most 12 significant digits, so that the rounding noise of a computed number
/// does not show: `0.8999999999999999` reads `0.9`, while `0.9999`, `1.25` and `1e-20` stay as
/// they are.
pub(crate) fn significant(value: f64) -> String {
    if !value.is_finite() || value == 0.0 {
        return value.to_string();
    }
    let rounded: f64 = format!("{value:.11e}").parse().unwrap_or(value);
    if (1e-4..1e15).contains(&rounded.abs()) {
        rounded.to_string()
    } else {
        format!("{rounded:e}")
    }
}

/// The sum of the probabilities of a row in [`ModelError::RowNotStochastic`]: [`significant`]
/// digits, or all of them where 12 would put the sum within `tolerance` of 1.
fn row_sum_text(sum: f64, tolerance: f64) -> String {
    let short = significant(sum);
    match short.parse::<f64>() {
        Ok(shown) if (shown - 1.0).abs() > tolerance => short,
        _ => sum.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row_sum(sum: f64, tolerance: f64) -> String {
        ModelError::RowNotStochastic {
            state: 2,
            action: 1,
            sum,
            tolerance,
        }
        .to_string()
    }

    #[test]
    fn row_sums_are_printed_without_rounding_noise() {
        assert_eq!(0.3 + 0.6, 0.8999999999999999);
        assert_eq!(
            row_sum(0.3 + 0.6, 1e-9),
            "state 2, action 1: probabilities sum to 0.9, not 1 (tolerance 1e-9)"
        );
        assert!(row_sum(0.9999, 1e-9).contains("sum to 0.9999, not 1"));
        assert!(row_sum(1.0 + 3e-9, 1e-9).contains("sum to 1.000000003, not 1"));
        assert!(row_sum(2e-20, 1e-9).contains("sum to 2e-20, not 1"));
        // Where 12 digits would show 1, every digit is printed.
        let tight = row_sum(1.0 + 2e-13, 1e-14);
        assert!(
            tight.contains(&format!("sum to {}, not 1", 1.0 + 2e-13)),
            "{tight}"
        );
        assert_eq!(significant(f64::NAN), "NaN");
        assert_eq!(significant(12345.678901234567), "12345.6789012");
    }
}
