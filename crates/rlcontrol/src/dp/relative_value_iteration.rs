//! Relative value iteration for the average reward (White 1963; Puterman 1994, §8.5.5), as
//! MDPToolbox's `RelativeValueIteration` runs it.
//!
//! Undiscounted: the model's `γ` is ignored and every backup uses `γ = 1`. From `V_0 = 0` and
//! the gain `g = 0`, each iteration computes `W(x) = max_u [r̄(x,u) + Σ_x' f̃(x,u,x') V(x')]`
//! with its first best action `h(x)`, shifts `W ← W − g`, and measures
//! `span(W − V) = max_x (W − V)(x) − min_x (W − V)(x)`. When the span is at most the tolerance
//! (or at the iteration limit) the average reward is estimated as `g + min_x (W − V)(x)` and the
//! iteration stops; otherwise `V ← W` and `g ← V(reference)` (the last state unless another is
//! given). On a unichain, aperiodic model the spans go to 0 and `g + min(W − V)` to the optimal
//! average reward per step; `V` holds the relative values (bias) up to a constant. On a
//! periodic model the spans need not shrink: the iteration then ends at its limit, with
//! `g + min(W − V)` a lower bound of the average reward.

use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper, span};
use crate::error::Result;
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings};

/// Settings of relative value iteration: `W = T_1 V − g`, stop when `span(W − V) ≤ tolerance`,
/// else `V ← W`, `g ← V(reference)`.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::mdp::FiniteMdpBuilder;
/// // State 0 earns 1 and stays or moves to 1 with probability 1/2; state 1 earns 3 and
/// // returns. The chain spends 2/3 of its time in 0: average reward 2/3 + 3/3 = 5/3, whatever
/// // the model's γ.
/// let mut b = FiniteMdpBuilder::new(2, 1);
/// b.transition(0, 0, 0, 0.5, 1.0).transition(0, 0, 1, 0.5, 1.0).transition(1, 0, 0, 1.0, 3.0);
/// let lazy_cycle = b.build(0.9).unwrap();
/// let result = RelativeValueIteration::default().solve(&lazy_cycle).unwrap();
/// assert!((result.average_reward - 5.0 / 3.0).abs() < 1e-9);
/// assert_eq!(result.termination, Termination::Converged);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RelativeValueIteration {
    /// The largest span of `W − V` that stops the iteration (≥ 0).
    pub tolerance: f64,
    /// Iteration limit (≥ 1).
    pub max_iterations: usize,
    /// The state whose value becomes the gain `g` after each iteration; `None` is the last
    /// state (MDPToolbox's choice).
    pub reference_state: Option<usize>,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
}

impl Default for RelativeValueIteration {
    fn default() -> Self {
        RelativeValueIteration {
            tolerance: 1e-9,
            max_iterations: 10_000,
            reference_state: None,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for RelativeValueIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

/// What relative value iteration returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct RelativeValueIterationResult {
    /// The relative values `W` of the last iteration (already shifted by the gain).
    pub v: Vec<f64>,
    /// The first best action of every state in the last iteration.
    pub policy: Vec<usize>,
    /// `g + min_x (W − V)(x)` of the last iteration: the average reward per step.
    pub average_reward: f64,
    /// Number of iterations performed.
    pub iterations: usize,
    /// `span(W − V)` per iteration.
    pub residuals: Vec<f64>,
    /// Converged, stopped by the iteration limit or by the observer.
    pub termination: Termination,
}

impl Solver<FiniteMdp> for RelativeValueIteration {
    type Output = RelativeValueIterationResult;

    /// Runs relative value iteration from `V_0 = 0`, `g = 0`, reporting `(k, span(W − V))`
    /// after every iteration.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<RelativeValueIterationResult> {
        let settings = self.checked()?;
        let states = mdp.num_states();
        let reference = match settings.reference_state {
            Some(x) => validate::index("reference_state", x, states, "state")?,
            None => states - 1,
        };
        let mut sweeper = Sweeper::from_values(mdp, vec![0.0; states]);
        let mut gain = 0.0;
        let mut average_reward = 0.0;
        let mut residuals = Vec::new();
        let mut termination = Termination::IterationLimit;
        while residuals.len() < settings.max_iterations {
            sweeper.sweep_discounted(mdp, Backup::Optimal, 1.0, settings.parallelism);
            for w in &mut sweeper.v {
                *w -= gain;
            }
            let change = sweeper.value_change();
            let variation = span(change);
            if !variation.is_finite() {
                sweeper.undo();
                termination = Termination::Diverged;
                break;
            }
            residuals.push(variation);
            average_reward = gain + change.0;
            gain = sweeper.v[reference];
            let flow = observer.on_iteration(&Iteration::new(
                residuals.len(),
                &[("variation", variation)],
            ));
            if variation <= settings.tolerance {
                termination = Termination::Converged;
                break;
            }
            if flow.is_break() {
                termination = Termination::Stopped;
                break;
            }
        }
        let mut policy = vec![0; states];
        sweeper.greedy_into(mdp, &mut policy);
        Ok(RelativeValueIterationResult {
            v: sweeper.v,
            policy,
            average_reward,
            iterations: residuals.len(),
            residuals,
            termination,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::FiniteMdpBuilder;
    use crate::systems::forest;

    #[test]
    fn a_lazy_two_state_cycle_by_hand() {
        // 0 earns 1 and stays or moves to 1 (1/2 each); 1 earns 3 and returns to 0. Reference
        // state 1.
        // k=1: T V = (1, 3), W − V = (1, 3): span 2, estimate 0 + 1 = 1; g ← 3.
        // k=2: T V = (1 + 1/2 + 3/2, 3 + 1) = (3, 4), W = (0, 1), W − V = (−1, −2): span 1,
        //      estimate 3 − 2 = 1; g ← 1.
        // k=3: T V = (1 + 0 + 1/2, 3 + 0) = (1.5, 3), W = (0.5, 2), W − V = (0.5, 1): span 1/2,
        //      estimate 1 + 0.5 = 1.5; g ← 2. The spans halve from there on, and the estimate
        //      goes to the average reward 2/3 · 1 + 1/3 · 3 = 5/3.
        let mut b = FiniteMdpBuilder::new(2, 1);
        b.transition(0, 0, 0, 0.5, 1.0)
            .transition(0, 0, 1, 0.5, 1.0)
            .transition(1, 0, 0, 1.0, 3.0);
        let lazy = b.build(0.5).unwrap();
        let run = |k| {
            RelativeValueIteration {
                max_iterations: k,
                ..RelativeValueIteration::default()
            }
            .solve(&lazy)
            .unwrap()
        };
        let first = run(1);
        assert_eq!(
            (first.v.clone(), first.average_reward),
            (vec![1.0, 3.0], 1.0)
        );
        let second = run(2);
        assert_eq!(
            (second.v.clone(), second.average_reward),
            (vec![0.0, 1.0], 1.0)
        );
        let third = run(3);
        assert_eq!(
            (third.v.clone(), third.average_reward),
            (vec![0.5, 2.0], 1.5)
        );
        assert_eq!(third.residuals, vec![2.0, 1.0, 0.5]);
        assert_eq!(third.termination, Termination::IterationLimit);
        let done = RelativeValueIteration::default().solve(&lazy).unwrap();
        assert_eq!(done.termination, Termination::Converged);
        assert!((done.average_reward - 5.0 / 3.0).abs() < 1e-9);
        // The model's γ plays no part.
        let undiscounted = RelativeValueIteration::default()
            .solve(&lazy.with_gamma(1.0).unwrap())
            .unwrap();
        assert_eq!(undiscounted, done);
    }

    #[test]
    fn a_periodic_cycle_does_not_converge() {
        // 0 → 1 earns 1, 1 → 0 earns 3: period 2, the spans stay at 2 and the estimate is the
        // lower bound min(T V − V) = 1 of the average reward 2.
        let mut b = FiniteMdpBuilder::new(2, 1);
        b.transition(0, 0, 1, 1.0, 1.0)
            .transition(1, 0, 0, 1.0, 3.0);
        let cycle = b.build(0.9).unwrap();
        let result = RelativeValueIteration {
            max_iterations: 20,
            ..RelativeValueIteration::default()
        }
        .solve(&cycle)
        .unwrap();
        assert_eq!(result.residuals, vec![2.0; 20]);
        assert_eq!(result.average_reward, 1.0);
        assert_eq!(result.termination, Termination::IterationLimit);
    }

    #[test]
    fn mdptoolbox_docstring_values() {
        // RelativeValueIteration(P, R) on forest(): average reward 3.24, policy (0, 0, 0),
        // 4 iterations with ε = 0.01.
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let rvi = RelativeValueIteration {
            tolerance: 0.01,
            ..RelativeValueIteration::default()
        }
        .solve(&forest)
        .unwrap();
        assert!((rvi.average_reward - 3.24).abs() < 1e-12);
        assert_eq!((rvi.policy.clone(), rvi.iterations), (vec![0, 0, 0], 4));
        // The two-state example: V = (10, 3.885235246411831), average reward
        // 3.8852352464118312, policy (1, 0), 29 iterations.
        let mut b = FiniteMdpBuilder::new(2, 2);
        b.transition(0, 0, 0, 0.5, 5.0)
            .transition(0, 0, 1, 0.5, 5.0)
            .transition(0, 1, 1, 1.0, 10.0)
            .transition(1, 0, 0, 0.8, -1.0)
            .transition(1, 0, 1, 0.2, -1.0)
            .transition(1, 1, 0, 0.1, 2.0)
            .transition(1, 1, 1, 0.9, 2.0);
        let small = b.build(0.9).unwrap();
        let rvi = RelativeValueIteration {
            tolerance: 0.01,
            ..RelativeValueIteration::default()
        }
        .solve(&small)
        .unwrap();
        assert_eq!((rvi.policy.clone(), rvi.iterations), (vec![1, 0], 29));
        assert!((rvi.average_reward - 3.885235246411831).abs() < 1e-12);
        assert!((rvi.v[0] - 10.0).abs() < 1e-12 && (rvi.v[1] - 3.885235246411831).abs() < 1e-12);
    }

    #[test]
    fn the_reference_state_is_checked() {
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let bad = RelativeValueIteration {
            reference_state: Some(3),
            ..RelativeValueIteration::default()
        };
        let message = bad.solve(&forest).unwrap_err().to_string();
        assert!(message.contains("reference_state"), "{message}");
        // Another reference changes V by a constant, not the average reward or the policy.
        let last = RelativeValueIteration::default().solve(&forest).unwrap();
        let first = RelativeValueIteration {
            reference_state: Some(0),
            ..RelativeValueIteration::default()
        }
        .solve(&forest)
        .unwrap();
        assert!((last.average_reward - first.average_reward).abs() < 1e-9);
        assert_eq!(last.policy, first.policy);
    }
}
