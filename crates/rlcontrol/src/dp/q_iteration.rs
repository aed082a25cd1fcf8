//! Q-iteration (Alg. 3.1 deterministic, 3.2 stochastic).
//!
//! `Q_{ℓ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ max_u' Q_ℓ(x',u')]` from `Q_0 = 0`, until
//! `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε_QI`. The mapping is a γ-contraction, so the iterates converge to `Q*`
//! and `‖Q_{ℓ+1} − Q*‖∞ ≤ γ/(1−γ) ‖Q_{ℓ+1} − Q_ℓ‖∞`. Cost: `L |X||U| (2+|U|)` evaluations.

use super::bellman::{Backup, Sweeper, check_shape};
use super::{Parallelism, Termination, check_limit, check_tolerance};
use crate::error::Result;
use crate::mdp::FiniteMdp;
use crate::observe::{NoObserver, Observer};
use crate::tabular::QTable;

/// When Q-iteration stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StoppingRule {
    /// `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε` (exact equality allowed with `ε = 0`).
    #[default]
    Residual,
    /// `γ/(1−γ) ‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε`, which guarantees `‖Q_{ℓ+1} − Q*‖∞ ≤ ε`.
    DistanceToOptimum,
}

/// Settings of Q-iteration.
///
/// ```
/// use rlcontrol::dp::QIteration;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = QIteration { tolerance: 0.0, ..QIteration::default() }.solve(&robot).unwrap();
/// assert_eq!(result.iterations, 5);
/// assert_eq!(result.evaluations, 240);
/// assert_eq!(result.q.row(1), &[1.0, 0.625]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct QIteration {
    /// `ε_QI` of the stopping rule.
    pub tolerance: f64,
    /// Which quantity is compared with the tolerance.
    pub stopping: StoppingRule,
    /// Iteration limit `L_max`.
    pub max_iterations: usize,
    /// Keep every iterate `Q_1, …, Q_L` in the result.
    pub record_iterates: bool,
    /// Rayon or one thread.
    pub parallelism: Parallelism,
}

impl Default for QIteration {
    fn default() -> Self {
        QIteration {
            tolerance: 1e-9,
            stopping: StoppingRule::Residual,
            max_iterations: 10_000,
            record_iterates: false,
            parallelism: Parallelism::Rayon,
        }
    }
}

/// What Q-iteration returns.
#[derive(Debug, Clone, PartialEq)]
pub struct QIterationResult {
    /// The last iterate `Q_L`.
    pub q: QTable,
    /// Number of iterations `L` performed.
    pub iterations: usize,
    /// `‖Q_ℓ − Q_{ℓ−1}‖∞` for `ℓ = 1 … L`.
    pub residuals: Vec<f64>,
    /// The guaranteed distance to the optimum, `γ/(1−γ) ‖Q_L − Q_{L−1}‖∞`.
    pub error_bound: f64,
    /// The notes' cost: `L |X||U| (2+|U|)` function evaluations.
    pub evaluations: u64,
    /// Converged or stopped by the iteration limit.
    pub termination: Termination,
    /// `Q_1, …, Q_L` when [`QIteration::record_iterates`] is set.
    pub iterates: Vec<QTable>,
}

impl QIteration {
    /// Runs Q-iteration from `Q_0 = 0`.
    pub fn solve(&self, mdp: &FiniteMdp) -> Result<QIterationResult> {
        self.solve_from(
            mdp,
            QTable::zeros(mdp.num_states(), mdp.num_actions()),
            &mut NoObserver,
        )
    }

    /// Runs Q-iteration from `q0`, reporting each iteration to `observer`.
    pub fn solve_from(
        &self,
        mdp: &FiniteMdp,
        q0: QTable,
        observer: &mut dyn Observer,
    ) -> Result<QIterationResult> {
        check_tolerance("tolerance", self.tolerance)?;
        check_limit("max_iterations", self.max_iterations)?;
        check_shape(mdp, &q0)?;
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let gamma = mdp.gamma();
        let bound_factor = if gamma > 0.0 {
            gamma / (1.0 - gamma)
        } else {
            0.0
        };
        let mut sweeper = Sweeper::new(mdp, q0.values().to_vec(), Backup::Optimal);
        let mut residuals = Vec::new();
        let mut iterates = Vec::new();
        let mut termination = Termination::IterationLimit;
        while residuals.len() < self.max_iterations {
            let residual = sweeper.sweep(mdp, Backup::Optimal, self.parallelism);
            residuals.push(residual);
            observer.on_iteration(residuals.len(), residual);
            if self.record_iterates {
                iterates.push(QTable::from_values(states, actions, sweeper.q.clone())?);
            }
            let measured = match self.stopping {
                StoppingRule::Residual => residual,
                StoppingRule::DistanceToOptimum => bound_factor * residual,
            };
            if measured <= self.tolerance {
                termination = Termination::Converged;
                break;
            }
        }
        let iterations = residuals.len();
        Ok(QIterationResult {
            q: QTable::from_values(states, actions, sweeper.q)?,
            iterations,
            error_bound: bound_factor * residuals.last().copied().unwrap_or(0.0),
            residuals,
            evaluations: (iterations * states * actions * (2 + actions)) as u64,
            termination,
            iterates,
        })
    }
}
