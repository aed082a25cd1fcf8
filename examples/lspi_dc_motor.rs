//! LSPI on the DC motor (Ex. 8.2): 15 × 9 normalized RBFs, 5 actions, 15000 uniform samples.
//! `cargo run --release --example lspi_dc_motor`
use std::f64::consts::PI;

use rlcontrol::approx::basis::RbfGrid;
use rlcontrol::eval::greedy_return;
use rlcontrol::offline::Batch;
use rlcontrol::prelude::*;
use rlcontrol::systems::DcMotor;

fn main() -> rlcontrol::Result<()> {
    let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, -5.0, 0.0, 5.0, 10.0])?;
    let samples = Samples::uniform(&motor, 15_000, 1)?;
    let rbfs = RbfGrid::uniform(&[-PI, -16.0 * PI], &[PI, 16.0 * PI], &[15, 9], 1.0)?;
    let problem = Batch::new(&samples, motor.gamma(), LinearQ::zeros(rbfs, 5));
    let result = Lspi::default().solve(&problem)?;
    let x0 = motor.test_state(); // [−π, 0]
    let value = greedy_return(&motor, &result.q, x0, 300);
    println!(
        "LSPI: {} after {} iterations",
        result.termination, result.iterations
    );
    println!("return of the greedy policy from x0 = {x0:?}: {value:.3}");
    Ok(())
}
