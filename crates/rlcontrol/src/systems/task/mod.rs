//! Task criteria: what a controller of each continuous system is for, judged on one
//! closed-loop rollout of a policy from the system's test state ([`TaskCriterion::judge`] on a
//! [`TrajectoryRecord`]). A discounted return within 5% of a reference is no such test: over
//! 600 steps at `Ts = 5 ms` with `γ = 0.98` the rewards after the first second weigh 1.8% of
//! the return, so a pendulum that spins through the top can be within the band, and a DC motor
//! that ends at `(0.16, 0)` instead of the reference's `(0.10, 0.007)` loses little return.
//!
//! Each system's preset names its criterion ([`ContinuousPreset::task`]); the rollout it judges
//! has at least [`TaskCriterion::steps`] steps:
//!
//! - DC motor, *settled near 0*: `|α| < 0.15` rad and `|α̇| < 0.5` rad/s at the end of 300
//!   steps (1.5 s). The fuzzy-Q-iteration reference (101 × 101) ends at `(0.10, 0.007)`.
//! - Pendulum, *upright and slow over the last second*: `|wrap(α)| < 0.3` rad and
//!   `|α̇| < 2` rad/s at each of the last 200 states (1 s) of 600 steps (3 s); `α = 0` is
//!   upright, the test state `[−π, 0]` hangs down. The fuzzy-Q-iteration reference ends at
//!   `(−0.22, 0.05)`.
//! - Car on the hill, *reaches the top*: the `+1` terminal reward within 100 steps (10 s);
//!   the fastest swing-up from `[−0.5, 0]` takes 19.
//! - Cart-pole, *balances 500 steps*: Gymnasium's failure bounds (`|x| ≤ 2.4` m,
//!   `|θ| ≤ 12°`) hold for its 500-step time limit.
//! - Mountain car, *reaches the goal*: `p ≥ 0.5`, `v ≥ 0` within Gymnasium's 200 steps.
//! - Acrobot, *swings the tip above the bar*: `−cos θ₁ − cos(θ₁ + θ₂) > 1` within
//!   Gymnasium's 500 steps.
//! - Robot arm, *settled at rest at 0*: the motor's bounds per joint, `|wrap(α₁)|, |wrap(α₂)|
//!   < 0.15` rad and `|α̇₁|, |α̇₂| < 0.5` rad/s at the end of 100 steps (5 s). Optimistic
//!   planning (Alg. 3.6, n = 200) ends at `(−0.006, 0.02, −0.03, −0.27)`; fuzzy Q-iteration
//!   on the preset's 7⁴ grid does not settle (it ends at `α₁ = 1.66` rad).
//! - Double integrator, *settled near 0*: `|p| < 0.1` (10% of the range) and `|v| < 0.05`
//!   (half the velocity change `Ts u_max` of one bang-bang step) at the end of 100 steps
//!   (10 s). Fuzzy Q-iteration (41 × 21) ends at `(−0.06, 0)`, optimistic planning (n = 200) at
//!   `(−0.09, 0)`.
//!
//! [`ContinuousPreset::task`]: super::ContinuousPreset::task

use serde::{Deserialize, Serialize};

use super::wrap_angle;
use crate::data::TrajectoryRecord;

/// A bound on the magnitude of one state coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct StateBound {
    /// The coordinate's index in the state.
    pub coordinate: usize,
    /// Its symbol in texts (`α`, `α̇`).
    pub symbol: &'static str,
    /// Its unit (`rad`), empty for none.
    pub unit: &'static str,
    /// The bound on `|x_i|`.
    pub limit: f64,
    /// Whether `x_i` is an angle, wrapped to `[−π, π)` before it is compared.
    pub angle: bool,
}

impl StateBound {
    /// The bound `|x_coordinate| < limit` (or `≤`, as the rule says).
    pub fn new(coordinate: usize, symbol: &'static str, unit: &'static str, limit: f64) -> Self {
        StateBound {
            coordinate,
            symbol,
            unit,
            limit,
            angle: false,
        }
    }

    /// The same bound on the angle wrapped to `[−π, π)`.
    pub fn wrapped(self) -> Self {
        StateBound {
            angle: true,
            ..self
        }
    }

    /// `|x_i|` (wrapped for an angle; NaN when the state has no such coordinate).
    pub fn magnitude(&self, x: &[f64]) -> f64 {
        let v = x.get(self.coordinate).copied().unwrap_or(f64::NAN);
        if self.angle { wrap_angle(v) } else { v }.abs()
    }

    /// Whether `|x_i| < limit` (false for NaN).
    fn holds_strictly(&self, x: &[f64]) -> bool {
        self.magnitude(x) < self.limit
    }

    /// Whether `|x_i| ≤ limit` (false for NaN).
    fn holds(&self, x: &[f64]) -> bool {
        self.magnitude(x) <= self.limit
    }

    fn name(&self) -> String {
        if self.angle {
            format!("|wrapped {}|", self.symbol)
        } else {
            format!("|{}|", self.symbol)
        }
    }

    fn text(&self, relation: &str) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{} {relation} {}{unit}", self.name(), threshold(self.limit))
    }
}

/// A goal region of the state space.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Goal {
    /// Each listed coordinate at least its value: `(index, symbol, value)` (the mountain car's
    /// `p ≥ 0.5`, `v ≥ 0`).
    AtLeast(Vec<(usize, &'static str, f64)>),
    /// The acrobot's free end above the bar: `−cos θ₁ − cos(θ₁ + θ₂) > height` with the state
    /// `(θ₁, θ₂, …)`.
    TipAbove {
        /// The bar's height over the pivot (1, one link length).
        height: f64,
    },
}

impl Goal {
    /// Whether `x` is in the goal.
    pub fn contains(&self, x: &[f64]) -> bool {
        let at = |i: usize| x.get(i).copied().unwrap_or(f64::NAN);
        match self {
            Goal::AtLeast(bounds) => bounds.iter().all(|&(i, _, value)| at(i) >= value),
            Goal::TipAbove { height } => -at(0).cos() - (at(0) + at(1)).cos() > *height,
        }
    }

    fn text(&self) -> String {
        match self {
            Goal::AtLeast(bounds) => and(bounds
                .iter()
                .map(|&(_, symbol, value)| format!("{symbol} ≥ {}", threshold(value)))),
            Goal::TipAbove { height } => format!("−cos θ₁ − cos(θ₁ + θ₂) > {}", threshold(*height)),
        }
    }
}

/// How a rollout is judged.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TaskRule {
    /// Every bound holds strictly (`|x_i| < limit`) in the last state of the rollout.
    SettledAtEnd {
        /// The bounds.
        bounds: Vec<StateBound>,
    },
    /// Every bound holds strictly in each of the last `window` states (the rollout longer than
    /// that).
    HeldOver {
        /// The states judged, counted back from the last.
        window: usize,
        /// Their duration (s), for texts.
        seconds: f64,
        /// The bounds.
        bounds: Vec<StateBound>,
    },
    /// One of the first `within` rewards is at least `reward` (the car's `+1` at the top).
    Reward {
        /// The least reward.
        reward: f64,
        /// The steps it must come within.
        within: usize,
    },
    /// The rollout lasts `steps` steps and no state `x_1 … x_steps` fails: a failure is
    /// `|x_i| > limit` for one of the bounds (Gymnasium's cart-pole).
    Survives {
        /// The steps to survive.
        steps: usize,
        /// The failure bounds.
        failure: Vec<StateBound>,
    },
    /// One of the states `x_0 … x_within` is in the goal.
    ReachesGoal {
        /// The goal.
        goal: Goal,
        /// The steps it must be reached within.
        within: usize,
    },
}

/// A system's task criterion: its name, its rule with the thresholds, and the length of the
/// rollout it needs.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TaskCriterion {
    /// What it asks, in a few words (`settled near 0`).
    pub name: &'static str,
    /// The rule and its thresholds.
    pub rule: TaskRule,
    /// The least number of steps of the rollout it judges (experiments roll the final policy
    /// out for at least this many).
    pub steps: usize,
}

/// The verdict of a [`TaskCriterion`] on one rollout.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TaskOutcome {
    /// Whether the rollout meets the criterion.
    pub met: bool,
    /// What was measured: `ends at (0.10, 0.007)`, `fails at step 87 …`.
    pub detail: String,
}

impl TaskOutcome {
    fn new(met: bool, detail: String) -> Self {
        TaskOutcome { met, detail }
    }
}

impl TaskCriterion {
    /// A criterion from its parts.
    pub fn new(name: &'static str, rule: TaskRule, steps: usize) -> Self {
        TaskCriterion { name, rule, steps }
    }

    /// The thresholds in words: `|α| < 0.15 rad and |α̇| < 0.5 rad/s at the end of the rollout`.
    pub fn thresholds(&self) -> String {
        match &self.rule {
            TaskRule::SettledAtEnd { bounds } => format!(
                "{} at the end of the rollout",
                and(bounds.iter().map(|b| b.text("<")))
            ),
            TaskRule::HeldOver {
                seconds, bounds, ..
            } => format!(
                "{} at every step of the last {} s",
                and(bounds.iter().map(|b| b.text("<"))),
                threshold(*seconds)
            ),
            TaskRule::Reward { reward, within } => {
                format!("a reward of {} within {within} steps", threshold(*reward))
            }
            TaskRule::Survives { steps, failure } => format!(
                "{} for {steps} steps",
                and(failure.iter().map(|b| b.text("≤")))
            ),
            TaskRule::ReachesGoal { goal, within } => {
                format!("{} within {within} steps", goal.text())
            }
        }
    }

    /// The name with the thresholds: `settled near 0 (|α| < 0.15 rad and …)`.
    pub fn describe(&self) -> String {
        format!("{} ({})", self.name, self.thresholds())
    }

    /// Judges the rollout `record` (from the test state): met or not, with what was measured.
    pub fn judge(&self, record: &TrajectoryRecord) -> TaskOutcome {
        let states: Vec<&[f64]> = record.state_rows().collect();
        let Some(&last) = states.last() else {
            return TaskOutcome::new(false, "no trajectory".into());
        };
        let ends = format!("ends at {}", point(last));
        match &self.rule {
            TaskRule::SettledAtEnd { bounds } => {
                let outside: Vec<String> = bounds
                    .iter()
                    .filter(|b| !b.holds_strictly(last))
                    .map(|b| format!("{} = {}", b.name(), short(b.magnitude(last))))
                    .collect();
                if outside.is_empty() {
                    TaskOutcome::new(true, ends)
                } else {
                    TaskOutcome::new(false, format!("{ends}; outside: {}", outside.join(", ")))
                }
            }
            TaskRule::HeldOver {
                window,
                seconds,
                bounds,
            } => {
                if states.len() <= *window {
                    return TaskOutcome::new(
                        false,
                        format!(
                            "the rollout of {} steps is shorter than {} s; {ends}",
                            record.steps(),
                            threshold(*seconds)
                        ),
                    );
                }
                let tail = &states[states.len() - window..];
                let worst: Vec<f64> = bounds
                    .iter()
                    .map(|b| {
                        tail.iter().map(|x| b.magnitude(x)).fold(0.0, |m: f64, v| {
                            if m.is_nan() || v.is_nan() {
                                f64::NAN
                            } else {
                                m.max(v)
                            }
                        })
                    })
                    .collect();
                let met = bounds.iter().zip(&worst).all(|(b, &w)| w < b.limit);
                let maxima = and(bounds
                    .iter()
                    .zip(&worst)
                    .map(|(b, &w)| format!("{} {}", b.name(), short(w))));
                TaskOutcome::new(
                    met,
                    format!(
                        "{ends}; largest over the last {} s: {maxima}",
                        threshold(*seconds)
                    ),
                )
            }
            TaskRule::Reward { reward, within } => {
                match record
                    .rewards
                    .iter()
                    .take(*within)
                    .position(|r| r >= reward)
                {
                    Some(k) => TaskOutcome::new(true, format!("at step {}, {ends}", k + 1)),
                    None => TaskOutcome::new(
                        false,
                        format!(
                            "no reward of {} within {within} steps; {ends} after {} steps",
                            threshold(*reward),
                            record.steps()
                        ),
                    ),
                }
            }
            TaskRule::Survives { steps, failure } => {
                let failed = states
                    .iter()
                    .enumerate()
                    .skip(1)
                    .take(*steps)
                    .find(|(_, x)| failure.iter().any(|b| !b.holds(x)));
                match failed {
                    Some((k, x)) => {
                        TaskOutcome::new(false, format!("fails at step {k} at {}", point(x)))
                    }
                    None if record.steps() >= *steps => {
                        TaskOutcome::new(true, format!("{steps} steps without failing, {ends}"))
                    }
                    None => TaskOutcome::new(
                        false,
                        format!(
                            "the rollout stops after {} of {steps} steps",
                            record.steps()
                        ),
                    ),
                }
            }
            TaskRule::ReachesGoal { goal, within } => {
                match states
                    .iter()
                    .take(within + 1)
                    .position(|x| goal.contains(x))
                {
                    Some(k) => TaskOutcome::new(
                        true,
                        format!("at the goal at step {k}, at {}", point(states[k])),
                    ),
                    None => TaskOutcome::new(
                        false,
                        format!("not at the goal within {within} steps; {ends}"),
                    ),
                }
            }
        }
    }
}

/// `a`, `a and b`, `a, b and c`.
fn and(items: impl Iterator<Item = String>) -> String {
    let items: Vec<String> = items.collect();
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// A state as `(x_1, x_2, …)` in short numbers.
fn point(x: &[f64]) -> String {
    let coordinates: Vec<String> = x.iter().map(|&v| short(v)).collect();
    format!("({})", coordinates.join(", "))
}

/// A measured number for texts, to two decimals or three significant digits: `0.10`,
/// `0.05`, `0.007`, `43.4`, and `0` below `5e-4` in magnitude (what three decimals show).
fn short(v: f64) -> String {
    let a = v.abs();
    if a < 5e-4 {
        "0".into()
    } else if !v.is_finite() || a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 0.01 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

/// A threshold as given (`0.15`, `2`), or [`short`] when it has more digits (12° in rad).
fn threshold(v: f64) -> String {
    if (v * 1000.0).round() / 1000.0 == v {
        format!("{v}")
    } else {
        short(v)
    }
}

#[cfg(test)]
mod tests;
