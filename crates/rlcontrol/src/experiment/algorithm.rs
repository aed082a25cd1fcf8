//! The tabular learners an experiment can run, by name.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::learning::TabularAgent;
use crate::mc::{McPolicyIteration, OptimisticMc};
use crate::mdp::FiniteMdp;
use crate::td::{DynaQ, ExpectedSarsa, ExperienceReplay, QLambda, QLearning, Sarsa, SarsaLambda};

/// A tabular learner with its settings, selected by `kind` in an experiment file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TabularAlgorithm {
    /// Q-learning (Alg. 5.1).
    QLearning(QLearning),
    /// SARSA (Alg. 5.2).
    Sarsa(Sarsa),
    /// Expected SARSA.
    ExpectedSarsa(ExpectedSarsa),
    /// Watkins' Q(λ) (Alg. 6.1).
    QLambda(QLambda),
    /// SARSA(λ) (Alg. 6.2).
    SarsaLambda(SarsaLambda),
    /// Experience-replay Q-learning or SARSA (Alg. 6.3).
    Replay(ExperienceReplay),
    /// Dyna-Q (Alg. 6.4).
    DynaQ(DynaQ),
    /// Monte Carlo policy iteration (Alg. 4.1).
    McPolicyIteration(McPolicyIteration),
    /// Optimistic Monte Carlo (Alg. 4.2).
    OptimisticMc(OptimisticMc),
}

/// The names of the algorithms, as written in experiment files and on the command line.
pub const TABULAR_ALGORITHMS: &[&str] = &[
    "q-learning",
    "sarsa",
    "expected-sarsa",
    "q-lambda",
    "sarsa-lambda",
    "replay",
    "dyna-q",
    "mc-policy-iteration",
    "optimistic-mc",
];

impl TabularAlgorithm {
    /// The algorithm's name.
    pub fn name(&self) -> &'static str {
        match self {
            TabularAlgorithm::QLearning(_) => "q-learning",
            TabularAlgorithm::Sarsa(_) => "sarsa",
            TabularAlgorithm::ExpectedSarsa(_) => "expected-sarsa",
            TabularAlgorithm::QLambda(_) => "q-lambda",
            TabularAlgorithm::SarsaLambda(_) => "sarsa-lambda",
            TabularAlgorithm::Replay(_) => "replay",
            TabularAlgorithm::DynaQ(_) => "dyna-q",
            TabularAlgorithm::McPolicyIteration(_) => "mc-policy-iteration",
            TabularAlgorithm::OptimisticMc(_) => "optimistic-mc",
        }
    }

    /// A running agent for `mdp` seeded by `seed`; validates the settings.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<Box<dyn TabularAgent + Send>> {
        Ok(match self {
            TabularAlgorithm::QLearning(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::Sarsa(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::ExpectedSarsa(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::QLambda(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::SarsaLambda(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::Replay(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::DynaQ(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::McPolicyIteration(s) => Box::new(s.agent(mdp, seed)?),
            TabularAlgorithm::OptimisticMc(s) => Box::new(s.agent(mdp, seed)?),
        })
    }
}
