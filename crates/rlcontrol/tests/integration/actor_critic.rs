//! Actor-critic (Alg. 9.3, SPEC §9): one update by hand (also saturated), no change without
//! learning rates, terminated vs truncated, setting validation, reproducibility, and learning
//! on the DC motor.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use rlcontrol::Error;
use rlcontrol::approx::basis::RbfGrid;
use rlcontrol::approx::{Features, SparseFeatures};
use rlcontrol::eval::rollout;
use rlcontrol::explore::{Counter, Schedule};
use rlcontrol::learning::{Agent, run_trials};
use rlcontrol::mdp::{Environment, System, Transition};
use rlcontrol::observe::NoObserver;
use rlcontrol::online::actor_critic::{ActorCritic, ActorCriticAgent};
use rlcontrol::random::seeded;
use rlcontrol::systems::{DcMotor, Pendulum};

/// Two basis functions of a scalar state: `φ(x) = [1, x]`.
#[derive(Debug, Clone)]
struct OneAndX;

impl Features for OneAndX {
    fn len(&self) -> usize {
        2
    }

    fn dimension(&self) -> usize {
        1
    }

    fn eval(&self, x: &[f64], out: &mut SparseFeatures) {
        out.clear();
        out.push(0, 1.0);
        out.push(1, x[0]);
    }
}

const GAMMA: f64 = 0.9;

/// `α_A = 0.1`, `α_C = 0.5`, `σ = 0`, `u ∈ [−1, 1]`, the given `ϑ_0` and `θ_0`.
fn hand_settings(actor: [f64; 2], critic: [f64; 2]) -> ActorCritic {
    ActorCritic {
        alpha_actor: Schedule::constant(0.1),
        alpha_critic: Schedule::constant(0.5),
        sigma: Schedule::constant(0.0),
        action_low: -1.0,
        action_high: 1.0,
        clip_actor_output: false,
        initial_actor: Some(actor.to_vec()),
        initial_critic: Some(critic.to_vec()),
        lambda: None,
    }
}

fn hand_agent(actor: [f64; 2], critic: [f64; 2]) -> ActorCriticAgent<OneAndX, OneAndX> {
    hand_settings(actor, critic)
        .agent(OneAndX, OneAndX, GAMMA, 1)
        .unwrap()
}

fn transition(x: f64, u: f64, r: f64, next: f64) -> Transition<[f64; 1], f64> {
    Transition {
        state: [x],
        action: u,
        reward: r,
        next_state: [next],
        terminated: false,
        truncated: false,
    }
}

fn assert_close(computed: &[f64], expected: &[f64]) {
    assert_eq!(computed.len(), expected.len());
    for (c, e) in computed.iter().zip(expected) {
        assert!((c - e).abs() < 1e-12, "{computed:?} != {expected:?}");
    }
}

#[test]
fn one_update_matches_a_hand_computation() {
    // ϑ = [0.5, −1], θ = [2, 1], x = 0.3: ĥ(x) = 0.5 − 0.3 = 0.2, V̂(x) = 2.3.
    let mut agent = hand_agent([0.5, -1.0], [2.0, 1.0]);
    let u = agent.act(&[0.3]);
    assert!((u - 0.2).abs() < 1e-12, "σ = 0 applies ĥ(x): {u}");
    assert_eq!(agent.policy_action(&[0.3]), u);
    assert!((agent.value(&[0.3]) - 2.3).abs() < 1e-12);

    // The greedy action itself: u − ĥ(x) = 0, so only the critic learns.
    // x' = −0.2: V̂(x') = 1.8; δ = −1 + 0.9 · 1.8 − 2.3 = −1.68.
    // θ = [2, 1] + 0.5 · (−1.68) · [1, 0.3] = [1.16, 0.748].
    agent.observe(&transition(0.3, u, -1.0, -0.2));
    assert!((agent.last_td_error().unwrap() - -1.68).abs() < 1e-12);
    assert_close(agent.actor_parameters(), &[0.5, -1.0]);
    assert_close(agent.critic_parameters(), &[1.16, 0.748]);
    assert_eq!(agent.steps(), 1);

    // An explored action u = 0.7 (as if Δu = 0.5) from the same parameters: the update uses
    // the transition's action. ϑ = [0.5, −1] + 0.1 · (0.7 − 0.2) · (−1.68) · [1, 0.3]
    // = [0.5 − 0.084, −1 − 0.0252] = [0.416, −1.0252]; θ as before.
    let mut explored = hand_agent([0.5, -1.0], [2.0, 1.0]);
    explored.observe(&transition(0.3, 0.7, -1.0, -0.2));
    assert!((explored.last_td_error().unwrap() - -1.68).abs() < 1e-12);
    assert_close(explored.actor_parameters(), &[0.416, -1.0252]);
    assert_close(explored.critic_parameters(), &[1.16, 0.748]);
}

#[test]
fn a_saturated_action_updates_with_the_applied_action() {
    // ϑ = [1, 2], x = 0.35: ĥ(x) = 1.7 > 1, so the applied action is sat(1.7) = 1.
    let mut agent = hand_agent([1.0, 2.0], [2.0, 1.0]);
    let u = agent.act(&[0.35]);
    assert_eq!(u, 1.0);
    assert_eq!(agent.policy_action(&[0.35]), 1.0);
    assert!((agent.actor_output(&[0.35]) - 1.7).abs() < 1e-12);

    // r = 0.5, x' = 0.1: V̂(x) = 2.35, V̂(x') = 2.1, δ = 0.5 + 0.9 · 2.1 − 2.35 = 0.04.
    // ϑ = [1, 2] + 0.1 · (1 − 1.7) · 0.04 · [1, 0.35] = [0.9972, 1.99902];
    // θ = [2, 1] + 0.5 · 0.04 · [1, 0.35] = [2.02, 1.007].
    agent.observe(&transition(0.35, u, 0.5, 0.1));
    assert!((agent.last_td_error().unwrap() - 0.04).abs() < 1e-12);
    assert_close(agent.actor_parameters(), &[0.9972, 1.99902]);
    assert_close(agent.critic_parameters(), &[2.02, 1.007]);

    // An action reported beyond the bounds is the saturated one as far as the update goes.
    let mut beyond = hand_agent([1.0, 2.0], [2.0, 1.0]);
    beyond.observe(&transition(0.35, 5.0, 0.5, 0.1));
    assert_eq!(beyond.actor_parameters(), agent.actor_parameters());
    assert_eq!(beyond.critic_parameters(), agent.critic_parameters());
}

#[test]
fn terminated_does_not_bootstrap_and_truncated_does() {
    // x = 0.3, x' = −0.2, r = −1 with θ = [2, 1]: V̂(x) = 2.3, V̂(x') = 1.8.
    let ended = |terminated: bool, truncated: bool| {
        let mut agent = hand_agent([0.5, -1.0], [2.0, 1.0]);
        agent.observe(&Transition {
            terminated,
            truncated,
            ..transition(0.3, 0.7, -1.0, -0.2)
        });
        agent
    };
    // Terminated: δ = −1 − 2.3 = −3.3; θ = [2, 1] + 0.5 · (−3.3) · [1, 0.3] = [0.35, 0.505];
    // ϑ = [0.5, −1] + 0.1 · 0.5 · (−3.3) · [1, 0.3] = [0.335, −1.0495].
    let terminated = ended(true, false);
    assert!((terminated.last_td_error().unwrap() - -3.3).abs() < 1e-12);
    assert_close(terminated.critic_parameters(), &[0.35, 0.505]);
    assert_close(terminated.actor_parameters(), &[0.335, -1.0495]);
    // Truncated: bootstraps like a transition inside the episode, δ = −1.68.
    let truncated = ended(false, true);
    let inside = ended(false, false);
    assert!((truncated.last_td_error().unwrap() - -1.68).abs() < 1e-12);
    assert_eq!(truncated.critic_parameters(), inside.critic_parameters());
    assert_eq!(truncated.actor_parameters(), inside.actor_parameters());
    assert_close(truncated.critic_parameters(), &[1.16, 0.748]);
}

fn motor_rbfs(n: usize) -> RbfGrid {
    RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[n, n], 1.0).unwrap()
}

fn motor_settings(alpha_actor: f64, alpha_critic: f64, sigma: f64) -> ActorCritic {
    ActorCritic {
        alpha_actor: Schedule::constant(alpha_actor),
        alpha_critic: Schedule::constant(alpha_critic),
        sigma: Schedule::constant(sigma),
        action_low: -DcMotor::default().max_voltage,
        action_high: DcMotor::default().max_voltage,
        clip_actor_output: false,
        initial_actor: None,
        initial_critic: None,
        lambda: None,
    }
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

fn train<F: Features, G: Features>(
    agent: &mut ActorCriticAgent<F, G>,
    trials: usize,
    max_steps: usize,
    seed: u64,
) {
    let mut env = Environment::new(DcMotor::default(), max_steps, seed);
    let summaries = run_trials(&mut env, agent, trials, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    })
    .summaries;
    assert_eq!(summaries.len(), trials);
}

#[test]
fn nothing_changes_without_learning_rates_or_noise() {
    let rbfs = motor_rbfs(5);
    let actor: Vec<f64> = (0..rbfs.len())
        .map(|i| (i as f64 * 0.7).sin() * 5.0)
        .collect();
    let critic: Vec<f64> = (0..rbfs.len()).map(|i| -(i as f64) * 3.0).collect();
    let settings = ActorCritic {
        clip_actor_output: false,
        initial_actor: Some(actor.clone()),
        initial_critic: Some(critic.clone()),
        ..motor_settings(0.0, 0.0, 0.0)
    };
    let mut agent = settings.agent(rbfs.clone(), rbfs, 0.95, 3).unwrap();
    train(&mut agent, 10, 100, 4);
    assert_eq!(agent.steps(), 1000);
    assert_eq!(agent.trials(), 10);
    assert_eq!(bits(agent.actor_parameters()), bits(&actor));
    assert_eq!(bits(agent.critic_parameters()), bits(&critic));
    // σ = 0: the applied action is the learned policy's.
    for x in DcMotor::evaluation_states() {
        assert_eq!(agent.act(&x), agent.policy_action(&x));
    }
}

fn setting_error(settings: &ActorCritic, gamma: f64) -> String {
    match settings.agent(OneAndX, OneAndX, gamma, 0) {
        Err(Error::InvalidSetting { name, .. }) => name,
        Err(other) => panic!("not a setting error: {other}"),
        Ok(_) => panic!("accepted {settings:?} with gamma {gamma}"),
    }
}

#[test]
fn bad_settings_name_the_setting() {
    let good = hand_settings([0.0, 0.0], [0.0, 0.0]);
    assert!(good.agent(OneAndX, OneAndX, GAMMA, 0).is_ok());
    assert!(good.agent(OneAndX, OneAndX, 0.0, 0).is_ok());
    let cases: Vec<(ActorCritic, f64, &str)> = vec![
        (
            ActorCritic {
                alpha_actor: Schedule::constant(-0.1),
                ..good.clone()
            },
            GAMMA,
            "alpha_actor",
        ),
        (
            ActorCritic {
                alpha_critic: Schedule::constant(-1e-9),
                ..good.clone()
            },
            GAMMA,
            "alpha_critic",
        ),
        (
            ActorCritic {
                alpha_critic: Schedule::constant(f64::NAN),
                ..good.clone()
            },
            GAMMA,
            "alpha_critic",
        ),
        (
            ActorCritic {
                alpha_actor: Schedule::Exponential {
                    initial: 0.1,
                    decay: 0.99,
                    minimum: -0.5,
                    per: Counter::Trial,
                },
                ..good.clone()
            },
            GAMMA,
            "alpha_actor",
        ),
        (
            ActorCritic {
                sigma: Schedule::constant(-1.0),
                ..good.clone()
            },
            GAMMA,
            "sigma",
        ),
        (
            ActorCritic {
                sigma: Schedule::constant(f64::INFINITY),
                ..good.clone()
            },
            GAMMA,
            "sigma",
        ),
        (
            ActorCritic {
                sigma: Schedule::Inverse {
                    initial: 1.0,
                    power: 1.0,
                    scale: 1.0,
                    per: Counter::Visit,
                },
                ..good.clone()
            },
            GAMMA,
            "sigma",
        ),
        (
            ActorCritic {
                action_low: 1.0,
                ..good.clone()
            },
            GAMMA,
            "action_high",
        ),
        (
            ActorCritic {
                action_low: 2.0,
                ..good.clone()
            },
            GAMMA,
            "action_high",
        ),
        (
            ActorCritic {
                action_low: f64::NAN,
                ..good.clone()
            },
            GAMMA,
            "action_low",
        ),
        (
            ActorCritic {
                action_high: f64::NAN,
                ..good.clone()
            },
            GAMMA,
            "action_high",
        ),
        (
            ActorCritic {
                action_low: f64::NEG_INFINITY,
                ..good.clone()
            },
            GAMMA,
            "action_low",
        ),
        (good.clone(), 1.0, "gamma"),
        (good.clone(), -0.1, "gamma"),
        (good.clone(), f64::NAN, "gamma"),
        (
            ActorCritic {
                clip_actor_output: false,
                initial_actor: Some(vec![0.0; 3]),
                ..good.clone()
            },
            GAMMA,
            "initial_actor",
        ),
        (
            ActorCritic {
                initial_critic: Some(vec![0.0, f64::NAN]),
                ..good.clone()
            },
            GAMMA,
            "initial_critic",
        ),
    ];
    for (settings, gamma, expected) in cases {
        let name = setting_error(&settings, gamma);
        assert!(
            name.starts_with(expected),
            "{settings:?}, gamma {gamma}: error names {name}, expected {expected}"
        );
    }
    // Bases of different state dimensions.
    let err = good
        .agent(OneAndX, motor_rbfs(3), GAMMA, 0)
        .expect_err("dimension mismatch accepted");
    assert!(matches!(&err, Error::InvalidSetting { name, .. } if name == "critic_features"));
    assert!(err.to_string().contains("dimension"), "{err}");
}

#[test]
fn settings_read_from_toml_and_reject_unknown_fields() {
    let settings: ActorCritic = toml::from_str(
        r#"
        action_low = -10.0
        action_high = 10.0
        alpha_actor = { kind = "constant", value = 0.01 }
        alpha_critic = { kind = "constant", value = 0.2 }
        sigma = { kind = "exponential", initial = 2.0, decay = 0.99, per = "trial" }
        "#,
    )
    .unwrap();
    assert_eq!(settings.initial_actor, None);
    assert_eq!(settings.alpha_critic, Schedule::constant(0.2));
    let text = toml::to_string(&settings).unwrap();
    assert_eq!(toml::from_str::<ActorCritic>(&text).unwrap(), settings);
    let unknown = toml::from_str::<ActorCritic>(&format!("{text}\ngamma = 0.9\n"));
    assert!(unknown.is_err());
}

#[test]
fn same_seed_gives_identical_parameters() {
    let rbfs = motor_rbfs(5);
    let settings = motor_settings(0.01, 0.2, 1.0);
    let run = |agent_seed: u64| {
        let mut agent = settings
            .agent(rbfs.clone(), rbfs.clone(), 0.95, agent_seed)
            .unwrap();
        train(&mut agent, 5, 100, 11);
        (
            bits(agent.actor_parameters()),
            bits(agent.critic_parameters()),
        )
    };
    let first = run(21);
    assert_eq!(first, run(21));
    assert_ne!(
        first.0,
        run(22).0,
        "the exploration noise should depend on the seed"
    );
    assert!(first.0.iter().any(|&b| f64::from_bits(b) != 0.0));
}

#[test]
fn runs_on_the_pendulum() {
    let pendulum = Pendulum::default();
    let rbfs = RbfGrid::uniform(&[-PI, -15.0 * PI], &[PI, 15.0 * PI], &[7, 7], 1.0).unwrap();
    let settings = ActorCritic {
        action_low: -pendulum.max_voltage,
        action_high: pendulum.max_voltage,
        ..motor_settings(0.01, 0.2, 1.0)
    };
    let mut agent = settings
        .agent(rbfs.clone(), rbfs, pendulum.gamma(), 5)
        .unwrap();
    let mut env = Environment::new(pendulum, 200, 6);
    let summaries = run_trials(&mut env, &mut agent, 3, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    })
    .summaries;
    assert!(summaries.iter().all(|s| s.truncated && s.steps == 200));
    assert!(agent.actor_parameters().iter().all(|v| v.is_finite()));
    assert!(agent.critic_parameters().iter().all(|v| v.is_finite()));
    let u = agent.policy_action(&[-PI, 0.0]);
    assert!((-3.0..=3.0).contains(&u));
}

#[test]
fn learns_to_control_the_dc_motor() {
    // Settings found by a sweep (see the report of this test): σ = 1 V, α_A = 0.01, α_C = 0.2,
    // 9 × 9 normalized RBFs shared by actor and critic, 100 trials of 200 steps (1 s) from
    // uniformly random states. Larger α_A or σ make the actor diverge in some runs: with the
    // saturated action, `u − ĥ(x)` grows with `ĥ(x)` beyond the bounds, so a run of negative δ
    // pushes ĥ further out.
    let motor = DcMotor::default();
    let rbfs = motor_rbfs(9);
    let mut agent = motor_settings(0.01, 0.2, 1.0)
        .agent(rbfs.clone(), rbfs, motor.gamma, 2024)
        .unwrap();
    let greedy_return = |agent: &ActorCriticAgent<RbfGrid, RbfGrid>| {
        let mut scratch = SparseFeatures::default();
        rollout(
            &motor,
            |x| agent.policy_action_with(x, &mut scratch),
            [-PI, 0.0],
            300,
            &mut seeded(0),
        )
        .discounted_return(motor.gamma)
    };
    let lqr = motor.discounted_lqr().unwrap();
    let lqr_return = rollout(
        &motor,
        |x| lqr.action(x, motor.max_voltage),
        [-PI, 0.0],
        300,
        &mut seeded(0),
    )
    .discounted_return(motor.gamma);
    let initial = greedy_return(&agent);
    let mut returns = vec![initial];
    for _ in 0..5 {
        train(&mut agent, 20, 200, 7 + returns.len() as u64);
        returns.push(greedy_return(&agent));
    }
    let learned = *returns.last().unwrap();
    println!(
        "actor-critic on the DC motor, greedy return from [-pi, 0] over 300 steps after \
         0, 20, ..., 100 trials: {returns:.1?} (saturated LQR: {lqr_return:.1})"
    );
    println!("V̂([-pi, 0]) = {:.1}", agent.value(&[-PI, 0.0]));
    assert!(
        learned > initial + 200.0,
        "no clear improvement: {initial} -> {learned}"
    );
}
