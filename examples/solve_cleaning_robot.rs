//! Exact DP on the stochastic cleaning robot: Q-iteration and policy iteration agree on h*.
//! `cargo run --example solve_cleaning_robot`
use rlcontrol::prelude::*;
use rlcontrol::systems::stochastic_cleaning_robot;

fn main() -> rlcontrol::Result<()> {
    let robot = stochastic_cleaning_robot(); // γ = 0.5, moves succeed with 0.8
    let qi = QIteration::default().solve(&robot)?;
    let pi = PolicyIteration::default().solve(&robot)?;
    println!(
        "Q-iteration: {} after {} iterations",
        qi.termination, qi.iterations
    );
    println!(
        "policy iteration: {} after {} policies",
        pi.termination, pi.iterations
    );
    for x in 1..robot.num_states() - 1 {
        let h = robot.action_label(qi.q.greedy_action(x));
        println!("x = {x}: Q = {:.4?}, h*(x) = {h}", qi.q.row(x));
    }
    assert_eq!(&qi.q.greedy_policy()[1..5], &pi.policy[1..5]);
    Ok(())
}
