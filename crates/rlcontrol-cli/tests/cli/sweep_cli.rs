//! `rlcontrol run` on a sweep file: the dry run lists cells and writes nothing; the run writes
//! the tidy table, the summary and the plots, and refuses to overwrite them unasked.

use crate::support::rlcontrol;

const SWEEP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../experiments/sweep_q_lambda_cleaning_robot.toml"
);

#[test]
fn a_sweep_runs_every_cell_and_writes_its_files() {
    let dir = std::env::temp_dir().join(format!("rlcontrol-cli-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("sweep");
    let out_text = out.to_str().unwrap();
    let dry = rlcontrol(&["run", SWEEP, "--out", out_text, "--dry-run"]);
    assert!(
        dry.status.success(),
        "{}",
        String::from_utf8_lossy(&dry.stderr)
    );
    let listing = String::from_utf8_lossy(&dry.stdout);
    assert!(listing.contains("algorithm.lambda = 0.6"), "{listing}");
    assert!(listing.contains("4 cells, 6000 trials"), "{listing}");
    assert!(!out.exists(), "a dry run writes nothing");

    let args = [
        "run", SWEEP, "--out", out_text, "--runs", "4", "--trials", "10", "--json",
    ];
    let run = rlcontrol(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let cells = summary["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4);
    assert_eq!(cells[2]["values"]["algorithm.lambda"], 0.6);
    assert_eq!(cells[2]["final"]["q_error"]["n"], 4);
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(
        table.starts_with("cell,algorithm.lambda,run,seed,trial,q_error"),
        "{table}"
    );
    assert_eq!(table.lines().count(), 1 + 4 * 4 * 10);
    for name in [
        "sweep.json",
        "sweep-q_error.svg",
        "sweep-curves-wrong_actions.png",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let again = rlcontrol(&args);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--overwrite"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_runs_alone() {
    let other = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/q_learning_cleaning_robot.toml"
    );
    let out = rlcontrol(&["run", other, SWEEP, "--dry-run"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("a sweep file runs alone"), "{stderr}");
}
