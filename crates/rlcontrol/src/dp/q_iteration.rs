//! Q-iteration (Alg. 3.1 deterministic, 3.2 stochastic).
//!
//! `Q_{ℓ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ max_u' Q_ℓ(x',u')]` from `Q_0 = 0`, until
//! `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε_QI`. For `γ < 1` the mapping is a γ-contraction, so the iterates
//! converge to `Q*` and `‖Q_{ℓ+1} − Q*‖∞ ≤ γ/(1−γ) ‖Q_{ℓ+1} − Q_ℓ‖∞`. For `γ = 1` (an
//! undiscounted model) nothing guarantees convergence: the iteration runs until the residual
//! meets the tolerance or the iteration limit, the error bound is `f64::INFINITY` and the
//! [`StoppingRule::DistanceToOptimum`] rule is refused. Cost: `L |X||U| (2+|U|)` evaluations.

use serde::{Deserialize, Serialize};

use super::bellman::{Backup, Sweeper};
use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::observe::{Iteration, Observer};
use crate::solver::{Parallelism, Solver, Termination};
use crate::tabular::QTable;
use crate::validate::{self, Checked, Settings};

/// When Q-iteration stops.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum StoppingRule {
    /// `‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε` (exact equality allowed with `ε = 0`).
    #[default]
    Residual,
    /// `γ/(1−γ) ‖Q_{ℓ+1} − Q_ℓ‖∞ ≤ ε`, which guarantees `‖Q_{ℓ+1} − Q*‖∞ ≤ ε`. Needs `γ < 1`:
    /// on a model with `γ = 1` the solver returns an [`Error::InvalidSetting`] naming the rule.
    DistanceToOptimum,
}

/// Settings of Q-iteration (Alg. 3.1/3.2):
/// `Q_{ℓ+1}(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ max_u' Q_ℓ(x',u')]` from `Q_0 = 0`.
///
/// ```
/// use rlcontrol::prelude::*;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let result = QIteration { tolerance: 0.0, ..QIteration::default() }.solve(&robot).unwrap();
/// assert_eq!(result.iterations, 5);
/// assert_eq!(result.evaluations, 240);
/// assert_eq!(result.q.row(1), &[1.0, 0.625]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct QIteration {
    /// `ε_QI` of the stopping rule (≥ 0).
    pub tolerance: f64,
    /// Which quantity is compared with the tolerance.
    pub stopping: StoppingRule,
    /// Iteration limit `L_max` (≥ 1).
    pub max_iterations: usize,
    /// Keep every iterate `Q_1, …, Q_L` in the result.
    pub record_iterates: bool,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
    /// Opt-in: the first sweeps gather the successor values `V(x')` from a copy of `V`
    /// rounded to `f32` (half the bytes of the random reads of a sweep, which dominate beyond
    /// the cache; `Q`, `V` and the sums stay `f64`). Such a sweep is off the exact one by at
    /// most `δ = γ 2⁻²⁴ ‖V‖∞`, so its residual stalls near `2δ`; once the residual is at most
    /// `64 δ` or meets the stopping rule, the remaining sweeps gather in `f64`. The last sweep
    /// is thus always exact, and the stopping rule and [`QIterationResult::error_bound`] keep
    /// their meaning (`‖Q_L − Q*‖∞ ≤ γ/(1−γ) ‖Q_L − Q_{L−1}‖∞`); the iterates, their number
    /// and `Q_L` differ from the `f64` run's within that bound. `false` (the default) keeps
    /// the `f64` sweeps throughout, bit for bit as before.
    pub single_precision_gather: bool,
}

impl Default for QIteration {
    fn default() -> Self {
        QIteration {
            tolerance: 1e-9,
            stopping: StoppingRule::Residual,
            max_iterations: 10_000,
            record_iterates: false,
            parallelism: Parallelism::Rayon,
            single_precision_gather: false,
        }
    }
}

impl Settings for QIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

/// What Q-iteration returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct QIterationResult {
    /// The last iterate `Q_L`.
    pub q: QTable,
    /// Number of iterations `L` performed.
    pub iterations: usize,
    /// `‖Q_ℓ − Q_{ℓ−1}‖∞` for `ℓ = 1 … L`.
    pub residuals: Vec<f64>,
    /// The guaranteed distance to the optimum, `γ/(1−γ) ‖Q_L − Q_{L−1}‖∞`; `f64::INFINITY`
    /// when `γ = 1`, where no bound holds.
    pub error_bound: f64,
    /// The notes' cost: `L |X||U| (2+|U|)` function evaluations.
    pub evaluations: u64,
    /// Converged, stopped by the iteration limit or by the observer.
    pub termination: Termination,
    /// `Q_1, …, Q_L` when [`QIteration::record_iterates`] is set.
    pub iterates: Vec<QTable>,
}

impl Solver<FiniteMdp> for QIteration {
    type Output = QIterationResult;

    /// Runs Q-iteration from `Q_0 = 0`, reporting `(ℓ, ‖Q_ℓ − Q_{ℓ−1}‖∞)` after every
    /// iteration.
    fn solve_observed(
        &self,
        mdp: &FiniteMdp,
        observer: &mut dyn Observer,
    ) -> Result<QIterationResult> {
        let settings = self.checked()?;
        if settings.stopping == StoppingRule::DistanceToOptimum && mdp.gamma() >= 1.0 {
            return Err(Error::setting(
                "stopping",
                "distance-to-optimum",
                "the residual rule when gamma = 1 (the distance bound γ/(1−γ) needs gamma < 1)",
            ));
        }
        let (states, actions) = (mdp.num_states(), mdp.num_actions());
        let run = iterate(settings, mdp, Backup::Optimal, observer)?;
        let iterations = run.residuals.len();
        let error_bound = if mdp.gamma() >= 1.0 {
            f64::INFINITY
        } else {
            error_bound_factor(mdp.gamma()) * run.residuals.last().copied().unwrap_or(0.0)
        };
        Ok(QIterationResult {
            q: QTable::from_values(states, actions, run.q)?,
            iterations,
            error_bound,
            residuals: run.residuals,
            evaluations: (iterations * states * actions * (2 + actions)) as u64,
            termination: run.termination,
            iterates: run
                .iterates
                .into_iter()
                .map(|q| QTable::from_values(states, actions, q))
                .collect::<Result<_>>()?,
        })
    }
}

/// `γ/(1−γ)`, the factor from the last residual to the guaranteed distance to the fixed point
/// (infinite for `γ = 1`).
fn error_bound_factor(gamma: f64) -> f64 {
    if gamma > 0.0 {
        gamma / (1.0 - gamma)
    } else {
        0.0
    }
}

/// The residual at which the `f32` gather gives way to `f64`: `64 δ`, `δ = γ 2⁻²⁴ ‖V‖∞` the
/// most an `f32` gather changes a backup.
fn switch_threshold(v: &[f64], gamma: f64) -> f64 {
    let largest = v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    64.0 * gamma * 2f64.powi(-24) * largest
}

/// What the iteration loop produced: the last iterate (row-major), the residuals, how it ended
/// and, when recorded, every iterate.
pub(crate) struct Iterated {
    pub(crate) q: Vec<f64>,
    pub(crate) residuals: Vec<f64>,
    pub(crate) termination: Termination,
    pub(crate) iterates: Vec<Vec<f64>>,
}

/// The loop of Q-iteration with the sweep `backup` (optimal, or interpolated for fuzzy
/// Q-iteration) from `Q_0 = 0`: sweeps until the stopping rule holds, the limit is reached or
/// the observer stops it.
pub(crate) fn iterate(
    settings: Checked<'_, QIteration>,
    mdp: &FiniteMdp,
    backup: Backup<'_>,
    observer: &mut dyn Observer,
) -> Result<Iterated> {
    let bound_factor = error_bound_factor(mdp.gamma());
    let q0 = vec![0.0; mdp.num_states() * mdp.num_actions()];
    let mut sweeper = Sweeper::new(mdp, q0, backup);
    let mut single = settings.single_precision_gather && !matches!(backup, Backup::Interpolated);
    if single {
        sweeper.gather_single_precision(settings.parallelism);
    }
    let mut residuals = Vec::new();
    let mut iterates = Vec::new();
    // The recorded iterates may use at most half the available memory: the run stops with an
    // error naming the setting rather than growing until the allocator aborts.
    let iterate_bytes = crate::memory::Size::of(mdp.num_states() * mdp.num_actions(), 8);
    let memory = if settings.record_iterates {
        crate::memory::available() / 2
    } else {
        0
    };
    let mut termination = Termination::IterationLimit;
    while residuals.len() < settings.max_iterations {
        let residual = sweeper.sweep(mdp, backup, settings.parallelism);
        if !residual.is_finite() {
            // A value overflowed (or became NaN): keep the last finite iterate.
            sweeper.undo();
            termination = Termination::Diverged;
            break;
        }
        residuals.push(residual);
        let flow =
            observer.on_iteration(&Iteration::new(residuals.len(), &[("residual", residual)]));
        if settings.record_iterates {
            let need = iterate_bytes.times(iterates.len() + 1);
            if !need.fits(memory) {
                return Err(crate::memory::too_large(
                    "record_iterates",
                    format!("true over {} iterations", iterates.len() + 1),
                    need,
                    memory,
                ));
            }
            iterates.push(sweeper.q.clone());
        }
        let measured = match settings.stopping {
            StoppingRule::Residual => residual,
            StoppingRule::DistanceToOptimum => bound_factor * residual,
        };
        if single
            && (measured <= settings.tolerance
                || residual <= switch_threshold(&sweeper.v, mdp.gamma()))
        {
            // From here on exact sweeps: the one that stops is never an f32 gather.
            sweeper.gather_double_precision();
            single = false;
            if flow.is_break() {
                termination = Termination::Stopped;
                break;
            }
            continue;
        }
        if measured <= settings.tolerance {
            termination = Termination::Converged;
            break;
        }
        if flow.is_break() {
            termination = Termination::Stopped;
            break;
        }
    }
    Ok(Iterated {
        q: sweeper.q,
        residuals,
        termination,
        iterates,
    })
}
