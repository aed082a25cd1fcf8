//! Environment steps per second of the online approximate learners on the pendulum swing-up:
//! approximate Q-learning, SARSA and Q(λ) with normalized RBFs (11 × 11 × 3 actions) and
//! actor-critic with the same RBFs for actor and critic; online LSPI with the same RBFs and a
//! policy improvement every 600 steps (as in `experiments/online_pendulum_online_lspi.toml`);
//! 20 trials of 600 steps each.
//!
//! Run with `cargo bench -p rlcontrol --features bench --bench online`.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rlcontrol::approx::LinearQ;
use rlcontrol::approx::basis::RbfGrid;
use rlcontrol::explore::{Exploration, Schedule};
use rlcontrol::learning::run_trials;
use rlcontrol::mdp::{DiscreteActions, Environment};
use rlcontrol::observe::NoObserver;
use rlcontrol::online::OnlineLspi;
use rlcontrol::online::actor_critic::ActorCritic;
use rlcontrol::systems::Pendulum;
use rlcontrol::td::{QLambda, QLearning, Sarsa};

const TRIALS: usize = 20;
const STEPS: usize = 600;

fn online(c: &mut Criterion) {
    let rbf = RbfGrid::uniform(&[-PI, -15.0 * PI], &[PI, 15.0 * PI], &[11, 11], 1.0).unwrap();
    let pendulum = Pendulum::default();
    let mut group = c.benchmark_group("pendulum");
    group.sample_size(10);
    group.throughput(Throughput::Elements((TRIALS * STEPS) as u64));

    let td = QLearning {
        alpha: Schedule::constant(0.1),
        exploration: Exploration::epsilon_greedy(Schedule::constant(0.1)),
        initial_q: 0.0,
    };
    let discrete = DiscreteActions::new(pendulum.clone(), vec![-3.0, 0.0, 3.0]).unwrap();
    group.bench_function("approx_q_learning/rbf_11x11", |b| {
        b.iter(|| {
            let mut agent = td
                .agent_with(LinearQ::zeros(rbf.clone(), 3), pendulum.gamma, 1)
                .unwrap();
            let mut env = Environment::new(discrete.clone(), STEPS, 2);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            })
        })
    });

    let sarsa = Sarsa {
        alpha: td.alpha,
        exploration: td.exploration,
        initial_q: 0.0,
    };
    group.bench_function("approx_sarsa/rbf_11x11", |b| {
        b.iter(|| {
            let mut agent = sarsa
                .agent_with(LinearQ::zeros(rbf.clone(), 3), pendulum.gamma, 1)
                .unwrap();
            let mut env = Environment::new(discrete.clone(), STEPS, 2);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            })
        })
    });

    let q_lambda = QLambda {
        alpha: td.alpha,
        exploration: td.exploration,
        lambda: 0.9,
        ..QLambda::default()
    };
    group.bench_function("approx_q_lambda/rbf_11x11", |b| {
        b.iter(|| {
            let mut agent = q_lambda
                .agent_with(LinearQ::zeros(rbf.clone(), 3), pendulum.gamma, 1)
                .unwrap();
            let mut env = Environment::new(discrete.clone(), STEPS, 2);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            })
        })
    });

    let online_lspi = OnlineLspi {
        exploration: td.exploration,
        improvement_interval: STEPS,
        ..OnlineLspi::default()
    };
    group.bench_function("online_lspi/rbf_11x11", |b| {
        b.iter(|| {
            let mut agent = online_lspi
                .agent(rbf.clone(), 3, pendulum.gamma, 1)
                .unwrap();
            let mut env = Environment::new(discrete.clone(), STEPS, 2);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            })
        })
    });

    let actor_critic = ActorCritic {
        alpha_actor: Schedule::constant(0.005),
        alpha_critic: Schedule::constant(0.2),
        sigma: Schedule::constant(0.5),
        action_low: -3.0,
        action_high: 3.0,
        clip_actor_output: true,
        initial_actor: None,
        initial_critic: None,
        lambda: None,
    };
    group.bench_function("actor_critic/rbf_11x11", |b| {
        b.iter(|| {
            let mut agent = actor_critic
                .agent(rbf.clone(), rbf.clone(), pendulum.gamma, 1)
                .unwrap();
            let mut env = Environment::new(pendulum.clone(), STEPS, 2);
            run_trials(&mut env, &mut agent, TRIALS, &mut NoObserver, |_, _| {
                ControlFlow::Continue(())
            })
        })
    });
    group.finish();
}

criterion_group!(benches, online);
criterion_main!(benches);
