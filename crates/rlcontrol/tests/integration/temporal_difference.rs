//! Equivalences and reference behaviour of the TD learners (SPEC §5–§6).

use std::ops::ControlFlow;

use rand::RngExt;
use rlcontrol::Solver;
use rlcontrol::dp::QIteration;
use rlcontrol::explore::{Counter, Exploration, Schedule};
use rlcontrol::learning::{Agent, TabularAgent, run_trials};
use rlcontrol::mdp::{Environment, FiniteMdp, FiniteMdpBuilder, Transition};
use rlcontrol::observe::NoObserver;
use rlcontrol::systems::{build_system, cleaning_robot, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;
use rlcontrol::td::{
    DynaModel, DynaQ, ExperienceReplay, QLambda, QLearning, ReplayOrder, ReplayRule, ReplayUnit,
    ReplayWhen, Sarsa, SarsaLambda, TraceKind,
};

/// ε-greedy with random tie-breaking, so that an all-zero Q-table does not pin the first action.
fn epsilon_greedy(epsilon: f64) -> Exploration {
    Exploration::EpsilonGreedy {
        epsilon: Schedule::constant(epsilon),
        random_ties: true,
    }
}

/// Runs `trials` trials of `agent` on `mdp` (environment seeded by `seed`) and returns Q.
fn learn<A: TabularAgent>(
    mdp: &FiniteMdp,
    agent: &mut A,
    trials: usize,
    max_steps: usize,
    seed: u64,
) -> QTable {
    let mut env = Environment::new(mdp.clone(), max_steps, seed);
    run_trials(&mut env, agent, trials, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    agent.q().clone()
}

fn bits(q: &QTable) -> Vec<u64> {
    q.values().iter().map(|v| v.to_bits()).collect()
}

fn gridworld() -> FiniteMdp {
    build_system("gridworld")
        .unwrap()
        .into_finite("test")
        .unwrap()
}

const ALPHA: Schedule = Schedule::Constant { value: 0.3 };

#[test]
fn q_lambda_with_lambda_zero_is_q_learning() {
    for mdp in [stochastic_cleaning_robot(), gridworld()] {
        let q_learning = QLearning {
            alpha: ALPHA,
            exploration: epsilon_greedy(0.3),
            initial_q: 0.0,
        };
        let plain = learn(&mdp, &mut q_learning.agent(&mdp, 5).unwrap(), 60, 2000, 9);
        for watkins_reset in [true, false] {
            for traces in [TraceKind::Replacing, TraceKind::Accumulating] {
                let q_lambda = QLambda {
                    alpha: ALPHA,
                    exploration: epsilon_greedy(0.3),
                    lambda: 0.0,
                    traces: Some(traces),
                    watkins_reset: Some(watkins_reset),
                    trace_threshold: 1e-8,
                    initial_q: 0.0,
                };
                let with_traces = learn(&mdp, &mut q_lambda.agent(&mdp, 5).unwrap(), 60, 2000, 9);
                assert_eq!(bits(&plain), bits(&with_traces));
            }
        }
        assert!(
            plain.values().iter().any(|&v| v != 0.0),
            "nothing was learned"
        );
    }
}

#[test]
fn sarsa_lambda_with_lambda_zero_is_sarsa() {
    for mdp in [stochastic_cleaning_robot(), gridworld()] {
        let sarsa = Sarsa {
            alpha: ALPHA,
            exploration: epsilon_greedy(0.2),
            initial_q: 0.0,
        };
        let plain = learn(&mdp, &mut sarsa.agent(&mdp, 3).unwrap(), 60, 2000, 4);
        assert!(
            plain.values().iter().any(|&v| v != 0.0),
            "nothing was learned"
        );
        for traces in [TraceKind::Replacing, TraceKind::Accumulating] {
            let lambda = SarsaLambda {
                alpha: ALPHA,
                exploration: epsilon_greedy(0.2),
                lambda: 0.0,
                traces: Some(traces),
                trace_threshold: 1e-8,
                initial_q: 0.0,
            };
            let with_traces = learn(&mdp, &mut lambda.agent(&mdp, 3).unwrap(), 60, 2000, 4);
            assert_eq!(bits(&plain), bits(&with_traces));
        }
    }
}

#[test]
fn replay_and_dyna_with_zero_replays_are_plain_learning() {
    let mdp = gridworld();
    let q_learning = QLearning {
        alpha: ALPHA,
        exploration: epsilon_greedy(0.3),
        initial_q: 0.0,
    };
    let plain_q = learn(&mdp, &mut q_learning.agent(&mdp, 1).unwrap(), 40, 300, 2);
    let sarsa = Sarsa {
        alpha: ALPHA,
        exploration: epsilon_greedy(0.3),
        initial_q: 0.0,
    };
    let plain_sarsa = learn(&mdp, &mut sarsa.agent(&mdp, 1).unwrap(), 40, 300, 2);
    for unit in [ReplayUnit::Samples, ReplayUnit::Trials] {
        for order in [
            ReplayOrder::Forward,
            ReplayOrder::Backward,
            ReplayOrder::Random,
            ReplayOrder::Recent,
        ] {
            for when in [ReplayWhen::EveryStep, ReplayWhen::TrialEnd] {
                for (rule, plain) in [
                    (ReplayRule::QLearning, &plain_q),
                    (ReplayRule::Sarsa, &plain_sarsa),
                ] {
                    let replay = ExperienceReplay {
                        alpha: ALPHA,
                        exploration: epsilon_greedy(0.3),
                        rule,
                        replays: 0,
                        unit,
                        order,
                        when,
                        capacity: 1000,
                        half_life: 50.0,
                        replay_only: false,
                        initial_q: 0.0,
                    };
                    let q = learn(&mdp, &mut replay.agent(&mdp, 1).unwrap(), 40, 300, 2);
                    assert_eq!(
                        bits(plain),
                        bits(&q),
                        "{rule:?} {unit:?} {order:?} {when:?}"
                    );
                }
            }
        }
    }
    for model in [DynaModel::Deterministic, DynaModel::Stochastic] {
        let dyna = DynaQ {
            alpha: ALPHA,
            exploration: epsilon_greedy(0.3),
            planning_steps: 0,
            model,
            initial_q: 0.0,
        };
        let q = learn(&mdp, &mut dyna.agent(&mdp, 1).unwrap(), 40, 300, 2);
        assert_eq!(bits(&plain_q), bits(&q));
    }
}

/// One non-terminal state, one action, reward 1 per step: `Q = 1/(1−γ)` when truncation
/// bootstraps, about `Σ_{k<8} γ^k ≈ 7.5` if it were treated as termination.
fn endless() -> FiniteMdp {
    let mut b = FiniteMdpBuilder::new(1, 1);
    b.transition(0, 0, 0, 1.0, 1.0);
    b.build(0.98).unwrap()
}

#[test]
fn truncation_bootstraps() {
    let mdp = endless();
    let alpha = Schedule::constant(0.1);
    let greedy = Exploration::Greedy { random_ties: false };
    let q_learning = QLearning {
        alpha,
        exploration: greedy,
        initial_q: 0.0,
    };
    let sarsa = Sarsa {
        alpha,
        exploration: greedy,
        initial_q: 0.0,
    };
    // 5000 trials of 8 steps: the error shrinks by (1 − α(1−γ)) = 0.998 per step.
    let q1 = learn(&mdp, &mut q_learning.agent(&mdp, 0).unwrap(), 5000, 8, 0).get(0, 0);
    let q2 = learn(&mdp, &mut sarsa.agent(&mdp, 0).unwrap(), 5000, 8, 0).get(0, 0);
    for (name, q) in [("Q-learning", q1), ("SARSA", q2)] {
        assert!(
            (q - 50.0).abs() < 1e-6,
            "{name}: Q = {q}, expected 1/(1-0.98) = 50"
        );
    }
}

#[test]
fn q_learning_and_sarsa_reach_q_star_on_the_cleaning_robot() {
    let robot = cleaning_robot();
    let q_star = QIteration::default().solve(&robot).unwrap().q;
    // Q-learning is off-policy: random behaviour (ε = 1) and α = 1/(1 + N(x,u))^0.6.
    let alpha = Schedule::Inverse {
        initial: 1.0,
        power: 0.6,
        scale: 1.0,
        per: Counter::Visit,
    };
    let q_learning = QLearning {
        alpha,
        exploration: epsilon_greedy(1.0),
        initial_q: 0.0,
    };
    let q = learn(
        &robot,
        &mut q_learning.agent(&robot, 11).unwrap(),
        20_000,
        100,
        12,
    );
    assert!(
        q.max_distance(&q_star) < 1e-3,
        "Q-learning: {}",
        q.max_distance(&q_star)
    );
    // SARSA learns the value of its own exploring policy, so exploration must vanish (GLIE):
    // ε = 1/(1 + trial/100), α = 1/(1 + N(x,u)/10)^0.7. The ε-greedy bias shrinks with ε,
    // hence the many (short) trials.
    let alpha = Schedule::Inverse {
        initial: 1.0,
        power: 0.7,
        scale: 10.0,
        per: Counter::Visit,
    };
    let epsilon = Schedule::Inverse {
        initial: 1.0,
        power: 1.0,
        scale: 100.0,
        per: Counter::Trial,
    };
    let sarsa = Sarsa {
        alpha,
        exploration: Exploration::epsilon_greedy(epsilon),
        initial_q: 0.0,
    };
    let q = learn(
        &robot,
        &mut sarsa.agent(&robot, 11).unwrap(),
        1_000_000,
        100,
        12,
    );
    assert!(
        q.max_distance(&q_star) < 1e-3,
        "SARSA: {}",
        q.max_distance(&q_star)
    );
}

/// A dense reference implementation of Watkins' Q(λ): full trace arrays, updated over all pairs.
struct DenseQLambda {
    q: Vec<f64>,
    e: Vec<f64>,
}

#[test]
fn sparse_traces_equal_dense_traces() {
    let mdp = gridworld();
    let actions = mdp.num_actions();
    let (alpha, gamma, lambda) = (0.2, mdp.gamma(), 0.9);
    let settings = QLambda {
        alpha: Schedule::constant(alpha),
        exploration: epsilon_greedy(0.25),
        lambda,
        traces: Some(TraceKind::Replacing),
        watkins_reset: Some(true),
        trace_threshold: 0.0,
        initial_q: 0.0,
    };
    let mut agent = settings.agent(&mdp, 8).unwrap();
    let pairs = mdp.num_states() * actions;
    let mut dense = DenseQLambda {
        q: vec![0.0; pairs],
        e: vec![0.0; pairs],
    };
    let mut env = Environment::new(mdp.clone(), 3000, 3);
    let mut exploratory = 0;
    for _ in 0..10 {
        let mut x = env.reset();
        dense.e.iter_mut().for_each(|e| *e = 0.0);
        let mut first = true;
        loop {
            let u = agent.act(&x);
            if !first {
                // Watkins: decay the traces by γλ, or cut them when u is not greedy.
                let row = &dense.q[x * actions..(x + 1) * actions];
                let greedy = row.iter().all(|&v| v <= row[u]);
                exploratory += usize::from(!greedy);
                let factor = gamma * lambda;
                for (p, e) in dense.e.iter_mut().enumerate() {
                    *e = if greedy { *e * factor } else { 0.0 };
                    assert_eq!(
                        e.to_bits(),
                        agent.traces().get(p).to_bits(),
                        "trace of pair {p}"
                    );
                }
            }
            first = false;
            let t = env.step(u);
            // The dense update over every pair, by the book.
            let max_next = if t.terminated {
                0.0
            } else {
                (0..actions)
                    .map(|b| dense.q[t.next_state * actions + b])
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let delta = t.reward + gamma * max_next - dense.q[x * actions + u];
            dense.e[x * actions + u] = 1.0;
            for p in 0..pairs {
                if dense.e[p] != 0.0 {
                    dense.q[p] += alpha * delta * dense.e[p];
                }
            }
            agent.observe(&t);
            assert_eq!(
                bits(agent.q()),
                dense.q.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            if t.episode_ends() {
                break;
            }
            x = t.next_state;
        }
        agent.end_trial();
    }
    assert!(
        exploratory > 0,
        "no exploratory action: the reset was not exercised"
    );
    assert!(
        agent.q().values().iter().any(|&v| v > 0.0),
        "the goal was never reached"
    );
}

#[test]
fn traces_stay_sparse() {
    let mdp = gridworld();
    let settings = QLambda {
        alpha: Schedule::constant(0.1),
        exploration: epsilon_greedy(0.0),
        lambda: 0.5,
        traces: Some(TraceKind::Replacing),
        watkins_reset: Some(false),
        trace_threshold: 1e-8,
        initial_q: 0.0,
    };
    let mut agent = settings.agent(&mdp, 1).unwrap();
    let mut env = Environment::new(mdp.clone(), 400, 1);
    let mut most = 0;
    let mut x = env.reset();
    for _ in 0..400 {
        let u = agent.act(&x);
        let t = env.step(u);
        agent.observe(&t);
        most = most.max(agent.traces().entries().len());
        if t.episode_ends() {
            break;
        }
        x = t.next_state;
    }
    // (γλ)^k < 1e-8 for k ≥ 24 with γλ = 0.475: at most 25 live traces.
    assert!(most <= 25, "{most} live traces");
}

#[test]
fn dyna_q_matches_a_hand_computed_sequence() {
    // Cleaning robot, α = 0.5, γ = 0.5, deterministic model, N = 2 planning steps; the
    // transitions are fed by hand and the planning picks are replayed from the same seed.
    let robot = cleaning_robot();
    let seed = 21;
    let dyna = DynaQ {
        alpha: Schedule::constant(0.5),
        exploration: Exploration::Greedy { random_ties: false },
        planning_steps: 2,
        model: DynaModel::Deterministic,
        initial_q: 0.0,
    };
    let mut agent = dyna.agent(&robot, seed).unwrap();
    let step = |x: usize, u: usize, r: f64, next: usize, terminated: bool| Transition {
        state: x,
        action: u,
        reward: r,
        next_state: next,
        terminated,
        truncated: false,
    };
    // Real step 1: (4, +1) → 5, r = 5, terminal. Q(4,+) = 0 + 0.5 (5 − 0) = 2.5.
    // Only (4,+) is known: planning pushes it to 3.75, then 4.375.
    agent.observe(&step(4, 1, 5.0, 5, true));
    assert_eq!(agent.q().get(4, 1), 4.375);
    agent.end_trial();
    // Real step 2: (3, +1) → 4, r = 0. Q(3,+) = 0 + 0.5 (0 + 0.5·4.375 − 0) = 1.09375.
    // Then 2 planning updates on pairs drawn uniformly from [(4,+), (3,+)].
    agent.observe(&step(3, 1, 0.0, 4, false));
    let mut rng = rlcontrol::random::seeded(seed);
    let mut q4 = 4.375;
    let mut q3 = 1.09375;
    // The first two draws of the agent's generator were spent on the first step's planning
    // with one known pair (range 0..1).
    for _ in 0..2 {
        let _: usize = rng.random_range(0..1);
    }
    for _ in 0..2 {
        match rng.random_range(0..2) {
            0 => q4 += 0.5 * (5.0 - q4),
            _ => q3 += 0.5 * (0.5 * q4 - q3),
        }
    }
    assert_eq!((agent.q().get(4, 1), agent.q().get(3, 1)), (q4, q3));
    assert_eq!(agent.model(3, 1), vec![(4, 1.0, 0.0, false)]);
}

#[test]
fn stochastic_dyna_model_is_the_empirical_distribution() {
    let robot = cleaning_robot();
    let dyna = DynaQ {
        alpha: Schedule::constant(0.5),
        exploration: Exploration::Greedy { random_ties: false },
        planning_steps: 0,
        model: DynaModel::Stochastic,
        initial_q: 0.0,
    };
    let mut agent = dyna.agent(&robot, 0).unwrap();
    let t = |next: usize, reward: f64| Transition {
        state: 2,
        action: 1,
        reward,
        next_state: next,
        terminated: false,
        truncated: false,
    };
    for (next, reward) in [(3, 1.0), (3, 3.0), (2, 0.0), (3, 2.0)] {
        agent.observe(&t(next, reward));
    }
    assert_eq!(
        agent.model(2, 1),
        vec![(3, 0.75, 2.0, false), (2, 0.25, 0.0, false)]
    );
}

#[test]
fn bad_settings_are_rejected() {
    let robot = cleaning_robot();
    let bad_alpha = QLearning {
        alpha: Schedule::constant(-0.1),
        exploration: epsilon_greedy(0.1),
        initial_q: 0.0,
    };
    assert!(
        bad_alpha
            .agent(&robot, 0)
            .unwrap_err()
            .to_string()
            .contains("alpha")
    );
    let bad_epsilon = QLearning {
        alpha: ALPHA,
        exploration: epsilon_greedy(1.5),
        initial_q: 0.0,
    };
    assert!(
        bad_epsilon
            .agent(&robot, 0)
            .unwrap_err()
            .to_string()
            .contains("epsilon")
    );
    let bad_lambda = QLambda {
        alpha: ALPHA,
        exploration: epsilon_greedy(0.1),
        lambda: 1.5,
        traces: Some(TraceKind::Replacing),
        watkins_reset: Some(true),
        trace_threshold: 1e-8,
        initial_q: 0.0,
    };
    assert!(
        bad_lambda
            .agent(&robot, 0)
            .unwrap_err()
            .to_string()
            .contains("lambda")
    );
}

/// The notes' cost model, step by step on the cleaning robot (|U| = 2): a Q-learning step
/// costs 1 + 2|U| = 5 evaluations when its action is greedy (or Boltzmann: all values are
/// needed) and 1 + |U| = 3 when it is drawn at random; a SARSA step 2 + |U| = 4 or 2, plus
/// the choice of the trial's first action.
#[test]
fn td_learners_count_the_notes_evaluations() {
    let robot = cleaning_robot();
    let t = |state, action, next_state| Transition {
        state,
        action,
        reward: 0.0,
        next_state,
        terminated: false,
        truncated: false,
    };
    for (exploration, choice) in [
        (Exploration::epsilon_greedy(Schedule::constant(0.0)), 2u64),
        (Exploration::epsilon_greedy(Schedule::constant(1.0)), 0),
        (
            Exploration::Boltzmann {
                temperature: Schedule::constant(1.0),
            },
            2,
        ),
    ] {
        let settings = QLearning {
            alpha: Schedule::constant(0.5),
            exploration,
            initial_q: 0.0,
        };
        let mut agent = settings.agent(&robot, 1).unwrap();
        assert_eq!(agent.evaluations(), 0);
        let u = agent.act(&2);
        assert_eq!(agent.evaluations(), choice, "{exploration:?}");
        agent.observe(&t(2, u, 3));
        assert_eq!(agent.evaluations(), choice + 3);
        let u = agent.act(&3);
        agent.observe(&t(3, u, 2));
        assert_eq!(agent.evaluations(), 2 * (choice + 3));

        let settings = Sarsa {
            alpha: Schedule::constant(0.5),
            exploration,
            initial_q: 0.0,
        };
        let mut agent = settings.agent(&robot, 1).unwrap();
        let u = agent.act(&2); // the first action: a choice, no update
        assert_eq!(agent.evaluations(), choice);
        agent.observe(&t(2, u, 3)); // chooses u_{k+1} in 3, then Q(2,u) and Q(3,u')
        assert_eq!(agent.evaluations(), 2 * choice + 2);
        let u = agent.act(&3); // the pending action: free
        assert_eq!(agent.evaluations(), 2 * choice + 2);
        agent.observe(&t(3, u, 2));
        assert_eq!(agent.evaluations(), 3 * choice + 4);
    }
}

#[test]
fn replay_only_learning_with_no_replays_learns_nothing_and_with_replays_learns() {
    let mdp = cleaning_robot();
    let settings = |replays: usize, order: ReplayOrder| ExperienceReplay {
        alpha: ALPHA,
        exploration: epsilon_greedy(0.3),
        rule: ReplayRule::Sarsa,
        replays,
        order,
        replay_only: true,
        half_life: 20.0,
        ..ExperienceReplay::default()
    };
    let nothing = learn(
        &mdp,
        &mut settings(0, ReplayOrder::Recent).agent(&mdp, 3).unwrap(),
        30,
        100,
        4,
    );
    assert!(nothing.values().iter().all(|&q| q == 0.0));
    for order in [ReplayOrder::Recent, ReplayOrder::Backward] {
        let replayed = learn(
            &mdp,
            &mut settings(5, order).agent(&mdp, 3).unwrap(),
            30,
            100,
            4,
        );
        assert!(replayed.values().iter().any(|&q| q != 0.0), "{order:?}");
    }
    let bad = ExperienceReplay {
        half_life: 0.0,
        ..ExperienceReplay::default()
    };
    assert!(
        bad.agent(&mdp, 1)
            .unwrap_err()
            .to_string()
            .contains("half_life")
    );
}
