//! Helpers shared by the command line's test modules.

use std::process::{Command, Output};

/// Runs the binary under test with `args` and returns what it printed and its status.
pub fn rlcontrol(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(args)
        .output()
        .expect("the binary runs")
}
