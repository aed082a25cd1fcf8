//! Fuzzy Q-iteration (Alg. 8.1, model-based): interpolating basis functions (pyramidal BFs
//! with centres `x_i`) × discrete actions `u_j`;
//! `θ_{ℓ+1,[i,j]} = ρ(x_i,u_j) + γ max_j' Q̂(f(x_i,u_j), u_j'; θ_ℓ)` with
//! `Q̂(x, u_j; θ) = Σ_i φ_i(x) θ_{[i,j]}`, until `‖θ_{ℓ+1} − θ_ℓ‖∞ ≤ ε_QI`.
//!
//! The mapping is a γ-contraction (the BFs are nonnegative and sum to 1), so it converges, and
//! `‖Q* − Q̂(θ*)‖∞ ≤ 2ε/(1−γ)` where `ε` is the best approximation error of `Q*` by the BFs.
//! The successors `f(x_i, u_j)`, rewards and their sparse features are computed once, in
//! parallel over the centres; each iteration is then a sparse matrix–vector product.

use rayon::prelude::*;

use super::VectorState;
use crate::approx::{Features, LinearQ, SparseFeatures};
use crate::dp::Termination;
use crate::error::{Error, Result};
use crate::mdp::System;
use crate::random::seeded;

/// Settings of fuzzy Q-iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyQIteration {
    /// `ε_QI`.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
}

impl Default for FuzzyQIteration {
    fn default() -> Self {
        FuzzyQIteration {
            tolerance: 1e-6,
            max_iterations: 10_000,
        }
    }
}

/// What fuzzy Q-iteration returns.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyQResult<F> {
    /// `Q̂(x, u_j; θ)` with the final θ.
    pub q: LinearQ<F>,
    /// Iterations performed.
    pub iterations: usize,
    /// `‖θ_{ℓ+1} − θ_ℓ‖∞` per iteration.
    pub residuals: Vec<f64>,
    /// Converged or iteration limit.
    pub termination: Termination,
    /// Model evaluations (`f` and `ρ` once per centre and action).
    pub model_evaluations: u64,
}

impl FuzzyQIteration {
    /// Runs fuzzy Q-iteration for a deterministic `system` with discrete actions, with
    /// interpolating `features` whose centres are `centres` (row-major, `N × D`): `φ_k(x_i)`
    /// must be 1 for `k = i` and 0 otherwise, as for pyramidal BFs.
    pub fn solve<S, F>(&self, system: &S, features: F, centres: &[f64]) -> Result<FuzzyQResult<F>>
    where
        S: System<Action = usize>,
        S::State: VectorState,
        F: Features,
    {
        if !system.is_deterministic() {
            return Err(Error::Unsupported(
                "fuzzy Q-iteration needs a deterministic system".into(),
            ));
        }
        let actions = super::action_count(system)?;
        let (n, d) = (features.len(), features.dimension());
        if centres.len() != n * d {
            return Err(Error::Format(format!(
                "{} centre coordinates for {n} basis functions of dimension {d}",
                centres.len()
            )));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::setting(
                "tolerance",
                self.tolerance,
                "a finite number ≥ 0",
            ));
        }
        let gamma = system.gamma();
        // Successor features, rewards and terminal flags of every (centre, action).
        struct Successor {
            reward: f64,
            terminal: bool,
            phi: SparseFeatures,
        }
        let successors: Vec<Successor> = (0..n * actions)
            .into_par_iter()
            .map_init(
                || seeded(0),
                |rng, pair| {
                    let (i, j) = (pair / actions, pair % actions);
                    let x = S::State::from_slice(&centres[i * d..(i + 1) * d]);
                    let step = system.step(&x, &j, rng);
                    let mut phi = SparseFeatures::default();
                    features.eval(step.next_state.as_slice(), &mut phi);
                    Successor {
                        reward: step.reward,
                        terminal: step.terminated || system.is_terminal(&step.next_state),
                        phi,
                    }
                },
            )
            .collect();
        // θ in the LinearQ layout: θ[j·N + i].
        let mut theta = vec![0.0; n * actions];
        let mut next = vec![0.0; n * actions];
        let mut residuals = Vec::new();
        let mut termination = Termination::IterationLimit;
        while residuals.len() < self.max_iterations {
            let current = &theta;
            next.par_chunks_mut(n).enumerate().for_each(|(j, block)| {
                for (i, slot) in block.iter_mut().enumerate() {
                    let s = &successors[i * actions + j];
                    let best = if s.terminal {
                        0.0
                    } else {
                        (0..actions)
                            .map(|a| s.phi.dot(current, a * n))
                            .fold(f64::NEG_INFINITY, f64::max)
                    };
                    *slot = s.reward + gamma * best;
                }
            });
            let residual = theta
                .iter()
                .zip(&next)
                .fold(0.0, |m, (a, b)| f64::max(m, (a - b).abs()));
            std::mem::swap(&mut theta, &mut next);
            residuals.push(residual);
            if residual <= self.tolerance {
                termination = Termination::Converged;
                break;
            }
        }
        Ok(FuzzyQResult {
            q: LinearQ {
                features,
                actions,
                theta,
            },
            iterations: residuals.len(),
            residuals,
            termination,
            model_evaluations: 2 * (n * actions) as u64,
        })
    }
}
