//! Value iteration on `V` (Bellman 1957; Puterman 1994, §6.3), with synchronous (Jacobi) or
//! in-place (Gauss–Seidel, Puterman §6.3.3) sweeps.
//!
//! `V_{k+1}(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V_k(x')]` from `V_0` (0 unless given), until
//! the change `V_{k+1} − V_k` is small: its max-norm `‖V_{k+1} − V_k‖∞` ([`ValueStopping::SupNorm`])
//! or its span `max_x − min_x` ([`ValueStopping::Span`], Puterman §6.6). The span rule
//! guarantees the policy, not `V`: when `V_{k+1} = V_k + c` the greedy policy is optimal, while
//! `V` itself may be off `V*` by about `c/(1−γ)` on every state.
//!
//! The Jacobi sweep is the optimality backup of the kernel (`V_{k+1}` comes out of the same
//! pass as `Q_{k+1}`), so Jacobi value iteration from `V_0 = 0` computes the same `V` as
//! Q-iteration, bit for bit. A Gauss–Seidel sweep visits the states in index order and
//! overwrites `V(x)` at once, so later states of the same sweep already see it; it runs on one
//! thread. For `γ = 1` the iteration runs until its tolerance or its iteration limit.

use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper, backed_up, span, sup_norm};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::numeric::{max_or_nan, min_or_nan};
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings};

/// Which size of the change `V_{k+1} − V_k` value iteration compares with its tolerance.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ValueStopping {
    /// `‖V_{k+1} − V_k‖∞ ≤ ε`.
    #[default]
    SupNorm,
    /// `span(V_{k+1} − V_k) = max_x (V_{k+1} − V_k)(x) − min_x (V_{k+1} − V_k)(x) ≤ ε`
    /// (MDPToolbox's rule, with `ε(1−γ)/γ` for an `ε`-optimal policy).
    Span,
}

/// How a sweep of value iteration updates `V`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Sweep {
    /// Every `V_{k+1}(x)` from `V_k` (synchronous; in parallel blocks).
    #[default]
    Jacobi,
    /// `V(x)` overwritten in place, states in index order, on one thread: the states after `x`
    /// use its new value in the same sweep.
    GaussSeidel,
}

/// Settings of value iteration:
/// `V_{k+1}(x) = max_u [r̄(x,u) + γ Σ_x' f̃(x,u,x') V_k(x')]` until the change of `V` is at most
/// `tolerance`.
///
/// With [`Sweep::GaussSeidel`] the result's `V` and policy come from one more in-place pass
/// after the last counted iteration, as MDPToolbox's `ValueIterationGS` does: for each state in
/// order, the action values with the current `V`, their maximum stored in `V(x)` and the first
/// best action as `h(x)`. That pass is not counted in `iterations` and has no residual.
///
/// ```
/// use rlcontrol::prelude::*;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = ValueIteration { tolerance: 0.0, ..ValueIteration::default() }
///     .solve(&robot)
///     .unwrap();
/// assert_eq!(result.v, vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
/// assert_eq!(&result.policy[1..5], &[0, 1, 1, 1]);
/// assert_eq!(result.residuals, vec![5.0, 2.5, 0.75, 0.0]);
/// assert_eq!(result.termination, Termination::Converged);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ValueIteration {
    /// `ε` of the stopping rule (≥ 0).
    pub tolerance: f64,
    /// Which size of the change is compared with the tolerance.
    pub stopping: ValueStopping,
    /// Iteration limit (≥ 1).
    pub max_iterations: usize,
    /// Jacobi (synchronous) or Gauss–Seidel (in place) sweeps.
    pub sweep: Sweep,
    /// `V_0`, one value per state; `None` is 0.
    pub initial_value: Option<Vec<f64>>,
    /// Rayon or one thread for Jacobi sweeps (the results are the same); Gauss–Seidel sweeps
    /// always run on one thread.
    pub parallelism: Parallelism,
}

impl Default for ValueIteration {
    fn default() -> Self {
        ValueIteration {
            tolerance: 1e-9,
            stopping: ValueStopping::SupNorm,
            max_iterations: 10_000,
            sweep: Sweep::Jacobi,
            initial_value: None,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for ValueIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        check_values("initial_value", self.initial_value.as_deref())
    }
}

/// Checks that every given value is finite.
pub(crate) fn check_values(name: &str, values: Option<&[f64]>) -> Result<()> {
    for &value in values.unwrap_or(&[]) {
        validate::finite(name, value)?;
    }
    Ok(())
}

/// `values` (checked to hold one value per state of `mdp`), or `default` for every state.
pub(crate) fn values_for(
    mdp: &FiniteMdp,
    name: &str,
    values: Option<&[f64]>,
    default: f64,
) -> Result<Vec<f64>> {
    match values {
        None => Ok(vec![default; mdp.num_states()]),
        Some(values) if values.len() == mdp.num_states() => Ok(values.to_vec()),
        Some(values) => Err(Error::setting(
            name,
            format!("{} values", values.len()),
            &format!("one value per state ({})", mdp.num_states()),
        )),
    }
}

/// What value iteration returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct ValueIterationResult {
    /// The last iterate `V_K` (for Gauss–Seidel, after the final pass).
    pub v: Vec<f64>,
    /// The first best action of every state in the last sweep (for Gauss–Seidel, the final
    /// pass).
    pub policy: Vec<usize>,
    /// Number of iterations `K` performed.
    pub iterations: usize,
    /// The stopping quantity (sup-norm or span of `V_k − V_{k−1}`) for `k = 1 … K`.
    pub residuals: Vec<f64>,
    /// Converged, stopped by the iteration limit or by the observer.
    pub termination: Termination,
}

impl Solver<FiniteMdp> for ValueIteration {
    type Output = ValueIterationResult;

    /// Runs value iteration from `V_0`, reporting `(k, residual)` after every iteration.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<ValueIterationResult> {
        let settings = self.checked()?;
        let v0 = values_for(mdp, "initial_value", settings.initial_value.as_deref(), 0.0)?;
        let measure = match settings.stopping {
            ValueStopping::SupNorm => sup_norm,
            ValueStopping::Span => span,
        };
        let mut residuals = Vec::new();
        let mut termination = Termination::IterationLimit;
        let mut policy = vec![0; mdp.num_states()];
        // One iteration: returns the change `(min, max)` of V.
        let mut run = |step: &mut dyn FnMut() -> (f64, f64)| {
            while residuals.len() < settings.max_iterations {
                let residual = measure(step());
                if !residual.is_finite() {
                    termination = Termination::Diverged;
                    break;
                }
                residuals.push(residual);
                let flow = observer
                    .on_iteration(&Iteration::new(residuals.len(), &[("residual", residual)]));
                if residual <= settings.tolerance {
                    termination = Termination::Converged;
                    break;
                }
                if flow.is_break() {
                    termination = Termination::Stopped;
                    break;
                }
            }
        };
        let v = match settings.sweep {
            Sweep::Jacobi => {
                let mut sweeper = Sweeper::from_values(mdp, v0);
                run(&mut || {
                    sweeper.sweep(mdp, Backup::Optimal, settings.parallelism);
                    sweeper.value_change()
                });
                if termination == Termination::Diverged {
                    // Keep the last finite iterate.
                    sweeper.undo();
                }
                sweeper.greedy_into(mdp, &mut policy);
                sweeper.v
            }
            Sweep::GaussSeidel => {
                let mut v = v0;
                run(&mut || gauss_seidel_pass(mdp, &mut v, &mut policy));
                gauss_seidel_pass(mdp, &mut v, &mut policy);
                v
            }
        };
        Ok(ValueIterationResult {
            v,
            policy,
            iterations: residuals.len(),
            residuals,
            termination,
        })
    }
}

/// One Gauss–Seidel pass: for each state in index order, `V(x) ← max_u [r̄ + γ Σ f̃ V]` with the
/// current `V` and `h(x)` its first best action. Returns the `(min, max)` of the changes.
fn gauss_seidel_pass(mdp: &FiniteMdp, v: &mut [f64], policy: &mut [usize]) -> (f64, f64) {
    let (actions, gamma) = (mdp.num_actions(), mdp.gamma());
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in 0..mdp.num_states() {
        let (mut best, mut best_action) = (f64::NEG_INFINITY, 0);
        for u in 0..actions {
            let value = backed_up(mdp, x * actions + u, v, gamma);
            if value > best || u == 0 {
                (best, best_action) = (value, u);
            }
        }
        let change = best - v[x];
        (low, high) = (min_or_nan(low, change), max_or_nan(high, change));
        v[x] = best;
        policy[x] = best_action;
    }
    (low, high)
}

impl ValueIteration {
    /// MDPToolbox's bound on the iterations value iteration needs for an `ε`-optimal policy
    /// with the span rule (Puterman 1994, Theorem 6.6.6 and Proposition 6.6.5):
    ///
    /// `k = 1 − Σ_x' min_{x,u} f̃(x,u,x')`, `s = span(T V_0 − V_0)`,
    /// `K = ⌈ log(ε(1−γ)/γ / s) / log(γ k) ⌉`.
    ///
    /// `initial_value` is `V_0` (`None`: 0). Defined for `γ < 1` only (an
    /// [`Error::InvalidSetting`] on `gamma` otherwise) and `ε > 0`. Where the formula is
    /// undefined or below 1 it returns 1: for `γ = 0` (one iteration gives `V*`), `s = 0` (the
    /// first iteration already meets the rule), `γ k = 0` (every row has the same successors
    /// and probabilities, so the change has span 0 after the first iteration — the limit of the
    /// formula as `γ k → 0`), and when `s ≤ ε(1−γ)/γ`.
    ///
    /// ```
    /// use rlcontrol::dp::ValueIteration;
    /// let forest = rlcontrol::systems::forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
    /// assert_eq!(ValueIteration::iteration_bound(&forest, 0.01, None).unwrap(), 39);
    /// ```
    pub fn iteration_bound(
        mdp: &FiniteMdp,
        epsilon: f64,
        initial_value: Option<&[f64]>,
    ) -> Result<usize> {
        validate::positive("epsilon", epsilon)?;
        check_values("initial_value", initial_value)?;
        let v0 = values_for(mdp, "initial_value", initial_value, 0.0)?;
        let gamma = mdp.gamma();
        if gamma >= 1.0 {
            return Err(Error::setting(
                "gamma",
                gamma,
                "a number below 1 (the iteration bound of value iteration needs gamma < 1)",
            ));
        }
        if gamma == 0.0 {
            return Ok(1);
        }
        let k = 1.0 - column_minimum_sum(mdp);
        let mut sweeper = Sweeper::from_values(mdp, v0);
        sweeper.sweep(mdp, Backup::Optimal, Parallelism::Sequential);
        let s = span(sweeper.value_change());
        let rate = gamma * k;
        if s <= 0.0 || rate <= 0.0 {
            return Ok(1);
        }
        let threshold = epsilon * (1.0 - gamma) / gamma;
        let bound = ((threshold / s).ln() / rate.ln()).ceil();
        // `as` saturates: a bound beyond `usize::MAX` (a rate within rounding of 1) is the
        // largest count.
        Ok(if bound >= 1.0 { bound as usize } else { 1 })
    }
}

/// `Σ_x' min_{x,u} f̃(x,u,x')`: a successor contributes only if every row reaches it (the
/// probabilities of repeated entries of a row are added up first).
fn column_minimum_sum(mdp: &FiniteMdp) -> f64 {
    let states = mdp.num_states();
    let rows = states * mdp.num_actions();
    let mut minimum = vec![f64::INFINITY; states];
    // How many rows, from the first on, contain each successor.
    let mut present = vec![0usize; states];
    let mut mark = vec![usize::MAX; states];
    let mut sum = vec![0.0; states];
    for r in 0..rows {
        let range = mdp.row_start[r]..mdp.row_start[r + 1];
        for j in range.clone() {
            let next = mdp.next[j] as usize;
            if mark[next] != r {
                (mark[next], sum[next]) = (r, 0.0);
            }
            sum[next] += mdp.probability[j];
        }
        for j in range {
            let next = mdp.next[j] as usize;
            if mark[next] == r {
                mark[next] = usize::MAX;
                if present[next] == r {
                    present[next] += 1;
                    minimum[next] = minimum[next].min(sum[next]);
                }
            }
        }
    }
    (0..states)
        .filter(|&x| present[x] == rows)
        .map(|x| minimum[x])
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dp::QIteration;
    use crate::mdp::FiniteMdpBuilder;
    use crate::systems::{cleaning_robot, forest};

    fn gauss_seidel() -> ValueIteration {
        ValueIteration {
            sweep: Sweep::GaussSeidel,
            ..ValueIteration::default()
        }
    }

    #[test]
    fn jacobi_sweeps_of_the_cleaning_robot_by_hand() {
        // V_1 = (0, 1, 0, 0, 5, 0): the rewards of the best first moves; then the 5 travels
        // left, halved at every step: V_2(3) = 2.5, V_3(2) = 1.25 (it was 0.5 = V_1(1)/2),
        // while V(1) = max(1, V(2)/2) stays 1.
        let robot = cleaning_robot();
        let run = |k| {
            ValueIteration {
                max_iterations: k,
                ..ValueIteration::default()
            }
            .solve(&robot)
            .unwrap()
        };
        assert_eq!(run(1).v, vec![0.0, 1.0, 0.0, 0.0, 5.0, 0.0]);
        assert_eq!(run(2).v, vec![0.0, 1.0, 0.5, 2.5, 5.0, 0.0]);
        assert_eq!(run(3).v, vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
        let done = run(100);
        assert_eq!(done.residuals, vec![5.0, 2.5, 0.75, 0.0]);
        assert_eq!(done.termination, Termination::Converged);
        // Terminal states tie; the first action (left) is kept.
        assert_eq!(done.policy, vec![0, 0, 1, 1, 1, 0]);
    }

    #[test]
    fn gauss_seidel_on_the_cleaning_robot_by_hand() {
        // In index order the 5 cannot travel left within a sweep: V(3) sees the old V(4).
        let robot = cleaning_robot();
        let one = ValueIteration {
            max_iterations: 1,
            ..gauss_seidel()
        }
        .solve(&robot)
        .unwrap();
        assert_eq!(one.residuals, vec![5.0]);
        // The counted sweep gives (0, 1, 0.5, 0.25, 5, 0) and the final pass goes on from it.
        assert_eq!(one.v, vec![0.0, 1.0, 0.5, 2.5, 5.0, 0.0]);
        let done = gauss_seidel().solve(&robot).unwrap();
        assert_eq!(done.v, vec![0.0, 1.0, 1.25, 2.5, 5.0, 0.0]);
        assert_eq!(done.policy, vec![0, 0, 1, 1, 1, 0]);
        assert_eq!(done.termination, Termination::Converged);
    }

    #[test]
    fn jacobi_reaches_q_iteration_bit_for_bit() {
        let forest = forest(5, 4.0, 2.0, 0.1, 0.9).unwrap();
        let q = QIteration {
            tolerance: 0.0,
            ..QIteration::default()
        }
        .solve(&forest)
        .unwrap();
        let vi = ValueIteration {
            tolerance: 0.0,
            ..ValueIteration::default()
        }
        .solve(&forest)
        .unwrap();
        // V_k = max_u Q_k(·,u) at every k; V stops changing no later than Q does.
        assert_eq!(vi.v, q.q.state_values());
        assert_eq!(vi.policy, q.q.greedy_policy());
        assert!(vi.iterations <= q.iterations);
    }

    #[test]
    fn mdptoolbox_forest_values() {
        // ValueIterationGS(P, R, 0.9) of MDPToolbox's docstring: ε = 0.01, threshold
        // ε(1−γ)/γ on the span, its computed iteration limit.
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        let limit = ValueIteration::iteration_bound(&forest, 0.01, None).unwrap();
        let gs = ValueIteration {
            tolerance: 0.01 * (1.0 - 0.9) / 0.9,
            stopping: ValueStopping::Span,
            max_iterations: limit,
            ..gauss_seidel()
        }
        .solve(&forest)
        .unwrap();
        let expected = [25.5833879767579, 28.830654635546928, 32.83065463554693];
        for (v, e) in gs.v.iter().zip(expected) {
            assert!((v - e).abs() < 1e-12, "{:?}", gs.v);
        }
        assert_eq!(gs.policy, vec![0, 0, 0]);
        // ValueIteration(P, R, 0.96): four iterations, V = (5.93215488, 9.38815488, 13.38815488).
        let forest = forest.with_gamma(0.96).unwrap();
        let vi = ValueIteration {
            tolerance: 0.01 * (1.0 - 0.96) / 0.96,
            stopping: ValueStopping::Span,
            max_iterations: ValueIteration::iteration_bound(&forest, 0.01, None).unwrap(),
            ..ValueIteration::default()
        }
        .solve(&forest)
        .unwrap();
        assert_eq!(vi.iterations, 4);
        for (v, e) in vi.v.iter().zip([5.93215488, 9.38815488, 13.38815488]) {
            assert!((v - e).abs() < 1e-12, "{:?}", vi.v);
        }
        assert_eq!(vi.policy, vec![0, 0, 0]);
    }

    #[test]
    fn iteration_bound_by_hand_on_forest_3() {
        let forest = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
        // Only state 0 is a successor of every row, with probability at least 0.1: k = 0.9.
        assert!((1.0 - column_minimum_sum(&forest) - 0.9).abs() < 1e-15);
        // V_0 = 0: T V_0 = (0, 1, 4), s = 4; K = ⌈ln(0.01·0.1/0.9/4) / ln 0.81⌉ = ⌈38.87⌉.
        let by_hand = ((0.01 * (1.0 - 0.9) / 0.9 / 4.0_f64).ln() / 0.81_f64.ln()).ceil();
        assert_eq!(by_hand, 39.0);
        assert_eq!(
            ValueIteration::iteration_bound(&forest, 0.01, None).unwrap(),
            39
        );
        // V_0 = (0, 1, 4): T V_0 = (0.81, 3.24, 7.24), s = 2.43; K = ⌈36.49⌉.
        let v0 = [0.0, 1.0, 4.0];
        assert_eq!(
            ValueIteration::iteration_bound(&forest, 0.01, Some(&v0)).unwrap(),
            37
        );
        // MDPToolbox's ValueIteration(P, R, 0.96) computes 63.
        let forest96 = forest.clone().with_gamma(0.96).unwrap();
        assert_eq!(
            ValueIteration::iteration_bound(&forest96, 0.01, None).unwrap(),
            63
        );
        // A loose ε: s ≤ ε(1−γ)/γ already, so one iteration.
        assert_eq!(
            ValueIteration::iteration_bound(&forest, 1e3, None).unwrap(),
            1
        );
    }

    #[test]
    fn iteration_bound_where_the_formula_is_undefined() {
        // Every row leads to state 0: k = 0, so the bound is 1.
        let mut b = FiniteMdpBuilder::new(2, 2);
        for x in 0..2 {
            for u in 0..2 {
                b.transition(x, u, 0, 1.0, (x + u) as f64);
            }
        }
        let same_rows = b.build(0.9).unwrap();
        assert_eq!(column_minimum_sum(&same_rows), 1.0);
        assert_eq!(
            ValueIteration::iteration_bound(&same_rows, 0.01, None).unwrap(),
            1
        );
        // s = 0: T V_0 − V_0 is constant.
        let mut b = FiniteMdpBuilder::new(2, 1);
        b.transition(0, 0, 1, 1.0, 1.0)
            .transition(1, 0, 0, 1.0, 1.0);
        let constant = b.build(0.5).unwrap();
        assert_eq!(
            ValueIteration::iteration_bound(&constant, 0.01, None).unwrap(),
            1
        );
        assert_eq!(
            ValueIteration::iteration_bound(&constant.clone().with_gamma(0.0).unwrap(), 0.01, None)
                .unwrap(),
            1
        );
        let undiscounted = constant.with_gamma(1.0).unwrap();
        let err = ValueIteration::iteration_bound(&undiscounted, 0.01, None).unwrap_err();
        assert!(err.to_string().contains("gamma < 1"), "{err}");
        assert!(ValueIteration::iteration_bound(&same_rows, 0.0, None).is_err());
        assert!(ValueIteration::iteration_bound(&same_rows, 0.01, Some(&[0.0])).is_err());
    }

    #[test]
    fn undiscounted_runs_to_its_limit_or_tolerance() {
        // γ = 1 on the cleaning robot: every policy that moves on ends in a terminal state, so
        // undiscounted, the 5 at the right end is worth going for from every state:
        // V* = (0, 5, 5, 5, 5, 0), and value iteration converges.
        let robot = cleaning_robot().with_gamma(1.0).unwrap();
        let vi = ValueIteration::default().solve(&robot).unwrap();
        assert_eq!(vi.v, vec![0.0, 5.0, 5.0, 5.0, 5.0, 0.0]);
        assert_eq!(vi.termination, Termination::Converged);
        // A reward earned forever: V grows by 1 per iteration, the limit stops it.
        let mut b = FiniteMdpBuilder::new(1, 1);
        b.transition(0, 0, 0, 1.0, 1.0);
        let forever = b.build(1.0).unwrap();
        let vi = ValueIteration {
            max_iterations: 50,
            ..ValueIteration::default()
        }
        .solve(&forever)
        .unwrap();
        assert_eq!(
            (vi.v[0], vi.termination),
            (50.0, Termination::IterationLimit)
        );
        // ... and its span is 0, so the span rule stops after one iteration.
        let vi = ValueIteration {
            stopping: ValueStopping::Span,
            ..ValueIteration::default()
        }
        .solve(&forever)
        .unwrap();
        assert_eq!((vi.iterations, vi.termination), (1, Termination::Converged));
    }

    #[test]
    fn settings_are_checked() {
        let robot = cleaning_robot();
        let bad = ValueIteration {
            initial_value: Some(vec![0.0; 5]),
            ..ValueIteration::default()
        };
        let message = bad.solve(&robot).unwrap_err().to_string();
        assert!(
            message.contains("initial_value") && message.contains("(6)"),
            "{message}"
        );
        let nan = ValueIteration {
            initial_value: Some(vec![f64::NAN; 6]),
            ..ValueIteration::default()
        };
        assert!(nan.check().is_err());
        let zero = ValueIteration {
            max_iterations: 0,
            ..ValueIteration::default()
        };
        assert!(zero.check().is_err());
    }
}
