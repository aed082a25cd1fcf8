//! The two-link robot arm, a system with two inputs, through the catalog and the experiment
//! layer: its actions are torque pairs in files, a fit of a file equals the same fit made with
//! the library's types, and the methods that act with one real number say they cannot.

use std::f64::consts::PI;

use rlcontrol::approx::basis::TriangularGrid;
use rlcontrol::eval::greedy_return;
use rlcontrol::experiment::{Experiment, ExperimentResult};
use rlcontrol::mdp::{ActionList, DiscreteActions, System, state_box};
use rlcontrol::observe::NoObserver;
use rlcontrol::offline::{FuzzyQIteration, ModelBased};
use rlcontrol::solver::Solver;
use rlcontrol::systems::{BuiltSystem, ContinuousSystem, RobotArm, build_system};

/// The 9 torque pairs of the arm's preset, as an experiment file writes them.
const PAIRS: &str = "[[-1.5, -1], [-1.5, 0], [-1.5, 1], [0, -1], [0, 0], [0, 1], [1.5, -1], \
                     [1.5, 0], [1.5, 1]]";

fn pairs() -> Vec<[f64; 2]> {
    [-1.5, 0.0, 1.5]
        .iter()
        .flat_map(|&a| [-1.0, 0.0, 1.0].map(|b| [a, b]))
        .collect()
}

#[test]
fn the_catalog_builds_the_arm_with_its_parameters_and_preset() {
    let BuiltSystem::Continuous(ContinuousSystem::RobotArm(arm)) =
        build_system("robot-arm:gravity=9.81,substeps=10,gamma=0.9").unwrap()
    else {
        panic!("not the arm");
    };
    assert_eq!((arm.gravity, arm.substeps, arm.gamma), (9.81, 10, 0.9));
    for bad in [
        "robot-arm:gravity=-1",
        "robot-arm:substeps=0",
        "robot-arm:gamma=1",
    ] {
        let message = build_system(bad).unwrap_err().to_string();
        assert!(
            message.contains("robot-arm") || message.contains("gamma"),
            "{bad}: {message}"
        );
    }
    let system = ContinuousSystem::RobotArm(RobotArm::default());
    assert_eq!((system.dimension(), system.action_dimension()), (4, 2));
    let preset = system.preset();
    assert_eq!(preset.actions, ActionList::of(&pairs()));
    assert_eq!(preset.evaluation_states.len(), 49);
    assert_eq!(system.test_state(), [-PI, 0.0, -PI, 0.0]);
    let motor = build_system("dc-motor")
        .unwrap()
        .into_continuous("test")
        .unwrap();
    assert_eq!(motor.action_dimension(), 1);
}

#[test]
fn discrete_torque_pairs_are_checked_against_the_torque_box() {
    let twice = DiscreteActions::new(RobotArm::default(), vec![[0.0, 1.0], [0.0, 1.0]]);
    let message = twice.unwrap_err().to_string();
    assert!(message.contains("(0, 1) is given twice"), "{message}");
    let nan = DiscreteActions::new(RobotArm::default(), vec![[f64::NAN, 0.0]]);
    assert!(nan.unwrap_err().to_string().contains("not a finite value"));
    // A front end's list of scalars does not fit a system with two inputs.
    let scalars = DiscreteActions::from_list(RobotArm::default(), &vec![1.0, -1.0].into());
    let message = scalars.unwrap_err().to_string();
    assert!(message.contains("actions of 2 coordinates"), "{message}");
    let arm = DiscreteActions::from_list(RobotArm::default(), &ActionList::of(&pairs())).unwrap();
    assert_eq!(arm.actions(), pairs());
    assert_eq!(arm.action_list(), ActionList::of(&pairs()));
}

#[test]
fn a_fit_file_on_the_arm_equals_the_library_fit_and_beats_doing_nothing() {
    let text = format!(
        r#"
        system = "robot-arm"
        actions = {PAIRS}
        evaluation_steps = 300
        [algorithm]
        kind = "fuzzy-q-iteration"
        tolerance = 1e-6
        [approximator]
        kind = "triangular"
        centres = [5, 5, 5, 5]
    "#
    );
    let ExperimentResult::Fit(result) = Experiment::from_toml(&text)
        .unwrap()
        .run(&mut NoObserver)
        .unwrap()
    else {
        panic!("not a fit");
    };
    // The same fit with the library's types.
    let arm = DiscreteActions::new(RobotArm::default(), pairs()).unwrap();
    let (low, high) = state_box(&arm).unwrap();
    let fuzzy = FuzzyQIteration::default()
        .solve(&ModelBased {
            system: &arm,
            basis: TriangularGrid::uniform(&low, &high, &[5, 5, 5, 5]).unwrap(),
        })
        .unwrap();
    let x0 = arm.test_state();
    let direct = greedy_return(&arm, &fuzzy.q, x0, 300);
    assert_eq!(result.return_from_x0.to_bits(), direct.to_bits());
    assert_eq!(result.iterations, fuzzy.iterations);
    // Held at rest at (−π, −π) the arm earns −2π² per step; the fuzzy policy does better.
    let gamma: f64 = 0.98;
    let nothing = -2.0 * PI * PI * (1.0 - gamma.powi(300)) / (1.0 - gamma);
    assert!(
        result.return_from_x0 > 0.5 * nothing,
        "{} vs {nothing}",
        result.return_from_x0
    );
    // The test trajectory records both torques of every step, each pair one of the list.
    let record = &result.test_trajectory;
    assert_eq!((record.dimension, record.action_dimension), (4, 2));
    assert_eq!(record.actions.len(), 2 * record.rewards.len());
    for pair in record.actions.chunks(2) {
        assert!(pairs().iter().any(|p| p[..] == *pair), "{pair:?}");
    }
    assert_eq!(record.action_coordinate(1).len(), record.rewards.len());
}

#[test]
fn online_learning_runs_on_the_arm_and_actor_critic_says_it_needs_one_input() {
    let online = |algorithm: &str| {
        Experiment::from_toml(&format!(
            r#"
            runs = 2
            system = "robot-arm"
            actions = {PAIRS}
            trials = 3
            max_steps = 40
            evaluation_steps = 40
            reference = {{ kind = "return", value = -100.0 }}
            [algorithm]
            {algorithm}
            [approximator]
            kind = "rbf"
            centres = [3, 3, 3, 3]
        "#
        ))
        .unwrap()
        .run(&mut NoObserver)
    };
    let ExperimentResult::Control(result) = online("kind = \"approx-q-learning\"").unwrap() else {
        panic!("not an online experiment");
    };
    assert_eq!(result.runs.len(), 2);
    for run in &result.runs {
        assert_eq!(run.trajectory.action_dimension, 2);
        // The final rollout is as long as the arm's task criterion needs (100 steps, 5 s),
        // beyond the 40 evaluation steps of the returns.
        assert_eq!(run.trajectory.actions.len(), 2 * 100);
        assert_eq!(run.final_return, *run.greedy_return.last().unwrap());
    }
    let message = online("kind = \"actor-critic\"\naction_low = -1.5\naction_high = 1.5")
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("one input; this system has 2"),
        "{message}"
    );
    // Scalar actions in a file for the arm: the error names both counts.
    let scalars = Experiment::from_toml(
        r#"
        system = "robot-arm"
        actions = [-1, 1]
        [algorithm]
        kind = "fuzzy-q-iteration"
        [approximator]
        kind = "triangular"
        centres = [3, 3, 3, 3]
    "#,
    )
    .unwrap()
    .run(&mut NoObserver)
    .unwrap_err()
    .to_string();
    assert!(scalars.contains("actions of 2 coordinates"), "{scalars}");
}
