//! Q-learning on the cleaning robot from a seed (Ex. 5.1's settings, one run of 50 trials).
//! `cargo run --example q_learning_cleaning_robot`
use std::ops::ControlFlow;

use rlcontrol::explore::Counter;
use rlcontrol::learning::run_trials;
use rlcontrol::prelude::*;
use rlcontrol::td::QLearning;

fn main() -> rlcontrol::Result<()> {
    let robot = rlcontrol::systems::cleaning_robot();
    let decaying = Schedule::Exponential {
        initial: 1.0,
        decay: 0.99,
        minimum: 0.0,
        per: Counter::Trial,
    };
    let learner = QLearning {
        alpha: decaying,
        exploration: Exploration::epsilon_greedy(decaying),
        initial_q: 0.0,
    };
    let seed = 7;
    let mut agent = learner.agent(&robot, seed)?;
    let mut env = Environment::new(robot.clone(), 100, seed + 1);
    let run = run_trials(&mut env, &mut agent, 50, &mut NoObserver, |_, _| {
        ControlFlow::Continue(())
    });
    let q_star = QIteration::default().solve(&robot)?.q;
    println!("{} steps in {} trials", run.steps, run.summaries.len());
    println!("‖Q − Q*‖∞ = {:.4}", agent.q().max_distance(&q_star));
    println!(
        "greedy policy {:?} (h* = [_, 0, 1, 1, 1, _])",
        agent.q().greedy_policy()
    );
    Ok(())
}
