//! Policy evaluation: the Q-function `Q^h` of a fixed deterministic policy `h`.
//!
//! Iterative (Alg. 3.4/3.5): `Q^h_{τ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ Q^h_τ(x', h(x'))]`
//! from `Q^h_0 = 0` until `‖Q^h_{τ+1} − Q^h_τ‖∞ ≤ ε_PE`; each sweep costs `4 |X||U|` evaluations.
//! Exact: solve `(I − γ P_h) V^h = r_h` by a sparse LU factorization, then
//! `Q^h(x,u) = r̄(x,u) + γ Σ_x' f̃(x,u,x') V^h(x')`. `I − γ P_h` is strictly diagonally dominant
//! for `γ < 1`, so the system always has a unique solution.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};

use super::bellman::{Backup, Sweeper, check_policy, check_shape};
use super::{Parallelism, Termination, check_limit, check_tolerance};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::tabular::QTable;

/// How a policy is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EvaluationMethod {
    /// Sweeps of the policy's Bellman operator until the residual is at most `tolerance`.
    Iterative {
        /// `ε_PE`.
        tolerance: f64,
        /// Sweep limit.
        max_sweeps: usize,
    },
    /// One sparse linear solve.
    Exact,
}

impl Default for EvaluationMethod {
    fn default() -> Self {
        EvaluationMethod::Iterative {
            tolerance: 1e-9,
            max_sweeps: 100_000,
        }
    }
}

/// Settings of policy evaluation.
///
/// ```
/// use rlcontrol::dp::{EvaluationMethod, PolicyEvaluation};
/// let robot = rlcontrol::systems::cleaning_robot();
/// let always_left = vec![0; 6];
/// let exact = PolicyEvaluation { method: EvaluationMethod::Exact, ..Default::default() };
/// let q = exact.evaluate(&robot, &always_left).unwrap().q;
/// assert_eq!(q.row(4), &[0.125, 5.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PolicyEvaluation {
    /// Iterative or exact.
    pub method: EvaluationMethod,
    /// Rayon or one thread (iterative sweeps).
    pub parallelism: Parallelism,
}

/// What policy evaluation returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyEvaluationResult {
    /// `Q^h`.
    pub q: QTable,
    /// Sweeps performed (0 for the exact method).
    pub sweeps: usize,
    /// `‖Q^h_τ − Q^h_{τ−1}‖∞` per sweep.
    pub residuals: Vec<f64>,
    /// The notes' cost, `4 |X||U|` per sweep (the exact method counts `|X||U|` for forming `Q`).
    pub evaluations: u64,
    /// Converged or stopped by the sweep limit.
    pub termination: Termination,
}

impl PolicyEvaluation {
    /// Evaluates `policy` (one action index per state) from `Q^h_0 = 0`.
    pub fn evaluate(&self, mdp: &FiniteMdp, policy: &[usize]) -> Result<PolicyEvaluationResult> {
        self.evaluate_from(
            mdp,
            policy,
            QTable::zeros(mdp.num_states(), mdp.num_actions()),
        )
    }

    /// Evaluates `policy` starting the iterative sweeps from `q0` (ignored by the exact method).
    pub fn evaluate_from(
        &self,
        mdp: &FiniteMdp,
        policy: &[usize],
        q0: QTable,
    ) -> Result<PolicyEvaluationResult> {
        check_policy(mdp, policy)?;
        check_shape(mdp, &q0)?;
        match self.method {
            EvaluationMethod::Iterative {
                tolerance,
                max_sweeps,
            } => {
                check_tolerance("evaluation tolerance", tolerance)?;
                check_limit("max_sweeps", max_sweeps)?;
                Ok(iterative(
                    mdp,
                    policy,
                    q0,
                    tolerance,
                    max_sweeps,
                    self.parallelism,
                ))
            }
            EvaluationMethod::Exact => exact(mdp, policy),
        }
    }
}

fn iterative(
    mdp: &FiniteMdp,
    policy: &[usize],
    q0: QTable,
    tolerance: f64,
    max_sweeps: usize,
    parallelism: Parallelism,
) -> PolicyEvaluationResult {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    let backup = Backup::Policy(policy);
    let mut sweeper = Sweeper::new(mdp, q0.values().to_vec(), backup);
    let mut residuals = Vec::new();
    let mut termination = Termination::IterationLimit;
    while residuals.len() < max_sweeps {
        let residual = sweeper.sweep(mdp, backup, parallelism);
        residuals.push(residual);
        if residual <= tolerance {
            termination = Termination::Converged;
            break;
        }
    }
    let sweeps = residuals.len();
    PolicyEvaluationResult {
        q: QTable::from_values(states, actions, sweeper.q).expect("shape kept by the sweeps"),
        sweeps,
        residuals,
        evaluations: (4 * sweeps * states * actions) as u64,
        termination,
    }
}

/// `V^h` from `(I − γ P_h) V = r_h`, then `Q^h` from `V^h`.
fn exact(mdp: &FiniteMdp, policy: &[usize]) -> Result<PolicyEvaluationResult> {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    let gamma = mdp.gamma();
    let mut triplets = Vec::with_capacity(mdp.num_entries() / actions + states);
    let mut rhs = faer::Col::<f64>::zeros(states);
    let mut merged: Vec<(u32, f64)> = Vec::new();
    for (x, &u) in policy.iter().enumerate() {
        let row = mdp.row(x, u);
        merged.clear();
        merged.extend(
            row.next
                .iter()
                .copied()
                .zip(row.probability.iter().copied()),
        );
        merged.push((x as u32, 0.0));
        merged.sort_unstable_by_key(|e| e.0);
        let mut i = 0;
        while i < merged.len() {
            let column = merged[i].0;
            let mut p = 0.0;
            while i < merged.len() && merged[i].0 == column {
                p += merged[i].1;
                i += 1;
            }
            let identity = if column as usize == x { 1.0 } else { 0.0 };
            triplets.push(Triplet::new(x, column as usize, identity - gamma * p));
        }
        rhs[x] = mdp.expected_reward(x, u);
    }
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(states, states, &triplets)
        .map_err(|e| Error::Singular(format!("cannot assemble I - gamma P_h: {e:?}")))?;
    let lu = matrix
        .sp_lu()
        .map_err(|e| Error::Singular(format!("LU factorization of I - gamma P_h failed: {e:?}")))?;
    let v = lu.solve(&rhs);
    if let Some(x) = (0..states).find(|&x| !v[x].is_finite()) {
        return Err(Error::Singular(format!(
            "the solution of (I - gamma P_h) V = r_h is not finite at state {x}"
        )));
    }
    let mut q = QTable::zeros(states, actions);
    for x in 0..states {
        for u in 0..actions {
            let row = mdp.row(x, u);
            let expected: f64 = row
                .next
                .iter()
                .zip(row.probability)
                .map(|(&n, &p)| p * v[n as usize])
                .sum();
            q.set(x, u, mdp.expected_reward(x, u) + gamma * expected);
        }
    }
    Ok(PolicyEvaluationResult {
        q,
        sweeps: 0,
        residuals: Vec::new(),
        evaluations: (states * actions) as u64,
        termination: Termination::Converged,
    })
}
