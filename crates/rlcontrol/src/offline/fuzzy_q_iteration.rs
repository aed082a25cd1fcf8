//! Fuzzy Q-iteration (Alg. 8.1, model-based): interpolating basis functions (pyramidal BFs
//! with centres `x_i`) × discrete actions `u_j`;
//! `θ_{ℓ+1,[i,j]} = ρ(x_i,u_j) + γ max_j' Q̂(f(x_i,u_j), u_j'; θ_ℓ)` with
//! `Q̂(x, u_j; θ) = Σ_i φ_i(x) θ_{[i,j]}`, until `‖θ_{ℓ+1} − θ_ℓ‖∞ ≤ ε_QI`.
//!
//! The mapping is a γ-contraction (the BFs are nonnegative and sum to 1), so it converges, and
//! `‖Q* − Q̂(θ*)‖∞ ≤ 2ε/(1−γ)` where `ε` is the best approximation error of `Q*` by the BFs.
//!
//! The iteration *is* a sweep of the exact-DP kernel on a finite MDP: its states are the
//! centres (plus one absorbing state for terminal successors), the row of `(x_i, u_j)` holds
//! the weights `φ_k(f(x_i,u_j))` as probabilities and `ρ(x_i,u_j)` as reward, and the backup
//! takes `max_j' Σ_k φ_k θ_{[k,j']}` (the interpolated value of the successor). The model is
//! evaluated once per centre and action, in parallel; the iterations then run on the kernel
//! of Q-iteration — in parallel, bit-identical for any thread count, with its stopping rules
//! and observers.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::approx::{Interpolating, LinearQ, SparseFeatures};
use crate::data::VectorState;
use crate::dp::{Backup, QIteration, StoppingRule, iterate};
use crate::error::{Error, Result};
use crate::mdp::{FiniteMdp, System, TransitionTable, action_count};
use crate::observe::Observer;
use crate::random::seeded;
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings};

/// The problem of fuzzy Q-iteration: a deterministic system with discrete actions (its model)
/// and an interpolating basis over its states.
#[derive(Debug, Clone)]
pub struct ModelBased<'a, S, F> {
    /// The deterministic system, restricted to discrete actions.
    pub system: &'a S,
    /// The interpolating basis (e.g. a [`TriangularGrid`](crate::approx::basis::TriangularGrid)).
    pub basis: F,
}

/// Settings of fuzzy Q-iteration (Alg. 8.1):
/// `θ_{ℓ+1,[i,j]} = ρ(x_i,u_j) + γ max_j' Σ_k φ_k(f(x_i,u_j)) θ_{ℓ,[k,j']}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FuzzyQIteration {
    /// `ε_QI` (≥ 0).
    pub tolerance: f64,
    /// Iteration limit (≥ 1).
    pub max_iterations: usize,
    /// Compare the tolerance with the residual or with the guaranteed distance to the fixed
    /// point, `γ/(1−γ)` times the residual.
    pub stopping: StoppingRule,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
}

impl Default for FuzzyQIteration {
    fn default() -> Self {
        FuzzyQIteration {
            tolerance: 1e-6,
            max_iterations: 10_000,
            stopping: StoppingRule::Residual,
            parallelism: Parallelism::Rayon,
        }
    }
}

impl Settings for FuzzyQIteration {
    fn check(&self) -> Result<()> {
        validate::tolerance("tolerance", self.tolerance)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

impl FuzzyQIteration {
    /// The same loop as Q-iteration's.
    fn as_q_iteration(&self) -> QIteration {
        QIteration {
            tolerance: self.tolerance,
            stopping: self.stopping,
            max_iterations: self.max_iterations,
            record_iterates: false,
            parallelism: self.parallelism,
            single_precision_gather: false,
        }
    }
}

/// What fuzzy Q-iteration returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct FuzzyQResult<F> {
    /// `Q̂(x, u_j; θ)` with the final θ.
    pub q: LinearQ<F>,
    /// Iterations performed.
    pub iterations: usize,
    /// `‖θ_{ℓ+1} − θ_ℓ‖∞` per iteration.
    pub residuals: Vec<f64>,
    /// Converged, iteration limit, or stopped by the observer.
    pub termination: Termination,
    /// Model evaluations (`f` and `ρ` once per centre and action).
    pub model_evaluations: u64,
}

impl<S, F> Solver<ModelBased<'_, S, F>> for FuzzyQIteration
where
    S: System<Action = usize>,
    S::State: VectorState,
    F: Interpolating + Clone,
{
    type Output = FuzzyQResult<F>;

    /// Runs fuzzy Q-iteration from `θ_0 = 0`, reporting every iteration.
    fn solve_observed(
        &self,
        problem: &ModelBased<'_, S, F>,
        observer: &mut dyn Observer,
    ) -> Result<FuzzyQResult<F>> {
        let settings = self.checked()?;
        let system = problem.system;
        if !system.is_deterministic() {
            return Err(Error::Unsupported(
                "fuzzy Q-iteration needs a deterministic system".into(),
            ));
        }
        let actions = action_count(system)?;
        let features = problem.basis.clone();
        let n = features.len();
        let mdp = interpolated_mdp(system, &features, actions)?;
        let q_iteration = settings.as_q_iteration();
        let run = iterate(q_iteration.checked()?, &mdp, Backup::Interpolated, observer)?;
        // θ in the LinearQ layout, θ[j·N + i], from Q[i·|U| + j] (the absorbing state dropped).
        let mut theta = vec![0.0; n * actions];
        for i in 0..n {
            for j in 0..actions {
                theta[j * n + i] = run.q[i * actions + j];
            }
        }
        Ok(FuzzyQResult {
            q: LinearQ {
                features,
                actions,
                theta,
            },
            iterations: run.residuals.len(),
            residuals: run.residuals,
            termination: run.termination,
            model_evaluations: 2 * (n * actions) as u64,
        })
    }
}

/// The finite MDP whose Q-iteration with the interpolated backup is fuzzy Q-iteration: states
/// `0..N` are the centres, state `N` absorbs terminal successors; row `(i, j)` holds
/// `(k, φ_k(f(x_i, u_j)), ρ(x_i, u_j))` for the nonzero weights.
fn interpolated_mdp<S, F>(system: &S, features: &F, actions: usize) -> Result<FiniteMdp>
where
    S: System<Action = usize>,
    S::State: VectorState,
    F: Interpolating,
{
    let (n, d) = (features.len(), features.dimension());
    let absorbing = n;
    let states = n + 1;
    if states > u32::MAX as usize {
        return Err(Error::TooLarge {
            what: "fuzzy Q-iteration".into(),
            detail: format!("{n} basis functions exceed the limit of {}", u32::MAX),
        });
    }
    // The model, and the successor weights of every pair (at most 2^D each) before it.
    let pairs = n.saturating_mul(actions);
    let weights = 1usize << d.min(20);
    let entries = pairs.saturating_mul(weights);
    TransitionTable::ensure_fits("centres", n, states, actions, entries)?;
    crate::memory::ensure(
        "centres",
        n,
        TransitionTable::model_size(states, actions, entries)
            .plus(crate::memory::Size::of(entries, 12))
            .plus(crate::memory::Size::of(pairs, 64)),
    )?;
    // Successor weights and reward of every (centre, action), computed once in parallel.
    let rows: Vec<(f64, Option<SparseFeatures>)> = (0..n * actions)
        .into_par_iter()
        .map_init(
            || (seeded(0), vec![0.0; d]),
            |(rng, centre), pair| {
                let (i, j) = (pair / actions, pair % actions);
                features.centre_into(i, centre);
                let x = S::State::from_slice(centre);
                let step = system.step(&x, &j, rng);
                if step.terminated || system.is_terminal(&step.next_state) {
                    return (step.reward, None);
                }
                let mut phi = SparseFeatures::default();
                features.eval(step.next_state.as_slice(), &mut phi);
                (step.reward, Some(phi))
            },
        )
        .collect();
    let entries: usize = rows
        .iter()
        .map(|(_, phi)| phi.as_ref().map_or(1, SparseFeatures::len))
        .sum::<usize>()
        + actions;
    let mut table = TransitionTable {
        states,
        actions,
        row_start: Vec::with_capacity(states * actions + 1),
        next: Vec::with_capacity(entries),
        probability: Vec::with_capacity(entries),
        reward: Vec::with_capacity(entries),
    };
    let mut expected = Vec::with_capacity(states * actions);
    for (reward, phi) in &rows {
        table.row_start.push(table.next.len());
        match phi {
            None => {
                table.next.push(absorbing as u32);
                table.probability.push(1.0);
                table.reward.push(*reward);
            }
            Some(phi) => {
                for (k, w) in phi.iter() {
                    table.next.push(k as u32);
                    table.probability.push(w);
                    table.reward.push(*reward);
                }
            }
        }
        expected.push(*reward);
    }
    for _ in 0..actions {
        table.row_start.push(table.next.len());
        table.next.push(absorbing as u32);
        table.probability.push(1.0);
        table.reward.push(0.0);
        expected.push(0.0);
    }
    table.row_start.push(table.next.len());
    let mdp = FiniteMdp::new(table, system.gamma()).map_err(|e| {
        Error::Unsupported(format!(
            "the basis is not interpolating (its weights must be ≥ 0 and sum to 1): {e}"
        ))
    })?;
    // Every entry of a row shares its reward, so r̄ is that reward exactly (not a rounded sum).
    mdp.with_expected_rewards(expected)
}
