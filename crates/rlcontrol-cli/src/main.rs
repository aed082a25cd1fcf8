//! The `rlcontrol` command-line tool.

fn main() {}
