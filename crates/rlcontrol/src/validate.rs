//! Settings are validated once, before any work, by one helper per kind of setting.
//!
//! Every solver's settings implement [`Settings`]: [`Settings::check`] returns an
//! [`Error::InvalidSetting`] naming the setting, the value and what is accepted, and
//! [`Settings::checked`] wraps the settings in [`Checked`], the form the algorithms run on. The
//! helpers below ([`gamma`], [`tolerance`], [`at_least`], ...) are the only places where a kind
//! of setting is checked, so every solver rejects the same values with the same words.
//!
//! ```
//! use rlcontrol::prelude::*;
//! let bad = QIteration { tolerance: -1.0, ..QIteration::default() };
//! let message = bad.check().unwrap_err().to_string();
//! assert!(message.contains("tolerance") && message.contains("≥ 0"), "{message}");
//! ```

use std::ops::Deref;

use crate::error::{Error, Result};

/// Settings of a solver, validated once before use.
pub trait Settings {
    /// Checks every setting; the error names the first invalid one.
    fn check(&self) -> Result<()>;

    /// The settings in their checked form.
    fn checked(&self) -> Result<Checked<'_, Self>> {
        self.check()?;
        Ok(Checked(self))
    }
}

/// Settings that passed [`Settings::check`]; the algorithms run on this form only.
#[derive(Debug)]
pub struct Checked<'a, S: ?Sized>(&'a S);

impl<S: ?Sized> Clone for Checked<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: ?Sized> Copy for Checked<'_, S> {}

impl<S: ?Sized> Deref for Checked<'_, S> {
    type Target = S;

    fn deref(&self) -> &S {
        self.0
    }
}

/// A discount factor `γ ∈ [0, 1)`.
pub fn gamma(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..1.0).contains(&value) {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            number_text(value),
            "a number in [0, 1)",
        ))
    }
}

/// The discount factor of a learner: `γ ∈ [0, 1)`, and also `γ = 1` (undiscounted returns)
/// when `episodic`, that is when every episode ends (the model has a terminal state, or the
/// environment ends its episodes itself, as a Gymnasium environment with a `TimeLimit`).
///
/// ```
/// use rlcontrol::validate::episodic_gamma;
/// assert_eq!(episodic_gamma("gamma", 1.0, true).unwrap(), 1.0);
/// let continuing = episodic_gamma("gamma", 1.0, false).unwrap_err().to_string();
/// assert!(continuing.contains("terminal state"), "{continuing}");
/// assert!(episodic_gamma("gamma", 1.5, true).is_err());
/// ```
pub fn episodic_gamma(name: &str, value: f64, episodic: bool) -> Result<f64> {
    match (value == 1.0, episodic) {
        (true, true) => Ok(value),
        (true, false) => Err(Error::setting(
            name,
            number_text(value),
            "a number in [0, 1) (gamma = 1 needs episodes that end: a model with a terminal state)",
        )),
        (false, _) => gamma(name, value),
    }
}

/// A tolerance (or any quantity that must be a finite number ≥ 0).
pub fn tolerance(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            number_text(value),
            "a finite number ≥ 0",
        ))
    }
}

/// A finite number > 0.
pub fn positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            number_text(value),
            "a finite number > 0",
        ))
    }
}

/// A probability, fraction or rate in `[0, 1]`.
pub fn unit_interval(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            number_text(value),
            "a number in [0, 1]",
        ))
    }
}

/// Any finite number.
pub fn finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::setting(name, number_text(value), "a finite number"))
    }
}

/// A count that bounds a loop the user waits on: at least `minimum` and at most `maximum`
/// (a larger one would run for hours without reporting), or an error naming `name` and the
/// range.
///
/// ```
/// use rlcontrol::validate::count_between;
/// assert_eq!(count_between("planning_steps", 10, 0, 100)?, 10);
/// let error = count_between("planning_steps", 1000, 0, 100).unwrap_err().to_string();
/// assert!(error.contains("planning_steps = 1000") && error.contains("0 to 100"), "{error}");
/// # Ok::<(), rlcontrol::Error>(())
/// ```
pub fn count_between(name: &str, value: usize, minimum: usize, maximum: usize) -> Result<usize> {
    if (minimum..=maximum).contains(&value) {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            value,
            &format!("an integer from {minimum} to {maximum}"),
        ))
    }
}

/// A count or limit of at least `minimum` (`max_iterations`, `runs`, `trials`, ...).
pub fn at_least(name: &str, value: usize, minimum: usize) -> Result<usize> {
    if value >= minimum {
        Ok(value)
    } else {
        Err(Error::setting(name, value, &format!("at least {minimum}")))
    }
}

/// An index below `count` (an action, a state).
pub fn index(name: &str, value: usize, count: usize, what: &str) -> Result<usize> {
    if value < count {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            value,
            &format!("an {what} index below {count}"),
        ))
    }
}

/// What a range `[low, high]` accepts, in words a person reads: `a number in [0, 1]`, or
/// `a finite number ≥ 0` when `high` is unbounded (infinite or `f64::MAX`, never printed as
/// its 309 digits); bounds with at most 12 significant digits.
///
/// ```
/// use rlcontrol::validate::range_text;
/// assert_eq!(range_text(0.0, 1.0), "a number in [0, 1]");
/// assert_eq!(range_text(0.0, f64::MAX), "a finite number ≥ 0");
/// assert_eq!(range_text(-10.0, 1e300), "a number in [-10, 1e300]");
/// ```
pub fn range_text(low: f64, high: f64) -> String {
    let unbounded = |v: f64| v.is_infinite() || v.abs() == f64::MAX;
    match (unbounded(low), unbounded(high)) {
        (true, true) => "a finite number".into(),
        (false, true) => format!("a finite number ≥ {}", number_text(low)),
        (true, false) => format!("a finite number ≤ {}", number_text(high)),
        (false, false) => format!("a number in [{}, {}]", number_text(low), number_text(high)),
    }
}

/// `value` exactly (the shortest decimal that reads back to it) as a person reads it: `0.25`,
/// `-3`, and exponents for very large and very small magnitudes (`1e300`, not 301 digits).
///
/// ```
/// use rlcontrol::validate::number_text;
/// assert_eq!(number_text(-3.0), "-3");
/// assert_eq!(number_text(1e300), "1e300");
/// assert_eq!(number_text(1.0000000000001), "1.0000000000001");
/// assert_eq!(number_text(f64::NAN), "NaN");
/// ```
pub fn number_text(value: f64) -> String {
    crate::error::exact_text(value)
}
