//! The offline methods as one call each, whatever the approximator: [`SampleMethod::fit`] runs
//! a sample-based method — fitted Q-iteration (Alg. 8.2), LSPI (Alg. 8.4), approximate policy
//! iteration (Alg. 8.3), fitted policy evaluation or LSTD-Q — on samples over a
//! [`FitDomain`] with an [`ApproximatorSpec`], [`fuzzy_q_iteration`] runs Alg. 8.1 on a
//! system's model with any interpolating basis and [`cross_entropy_policy_search`] searches
//! RBF policies on a system's simulation. Both return a [`FitResult`]: what a fit file,
//! `rlcontrol fit` and the Python classes give.

use super::FittedQ;
use super::control::TrajectoryRecord;
use crate::approx::{AnyFeatures, AnyRegressor, ApproximatorSpec, Interpolating, LinearQ};
use crate::data::{Samples, VectorState};
use crate::error::{Error, Result};
use crate::mdp::System;
use crate::observe::Observer;
use crate::offline::{
    ApproximatePolicyIteration, Batch, BatchPolicy, CrossEntropyPolicySearch,
    FittedPolicyEvaluation, FittedQIteration, FuzzyQIteration, Lspi, LstdQSettings, LstdqProblem,
    ModelBased,
};
use crate::solver::{Solver, Termination};
use crate::validate::Settings;

/// What a sample-based fit needs besides the samples: the state box (the basis is laid over
/// it, LLR's distance scaled by it), the discount factor and the number of discrete actions.
#[derive(Debug, Clone, PartialEq)]
pub struct FitDomain {
    /// Lower corner of the state box.
    pub low: Vec<f64>,
    /// Upper corner of the state box.
    pub high: Vec<f64>,
    /// The discount factor `γ ∈ [0, 1)`.
    pub gamma: f64,
    /// Number of discrete actions `M`.
    pub actions: usize,
}

impl FitDomain {
    /// Checks the domain for samples of `dimension` coordinates: a box of that dimension with
    /// finite corners, `low ≤ high` in every coordinate, `γ ∈ [0, 1)`, at least one action.
    pub fn check(&self, dimension: usize) -> Result<()> {
        if self.low.len() != dimension || self.high.len() != dimension {
            return Err(Error::Shape(format!(
                "a state box of dimension {} to {} for samples of dimension {dimension}",
                self.low.len(),
                self.high.len()
            )));
        }
        for (k, (&low, &high)) in self.low.iter().zip(&self.high).enumerate() {
            crate::validate::finite("bounds", low)?;
            crate::validate::finite("bounds", high)?;
            if low > high {
                return Err(Error::setting(
                    "bounds",
                    format!("[{low}, {high}] in coordinate {k}"),
                    "low <= high in every coordinate",
                ));
            }
        }
        crate::validate::gamma("gamma", self.gamma)?;
        crate::validate::at_least("actions", self.actions, 1)?;
        Ok(())
    }
}

/// What a fit returns.
#[derive(Debug, Clone, serde::Serialize)]
#[non_exhaustive]
pub struct FitResult {
    /// The fitted Q-function.
    pub q: FittedQ,
    /// Iterations performed.
    pub iterations: usize,
    /// The residual of each iteration (change of θ or of the targets; the spread of the
    /// sampling distribution for cross-entropy policy search).
    pub residuals: Vec<f64>,
    /// How it ended (an oscillation with its period and amplitude).
    pub termination: Termination,
    /// The ridge term (LSPI).
    pub ridge: Option<f64>,
    /// The samples used (empty for fuzzy Q-iteration).
    pub samples: Samples,
    /// Number of parameters of a linear approximator.
    pub parameters: Option<usize>,
    /// Discounted return of the greedy policy from the test state over `evaluation_steps`
    /// steps (NaN until evaluated).
    pub return_from_x0: f64,
    /// Its mean over the evaluation set (NaN until evaluated).
    pub mean_return: f64,
    /// Size of the evaluation set.
    pub evaluation_states: usize,
    /// The greedy trajectory from the test state over the preset's test steps (action values).
    pub test_trajectory: TrajectoryRecord,
    /// The sampling time of the system, for time axes.
    pub sampling_time: f64,
    /// Seconds the fit took (without the evaluation).
    pub fit_seconds: f64,
    /// Samples whose greedy next action changed, per iteration (LSPI, approximate policy
    /// iteration); empty for the other methods.
    pub policy_changes: Vec<usize>,
    /// Fitted sweeps of each policy evaluation (approximate policy iteration), else empty.
    pub evaluation_sweeps: Vec<usize>,
}

impl FitResult {
    /// A fit's result before its evaluation (the returns NaN).
    pub(super) fn fitted(
        q: FittedQ,
        (iterations, residuals, termination): (usize, Vec<f64>, Termination),
        samples: Samples,
        parameters: Option<usize>,
        ridge: Option<f64>,
    ) -> Self {
        FitResult {
            q,
            iterations,
            residuals,
            termination,
            ridge,
            samples,
            parameters,
            return_from_x0: f64::NAN,
            mean_return: f64::NAN,
            evaluation_states: 0,
            test_trajectory: TrajectoryRecord::default(),
            sampling_time: f64::NAN,
            fit_seconds: f64::NAN,
            policy_changes: Vec::new(),
            evaluation_sweeps: Vec::new(),
        }
    }
}

/// A sample-based method with its settings; the evaluation methods carry the evaluated
/// policy's next actions `h(x'_i)`, one per sample.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleMethod<'a> {
    /// Fitted Q-iteration (Alg. 8.2) with any approximator.
    FittedQIteration(FittedQIteration),
    /// LSPI (Alg. 8.4) with a linear basis.
    Lspi(Lspi),
    /// Approximate policy iteration with fitted policy evaluation (Alg. 8.3).
    ApproximatePolicyIteration(ApproximatePolicyIteration),
    /// Fitted policy evaluation of a fixed policy: `q_i = r_i + γ Q̂(x'_i, h(x'_i))`, fitted.
    FittedPolicyEvaluation {
        /// Its settings.
        settings: FittedPolicyEvaluation,
        /// `h(x'_i)` for every sample.
        next_actions: &'a [usize],
    },
    /// LSTD-Q (the evaluation step of Alg. 8.4) of a fixed policy, with a linear basis.
    LstdQ {
        /// Its settings.
        settings: LstdQSettings,
        /// `h(x'_i)` for every sample.
        next_actions: &'a [usize],
    },
}

impl SampleMethod<'_> {
    /// The method's name: `fitted-q-iteration`, `lspi`, `approximate-policy-iteration`,
    /// `fitted-policy-evaluation` or `lstd-q`.
    pub fn name(&self) -> &'static str {
        match self {
            SampleMethod::FittedQIteration(_) => "fitted-q-iteration",
            SampleMethod::Lspi(_) => "lspi",
            SampleMethod::ApproximatePolicyIteration(_) => "approximate-policy-iteration",
            SampleMethod::FittedPolicyEvaluation { .. } => "fitted-policy-evaluation",
            SampleMethod::LstdQ { .. } => "lstd-q",
        }
    }

    /// Runs the method on `samples` with `approximator` laid over `domain`'s box (the
    /// regressor of [`AnyRegressor::new`]; LSPI and LSTD-Q refuse a nonparametric one),
    /// reporting every iteration. The result is not evaluated (its returns are NaN).
    pub fn fit(
        &self,
        approximator: &ApproximatorSpec,
        samples: Samples,
        domain: &FitDomain,
        observer: &mut dyn Observer,
    ) -> Result<FitResult> {
        let FitDomain {
            low,
            high,
            gamma,
            actions,
        } = domain;
        let (gamma, actions) = (*gamma, *actions);
        if samples.is_empty() {
            return Err(Error::Shape(format!(
                "no samples: {} needs at least one transition (x, u, r, x')",
                self.name()
            )));
        }
        domain.check(samples.dimension)?;
        let linear = |method: &str| -> Result<AnyFeatures> {
            if !approximator.is_linear() {
                return Err(Error::Unsupported(format!(
                    "{method} needs a linear basis, not {}",
                    approximator.name()
                )));
            }
            approximator.build(low, high)
        };
        let regressor = || AnyRegressor::new(approximator, low, high, actions);
        match self {
            SampleMethod::FittedQIteration(settings) => {
                let regressor = regressor()?;
                let parameters = regressor.num_parameters();
                let r =
                    settings.solve_observed(&Batch::new(&samples, gamma, regressor), observer)?;
                let run = (r.iterations, r.residuals, r.termination);
                Ok(FitResult::fitted(
                    r.q.into_fitted(),
                    run,
                    samples,
                    parameters,
                    None,
                ))
            }
            SampleMethod::Lspi(settings) => {
                let q = LinearQ::zeros(linear("LSPI")?, actions);
                let r = settings.solve_observed(&Batch::new(&samples, gamma, q), observer)?;
                let parameters = Some(r.q.num_parameters());
                let run = (r.iterations, r.residuals, r.termination);
                let mut result = FitResult::fitted(
                    FittedQ::Linear(r.q),
                    run,
                    samples,
                    parameters,
                    Some(r.ridge),
                );
                result.policy_changes = r.policy_changes;
                Ok(result)
            }
            SampleMethod::ApproximatePolicyIteration(settings) => {
                let regressor = regressor()?;
                let parameters = regressor.num_parameters();
                let r =
                    settings.solve_observed(&Batch::new(&samples, gamma, regressor), observer)?;
                // The residual of an iteration is the number of next actions it changed.
                let changes = r.policy_changes.iter().map(|&c| c as f64).collect();
                let run = (r.iterations, changes, r.termination);
                let mut result =
                    FitResult::fitted(r.q.into_fitted(), run, samples, parameters, None);
                result.policy_changes = r.policy_changes;
                result.evaluation_sweeps = r.evaluation_sweeps;
                Ok(result)
            }
            SampleMethod::FittedPolicyEvaluation {
                settings,
                next_actions,
            } => {
                let regressor = regressor()?;
                let parameters = regressor.num_parameters();
                let batch = Batch::new(&samples, gamma, regressor);
                let problem = BatchPolicy {
                    batch,
                    next_actions,
                };
                let r = settings.solve_observed(&problem, observer)?;
                let run = (r.sweeps, r.residuals, r.termination);
                Ok(FitResult::fitted(
                    r.q.into_fitted(),
                    run,
                    samples,
                    parameters,
                    None,
                ))
            }
            SampleMethod::LstdQ {
                settings,
                next_actions,
            } => {
                let settings = settings.checked()?;
                let features = linear("LSTD-Q")?;
                let problem = LstdqProblem::new(&features, actions, gamma, &samples)?;
                let theta = problem.evaluate(next_actions, settings.ridge)?;
                let q = LinearQ {
                    features,
                    actions,
                    theta,
                };
                let parameters = Some(q.num_parameters());
                let run = (1, Vec::new(), Termination::Converged);
                Ok(FitResult::fitted(
                    FittedQ::Linear(q),
                    run,
                    samples,
                    parameters,
                    Some(settings.ridge),
                ))
            }
        }
    }
}

/// Fuzzy Q-iteration (Alg. 8.1) on the model of `system` (its discrete actions) with an
/// interpolating basis — a triangular grid, or one-hot features on a finite state set (where
/// it is Q-iteration) — reporting every iteration; the result is not evaluated.
pub fn fuzzy_q_iteration<S>(
    settings: &FuzzyQIteration,
    system: &S,
    features: AnyFeatures,
    observer: &mut dyn Observer,
) -> Result<FitResult>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    fn solve<S, F>(
        settings: &FuzzyQIteration,
        system: &S,
        basis: F,
        wrap: fn(F) -> AnyFeatures,
        observer: &mut dyn Observer,
    ) -> Result<FitResult>
    where
        S: System<Action = usize>,
        S::State: VectorState,
        F: Interpolating + Clone,
    {
        let r = settings.solve_observed(&ModelBased { system, basis }, observer)?;
        let q = LinearQ {
            features: wrap(r.q.features),
            actions: r.q.actions,
            theta: r.q.theta,
        };
        let parameters = Some(q.num_parameters());
        let run = (r.iterations, r.residuals, r.termination);
        Ok(FitResult::fitted(
            FittedQ::Linear(q),
            run,
            Samples::default(),
            parameters,
            None,
        ))
    }
    match features {
        AnyFeatures::Triangular(grid) => {
            solve(settings, system, grid, AnyFeatures::Triangular, observer)
        }
        AnyFeatures::OneHot(one_hot) => {
            solve(settings, system, one_hot, AnyFeatures::OneHot, observer)
        }
        other => Err(Error::Unsupported(format!(
            "fuzzy Q-iteration needs an interpolating basis (triangular, one-hot), not {}",
            other.kind()
        ))),
    }
}

/// Cross-entropy policy search over RBF policies (Buşoniu et al. 2010, ch. 6) on `system`
/// (its discrete actions), reporting every iteration: the best policy as the result's `q`
/// (kind `rbf-policy`, `N (2D + 1)` parameters), the spread of the sampling distribution per
/// iteration as its residuals. The result is not evaluated.
pub fn cross_entropy_policy_search<S>(
    settings: &CrossEntropyPolicySearch,
    system: &S,
    observer: &mut dyn Observer,
) -> Result<FitResult>
where
    S: System<Action = usize>,
    S::State: VectorState,
{
    let r = settings.solve_observed(system, observer)?;
    let parameters = Some(r.policy.len() * (2 * r.policy.dimension() + 1));
    let spreads = r.history.iter().map(|h| h.spread).collect();
    Ok(FitResult::fitted(
        FittedQ::Policy(r.policy),
        (r.iterations, spreads, r.termination),
        Samples::default(),
        parameters,
        None,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::nonparametric::ExtraTrees;
    use crate::approx::{QApproximator, QRegressor};
    use crate::observe::NoObserver;

    /// Samples of a one-dimensional toy system: `x' = clamp(x ± 0.1)`, reward `−|x|`.
    fn samples() -> Samples {
        let mut s = Samples::with_dimension(1);
        for i in 0..60 {
            let x = -1.0 + 2.0 * (i as f64) / 59.0;
            for u in 0..2 {
                let next = (x + if u == 0 { -0.1 } else { 0.1 }).clamp(-1.0, 1.0);
                s.states.push(x);
                s.actions.push(u);
                s.rewards.push(-x.abs());
                s.next_states.push(next);
                s.terminal.push(false);
            }
        }
        s
    }

    fn domain() -> FitDomain {
        FitDomain {
            low: vec![-1.0],
            high: vec![1.0],
            gamma: 0.9,
            actions: 2,
        }
    }

    /// Fitted Q-iteration through `SampleMethod` (an `AnyRegressor`) gives the bits of the
    /// regressor run directly: a linear basis, LLR (the linear-smoother path), extra-trees.
    #[test]
    fn fitted_q_iteration_on_any_regressor_equals_the_regressor_itself() {
        let (s, d) = (samples(), domain());
        let fqi = FittedQIteration {
            max_iterations: 15,
            ..FittedQIteration::default()
        };
        let states = [-0.95, -0.3, 0.0, 0.42, 0.97];
        let specs = [
            ApproximatorSpec::Triangular { centres: vec![7] },
            ApproximatorSpec::Llr {
                neighbours: 4,
                weights: None,
            },
            ApproximatorSpec::ExtraTrees {
                trees: 5,
                min_samples_split: 2,
                max_features: Some(1),
                min_samples_leaf: 1,
                seed: 3,
            },
        ];
        for spec in &specs {
            let ours = SampleMethod::FittedQIteration(fqi)
                .fit(spec, s.clone(), &d, &mut NoObserver)
                .unwrap();
            fn direct<R: QRegressor + Clone>(fqi: &FittedQIteration, s: &Samples, r: R) -> R {
                fqi.solve(&Batch::new(s, 0.9, r)).unwrap().q
            }
            fn values<R: QApproximator>(q: &R, states: &[f64]) -> Vec<f64> {
                let mut scratch = R::Scratch::default();
                let mut out = vec![0.0; states.len() * q.num_actions()];
                q.q_values_many(states, &mut scratch, &mut out);
                out
            }
            let theirs = match AnyRegressor::new(spec, &d.low, &d.high, 2).unwrap() {
                AnyRegressor::Linear(q) => values(&direct(&fqi, &s, q), &states),
                AnyRegressor::Llr(q) => values(&direct(&fqi, &s, q), &states),
                AnyRegressor::Trees(q) => values::<ExtraTrees>(&direct(&fqi, &s, q), &states),
                #[allow(unreachable_patterns)]
                _ => unreachable!("no network here"),
            };
            assert_eq!(
                ours.q.q_values_batch(&states).unwrap(),
                theirs,
                "{}",
                spec.name()
            );
            assert_eq!(ours.samples.len(), s.len());
        }
    }

    /// LSTD-Q of the policy LSPI converged to is LSPI's own θ (its fixed point), and LSPI
    /// refuses a nonparametric approximator by name.
    #[test]
    fn lstd_q_of_lspi_s_policy_is_lspi_s_fixed_point() {
        let (s, d) = (samples(), domain());
        let spec = ApproximatorSpec::Triangular { centres: vec![9] };
        let lspi = SampleMethod::Lspi(Lspi::default())
            .fit(&spec, s.clone(), &d, &mut NoObserver)
            .unwrap();
        assert_eq!(lspi.termination, Termination::Converged);
        let next = lspi.q.greedy_batch(&s.next_states).unwrap();
        let ridge = lspi.ridge.unwrap();
        let lstd = SampleMethod::LstdQ {
            settings: LstdQSettings { ridge },
            next_actions: &next,
        }
        .fit(&spec, s.clone(), &d, &mut NoObserver)
        .unwrap();
        let states = [-0.9, -0.1, 0.3, 0.8];
        let (a, b) = (
            lspi.q.q_values_batch(&states).unwrap(),
            lstd.q.q_values_batch(&states).unwrap(),
        );
        for (a, b) in a.iter().zip(&b) {
            assert!((a - b).abs() < 1e-9, "{a} against {b}");
        }
        let llr = ApproximatorSpec::Llr {
            neighbours: 3,
            weights: None,
        };
        let error = SampleMethod::Lspi(Lspi::default())
            .fit(&llr, s, &d, &mut NoObserver)
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains("LSPI needs a linear basis, not llr"),
            "{error}"
        );
    }

    /// No samples, an inverted box or γ = 1 are refused by name, whatever the method.
    #[test]
    fn empty_samples_and_bad_domains_are_refused() {
        let spec = ApproximatorSpec::Llr {
            neighbours: 3,
            weights: None,
        };
        let fqi = SampleMethod::FittedQIteration(FittedQIteration::default());
        let empty = Samples::with_dimension(1);
        let error = fqi
            .fit(&spec, empty, &domain(), &mut NoObserver)
            .unwrap_err();
        assert!(error.to_string().starts_with("no samples"), "{error}");
        let inverted = FitDomain {
            low: vec![1.0],
            high: vec![-1.0],
            ..domain()
        };
        let error = fqi
            .fit(&spec, samples(), &inverted, &mut NoObserver)
            .unwrap_err();
        assert!(error.to_string().contains("bounds"), "{error}");
        let undiscounted = FitDomain {
            gamma: 1.0,
            ..domain()
        };
        let error = fqi
            .fit(&spec, samples(), &undiscounted, &mut NoObserver)
            .unwrap_err();
        assert!(error.to_string().contains("gamma"), "{error}");
    }
}
