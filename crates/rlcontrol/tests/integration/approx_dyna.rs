//! Approximate Dyna-Q with a learned model against what it reduces to: with `N = 0` it is
//! approximate Q-learning bit for bit; the `linear` model recovers the DC motor's `A` and `B`
//! from unsaturated transitions; the `llr` model with K = 1 returns a stored sample's outcome
//! at its state; same seed, same bits; predictions allocate nothing; bad settings are refused.

use std::ops::ControlFlow;

use rand::RngExt;
use rlcontrol::approx::LinearQ;
use rlcontrol::approx::basis::TriangularGrid;
use rlcontrol::experiment::{ControlResult, Learned};
use rlcontrol::learning::run_trials;
use rlcontrol::mdp::{DiscreteActions, Environment, System, state_box};
use rlcontrol::observe::NoObserver;
use rlcontrol::random::seeded;
use rlcontrol::systems::DcMotor;
use rlcontrol::td::{
    ApproxDyna, ExperienceReplay, LearnedModel, PlanningActions, Prediction, QLearning,
    ReplayOrder, TransitionModel,
};
use rlcontrol::validate::Settings;

use crate::support::allocations;

const ACTIONS: [f64; 5] = [-10.0, -5.0, 0.0, 5.0, 10.0];

/// The DC motor with five actions, its state box and a 7 × 7 triangular basis.
fn motor() -> (
    DiscreteActions<DcMotor>,
    Vec<f64>,
    Vec<f64>,
    LinearQ<TriangularGrid>,
) {
    let system = DiscreteActions::new(DcMotor::default(), ACTIONS.to_vec()).unwrap();
    let (low, high) = state_box(&system).unwrap();
    let grid = TriangularGrid::uniform(&low, &high, &[7, 7]).unwrap();
    let q = LinearQ::zeros(grid, ACTIONS.len());
    (system, low, high, q)
}

fn settings(planning_steps: usize, model: LearnedModel) -> ApproxDyna {
    ApproxDyna {
        planning_steps,
        model,
        ..ApproxDyna::default()
    }
}

/// θ after `trials` trials of 100 steps of approximate Dyna on the DC motor.
fn dyna_theta(settings: &ApproxDyna, trials: usize, seed: u64) -> Vec<f64> {
    let (system, low, high, q) = motor();
    let gamma = system.gamma();
    let mut agent = settings.agent_with(q, gamma, &low, &high, seed).unwrap();
    let mut env = Environment::new(system, 100, seed + 1);
    run_trials(&mut env, &mut agent, trials, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    agent.q().theta.clone()
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn no_planning_is_approximate_q_learning_bit_for_bit() {
    let (system, _, _, q) = motor();
    let gamma = system.gamma();
    let mut agent = QLearning::default().agent_with(q, gamma, 7).unwrap();
    let mut env = Environment::new(system, 100, 8);
    run_trials(&mut env, &mut agent, 30, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    let q_learning = agent.q().theta.clone();
    assert!(q_learning.iter().any(|&v| v != 0.0));
    for model in [LearnedModel::Llr, LearnedModel::Linear] {
        assert_eq!(
            bits(&dyna_theta(&settings(0, model), 30, 7)),
            bits(&q_learning),
            "{model:?}"
        );
    }
    // Planning changes what is learned.
    assert_ne!(
        bits(&dyna_theta(&settings(5, LearnedModel::Llr), 30, 7)),
        bits(&q_learning)
    );
}

fn experiment(algorithm: &str) -> ControlResult {
    crate::support::online_dc_motor(algorithm, 10)
}

fn learned_theta(result: &ControlResult, run: usize) -> Vec<u64> {
    match &result.runs[run].learned {
        Some(Learned::Q(q)) => bits(&q.theta),
        _ => panic!("no learned Q-function"),
    }
}

#[test]
fn experiments_with_no_planning_are_approximate_q_learning_and_repeat_bit_for_bit() {
    let q_learning = experiment("kind = \"approx-q-learning\"");
    let zero = experiment("kind = \"approx-dyna\"\nplanning_steps = 0");
    for run in 0..2 {
        assert_eq!(learned_theta(&q_learning, run), learned_theta(&zero, run));
        assert_eq!(
            bits(&q_learning.runs[run].greedy_return),
            bits(&zero.runs[run].greedy_return)
        );
    }
    for model in ["llr", "linear"] {
        let algorithm = format!(
            "kind = \"approx-dyna\"\nplanning_steps = 3\nmodel = \"{model}\"\nneighbours = 4"
        );
        let (first, second) = (experiment(&algorithm), experiment(&algorithm));
        for run in 0..2 {
            assert_eq!(learned_theta(&first, run), learned_theta(&second, run));
        }
        assert_ne!(learned_theta(&first, 0), learned_theta(&zero, 0));
    }
}

#[test]
fn the_linear_model_recovers_the_motor_dynamics() {
    let (system, low, high, _) = motor();
    let motor = DcMotor::default();
    let mut model =
        TransitionModel::new(LearnedModel::Linear, 1, &low, &high, ACTIONS.len()).unwrap();
    let mut rng = seeded(3);
    // Unsaturated: |α| ≤ π/2, |α̇| ≤ 8π keep A x + B u inside the box for |u| ≤ 10.
    for _ in 0..500 {
        let x = [
            (rng.random::<f64>() - 0.5) * std::f64::consts::PI,
            (rng.random::<f64>() - 0.5) * 16.0 * std::f64::consts::PI,
        ];
        let u = rng.random_range(0..ACTIONS.len());
        let step = system.step(&x, &u, &mut rng);
        model.record(&x, u, &step.next_state, step.reward, step.terminated);
    }
    let mut next = [0.0; 2];
    let mut largest: f64 = 0.0;
    for _ in 0..50 {
        let x = [
            (rng.random::<f64>() - 0.5) * 2.0,
            (rng.random::<f64>() - 0.5) * 20.0,
        ];
        for (u, &voltage) in ACTIONS.iter().enumerate() {
            let (_, terminated, how) = model.predict(&x, u, &mut next).unwrap();
            assert_eq!(how, Prediction::Affine);
            assert!(!terminated);
            for (d, predicted) in next.iter().enumerate() {
                let exact = motor.a[d][0] * x[0] + motor.a[d][1] * x[1] + motor.b[d] * voltage;
                let error = (predicted - exact).abs() / (1.0 + exact.abs());
                assert!(
                    error < 1e-9,
                    "x = {x:?}, u = {voltage}: {predicted} vs {exact}"
                );
                largest = largest.max(error);
            }
        }
    }
    eprintln!("largest relative error of the linear model: {largest:.2e}");
    // Before D + 1 samples of an action, the model predicts their mean.
    let mut fresh = TransitionModel::new(LearnedModel::Linear, 1, &low, &high, 2).unwrap();
    assert!(fresh.predict(&[0.0, 0.0], 0, &mut next).is_none());
    fresh.record(&[0.1, 0.2], 0, &[0.3, 0.4], -1.0, false);
    fresh.record(&[0.5, 0.6], 0, &[0.7, 0.8], -3.0, false);
    let (reward, _, how) = fresh.predict(&[2.0, 2.0], 0, &mut next).unwrap();
    assert_eq!(how, Prediction::Mean);
    assert!((next[0] - 0.5).abs() < 1e-15 && (next[1] - 0.6).abs() < 1e-15);
    assert!((reward + 2.0).abs() < 1e-15);
}

#[test]
fn llr_with_one_neighbour_returns_the_stored_sample_at_its_state() {
    let (system, low, high, _) = motor();
    let mut model = TransitionModel::new(LearnedModel::Llr, 1, &low, &high, ACTIONS.len()).unwrap();
    let mut rng = seeded(5);
    let mut samples = Vec::new();
    for _ in 0..400 {
        let x = system.initial_state(&mut rng);
        let u = rng.random_range(0..ACTIONS.len());
        let step = system.step(&x, &u, &mut rng);
        // Alternate the flag, so that the prediction must take the sample's own.
        let terminated = samples.len() % 3 == 0;
        model.record(&x, u, &step.next_state, step.reward, terminated);
        samples.push((x, u, step.next_state, step.reward, terminated));
    }
    assert_eq!(model.len(), 400);
    // The k-d trees hold the samples of the last rebuild: they are rebuilt when the memory has
    // grown by a quarter (at least one sample) since the last.
    let mut fitted = 0;
    for n in 1..=400 {
        if n - fitted >= (fitted / 4).max(1) {
            fitted = n;
        }
    }
    assert!(fitted > 300);
    let mut next = [0.0; 2];
    let mut checked = 0;
    for (i, (x, u, expected_next, reward, terminated)) in samples.iter().enumerate().take(fitted) {
        assert_eq!(model.state(i), x);
        assert_eq!(model.action(i), *u);
        let (predicted_reward, predicted_terminal, how) = model.predict(x, *u, &mut next).unwrap();
        assert_eq!(how, Prediction::Mean);
        assert_eq!(bits(&next), bits(expected_next));
        assert_eq!(predicted_reward.to_bits(), reward.to_bits());
        assert_eq!(predicted_terminal, *terminated);
        checked += 1;
    }
    assert_eq!(checked, fitted);
}

#[test]
fn llr_with_one_neighbour_and_taken_actions_is_random_replay_while_the_trees_hold_all() {
    // The trees are rebuilt at every sample up to 8 samples (a quarter of the last build is at
    // most one sample): over 8 real steps every stored state is in the trees, its K = 1
    // prediction is the stored sample itself, and the simulated updates are experience replay
    // of N samples drawn uniformly, with the same draws of the same generator.
    let (system, low, high, q) = motor();
    let gamma = system.gamma();
    let dyna = ApproxDyna {
        planning_steps: 7,
        neighbours: 1,
        planning_actions: PlanningActions::Taken,
        ..ApproxDyna::default()
    };
    let replay = ExperienceReplay {
        replays: 7,
        order: ReplayOrder::Random,
        ..ExperienceReplay::default()
    };
    let mut dyna_agent = dyna.agent_with(q.clone(), gamma, &low, &high, 11).unwrap();
    let mut replay_agent = replay.agent_with(q, gamma, 11).unwrap();
    let mut dyna_env = Environment::new(system.clone(), 8, 12);
    let mut replay_env = Environment::new(system, 8, 12);
    run_trials(
        &mut dyna_env,
        &mut dyna_agent,
        1,
        &mut NoObserver,
        |_, _| ControlFlow::Continue(()),
    );
    run_trials(
        &mut replay_env,
        &mut replay_agent,
        1,
        &mut NoObserver,
        |_, _| ControlFlow::Continue(()),
    );
    assert_eq!(dyna_agent.model().len(), 8);
    assert_eq!(dyna_agent.simulated_updates(), 56);
    assert!(dyna_agent.q().theta.iter().any(|&v| v != 0.0));
    assert_eq!(bits(&dyna_agent.q().theta), bits(&replay_agent.q().theta));
}

#[test]
fn llr_predictions_allocate_nothing_and_stay_in_the_box() {
    let (system, low, high, _) = motor();
    let mut model = TransitionModel::new(LearnedModel::Llr, 5, &low, &high, ACTIONS.len()).unwrap();
    let mut linear =
        TransitionModel::new(LearnedModel::Linear, 5, &low, &high, ACTIONS.len()).unwrap();
    let mut rng = seeded(9);
    for _ in 0..2000 {
        let x = system.initial_state(&mut rng);
        let u = rng.random_range(0..ACTIONS.len());
        let step = system.step(&x, &u, &mut rng);
        model.record(&x, u, &step.next_state, step.reward, step.terminated);
        linear.record(&x, u, &step.next_state, step.reward, step.terminated);
    }
    let queries: Vec<[f64; 2]> = (0..200).map(|_| system.initial_state(&mut rng)).collect();
    let mut next = [0.0; 2];
    // Warm the buffers up.
    model.predict(&queries[0], 0, &mut next).unwrap();
    linear.predict(&queries[0], 0, &mut next).unwrap();
    let before = allocations();
    let mut affine = 0;
    for x in &queries {
        for u in 0..ACTIONS.len() {
            for m in [&mut model, &mut linear] {
                let (_, _, how) = m.predict(x, u, &mut next).unwrap();
                affine += usize::from(how == Prediction::Affine);
                for d in 0..2 {
                    assert!(low[d] <= next[d] && next[d] <= high[d]);
                }
            }
        }
    }
    assert_eq!(allocations(), before);
    assert!(affine > 1500, "{affine}");
}

#[test]
fn bad_settings_are_refused() {
    let (_, low, high, q) = motor();
    let error = ApproxDyna {
        neighbours: 0,
        ..ApproxDyna::default()
    }
    .check()
    .unwrap_err();
    assert!(error.to_string().contains("neighbours"), "{error}");
    let error = ApproxDyna::default()
        .agent_with(q, 0.95, &low, &low, 1)
        .unwrap_err();
    assert!(error.to_string().contains("state box"), "{error}");
    let _ = high;
    let parsed: Result<ApproxDyna, _> = toml::from_str("planning_step = 3");
    assert!(parsed.is_err());
    let parsed: ApproxDyna =
        toml::from_str("planning_steps = 3\nmodel = \"linear\"\nplanning_actions = \"taken\"")
            .unwrap();
    assert_eq!(parsed.planning_steps, 3);
    assert_eq!(parsed.model, LearnedModel::Linear);
    assert_eq!(parsed.planning_actions, PlanningActions::Taken);
}
