//! Exhaustive policy search.
//!
//! Every one of the `|U|^|X|` deterministic policies is scored by its K-step discounted returns
//! from every initial state, `R^h_K(x_0) = Σ_{k<K} γ^k r_{k+1}` (expected returns for a
//! stochastic model, computed exactly by K backups of the policy), with K from the horizon
//! formula `K = ⌈log_γ(ε_MC (1−γ) / ‖ρ‖∞)⌉`, so `|R^h_K − V^h|` is at most `ε_MC`. The policy
//! with the largest sum of returns over all states is kept (ties to the first in enumeration
//! order, where state 0 is the fastest-changing digit). Cost: `3 K |U|^|X| |X|` evaluations.
//! The result also holds `Q_K^h(x,u) = r̄(x,u) + γ Σ f̃ R^h_{K−1}(x')` of the best policy (K
//! policy backups of Q from 0, by [`PolicyEvaluation`]), whose `Q_K^h(x, h(x))` is the score.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{EvaluationMethod, FixedPolicy, PolicyEvaluation};
use crate::error::{Error, Result};
use crate::eval::horizon;
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// Policies scored between two reports to the observer.
const POLICIES_PER_REPORT: u64 = 1 << 16;

/// Settings of exhaustive policy search: every deterministic policy `h` scored by
/// `Σ_x R^h_K(x)`, the best kept.
///
/// ```
/// use rlcontrol::prelude::*;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = PolicySearch::default().solve(&robot).unwrap();
/// assert_eq!((result.horizon, result.evaluations), (10, 11520));
/// assert_eq!(&result.policy[1..5], &[0, 1, 1, 1]);
/// assert_eq!(result.q.get(4, 1), 5.0); // Q_K(4, right): 5 at once
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PolicySearch {
    /// `ε_MC` (> 0): the accuracy of the K-step returns.
    pub accuracy: f64,
    /// A horizon to use instead of the formula's (required when `γ = 1`, where the formula
    /// does not apply).
    pub horizon: Option<usize>,
    /// The largest number of policies the search accepts.
    pub max_policies: u64,
    /// The most work the search accepts, in successor terms of the K-step backups
    /// (`K |U|^|X|` times the successors of a policy's rows): a long horizon (γ near 1) or
    /// many policies are refused before the search starts instead of running for days.
    pub max_backups: u64,
    /// Rayon or one thread.
    pub parallelism: Parallelism,
}

impl Default for PolicySearch {
    fn default() -> Self {
        PolicySearch {
            accuracy: 0.01,
            horizon: None,
            max_policies: 1 << 24,
            max_backups: 100_000_000_000,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for PolicySearch {
    fn check(&self) -> Result<()> {
        validate::positive("accuracy", self.accuracy)?;
        if let Some(horizon) = self.horizon {
            // A horizon of 0 scores every policy 0: no search at all.
            validate::at_least("horizon", horizon, 1)?;
        }
        validate::at_least("max_policies", self.max_policies as usize, 1)?;
        validate::at_least("max_backups", self.max_backups as usize, 1)?;
        Ok(())
    }
}

/// What policy search returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PolicySearchResult {
    /// The best policy (action indices).
    pub policy: Vec<usize>,
    /// Its K-step returns from every state.
    pub returns: Vec<f64>,
    /// `Q_K^h` of the best policy: `r̄(x,u) + γ Σ f̃ R^h_{K−1}(x')`, K policy backups of Q
    /// from 0 (iterative policy evaluation with tolerance 0 and K sweeps, so it stops early
    /// where the backups stop changing Q), zero when `K = 0`.
    pub q: QTable,
    /// The horizon K.
    pub horizon: usize,
    /// Number of policies scored: `|U|^|X|` unless stopped.
    pub policies: u64,
    /// The notes' cost: `3 K |U|^|X| |X|` (for the policies scored).
    pub evaluations: u64,
    /// [`Termination::Converged`] when every policy was scored; [`Termination::Stopped`] when
    /// the observer stopped the search (the best of the policies scored so far is returned).
    pub termination: Termination,
}

impl Solver<FiniteMdp> for PolicySearch {
    type Output = PolicySearchResult;

    /// Scores every policy of `mdp`, reporting after every block of 65536 policies (the
    /// iteration is the block, the residual the best score so far).
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<PolicySearchResult> {
        let settings = self.checked()?;
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let horizon = match settings.horizon {
            Some(k) => k,
            None if mdp.gamma() >= 1.0 => {
                return Err(Error::setting(
                    "horizon",
                    "none",
                    "a horizon when gamma = 1 (the horizon formula needs gamma < 1)",
                ));
            }
            None => horizon(mdp.gamma(), settings.accuracy, mdp.reward_bound())?,
        };
        let count = (actions as u64)
            .checked_pow(states as u32)
            .filter(|&n| n <= settings.max_policies);
        let Some(count) = count else {
            return Err(Error::TooLarge {
                what: "exhaustive policy search".into(),
                detail: format!(
                    "{actions}^{states} policies exceed the limit of {}",
                    settings.max_policies
                ),
            });
        };
        // The successor terms of one policy's backup: its rows hold the mean row length.
        let per_backup = (mdp.num_entries() / actions).max(states) as u128;
        let work = u128::from(count) * horizon as u128 * per_backup;
        if work > u128::from(settings.max_backups) {
            return Err(Error::TooLarge {
                what: "exhaustive policy search".into(),
                detail: format!(
                    "{count} policies × horizon {horizon} × {per_backup} successor terms is \
                     {work:.1e} backups, above max_backups = {:.1e} (a shorter horizon or a \
                     larger accuracy gives fewer)",
                    settings.max_backups as f64,
                    work = work as f64
                ),
            });
        }
        let score = |buffers: &mut Buffers, index: u64| {
            decode(index, actions, &mut buffers.policy);
            k_step_returns(
                mdp,
                &buffers.policy,
                horizon,
                &mut buffers.value,
                &mut buffers.next,
            );
            (buffers.value.iter().sum::<f64>(), index)
        };
        let better = |a: (f64, u64), b: (f64, u64)| {
            if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                b
            } else {
                a
            }
        };
        let init = || Buffers::new(states);
        let worst = (f64::NEG_INFINITY, u64::MAX);
        // The best of all blocks is the best overall: `better` is associative and commutative
        // (largest score, ties to the smallest index), so blocks change nothing in the result.
        let mut best_so_far = worst;
        let mut scored = 0;
        let mut termination = Termination::Converged;
        while scored < count {
            let block = scored..(scored + POLICIES_PER_REPORT).min(count);
            let block_best = match settings.parallelism {
                Parallelism::Rayon => block
                    .clone()
                    .into_par_iter()
                    .map_init(init, score)
                    .reduce(|| worst, better),
                Parallelism::Sequential => {
                    let mut buffers = init();
                    block
                        .clone()
                        .map(|i| score(&mut buffers, i))
                        .fold(worst, better)
                }
            };
            best_so_far = better(best_so_far, block_best);
            scored = block.end;
            let report = (scored / POLICIES_PER_REPORT) as usize;
            let quantities = [
                ("best_return", best_so_far.0),
                ("policies_scored", scored as f64),
            ];
            let record = Iteration::new(report, &quantities);
            if scored < count && observer.on_iteration(&record).is_break() {
                termination = Termination::Stopped;
                break;
            }
        }
        let (_, best) = best_so_far;
        let mut buffers = init();
        decode(best, actions, &mut buffers.policy);
        k_step_returns(
            mdp,
            &buffers.policy,
            horizon,
            &mut buffers.value,
            &mut buffers.next,
        );
        let q = if horizon == 0 {
            QTable::zeros(states, actions)
        } else {
            let evaluation = PolicyEvaluation {
                method: EvaluationMethod::Iterative {
                    tolerance: 0.0,
                    max_sweeps: horizon,
                },
                parallelism: settings.parallelism,
                ..PolicyEvaluation::default()
            };
            evaluation
                .solve(&FixedPolicy {
                    mdp,
                    policy: &buffers.policy,
                })?
                .q
        };
        Ok(PolicySearchResult {
            q,
            policy: buffers.policy,
            returns: buffers.value,
            horizon,
            policies: scored,
            evaluations: 3 * horizon as u64 * scored * states as u64,
            termination,
        })
    }
}

struct Buffers {
    policy: Vec<usize>,
    value: Vec<f64>,
    next: Vec<f64>,
}

impl Buffers {
    fn new(states: usize) -> Self {
        Buffers {
            policy: vec![0; states],
            value: vec![0.0; states],
            next: vec![0.0; states],
        }
    }
}

/// Policy number `index` in base `|U|`, state 0 the least significant digit.
fn decode(mut index: u64, actions: usize, policy: &mut [usize]) {
    for action in policy.iter_mut() {
        *action = (index % actions as u64) as usize;
        index /= actions as u64;
    }
}

/// `value ← R^h_K` by K backups `R_{k+1}(x) = r̄(x,h(x)) + γ Σ f̃ R_k(x')` from `R_0 = 0`.
/// A backup that changes no bit of `R` ends them early: every later one would give the same
/// bits, so the result is that of all K.
fn k_step_returns(
    mdp: &FiniteMdp,
    policy: &[usize],
    horizon: usize,
    value: &mut Vec<f64>,
    next: &mut Vec<f64>,
) {
    value.iter_mut().for_each(|v| *v = 0.0);
    let gamma = mdp.gamma();
    for _ in 0..horizon {
        for (x, out) in next.iter_mut().enumerate() {
            let row = mdp.row(x, policy[x]);
            let expected: f64 = row
                .next
                .iter()
                .zip(row.probability)
                .map(|(&n, &p)| p * value[n as usize])
                .sum();
            *out = mdp.expected_reward(x, policy[x]) + gamma * expected;
        }
        let unchanged = next
            .iter()
            .zip(value.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits());
        std::mem::swap(value, next);
        if unchanged {
            break;
        }
    }
}
