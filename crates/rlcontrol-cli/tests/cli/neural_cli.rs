//! `fit --approximator neural` (neural fitted Q-iteration, Riedmiller 2005): with the feature
//! `neural` it fits, is reproducible from its seed and refuses its flags elsewhere; without the
//! feature it says which build has it, in one line.

use std::process::Output;

use crate::support::rlcontrol;

/// A small neural fit of the DC motor: 400 samples, 2 iterations of 20 epochs.
const SMALL: &[&str] = &[
    "fit",
    "dc-motor",
    "--algorithm",
    "fitted-q-iteration",
    "--approximator",
    "neural",
    "--samples",
    "400",
    "--epochs",
    "20",
    "--max-iterations",
    "2",
    "--json",
];

fn one_line_error(out: &Output, words: &[&str]) {
    assert!(!out.status.success());
    assert_ne!(out.status.code(), Some(101), "panicked");
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    for word in words {
        assert!(stderr.contains(word), "'{stderr}' lacks '{word}'");
    }
}

#[cfg(feature = "neural")]
#[test]
fn a_neural_fit_runs_is_seeded_and_its_flags_apply_to_it_only() {
    let fit = |extra: &[&str]| -> serde_json::Value {
        let args: Vec<&str> = SMALL.iter().chain(extra).copied().collect();
        let out = rlcontrol(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("one JSON object")
    };
    let a = fit(&[]);
    assert_eq!(a["approximator"]["kind"], "neural");
    assert_eq!(a["approximator"]["hidden"], serde_json::json!([5, 5]));
    // 7 inputs (2 scaled state coordinates, 5 one-hot actions), 5, 5, 1: 40 + 30 + 6.
    assert_eq!(a["parameters"], 76);
    assert_eq!(a["iterations"], 2);
    assert!(a["return_from_x0"].as_f64().unwrap().is_finite());
    let again = fit(&[]);
    assert_eq!(a["residuals"], again["residuals"]);
    assert_eq!(a["return_from_x0"], again["return_from_x0"]);
    let wider = fit(&["--hidden", "8", "--training", "adam"]);
    assert_eq!(wider["parameters"], 7 * 8 + 8 + 8 + 1);
    assert_ne!(a["residuals"], wider["residuals"]);
    one_line_error(
        &rlcontrol(&["fit", "dc-motor", "--algorithm", "lspi", "--epochs", "5"]),
        &["--epochs"],
    );
    let mut bad: Vec<&str> = SMALL.to_vec();
    bad.extend(["--training", "sgd"]);
    one_line_error(&rlcontrol(&bad), &["sgd", "rprop", "adam"]);
    let mut zero: Vec<&str> = SMALL.to_vec();
    zero.extend(["--hidden", "5,0"]);
    one_line_error(&rlcontrol(&zero), &["hidden"]);
}

#[cfg(not(feature = "neural"))]
#[test]
fn without_the_feature_a_neural_fit_names_the_feature() {
    one_line_error(&rlcontrol(SMALL), &["neural", "--features neural"]);
}
