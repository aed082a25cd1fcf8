//! Q-learning on the cleaning robot from a seed (Ex. 5.1's settings, one run of 50 trials).
//! `cargo run --example q_learning_cleaning_robot`
use rlcontrol::explore::Counter;
use rlcontrol::learning::Episodes;
use rlcontrol::prelude::*;
use rlcontrol::td::QLearning;

fn main() -> rlcontrol::Result<()> {
    let robot = rlcontrol::systems::cleaning_robot();
    let decaying = Schedule::exponential(1.0, 0.99, Counter::Trial); // α = ε = 1, × 0.99 per trial
    let learner = QLearning {
        alpha: decaying,
        exploration: Exploration::epsilon_greedy(decaying),
        initial_q: 0.0,
    };
    let run = learner.solve(&Episodes::new(&robot, 50).with_max_steps(100).with_seed(7))?;
    let q_star = QIteration::default().solve(&robot)?.q;
    println!("{} steps in {} trials", run.steps, run.trials.len());
    println!("‖Q − Q*‖∞ = {:.4}", run.q.max_distance(&q_star));
    println!(
        "greedy policy {:?} (h* on states 1-4: 0, 1, 1, 1)",
        run.q.greedy_policy()
    );
    Ok(())
}
