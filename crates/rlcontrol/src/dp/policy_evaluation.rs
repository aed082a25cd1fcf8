//! Policy evaluation: the Q-function `Q^h` of a fixed deterministic policy `h`.
//!
//! Iterative (Alg. 3.4/3.5): `Q^h_{τ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ Q^h_τ(x', h(x'))]`
//! from `Q^h_0 = 0` until `‖Q^h_{τ+1} − Q^h_τ‖∞ ≤ ε_PE`; each sweep costs `4 |X||U|` evaluations.
//! Exact: solve `(I − γ P_h) V^h = r_h` by a sparse LU factorization, then
//! `Q^h(x,u) = r̄(x,u) + γ Σ_x' f̃(x,u,x') V^h(x')`. `I − γ P_h` is strictly diagonally dominant
//! for `γ < 1`, so the system always has a unique solution.
//!
//! The iterative method compares its tolerance with `‖Q^h_{τ+1} − Q^h_τ‖∞` ([`ResidualOf::Q`],
//! the notes' rule) or with `‖V^h_{τ+1} − V^h_τ‖∞`, `V^h_τ(x) = Q^h_τ(x, h(x))`
//! ([`ResidualOf::V`], MDPToolbox's rule).
//!
//! With `γ = 1` the value of a terminal state is 0 by definition (the episode ends there), and
//! the exact method fixes it so; `I − P_h` on the other states is then invertible exactly when
//! the policy reaches a terminal state from every state. When it does not, the exact method
//! returns [`Error::Singular`] naming a state from which the policy never reaches one; the
//! iterative method runs until its sweep limit (or converges, where the rewards of the states
//! it cycles through are 0).

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper, check_policy, sup_norm};
use super::krylov::{PolicySystem, bicgstab};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Checked, Settings};

/// How a policy is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum EvaluationMethod {
    /// Sweeps of the policy's Bellman operator until the residual is at most `tolerance`.
    Iterative {
        /// `ε_PE` (≥ 0).
        tolerance: f64,
        /// Sweep limit (≥ 1).
        max_sweeps: usize,
    },
    /// One sparse linear solve.
    Exact,
    /// A preconditioned Krylov solver on `(I − γ P_h) V = r_h`: BiCGSTAB (van der Vorst, 1992)
    /// with the Jacobi preconditioner `diag(I − γ P_h)`, started from the `V` of the `Q` it is
    /// given (`V(x) = Q(x, h(x))`: the previous policy's `Q` when policy iteration warm-starts,
    /// else 0). Each iteration makes two products with `I − γ P_h` (passes over the `|X|` rows
    /// of the policy); it stops when the residual `‖r_h + γ P_h V − V‖∞` (what one evaluation
    /// sweep would change) is at most `tolerance`, checked on the true residual, so that
    /// `‖V − V^h‖∞ ≤ tolerance / (1 − γ)`; then `Q^h` is one backup of `V`. A breakdown of
    /// the method or the iteration limit is an [`Error::NotConverged`]. The results do not
    /// depend on the number of threads (inner products are summed in fixed chunks, in order).
    Krylov {
        /// `ε` on the residual `‖r_h + γ P_h V − V‖∞` (> 0).
        tolerance: f64,
        /// Iteration limit (≥ 1).
        max_iterations: usize,
    },
}

impl Default for EvaluationMethod {
    fn default() -> Self {
        EvaluationMethod::Iterative {
            tolerance: 1e-9,
            max_sweeps: 100_000,
        }
    }
}

impl EvaluationMethod {
    /// The Krylov method with its default settings: tolerance `1e-9`, at most 1000 iterations.
    pub const KRYLOV: EvaluationMethod = EvaluationMethod::Krylov {
        tolerance: 1e-9,
        max_iterations: 1000,
    };

    fn check(&self) -> Result<()> {
        if let EvaluationMethod::Iterative {
            tolerance,
            max_sweeps,
        } = *self
        {
            validate::tolerance("evaluation tolerance", tolerance)?;
            validate::at_least("max_sweeps", max_sweeps, 1)?;
        }
        if let EvaluationMethod::Krylov {
            tolerance,
            max_iterations,
        } = *self
        {
            validate::positive("evaluation tolerance", tolerance)?;
            validate::at_least("max_iterations", max_iterations, 1)?;
        }
        Ok(())
    }
}

/// Which change of the iterates the iterative method compares with its tolerance.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum ResidualOf {
    /// `‖Q^h_{τ+1} − Q^h_τ‖∞` over every state-action pair (the notes' Alg. 3.4/3.5).
    #[default]
    Q,
    /// `‖V^h_{τ+1} − V^h_τ‖∞` with `V^h_τ(x) = Q^h_τ(x, h(x))` (MDPToolbox's iterative
    /// evaluation).
    V,
}

/// The problem of policy evaluation: a finite MDP and a deterministic policy on it (one action
/// index per state).
#[derive(Debug, Clone, Copy)]
pub struct FixedPolicy<'a> {
    /// The model.
    pub mdp: &'a FiniteMdp,
    /// `h(x)` for every state `x`.
    pub policy: &'a [usize],
}

/// Settings of policy evaluation (Alg. 3.4/3.5, or the linear solve):
/// `Q^h_{τ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ Q^h_τ(x', h(x'))]`.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::dp::{EvaluationMethod, FixedPolicy};
/// let robot = rlcontrol::systems::cleaning_robot();
/// let always_left = vec![0; 6];
/// let exact = PolicyEvaluation { method: EvaluationMethod::Exact, ..Default::default() };
/// let q = exact.solve(&FixedPolicy { mdp: &robot, policy: &always_left }).unwrap().q;
/// assert_eq!(q.row(4), &[0.125, 5.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyEvaluation {
    /// Iterative (`{ kind = "iterative", tolerance, max_sweeps }`: sweeps of the policy's
    /// Bellman operator), exact (`{ kind = "exact" }`: one sparse LU solve) or Krylov
    /// (`{ kind = "krylov", tolerance, max_iterations }`: BiCGSTAB).
    pub method: EvaluationMethod,
    /// Which residual the iterative method compares with its tolerance (`Q`, the default, or
    /// `V`); the exact method ignores it.
    pub residual: ResidualOf,
    /// Rayon or one thread (iterative sweeps; the results are the same).
    pub parallelism: Parallelism,
}

impl Settings for PolicyEvaluation {
    fn check(&self) -> Result<()> {
        self.method.check()
    }
}

/// What policy evaluation returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PolicyEvaluationResult {
    /// `Q^h`.
    pub q: QTable,
    /// Sweeps performed (0 for the exact method, the iterations of the Krylov method).
    pub sweeps: usize,
    /// `‖Q^h_τ − Q^h_{τ−1}‖∞` per sweep (`‖V^h_τ − V^h_{τ−1}‖∞` with [`ResidualOf::V`]; the
    /// residual `‖r_h + γ P_h V − V‖∞` per iteration of the Krylov method).
    pub residuals: Vec<f64>,
    /// The notes' cost, `4 |X||U|` per sweep (the exact method counts `|X||U|` for forming `Q`,
    /// the Krylov method `|X|` per product with `I − γ P_h` plus `|X||U|` for forming `Q`).
    pub evaluations: u64,
    /// Converged, stopped by the sweep limit or by the observer.
    pub termination: Termination,
}

impl Solver<FixedPolicy<'_>> for PolicyEvaluation {
    type Output = PolicyEvaluationResult;

    /// Evaluates the policy from `Q^h_0 = 0`, reporting every sweep of the iterative method.
    fn solve_observed(
        &self,
        problem: &FixedPolicy<'_>,
        observer: &mut dyn Observer,
    ) -> Result<PolicyEvaluationResult> {
        let settings = self.checked()?;
        check_policy(problem.mdp, problem.policy)?;
        let zero = vec![0.0; problem.mdp.num_states() * problem.mdp.num_actions()];
        evaluate(
            settings,
            problem.mdp,
            problem.policy,
            zero,
            &mut |sweep, residual| {
                observer.on_iteration(&Iteration::new(sweep, &[("residual", residual)]))
            },
        )
    }
}

/// Evaluates a checked `policy`, the iterative sweeps starting from `q0` (row-major; the Krylov
/// method starts from `V(x) = q0(x, h(x))`; ignored by the exact method); `report` sees every sweep and may stop the evaluation.
pub(crate) fn evaluate(
    settings: Checked<'_, PolicyEvaluation>,
    mdp: &FiniteMdp,
    policy: &[usize],
    q0: Vec<f64>,
    report: &mut dyn FnMut(usize, f64) -> std::ops::ControlFlow<()>,
) -> Result<PolicyEvaluationResult> {
    match settings.method {
        EvaluationMethod::Iterative {
            tolerance,
            max_sweeps,
        } => Ok(iterative(
            mdp,
            policy,
            q0,
            (tolerance, max_sweeps, settings.residual),
            settings.parallelism,
            report,
        )),
        EvaluationMethod::Exact => exact(mdp, policy),
        EvaluationMethod::Krylov {
            tolerance,
            max_iterations,
        } => krylov(
            mdp,
            policy,
            &q0,
            (tolerance, max_iterations),
            settings.parallelism,
            report,
        ),
    }
}

/// `V^h` by BiCGSTAB from `V(x) = q0(x, h(x))`, then `Q^h` by one backup of it.
fn krylov(
    mdp: &FiniteMdp,
    policy: &[usize],
    q0: &[f64],
    settings: (f64, usize),
    parallelism: Parallelism,
    report: &mut dyn FnMut(usize, f64) -> std::ops::ControlFlow<()>,
) -> Result<PolicyEvaluationResult> {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    if mdp.gamma() >= 1.0 {
        check_terminates(mdp, policy)?;
    }
    let system = PolicySystem::new(mdp, policy);
    let rhs = system.right_hand_side();
    let mut v: Vec<f64> = (0..states).map(|x| q0[x * actions + policy[x]]).collect();
    if let Some(terminal) = (mdp.gamma() >= 1.0).then(|| mdp.terminal_states()) {
        for (value, _) in v.iter_mut().zip(terminal).filter(|(_, t)| **t) {
            *value = 0.0;
        }
    }
    let solved = bicgstab(&system, &rhs, &mut v, settings, parallelism, report)?;
    let mut sweeper = Sweeper::from_values(mdp, v);
    sweeper.sweep(mdp, Backup::Optimal, parallelism);
    let iterations = solved.residuals.len();
    Ok(PolicyEvaluationResult {
        q: QTable::from_values(states, actions, sweeper.q).expect("shape kept by the sweep"),
        sweeps: iterations,
        residuals: solved.residuals,
        evaluations: (solved.products * states + states * actions) as u64,
        termination: if solved.stopped {
            Termination::Stopped
        } else {
            Termination::Converged
        },
    })
}

fn iterative(
    mdp: &FiniteMdp,
    policy: &[usize],
    q0: Vec<f64>,
    (tolerance, max_sweeps, measure): (f64, usize, ResidualOf),
    parallelism: Parallelism,
    report: &mut dyn FnMut(usize, f64) -> std::ops::ControlFlow<()>,
) -> PolicyEvaluationResult {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    let backup = Backup::Policy(policy);
    let mut sweeper = Sweeper::new(mdp, q0, backup);
    let mut residuals = Vec::new();
    let mut termination = Termination::IterationLimit;
    while residuals.len() < max_sweeps {
        let residual = match (sweeper.sweep(mdp, backup, parallelism), measure) {
            (of_q, ResidualOf::Q) => of_q,
            (_, ResidualOf::V) => sup_norm(sweeper.value_change()),
        };
        if !residual.is_finite() {
            sweeper.undo();
            termination = Termination::Diverged;
            break;
        }
        residuals.push(residual);
        let flow = report(residuals.len(), residual);
        if residual <= tolerance {
            termination = Termination::Converged;
            break;
        }
        if flow.is_break() {
            termination = Termination::Stopped;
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

/// `V^h` from `(I − γ P_h) V = r_h`, then `Q^h` from `V^h`. With `γ = 1` the rows of the
/// terminal states become `V(x) = 0`, after checking that the policy reaches them.
fn exact(mdp: &FiniteMdp, policy: &[usize]) -> Result<PolicyEvaluationResult> {
    let (states, actions) = (mdp.num_states(), mdp.num_actions());
    let gamma = mdp.gamma();
    let undiscounted = gamma >= 1.0;
    if undiscounted {
        check_terminates(mdp, policy)?;
    }
    let mut triplets = Vec::with_capacity(mdp.num_entries() / actions + states);
    let mut rhs = faer::Col::<f64>::zeros(states);
    let mut merged: Vec<(u32, f64)> = Vec::new();
    for (x, &u) in policy.iter().enumerate() {
        if undiscounted && mdp.terminal_states()[x] {
            triplets.push(Triplet::new(x, x, 1.0));
            continue;
        }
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
    // Only reached with γ = 1 when the policy terminates, where the matrix is invertible;
    // the words for γ = 1 stay in the messages for what rounding may still make singular.
    let hint = if undiscounted {
        " (gamma = 1 needs a policy that reaches a terminal state from every state)"
    } else {
        ""
    };
    // Running out of memory is no singularity: it is reported as what it is.
    let out_of_memory = |what: &str| Error::TooLarge {
        what: format!("the exact evaluation of {states} states"),
        detail: format!("memory ran out while {what} (the iterative evaluation needs far less)"),
    };
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(states, states, &triplets)
        .map_err(|e| match e {
            faer::sparse::CreationError::Generic(faer::sparse::FaerError::OutOfMemory) => {
                out_of_memory("assembling I - gamma P_h")
            }
            other => Error::Singular(format!("cannot assemble I - gamma P_h: {other:?}{hint}")),
        })?;
    let lu = matrix.sp_lu().map_err(|e| match e {
        faer::sparse::linalg::LuError::Generic(faer::sparse::FaerError::OutOfMemory) => {
            out_of_memory("factorizing I - gamma P_h")
        }
        other => Error::Singular(format!(
            "LU factorization of I - gamma P_h failed: {other:?}{hint}"
        )),
    })?;
    let v = lu.solve(&rhs);
    if let Some(x) = (0..states).find(|&x| !v[x].is_finite()) {
        return Err(Error::Singular(format!(
            "the solution of (I - gamma P_h) V = r_h is not finite at state {x}{hint}"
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

/// With `γ = 1`, `I − P_h` (terminal rows fixed to `V = 0`) is invertible exactly when every
/// state reaches a terminal state with positive probability under `h`: a breadth-first search
/// backwards from the terminal states along the policy's transitions.
fn check_terminates(mdp: &FiniteMdp, policy: &[usize]) -> Result<()> {
    let states = mdp.num_states();
    let terminal = mdp.terminal_states();
    // Predecessors of every state under h, in compressed rows.
    let mut start = vec![0usize; states + 1];
    let successors = |x: usize| {
        let row = mdp.row(x, policy[x]);
        row.next
            .iter()
            .zip(row.probability)
            .filter(|(_, p)| **p > 0.0)
            .map(|(&n, _)| n as usize)
    };
    for x in (0..states).filter(|&x| !terminal[x]) {
        for next in successors(x) {
            start[next + 1] += 1;
        }
    }
    for i in 0..states {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut predecessors = vec![0usize; start[states]];
    for x in (0..states).filter(|&x| !terminal[x]) {
        for next in successors(x) {
            predecessors[fill[next]] = x;
            fill[next] += 1;
        }
    }
    let mut reaches = terminal.to_vec();
    let mut queue: Vec<usize> = (0..states).filter(|&x| terminal[x]).collect();
    while let Some(x) = queue.pop() {
        for &before in &predecessors[start[x]..start[x + 1]] {
            if !reaches[before] {
                reaches[before] = true;
                queue.push(before);
            }
        }
    }
    match reaches.iter().position(|&r| !r) {
        None => Ok(()),
        Some(x) => Err(Error::Singular(format!(
            "I - gamma P_h is singular: gamma = 1 needs a policy that reaches a terminal state \
             from every state, and from state {x} this policy never does"
        ))),
    }
}
