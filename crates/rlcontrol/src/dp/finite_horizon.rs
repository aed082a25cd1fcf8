//! Backward induction over a finite horizon (Bellman 1957; Puterman 1994, §4.5), laid out as
//! MDPToolbox's `FiniteHorizon`.
//!
//! With `N` stages and terminal values `V_N = h_T` (default 0), for `n = N−1, …, 0`:
//! `V_n(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V_{n+1}(x')]` and `h_n(x)` its first best action.
//! The model's `γ` discounts every stage (terminal values included), and `γ = 1` is the plain
//! sum of the rewards over the horizon. Each stage is one optimality sweep of the kernel, so the
//! stages from `V_N` are exactly the Q-iteration sweeps from `Q` with `max_u Q = V_N`.

use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper, sup_norm};
use super::value_iteration::{check_values, values_for};
use crate::error::Result;
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings};

/// Settings of finite-horizon backward induction: `V_N = h_T`,
/// `V_n(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V_{n+1}(x')]` for `n = N−1 … 0`.
///
/// ```
/// use rlcontrol::prelude::*;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = FiniteHorizon { horizon: 2, ..FiniteHorizon::default() }.solve(&robot).unwrap();
/// // Two steps to go: the 5 of the right end reaches state 3, halved.
/// assert_eq!(result.v[0], vec![0.0, 1.0, 0.5, 2.5, 5.0, 0.0]);
/// assert_eq!(result.v[1], vec![0.0, 1.0, 0.0, 0.0, 5.0, 0.0]);
/// assert_eq!(result.v[2], vec![0.0; 6]);
/// assert_eq!(result.policy[0][3], 1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FiniteHorizon {
    /// `N`, the number of stages (≥ 1).
    pub horizon: usize,
    /// `V_N`, one value per state; `None` is 0.
    pub terminal_values: Option<Vec<f64>>,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
}

impl Default for FiniteHorizon {
    fn default() -> Self {
        FiniteHorizon {
            horizon: 10,
            terminal_values: None,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for FiniteHorizon {
    fn check(&self) -> Result<()> {
        validate::at_least("horizon", self.horizon, 1)?;
        check_values("terminal_values", self.terminal_values.as_deref())
    }
}

/// What backward induction returns. Stage-major: `v[n][x]` is `V_n(x)` and `policy[n][x]` is
/// `h_n(x)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct FiniteHorizonResult {
    /// `V_0, …, V_N` (`N + 1` vectors). When the observer stopped the run, the stages not
    /// computed (the first ones) are empty vectors.
    pub v: Vec<Vec<f64>>,
    /// `h_0, …, h_{N−1}` (`N` vectors; empty for the stages not computed).
    pub policy: Vec<Vec<usize>>,
    /// Number of stages computed (`N` unless stopped).
    pub stages: usize,
    /// `‖V_n − V_{n+1}‖∞` for every stage computed, in the order computed (`n = N−1` first).
    pub residuals: Vec<f64>,
    /// The cost of one Q-iteration sweep per stage: `stages · |X||U| (2+|U|)` function
    /// evaluations.
    pub evaluations: u64,
    /// [`Termination::Converged`] when every stage is computed, [`Termination::Stopped`] when
    /// the observer stopped the run, [`Termination::Diverged`] when the values of a stage
    /// overflowed (that stage and the earlier ones are left empty).
    pub termination: Termination,
}

impl Solver<FiniteMdp> for FiniteHorizon {
    type Output = FiniteHorizonResult;

    /// Computes the stages backwards, reporting `(k, ‖V_{N−k} − V_{N−k+1}‖∞)` after the `k`-th.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<FiniteHorizonResult> {
        let settings = self.checked()?;
        let n = settings.horizon;
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        // Every stage keeps its values and its policy.
        crate::memory::ensure(
            "horizon",
            n,
            crate::memory::Size::of(n.saturating_add(1), states).times(16),
        )?;
        let terminal = values_for(
            mdp,
            "terminal_values",
            settings.terminal_values.as_deref(),
            0.0,
        )?;
        let mut v = vec![Vec::new(); n + 1];
        let mut policy = vec![Vec::new(); n];
        v[n] = terminal.clone();
        let mut sweeper = Sweeper::from_values(mdp, terminal);
        let mut residuals = Vec::with_capacity(n);
        let mut termination = Termination::Converged;
        for stage in (0..n).rev() {
            sweeper.sweep(mdp, Backup::Optimal, settings.parallelism);
            let residual = sup_norm(sweeper.value_change());
            if !residual.is_finite() {
                // The values of this stage overflowed: the stages computed so far are kept.
                termination = Termination::Diverged;
                break;
            }
            let mut h = vec![0; states];
            sweeper.greedy_into(mdp, &mut h);
            v[stage] = sweeper.v.clone();
            policy[stage] = h;
            residuals.push(residual);
            let quantities = [("residual", residual)];
            let record = Iteration::new(residuals.len(), &quantities);
            if observer.on_iteration(&record).is_break() && stage > 0 {
                termination = Termination::Stopped;
                break;
            }
        }
        let stages = residuals.len();
        Ok(FiniteHorizonResult {
            v,
            policy,
            stages,
            residuals,
            evaluations: (stages * states * actions * (2 + actions)) as u64,
            termination,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::forest;

    #[test]
    fn mdptoolbox_forest_docstring() {
        // FiniteHorizon(P, R, 0.9, 3) on forest(): V as (S, N+1), policy as (S, N).
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let result = FiniteHorizon {
            horizon: 3,
            ..FiniteHorizon::default()
        }
        .solve(&forest)
        .unwrap();
        let by_state = [
            [2.6973, 0.81, 0.0, 0.0],
            [5.9373, 3.24, 1.0, 0.0],
            [9.9373, 7.24, 4.0, 0.0],
        ];
        for (x, row) in by_state.iter().enumerate() {
            for (stage, expected) in row.iter().enumerate() {
                assert!(
                    (result.v[stage][x] - expected).abs() < 1e-12,
                    "{:?}",
                    result.v
                );
            }
        }
        let policy_by_state = [[0, 0, 0], [0, 0, 1], [0, 0, 0]];
        for (x, row) in policy_by_state.iter().enumerate() {
            for (stage, &expected) in row.iter().enumerate() {
                assert_eq!(result.policy[stage][x], expected);
            }
        }
        assert_eq!((result.stages, result.evaluations), (3, 3 * 3 * 2 * 4));
        assert_eq!(result.termination, Termination::Converged);
    }

    #[test]
    fn terminal_values_are_discounted_by_hand() {
        // One stage on forest(3) with V_1 = (0, 0, 10): V_0(2) = max(4 + 0.9·0.9·10, 2) = 12.1,
        // V_0(1) = max(0 + 0.9·0.9·10, 1) = 8.1, V_0(0) = 0.
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let result = FiniteHorizon {
            horizon: 1,
            terminal_values: Some(vec![0.0, 0.0, 10.0]),
            ..FiniteHorizon::default()
        }
        .solve(&forest)
        .unwrap();
        let expected = [0.0, 8.1, 12.1];
        for (v, e) in result.v[0].iter().zip(expected) {
            assert!((v - e).abs() < 1e-12, "{:?}", result.v[0]);
        }
        assert_eq!(result.policy[0], vec![0, 0, 0]);
        assert_eq!(result.v[1], vec![0.0, 0.0, 10.0]);
        let wrong = FiniteHorizon {
            terminal_values: Some(vec![0.0; 4]),
            ..FiniteHorizon::default()
        };
        assert!(wrong.solve(&forest).is_err());
        assert!(
            FiniteHorizon {
                horizon: 0,
                ..FiniteHorizon::default()
            }
            .check()
            .is_err()
        );
    }

    #[test]
    fn undiscounted_stages_sum_the_rewards() {
        // γ = 1 on forest(3). One stage to go: the best reward, (0, 1, 4). Two: waiting
        // everywhere, (0.9·1, 0.9·4, 4 + 0.9·4) = (0.9, 3.6, 7.6). Three: waiting again,
        // (0.1·0.9 + 0.9·3.6, 0.1·0.9 + 0.9·7.6, 4 + 0.1·0.9 + 0.9·7.6) = (3.33, 6.93, 10.93).
        let forest = forest(3, 4.0, 2.0, 0.1, 1.0).unwrap();
        let result = FiniteHorizon {
            horizon: 3,
            ..FiniteHorizon::default()
        }
        .solve(&forest)
        .unwrap();
        let expected = [[3.33, 6.93, 10.93], [0.9, 3.6, 7.6], [0.0, 1.0, 4.0]];
        for (stage, values) in expected.iter().enumerate() {
            for (v, e) in result.v[stage].iter().zip(values) {
                assert!((v - e).abs() < 1e-12, "{:?}", result.v);
            }
        }
        assert_eq!(result.policy[2], vec![0, 1, 0]);
        assert_eq!(result.policy[0], vec![0, 0, 0]);
    }
}
