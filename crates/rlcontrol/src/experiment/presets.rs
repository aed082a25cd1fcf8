//! The toolbox's defaults, in one place: what a run gets for every setting it is not given.
//!
//! Every front end — the command line (`learn`, `fit`, `run`), experiment files, the Python
//! classes and `rlcontrol.gym` — starts from these presets and applies what the user gave on
//! top ([`super::overrides`]), so one name has one default everywhere:
//!
//! - **tabular learners** on finite MDPs: the settings structs' [`Default`]s (the notes'
//!   chapters 4–6: `α = 0.1`, ε-greedy with `ε = 0.1`, `λ = 0.9`, 10 replays or planning
//!   steps), 30 runs of trials cut after 1000 steps;
//! - **online learners** on continuous systems ([`online_algorithm`]): `α` from 0.2 and `ε`
//!   from 1, multiplied by 0.995 after every trial (`ε` by 0.977 on the pendulum and the
//!   mountain car: the system preset's `epsilon_decay`), `λ = 0.5`, 10 replays or planning
//!   steps on an LLR model of 5 neighbours; online LSPI at its struct's defaults;
//!   actor-critic with `α_actor = 0.01`, `α_critic = 0.2`, `σ = 1` over the system's action
//!   range; a triangular basis on the system's online grid (RBFs for online LSPI and
//!   actor-critic); trials of the system's length, evaluated greedily against fuzzy
//!   Q-iteration on a 101 × 101 grid (the system's triangular grid above two dimensions);
//! - **offline fits** ([`fit_approximator`]): LSPI with RBFs on the system's fit grid,
//!   fuzzy Q-iteration with triangles on it, fitted Q-iteration with LLR (`K = 10`), 15000
//!   uniform samples;
//! - **any Gymnasium environment** ([`GymPreset`]): 500 trials, `γ = 0.99`, 9 RBFs per
//!   observation coordinate, 10000 samples for the offline fits.
//!
//! Every default seed is 0.
//!
//! ```
//! use rlcontrol::experiment::{ControlExperiment, FitExperiment, OnlineAlgorithm};
//! let learn = ControlExperiment::for_system("cart-pole", "approx-q-learning").unwrap();
//! assert_eq!(learn.max_steps, 500);
//! assert!(matches!(learn.algorithm, OnlineAlgorithm::ApproxQLearning(_)));
//! let fit = FitExperiment::for_system("dc-motor", "lspi").unwrap();
//! assert_eq!(fit.approximator.name(), "rbf");
//! ```

use serde::Serialize;

use super::control::{ControlExperiment, ONLINE_ALGORITHMS, OnlineAlgorithm, ReferenceSpec};
use super::fit::{FIT_ALGORITHMS, FitAlgorithm, FitExperiment, SampleSpec};
use super::output::OutputConfig;
use super::tabular::{TABULAR_ALGORITHMS, TabularAlgorithm, TabularExperiment};
use crate::approx::ApproximatorSpec;
use crate::error::{Error, Result};
use crate::explore::{Counter, Exploration, Schedule};
use crate::mc::{McPolicyIteration, OptimisticMc};
use crate::offline::{CrossEntropyPolicySearch, FittedQIteration, FuzzyQIteration, Lspi};
use crate::online::{ActorCritic, OnlineLspi};
use crate::systems::{ContinuousPreset, build_system};
use crate::td::{
    ApproxDyna, DynaQ, ExpectedSarsa, ExperienceReplay, LearnedModel, QLambda, QLearning, Sarsa,
    SarsaLambda,
};

/// The default seed of every run, sampling and fit.
pub const SEED: u64 = 0;

/// Trials of a learning run when none are given.
pub const TRIALS: usize = 100;

/// Independent runs of an online experiment.
pub const CONTROL_RUNS: usize = 10;

/// Independent runs of a tabular experiment.
pub const TABULAR_RUNS: usize = 30;

/// The step limit of a trial on a finite MDP.
pub const TABULAR_MAX_STEPS: usize = 1000;

/// Uniform samples of an offline fit.
pub const SAMPLES: usize = 15_000;

/// Steps of the greedy rollouts that measure a fit's returns.
pub const FIT_EVALUATION_STEPS: usize = 300;

/// A run "reaches" the reference when its greedy return is within this fraction of it.
pub const WITHIN: f64 = 0.05;

/// The factor of the online learners' `α` after every trial.
pub const ALPHA_DECAY: f64 = 0.995;

/// The schedule of `α` of the online learners: `initial` multiplied by [`ALPHA_DECAY`] after
/// every trial.
fn decaying(initial: f64) -> Schedule {
    Schedule::exponential(initial, ALPHA_DECAY, Counter::Trial)
}

/// The tabular learner `kind` at its defaults (the notes' settings of chapters 4–6).
pub fn tabular_algorithm(kind: &str) -> Result<TabularAlgorithm> {
    Ok(match kind {
        "q-learning" => TabularAlgorithm::QLearning(QLearning::default()),
        "sarsa" => TabularAlgorithm::Sarsa(Sarsa::default()),
        "expected-sarsa" => TabularAlgorithm::ExpectedSarsa(ExpectedSarsa::default()),
        "q-lambda" => TabularAlgorithm::QLambda(QLambda::default()),
        "sarsa-lambda" => TabularAlgorithm::SarsaLambda(SarsaLambda::default()),
        "replay" => TabularAlgorithm::Replay(ExperienceReplay::default()),
        "dyna-q" => TabularAlgorithm::DynaQ(DynaQ::default()),
        "mc-policy-iteration" => TabularAlgorithm::McPolicyIteration(McPolicyIteration::default()),
        "optimistic-mc" => TabularAlgorithm::OptimisticMc(OptimisticMc::default()),
        other => return Err(unknown("tabular learner", other, TABULAR_ALGORITHMS)),
    })
}

/// The online learner `kind` at its defaults on a system whose actions lie in
/// `[−bound, bound]` (actor-critic acts in that range), its `ε` multiplied by
/// `epsilon_decay` after every trial (the system preset's
/// [`epsilon_decay`](ContinuousPreset::epsilon_decay);
/// [`EPSILON_DECAY`](crate::systems::EPSILON_DECAY) without a system).
pub fn online_algorithm(kind: &str, bound: f64, epsilon_decay: f64) -> Result<OnlineAlgorithm> {
    let alpha = decaying(0.2);
    let exploration =
        Exploration::epsilon_greedy(Schedule::exponential(1.0, epsilon_decay, Counter::Trial));
    Ok(match kind {
        "approx-q-learning" => OnlineAlgorithm::ApproxQLearning(QLearning {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "approx-sarsa" => OnlineAlgorithm::ApproxSarsa(Sarsa {
            alpha,
            exploration,
            initial_q: 0.0,
        }),
        "approx-q-lambda" => OnlineAlgorithm::ApproxQLambda(QLambda {
            alpha,
            exploration,
            lambda: 0.5,
            ..QLambda::default()
        }),
        "approx-sarsa-lambda" => OnlineAlgorithm::ApproxSarsaLambda(SarsaLambda {
            alpha,
            exploration,
            lambda: 0.5,
            ..SarsaLambda::default()
        }),
        "approx-replay" => OnlineAlgorithm::ApproxReplay(ExperienceReplay {
            alpha,
            exploration,
            ..ExperienceReplay::default()
        }),
        "approx-dyna" => OnlineAlgorithm::ApproxDyna(ApproxDyna {
            alpha,
            exploration,
            model: LearnedModel::Llr,
            ..ApproxDyna::default()
        }),
        "online-lspi" => OnlineAlgorithm::OnlineLspi(OnlineLspi {
            exploration,
            ..OnlineLspi::default()
        }),
        "actor-critic" => OnlineAlgorithm::ActorCritic(ActorCritic {
            action_low: -bound,
            action_high: bound,
            clip_actor_output: true,
            ..ActorCritic::default()
        }),
        other => return Err(unknown("online learner", other, ONLINE_ALGORITHMS)),
    })
}

/// The linear basis of the online learner `kind` on a system with `preset`: RBFs on the
/// system's online grid for online LSPI and actor-critic, triangles otherwise.
pub fn online_approximator(kind: &str, preset: &ContinuousPreset) -> ApproximatorSpec {
    if kind == "online-lspi" || kind == "actor-critic" {
        ApproximatorSpec::Rbf {
            centres: preset.rbf_centres.clone(),
            width_factor: 1.0,
        }
    } else {
        ApproximatorSpec::Triangular {
            centres: preset.triangular_centres.clone(),
        }
    }
}

/// The reference of an online experiment: fuzzy Q-iteration on a 101 × 101 grid for a 2-D
/// state, on the system's online triangular grid above (`101^4` centres would not fit).
pub fn reference(preset: &ContinuousPreset) -> ReferenceSpec {
    let centres = if preset.state_labels.len() == 2 {
        vec![101, 101]
    } else {
        preset.triangular_centres.clone()
    };
    ReferenceSpec::FuzzyQIteration { centres }
}

/// The fit algorithm `kind` at its defaults.
pub fn fit_algorithm(kind: &str) -> Result<FitAlgorithm> {
    Ok(match kind {
        "fuzzy-q-iteration" => FitAlgorithm::FuzzyQIteration(FuzzyQIteration::default()),
        "fitted-q-iteration" => FitAlgorithm::FittedQIteration(FittedQIteration::default()),
        "lspi" => FitAlgorithm::Lspi(Lspi::default()),
        "cross-entropy" => FitAlgorithm::CrossEntropy(CrossEntropyPolicySearch {
            seed: SEED,
            ..CrossEntropyPolicySearch::default()
        }),
        other => return Err(unknown("fit algorithm", other, FIT_ALGORITHMS)),
    })
}

/// The approximator of the fit algorithm `kind` on a system with `preset`: triangles on the
/// system's fit grid for fuzzy Q-iteration, LLR with 10 neighbours for fitted Q-iteration,
/// RBFs on the fit grid for LSPI (and, unused, for cross-entropy policy search).
pub fn fit_approximator(kind: &str, preset: &ContinuousPreset) -> ApproximatorSpec {
    match kind {
        "fuzzy-q-iteration" => ApproximatorSpec::Triangular {
            centres: preset.fit_triangular_centres.clone(),
        },
        "fitted-q-iteration" => llr(),
        _ => ApproximatorSpec::Rbf {
            centres: preset.fit_rbf_centres.clone(),
            width_factor: 1.0,
        },
    }
}

/// The approximator of the fit algorithm `kind` on samples of `dimension`-D states without a
/// system (Python's fits on arrays): the DC motor's fit grids (41 × 21 triangles, 15 × 9
/// RBFs, Ex. 8.1–8.2) for two dimensions, 5 centres per coordinate above; LLR for fitted
/// Q-iteration.
pub fn samples_approximator(kind: &str, dimension: usize) -> ApproximatorSpec {
    let (triangles, rbfs) = if dimension == 2 {
        (vec![41, 21], vec![15, 9])
    } else {
        (vec![5; dimension], vec![5; dimension])
    };
    match kind {
        "fuzzy-q-iteration" => ApproximatorSpec::Triangular { centres: triangles },
        "lspi" | "lstd-q" => ApproximatorSpec::Rbf {
            centres: rbfs,
            width_factor: 1.0,
        },
        _ => llr(),
    }
}

/// Fitted Q-iterations of a tree ensemble: a fixed number, as Ernst, Geurts & Wehenkel (2005)
/// stop (mushroom-rl's replication of their car on the hill runs 20). Refitted trees redraw
/// their cut-points, so the targets keep moving and never settle within a tolerance: at the
/// struct's defaults (tolerance 1e-3, 500 iterations) a fit runs all 500.
pub const TREE_ITERATIONS: usize = 20;

/// Fitted Q-iteration's stopping for `approximator`, where the user gave neither setting:
/// with extra-trees [`TREE_ITERATIONS`] iterations and tolerance 0 (no residual test), each
/// only when not `given` (`max_iterations`, `tolerance`); with any other approximator the
/// settings unchanged.
///
/// ```
/// use rlcontrol::approx::ApproximatorSpec;
/// use rlcontrol::experiment::presets::{TREE_ITERATIONS, fitted_q_stopping};
/// use rlcontrol::offline::FittedQIteration;
/// let trees = rlcontrol::experiment::presets::approximator("extra-trees", 2, &[]).unwrap();
/// let fqi = fitted_q_stopping(FittedQIteration::default(), &trees, &["tolerance"]);
/// assert_eq!((fqi.max_iterations, fqi.tolerance), (TREE_ITERATIONS, 1e-3));
/// let llr = rlcontrol::experiment::presets::llr();
/// assert_eq!(fitted_q_stopping(FittedQIteration::default(), &llr, &[]), FittedQIteration::default());
/// ```
pub fn fitted_q_stopping(
    mut settings: FittedQIteration,
    approximator: &ApproximatorSpec,
    given: &[&str],
) -> FittedQIteration {
    if matches!(approximator, ApproximatorSpec::ExtraTrees { .. }) {
        if !given.contains(&"max_iterations") {
            settings.max_iterations = TREE_ITERATIONS;
        }
        if !given.contains(&"tolerance") {
            settings.tolerance = 0.0;
        }
    }
    settings
}

/// Cross-entropy policy search's rollout length on a system with `preset`, where the user
/// gave none (`steps` not among `given`): the preset's
/// [`search_steps`](ContinuousPreset::search_steps) (the horizon formula when it has none).
///
/// ```
/// use rlcontrol::experiment::presets::search_steps;
/// use rlcontrol::offline::CrossEntropyPolicySearch;
/// use rlcontrol::systems::build_system;
/// let arm = build_system("robot-arm").unwrap().into_continuous("").unwrap().preset();
/// assert_eq!(search_steps(CrossEntropyPolicySearch::default(), &arm, &[]).steps, Some(300));
/// let given = CrossEntropyPolicySearch { steps: Some(50), ..Default::default() };
/// assert_eq!(search_steps(given, &arm, &["steps"]).steps, Some(50));
/// let motor = build_system("dc-motor").unwrap().into_continuous("").unwrap().preset();
/// assert_eq!(search_steps(CrossEntropyPolicySearch::default(), &motor, &[]).steps, None);
/// ```
pub fn search_steps(
    mut settings: CrossEntropyPolicySearch,
    preset: &ContinuousPreset,
    given: &[&str],
) -> CrossEntropyPolicySearch {
    if !given.contains(&"steps") {
        settings.steps = preset.search_steps;
    }
    settings
}

/// LSPI's ridge term on a system with `preset`, where the user gave none (`ridge` not among
/// `given`): the preset's [`fit_ridge`](ContinuousPreset::fit_ridge), 0 but on the double
/// integrator.
///
/// ```
/// use rlcontrol::experiment::presets::lspi_ridge;
/// use rlcontrol::offline::Lspi;
/// use rlcontrol::systems::{LSPI_RIDGE, build_system};
/// let integrator = build_system("double-integrator").unwrap().into_continuous("").unwrap().preset();
/// assert_eq!(lspi_ridge(Lspi::default(), &integrator, &[]).ridge, LSPI_RIDGE);
/// let given = Lspi { ridge: 0.0, ..Default::default() };
/// assert_eq!(lspi_ridge(given, &integrator, &["ridge"]).ridge, 0.0);
/// let motor = build_system("dc-motor").unwrap().into_continuous("").unwrap().preset();
/// assert_eq!(lspi_ridge(Lspi::default(), &motor, &[]).ridge, 0.0);
/// ```
pub fn lspi_ridge(mut settings: Lspi, preset: &ContinuousPreset, given: &[&str]) -> Lspi {
    if !given.contains(&"ridge") {
        settings.ridge = preset.fit_ridge;
    }
    settings
}

/// [`fitted_q_stopping`] on a fit experiment as JSON (an experiment file merged over its
/// preset, the command line's resolved settings): `given` are the `[algorithm]` keys the user
/// gave.
pub fn fitted_q_stopping_json(experiment: &mut serde_json::Value, given: &[String]) {
    let is_trees = experiment
        .get("approximator")
        .and_then(|a| a.get("kind"))
        .and_then(serde_json::Value::as_str)
        == Some("extra-trees");
    if !is_trees {
        return;
    }
    let Some(algorithm) = experiment
        .get_mut("algorithm")
        .and_then(serde_json::Value::as_object_mut)
    else {
        return;
    };
    if !given.iter().any(|k| k == "max_iterations") {
        algorithm.insert("max_iterations".into(), TREE_ITERATIONS.into());
    }
    if !given.iter().any(|k| k == "tolerance") {
        algorithm.insert("tolerance".into(), 0.0.into());
    }
}

/// Local linear regression with `K = 10`, the default regressor of fitted Q-iteration.
pub fn llr() -> ApproximatorSpec {
    ApproximatorSpec::Llr {
        neighbours: 10,
        weights: None,
    }
}

/// The other approximators' settings when only a name is given: 10 tiles per dimension in 8
/// tilings, degree 4 polynomials, a Fourier basis of order 5, 50 extra-trees (scikit-learn's
/// `min_samples_split = 2`, all features, leaves of one sample).
pub fn approximator(name: &str, dimension: usize, grid: &[usize]) -> Result<ApproximatorSpec> {
    Ok(match name {
        "triangular" => ApproximatorSpec::Triangular {
            centres: grid.to_vec(),
        },
        "rbf" => ApproximatorSpec::Rbf {
            centres: grid.to_vec(),
            width_factor: 1.0,
        },
        "tiles" => ApproximatorSpec::Tiles {
            tiles: vec![10; dimension],
            tilings: 8,
        },
        "polynomial" => ApproximatorSpec::Polynomial { degree: 4 },
        "fourier" => ApproximatorSpec::Fourier { order: 5 },
        "llr" => llr(),
        "extra-trees" => ApproximatorSpec::ExtraTrees {
            trees: 50,
            min_samples_split: 2,
            max_features: None,
            min_samples_leaf: 1,
            seed: SEED,
        },
        #[cfg(feature = "neural")]
        "neural" => ApproximatorSpec::Neural(Default::default()),
        other => {
            return Err(unknown(
                "approximator",
                other,
                &[
                    "triangular",
                    "rbf",
                    "tiles",
                    "polynomial",
                    "fourier",
                    "llr",
                    "extra-trees",
                    "neural",
                ],
            ));
        }
    })
}

/// The defaults of learning on any Gymnasium environment (`rlcontrol.gym`), which has no
/// preset of its own.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct GymPreset {
    /// Trials (episodes) of an online learner.
    pub trials: usize,
    /// The discount factor (an environment has none).
    pub gamma: f64,
    /// RBF centres per observation coordinate of the linear basis on `Box` observations.
    pub rbf_centres: usize,
    /// Samples collected for the offline fits.
    pub samples: usize,
    /// The seed.
    pub seed: u64,
}

impl Default for GymPreset {
    fn default() -> Self {
        GymPreset {
            trials: 500,
            gamma: 0.99,
            rbf_centres: 9,
            samples: 10_000,
            seed: SEED,
        }
    }
}

fn unknown(kind: &str, name: &str, known: &[&str]) -> Error {
    Error::UnknownName {
        kind: kind.into(),
        name: name.into(),
        known: known.join(", "),
    }
}

impl ControlExperiment {
    /// The online experiment of `algorithm` on the continuous `system` (a name with its
    /// `:key=value` parameters) at the toolbox's defaults: the system's actions, trial length,
    /// evaluation rollouts and basis grid, [`online_algorithm`]'s settings,
    /// [`CONTROL_RUNS`] runs of [`TRIALS`] trials from seed 0.
    pub fn for_system(system: &str, algorithm: &str) -> Result<ControlExperiment> {
        let preset = build_system(system)?
            .into_continuous("an online experiment")?
            .preset();
        Ok(ControlExperiment {
            name: None,
            system: system.to_string(),
            actions: preset.actions.clone(),
            runs: CONTROL_RUNS,
            trials: TRIALS,
            max_steps: preset.trial_steps,
            seed: SEED,
            algorithm: online_algorithm(
                algorithm,
                preset.actions.largest_magnitude(),
                preset.epsilon_decay,
            )?,
            approximator: online_approximator(algorithm, &preset),
            evaluation_steps: preset.evaluation_steps,
            reference: reference(&preset),
            within: WITHIN,
            output: OutputConfig::default(),
        })
    }
}

impl FitExperiment {
    /// The fit of `algorithm` on the continuous `system` at the toolbox's defaults: the
    /// system's actions, [`fit_approximator`]'s approximator, [`SAMPLES`] uniform samples
    /// from seed 0, returns over [`FIT_EVALUATION_STEPS`] steps.
    pub fn for_system(system: &str, algorithm: &str) -> Result<FitExperiment> {
        let preset = build_system(system)?.into_continuous("fit")?.preset();
        let algorithm_settings = match fit_algorithm(algorithm)? {
            FitAlgorithm::CrossEntropy(search) => {
                FitAlgorithm::CrossEntropy(search_steps(search, &preset, &[]))
            }
            FitAlgorithm::Lspi(lspi) => FitAlgorithm::Lspi(lspi_ridge(lspi, &preset, &[])),
            other => other,
        };
        Ok(FitExperiment {
            name: None,
            system: system.to_string(),
            actions: preset.actions.clone(),
            algorithm: algorithm_settings,
            approximator: fit_approximator(algorithm, &preset),
            samples: SampleSpec::Uniform {
                count: SAMPLES,
                seed: SEED,
            },
            evaluation_steps: FIT_EVALUATION_STEPS,
        })
    }
}

impl TabularExperiment {
    /// The tabular experiment of `algorithm` on `system` (a built-in finite system or a model
    /// file) at the toolbox's defaults: [`TABULAR_RUNS`] runs of [`TRIALS`] trials cut after
    /// [`TABULAR_MAX_STEPS`] steps, from seed 0, the learner's settings at their defaults.
    pub fn for_system(system: &str, algorithm: &str) -> Result<TabularExperiment> {
        Ok(TabularExperiment {
            name: None,
            system: system.to_string(),
            gamma: None,
            runs: TABULAR_RUNS,
            trials: TRIALS,
            seed: SEED,
            max_steps: TABULAR_MAX_STEPS,
            algorithm: tabular_algorithm(algorithm)?,
            output: OutputConfig::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::Settings;

    #[test]
    fn every_preset_is_valid_on_every_system_it_applies_to() {
        for system in [
            "dc-motor",
            "pendulum",
            "car-on-hill",
            "mountain-car",
            "cart-pole",
            "acrobot",
            "double-integrator",
            "robot-arm",
        ] {
            for &kind in ONLINE_ALGORITHMS {
                let experiment = ControlExperiment::for_system(system, kind).unwrap();
                if kind == "actor-critic" && system == "robot-arm" {
                    continue; // one input only; refused when it runs
                }
                experiment
                    .check()
                    .unwrap_or_else(|e| panic!("{kind} on {system}: {e}"));
            }
            for &kind in FIT_ALGORITHMS {
                let fit = FitExperiment::for_system(system, kind).unwrap();
                fit.check()
                    .unwrap_or_else(|e| panic!("{kind} on {system}: {e}"));
            }
        }
        for &kind in TABULAR_ALGORITHMS {
            TabularExperiment::for_system("cleaning-robot", kind)
                .unwrap()
                .check()
                .unwrap();
        }
    }

    /// A fit at its preset runs and its result serializes (for JSON output and the binding).
    #[test]
    fn a_preset_fit_runs_and_its_result_serializes() {
        let mut fit = FitExperiment::for_system("dc-motor", "lspi").unwrap();
        fit.samples = SampleSpec::Uniform {
            count: 2000,
            seed: SEED,
        };
        if let FitAlgorithm::Lspi(lspi) = &mut fit.algorithm {
            lspi.max_iterations = 2;
            lspi.ridge = 1e-6;
        }
        let result = fit.run(&mut crate::observe::NoObserver).unwrap();
        let json = serde_json::to_value(&result).unwrap();
        assert_eq!(json["iterations"], 2);
        assert_eq!(json["q"]["kind"], "linear");
        assert_eq!(json["samples"]["dimension"], 2);
    }

    #[test]
    fn unknown_names_list_the_known_ones() {
        let e = ControlExperiment::for_system("dc-motor", "q-learnin").unwrap_err();
        assert!(e.to_string().contains("approx-q-learning"), "{e}");
        let e = FitExperiment::for_system("cleaning-robot", "lspi").unwrap_err();
        assert!(e.to_string().contains("fit"), "{e}");
    }
}
