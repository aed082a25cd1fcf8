//! Learning from a recorded log equals learning online from the same transitions.

use rlcontrol::data::LoggedTransition;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::TabularAgent;
use rlcontrol::mdp::{Environment, FiniteMdp};
use rlcontrol::systems::{build_system, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;
use rlcontrol::td::{
    ExpectedSarsa, LoggedLearning, LoggedRule, QLambda, QLearning, Sarsa, SarsaLambda, TraceKind,
};

const ALPHA: f64 = 0.3;
const EPSILON: f64 = 0.25;

fn exploration() -> Exploration {
    Exploration::EpsilonGreedy {
        epsilon: Schedule::constant(EPSILON),
        random_ties: true,
    }
}

/// Runs `agent` online for `trials` trials and returns its Q and the log of what it saw.
fn record<A: TabularAgent>(
    mdp: &FiniteMdp,
    agent: &mut A,
    trials: usize,
    max_steps: usize,
) -> (QTable, Vec<LoggedTransition>) {
    let mut env = Environment::new(mdp.clone(), max_steps, 17);
    let mut log: Vec<LoggedTransition> = Vec::new();
    for _ in 0..trials {
        let mut x = env.reset();
        loop {
            let u = agent.act(&x);
            if let Some(last) = log.last_mut().filter(|l| !l.episode_end) {
                last.next_action = Some(u as u32);
            }
            let t = env.step(u);
            agent.observe(&t);
            log.push(LoggedTransition {
                state: t.state as u32,
                action: t.action as u32,
                reward: t.reward,
                next_state: t.next_state as u32,
                terminated: t.terminated,
                episode_end: t.episode_ends(),
                next_action: None,
            });
            if t.episode_ends() {
                break;
            }
            x = t.next_state;
        }
        agent.end_trial();
    }
    (agent.q().clone(), log)
}

fn bits(q: &QTable) -> Vec<u64> {
    q.values().iter().map(|v| v.to_bits()).collect()
}

fn offline(mdp: &FiniteMdp, rule: LoggedRule, lambda: f64, log: &[LoggedTransition]) -> QTable {
    LoggedLearning {
        rule,
        alpha: ALPHA,
        gamma: mdp.gamma(),
        lambda,
        epsilon: EPSILON,
    }
    .learn(log, mdp.num_states(), mdp.num_actions())
    .unwrap()
}

#[test]
fn a_log_replays_the_online_run_exactly() {
    let grid = build_system("gridworld")
        .unwrap()
        .into_finite("test")
        .unwrap();
    for mdp in [stochastic_cleaning_robot(), grid] {
        let alpha = Schedule::constant(ALPHA);
        let (q, log) = record(
            &mdp,
            &mut QLearning {
                alpha,
                exploration: exploration(),
                initial_q: 0.0,
            }
            .agent(&mdp, 2)
            .unwrap(),
            30,
            3000,
        );
        assert!(q.values().iter().any(|&v| v != 0.0));
        assert_eq!(
            bits(&q),
            bits(&offline(&mdp, LoggedRule::QLearning, 0.0, &log))
        );

        let (q, log) = record(
            &mdp,
            &mut Sarsa {
                alpha,
                exploration: exploration(),
                initial_q: 0.0,
            }
            .agent(&mdp, 2)
            .unwrap(),
            30,
            3000,
        );
        assert_eq!(bits(&q), bits(&offline(&mdp, LoggedRule::Sarsa, 0.0, &log)));

        let (q, log) = record(
            &mdp,
            &mut ExpectedSarsa {
                alpha,
                exploration: exploration(),
                initial_q: 0.0,
            }
            .agent(&mdp, 2)
            .unwrap(),
            30,
            3000,
        );
        assert_eq!(
            bits(&q),
            bits(&offline(&mdp, LoggedRule::ExpectedSarsa, 0.0, &log))
        );

        let q_lambda = QLambda {
            alpha,
            exploration: exploration(),
            lambda: 0.7,
            traces: Some(TraceKind::Replacing),
            watkins_reset: Some(true),
            trace_threshold: 1e-8,
            initial_q: 0.0,
        };
        let (q, log) = record(&mdp, &mut q_lambda.agent(&mdp, 2).unwrap(), 30, 3000);
        assert_eq!(
            bits(&q),
            bits(&offline(&mdp, LoggedRule::QLambda, 0.7, &log))
        );

        let sarsa_lambda = SarsaLambda {
            alpha,
            exploration: exploration(),
            lambda: 0.7,
            traces: Some(TraceKind::Replacing),
            trace_threshold: 1e-8,
            initial_q: 0.0,
        };
        let (q, log) = record(&mdp, &mut sarsa_lambda.agent(&mdp, 2).unwrap(), 30, 3000);
        assert_eq!(
            bits(&q),
            bits(&offline(&mdp, LoggedRule::SarsaLambda, 0.7, &log))
        );
    }
}

#[test]
fn sarsa_needs_the_next_action_at_a_truncation() {
    let mdp = stochastic_cleaning_robot();
    let log = [LoggedTransition {
        state: 2,
        action: 1,
        reward: 0.0,
        next_state: 3,
        terminated: false,
        episode_end: true,
        next_action: None,
    }];
    let err = LoggedLearning {
        rule: LoggedRule::Sarsa,
        alpha: 0.5,
        gamma: 0.5,
        lambda: 0.0,
        epsilon: 0.0,
    }
    .learn(&log, mdp.num_states(), mdp.num_actions())
    .unwrap_err();
    assert!(
        err.to_string().contains("row 1") && err.to_string().contains("next_action"),
        "{err}"
    );
    // Q-learning bootstraps from max Q(x', ·) there instead, which is 0 here.
    let q = LoggedLearning {
        rule: LoggedRule::QLearning,
        alpha: 0.5,
        gamma: 0.5,
        lambda: 0.0,
        epsilon: 0.0,
    }
    .learn(&log, mdp.num_states(), mdp.num_actions())
    .unwrap();
    assert_eq!(q.get(2, 1), 0.0);
}
