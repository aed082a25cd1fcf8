//! The online approximate methods with one-hot features are the tabular ones, on the same
//! seeds (SPEC §9).

use rlcontrol::approx::basis::OneHot;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::{Agent, Flow, TabularAgent, run_trials};
use rlcontrol::mdp::{Embedded, Environment, FiniteMdp};
use rlcontrol::observe::NoObserver;
use rlcontrol::online::{ApproximateRule, ApproximateTd, ApproximateTdAgent};
use rlcontrol::systems::{build_system, stochastic_cleaning_robot};
use rlcontrol::td::{QLambda, QLearning, ReplayOrder, Sarsa, TraceKind};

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
        Flow::Continue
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
        Flow::Continue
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
                traces: TraceKind::Accumulating,
                watkins_reset: true,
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
            Flow::Continue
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
