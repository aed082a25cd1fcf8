//! The online approximate methods with one-hot features are the tabular ones, on the same
//! seeds (SPEC §9).

use std::borrow::Borrow;
use std::ops::ControlFlow;

use rlcontrol::approx::basis::OneHot;
use rlcontrol::approx::{Features, LinearQ};
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::{Agent, TabularAgent, run_trials};
use rlcontrol::mdp::{Embedded, Environment, FiniteMdp, Transition};
use rlcontrol::observe::NoObserver;
use rlcontrol::systems::{build_system, stochastic_cleaning_robot};
use rlcontrol::td::{
    ExperienceReplay, QLambda, QLambdaAgent, QLearning, QLearningAgent, ReplayAgent, ReplayOrder,
    Sarsa, SarsaAgent, TraceKind,
};

/// Which TD rule the approximate learner runs (each one is a `td` learner on a `LinearQ`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum ApproximateRule {
    QLearning,
    Sarsa,
    QLambda {
        lambda: f64,
        watkins_reset: bool,
    },
    Replay {
        replays: usize,
        order: ReplayOrder,
        capacity: usize,
    },
}

/// The settings of an approximate TD learner: schedules and the rule.
#[derive(Debug, Clone, Copy)]
struct ApproximateTd {
    alpha: Schedule,
    exploration: Exploration,
    rule: ApproximateRule,
}

impl ApproximateTd {
    /// The `td` learner of `rule` on `LinearQ::zeros(features, actions)`.
    fn agent<F: Features>(
        &self,
        features: F,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> rlcontrol::Result<ApproximateTdAgent<F>> {
        let (alpha, exploration) = (self.alpha, self.exploration);
        let q = LinearQ::zeros(features, actions);
        Ok(match self.rule {
            ApproximateRule::QLearning => ApproximateTdAgent::QLearning(
                QLearning {
                    alpha,
                    exploration,
                    initial_q: 0.0,
                }
                .agent_with(q, gamma, seed)?,
            ),
            ApproximateRule::Sarsa => ApproximateTdAgent::Sarsa(
                Sarsa {
                    alpha,
                    exploration,
                    initial_q: 0.0,
                }
                .agent_with(q, gamma, seed)?,
            ),
            ApproximateRule::QLambda {
                lambda,
                watkins_reset,
            } => ApproximateTdAgent::QLambda(
                QLambda {
                    alpha,
                    exploration,
                    lambda,
                    watkins_reset: Some(watkins_reset),
                    ..QLambda::default()
                }
                .agent_with(q, gamma, seed)?,
            ),
            ApproximateRule::Replay {
                replays,
                order,
                capacity,
            } => ApproximateTdAgent::Replay(
                ExperienceReplay {
                    alpha,
                    exploration,
                    replays,
                    order,
                    capacity,
                    ..ExperienceReplay::default()
                }
                .agent_with(q, gamma, seed)?,
            ),
        })
    }
}

/// A running approximate TD learner of any rule.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // a handful of agents per test
enum ApproximateTdAgent<F: Features> {
    QLearning(QLearningAgent<LinearQ<F>>),
    Sarsa(SarsaAgent<LinearQ<F>>),
    QLambda(QLambdaAgent<LinearQ<F>>),
    Replay(ReplayAgent<LinearQ<F>>),
}

impl<F: Features> ApproximateTdAgent<F> {
    /// The current parameters θ.
    fn theta(&self) -> &[f64] {
        match self {
            ApproximateTdAgent::QLearning(a) => &a.q().theta,
            ApproximateTdAgent::Sarsa(a) => &a.q().theta,
            ApproximateTdAgent::QLambda(a) => &a.q().theta,
            ApproximateTdAgent::Replay(a) => &a.q().theta,
        }
    }
}

impl<F: Features, X: Borrow<[f64]>> Agent<X, usize> for ApproximateTdAgent<F> {
    fn act(&mut self, state: &X) -> usize {
        match self {
            ApproximateTdAgent::QLearning(a) => a.act(state),
            ApproximateTdAgent::Sarsa(a) => a.act(state),
            ApproximateTdAgent::QLambda(a) => a.act(state),
            ApproximateTdAgent::Replay(a) => a.act(state),
        }
    }

    fn observe(&mut self, transition: &Transition<X, usize>) {
        match self {
            ApproximateTdAgent::QLearning(a) => a.observe(transition),
            ApproximateTdAgent::Sarsa(a) => a.observe(transition),
            ApproximateTdAgent::QLambda(a) => a.observe(transition),
            ApproximateTdAgent::Replay(a) => a.observe(transition),
        }
    }

    fn end_trial(&mut self) {
        match self {
            ApproximateTdAgent::QLearning(a) => Agent::<X, usize>::end_trial(a),
            ApproximateTdAgent::Sarsa(a) => Agent::<X, usize>::end_trial(a),
            ApproximateTdAgent::QLambda(a) => Agent::<X, usize>::end_trial(a),
            ApproximateTdAgent::Replay(a) => Agent::<X, usize>::end_trial(a),
        }
    }
}

const TRIALS: usize = 40;
const MAX_STEPS: usize = 2000;

fn exploration() -> Exploration {
    Exploration::EpsilonGreedy {
        epsilon: Schedule::constant(0.3),
        random_ties: true,
    }
}

fn alpha() -> Schedule {
    Schedule::constant(0.3)
}

fn tabular<A: TabularAgent>(mdp: &FiniteMdp, mut agent: A) -> Vec<f64> {
    let mut env = Environment::new(mdp.clone(), MAX_STEPS, 5);
    run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    agent.q().values().to_vec()
}

/// θ of the approximate learner in the tabular layout (state-major).
fn approximate(mdp: &FiniteMdp, rule: ApproximateRule) -> Vec<f64> {
    let settings = ApproximateTd {
        alpha: alpha(),
        exploration: exploration(),
        rule,
    };
    let mut agent: ApproximateTdAgent<OneHot> = settings
        .agent(
            OneHot::new(mdp.num_states()),
            mdp.num_actions(),
            mdp.gamma(),
            9,
        )
        .unwrap();
    let mut env = Environment::new(Embedded(mdp.clone()), MAX_STEPS, 5);
    run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    let (n, m) = (mdp.num_states(), mdp.num_actions());
    let theta = agent.theta();
    (0..n * m).map(|k| theta[(k % m) * n + k / m]).collect()
}

fn models() -> Vec<FiniteMdp> {
    vec![
        stochastic_cleaning_robot(),
        build_system("gridworld")
            .unwrap()
            .into_finite("test")
            .unwrap(),
    ]
}

#[test]
fn approximate_q_learning_with_one_hot_features_is_q_learning() {
    for mdp in models() {
        let expected = tabular(
            &mdp,
            QLearning {
                alpha: alpha(),
                exploration: exploration(),
                initial_q: 0.0,
            }
            .agent(&mdp, 9)
            .unwrap(),
        );
        assert!(expected.iter().any(|&v| v != 0.0));
        assert_eq!(approximate(&mdp, ApproximateRule::QLearning), expected);
        // Replay with N = 0 is plain approximate Q-learning.
        let replay = ApproximateRule::Replay {
            replays: 0,
            order: ReplayOrder::Backward,
            capacity: 100,
        };
        assert_eq!(approximate(&mdp, replay), expected);
    }
}

#[test]
fn approximate_sarsa_with_one_hot_features_is_sarsa() {
    for mdp in models() {
        let expected = tabular(
            &mdp,
            Sarsa {
                alpha: alpha(),
                exploration: exploration(),
                initial_q: 0.0,
            }
            .agent(&mdp, 9)
            .unwrap(),
        );
        assert_eq!(approximate(&mdp, ApproximateRule::Sarsa), expected);
    }
}

#[test]
fn approximate_q_lambda_with_one_hot_features_is_q_lambda() {
    for mdp in models() {
        for lambda in [0.0, 0.7] {
            let tabular_settings = QLambda {
                alpha: alpha(),
                exploration: exploration(),
                lambda,
                // One-hot features: e ← γλe + φ adds 1 to the visited pair (accumulating).
                traces: Some(TraceKind::Accumulating),
                watkins_reset: Some(true),
                trace_threshold: rlcontrol::td::TRACE_THRESHOLD,
                initial_q: 0.0,
            };
            let expected = tabular(&mdp, tabular_settings.agent(&mdp, 9).unwrap());
            let rule = ApproximateRule::QLambda {
                lambda,
                watkins_reset: true,
            };
            let got = approximate(&mdp, rule);
            for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "λ = {lambda}, entry {k}: {a} vs {b}"
                );
            }
        }
    }
}

/// Alg. 10.1 has no Watkins reset: approximate Q(λ) with default settings keeps its traces
/// after exploratory actions (it is the tabular learner with accumulating traces and no
/// reset), while on a table the default is Watkins' Q(λ) (Alg. 6.1), which cuts them.
#[test]
fn approximate_q_lambda_has_no_watkins_reset_by_default() {
    for mdp in models() {
        let lambda = 0.7;
        let default_approximate = {
            let mut agent = QLambda {
                alpha: alpha(),
                exploration: exploration(),
                lambda,
                ..QLambda::default()
            }
            .agent_with(
                LinearQ::zeros(OneHot::new(mdp.num_states()), mdp.num_actions()),
                mdp.gamma(),
                9,
            )
            .unwrap();
            let mut env = Environment::new(Embedded(mdp.clone()), MAX_STEPS, 5);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            });
            let (n, m) = (mdp.num_states(), mdp.num_actions());
            let theta = &agent.q().theta;
            (0..n * m)
                .map(|k| theta[(k % m) * n + k / m])
                .collect::<Vec<f64>>()
        };
        let with_reset = approximate(
            &mdp,
            ApproximateRule::QLambda {
                lambda,
                watkins_reset: true,
            },
        );
        let without_reset = approximate(
            &mdp,
            ApproximateRule::QLambda {
                lambda,
                watkins_reset: false,
            },
        );
        assert_eq!(default_approximate, without_reset);
        assert_ne!(
            without_reset, with_reset,
            "exploratory actions happen (ε = 0.3)"
        );
        // On a table the default is Watkins' reset with replacing traces.
        let table_default = QLambda {
            alpha: alpha(),
            exploration: exploration(),
            lambda,
            ..QLambda::default()
        };
        let explicit = QLambda {
            traces: Some(TraceKind::Replacing),
            watkins_reset: Some(true),
            ..table_default
        };
        assert_eq!(
            tabular(&mdp, table_default.agent(&mdp, 9).unwrap()),
            tabular(&mdp, explicit.agent(&mdp, 9).unwrap())
        );
    }
}

#[test]
fn without_exploration_and_learning_rate_nothing_changes() {
    let mdp = stochastic_cleaning_robot();
    for rule in [
        ApproximateRule::QLearning,
        ApproximateRule::Sarsa,
        ApproximateRule::QLambda {
            lambda: 0.9,
            watkins_reset: false,
        },
        ApproximateRule::Replay {
            replays: 5,
            order: ReplayOrder::Random,
            capacity: 50,
        },
    ] {
        let settings = ApproximateTd {
            alpha: Schedule::constant(0.0),
            exploration: Exploration::Greedy { random_ties: false },
            rule,
        };
        let mut agent = settings.agent(OneHot::new(6), 2, 0.5, 1).unwrap();
        let mut env = Environment::new(Embedded(mdp.clone()), 50, 1);
        run_trials(&mut env, &mut agent, 10, &mut NoObserver, |_, _| {
            ControlFlow::Continue(())
        });
        assert!(agent.theta().iter().all(|&v| v == 0.0), "{rule:?}");
        let _ = agent.act(&[2.0]);
    }
}

#[test]
fn bad_settings_are_rejected() {
    let bad = |alpha: f64, rule: ApproximateRule| {
        ApproximateTd {
            alpha: Schedule::constant(alpha),
            exploration: exploration(),
            rule,
        }
        .agent(OneHot::new(3), 2, 0.9, 0)
        .unwrap_err()
        .to_string()
    };
    assert!(bad(-0.5, ApproximateRule::QLearning).contains("alpha"));
    assert!(
        bad(
            0.5,
            ApproximateRule::QLambda {
                lambda: 1.5,
                watkins_reset: true
            }
        )
        .contains("lambda")
    );
    assert!(
        bad(
            0.5,
            ApproximateRule::Replay {
                replays: 1,
                order: ReplayOrder::Random,
                capacity: 0
            }
        )
        .contains("capacity")
    );
}
