//! Least-squares policy iteration (Alg. 8.4): repeat `θ_{k+1} = LSTD-Q(h_k)`,
//! `h_{k+1}(x) = argmax_u φ(x,u)ᵀ θ_{k+1}` (the greedy policy, computed on demand at the
//! samples' next states), from an initial policy `h_0`, until θ stops changing
//! (`‖θ_{k+1} − θ_k‖∞ ≤ ε`) or the policy stops changing on the samples; a return to an
//! earlier parameter vector is reported as an oscillation.

use super::{LstdqProblem, Samples};
use crate::approx::{Features, LinearQ};
use crate::dp::Termination;
use crate::error::{Error, Result};

/// The policy LSPI starts from.
#[derive(Debug, Clone, PartialEq)]
pub enum InitialPolicy {
    /// The same action everywhere (the literature starts at an end of the action range).
    Constant(usize),
    /// Greedy in these parameters.
    Greedy(Vec<f64>),
}

/// Settings of LSPI.
#[derive(Debug, Clone, PartialEq)]
pub struct Lspi {
    /// Ridge term added to `A/n_s` (0 for none; reported in the result).
    pub ridge: f64,
    /// `ε`: stop when `‖θ_{k+1} − θ_k‖∞ ≤ ε`.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// `h_0`.
    pub initial_policy: InitialPolicy,
}

impl Default for Lspi {
    fn default() -> Self {
        Lspi {
            ridge: 0.0,
            tolerance: 1e-6,
            max_iterations: 100,
            initial_policy: InitialPolicy::Constant(0),
        }
    }
}

/// What LSPI returns.
#[derive(Debug, Clone, PartialEq)]
pub struct LspiResult<F> {
    /// The final approximator `Q̂(x,u) = φ(x,u)ᵀ θ`.
    pub q: LinearQ<F>,
    /// Policy evaluations performed.
    pub iterations: usize,
    /// `‖θ_{k+1} − θ_k‖∞` per iteration (the first against θ = 0).
    pub residuals: Vec<f64>,
    /// Samples whose greedy next action changed, per iteration.
    pub policy_changes: Vec<usize>,
    /// Converged, oscillating or iteration limit.
    pub termination: Termination,
    /// The period of the oscillation, when oscillating.
    pub period: Option<usize>,
    /// The ridge term used.
    pub ridge: f64,
}

impl Lspi {
    /// Runs LSPI with `features` × `actions` discrete actions on `samples`, discount `gamma`.
    pub fn solve<F: Features + Clone>(
        &self,
        features: F,
        actions: usize,
        gamma: f64,
        samples: &Samples,
    ) -> Result<LspiResult<F>> {
        let problem = LstdqProblem::new(&features, actions, gamma, samples)?;
        self.solve_problem(&problem, features, actions)
    }

    /// Runs LSPI on precomputed LSTD-Q data.
    pub fn solve_problem<F: Features + Clone>(
        &self,
        problem: &LstdqProblem,
        features: F,
        actions: usize,
    ) -> Result<LspiResult<F>> {
        if self.max_iterations == 0 {
            return Err(Error::setting("max_iterations", 0, "at least 1"));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::setting(
                "tolerance",
                self.tolerance,
                "a finite number ≥ 0",
            ));
        }
        let n = problem.num_parameters();
        let samples = problem.num_samples();
        let mut next_actions = vec![0; samples];
        let mut theta = vec![0.0; n];
        match &self.initial_policy {
            InitialPolicy::Constant(u) if *u < actions => next_actions.fill(*u),
            InitialPolicy::Constant(u) => {
                return Err(Error::setting("initial policy", u, "an action index"));
            }
            InitialPolicy::Greedy(t) if t.len() == n => {
                theta = t.clone();
                problem.greedy_next_actions(&theta, &mut next_actions);
            }
            InitialPolicy::Greedy(t) => {
                return Err(Error::setting(
                    "initial parameters",
                    format!("{} values", t.len()),
                    &format!("{n} values"),
                ));
            }
        }
        let mut history: Vec<Vec<f64>> = Vec::new();
        let mut result = LspiResult {
            q: LinearQ::zeros(features, actions),
            iterations: 0,
            residuals: Vec::new(),
            policy_changes: Vec::new(),
            termination: Termination::IterationLimit,
            period: None,
            ridge: self.ridge,
        };
        let mut greedy = vec![0; samples];
        while result.iterations < self.max_iterations {
            let next = problem.evaluate(&next_actions, self.ridge)?;
            result.iterations += 1;
            let residual = max_distance(&next, &theta);
            result.residuals.push(residual);
            problem.greedy_next_actions(&next, &mut greedy);
            let changes = greedy
                .iter()
                .zip(&next_actions)
                .filter(|(a, b)| a != b)
                .count();
            result.policy_changes.push(changes);
            history.push(theta);
            theta = next;
            if residual <= self.tolerance || changes == 0 {
                result.termination = Termination::Converged;
                break;
            }
            // A limit cycle: θ comes back close to an earlier iterate.
            if let Some(back) = history
                .iter()
                .rev()
                .skip(1)
                .position(|old| max_distance(old, &theta) <= self.tolerance)
            {
                result.termination = Termination::Oscillating;
                result.period = Some(back + 2);
                break;
            }
            std::mem::swap(&mut next_actions, &mut greedy);
        }
        result.q.theta = theta;
        Ok(result)
    }
}

fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0, |m, (x, y)| f64::max(m, (x - y).abs()))
}
