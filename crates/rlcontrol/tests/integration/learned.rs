//! The learned functions of `approx` (`FittedQ`, `LinearFunction`, `Policy`): serde round
//! trips are exact, batches equal one state at a time bit for bit and do not depend on the
//! number of threads, and `eval::rollout_policy` is the greedy trajectory of `eval`.

use rand::RngExt;
use rlcontrol::approx::nonparametric::{ExtraTrees, ExtraTreesSettings, Llr, LlrSettings};
use rlcontrol::approx::{
    ApproximatorSpec, FittedQ, FittedScratch, LinearFunction, LinearQ, Policy, PolicyScratch,
    QApproximator, QRegressor, RbfPolicy, SparseFeatures, StateActions,
};
use rlcontrol::eval::{
    greedy_trajectory, rollout, rollout_policy, rollout_policy_discrete, rollout_policy_on,
};
use rlcontrol::mdp::{ActionList, DiscreteActions, Embedded, ScalarInput, System, state_box};
use rlcontrol::random::seeded;
use rlcontrol::systems::{ContinuousSystem, DcMotor, RobotArm};

/// `n` states drawn uniformly in the box `[low, high]`, row-major.
fn states_in(low: &[f64], high: &[f64], n: usize, seed: u64) -> Vec<f64> {
    let mut rng = seeded(seed);
    (0..n)
        .flat_map(|_| {
            low.iter()
                .zip(high)
                .map(|(l, h)| l + (h - l) * rng.random::<f64>())
                .collect::<Vec<_>>()
        })
        .collect()
}

fn motor_box() -> (Vec<f64>, Vec<f64>) {
    state_box(&DcMotor::default()).unwrap()
}

/// Random parameters for a basis of `spec` over the motor's box.
fn linear(spec: ApproximatorSpec, actions: usize, seed: u64) -> FittedQ {
    let (low, high) = motor_box();
    let features = spec.build(&low, &high).unwrap();
    let mut q = LinearQ::zeros(features, actions);
    let mut rng = seeded(seed);
    q.theta
        .iter_mut()
        .for_each(|t| *t = rng.random::<f64>() - 0.5);
    FittedQ::Linear(q)
}

/// Samples on the motor's box with targets `sin(x₀) + u x₁ / 10`.
fn samples(n: usize, actions: usize) -> (StateActions, Vec<f64>) {
    let (low, high) = motor_box();
    let states = states_in(&low, &high, n, 7);
    let actions: Vec<usize> = (0..n).map(|i| i % actions).collect();
    let targets = states
        .chunks(2)
        .zip(&actions)
        .map(|(x, &u)| x[0].sin() + u as f64 * x[1] / 10.0)
        .collect();
    let inputs = StateActions {
        dimension: 2,
        states,
        actions,
    };
    (inputs, targets)
}

/// One Q-function of every kind the default build has.
fn every_kind() -> Vec<FittedQ> {
    let mut all = vec![
        linear(
            ApproximatorSpec::Triangular {
                centres: vec![5, 4],
            },
            3,
            1,
        ),
        linear(
            ApproximatorSpec::Rbf {
                centres: vec![4, 3],
                width_factor: 0.7,
            },
            3,
            2,
        ),
        linear(
            ApproximatorSpec::Tiles {
                tiles: vec![4, 4],
                tilings: 3,
            },
            3,
            3,
        ),
        linear(ApproximatorSpec::Polynomial { degree: 3 }, 3, 4),
        linear(ApproximatorSpec::Fourier { order: 2 }, 3, 5),
    ];
    let (inputs, targets) = samples(300, 3);
    let (low, high) = motor_box();
    let weights = low.iter().zip(&high).map(|(l, h)| 2.0 / (h - l)).collect();
    let mut llr = Llr::new(LlrSettings::new(6, weights, 3)).unwrap();
    llr.fit(&inputs, &targets).unwrap();
    all.push(FittedQ::Llr(llr));
    let settings = ExtraTreesSettings {
        trees: 4,
        ..ExtraTreesSettings::default()
    };
    let mut trees = ExtraTrees::new(settings, 2, 3).unwrap();
    trees.fit(&inputs, &targets).unwrap();
    all.push(FittedQ::Trees(trees));
    let policy = RbfPolicy::new(
        2,
        3,
        vec![-1.0, 0.0, 1.0, 5.0],
        vec![0.5, 4.0, 1.0, 9.0],
        vec![2, 0],
    )
    .unwrap();
    all.push(FittedQ::Policy(policy));
    all
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn every_q_function_round_trips_exactly() {
    let (low, high) = motor_box();
    let states = states_in(&low, &high, 50, 11);
    for q in every_kind() {
        let text = serde_json::to_string(&q).unwrap();
        let back: FittedQ = serde_json::from_str(&text).unwrap();
        assert_eq!(back, q, "{}", q.kind());
        assert_eq!(serde_json::to_string(&back).unwrap(), text, "{}", q.kind());
        assert_eq!(
            bits(&back.q_values_batch(&states).unwrap()),
            bits(&q.q_values_batch(&states).unwrap()),
            "{}",
            q.kind()
        );
        assert!(
            text.starts_with(&format!("{{\"kind\":\"{}\"", q.kind())),
            "{text:.40}"
        );
    }
}

#[test]
fn a_one_hot_q_function_round_trips() {
    let features = ApproximatorSpec::OneHot.build(&[0.0], &[4.0]).unwrap();
    let q = FittedQ::Linear(LinearQ {
        features,
        actions: 2,
        theta: (0..10).map(|i| i as f64 * 0.1).collect(),
    });
    let back: FittedQ = serde_json::from_str(&serde_json::to_string(&q).unwrap()).unwrap();
    assert_eq!(back, q);
}

#[test]
fn reading_checks_what_it_reads() {
    let q = linear(
        ApproximatorSpec::Triangular {
            centres: vec![3, 3],
        },
        2,
        1,
    );
    let mut value = serde_json::to_value(&q).unwrap();
    value["theta"].as_array_mut().unwrap().pop();
    let error = serde_json::from_value::<FittedQ>(value).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("17 parameters for 9 features × 2 actions")
    );
    let bad_centres = r#"{"kind":"linear","features":{"kind":"triangular","centres":[[1.0,0.0]]},"actions":1,"theta":[0.0,0.0]}"#;
    assert!(
        serde_json::from_str::<FittedQ>(bad_centres)
            .unwrap_err()
            .to_string()
            .contains("strictly increasing")
    );
    let rbf = r#"{"kind":"rbf-policy","dimension":1,"num_actions":2,"centres":[0.0],"widths":[-1.0],"actions":[0]}"#;
    assert!(serde_json::from_str::<FittedQ>(rbf).is_err());
    let q = linear(ApproximatorSpec::Polynomial { degree: 1 }, 3, 2);
    let two = ActionList::scalars(vec![-1.0, 1.0]);
    assert!(Policy::greedy(q.clone(), two).is_err());
    let three = ActionList::scalars(vec![-1.0, 0.0, 1.0]);
    let mut text = serde_json::to_value(Policy::greedy(q, three).unwrap()).unwrap();
    text["actions"] = serde_json::json!([1.0]);
    assert!(serde_json::from_value::<Policy>(text).is_err());
}

#[test]
fn batches_equal_one_state_at_a_time_bit_for_bit() {
    let (low, high) = motor_box();
    // More than PARALLEL_BATCH states, and not a multiple of the chunk.
    let states = states_in(&low, &high, 2600, 3);
    for q in every_kind() {
        let batch = q.q_values_batch(&states).unwrap();
        let m = q.num_actions();
        let mut scratch = FittedScratch::default();
        let mut row = vec![0.0; m];
        for (i, x) in states.chunks(2).enumerate() {
            q.q_values(x, &mut scratch, &mut row);
            assert_eq!(bits(&batch[i * m..(i + 1) * m]), bits(&row), "{}", q.kind());
        }
        let greedy = q.greedy_batch(&states).unwrap();
        let expected: Vec<usize> = batch
            .chunks(m)
            .map(rlcontrol::numeric::first_argmax)
            .collect();
        assert_eq!(greedy, expected, "{}", q.kind());
    }
}

#[test]
fn batches_do_not_depend_on_the_number_of_threads() {
    let (low, high) = motor_box();
    let states = states_in(&low, &high, 5000, 5);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    let actions = ActionList::scalars(vec![-10.0, 0.0, 10.0]);
    for q in every_kind() {
        let a = one.install(|| q.q_values_batch(&states).unwrap());
        let b = two.install(|| q.q_values_batch(&states).unwrap());
        assert_eq!(bits(&a), bits(&b), "{}", q.kind());
        let policy = Policy::greedy(q, actions.clone()).unwrap();
        let a = one.install(|| policy.actions_batch(&states).unwrap());
        let b = two.install(|| policy.actions_batch(&states).unwrap());
        assert_eq!(bits(&a), bits(&b));
    }
    let actor = motor_actor();
    let a = one.install(|| actor.actions_batch(&states).unwrap());
    let b = two.install(|| actor.actions_batch(&states).unwrap());
    assert_eq!(bits(&a), bits(&b));
}

/// An actor over the motor's RBFs, saturated to ±10 V.
fn motor_actor() -> Policy {
    let (low, high) = motor_box();
    let features = ApproximatorSpec::Rbf {
        centres: vec![5, 5],
        width_factor: 1.0,
    }
    .build(&low, &high)
    .unwrap();
    let mut rng = seeded(9);
    let theta = (0..25)
        .map(|_| 40.0 * (rng.random::<f64>() - 0.5))
        .collect();
    Policy::actor(LinearFunction::new(features, theta).unwrap(), -10.0, 10.0).unwrap()
}

#[test]
fn policies_round_trip_and_act_as_their_batches() {
    let (low, high) = motor_box();
    let states = states_in(&low, &high, 100, 13);
    let actions = ActionList::scalars(vec![-10.0, 0.0, 10.0]);
    let mut policies: Vec<Policy> = every_kind()
        .into_iter()
        .map(|q| Policy::greedy(q, actions.clone()).unwrap())
        .collect();
    policies.push(motor_actor());
    for policy in &policies {
        let text = serde_json::to_string(policy).unwrap();
        let back: Policy = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, policy);
        let batch = policy.actions_batch(&states).unwrap();
        let mut scratch = PolicyScratch::default();
        let mut u = [0.0];
        for (x, &b) in states.chunks(2).zip(&batch) {
            policy.action_into(x, &mut scratch, &mut u);
            assert_eq!(u[0].to_bits(), b.to_bits());
            assert_eq!(policy.action(x), [b]);
        }
        assert_eq!(policy.inputs(), 1);
        assert_eq!(policy.dimension(), 2);
    }
    let actor = motor_actor();
    assert!(actor.indices_batch(&states).is_err());
    assert!(batch_error(&actor).contains("not whole states of dimension 2"));
    // The critic alone: values and the round trip.
    let (critic, _, _) = actor.actor_parts().unwrap();
    let mut scratch = SparseFeatures::default();
    let values = critic.values_batch(&states).unwrap();
    for (x, v) in states.chunks(2).zip(&values) {
        assert_eq!(critic.value(x, &mut scratch).to_bits(), v.to_bits());
    }
    let text = serde_json::to_string(critic).unwrap();
    assert_eq!(
        &serde_json::from_str::<LinearFunction>(&text).unwrap(),
        critic
    );
}

fn batch_error(policy: &Policy) -> String {
    policy
        .actions_batch(&[0.0, 1.0, 2.0])
        .unwrap_err()
        .to_string()
}

#[test]
fn a_greedy_rollout_is_the_greedy_trajectory_of_eval() {
    let motor = DcMotor::default();
    let values = ActionList::scalars(vec![-10.0, 0.0, 10.0]);
    for q in every_kind() {
        let policy = Policy::greedy(q.clone(), values.clone()).unwrap();
        let x0 = [-1.5, 2.0];
        let t =
            rollout_policy(&ContinuousSystem::DcMotor(motor.clone()), &policy, &x0, 60).unwrap();
        let discrete = DiscreteActions::from_list(motor.clone(), &values).unwrap();
        let expected = greedy_trajectory(&discrete, &q, x0, 60);
        assert_eq!(t.states.len(), expected.states.len());
        for (a, b) in t.states.iter().zip(&expected.states) {
            assert_eq!(bits(a), bits(b));
        }
        let applied: Vec<Vec<f64>> = expected
            .actions
            .iter()
            .map(|&u| values.get(u).to_vec())
            .collect();
        assert_eq!(t.actions, applied);
        assert_eq!(bits(&t.rewards), bits(&expected.rewards));
        assert_eq!(t.terminated, expected.terminated);
        assert_eq!(
            t.discounted_return(motor.gamma()).to_bits(),
            rlcontrol::eval::greedy_return(&discrete, &q, x0, 60).to_bits()
        );
    }
}

#[test]
fn an_actor_rollout_is_the_rollout_of_its_saturated_output() {
    let motor = DcMotor::default();
    let actor = motor_actor();
    let x0 = motor.test_state();
    let t = rollout_policy_on(&motor, &actor, &x0, 80).unwrap();
    let (f, low, high) = actor.actor_parts().unwrap();
    let mut scratch = SparseFeatures::default();
    let expected = rollout(
        &ScalarInput::new(motor.clone()).unwrap(),
        |x: &[f64; 2]| f.value(x, &mut scratch).clamp(low, high),
        x0,
        80,
        &mut seeded(0),
    );
    let states: Vec<Vec<f64>> = expected.states.iter().map(|x| x.to_vec()).collect();
    assert_eq!(t.states, states);
    let actions: Vec<Vec<f64>> = expected.actions.iter().map(|&u| vec![u]).collect();
    assert_eq!(t.actions, actions);
    assert_eq!(bits(&t.rewards), bits(&expected.rewards));
    // An actor has one input: the arm's two torques are refused.
    let arm = ContinuousSystem::RobotArm(RobotArm::default());
    let x0 = arm.test_state();
    assert!(rollout_policy(&arm, &actor, &x0, 3).is_err());
}

#[test]
fn a_greedy_rollout_applies_torque_pairs_on_the_arm() {
    let arm = RobotArm::default();
    let (low, high) = state_box(&arm).unwrap();
    let features = ApproximatorSpec::Polynomial { degree: 1 }
        .build(&low, &high)
        .unwrap();
    let q = LinearQ {
        theta: (0..features_len(&low) * 4)
            .map(|i| (i % 7) as f64)
            .collect(),
        features,
        actions: 4,
    };
    let values = ActionList::vectors(&[
        vec![-1.0, -1.0],
        vec![-1.0, 1.0],
        vec![1.0, -1.0],
        vec![1.0, 1.0],
    ])
    .unwrap();
    let policy = Policy::greedy(FittedQ::Linear(q.clone()), values.clone()).unwrap();
    let x0 = arm.test_state();
    let t = rollout_policy(&ContinuousSystem::RobotArm(arm.clone()), &policy, &x0, 5).unwrap();
    let discrete = DiscreteActions::from_list(arm, &values).unwrap();
    let expected = greedy_trajectory(&discrete, &q, x0, 5);
    assert_eq!(t.actions.len(), 5);
    for (a, &u) in t.actions.iter().zip(&expected.actions) {
        assert_eq!(a.as_slice(), values.get(u));
    }
    assert_eq!(policy.inputs(), 2);
}

fn features_len(low: &[f64]) -> usize {
    low.len() + 1
}

#[test]
fn a_start_outside_the_box_is_refused_by_name() {
    let motor = ContinuousSystem::DcMotor(DcMotor::default());
    let actor = motor_actor();
    let error = rollout_policy(&motor, &actor, &[0.0, 1000.0], 5).unwrap_err();
    assert!(
        matches!(error, rlcontrol::Error::OutsideStateBox { .. }),
        "{error:?}"
    );
    let text = error.to_string();
    assert!(
        text.starts_with("the state [0.0, 1000.0] is outside the state box ["),
        "{text}"
    );
    assert!(!text.contains('\n'));
    assert!(rollout_policy(&motor, &actor, &[f64::NAN, 0.0], 5).is_err());
    assert!(rollout_policy(&motor, &actor, &[0.0], 5).is_err());
}

#[test]
fn a_greedy_rollout_on_a_finite_mdp_uses_its_actions() {
    let robot = Embedded(rlcontrol::systems::cleaning_robot());
    let features = ApproximatorSpec::OneHot.build(&[0.0], &[5.0]).unwrap();
    // Right (action 1) everywhere.
    let theta = (0..12).map(|i| if i >= 6 { 1.0 } else { 0.0 }).collect();
    let q = LinearQ {
        features,
        actions: 2,
        theta,
    };
    let values = ActionList::scalars(vec![0.0, 1.0]);
    let policy = Policy::greedy(FittedQ::Linear(q.clone()), values).unwrap();
    let t = rollout_policy_discrete(&robot, &policy, &[2.0], 10).unwrap();
    let expected = greedy_trajectory(&robot, &q, [2.0], 10);
    let states: Vec<Vec<f64>> = expected.states.iter().map(|x| x.to_vec()).collect();
    assert_eq!(t.states, states);
    assert_eq!(t.actions, vec![vec![1.0]; expected.actions.len()]);
    assert!(rollout_policy_discrete(&robot, &policy, &[9.0], 10).is_err());
    assert!(rollout_policy_discrete(&robot, &motor_actor(), &[2.0], 10).is_err());
}

#[cfg(feature = "neural")]
#[test]
fn a_network_round_trips_with_its_weights() {
    use rlcontrol::approx::nonparametric::{NeuralQ, NeuralSettings};
    let (low, high) = motor_box();
    let q = FittedQ::Neural(NeuralQ::new(NeuralSettings::default(), &low, &high, 3).unwrap());
    let text = serde_json::to_string(&q).unwrap();
    let back: FittedQ = serde_json::from_str(&text).unwrap();
    assert_eq!(back, q);
    let states = states_in(&low, &high, 40, 1);
    assert_eq!(
        bits(&back.q_values_batch(&states).unwrap()),
        bits(&q.q_values_batch(&states).unwrap())
    );
}
