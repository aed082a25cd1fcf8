//! Action selection over a finite action set: greedy, ε-greedy and Boltzmann (softmax).
//!
//! - Greedy: `argmax_u Q(x,u)`, ties to the first action or broken uniformly at random.
//! - ε-greedy: with probability `ε` a uniformly random action, otherwise greedy.
//! - Boltzmann: `P(u | x) ∝ exp(Q(x,u)/τ)`, computed as `exp((Q(x,u) − max Q)/τ)` so that no
//!   term overflows; `τ = 0` is greedy.
//!
//! Every choice reports whether the action is greedy (has the maximal value), which Watkins'
//! Q(λ) needs to reset its traces after exploratory actions. Choosing allocates nothing.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{Counts, Schedule};
use crate::error::Result;
use crate::random::Rng;

/// An action and whether it is greedy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Choice {
    /// The action index.
    pub action: usize,
    /// Whether `Q(x, action)` is the maximum over actions.
    pub greedy: bool,
    /// Whether the action was drawn uniformly without looking at the values (the exploratory
    /// branch of ε-greedy): a choice the notes' cost model counts as free, where a greedy or
    /// Boltzmann choice evaluates `Q(x, ·)` for all `|U|` actions.
    pub uniform: bool,
}

/// How actions are chosen from their values.
///
/// ```
/// use rlcontrol::explore::{Counts, Exploration, Schedule};
/// let mut rng = rlcontrol::random::seeded(1);
/// let greedy = Exploration::Greedy { random_ties: false };
/// assert_eq!(greedy.choose(&[1.0, 3.0, 3.0], Counts::default(), &mut rng).action, 1);
/// let never = Exploration::EpsilonGreedy { epsilon: Schedule::constant(0.0), random_ties: false };
/// assert!(never.choose(&[0.0, 1.0], Counts::default(), &mut rng).greedy);
/// ```
///
/// In files, keywords and on the command line a bare number is ε-greedy with that constant
/// ε (ties to the first action): `exploration = 0.1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(
    remote = "Self",
    tag = "kind",
    rename_all = "kebab-case",
    deny_unknown_fields
)]
pub enum Exploration {
    /// Always greedy.
    Greedy {
        /// Break ties uniformly at random instead of taking the first action.
        #[serde(default)]
        random_ties: bool,
    },
    /// Random with probability `ε`, else greedy.
    EpsilonGreedy {
        /// The schedule of `ε`.
        epsilon: Schedule,
        /// Break ties of the greedy action uniformly at random.
        #[serde(default)]
        random_ties: bool,
    },
    /// Softmax of the values with temperature `τ`.
    Boltzmann {
        /// The schedule of `τ`.
        temperature: Schedule,
    },
}

impl Serialize for Exploration {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        Exploration::serialize(self, serializer)
    }
}

impl<'de> Deserialize<'de> for Exploration {
    /// A number (ε-greedy with that constant ε) or the tagged table.
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        deserializer.deserialize_any(super::shorthand::NumberOr::<Exploration>::new())
    }
}

impl super::shorthand::Shorthand for Exploration {
    const EXPECTING: &'static str = "a number (ε of ε-greedy) or an exploration table (a dict in \
         Python) whose `kind` is `greedy` (with `random_ties`), `epsilon-greedy` (`epsilon`, \
         `random_ties`) or `boltzmann` (`temperature`)";

    fn from_number(value: f64) -> Self {
        Exploration::epsilon_greedy(Schedule::constant(value))
    }

    fn from_table<'de, D: serde::Deserializer<'de>>(
        table: D,
    ) -> std::result::Result<Self, D::Error> {
        Exploration::deserialize(table)
    }
}

impl Exploration {
    /// ε-greedy with ties to the first action.
    pub fn epsilon_greedy(epsilon: Schedule) -> Self {
        Exploration::EpsilonGreedy {
            epsilon,
            random_ties: false,
        }
    }

    /// Checks the schedules: `ε ∈ [0, 1]`, `τ ≥ 0`.
    pub fn check(&self) -> Result<()> {
        match self {
            Exploration::Greedy { .. } => Ok(()),
            Exploration::EpsilonGreedy { epsilon, .. } => epsilon.check("epsilon", 0.0, 1.0),
            Exploration::Boltzmann { temperature } => {
                temperature.check("temperature", 0.0, f64::MAX)
            }
        }
    }

    /// Chooses an action from `values` (one per action, at least one).
    pub fn choose(&self, values: &[f64], counts: Counts, rng: &mut Rng) -> Choice {
        match *self {
            Exploration::Greedy { random_ties } => greedy(values, random_ties, rng),
            Exploration::EpsilonGreedy {
                epsilon,
                random_ties,
            } => {
                let epsilon = epsilon.value(counts);
                if epsilon > 0.0 && rng.random::<f64>() < epsilon {
                    let action = rng.random_range(0..values.len());
                    Choice {
                        action,
                        greedy: is_greedy(values, action),
                        uniform: true,
                    }
                } else {
                    greedy(values, random_ties, rng)
                }
            }
            Exploration::Boltzmann { temperature } => {
                let tau = temperature.value(counts);
                boltzmann(values, tau, rng)
            }
        }
    }
}

/// Whether `values[action]` is the maximum.
pub fn is_greedy(values: &[f64], action: usize) -> bool {
    values.iter().all(|&v| v <= values[action])
}

fn max(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// The greedy action, ties to the first or uniformly at random.
pub fn greedy(values: &[f64], random_ties: bool, rng: &mut Rng) -> Choice {
    let action = if random_ties {
        let best = max(values);
        let ties = values.iter().filter(|&&v| v == best).count();
        let pick = if ties > 1 {
            rng.random_range(0..ties)
        } else {
            0
        };
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| **v == best)
            .nth(pick)
            .map_or(0, |(u, _)| u)
    } else {
        crate::numeric::first_argmax(values)
    };
    Choice {
        action,
        greedy: true,
        uniform: false,
    }
}

/// The Boltzmann probabilities of `values` at temperature `tau` into `out` (greedy one-hot,
/// ties shared, when `tau = 0`).
pub fn boltzmann_probabilities(values: &[f64], tau: f64, out: &mut [f64]) {
    let best = max(values);
    if tau <= 0.0 {
        let ties = values.iter().filter(|&&v| v == best).count() as f64;
        for (p, &v) in out.iter_mut().zip(values) {
            *p = if v == best { 1.0 / ties } else { 0.0 };
        }
        return;
    }
    let mut total = 0.0;
    for (p, &v) in out.iter_mut().zip(values) {
        *p = ((v - best) / tau).exp();
        total += *p;
    }
    for p in out.iter_mut() {
        *p /= total;
    }
}

fn boltzmann(values: &[f64], tau: f64, rng: &mut Rng) -> Choice {
    let best = max(values);
    if tau <= 0.0 {
        return greedy(values, true, rng);
    }
    let total: f64 = values.iter().map(|&v| ((v - best) / tau).exp()).sum();
    let mut draw = rng.random::<f64>() * total;
    let mut action = values.len() - 1;
    for (u, &v) in values.iter().enumerate() {
        let weight = ((v - best) / tau).exp();
        if draw < weight {
            action = u;
            break;
        }
        draw -= weight;
    }
    Choice {
        action,
        greedy: is_greedy(values, action),
        uniform: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::seeded;

    #[test]
    fn epsilon_one_is_uniform() {
        let e = Exploration::epsilon_greedy(Schedule::constant(1.0));
        let mut rng = seeded(4);
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            counts[e
                .choose(&[5.0, 0.0, 0.0], Counts::default(), &mut rng)
                .action] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_000..11_000).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn boltzmann_is_stable_for_huge_values() {
        let e = Exploration::Boltzmann {
            temperature: Schedule::constant(1.0),
        };
        let mut rng = seeded(0);
        for _ in 0..100 {
            let c = e.choose(&[1e308, -1e308], Counts::default(), &mut rng);
            assert_eq!(c.action, 0);
        }
        let mut p = [0.0; 2];
        boltzmann_probabilities(&[1000.0, 1000.0 + 2f64.ln()], 1.0, &mut p);
        assert!((p[0] - 1.0 / 3.0).abs() < 1e-12 && (p[1] - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn boltzmann_frequencies_match_the_probabilities() {
        let values = [0.0, 1.0, 2.0];
        let mut p = [0.0; 3];
        boltzmann_probabilities(&values, 0.5, &mut p);
        let e = Exploration::Boltzmann {
            temperature: Schedule::constant(0.5),
        };
        let mut rng = seeded(9);
        let mut counts = [0.0; 3];
        let n = 100_000;
        for _ in 0..n {
            counts[e.choose(&values, Counts::default(), &mut rng).action] += 1.0;
        }
        for u in 0..3 {
            assert!(
                (counts[u] / n as f64 - p[u]).abs() < 0.01,
                "{counts:?} {p:?}"
            );
        }
    }

    #[test]
    fn random_ties_reach_every_tied_action() {
        let mut rng = seeded(2);
        let mut seen = [false; 3];
        for _ in 0..200 {
            seen[greedy(&[1.0, 0.0, 1.0], true, &mut rng).action] = true;
        }
        assert_eq!(seen, [true, false, true]);
    }

    #[test]
    fn exploratory_actions_are_flagged() {
        let e = Exploration::epsilon_greedy(Schedule::constant(1.0));
        let mut rng = seeded(3);
        for _ in 0..100 {
            let c = e.choose(&[1.0, 0.0], Counts::default(), &mut rng);
            assert_eq!(c.greedy, c.action == 0);
        }
    }
}
