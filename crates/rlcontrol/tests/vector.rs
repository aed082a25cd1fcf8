//! The vector environment allocates nothing per step, on a continuous and on a stochastic
//! finite system (with resets along the way).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rlcontrol::mdp::{InitialStates, VectorEnvironment};
use rlcontrol::systems::{DcMotor, stochastic_cleaning_robot};

/// Counts the allocations of the current thread.
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call unchanged to the system allocator; the counter is a const-initialized
// thread-local `Cell`, which never allocates.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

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
