//! One offline fit described by a configuration file: a continuous system with discrete
//! actions, an algorithm (fuzzy Q-iteration, fitted Q-iteration, LSPI), an approximator and
//! the samples.
//!
//! ```toml
//! name = "LSPI, DC motor (Ex. 8.2)"
//! system = "dc-motor"
//! actions = [-10, -5, 0, 5, 10]
//! [algorithm]
//! kind = "lspi"
//! [approximator]
//! kind = "rbf"
//! centres = [15, 9]
//! [samples]
//! kind = "uniform"
//! count = 15000
//! seed = 1
//! ```

use serde::{Deserialize, Serialize};

use super::{
    FittedQIteration, FuzzyQIteration, InitialPolicy, Lspi, Samples, VectorState, state_box,
};
use crate::approx::least_squares::FactoredLinearQ;
use crate::approx::nonparametric::{ExtraTrees, ExtraTreesSettings, Llr, LlrScratch, LlrSettings};
use crate::approx::{
    AnyFeatures, ApproximatorSpec, Features, LinearQ, QApproximator, SparseFeatures,
};
use crate::dp::Termination;
use crate::error::{Error, Result};
use crate::mdp::System;

/// The batch algorithm and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FitAlgorithm {
    /// Fuzzy Q-iteration (Alg. 8.1) with a triangular basis; uses the model, not samples.
    FuzzyQIteration {
        /// `ε_QI`.
        #[serde(default = "tolerance_fuzzy")]
        tolerance: f64,
        /// Iteration limit.
        #[serde(default = "iterations_fuzzy")]
        max_iterations: usize,
    },
    /// Fitted Q-iteration (Alg. 8.2) with any approximator.
    FittedQIteration {
        /// `ε` on the change of the targets.
        #[serde(default = "tolerance_fitted")]
        tolerance: f64,
        /// Iteration limit.
        #[serde(default = "iterations_fitted")]
        max_iterations: usize,
        /// Earlier iterations compared to detect a limit cycle.
        #[serde(default = "window")]
        oscillation_window: usize,
    },
    /// LSPI (Alg. 8.4) with a linear basis.
    Lspi {
        /// Ridge term of LSTD-Q.
        #[serde(default)]
        ridge: f64,
        /// `ε` on the change of θ.
        #[serde(default = "tolerance_lspi")]
        tolerance: f64,
        /// Iteration limit.
        #[serde(default = "iterations_lspi")]
        max_iterations: usize,
        /// The action of the constant initial policy.
        #[serde(default)]
        initial_action: usize,
    },
}

fn tolerance_fuzzy() -> f64 {
    1e-6
}
fn iterations_fuzzy() -> usize {
    10_000
}
fn tolerance_fitted() -> f64 {
    1e-3
}
fn iterations_fitted() -> usize {
    500
}
fn window() -> usize {
    10
}
fn tolerance_lspi() -> f64 {
    1e-6
}
fn iterations_lspi() -> usize {
    100
}

impl FitAlgorithm {
    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            FitAlgorithm::FuzzyQIteration { .. } => "fuzzy-q-iteration",
            FitAlgorithm::FittedQIteration { .. } => "fitted-q-iteration",
            FitAlgorithm::Lspi { .. } => "lspi",
        }
    }
}

/// Where the samples come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SampleSpec {
    /// Uniform over the state box × the discrete actions.
    Uniform {
        /// Number of samples.
        count: usize,
        /// Seed.
        #[serde(default)]
        seed: u64,
    },
    /// Trajectories of the uniformly random policy from the initial-state distribution.
    Trajectories {
        /// Number of trajectories.
        count: usize,
        /// Steps per trajectory.
        length: usize,
        /// Seed.
        #[serde(default)]
        seed: u64,
    },
    /// A `.csv` or `.npz` file of samples (see [`crate::files::read_samples`]).
    File {
        /// The file.
        path: String,
    },
}

impl Default for SampleSpec {
    fn default() -> Self {
        SampleSpec::Uniform {
            count: 15_000,
            seed: 1,
        }
    }
}

fn evaluation_steps() -> usize {
    300
}

/// A complete offline fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitConfig {
    /// A title.
    #[serde(default)]
    pub name: Option<String>,
    /// The continuous system (`dc-motor`, `pendulum`, with `:key=value` parameters).
    pub system: String,
    /// The discrete action values.
    pub actions: Vec<f64>,
    /// The algorithm.
    pub algorithm: FitAlgorithm,
    /// The approximator.
    pub approximator: ApproximatorSpec,
    /// The samples (ignored by fuzzy Q-iteration).
    #[serde(default)]
    pub samples: SampleSpec,
    /// Steps of the greedy rollouts that measure the returns (at least 300 by default).
    #[serde(default = "evaluation_steps")]
    pub evaluation_steps: usize,
}

impl FitConfig {
    /// Parses a fit from TOML text; errors give the line, column and key.
    pub fn from_toml(text: &str) -> Result<Self> {
        let config: FitConfig = crate::experiment::parse_toml(text)?;
        if config.actions.is_empty() || config.actions.iter().any(|a| !a.is_finite()) {
            return Err(Error::setting(
                "actions",
                format!("{:?}", config.actions),
                "finite action values, at least one",
            ));
        }
        Ok(config)
    }

    /// Reads and parses a fit file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("read", path, e))?;
        Self::from_toml(&text).map_err(|e| e.in_file(path))
    }

    /// The title: `name`, or the algorithm and approximator.
    pub fn title(&self) -> String {
        self.name.clone().unwrap_or_else(|| {
            format!(
                "{} with {} on {}",
                self.algorithm.name(),
                self.approximator.name(),
                self.system
            )
        })
    }
}

/// A fitted Q-function of any of the approximators.
#[derive(Debug, Clone)]
pub enum FittedQ {
    /// A linear approximator (fuzzy Q-iteration, LSPI, fitted QI with a basis).
    Linear(LinearQ<AnyFeatures>),
    /// Local linear regression.
    Llr(Llr),
    /// Extremely randomized trees.
    Trees(ExtraTrees),
}

/// Buffers of one evaluation of a [`FittedQ`].
#[derive(Debug, Clone, Default)]
pub struct FittedScratch {
    features: SparseFeatures,
    llr: LlrScratch,
}

impl QApproximator for FittedQ {
    type Scratch = FittedScratch;

    fn num_actions(&self) -> usize {
        match self {
            FittedQ::Linear(q) => q.num_actions(),
            FittedQ::Llr(q) => q.num_actions(),
            FittedQ::Trees(q) => q.num_actions(),
        }
    }

    fn q_values(&self, x: &[f64], scratch: &mut FittedScratch, out: &mut [f64]) {
        match self {
            FittedQ::Linear(q) => q.q_values(x, &mut scratch.features, out),
            FittedQ::Llr(q) => q.q_values(x, &mut scratch.llr, out),
            FittedQ::Trees(q) => q.q_values(x, &mut (), out),
        }
    }
}

/// What a fit returns.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// The fitted Q-function.
    pub q: FittedQ,
    /// Iterations performed.
    pub iterations: usize,
    /// The residual of each iteration (change of θ or of the targets).
    pub residuals: Vec<f64>,
    /// How it ended.
    pub termination: Termination,
    /// The period of a limit cycle.
    pub period: Option<usize>,
    /// The amplitude of a limit cycle.
    pub amplitude: Option<f64>,
    /// The ridge term (LSPI).
    pub ridge: Option<f64>,
    /// Number of samples used (0 for fuzzy Q-iteration).
    pub samples: usize,
    /// Number of parameters of a linear approximator.
    pub parameters: Option<usize>,
}

/// The samples `spec` describes for `system` with its discrete actions `actions`.
pub fn collect_samples<S>(spec: &SampleSpec, system: &S, actions: &[f64]) -> Result<Samples>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    match spec {
        SampleSpec::Uniform { count, seed } => Samples::uniform(system, *count, *seed),
        SampleSpec::Trajectories {
            count,
            length,
            seed,
        } => Samples::trajectories(system, *count, *length, *seed),
        SampleSpec::File { path } => crate::files::read_samples(path, actions),
    }
}

/// Runs the fit of `config` on `system` (a continuous system restricted to the configured
/// discrete actions, e.g. a `DiscreteActions`).
pub fn fit<S>(config: &FitConfig, system: &S) -> Result<FitOutcome>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    let (low, high) = state_box(system)?;
    let actions = super::action_count(system)?;
    let gamma = system.gamma();
    match &config.algorithm {
        FitAlgorithm::FuzzyQIteration {
            tolerance,
            max_iterations,
        } => {
            let features = match &config.approximator {
                spec @ ApproximatorSpec::Triangular { .. } => spec.build(&low, &high)?,
                other => {
                    return Err(Error::Unsupported(format!(
                        "fuzzy Q-iteration needs the triangular basis, not {}",
                        other.name()
                    )));
                }
            };
            let AnyFeatures::Triangular(grid) = &features else {
                unreachable!("built from a triangular spec")
            };
            let centres: Vec<f64> = (0..grid.len()).flat_map(|i| grid.centre(i)).collect();
            let result = FuzzyQIteration {
                tolerance: *tolerance,
                max_iterations: *max_iterations,
            }
            .solve(system, features, &centres)?;
            let parameters = Some(result.q.num_parameters());
            Ok(FitOutcome {
                q: FittedQ::Linear(result.q),
                iterations: result.iterations,
                residuals: result.residuals,
                termination: result.termination,
                period: None,
                amplitude: None,
                ridge: None,
                samples: 0,
                parameters,
            })
        }
        FitAlgorithm::Lspi {
            ridge,
            tolerance,
            max_iterations,
            initial_action,
        } => {
            if !config.approximator.is_linear() {
                return Err(Error::Unsupported(format!(
                    "LSPI needs a linear basis, not {}",
                    config.approximator.name()
                )));
            }
            let features = config.approximator.build(&low, &high)?;
            let samples = collect_samples(&config.samples, system, &config.actions)?;
            let result = Lspi {
                ridge: *ridge,
                tolerance: *tolerance,
                max_iterations: *max_iterations,
                initial_policy: InitialPolicy::Constant(*initial_action),
            }
            .solve(features, actions, gamma, &samples)?;
            let parameters = Some(result.q.num_parameters());
            Ok(FitOutcome {
                q: FittedQ::Linear(result.q),
                iterations: result.iterations,
                residuals: result.residuals,
                termination: result.termination,
                period: result.period,
                amplitude: None,
                ridge: Some(result.ridge),
                samples: samples.len(),
                parameters,
            })
        }
        FitAlgorithm::FittedQIteration {
            tolerance,
            max_iterations,
            oscillation_window,
        } => {
            let settings = FittedQIteration {
                tolerance: *tolerance,
                max_iterations: *max_iterations,
                oscillation_window: *oscillation_window,
            };
            let samples = collect_samples(&config.samples, system, &config.actions)?;
            let outcome = |q: FittedQ, r: super::FittedQResult<()>, parameters| FitOutcome {
                q,
                iterations: r.iterations,
                residuals: r.residuals,
                termination: r.termination,
                period: r.period,
                amplitude: r.amplitude,
                ridge: None,
                samples: samples.len(),
                parameters,
            };
            match &config.approximator {
                ApproximatorSpec::Llr {
                    neighbours,
                    weights,
                } => {
                    let weights = weights.clone().unwrap_or_else(|| {
                        low.iter()
                            .zip(&high)
                            .map(|(l, h)| if h > l { 2.0 / (h - l) } else { 1.0 })
                            .collect()
                    });
                    let llr = Llr::new(LlrSettings::new(*neighbours, weights, actions))?;
                    let r = settings.solve_smoother(llr, gamma, &samples)?;
                    let (q, rest) = split(r);
                    Ok(outcome(FittedQ::Llr(q), rest, None))
                }
                ApproximatorSpec::ExtraTrees {
                    trees,
                    min_split,
                    attributes,
                    seed,
                } => {
                    let trees_settings = ExtraTreesSettings {
                        trees: *trees,
                        min_split: *min_split,
                        attributes: *attributes,
                        seed: *seed,
                    };
                    let forest = ExtraTrees::new(trees_settings, low.len(), actions)?;
                    let r = settings.solve(forest, gamma, &samples)?;
                    let (q, rest) = split(r);
                    Ok(outcome(FittedQ::Trees(q), rest, None))
                }
                linear => {
                    let features = linear.build(&low, &high)?;
                    let regressor = FactoredLinearQ::new(LinearQ::zeros(features, actions));
                    let r = settings.solve(regressor, gamma, &samples)?;
                    let (q, rest) = split(r);
                    let parameters = Some(q.q.num_parameters());
                    Ok(outcome(FittedQ::Linear(q.q), rest, parameters))
                }
            }
        }
    }
}

/// The approximator and the rest of a fitted-QI result.
fn split<R>(r: super::FittedQResult<R>) -> (R, super::FittedQResult<()>) {
    (
        r.q,
        super::FittedQResult {
            q: (),
            iterations: r.iterations,
            residuals: r.residuals,
            termination: r.termination,
            period: r.period,
            amplitude: r.amplitude,
        },
    )
}
