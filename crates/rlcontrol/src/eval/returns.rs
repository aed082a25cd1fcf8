//! Returns and the horizon formulas of chapter 1 of the notes.

use crate::error::{Error, Result};
use crate::validate;

/// `Σ_k γ^k r_{k+1}` of a reward sequence.
///
/// ```
/// assert_eq!(rlcontrol::eval::discounted_return(&[1.0, 1.0, 1.0], 0.5), 1.75);
/// ```
pub fn discounted_return(rewards: &[f64], gamma: f64) -> f64 {
    rewards.iter().rev().fold(0.0, |acc, r| r + gamma * acc)
}

/// The horizon `K = ⌈log_γ(ε_MC (1−γ) / ‖ρ‖∞)⌉` after which the tail of any discounted return is
/// below `accuracy`, so a K-step simulation estimates the infinite-horizon return within it.
///
/// With `‖ρ‖∞ = 0` every return is 0 and `K = 0`; with `γ = 0` one step is exact and `K = 1`.
///
/// ```
/// // The cleaning robot: ε_MC = 0.01, ‖ρ‖∞ = 5, γ = 0.5.
/// assert_eq!(rlcontrol::eval::horizon(0.5, 0.01, 5.0).unwrap(), 10);
/// ```
pub fn horizon(gamma: f64, accuracy: f64, reward_bound: f64) -> Result<usize> {
    validate::gamma("gamma", gamma)?;
    validate::positive("accuracy", accuracy)?;
    validate::tolerance("reward bound", reward_bound)?;
    if reward_bound == 0.0 {
        return Ok(0);
    }
    if gamma == 0.0 {
        return Ok(1);
    }
    let k = (accuracy * (1.0 - gamma) / reward_bound).ln() / gamma.ln();
    Ok(k.ceil().max(0.0) as usize)
}

/// The smallest `γ` that keeps the weight `γ^k*` of the reward at step `k*` at least `weight`:
/// `γ = weight^(1/k*)`.
///
/// ```
/// // Sampling time 0.25 s, settled at 15 s: k* = 60; w = 0.05.
/// let gamma = rlcontrol::eval::gamma_for_settling(0.05, 60).unwrap();
/// assert!((gamma - 0.9513).abs() < 1e-4);
/// ```
pub fn gamma_for_settling(weight: f64, steps: usize) -> Result<f64> {
    if !(weight > 0.0 && weight < 1.0) {
        return Err(Error::setting("weight", weight, "a number in (0, 1)"));
    }
    if steps == 0 {
        return Err(Error::setting("steps", steps, "at least 1"));
    }
    Ok(weight.powf(1.0 / steps as f64))
}
