//! End-to-end tests of the `rlcontrol` binary: outputs people and scripts rely on, and the
//! one-line errors of bad input.

use std::path::Path;

use serde_json::Value;

use crate::support::rlcontrol;

fn json(args: &[&str]) -> Value {
    let out = rlcontrol(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Runs a command that must fail; returns its one-line error.
fn failure(args: &[&str]) -> String {
    let out = rlcontrol(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(
        stderr.lines().count(),
        1,
        "{args:?}: not one line: {stderr}"
    );
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        out.stdout.is_empty(),
        "{args:?} printed to stdout on failure"
    );
    stderr
}

/// The exact DP and classical-RL sections; the whole command (with the DC-motor fits, slow
/// in a debug build) runs in `.ci/run` as `cargo run --release -- reproduce`.
#[test]
fn reproduce_passes_every_check() {
    let out = rlcontrol(&["reproduce", "--section", "1"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(!text.contains("FAIL"), "{text}");
    let report = json(&["reproduce", "--section", "4", "--json"]);
    assert_eq!(report["failed"], 0);
    assert!(report["statistical_matching"].as_u64().unwrap() >= 1);
    let exact = json(&["reproduce", "--section", "1", "--json"]);
    assert!(exact["passed"].as_u64().unwrap() >= 20);
    assert_eq!(exact["failed"], 0);
}

/// `reproduce`, `solve` and `list` fit 100 columns with no word cut: the short default of
/// `reproduce` (a line per section, its statistical comparisons) and its `--verbose` table;
/// `--help` and an unknown section name every section.
#[test]
fn text_output_fits_100_columns() {
    let widest = |args: &[&str]| {
        let out = rlcontrol(args);
        assert!(out.status.success(), "{args:?}");
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        let width = text.lines().map(|l| l.chars().count()).max().unwrap_or(0);
        (width, text)
    };
    let forest = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/mdps/forest10.npz"
    );
    for args in [
        &["reproduce", "--section", "1,4"][..],
        &["reproduce", "--section", "1,4", "--verbose"],
        &["solve", forest],
        &["solve", "cleaning-robot"],
        &["list"],
    ] {
        let (width, text) = widest(args);
        assert!(width <= 100, "{args:?}: {width} columns\n{text}");
    }
    let (_, short) = widest(&["reproduce", "--section", "1,4"]);
    let (_, verbose) = widest(&["reproduce", "--section", "1,4", "--verbose"]);
    assert!(short.lines().count() < verbose.lines().count(), "{short}");
    assert!(verbose.contains("§1 horizon and gamma"), "{verbose}");
    assert!(short.contains("--verbose"), "{short}");
    let help = String::from_utf8_lossy(&rlcontrol(&["reproduce", "--help"]).stdout).to_string();
    assert!(help.contains("beyond"), "{help}");
    let unknown = rlcontrol(&["reproduce", "--section", "2"]);
    let message = String::from_utf8_lossy(&unknown.stderr).to_string();
    assert!(!unknown.status.success());
    assert!(
        message.contains("beyond (beyond the notes") && !message.contains(" ()"),
        "{message}"
    );
}

#[test]
fn solve_json_has_the_documented_fields() {
    let v = json(&["solve", "cleaning-robot", "--json"]);
    assert_eq!(v["iterations"], 5);
    assert_eq!(v["evaluations"], 240);
    assert_eq!(v["termination"], "converged");
    assert_eq!(
        v["policy"],
        serde_json::json!([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])
    );
    assert_eq!(v["v"], serde_json::json!([0.0, 1.0, 1.25, 2.5, 5.0, 0.0]));
    assert_eq!(v["q"][3], serde_json::json!([0.625, 2.5]));
    assert_eq!(v["residuals"].as_array().unwrap().len(), 5);

    let pi = json(&[
        "solve",
        "cleaning-robot",
        "--algorithm",
        "policy-iteration",
        "--tolerance",
        "0",
        "--json",
    ]);
    assert_eq!(pi["evaluation_sweeps"], serde_json::json!([6, 5, 4, 5]));
    assert_eq!(pi["evaluations"], 1008);

    let ps = json(&[
        "solve",
        "cleaning-robot",
        "--algorithm",
        "policy-search",
        "--json",
    ]);
    assert_eq!(
        (ps["horizon"].clone(), ps["evaluations"].clone()),
        (10.into(), 11520.into())
    );
    assert_eq!(ps["v"][4], 5.0);
}

#[test]
fn the_human_table_prints_every_iterate() {
    let out = rlcontrol(&["solve", "cleaning-robot", "--trace"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for row in [
        "Q1  0;0  1;0      0;0       0;0        0;5     0;0",
        "Q3  0;0  1;0.25   0.5;1.25  0.25;2.5   1.25;5  0;0",
        "h   any  -1       +1        +1         +1      any",
    ] {
        assert!(text.contains(row), "missing {row:?} in\n{text}");
    }
}

#[test]
fn gridworld_and_forest_policies_are_named() {
    let v = json(&["solve", "gridworld", "--json"]);
    let names = ["up", "down", "right", "left"];
    assert!(
        v["policy"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| names.contains(&a.as_str().unwrap()))
    );
    let f = json(&[
        "solve",
        "forest:states=3",
        "--algorithm",
        "policy-iteration",
        "--json",
    ]);
    assert_eq!(f["policy"], serde_json::json!(["wait", "wait", "wait"]));
}

#[test]
fn plan_drives_the_robot_to_the_terminal_state() {
    let v = json(&[
        "plan",
        "cleaning-robot",
        "--expansions",
        "10",
        "--steps",
        "20",
        "--json",
    ]);
    assert_eq!(v["terminated"], true);
    assert_eq!(v["discounted_return"], 1.25);
    assert_eq!(v["final_state"], 5);
    let motor = json(&[
        "plan",
        "dc-motor",
        "--expansions",
        "5",
        "--steps",
        "3",
        "--json",
    ]);
    assert_eq!(motor["trajectory"].as_array().unwrap().len(), 3);
    assert_eq!(
        motor["trajectory"][0]["state"],
        serde_json::json!([-std::f64::consts::PI, 0.0])
    );
}

#[test]
fn stochastic_planning_applies_the_optimal_policy_of_q_iteration() {
    let optimal = json(&["solve", "stochastic-cleaning-robot", "--json"]);
    let policy = optimal["policy_indices"].as_array().unwrap().clone();
    for lookahead in ["closed-loop", "open-loop"] {
        for seed in ["0", "1", "2", "3"] {
            for initial in ["1", "2", "3", "4"] {
                let v = json(&[
                    "plan",
                    "stochastic-cleaning-robot",
                    "--expansions",
                    "6",
                    "--lookahead",
                    lookahead,
                    "--seed",
                    seed,
                    "--initial",
                    initial,
                    "--json",
                ]);
                assert_eq!(v["algorithm"], "stochastic-optimistic-planning");
                assert_eq!(
                    v["terminated"], true,
                    "{lookahead} seed {seed} from {initial}"
                );
                for step in v["trajectory"].as_array().unwrap() {
                    let x = step["state"].as_u64().unwrap() as usize;
                    assert_eq!(step["action_index"], policy[x], "{lookahead} in {x}");
                }
            }
        }
    }
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rlcontrol-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_npz(path: &Path, p: ndarray::Array3<f64>, r: ndarray::Array2<f64>) {
    let mut npz = ndarray_npy::NpzWriter::new(std::fs::File::create(path).unwrap());
    npz.add_array("P", &p).unwrap();
    npz.add_array("R", &r).unwrap();
    npz.finish().unwrap();
}

#[test]
fn a_user_npz_is_solved_and_a_bad_one_rejected() {
    let dir = temp_dir("npz");
    // Two states, two actions: action 1 moves to the other state; being in state 1 pays 1.
    let p =
        ndarray::Array3::from_shape_vec((2, 2, 2), vec![1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0])
            .unwrap();
    let r = ndarray::arr2(&[[0.0, 0.0], [1.0, 1.0]]);
    let good = dir.join("good.npz");
    write_npz(&good, p.clone(), r.clone());
    let v = json(&["solve", good.to_str().unwrap(), "--gamma", "0.5", "--json"]);
    assert_eq!(v["policy"], serde_json::json!([1, 0]));
    assert!((v["v"][1].as_f64().unwrap() - 2.0).abs() < 1e-8);

    let mut not_stochastic = p;
    not_stochastic[[1, 0, 1]] = 0.9;
    let bad = dir.join("bad.npz");
    write_npz(&bad, not_stochastic, r);
    let err = failure(&["solve", bad.to_str().unwrap(), "--gamma", "0.5"]);
    assert!(
        err.contains("bad.npz") && err.contains("state 0, action 1") && err.contains("sum"),
        "{err}"
    );
    let err = failure(&["solve", good.to_str().unwrap()]);
    assert!(err.contains("gamma"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_input_gets_a_one_line_error() {
    assert!(failure(&["solve", "cleaning-robot", "--gamma", "1.5"]).contains("gamma = 1.5"));
    assert!(failure(&["solve", "no-such-system"]).contains("unknown system 'no-such-system'"));
    assert!(failure(&["solve", "forest:trees=4"]).contains("parameter of forest 'trees'"));
    assert!(failure(&["solve", "dc-motor"]).contains("continuous state"));
    assert!(
        failure(&[
            "solve",
            "random:states=30,actions=2",
            "--algorithm",
            "policy-search"
        ])
        .contains("too large")
    );
    assert!(failure(&["plan", "stochastic-cleaning-robot", "--hold", "2"]).contains("stochastic"));
    assert!(
        failure(&[
            "plan",
            "stochastic-cleaning-robot",
            "--lookahead",
            "sideways"
        ])
        .contains("closed-loop or open-loop")
    );
    assert!(
        failure(&["solve", "/nonexistent/model.npz", "--gamma", "0.9"]).contains("cannot open")
    );

    let dir = temp_dir("json");
    let malformed = dir.join("malformed.json");
    std::fs::write(
        &malformed,
        "{\"states\": 2, \"actions\": 1, \"transitions\": [",
    )
    .unwrap();
    let err = failure(&["solve", malformed.to_str().unwrap(), "--gamma", "0.9"]);
    assert!(
        err.contains("malformed.json") && err.contains("line"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_other_exact_solvers_print_their_solution() {
    // Gauss–Seidel value iteration on forest with MDPToolbox's threshold ε(1−γ)/γ on the span.
    let gs = json(&[
        "solve",
        "forest",
        "--algorithm",
        "gauss-seidel",
        "--stopping",
        "span",
        "--tolerance",
        "0.00111111111111",
        "--json",
    ]);
    assert_eq!(gs["algorithm"], "gauss-seidel");
    assert_eq!(gs["stopping"], "span");
    assert_eq!(gs["policy"], serde_json::json!(["wait", "wait", "wait"]));
    assert_eq!(gs["policy_indices"], serde_json::json!([0, 0, 0]));
    assert!((gs["v"][0].as_f64().unwrap() - 25.5833879767579).abs() < 1e-9);
    assert_eq!(gs["termination"], "converged");
    assert_eq!(
        gs["residuals"].as_array().unwrap().len() as u64,
        gs["iterations"].as_u64().unwrap()
    );
    assert!(gs["seconds"].is_number());

    let vi = json(&[
        "solve",
        "cleaning-robot",
        "--algorithm",
        "value-iteration",
        "--tolerance",
        "0",
        "--json",
    ]);
    assert_eq!(vi["v"], serde_json::json!([0.0, 1.0, 1.25, 2.5, 5.0, 0.0]));
    assert_eq!(vi["residuals"], serde_json::json!([5.0, 2.5, 0.75, 0.0]));
    assert_eq!(vi["stopping"], "sup-norm");

    let rvi = json(&[
        "solve",
        "forest",
        "--algorithm",
        "relative-value-iteration",
        "--tolerance",
        "0.01",
        "--json",
    ]);
    assert!((rvi["average_reward"].as_f64().unwrap() - 3.24).abs() < 1e-12);
    assert_eq!(
        (rvi["iterations"].clone(), rvi["reference_state"].clone()),
        (4.into(), 2.into())
    );

    let mpi = json(&[
        "solve",
        "forest",
        "--algorithm",
        "modified-policy-iteration",
        "--evaluation-sweeps",
        "10",
        "--json",
    ]);
    assert_eq!(mpi["evaluation_sweeps"], serde_json::json!([10, 10, 0]));
    assert!((mpi["v"][0].as_f64().unwrap() - 21.81408652334702).abs() < 1e-6);

    let fh = json(&[
        "solve",
        "forest",
        "--algorithm",
        "finite-horizon",
        "--horizon",
        "3",
        "--json",
    ]);
    assert_eq!(
        (fh["stages"].clone(), fh["evaluations"].clone()),
        (3.into(), 72.into())
    );
    assert_eq!(fh["stage_values"].as_array().unwrap().len(), 4);
    assert_eq!(fh["stage_values"][1], serde_json::json!([0.81, 3.24, 7.24]));
    assert_eq!(fh["stage_policy_indices"][2], serde_json::json!([0, 1, 0]));
    assert_eq!(
        fh["stage_policies"][2],
        serde_json::json!(["wait", "cut", "wait"])
    );
    assert!((fh["v"][2].as_f64().unwrap() - 9.9373).abs() < 1e-12);

    let out = rlcontrol(&[
        "solve",
        "forest",
        "--algorithm",
        "finite-horizon",
        "--horizon",
        "3",
        "--trace",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    for line in [
        "finite horizon: converged after 3 of 3 stages",
        "h2  wait    cut     wait",
        "V1  0.81    3.24    7.24",
        "cost: 72 function evaluations",
    ] {
        assert!(text.contains(line), "missing {line:?} in\n{text}");
    }
    let out = rlcontrol(&["solve", "forest", "--algorithm", "relative-value-iteration"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("average reward 3.24"), "{text}");

    // `list` names them with the command that runs them.
    let list = json(&["list", "--json"]);
    for name in [
        "value-iteration",
        "gauss-seidel",
        "modified-policy-iteration",
        "relative-value-iteration",
        "finite-horizon",
    ] {
        let entry = list["algorithms"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["name"] == name)
            .unwrap_or_else(|| panic!("{name} is not listed"));
        assert_eq!(entry["command"], "solve", "{name}");
    }
}

#[test]
fn undiscounted_models_are_solved_or_refused_by_name() {
    // γ = 1 is a valid model: Q-iteration converges on the robot, without a guarantee.
    let q = json(&["solve", "cleaning-robot", "--gamma", "1", "--json"]);
    assert_eq!(q["v"], serde_json::json!([0.0, 5.0, 5.0, 5.0, 5.0, 0.0]));
    assert!(q["error_bound"].is_null());
    let distance = failure(&[
        "solve",
        "cleaning-robot",
        "--gamma",
        "1",
        "--stopping",
        "distance",
    ]);
    assert!(distance.contains("distance-to-optimum"), "{distance}");
    let search = failure(&[
        "solve",
        "cleaning-robot",
        "--gamma",
        "1",
        "--algorithm",
        "policy-search",
    ]);
    assert!(search.contains("horizon"), "{search}");
    let cycling = failure(&[
        "solve",
        "cleaning-robot",
        "--gamma",
        "1",
        "--algorithm",
        "policy-iteration",
        "--evaluation",
        "exact",
        "--initial-policy",
        "0,1,0,1,1,0",
    ]);
    assert!(
        cycling.contains("singular") && cycling.contains("terminal state"),
        "{cycling}"
    );
}

#[test]
fn flags_that_do_not_apply_are_refused() {
    for (args, expected) in [
        (&["--algorithm", "finite-horizon"][..], "needs --horizon"),
        (
            &[
                "--algorithm",
                "finite-horizon",
                "--horizon",
                "2",
                "--tolerance",
                "1",
            ][..],
            "--tolerance does not apply",
        ),
        (
            &["--algorithm", "value-iteration", "--horizon", "2"][..],
            "--horizon applies to",
        ),
        (
            &["--algorithm", "q-iteration", "--stopping", "span"][..],
            "--stopping span does not apply",
        ),
        (
            &["--algorithm", "gauss-seidel", "--stopping", "distance"][..],
            "--stopping distance does not apply",
        ),
        (
            &["--algorithm", "policy-iteration", "--stopping", "residual"][..],
            "--stopping applies to",
        ),
        (
            &["--algorithm", "value-iteration", "--evaluation-sweeps", "3"][..],
            "--evaluation-sweeps applies to --algorithm modified-policy-iteration only",
        ),
        (
            &["--algorithm", "q-iteration", "--reference-state", "0"][..],
            "--reference-state applies to --algorithm relative-value-iteration only",
        ),
        (
            &["--algorithm", "gauss-seidel", "--initial-policy", "0"][..],
            "--initial-policy applies to --algorithm policy-iteration only",
        ),
    ] {
        let mut command = vec!["solve", "forest"];
        command.extend_from_slice(args);
        let err = failure(&command);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn export_never_overwrites() {
    let dir = temp_dir("export");
    let path = dir.join("robot.json");
    std::fs::write(&path, "precious").unwrap();
    let err = failure(&["export", "cleaning-robot", path.to_str().unwrap()]);
    assert!(err.contains("exists"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "precious");
    let fresh = dir.join("fresh.json");
    assert!(
        rlcontrol(&["export", "cleaning-robot", fresh.to_str().unwrap()])
            .status
            .success()
    );
    let v = json(&["solve", fresh.to_str().unwrap(), "--json"]);
    assert_eq!(v["v"], serde_json::json!([0.0, 1.0, 1.25, 2.5, 5.0, 0.0]));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn list_names_every_system() {
    let v = json(&["list", "--json"]);
    let names: Vec<&str> = v["systems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    for name in [
        "cleaning-robot",
        "gridworld",
        "forest",
        "random",
        "dc-motor",
        "pendulum",
        "car-on-hill",
        "mountain-car",
        "cart-pole",
        "acrobot",
        "double-integrator",
        "robot-arm",
    ] {
        assert!(names.contains(&name), "{name}");
    }
}

#[test]
fn the_krylov_evaluation_and_the_f32_gather_give_the_exact_answers() {
    let solve = |extra: &[&str]| {
        let mut args = vec!["solve", "random:states=300,seed=2", "--json"];
        args.extend_from_slice(extra);
        json(&args)
    };
    let exact = solve(&["--algorithm", "policy-iteration", "--evaluation", "exact"]);
    let krylov = solve(&["--algorithm", "policy-iteration", "--evaluation", "krylov"]);
    assert_eq!(krylov["policy"], exact["policy"]);
    let q = |v: &Value| -> Vec<f64> {
        v["q"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    let distance = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    assert!(distance(&q(&krylov), &q(&exact)) <= 1e-7);
    let double = solve(&[]);
    let single = solve(&["--single-precision-gather"]);
    assert_eq!(single["policy"], double["policy"]);
    assert!(distance(&q(&single), &q(&double)) <= 1e-7);
    assert!(
        failure(&[
            "solve",
            "cleaning-robot",
            "--algorithm",
            "policy-iteration",
            "--single-precision-gather"
        ])
        .contains("--single-precision-gather applies to --algorithm q-iteration only")
    );
}

#[test]
fn cross_entropy_fits_are_bit_identical_on_one_and_two_threads_and_reach_the_cars_optimum() {
    let fit = |threads: &str| {
        json(&[
            "--threads",
            threads,
            "fit",
            "dc-motor",
            "--algorithm",
            "cross-entropy",
            "--rbfs",
            "4",
            "--max-iterations",
            "15",
            "--json",
        ])
    };
    let (one, two) = (fit("1"), fit("2"));
    assert_eq!(one["return_from_x0"], two["return_from_x0"]);
    assert_eq!(one["mean_return"], two["mean_return"]);
    assert_eq!(one["iterations"], 15);
    assert_eq!(one["parameters"], 4 * 5);
    // From the bottom at rest the car reaches the top in 19 steps at the fewest (the
    // breadth-first search of `CarOnHill::optimal_return`, tested in the library): no policy
    // returns more than 0.95^18, and the searched RBF policy gets exactly that.
    let car = json(&[
        "fit",
        "car-on-hill",
        "--algorithm",
        "cross-entropy",
        "--json",
    ]);
    let value = car["return_from_x0"].as_f64().unwrap();
    assert!((value - 0.95f64.powi(18)).abs() < 1e-12, "{value}");
    assert!(
        failure(&["fit", "dc-motor", "--algorithm", "lspi", "--rbfs", "3"])
            .contains("--rbfs does not apply to lspi")
    );
    assert!(
        failure(&[
            "fit",
            "dc-motor",
            "--algorithm",
            "cross-entropy",
            "--samples",
            "10"
        ])
        .contains("--samples does not apply")
    );
}
