//! Schedules for the learning rate `α`, the exploration probability `ε`, the Boltzmann
//! temperature `τ` and the Gaussian exploration width `σ`.
//!
//! A schedule maps a count `k` (steps, trials, or visits of the state or state-action pair
//! concerned, counted from 0 before the current one) to a value:
//!
//! - `Constant`: `c`;
//! - `Inverse`: `c / (1 + k/s)^p` — with `p = 1`, `s = 1` and `per = Visit` the sample
//!   average `α = 1/N(x,u)`; `1/2 < p ≤ 1` satisfies the stochastic-approximation conditions,
//!   and the scale `s` (default 1) delays the decay (search, then converge);
//! - `Exponential`: `max(minimum, c · d^k)`, e.g. `α = ε = 1` multiplied by 0.99 at the end of
//!   every trial is `Exponential { initial: 1, decay: 0.99, per: Trial }`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// What a schedule counts.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Counter {
    /// Steps taken since learning started.
    #[default]
    Step,
    /// Trials (episodes) completed.
    Trial,
    /// Previous visits of the state (for `ε`, `τ`) or state-action pair (for `α`).
    Visit,
}

/// The counts a schedule may use, all from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// Steps taken since learning started.
    pub steps: u64,
    /// Trials completed.
    pub trials: u64,
    /// Previous visits of the state or pair concerned.
    pub visits: u64,
}

impl Counts {
    fn get(&self, counter: Counter) -> u64 {
        match counter {
            Counter::Step => self.steps,
            Counter::Trial => self.trials,
            Counter::Visit => self.visits,
        }
    }
}

/// A value that changes with steps, trials or visits.
///
/// ```
/// use rlcontrol::explore::{Counter, Counts, Schedule};
/// let alpha = Schedule::Exponential { initial: 1.0, decay: 0.99, minimum: 0.0, per: Counter::Trial };
/// assert_eq!(alpha.value(Counts { trials: 2, ..Counts::default() }), 0.99 * 0.99);
/// let average = Schedule::Inverse { initial: 1.0, power: 1.0, scale: 1.0, per: Counter::Visit };
/// assert_eq!(average.value(Counts { visits: 3, ..Counts::default() }), 0.25);
/// ```
///
/// In files, keywords and on the command line a bare number is the constant schedule:
/// `alpha = 0.1` is `alpha = { kind = "constant", value = 0.1 }`.
///
/// ```
/// use rlcontrol::explore::Schedule;
/// let short: Schedule = serde_json::from_str("0.25").unwrap();
/// assert_eq!(short, Schedule::constant(0.25));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(
    remote = "Self",
    tag = "kind",
    rename_all = "kebab-case",
    deny_unknown_fields
)]
pub enum Schedule {
    /// `c` always.
    Constant {
        /// The value `c`.
        value: f64,
    },
    /// `c / (1 + k/s)^p`.
    Inverse {
        /// The value `c` at `k = 0`.
        initial: f64,
        /// The power `p > 0`.
        #[serde(default = "one")]
        power: f64,
        /// The scale `s > 0` of the count.
        #[serde(default = "one")]
        scale: f64,
        /// What `k` counts.
        #[serde(default)]
        per: Counter,
    },
    /// `max(minimum, c · d^k)`.
    Exponential {
        /// The value `c` at `k = 0`.
        initial: f64,
        /// The factor `d ∈ (0, 1]` applied per count.
        decay: f64,
        /// The floor of the value.
        #[serde(default)]
        minimum: f64,
        /// What `k` counts.
        #[serde(default)]
        per: Counter,
    },
}

fn one() -> f64 {
    1.0
}

impl Serialize for Schedule {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        Schedule::serialize(self, serializer)
    }
}

impl<'de> Deserialize<'de> for Schedule {
    /// A number (the constant schedule) or the tagged table.
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        deserializer.deserialize_any(crate::explore::shorthand::NumberOr::<Schedule>::new())
    }
}

impl crate::explore::shorthand::Shorthand for Schedule {
    const EXPECTING: &'static str = "a number (a constant schedule) or a schedule table (a dict \
         in Python) whose `kind` is `constant` (with `value`), `inverse` (`initial`, `power`, \
         `scale`, `per`) or `exponential` (`initial`, `decay`, `minimum`, `per`)";

    fn from_number(value: f64) -> Self {
        Schedule::constant(value)
    }

    fn from_table<'de, D: serde::Deserializer<'de>>(
        table: D,
    ) -> std::result::Result<Self, D::Error> {
        Schedule::deserialize(table)
    }
}

impl Schedule {
    /// A constant schedule.
    pub fn constant(value: f64) -> Self {
        Schedule::Constant { value }
    }

    /// `initial · decay^k` with `k` counted `per` steps, trials or visits (no floor): e.g.
    /// Ex. 5.1's `α = ε = 1` multiplied by 0.99 at the end of every trial is
    /// `Schedule::exponential(1.0, 0.99, Counter::Trial)`.
    pub fn exponential(initial: f64, decay: f64, per: Counter) -> Self {
        Schedule::Exponential {
            initial,
            decay,
            minimum: 0.0,
            per,
        }
    }

    /// Its value at `k = 0`.
    pub fn initial(&self) -> f64 {
        match *self {
            Schedule::Constant { value } => value,
            Schedule::Inverse { initial, .. } | Schedule::Exponential { initial, .. } => initial,
        }
    }

    /// The same schedule starting from `value` (what `--alpha`, `--epsilon` and `--sigma`
    /// set on the command line).
    ///
    /// ```
    /// use rlcontrol::explore::{Counter, Schedule};
    /// let alpha = Schedule::exponential(0.2, 0.995, Counter::Trial).with_initial(0.5);
    /// assert_eq!(alpha, Schedule::exponential(0.5, 0.995, Counter::Trial));
    /// assert_eq!(Schedule::constant(0.1).with_initial(0.3), Schedule::constant(0.3));
    /// ```
    pub fn with_initial(self, value: f64) -> Self {
        match self {
            Schedule::Constant { .. } => Schedule::Constant { value },
            Schedule::Inverse {
                power, scale, per, ..
            } => Schedule::Inverse {
                initial: value,
                power,
                scale,
                per,
            },
            Schedule::Exponential {
                decay,
                minimum,
                per,
                ..
            } => Schedule::Exponential {
                initial: value,
                decay,
                minimum,
                per,
            },
        }
    }

    /// From its initial value, multiplied by `decay` after every trial (with the floor of an
    /// exponential schedule kept): what `--alpha-decay` and `--epsilon-decay` set.
    pub fn decaying(self, decay: f64) -> Self {
        let minimum = match self {
            Schedule::Exponential { minimum, .. } => minimum,
            _ => 0.0,
        };
        Schedule::Exponential {
            initial: self.initial(),
            decay,
            minimum,
            per: Counter::Trial,
        }
    }

    /// The value at `counts`.
    pub fn value(&self, counts: Counts) -> f64 {
        match *self {
            Schedule::Constant { value } => value,
            Schedule::Inverse {
                initial,
                power,
                scale,
                per,
            } => {
                let k = counts.get(per) as f64 / scale;
                if power == 1.0 {
                    initial / (1.0 + k)
                } else {
                    initial / (1.0 + k).powf(power)
                }
            }
            Schedule::Exponential {
                initial,
                decay,
                minimum,
                per,
            } => (initial * decay.powf(counts.get(per) as f64)).max(minimum),
        }
    }

    /// The counter the schedule uses (`None` for a constant).
    pub fn counter(&self) -> Option<Counter> {
        match self {
            Schedule::Constant { .. } => None,
            Schedule::Inverse { per, .. } | Schedule::Exponential { per, .. } => Some(*per),
        }
    }

    /// The largest value the schedule takes.
    pub fn maximum(&self) -> f64 {
        match *self {
            Schedule::Constant { value } => value,
            Schedule::Inverse { initial, .. } => initial,
            Schedule::Exponential {
                initial, minimum, ..
            } => initial.max(minimum),
        }
    }

    /// Checks that every value lies in `[low, high]`; `name` is the setting (`alpha`, ...).
    pub fn check(&self, name: &str, low: f64, high: f64) -> Result<()> {
        let bad = |what: &str, v: f64, expected: &str| {
            Err(Error::setting(
                &format!("{name} {what}"),
                crate::validate::number_text(v),
                expected,
            ))
        };
        let range = crate::validate::range_text(low, high);
        match *self {
            Schedule::Constant { value } => {
                if !(value.is_finite() && (low..=high).contains(&value)) {
                    return bad("value", value, &range);
                }
            }
            Schedule::Inverse {
                initial,
                power,
                scale,
                ..
            } => {
                if !(initial.is_finite() && (low..=high).contains(&initial)) {
                    return bad("initial", initial, &range);
                }
                if !(power.is_finite() && power > 0.0) {
                    return bad("power", power, "a finite number > 0");
                }
                if !(scale.is_finite() && scale > 0.0) {
                    return bad("scale", scale, "a finite number > 0");
                }
            }
            Schedule::Exponential {
                initial,
                decay,
                minimum,
                ..
            } => {
                if !(initial.is_finite() && (low..=high).contains(&initial)) {
                    return bad("initial", initial, &range);
                }
                if !(decay.is_finite() && decay > 0.0 && decay <= 1.0) {
                    return bad("decay", decay, "a number in (0, 1]");
                }
                if !(minimum.is_finite() && (low..=high).contains(&minimum)) {
                    return bad("minimum", minimum, &range);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_follow_the_formulas() {
        let counts = |k| Counts {
            steps: k,
            trials: k,
            visits: k,
        };
        assert_eq!(Schedule::constant(0.3).value(counts(9)), 0.3);
        let inverse = Schedule::Inverse {
            initial: 2.0,
            power: 0.5,
            scale: 1.0,
            per: Counter::Step,
        };
        assert_eq!(inverse.value(counts(3)), 1.0);
        let slow = Schedule::Inverse {
            initial: 1.0,
            power: 1.0,
            scale: 100.0,
            per: Counter::Visit,
        };
        assert_eq!(slow.value(counts(300)), 0.25);
        let floor = Schedule::Exponential {
            initial: 1.0,
            decay: 0.5,
            minimum: 0.2,
            per: Counter::Trial,
        };
        assert_eq!(floor.value(counts(1)), 0.5);
        assert_eq!(floor.value(counts(5)), 0.2);
    }

    #[test]
    fn bad_values_are_rejected() {
        assert!(Schedule::constant(-0.1).check("alpha", 0.0, 1.0).is_err());
        assert!(
            Schedule::constant(f64::NAN)
                .check("alpha", 0.0, 1.0)
                .is_err()
        );
        let decay = Schedule::Exponential {
            initial: 1.0,
            decay: 1.5,
            minimum: 0.0,
            per: Counter::Step,
        };
        assert!(
            decay
                .check("epsilon", 0.0, 1.0)
                .unwrap_err()
                .to_string()
                .contains("epsilon decay")
        );
        assert!(Schedule::constant(0.5).check("alpha", 0.0, 1.0).is_ok());
    }

    #[test]
    fn reads_from_toml_style_json() {
        let s: Schedule = serde_json::from_str(
            r#"{"kind": "exponential", "initial": 1, "decay": 0.99, "per": "trial"}"#,
        )
        .unwrap();
        assert_eq!(
            s,
            Schedule::Exponential {
                initial: 1.0,
                decay: 0.99,
                minimum: 0.0,
                per: Counter::Trial
            }
        );
        assert!(serde_json::from_str::<Schedule>(r#"{"kind": "constant", "valeu": 1}"#).is_err());
    }
}
