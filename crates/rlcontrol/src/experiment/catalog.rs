//! Every algorithm of the toolbox by name: the command that runs it, what it is, and its
//! settings with their defaults (as the settings struct serializes them), for `rlcontrol list`
//! and for the documentation of experiment files; and every setting of every settings struct
//! with its default, type and doc comment ([`settings`], [`settings_structs`]).

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;

use super::schema::{SettingInfo, settings_of};

use crate::dp::{
    FiniteHorizon, ModifiedPolicyIteration, OptimisticPlanning, PolicyEvaluation, PolicyIteration,
    PolicySearch, QIteration, RelativeValueIteration, StochasticPlanning, Sweep, ValueIteration,
};
use crate::mc::{McPolicyIteration, OptimisticMc};
use crate::offline::{
    ApproximatePolicyIteration, CrossEntropyPolicySearch, FittedPolicyEvaluation, FittedQIteration,
    FuzzyQIteration, Lspi,
};
use crate::online::{ActorCritic, OnlineLspi};
use crate::td::{
    ApproxDyna, DynaQ, ExpectedSarsa, ExperienceReplay, QLambda, QLearning, Sarsa, SarsaLambda,
};

/// An algorithm: its name, the command and file kind that run it, a summary and its default
/// settings.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct AlgorithmInfo {
    /// Its name (`kind` in experiment files, `--algorithm` on the command line).
    pub name: &'static str,
    /// The command that runs it (`solve`, `plan`, `learn`/`run`, `fit`).
    pub command: &'static str,
    /// One line on what it is, with its number in the lecture notes.
    pub summary: &'static str,
    /// Its settings with their defaults, as written in experiment files (`null` for a setting
    /// that is not set by default).
    pub settings: Value,
    /// The settings an experiment file must give (they have no sensible default).
    pub required: &'static [&'static str],
    /// The name of its settings struct (`QIteration`, `QLearning`, ...).
    pub struct_name: String,
    /// Its settings one by one, in the order of the struct's fields: name, default (as in
    /// [`AlgorithmInfo::settings`]), type and the field's doc comment.
    pub fields: Vec<SettingInfo>,
}

fn info<S: Serialize + JsonSchema>(
    name: &'static str,
    command: &'static str,
    summary: &'static str,
    settings: S,
) -> AlgorithmInfo {
    AlgorithmInfo {
        name,
        command,
        summary,
        settings: serde_json::to_value(&settings).unwrap_or(Value::Null),
        required: &[],
        struct_name: S::schema_name().into_owned(),
        fields: settings_of(&settings),
    }
}

/// One settings struct by name with its default settings one by one.
fn described<S: Serialize + JsonSchema + Default>() -> (String, Vec<SettingInfo>) {
    (S::schema_name().into_owned(), settings_of(&S::default()))
}

/// Every settings struct of the library by name (`QIteration`, `PolicyEvaluation`, `Lspi`,
/// ...), with its default settings one by one: the algorithms of [`algorithms`] and the
/// settings structs of the library's other solvers (policy evaluation, stochastic optimistic
/// planning, approximate policy iteration and fitted policy evaluation, cross-entropy policy
/// search).
pub fn settings_structs() -> Vec<(String, Vec<SettingInfo>)> {
    let mut all: Vec<(String, Vec<SettingInfo>)> = Vec::new();
    for algorithm in algorithms() {
        if !all.iter().any(|(name, _)| *name == algorithm.struct_name) {
            all.push((algorithm.struct_name, algorithm.fields));
        }
    }
    // `gauss-seidel` shares `ValueIteration` with `value-iteration`, listed first with the
    // struct's own defaults.
    all.extend([
        described::<PolicyEvaluation>(),
        described::<StochasticPlanning>(),
        described::<ApproximatePolicyIteration>(),
        described::<FittedPolicyEvaluation>(),
        described::<CrossEntropyPolicySearch>(),
    ]);
    all
}

/// The settings of an algorithm (`"q-learning"`, with the defaults of [`algorithms`]) or of a
/// settings struct by its name (`"QLearning"`, `"PolicyEvaluation"`, with its `Default`), one
/// by one; `None` for an unknown name.
///
/// ```
/// let settings = rlcontrol::experiment::settings("q-iteration").unwrap();
/// let tolerance = settings.iter().find(|s| s.name == "tolerance").unwrap();
/// assert_eq!(tolerance.default, serde_json::json!(1e-9));
/// assert_eq!(tolerance.kind, "number");
/// assert_eq!(tolerance.description, "`ε_QI` of the stopping rule (≥ 0).");
/// ```
pub fn settings(name: &str) -> Option<Vec<SettingInfo>> {
    if let Some(algorithm) = algorithms().into_iter().find(|a| a.name == name) {
        return Some(algorithm.fields);
    }
    settings_structs()
        .into_iter()
        .find(|(struct_name, _)| struct_name == name)
        .map(|(_, fields)| fields)
}

/// Every algorithm, exact DP first, then tabular RL, online approximate RL and offline fits.
pub fn algorithms() -> Vec<AlgorithmInfo> {
    vec![
        info(
            "q-iteration",
            "solve",
            "Q-iteration, deterministic and stochastic (Alg. 3.1/3.2)",
            QIteration::default(),
        ),
        info(
            "policy-iteration",
            "solve",
            "policy iteration (Alg. 3.3) with iterative (Alg. 3.4/3.5) or exact policy evaluation",
            PolicyIteration::default(),
        ),
        info(
            "policy-search",
            "solve",
            "exhaustive search over all |U|^|X| policies with K-step returns",
            PolicySearch::default(),
        ),
        info(
            "value-iteration",
            "solve",
            "value iteration on V with synchronous (Jacobi) sweeps, max-norm or span stopping",
            ValueIteration::default(),
        ),
        info(
            "gauss-seidel",
            "solve",
            "value iteration on V with in-place (Gauss–Seidel) sweeps",
            ValueIteration {
                sweep: Sweep::GaussSeidel,
                ..ValueIteration::default()
            },
        ),
        info(
            "modified-policy-iteration",
            "solve",
            "modified policy iteration: improvement, then at most m evaluation sweeps",
            ModifiedPolicyIteration::default(),
        ),
        info(
            "relative-value-iteration",
            "solve",
            "relative value iteration: the average reward of the undiscounted model",
            RelativeValueIteration::default(),
        ),
        AlgorithmInfo {
            required: &["horizon"],
            ..info(
                "finite-horizon",
                "solve",
                "backward induction over N stages",
                FiniteHorizon::default(),
            )
        },
        info(
            "optimistic-planning",
            "plan",
            "online look-ahead tree for deterministic systems (Alg. 3.6)",
            OptimisticPlanning::default(),
        ),
        info(
            "q-learning",
            "learn, run",
            "Q-learning (Alg. 5.1)",
            QLearning::default(),
        ),
        info("sarsa", "learn, run", "SARSA (Alg. 5.2)", Sarsa::default()),
        info(
            "expected-sarsa",
            "learn, run",
            "expected SARSA",
            ExpectedSarsa::default(),
        ),
        info(
            "q-lambda",
            "learn, run",
            "Watkins' Q(λ) with sparse traces (Alg. 6.1)",
            QLambda::default(),
        ),
        info(
            "sarsa-lambda",
            "learn, run",
            "SARSA(λ) with sparse traces (Alg. 6.2)",
            SarsaLambda::default(),
        ),
        info(
            "replay",
            "learn, run",
            "experience replay for Q-learning or SARSA (Alg. 6.3)",
            ExperienceReplay::default(),
        ),
        info(
            "dyna-q",
            "learn, run",
            "Dyna-Q with a learned model (Alg. 6.4)",
            DynaQ::default(),
        ),
        info(
            "mc-policy-iteration",
            "learn, run",
            "Monte Carlo policy iteration (Alg. 4.1)",
            McPolicyIteration::default(),
        ),
        info(
            "optimistic-mc",
            "learn, run",
            "optimistic Monte Carlo (Alg. 4.2)",
            OptimisticMc::default(),
        ),
        info(
            "approx-q-learning",
            "learn, run",
            "approximate Q-learning with a linear basis (Alg. 9.1)",
            QLearning::default(),
        ),
        info(
            "approx-sarsa",
            "learn, run",
            "approximate SARSA with a linear basis (Alg. 9.2)",
            Sarsa::default(),
        ),
        info(
            "approx-q-lambda",
            "learn, run",
            "approximate Q(λ), accumulating traces over θ (Alg. 10.1)",
            QLambda::default(),
        ),
        info(
            "approx-sarsa-lambda",
            "learn, run",
            "approximate SARSA(λ), accumulating traces over θ (λ = 0: Alg. 9.2)",
            SarsaLambda::default(),
        ),
        info(
            "approx-replay",
            "learn, run",
            "approximate experience-replay Q-learning (Alg. 10.2)",
            ExperienceReplay::default(),
        ),
        info(
            "approx-dyna",
            "learn, run",
            "approximate Dyna-Q: Q-learning (Alg. 9.1) plus planning on a learned LLR or linear model",
            ApproxDyna::default(),
        ),
        info(
            "online-lspi",
            "learn, run",
            "online LSPI: LSTD-Q statistics per step, improvement every K steps",
            OnlineLspi::default(),
        ),
        AlgorithmInfo {
            required: &["action_low", "action_high"],
            ..info(
                "actor-critic",
                "learn, run",
                "actor-critic with a Gaussian-explored continuous action (Alg. 9.3)",
                ActorCritic::default(),
            )
        },
        info(
            "fuzzy-q-iteration",
            "fit",
            "fuzzy Q-iteration with pyramidal BFs (Alg. 8.1)",
            FuzzyQIteration::default(),
        ),
        info(
            "fitted-q-iteration",
            "fit",
            "fitted Q-iteration with any regressor (Alg. 8.2)",
            FittedQIteration::default(),
        ),
        info(
            "lspi",
            "fit",
            "least-squares policy iteration, LSTD-Q (Alg. 8.4)",
            Lspi::default(),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of every settings struct is in its schema with a type and a doc comment,
    /// and the schema's fields are the keys the struct serializes, in order.
    #[test]
    fn every_setting_has_a_type_a_description_and_its_serialized_default() {
        for algorithm in algorithms() {
            let keys: Vec<&String> = algorithm.settings.as_object().unwrap().keys().collect();
            let names: Vec<&String> = algorithm.fields.iter().map(|f| &f.name).collect();
            assert_eq!(keys, names, "{}", algorithm.name);
            for field in &algorithm.fields {
                assert_eq!(algorithm.settings[&field.name], field.default);
            }
        }
        let structs = settings_structs();
        assert!(structs.len() >= 28, "{}", structs.len());
        for (name, fields) in structs {
            assert!(!fields.is_empty(), "{name}");
            for field in fields {
                let what = format!("{name}.{}", field.name);
                assert!(!field.description.is_empty(), "{what} has no doc comment");
                assert!(
                    !field.kind.is_empty() && !field.kind.contains("any"),
                    "{what}"
                );
                for (choice, description) in &field.choices {
                    assert!(
                        !description.is_empty(),
                        "{what} = {choice:?} has no doc comment"
                    );
                }
            }
        }
    }

    #[test]
    fn settings_by_algorithm_or_struct_name() {
        let gauss_seidel = settings("gauss-seidel").unwrap();
        let sweep = gauss_seidel.iter().find(|s| s.name == "sweep").unwrap();
        assert_eq!(sweep.default, serde_json::json!("gauss-seidel"));
        let struct_defaults = settings("ValueIteration").unwrap();
        let sweep = struct_defaults.iter().find(|s| s.name == "sweep").unwrap();
        assert_eq!(sweep.default, serde_json::json!("jacobi"));
        assert!(settings("PolicyEvaluation").is_some());
        assert!(settings("no-such-algorithm").is_none());
    }
}
