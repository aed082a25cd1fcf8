//! Offline approximate RL and DP (SPEC §8): fuzzy Q-iteration (model-based), fitted
//! Q-iteration with any regressor, approximate policy iteration with fitted policy
//! evaluation, LSTD-Q and least-squares policy iteration, and the transition samples they
//! learn from.

mod approximate_policy_iteration;
mod fit;
mod fitted_q_iteration;
mod fuzzy_q_iteration;
mod lspi;
mod lstdq;
mod samples;

pub use approximate_policy_iteration::{
    ApproximatePolicyIteration, ApproximatePolicyIterationResult, fitted_policy_evaluation,
};
pub use fit::{
    FitAlgorithm, FitConfig, FitOutcome, FittedQ, FittedScratch, SampleSpec, collect_samples, fit,
};
pub use fitted_q_iteration::{FittedQIteration, FittedQResult};
pub use fuzzy_q_iteration::{FuzzyQIteration, FuzzyQResult};
pub use lspi::{InitialPolicy, Lspi, LspiResult};
pub use lstdq::LstdqProblem;
pub use samples::{Samples, VectorState, action_count, state_box};
