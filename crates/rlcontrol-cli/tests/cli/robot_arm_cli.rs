//! The two-link robot arm from the command line: torque pairs as `--actions`, a plot of the
//! greedy policy per torque, planning and online learning, and one-line errors for what a
//! system with two inputs cannot take.

use std::process::Output;

use serde_json::Value;

use crate::support::rlcontrol;

fn succeeded(args: &[&str]) -> Output {
    let out = rlcontrol(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn json(args: &[&str]) -> Value {
    serde_json::from_slice(&succeeded(args).stdout).expect("stdout is one JSON object")
}

fn failure(args: &[&str]) -> String {
    let out = rlcontrol(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).trim().to_string()
}

const FIT: [&str; 6] = [
    "fit",
    "robot-arm",
    "--algorithm",
    "fuzzy-q-iteration",
    "--centres",
    "3,3,3,3",
];

#[test]
fn a_fit_on_the_arm_takes_torque_pairs_and_plots_a_policy_per_torque() {
    let mut args = FIT.to_vec();
    args.push("--json");
    let summary = json(&args);
    let actions = summary["actions"].as_array().expect("the actions");
    assert_eq!(actions.len(), 9, "{summary}");
    assert!(
        actions
            .iter()
            .all(|a| a.as_array().is_some_and(|p| p.len() == 2))
    );
    // Two pairs of the command line, and the plots.
    let dir = std::env::temp_dir().join(format!("rlcontrol-arm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let plots = dir.join("arm");
    let plots_text = plots.to_string_lossy().to_string();
    let mut args = FIT.to_vec();
    args.extend(["--actions=-1.5:-1,1.5:1", "--plot", &plots_text, "--json"]);
    let two = json(&args);
    assert_eq!(
        two["actions"],
        serde_json::json!([[-1.5, -1.0], [1.5, 1.0]])
    );
    for name in ["policy", "policy-2", "q", "trajectory"] {
        assert!(plots.join(format!("{name}.svg")).exists(), "{name}.svg");
    }
    std::fs::remove_dir_all(&dir).unwrap();
    let scalars = failure(&["fit", "robot-arm", "--actions=-1,1"]);
    assert!(scalars.contains("actions of 2 coordinates"), "{scalars}");
    let malformed = failure(&["fit", "robot-arm", "--actions=1:x"]);
    assert!(malformed.contains("'1:x' is not an action"), "{malformed}");
    let outside = failure(&["fit", "robot-arm", "--actions=2:0"]);
    assert!(
        outside.contains("(2, 0) is outside [-1.5, 1.5] × [-1, 1]"),
        "{outside}"
    );
}

#[test]
fn the_arm_is_planned_for_and_learned_on() {
    let plan = json(&[
        "plan",
        "robot-arm",
        "--steps",
        "3",
        "--expansions",
        "20",
        "--json",
    ]);
    let text = plan.to_string();
    assert!(
        text.contains("[1.5,1.0]") || text.contains("[-1.5,-1.0]"),
        "{text}"
    );
    // Two torque pairs keep the default reference (fuzzy Q-iteration on 7^4 centres) short.
    let learned = json(&[
        "learn",
        "robot-arm",
        "--algorithm",
        "approx-q-learning",
        "--action-values=-1.5:-1,1.5:1",
        "--trials",
        "2",
        "--json",
    ]);
    assert_eq!(
        learned["actions"],
        serde_json::json!([[-1.5, -1.0], [1.5, 1.0]]),
        "{learned}"
    );
    // The default reference of a four-dimensional system is fuzzy Q-iteration on its preset
    // grid (7^4 for the cart-pole).
    succeeded(&[
        "learn",
        "cart-pole",
        "--algorithm",
        "approx-q-learning",
        "--trials",
        "2",
    ]);
    let actor = failure(&["learn", "robot-arm", "--algorithm", "actor-critic"]);
    assert!(actor.contains("one input; this system has 2"), "{actor}");
}
