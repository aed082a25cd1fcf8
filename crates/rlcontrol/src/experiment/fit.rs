//! One offline fit described by a configuration file: a continuous system with discrete
//! actions, an algorithm (fuzzy Q-iteration, fitted Q-iteration, LSPI), an approximator and
//! the samples; the fitted Q-function is evaluated by greedy rollouts.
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

use super::control::TrajectoryRecord;
use super::sample_fits::{
    FitDomain, FitResult, SampleMethod, cross_entropy_policy_search, fuzzy_q_iteration,
};
use crate::approx::ApproximatorSpec;
use crate::data::{Samples, VectorState};
use crate::error::{Error, Result};
use crate::eval::{greedy_return, greedy_trajectory, mean_greedy_return};
use crate::mdp::{ActionList, ActionValue, DiscreteActions, System, action_count, state_box};
use crate::observe::Observer;
use crate::offline::{CrossEntropyPolicySearch, FittedQIteration, FuzzyQIteration, Lspi};
use crate::solver::Solver;
use crate::systems::{ContinuousPreset, build_system};
use crate::validate::{self, Settings};

/// The batch algorithm and its settings, selected by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FitAlgorithm {
    /// Fuzzy Q-iteration (Alg. 8.1) with a triangular basis; uses the model, not samples.
    FuzzyQIteration(FuzzyQIteration),
    /// Fitted Q-iteration (Alg. 8.2) with any approximator.
    FittedQIteration(FittedQIteration),
    /// LSPI (Alg. 8.4) with a linear basis.
    Lspi(Lspi),
    /// Cross-entropy policy search over RBF policies (Busoniu et al. 2010, ch. 6); scores
    /// policies by simulating the system, so it needs neither samples nor an approximator.
    CrossEntropy(CrossEntropyPolicySearch),
}

/// The names of the fit algorithms, as written in fit files and on the command line.
pub const FIT_ALGORITHMS: &[&str] = &[
    "fuzzy-q-iteration",
    "fitted-q-iteration",
    "lspi",
    "cross-entropy",
];

impl FitAlgorithm {
    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            FitAlgorithm::FuzzyQIteration(_) => "fuzzy-q-iteration",
            FitAlgorithm::FittedQIteration(_) => "fitted-q-iteration",
            FitAlgorithm::Lspi(_) => "lspi",
            FitAlgorithm::CrossEntropy(_) => "cross-entropy",
        }
    }

    /// The iteration limit of the settings.
    pub fn max_iterations(&self) -> usize {
        match self {
            FitAlgorithm::FuzzyQIteration(s) => s.max_iterations,
            FitAlgorithm::FittedQIteration(s) => s.max_iterations,
            FitAlgorithm::Lspi(s) => s.max_iterations,
            FitAlgorithm::CrossEntropy(s) => s.max_iterations,
        }
    }

    /// The residual at which a contraction-type fit stops: fuzzy Q-iteration with the
    /// [`StoppingRule::Residual`] rule (`‖θ_{ℓ+1} − θ_ℓ‖∞ ≤ ε_QI`) and fitted Q-iteration
    /// (`‖Q̂_{ℓ+1} − Q̂_ℓ‖∞ ≤ ε` on the samples). `None` for the others, whose iterations do
    /// not shrink a residual geometrically (LSPI's policy changes, cross-entropy's spread), and
    /// for the distance rule, whose threshold involves γ. A progress display projects the
    /// iterations left from it.
    ///
    /// [`StoppingRule::Residual`]: crate::dp::StoppingRule::Residual
    pub fn residual_tolerance(&self) -> Option<f64> {
        match self {
            FitAlgorithm::FuzzyQIteration(s) => {
                (s.stopping == crate::dp::StoppingRule::Residual).then_some(s.tolerance)
            }
            FitAlgorithm::FittedQIteration(s) => Some(s.tolerance),
            FitAlgorithm::Lspi(_) | FitAlgorithm::CrossEntropy(_) => None,
        }
    }

    /// The settings, checked.
    pub fn check(&self) -> Result<()> {
        match self {
            FitAlgorithm::FuzzyQIteration(s) => s.check(),
            FitAlgorithm::FittedQIteration(s) => s.check(),
            FitAlgorithm::Lspi(s) => s.check(),
            FitAlgorithm::CrossEntropy(s) => s.check(),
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
            count: super::presets::SAMPLES,
            seed: super::presets::SEED,
        }
    }
}

impl SampleSpec {
    /// The samples this describes for `system` with its discrete actions `actions` (a
    /// file's action column is matched against them; files hold scalar actions only).
    pub fn collect<S>(&self, system: &S, actions: &ActionList) -> Result<Samples>
    where
        S: System<Action = usize>,
        S::State: VectorState,
    {
        match self {
            SampleSpec::Uniform { count, seed } => Samples::uniform(system, *count, *seed),
            SampleSpec::Trajectories {
                count,
                length,
                seed,
            } => Samples::trajectories(system, *count, *length, *seed),
            SampleSpec::File { path } => {
                let scalars = actions.as_scalars().ok_or_else(|| {
                    Error::Unsupported(format!(
                        "sample files hold one action value per sample; the actions {actions} \
                         have {} coordinates",
                        actions.dimension()
                    ))
                    .in_file(path)
                })?;
                let samples = crate::files::read_samples(path, scalars)?;
                let dimension = system.state_space().dimension();
                if samples.dimension != dimension {
                    return Err(Error::Shape(format!(
                        "states of dimension {}, but the system's states have dimension {dimension}",
                        samples.dimension
                    ))
                    .in_file(path));
                }
                Ok(samples)
            }
        }
    }
}

fn evaluation_steps() -> usize {
    super::presets::FIT_EVALUATION_STEPS
}

/// A complete offline fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitExperiment {
    /// A title.
    #[serde(default)]
    pub name: Option<String>,
    /// The continuous system (`dc-motor`, `pendulum`, with `:key=value` parameters).
    pub system: String,
    /// The discrete actions (finite, at least one; for a system with several inputs, each a
    /// list of one value per input).
    pub actions: ActionList,
    /// The algorithm.
    pub algorithm: FitAlgorithm,
    /// The approximator.
    pub approximator: ApproximatorSpec,
    /// The samples (not used by fuzzy Q-iteration).
    #[serde(default)]
    pub samples: SampleSpec,
    /// Steps (≥ 1) of the greedy rollouts that measure the returns.
    #[serde(default = "evaluation_steps")]
    pub evaluation_steps: usize,
}

impl Settings for FitExperiment {
    fn check(&self) -> Result<()> {
        self.actions.check()?;
        validate::at_least("evaluation_steps", self.evaluation_steps, 1)?;
        super::ensure_rollout_fits(self.evaluation_steps)?;
        match (&self.algorithm, &self.approximator) {
            (FitAlgorithm::FuzzyQIteration(_), ApproximatorSpec::Triangular { .. }) => {}
            (FitAlgorithm::FuzzyQIteration(_), other) => {
                return Err(Error::Unsupported(format!(
                    "fuzzy Q-iteration needs the triangular basis, not {}",
                    other.name()
                )));
            }
            (FitAlgorithm::Lspi(_), other) if !other.is_linear() => {
                return Err(Error::Unsupported(format!(
                    "LSPI needs a linear basis, not {}",
                    other.name()
                )));
            }
            _ => {}
        }
        self.algorithm.check()
    }
}

impl FitExperiment {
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

    /// Runs the fit on its own system and evaluates the greedy policy from the test state and
    /// over the system's evaluation set.
    pub fn run(&self, observer: &mut dyn Observer) -> Result<FitResult> {
        self.check()?;
        let system = build_system(&self.system)?.into_continuous("fit")?;
        crate::with_continuous_system!(system, system => {
            let preset = system.preset();
            self.run_on(
                &DiscreteActions::from_list(system, &self.actions)?,
                &preset,
                observer,
            )
        })
    }

    fn run_on<S>(
        &self,
        system: &DiscreteActions<S>,
        preset: &ContinuousPreset,
        observer: &mut dyn Observer,
    ) -> Result<FitResult>
    where
        S: System,
        S::Action: ActionValue,
        S::State: VectorState,
    {
        let start = std::time::Instant::now();
        let fitted = self.solve_observed(system, observer)?;
        let fit_seconds = start.elapsed().as_secs_f64();
        let x0 = system.test_state();
        let steps = self.evaluation_steps;
        let return_from_x0 = greedy_return(system, &fitted.q, x0.clone(), steps);
        let evaluation = preset.evaluation_set::<S::State>();
        let mean_return = mean_greedy_return(system, &fitted.q, &evaluation, steps);
        let test = greedy_trajectory(system, &fitted.q, x0, preset.test_steps);
        Ok(FitResult {
            return_from_x0,
            mean_return,
            evaluation_states: preset.evaluation_states.len(),
            test_trajectory: TrajectoryRecord::of_discrete(&test, &self.actions),
            sampling_time: preset.sampling_time,
            fit_seconds,
            ..fitted
        })
    }
}

impl<S> Solver<S> for FitExperiment
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    type Output = FitResult;

    /// Fits on `system` (a continuous system restricted to the experiment's discrete actions),
    /// reporting every iteration of the algorithm; the result is not evaluated.
    fn solve_observed(&self, system: &S, observer: &mut dyn Observer) -> Result<FitResult> {
        self.check()?;
        let (low, high) = state_box(system)?;
        let actions = action_count(system)?;
        let gamma = system.gamma();
        match &self.algorithm {
            FitAlgorithm::FuzzyQIteration(settings) => {
                let features = self.approximator.build(&low, &high)?;
                fuzzy_q_iteration(settings, system, features, observer)
            }
            FitAlgorithm::CrossEntropy(settings) => {
                cross_entropy_policy_search(settings, system, observer)
            }
            FitAlgorithm::Lspi(_) | FitAlgorithm::FittedQIteration(_) => {
                let samples = self.samples.collect(system, &self.actions)?;
                let domain = FitDomain {
                    low,
                    high,
                    gamma,
                    actions,
                };
                self.fit_samples(samples, &domain, observer)
            }
        }
    }
}

impl FitExperiment {
    /// Fits the experiment's approximator to `samples` by its sample-based algorithm —
    /// fitted Q-iteration (Alg. 8.2) or LSPI (Alg. 8.4) — over `domain`, reporting every
    /// iteration; what [`Solver::solve_observed`] does after collecting the samples, for
    /// samples logged without a model. Fuzzy Q-iteration, which needs the model, is refused.
    /// The result is not evaluated (its returns are NaN).
    pub fn fit_samples(
        &self,
        samples: Samples,
        domain: &FitDomain,
        observer: &mut dyn Observer,
    ) -> Result<FitResult> {
        self.check()?;
        let method = match &self.algorithm {
            FitAlgorithm::FuzzyQIteration(_) => {
                return Err(Error::Unsupported(
                    "fuzzy Q-iteration fits on the system's model, not on samples".into(),
                ));
            }
            FitAlgorithm::CrossEntropy(_) => {
                return Err(Error::Unsupported(
                    "cross-entropy policy search scores policies on the system, not on samples"
                        .into(),
                ));
            }
            FitAlgorithm::Lspi(settings) => SampleMethod::Lspi(settings.clone()),
            FitAlgorithm::FittedQIteration(settings) => SampleMethod::FittedQIteration(*settings),
        };
        method.fit(&self.approximator, samples, domain, observer)
    }
}

#[cfg(all(test, feature = "neural"))]
mod neural_tests {
    use super::*;
    use crate::approx::FittedQ;
    use crate::experiment::{Experiment, ExperimentResult};
    use crate::observe::NoObserver;

    fn fit(iterations: usize) -> FitResult {
        let text = format!(
            r#"
            system = "dc-motor"
            actions = [-10, 0, 10]
            [algorithm]
            kind = "fitted-q-iteration"
            max_iterations = {iterations}
            [approximator]
            kind = "neural"
            epochs = 100
            seed = 2
            [samples]
            kind = "uniform"
            count = 1500
            seed = 1
            "#
        );
        match Experiment::from_toml(&text)
            .unwrap()
            .run(&mut NoObserver)
            .unwrap()
        {
            ExperimentResult::Fit(result) => *result,
            _ => panic!("not a fit"),
        }
    }

    /// A small neural fitted Q-iteration (Riedmiller 2005) on the DC motor runs through a fit
    /// file (`kind = "neural"`): the iterates contract (the last change of the targets is below
    /// the first, `max |r|`), and a run's first iteration does not depend on how many follow.
    #[test]
    fn neural_fitted_q_on_the_dc_motor_improves() {
        let (one, more) = (fit(1), fit(8));
        assert!(matches!(more.q, FittedQ::Neural(_)));
        assert_eq!(more.iterations, 8);
        assert!(more.parameters.is_some());
        let (first, last) = (more.residuals[0], more.residuals[7]);
        assert!(last < first, "residuals {:?}", more.residuals);
        // The first iteration is the same fit whatever follows it.
        assert_eq!(one.residuals[0], first);
    }
}
