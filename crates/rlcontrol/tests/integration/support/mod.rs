//! Helpers shared by the integration tests (`mod support;` in a test file): an allocator that
//! counts the allocations of the current thread, and a small online experiment on the DC
//! motor. Each test binary uses some of them.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rlcontrol::experiment::{ControlResult, Experiment, ExperimentResult};
use rlcontrol::observe::NoObserver;

/// Counts the allocations of the current thread, to check that a hot loop allocates nothing;
/// a test binary installs it with `#[global_allocator]`.
pub struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call unchanged to the system allocator; the counter is a
// const-initialized thread-local `Cell`, which never allocates.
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

/// The allocations counted on this thread so far (with [`CountingAllocator`] installed).
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// Two runs of `trials` trials of an online learner on the DC motor (actions −10, 0, 10 V,
/// 7 × 7 triangular basis, constant α = 0.2 and ε = 0.2, seed 4); `algorithm` is the
/// `[algorithm]` table's `kind` line and any settings of its own.
pub fn online_dc_motor(algorithm: &str, trials: usize) -> ControlResult {
    let text = format!(
        r#"
        runs = 2
        system = "dc-motor"
        actions = [-10, 0, 10]
        trials = {trials}
        max_steps = 100
        evaluation_steps = 100
        seed = 4
        reference = {{ kind = "return", value = -450.0 }}
        [algorithm]
        {algorithm}
        alpha = {{ kind = "constant", value = 0.2 }}
        exploration = {{ kind = "epsilon-greedy", epsilon = {{ kind = "constant", value = 0.2 }} }}
        [approximator]
        kind = "triangular"
        centres = [7, 7]
    "#
    );
    control(&text)
}

/// Runs the online experiment of the TOML `text`.
pub fn control(text: &str) -> ControlResult {
    match Experiment::from_toml(text)
        .unwrap()
        .run(&mut NoObserver)
        .unwrap()
    {
        ExperimentResult::Control(result) => result,
        _ => panic!("not an online experiment"),
    }
}
