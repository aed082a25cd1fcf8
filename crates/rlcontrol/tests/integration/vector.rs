//! The vector environment allocates nothing per step, on a continuous and on a stochastic
//! finite system (with resets along the way).

use rlcontrol::mdp::{InitialStates, VectorEnvironment};
use rlcontrol::systems::{DcMotor, stochastic_cleaning_robot};

use crate::support::allocations;

#[test]
fn steps_allocate_nothing() {
    let start = InitialStates::uniform(DcMotor::evaluation_states()).unwrap();
    let mut motors = VectorEnvironment::new(DcMotor::default(), 64, 50, start, 3).unwrap();
    let voltages: Vec<f64> = (0..64).map(|i| i as f64 / 3.2 - 10.0).collect();
    let mut robots = VectorEnvironment::new(
        stochastic_cleaning_robot(),
        64,
        5,
        InitialStates::SystemDefault,
        4,
    )
    .unwrap();
    let moves: Vec<usize> = (0..64).map(|i| i % 2).collect();
    let before = allocations();
    for _ in 0..500 {
        motors.step(&voltages).unwrap();
        robots.step(&moves).unwrap();
    }
    motors.reset();
    robots.reset_copy(3).unwrap();
    assert_eq!(allocations() - before, 0, "steps allocated");
    assert_eq!(motors.steps(), &[0; 64]);
}
