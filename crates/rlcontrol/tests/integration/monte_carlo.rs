//! Monte Carlo control (SPEC §4): hand-computed first-visit and every-visit estimates, MC policy
//! iteration and optimistic MC on the cleaning robot, validation and reproducibility.

use std::ops::ControlFlow;

use rlcontrol::Error;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::{Agent, TabularAgent, run_trials};
use rlcontrol::mc::{McPolicyIteration, OptimisticMc, Visits, mc_horizon};
use rlcontrol::mdp::{Environment, FiniteMdp, FiniteMdpBuilder, Transition};
use rlcontrol::observe::{NoObserver, TrialSummary};
use rlcontrol::random::derive_seed;
use rlcontrol::systems::cleaning_robot;

/// h* of the cleaning robot on states 1–4: left (−1) in 1, right (+1) in 2, 3, 4.
const H_STAR: [usize; 4] = [0, 1, 1, 1];

/// Three states, two actions, γ = 0.5; state 2 is terminal.
/// (0,0) → 1, r = 0; (0,1) → 2, r = 4; (1,0) → 0, r = 2; (1,1) → 2, r = 0.
fn tiny_mdp() -> FiniteMdp {
    let mut b = FiniteMdpBuilder::new(3, 2);
    b.transition(0, 0, 1, 1.0, 0.0);
    b.transition(0, 1, 2, 1.0, 4.0);
    b.transition(1, 0, 0, 1.0, 2.0);
    b.transition(1, 1, 2, 1.0, 0.0);
    b.transition(2, 0, 2, 1.0, 0.0);
    b.transition(2, 1, 2, 1.0, 0.0);
    b.build(0.5).unwrap().with_terminal_states(&[2]).unwrap()
}

fn step(state: usize, action: usize, reward: f64, next_state: usize) -> Transition<usize, usize> {
    Transition {
        state,
        action,
        reward,
        next_state,
        terminated: next_state == 2,
        truncated: false,
    }
}

/// Trial 1 visits (1,0) at steps 0 and 2:
/// x0=1,u0=0 → r1=2, x1=0,u1=0 → r2=0, x2=1,u2=0 → r3=2, x3=0,u3=1 → r4=4 (terminal).
fn trial_1() -> Vec<Transition<usize, usize>> {
    vec![
        step(1, 0, 2.0, 0),
        step(0, 0, 0.0, 1),
        step(1, 0, 2.0, 0),
        step(0, 1, 4.0, 2),
    ]
}

/// Trial 2: x0=1,u0=0 → r1=2, x1=0,u1=1 → r2=4 (terminal).
fn trial_2() -> Vec<Transition<usize, usize>> {
    vec![step(1, 0, 2.0, 0), step(0, 1, 4.0, 2)]
}

fn feed<A: Agent<usize, usize>>(agent: &mut A, trial: &[Transition<usize, usize>]) {
    for t in trial {
        agent.observe(t);
    }
    agent.end_trial();
}

// Returns by hand, γ = 0.5, backwards from G_4 = 0:
//   trial 1: G_3 = 4, G_2 = 2 + 0.5·4 = 4, G_1 = 0 + 0.5·4 = 2, G_0 = 2 + 0.5·2 = 3;
//   trial 2: G_1 = 4, G_0 = 2 + 0.5·4 = 4.
// After trial 1:
//   first visit: (1,0): A = G_0 = 3, C = 1;        (0,0): A = 2, C = 1; (0,1): A = 4, C = 1;
//   every visit: (1,0): A = G_0 + G_2 = 7, C = 2;  (0,0), (0,1) as above.
// After trial 2 as well:
//   first visit: (1,0): A = 3 + 4 = 7, C = 2, Q = 3.5;   (0,1): A = 8, C = 2, Q = 4; (0,0): Q = 2;
//   every visit: (1,0): A = 7 + 4 = 11, C = 3, Q = 11/3; (0,1): A = 8, C = 2, Q = 4; (0,0): Q = 2.
// (1,1) is never visited: C = 0 and Q stays 0.

#[test]
fn hand_built_trials_give_the_textbook_estimates() {
    let mdp = tiny_mdp();
    for (visits, a10_after_1, c10_after_1, a10, c10) in [
        (Visits::FirstVisit, 3.0, 1, 7.0, 2),
        (Visits::EveryVisit, 7.0, 2, 11.0, 3),
    ] {
        let settings = OptimisticMc {
            exploration: Exploration::Greedy { random_ties: false },
            visits,
            exploring_starts: false,
        };
        let mut agent = settings.agent(&mdp, 0).unwrap();
        feed(&mut agent, &trial_1());
        assert_eq!(agent.return_sum(1, 0), a10_after_1, "{visits:?}");
        assert_eq!(agent.visit_count(1, 0), c10_after_1, "{visits:?}");
        assert_eq!((agent.return_sum(0, 0), agent.visit_count(0, 0)), (2.0, 1));
        assert_eq!((agent.return_sum(0, 1), agent.visit_count(0, 1)), (4.0, 1));
        // Optimistic MC improves after every trial: Q = A/C already.
        assert_eq!(agent.q().get(1, 0), a10_after_1 / c10_after_1 as f64);
        feed(&mut agent, &trial_2());
        assert_eq!(
            (agent.return_sum(1, 0), agent.visit_count(1, 0)),
            (a10, c10)
        );
        assert_eq!((agent.return_sum(0, 1), agent.visit_count(0, 1)), (8.0, 2));
        assert_eq!(agent.q().get(1, 0), a10 / c10 as f64);
        assert_eq!(agent.q().get(0, 0), 2.0);
        assert_eq!(agent.q().get(0, 1), 4.0);
        assert_eq!((agent.visit_count(1, 1), agent.q().get(1, 1)), (0, 0.0));
        assert_eq!(agent.trials(), 2);
        assert_eq!(agent.steps(), 6);
    }
    // Every-visit Q(1,0) = 11/3 in floating point.
    assert!((11.0f64 / 3.0 - 3.666_666_666_666_667).abs() < 1e-15);
}

/// A trial of the cleaning robot (γ = 0.5) from its steps `(x, u)`, with the robot's rewards
/// and successors.
fn robot_trial(steps: &[(usize, usize)]) -> Vec<Transition<usize, usize>> {
    let robot = cleaning_robot();
    steps
        .iter()
        .map(|&(x, u)| {
            let next = if u == 0 { x - 1 } else { x + 1 };
            Transition {
                state: x,
                action: u,
                reward: robot.expected_reward(x, u),
                next_state: next,
                terminated: next == 0 || next == 5,
                truncated: false,
            }
        })
        .collect()
}

/// The mechanics of the notes' Table 4.1: `A` and `C` restart at zero for every evaluated
/// policy, so a pair visited in one evaluation (`Q_0(1,+1) = 0.25`) but not in the next comes
/// out 0 (`Q_1(1,+1) = 0`), which flips the improved policy back; keeping the previous
/// estimate (the option) keeps 0.25 and the flip does not happen.
#[test]
fn an_unvisited_pair_comes_out_zero_as_in_table_4_1() {
    let robot = cleaning_robot();
    // Evaluation 1 of h_0 ≡ −1 (one trial): exploring start (1, +1) → 2, then h_0: 2 → 1 → 0.
    // G = 0 + 0.5·0 + 0.25·1 = 0.25 for (1, +1); (2, −1): 0 + 0.5·1 = 0.5; (1, −1): 1.
    let first = robot_trial(&[(1, 1), (2, 0), (1, 0)]);
    // Evaluation 2 (one trial): exploring start (3, +1) → 4, then h_1(4) = −1 ... never (1, +1):
    // 4 → 3 → 2 → 1 → 0 with h_1 = −1 in 4, 3, 2 and −1 in 1.
    let second = robot_trial(&[(3, 1), (4, 0), (3, 0), (2, 0), (1, 0)]);
    let mut zeroed = None;
    for keep_estimates in [false, true] {
        let settings = McPolicyIteration {
            trials_per_evaluation: 1,
            keep_estimates,
            ..McPolicyIteration::default()
        };
        let mut agent = settings.agent(&robot, 0).unwrap();
        feed(&mut agent, &first);
        // Q_0: (1,−1) = 1 and (1,+1) = 0.25, (2,−1) = 0.5; everything else unvisited, 0.
        assert_eq!(agent.q().row(1), &[1.0, 0.25]);
        assert_eq!(agent.q().row(2), &[0.5, 0.0]);
        assert_eq!(agent.policy_history()[0][1..5], [0, 0, 0, 0]);
        feed(&mut agent, &second);
        // Evaluation 2: G after (1,−1) = 1, (2,−1) = 0.5, (3,−1) = 0.25, (4,−1) = 0.125,
        // (3,+1) = 0.0625; (1,+1) and (2,+1) and (4,+1) not visited.
        assert_eq!(agent.q().get(1, 0), 1.0);
        assert_eq!(agent.q().get(2, 0), 0.5);
        assert_eq!(agent.q().row(3), &[0.25, 0.0625]);
        assert_eq!(agent.q().get(4, 0), 0.125);
        if keep_estimates {
            assert_eq!(agent.q().get(1, 1), 0.25);
        } else {
            // Alg. 4.1: C(1,+1) = 0 in this evaluation, so Q_1(1,+1) = 0.
            assert_eq!(agent.q().get(1, 1), 0.0);
            zeroed = Some(agent.q().clone());
        }
        assert_eq!(agent.q().row(0), &[0.0, 0.0]);
        assert_eq!(agent.q().row(5), &[0.0, 0.0]);
        // h_2: −1 in 1 and 2; in 3, Q(3,−1) = 0.25 > Q(3,+1) = 0.0625: −1; in 4: −1 (0.125 > 0).
        assert_eq!(agent.policy_history()[1][1..5], [0, 0, 0, 0]);
    }
    // A value that differs only through the reset: the default forgets 0.25.
    assert_eq!(zeroed.unwrap().get(1, 1), 0.0);
}

/// The flip the zeros cause: a pair that was best in the previous evaluation but is not
/// visited in the next one drops to 0, and the improvement turns away from it. Every trial
/// follows the policy under evaluation after its exploring start.
#[test]
fn the_zero_of_an_unvisited_pair_flips_the_policy() {
    let robot = cleaning_robot();
    // h_0 = h* = (−1, +1, +1, +1) on 1–4. Evaluation 1: start (4, +1) → 5, G = 5; start
    // (3, +1) → 4 → 5: (3,+1) = 2.5, (4,+1) = 5. Q_0(4,+1) = 5, Q_0(3,+1) = 2.5, the rest 0,
    // so h_1 = (−1, −1, +1, +1) (ties at 0 go to −1).
    let h_star = vec![0, 0, 1, 1, 1, 0];
    let first = [robot_trial(&[(4, 1)]), robot_trial(&[(3, 1), (4, 1)])];
    // Evaluation 2 of h_1: start (4, −1) → 3 → 4 → 5: (4,−1) = 1.25, (3,+1) = 2.5,
    // (4,+1) = 5; start (3, −1) → 2 → 1 → 0: (3,−1) = 0.25, (2,−1) = 0.5, (1,−1) = 1.
    // h_2 = (−1, −1, +1, +1).
    let second = [
        robot_trial(&[(4, 0), (3, 1), (4, 1)]),
        robot_trial(&[(3, 0), (2, 0), (1, 0)]),
    ];
    // Evaluation 3 of h_2: start (4, −1) → 3 → 4, truncated there by the step limit:
    // (4,−1) = 0, (3,+1) = 0; start (2, −1) → 1 → 0: (2,−1) = 0.5, (1,−1) = 1. The pair
    // (4, +1) is not visited.
    let mut truncated = robot_trial(&[(4, 0), (3, 1)]);
    truncated[1].truncated = true;
    let third = [truncated, robot_trial(&[(2, 0), (1, 0)])];
    for keep_estimates in [false, true] {
        let settings = McPolicyIteration {
            trials_per_evaluation: 2,
            initial_policy: Some(h_star.clone()),
            keep_estimates,
            ..McPolicyIteration::default()
        };
        let mut agent = settings.agent(&robot, 0).unwrap();
        for trial in first.iter().chain(&second).chain(&third) {
            feed(&mut agent, trial);
        }
        assert_eq!(agent.improvements(), 3);
        let h = &agent.policy_history()[2];
        // Evaluation 3 in state 4: (4,−1) has G = 0 + 0.5·0 = 0 (truncated), (4,+1) unvisited.
        assert_eq!(agent.q().get(4, 0), 0.0);
        if keep_estimates {
            assert_eq!(agent.q().get(4, 1), 5.0);
            assert_eq!(h[4], 1, "the old estimate 5 keeps +1 in state 4");
        } else {
            assert_eq!(agent.q().get(4, 1), 0.0);
            assert_eq!(
                h[4], 0,
                "a tie at 0 goes to the first action, −1: h* is left"
            );
        }
    }
}

#[test]
fn policy_iteration_evaluates_then_improves_then_resets() {
    let mdp = tiny_mdp();
    for (visits, a10_after_1, c10_after_1, q10) in [
        (Visits::FirstVisit, 3.0, 1, 3.5),
        (Visits::EveryVisit, 7.0, 2, 11.0 / 3.0),
    ] {
        let settings = McPolicyIteration {
            trials_per_evaluation: 2,
            visits,
            exploring_starts: false,
            initial_policy: None,
            keep_estimates: false,
        };
        let mut agent = settings.agent(&mdp, 0).unwrap();
        assert_eq!(agent.policy(), &[0, 0, 0]);
        feed(&mut agent, &trial_1());
        // Mid-evaluation: A and C accumulate, Q and h are not touched yet.
        assert_eq!(agent.return_sum(1, 0), a10_after_1);
        assert_eq!(agent.visit_count(1, 0), c10_after_1);
        assert_eq!(agent.q().values(), &[0.0; 6]);
        assert_eq!((agent.improvements(), agent.evaluation_trials()), (0, 1));
        feed(&mut agent, &trial_2());
        // N_MC = 2 trials: Q = A/C, greedy improvement, fresh A and C.
        assert_eq!(agent.q().get(1, 0), q10, "{visits:?}");
        assert_eq!(agent.q().get(0, 0), 2.0);
        assert_eq!(agent.q().get(0, 1), 4.0);
        assert_eq!(agent.q().get(1, 1), 0.0);
        // h(0) = argmax(2, 4) = 1, h(1) = argmax(Q(1,0) > 0, 0) = 0, h(2) = first of a tie = 0.
        assert_eq!(agent.policy(), &[1, 0, 0]);
        assert_eq!(agent.improvements(), 1);
        assert_eq!(agent.policy_history(), &[vec![1, 0, 0]]);
        assert_eq!((agent.return_sum(1, 0), agent.visit_count(1, 0)), (0.0, 0));
        assert_eq!(agent.evaluation_trials(), 0);
        // A second evaluation with trial 2 twice never visits (0,0): Alg. 4.1 sets its Q to 0
        // (A = C = 0); with keep_estimates it keeps 2.
        let mut keeping = McPolicyIteration {
            keep_estimates: true,
            ..settings.clone()
        }
        .agent(&mdp, 0)
        .unwrap();
        for trial in [trial_1(), trial_2()] {
            feed(&mut keeping, &trial);
        }
        for agent in [&mut agent, &mut keeping] {
            feed(agent, &trial_2());
            feed(agent, &trial_2());
            assert_eq!(agent.q().get(1, 0), 4.0); // (4 + 4)/2 with both visit rules
            assert_eq!(agent.q().get(0, 1), 4.0);
            assert_eq!(agent.improvements(), 2);
            assert_eq!(agent.trials(), 4);
        }
        assert_eq!(agent.q().get(0, 0), 0.0);
        assert_eq!(keeping.q().get(0, 0), 2.0);
    }
}

#[test]
fn exploring_starts_randomize_only_the_first_action() {
    let robot = cleaning_robot();
    let settings = McPolicyIteration {
        trials_per_evaluation: 1000, // no improvement during the test
        initial_policy: Some(vec![1; 6]),
        ..McPolicyIteration::default()
    };
    let mut agent = settings.agent(&robot, 11).unwrap();
    let mut first = [0usize; 2];
    for _ in 0..200 {
        first[agent.act(&2)] += 1;
        agent.observe(&Transition {
            state: 2,
            action: 1,
            reward: 0.0,
            next_state: 3,
            terminated: false,
            truncated: false,
        });
        // Later actions of the trial follow h ≡ +1.
        assert_eq!(agent.act(&3), 1);
        assert_eq!(agent.act(&1), 1);
        agent.observe(&Transition {
            state: 3,
            action: 1,
            reward: 0.0,
            next_state: 4,
            terminated: false,
            truncated: true,
        });
        agent.end_trial();
    }
    assert!(first[0] > 50 && first[1] > 50, "{first:?}");
    let without = McPolicyIteration {
        exploring_starts: false,
        ..settings
    };
    let mut agent = without.agent(&robot, 11).unwrap();
    assert!((0..50).all(|_| agent.act(&2) == 1));
}

fn robot_env(seed: u64) -> Environment<FiniteMdp> {
    let robot = cleaning_robot();
    let horizon = mc_horizon(&robot, 0.01).unwrap();
    Environment::new(robot, horizon, seed)
}

#[test]
fn horizon_of_the_cleaning_robot() {
    // K = ⌈log_0.5(0.01 · 0.5 / 5)⌉ = ⌈log_2 1000⌉ = 10.
    assert_eq!(mc_horizon(&cleaning_robot(), 0.01).unwrap(), 10);
    assert!(matches!(
        mc_horizon(&cleaning_robot(), 0.0),
        Err(Error::InvalidSetting { name, .. }) if name == "accuracy"
    ));
}

/// What 30 runs of MC policy iteration on the cleaning robot showed.
struct Measured {
    runs: usize,
    /// Runs whose final policy is h* on states 1–4.
    final_optimal: usize,
    /// Per run that found h*: the improvement index `k` of the first `h_k = h*`.
    first_found: Vec<usize>,
    /// Runs that found h* and left it at a later improvement.
    lost_after_found: usize,
}

/// MC policy iteration with exploring starts, N_MC = 10, 100 trials (10 improvements) from
/// h_0 ≡ −1, trials truncated at the MC horizon for ε_MC = 0.01 (K = 10), over 30 seeds.
fn measure_policy_iteration(visits: Visits) -> Measured {
    let robot = cleaning_robot();
    let settings = McPolicyIteration {
        trials_per_evaluation: 10,
        visits,
        exploring_starts: true,
        initial_policy: None, // h_0 ≡ −1
        keep_estimates: false,
    };
    let runs = 30;
    let mut measured = Measured {
        runs,
        final_optimal: 0,
        first_found: Vec::new(),
        lost_after_found: 0,
    };
    for run in 0..runs as u64 {
        let mut agent = settings.agent(&robot, derive_seed(2024, 2 * run)).unwrap();
        let mut env = robot_env(derive_seed(2024, 2 * run + 1));
        let trials = run_trials(&mut env, &mut agent, 100, &mut NoObserver, |_, _| {
            ControlFlow::Continue(())
        })
        .summaries;
        assert_eq!(trials.len(), 100);
        assert!(
            trials
                .iter()
                .all(|t| t.steps <= 10 && (t.terminated || t.truncated))
        );
        assert_eq!(agent.improvements(), 10);
        let history = agent.policy_history();
        assert_eq!(history.len(), 10);
        assert_eq!(history.last().unwrap().as_slice(), agent.policy());
        let optimal = |h: &Vec<usize>| h[1..5] == H_STAR;
        if let Some(i) = history.iter().position(optimal) {
            measured.first_found.push(i + 1); // history[i] is h_{i+1}
            if !history[i..].iter().all(optimal) {
                measured.lost_after_found += 1;
            }
        }
        if agent.policy()[1..5] == H_STAR {
            measured.final_optimal += 1;
        }
        // Every return lies between 0 (no reward) and 5 (the largest discounted return).
        for (i, &q) in agent.q().values().iter().enumerate() {
            assert!((0.0..=5.0).contains(&q), "run {run}: Q[{i}] = {q}");
        }
        // Terminal states are never visited: their Q stays 0.
        assert_eq!(agent.q().row(0), &[0.0, 0.0]);
        assert_eq!(agent.q().row(5), &[0.0, 0.0]);
    }
    measured
}

#[test]
fn policy_iteration_on_the_cleaning_robot() {
    for visits in [Visits::FirstVisit, Visits::EveryVisit] {
        let m = measure_policy_iteration(visits);
        let found = m.first_found.len();
        let mean = m.first_found.iter().sum::<usize>() as f64 / found.max(1) as f64;
        println!(
            "MC policy iteration ({visits:?}), cleaning robot, N_MC = 10, 100 trials, {} seeds: \
             h* at the end in {}/{} runs; h* found in {found}/{} runs, first at improvement \
             {mean:.2} on average (runs per improvement 1..10: {:?}); left h* again later in {} runs",
            m.runs,
            m.final_optimal,
            m.runs,
            m.runs,
            histogram(&m.first_found, 10),
            m.lost_after_found,
        );
        assert!(found > 0, "h* was never found in {} runs", m.runs);
    }
}

/// Counts of the values 1..=max.
fn histogram(values: &[usize], max: usize) -> Vec<usize> {
    (1..=max)
        .map(|k| values.iter().filter(|&&v| v == k).count())
        .collect()
}

#[test]
fn optimistic_mc_on_the_cleaning_robot() {
    let robot = cleaning_robot();
    let settings = OptimisticMc {
        exploration: Exploration::epsilon_greedy(Schedule::constant(0.2)),
        visits: Visits::FirstVisit,
        exploring_starts: false,
    };
    let seeds = 10;
    let mut optimal = 0;
    for seed in 0..seeds {
        let mut agent = settings.agent(&robot, derive_seed(7, 2 * seed)).unwrap();
        let mut env = robot_env(derive_seed(7, 2 * seed + 1));
        run_trials(&mut env, &mut agent, 500, &mut NoObserver, |_, _| {
            ControlFlow::Continue(())
        });
        assert_eq!(agent.trials(), 500);
        let h = agent.q().greedy_policy();
        if h[1..5] == H_STAR {
            optimal += 1;
        }
        for &q in agent.q().values() {
            assert!((0.0..=5.0).contains(&q));
        }
    }
    println!("optimistic MC, ε = 0.2, 500 trials: greedy policy is h* for {optimal}/{seeds} seeds");
    assert!(optimal >= 7, "h* for only {optimal} of {seeds} seeds");
}

fn setting_name<T: std::fmt::Debug>(result: rlcontrol::Result<T>) -> String {
    match result {
        Err(Error::InvalidSetting { name, .. }) => name,
        other => panic!("expected an invalid setting, got {other:?}"),
    }
}

#[test]
fn invalid_settings_are_rejected() {
    let robot = cleaning_robot();
    let zero = McPolicyIteration {
        trials_per_evaluation: 0,
        ..McPolicyIteration::default()
    };
    assert_eq!(setting_name(zero.agent(&robot, 0)), "trials_per_evaluation");
    let short = McPolicyIteration {
        initial_policy: Some(vec![0; 5]),
        ..McPolicyIteration::default()
    };
    let error = short.agent(&robot, 0).unwrap_err().to_string();
    assert!(
        error.contains("initial_policy") && error.contains("6 states"),
        "{error}"
    );
    let out_of_range = McPolicyIteration {
        initial_policy: Some(vec![0, 1, 2, 0, 0, 0]),
        ..McPolicyIteration::default()
    };
    let error = out_of_range.agent(&robot, 0).unwrap_err().to_string();
    assert!(
        error.contains("initial_policy") && error.contains("action 2 in state 2"),
        "{error}"
    );
    for epsilon in [-0.1, 1.5, f64::NAN] {
        let bad = OptimisticMc {
            exploration: Exploration::epsilon_greedy(Schedule::constant(epsilon)),
            visits: Visits::EveryVisit,
            exploring_starts: true,
        };
        assert!(setting_name(bad.agent(&robot, 0)).contains("epsilon"));
    }
    let valid = McPolicyIteration {
        initial_policy: Some(vec![1, 0, 1, 0, 1, 0]),
        ..McPolicyIteration::default()
    };
    assert_eq!(
        valid.agent(&robot, 0).unwrap().policy(),
        &[1, 0, 1, 0, 1, 0]
    );
}

#[test]
fn settings_read_from_json() {
    let settings: McPolicyIteration =
        serde_json::from_str(r#"{"trials_per_evaluation": 5, "visits": "every-visit"}"#).unwrap();
    assert_eq!(
        settings,
        McPolicyIteration {
            trials_per_evaluation: 5,
            visits: Visits::EveryVisit,
            ..McPolicyIteration::default()
        }
    );
    assert_eq!(
        serde_json::from_str::<McPolicyIteration>("{}").unwrap(),
        McPolicyIteration::default()
    );
    assert!(serde_json::from_str::<McPolicyIteration>(r#"{"trials": 5}"#).is_err());
    let optimistic: OptimisticMc = serde_json::from_str(
        r#"{"exploration": {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.2}}}"#,
    )
    .unwrap();
    assert_eq!(optimistic.visits, Visits::FirstVisit);
    assert!(!optimistic.exploring_starts);
    let json = serde_json::to_string(&McPolicyIteration::default()).unwrap();
    assert_eq!(
        json,
        r#"{"trials_per_evaluation":10,"visits":"first-visit","exploring_starts":true,"initial_policy":null,"keep_estimates":false}"#
    );
}

fn run_policy_iteration(seed: u64) -> (Vec<u64>, Vec<Vec<usize>>, Vec<TrialSummary>) {
    let robot = cleaning_robot();
    let mut agent = McPolicyIteration::default()
        .agent(&robot, derive_seed(seed, 0))
        .unwrap();
    let mut env = robot_env(derive_seed(seed, 1));
    let trials = run_trials(&mut env, &mut agent, 100, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    })
    .summaries;
    let bits = agent.q().values().iter().map(|v| v.to_bits()).collect();
    (bits, agent.policy_history().to_vec(), trials)
}

fn run_optimistic(seed: u64) -> (Vec<u64>, Vec<TrialSummary>) {
    let robot = cleaning_robot();
    let settings = OptimisticMc {
        exploration: Exploration::epsilon_greedy(Schedule::constant(0.2)),
        visits: Visits::EveryVisit,
        exploring_starts: true,
    };
    let mut agent = settings.agent(&robot, derive_seed(seed, 0)).unwrap();
    let mut env = robot_env(derive_seed(seed, 1));
    let trials = run_trials(&mut env, &mut agent, 100, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    })
    .summaries;
    (
        agent.q().values().iter().map(|v| v.to_bits()).collect(),
        trials,
    )
}

#[test]
fn runs_are_reproducible_from_their_seeds() {
    assert_eq!(run_policy_iteration(5), run_policy_iteration(5));
    assert_eq!(run_optimistic(5), run_optimistic(5));
    assert_ne!(run_policy_iteration(5).2, run_policy_iteration(6).2);
    assert_ne!(run_optimistic(5).1, run_optimistic(6).1);
}
