//! Cross-entropy policy search with adaptive basis functions (Busoniu, Babuska, De Schutter &
//! Ernst 2010, ch. 6, "Approximate policy search with cross-entropy optimization of basis
//! functions"; Busoniu, Ernst, De Schutter & Babuska 2011).
//!
//! The policy is `N` Gaussian RBFs, each with a centre and a width per state dimension and a
//! discrete action; `h(x)` is the action of the RBF with the largest activation
//! ([`RbfPolicy`]). A policy's score is the weighted discounted return from a set `X0` of
//! representative initial states, `s(h) = Σ_{x0 ∈ X0} w(x0) R̂^h(x0)`, each return simulated
//! for `K` steps (the horizon formula `K = ⌈log_γ(ε_MC (1−γ)/‖ρ‖∞)⌉`, or a given number) and
//! averaged over `N_MC` rollouts on a stochastic system. Each CE iteration `τ`:
//!
//! 1. draws `N_CE` policies from the distribution `P(·; v_{τ−1})`
//!    ([`CrossEntropyDistribution`]: Gaussians for centres and widths, categorical
//!    distributions for the actions) and scores them;
//! 2. keeps the `⌈ρ_CE N_CE⌉` best (the elites; `λ_τ` is the worst elite score);
//! 3. refits every mean and standard deviation and every action probability to the elites
//!    (their maximum-likelihood estimates) and smooths:
//!    `v_τ = α_CE v_fitted + (1 − α_CE) v_{τ−1}`;
//! 4. stops when the score threshold has settled, `|λ_τ − λ_{τ−τ'}| ≤ ε_CE` for
//!    `τ' = 1, …, d_CE − 1` (the CE method's rule: Rubinstein & Kroese 2004, de Boer et al.
//!    2005, and Busoniu et al.'s policy search), or after `τ_max` iterations.
//!
//! It returns the best policy seen in any iteration and its score.
//!
//! Where this departs from the book (whose text was not at hand; the details below are this
//! implementation's choices, not the book's):
//! - Valid parameters: a sampled centre is projected onto the state box (clamped), a sampled
//!   width is taken in absolute value and raised to [`MIN_WIDTH_FRACTION`](crate::offline::MIN_WIDTH_FRACTION) of its side; the
//!   refit uses the projected values, the ones the policy used.
//! - The stopping rule watches `λ_τ` as the CE method does; `ε_CE` is an absolute tolerance on
//!   scores (scale it with the rewards).
//! - The initial distribution: centre means at the middle of the box, every standard deviation
//!   and every width mean half the box's side; uniform action probabilities.
//! - The elites are exactly the `⌈ρ_CE N_CE⌉` best (ties by sample index), not every sample
//!   scoring at least `λ_τ`.
//! - Ties of activations go to the smaller action index, and the argmax is taken on the
//!   exponents, so it never degenerates where every activation underflows.
//!
//! Sample `k` of iteration `τ` draws its parameters, and then its rollouts, from its own
//! generator seeded with `derive_seed(derive_seed(seed, τ), k)`; the samples are scored in
//! parallel and ranked in index order, so results are bit-identical for any thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::cross_entropy_policy::CrossEntropyDistribution;
use crate::approx::RbfPolicy;
use crate::data::VectorState;
use crate::error::{Error, Result};
use crate::eval::{horizon, rollout};
use crate::mdp::{System, action_count, state_box};
use crate::observe::{Iteration, Observer};
use crate::random::{derive_seed, seeded};
use crate::solver::{Parallelism, Solver, Termination};
use crate::validate::{self, Settings, number_text};

/// Settings of cross-entropy policy search with `N` adaptive RBFs (Busoniu et al. 2010, ch. 6):
/// per iteration `N_CE` policies drawn, the best `⌈ρ_CE N_CE⌉` refitted,
/// `v_τ = α_CE v_fitted + (1 − α_CE) v_{τ−1}`. Runs on any system with a box state space and
/// discrete actions (wrap a continuous one in [`DiscreteActions`](crate::mdp::DiscreteActions)).
///
/// The defaults are standard CE values (`ρ_CE = 0.05`, `α_CE = 0.7`, `d_CE = 5`,
/// `N_CE = 10 · N (2D + 1)`, ten draws per distribution parameter; `ε_MC = 0.01`), not values
/// checked against the book.
///
/// ```
/// use rlcontrol::prelude::*;
/// use rlcontrol::offline::CrossEntropyPolicySearch;
/// use rlcontrol::systems::DcMotor;
///
/// let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0])?;
/// let search = CrossEntropyPolicySearch {
///     rbfs: 2,
///     population: Some(20),
///     elite_fraction: 0.1,
///     max_iterations: 5,
///     steps: Some(50),
///     ..CrossEntropyPolicySearch::default()
/// };
/// let result = search.solve(&motor)?; // from the test state [−π, 0]
/// assert!(result.iterations <= 5 && result.rollouts == 20 * result.iterations as u64);
/// assert_eq!(result.history.len(), result.iterations);
/// // The best policy runs in the evaluation rollouts like any greedy policy.
/// let value = rlcontrol::eval::greedy_return(&motor, &result.policy, motor.test_state(), 50);
/// assert_eq!(value, result.score);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct CrossEntropyPolicySearch {
    /// Number of RBFs `N` (≥ 1).
    pub rbfs: usize,
    /// Policies drawn per iteration `N_CE` (≥ 1); `None`: `10 · N (2D + 1)`.
    pub population: Option<usize>,
    /// Elite fraction `ρ_CE ∈ (0, 1]`.
    pub elite_fraction: f64,
    /// Smoothing `α_CE ∈ (0, 1]`.
    pub smoothing: f64,
    /// Iteration limit `τ_max` (≥ 1).
    pub max_iterations: usize,
    /// `d_CE` (≥ 1): stop when `λ_τ` has stayed within `ε_CE` of itself over this many
    /// consecutive iterations (1: at the first iteration).
    pub patience: usize,
    /// `ε_CE` (≥ 0): the tolerance on changes of the score threshold `λ_τ`.
    pub tolerance: f64,
    /// Master seed of the draws (and of the rollouts of a stochastic system); the results are
    /// bit-identical for any thread count.
    pub seed: u64,
    /// Steps `K` of each scoring rollout; `None`: the horizon formula with
    /// [`return_accuracy`](Self::return_accuracy).
    pub steps: Option<usize>,
    /// `ε_MC > 0` of the horizon formula.
    pub return_accuracy: f64,
    /// Rollouts `N_MC` (≥ 1) per initial state on a stochastic system (one on a deterministic
    /// system).
    pub monte_carlo_runs: usize,
    /// The representative initial states `X0`; empty: the system's test state.
    pub initial_states: Vec<Vec<f64>>,
    /// Their weights `w(x0)` (finite, ≥ 0, not all 0); empty: `1/|X0|` each.
    pub weights: Vec<f64>,
    /// Rayon or one thread (the results are the same).
    pub parallelism: Parallelism,
}

impl Default for CrossEntropyPolicySearch {
    fn default() -> Self {
        CrossEntropyPolicySearch {
            rbfs: 9,
            population: None,
            elite_fraction: 0.05,
            smoothing: 0.7,
            max_iterations: 100,
            patience: 5,
            tolerance: 1e-3,
            seed: 0,
            steps: None,
            return_accuracy: 0.01,
            monte_carlo_runs: 1,
            initial_states: Vec::new(),
            weights: Vec::new(),
            parallelism: Parallelism::Rayon,
        }
    }
}

/// A fraction in `(0, 1]`.
fn open_unit(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= 1.0 {
        Ok(value)
    } else {
        Err(Error::setting(
            name,
            number_text(value),
            "a number in (0, 1]",
        ))
    }
}

impl Settings for CrossEntropyPolicySearch {
    fn check(&self) -> Result<()> {
        validate::at_least("rbfs", self.rbfs, 1)?;
        if let Some(population) = self.population {
            validate::at_least("population", population, 1)?;
        }
        open_unit("elite_fraction", self.elite_fraction)?;
        open_unit("smoothing", self.smoothing)?;
        validate::at_least("max_iterations", self.max_iterations, 1)?;
        validate::at_least("patience", self.patience, 1)?;
        validate::tolerance("tolerance", self.tolerance)?;
        if let Some(steps) = self.steps {
            validate::at_least("steps", steps, 1)?;
        }
        validate::positive("return_accuracy", self.return_accuracy)?;
        validate::at_least("monte_carlo_runs", self.monte_carlo_runs, 1)?;
        for x in &self.initial_states {
            for &v in x {
                validate::finite("initial_states", v)?;
            }
        }
        for &w in &self.weights {
            validate::tolerance("weights", w)?;
        }
        if !self.weights.is_empty() && self.weights.iter().sum::<f64>() <= 0.0 {
            return Err(Error::setting(
                "weights",
                format!("{:?}", self.weights),
                "weights ≥ 0, not all 0",
            ));
        }
        Ok(())
    }
}

/// Whether the last `d` thresholds `λ` of `history` all lie within `tolerance` of the latest.
pub(super) fn threshold_settled(
    history: &[CrossEntropyIteration],
    d: usize,
    tolerance: f64,
) -> bool {
    let Some(last) = history.last() else {
        return false;
    };
    history.len() >= d
        && history[history.len() - d..]
            .iter()
            .all(|h| (h.threshold - last.threshold).abs() <= tolerance)
}

/// One iteration of cross-entropy policy search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrossEntropyIteration {
    /// The best score of the iteration's population.
    pub best: f64,
    /// The mean score of its elites.
    pub elite_mean: f64,
    /// `λ_τ`, the worst elite score.
    pub threshold: f64,
    /// The distribution's spread after the update ([`CrossEntropyDistribution::spread`]).
    pub spread: f64,
}

/// What cross-entropy policy search returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct CrossEntropyResult {
    /// The best policy drawn in any iteration.
    pub policy: RbfPolicy,
    /// Its score `Σ_{x0} w(x0) R̂^h(x0)`.
    pub score: f64,
    /// One entry per iteration: best and elite-mean scores, `λ_τ`, spread.
    pub history: Vec<CrossEntropyIteration>,
    /// Iterations performed.
    pub iterations: usize,
    /// The sampling distribution after the last update.
    pub distribution: CrossEntropyDistribution,
    /// Simulated trajectories (policies × initial states × `N_MC`).
    pub rollouts: u64,
    /// Steps `K` of each rollout.
    pub steps: usize,
    /// Converged (`λ_τ` settled over `d_CE` iterations), iteration limit, or stopped by the
    /// observer.
    pub termination: Termination,
}

impl CrossEntropyPolicySearch {
    /// `N_CE`: the given population or `10 · N (2D + 1)`.
    pub fn population_size(&self, dimension: usize) -> usize {
        self.population
            .unwrap_or_else(|| 10usize.saturating_mul(self.rbfs.saturating_mul(2 * dimension + 1)))
    }
}

/// The scoring problem every sample of a run shares.
struct Scoring<'a, S: System> {
    system: &'a S,
    states: Vec<S::State>,
    weights: Vec<f64>,
    steps: usize,
    runs: usize,
}

impl<S> Scoring<'_, S>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    /// `Σ_{x0} w(x0) (1/N_MC) Σ_r R̂^h(x0)` with the eval rollouts, on `rng`'s stream.
    fn score(&self, policy: &RbfPolicy, rng: &mut crate::random::Rng) -> f64 {
        let gamma = self.system.gamma();
        let mut total = 0.0;
        for (x0, &w) in self.states.iter().zip(&self.weights) {
            let mut sum = 0.0;
            for _ in 0..self.runs {
                let h = |x: &S::State| policy.action(x.as_slice());
                sum +=
                    rollout(self.system, h, x0.clone(), self.steps, rng).discounted_return(gamma);
            }
            total += w * sum / self.runs as f64;
        }
        total
    }
}

impl<S> Solver<S> for CrossEntropyPolicySearch
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    type Output = CrossEntropyResult;

    /// Runs cross-entropy policy search on `system`, reporting every iteration with the
    /// distribution's spread.
    fn solve_observed(
        &self,
        system: &S,
        observer: &mut dyn Observer,
    ) -> Result<CrossEntropyResult> {
        let settings = self.checked()?;
        let actions = action_count(system)?;
        let (low, high) = state_box(system)?;
        let dimension = low.len();
        if low.iter().chain(&high).any(|v| !v.is_finite())
            || low.iter().zip(&high).any(|(l, h)| h <= l)
        {
            return Err(Error::Unsupported(
                "cross-entropy policy search needs a bounded state box of positive sides".into(),
            ));
        }
        let states: Vec<S::State> = if settings.initial_states.is_empty() {
            vec![system.test_state()]
        } else {
            settings.initial_states.iter().map(|x| {
                if x.len() == dimension {
                    // The scores are rollouts from these states: they start in the box.
                    crate::eval::check_start(system, x)?;
                    Ok(S::State::from_slice(x))
                } else {
                    Err(Error::Shape(format!(
                        "initial state {x:?} has {} coordinates, the system's states {dimension}",
                        x.len()
                    )))
                }
            }).collect::<Result<_>>()?
        };
        let weights = if settings.weights.is_empty() {
            vec![1.0 / states.len() as f64; states.len()]
        } else if settings.weights.len() == states.len() {
            settings.weights.clone()
        } else {
            return Err(Error::Shape(format!(
                "{} weights for {} initial states",
                settings.weights.len(),
                states.len()
            )));
        };
        let (reward_low, reward_high) = system.reward_range();
        let steps = match settings.steps {
            Some(steps) => steps,
            None => horizon(
                system.gamma(),
                settings.return_accuracy,
                reward_low.abs().max(reward_high.abs()),
            )?,
        };
        let runs = if system.is_deterministic() {
            1
        } else {
            settings.monte_carlo_runs
        };
        let population = settings.population_size(dimension);
        let per_policy = settings
            .rbfs
            .saturating_mul(2 * dimension + 1)
            .saturating_mul(8)
            + 128;
        crate::memory::ensure(
            "population",
            population,
            crate::memory::Size::of(population, per_policy),
        )?;
        let scoring = Scoring {
            system,
            states,
            weights,
            steps,
            runs,
        };
        let elites =
            ((settings.elite_fraction * population as f64).ceil() as usize).clamp(1, population);
        let rollouts_per_iteration = (population as u64)
            .saturating_mul(scoring.states.len() as u64)
            .saturating_mul(runs as u64);

        let mut distribution =
            CrossEntropyDistribution::initial(settings.rbfs, actions, &low, &high);
        let mut best: Option<(RbfPolicy, f64)> = None;
        let mut history = Vec::new();
        let mut termination = Termination::IterationLimit;
        for iteration in 1..=settings.max_iterations {
            let stream = derive_seed(settings.seed, iteration as u64);
            let draw = |k: usize| {
                let mut rng = seeded(derive_seed(stream, k as u64));
                let policy = distribution.sample(&mut rng);
                let score = scoring.score(&policy, &mut rng);
                (policy, score)
            };
            let drawn: Vec<(RbfPolicy, f64)> = match settings.parallelism {
                Parallelism::Rayon => (0..population).into_par_iter().map(draw).collect(),
                Parallelism::Sequential => (0..population).map(draw).collect(),
            };
            let order = ranking(drawn.iter().map(|(_, s)| *s));
            let elite: Vec<&RbfPolicy> = order[..elites].iter().map(|&k| &drawn[k].0).collect();
            let elite_mean =
                order[..elites].iter().map(|&k| drawn[k].1).sum::<f64>() / elites as f64;
            let (top, top_score) = &drawn[order[0]];
            if best
                .as_ref()
                .is_none_or(|(_, s)| rank_key(*top_score) > rank_key(*s))
            {
                best = Some((top.clone(), *top_score));
            }
            distribution.refit(&elite, settings.smoothing);
            let spread = distribution.spread();
            history.push(CrossEntropyIteration {
                best: *top_score,
                elite_mean,
                threshold: drawn[order[elites - 1]].1,
                spread,
            });
            let quantities = [
                ("spread", spread),
                ("best_score", *top_score),
                ("threshold", drawn[order[elites - 1]].1),
            ];
            let record = Iteration::new(iteration, &quantities);
            if observer.on_iteration(&record).is_break() {
                termination = Termination::Stopped;
                break;
            }
            if threshold_settled(&history, settings.patience, settings.tolerance) {
                termination = Termination::Converged;
                break;
            }
        }
        let iterations = history.len();
        let (policy, score) = best.expect("at least one iteration ran");
        Ok(CrossEntropyResult {
            policy,
            score,
            history,
            iterations,
            distribution,
            rollouts: rollouts_per_iteration.saturating_mul(iterations as u64),
            steps,
            termination,
        })
    }
}

/// The ranking key of a score: NaN ranks below every number.
fn rank_key(score: f64) -> f64 {
    if score.is_nan() {
        f64::NEG_INFINITY
    } else {
        score
    }
}

/// Sample indices by decreasing score, ties by index (a stable sort).
pub(super) fn ranking(scores: impl Iterator<Item = f64>) -> Vec<usize> {
    let keys: Vec<f64> = scores.map(rank_key).collect();
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| keys[b].total_cmp(&keys[a]));
    order
}
