//! The command line against hostile input, one test per root cause: sizes refused before any
//! work, flags that take effect or are refused, values that overflow, files never overwritten
//! unasked and never left half written, and saved Q-tables that `learn --load` reads back.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

/// Runs the binary planning with 4 GiB of memory whatever the machine has, so that the sizes
/// refused are the same everywhere (and a test never takes a shared machine's memory).
fn rlcontrol(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(args)
        .env("RLCONTROL_MEMORY_LIMIT", "4G")
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = rlcontrol(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// The one-line error of a command that must fail, checked to mention every word.
fn refused(out: Output, what: &str, words: &[&str]) {
    assert!(!out.status.success(), "{what} succeeded");
    assert_ne!(out.status.code(), Some(101), "{what} panicked");
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(stderr.lines().count(), 1, "{what}: not one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{what}: {stderr}");
    for word in words {
        assert!(stderr.contains(word), "{what}: '{stderr}' lacks '{word}'");
    }
}

fn fails(args: &[&str], words: &[&str]) {
    refused(rlcontrol(args), &format!("{args:?}"), words);
}

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "rlcontrol-cli-robust-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn sizes_are_refused_before_any_work_with_what_they_would_need() {
    let too_large = ["is too large"];
    fails(
        &["solve", "forest:states=18446744073709551615"],
        &["states = 18446744073709551615"],
    );
    fails(
        &["solve", "random:states=10,actions=4611686018427387904"],
        &["states × actions × successors", "of memory"],
    );
    fails(
        &["solve", "gridworld:size=4294967296"],
        &["size = 4294967296"],
    );
    fails(
        &[
            "learn",
            "cleaning-robot",
            "--algorithm",
            "q-learning",
            "--trials",
            "1000000000000",
        ],
        &["runs × trials", "1000000000000", "of memory"],
    );
    fails(
        &[
            "plan",
            "dc-motor",
            "--expansions",
            "100000000",
            "--steps",
            "1",
        ],
        &["expansions = 100000000"],
    );
    fails(
        &["fit", "dc-motor", "--samples", "1000000000000"],
        &["samples = 1000000000000"],
    );
    fails(
        &["plan", "dc-motor", "--hold", "1000000000000"],
        &["hold = 1000000000000"],
    );
    fails(
        &["plan", "dc-motor", "--hold", "500", "--steps", "100"],
        &["hold = 500", "at most the 100 steps"],
    );
    // Approximators whose size is a product of flags: the dense system of LSTD-Q, the grid
    // of fuzzy Q-iteration, an ensemble of trees.
    fails(
        &["fit", "dc-motor", "--centres", "1000,1000"],
        &["parameters", "5000000"],
    );
    fails(
        &[
            "fit",
            "dc-motor",
            "--algorithm",
            "fuzzy-q-iteration",
            "--centres",
            "5000,5000",
        ],
        &["centres = 25000000"],
    );
    fails(
        &[
            "fit",
            "dc-motor",
            "--algorithm",
            "fitted-q-iteration",
            "--approximator",
            "extra-trees",
            "--trees",
            "1000000000",
        ],
        &["trees = 1000000000"],
    );
    // A 70-byte file claiming four billion states.
    let dir = scratch("sizes");
    let claim = dir.join("claim.json");
    std::fs::write(
        &claim,
        r#"{"states":4000000000,"actions":2,"gamma":0.9,"transitions":[]}"#,
    )
    .unwrap();
    fails(
        &["solve", text(&claim)],
        &["claim.json", "states × actions = 4000000000 × 2"],
    );
    let log = dir.join("log.csv");
    std::fs::write(
        &log,
        "state,action,reward,next_state,terminated,episode_end\n0,0,1,1,0,1\n",
    )
    .unwrap();
    fails(
        &[
            "learn",
            "--transitions",
            text(&log),
            "--states",
            "4294967296",
            "--actions",
            "4294967296",
            "--algorithm",
            "q-learning",
            "--alpha",
            "0.1",
            "--gamma",
            "0.9",
        ],
        &["states × actions = 4294967296 × 4294967296"],
    );
    // The memory the tool plans with can be capped for a shared machine.
    let capped = Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(["solve", "forest:states=100000"])
        .env("RLCONTROL_MEMORY_LIMIT", "1M")
        .output()
        .unwrap();
    refused(
        capped,
        "capped solve",
        &["states = 100000", "1.05 MB are available"],
    );
    fails(&["solve", "forest:states=999999999999"], &too_large);
    // Work without a bound: γ so close to 1 that policy search would run for days.
    fails(
        &[
            "solve",
            "forest:states=8,gamma=0.9999999",
            "--algorithm",
            "policy-search",
        ],
        &["max_backups"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_flag_takes_effect_or_is_refused() {
    fails(
        &["solve", "forest:states=3,states=5"],
        &["gives states twice"],
    );
    fails(
        &["plan", "dc-motor", "--actions", "1e300"],
        &["1e300 is outside [-10, 10]"],
    );
    fails(
        &["plan", "dc-motor", "--actions", "1,1"],
        &["1 is given twice"],
    );
    fails(
        &[
            "learn",
            "dc-motor",
            "--algorithm",
            "actor-critic",
            "--sigma",
            "nan",
        ],
        &["--sigma", "NaN", "a finite number"],
    );
    fails(
        &["solve", "cleaning-robot", "--tolerance", "-1"],
        &["tolerance = -1"],
    );
    fails(
        &["--threads", "0", "solve", "cleaning-robot"],
        &["--threads 0"],
    );
    fails(
        &[
            "learn",
            "dc-motor",
            "--algorithm",
            "approx-q-learning",
            "--load",
            "q.json",
        ],
        &["--load"],
    );
    fails(
        &[
            "learn",
            "cleaning-robot",
            "--algorithm",
            "q-learning",
            "--save",
            "q.txt",
        ],
        &["--save q.txt", ".json or .npz"],
    );
    // --evaluate learns nothing, so the learner's flags do not apply to it.
    let dir = scratch("flags");
    let saved = dir.join("q.json");
    json(&[
        "learn",
        "cleaning-robot",
        "--algorithm",
        "q-learning",
        "--trials",
        "5",
        "--save",
        text(&saved),
        "--json",
    ]);
    fails(
        &[
            "learn",
            "cleaning-robot",
            "--load",
            text(&saved),
            "--evaluate",
            "--trials",
            "3",
        ],
        &["--trials does not apply to --evaluate"],
    );
    fails(
        &["learn", "forest", "--load", text(&saved), "--evaluate"],
        &["6 states × 2 actions", "3 × 2"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn files_that_are_not_what_they_claim_are_refused() {
    let dir = scratch("files");
    // Text readers refuse what is not text at once (/dev/zero would never end).
    let zeros = dir.join("zeros.json");
    std::fs::write(&zeros, vec![0u8; 1 << 16]).unwrap();
    fails(&["solve", text(&zeros)], &["zeros.json", "not a text file"]);
    if Path::new("/dev/zero").exists() {
        fails(&["solve", "gridworld:map=/dev/zero"], &["not a text file"]);
    }
    // A model whose values overflow: refused, never "converged" on infinities.
    let big = dir.join("big.json");
    std::fs::write(
        &big,
        r#"{"states":1,"actions":1,"gamma":0.9,"transitions":[{"state":0,"action":0,"next":0,"reward":1e308}]}"#,
    )
    .unwrap();
    fails(
        &["solve", text(&big)],
        &["rewards up to 1e308", "gamma = 0.9"],
    );
    // A byte-order mark is accepted.
    let bom = dir.join("bom.json");
    std::fs::write(
        &bom,
        "\u{feff}{\"states\":1,\"actions\":1,\"gamma\":0.5,\"transitions\":[{\"state\":0,\"action\":0,\"next\":0,\"reward\":1}]}",
    )
    .unwrap();
    // V = 1/(1 − 0.5) = 2, to Q-iteration's tolerance.
    let v = json(&["solve", text(&bom), "--json"])["v"][0]
        .as_f64()
        .unwrap();
    assert!((v - 2.0).abs() < 1e-8, "{v}");
    // A next state beyond the 32-bit indices of the tables is the number the file gives.
    let far = dir.join("far.json");
    std::fs::write(
        &far,
        r#"{"states":2,"actions":1,"gamma":0.5,"transitions":[{"state":0,"action":0,"next":1099511627776,"reward":0},{"state":1,"action":0,"next":1,"reward":0}]}"#,
    )
    .unwrap();
    fails(
        &["solve", text(&far)],
        &["far.json", "next state 1099511627776 is out of range"],
    );
    // An array where the object belongs: what the file must hold, every key named.
    let array = dir.join("array.json");
    std::fs::write(&array, "[2, 1, 0.9, [], null, null, null, null, null, []]").unwrap();
    fails(
        &["solve", text(&array)],
        &[
            "array.json",
            "must hold a JSON object with the keys",
            "\"states\", \"actions\", \"transitions\"",
            "\"gamma\"",
            "\"expected_rewards\"",
            "not an array",
        ],
    );
    // An empty map path is named as such, not looked up as a file called "".
    fails(
        &["solve", "gridworld:map="],
        &["gridworld: map", "the path is empty"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plot_paths_of_unknown_formats_are_refused_before_anything_is_created() {
    let dir = scratch("plot-formats");
    for (command, name, plots) in [
        (["solve", "cleaning-robot"], "v.gif", "value.svg"),
        (["plan", "cleaning-robot"], "p.bmp", "trajectory.svg"),
    ] {
        let path = dir.join(name);
        let mut args = command.to_vec();
        args.extend(["--plot", text(&path)]);
        fails(
            &args,
            &[name, "not a supported plot format", ".svg, .png", plots],
        );
        assert!(!path.exists(), "{name} was created");
    }
    // fit's --plot is a directory of several plots: a file name is refused.
    let png = dir.join("q.png");
    fails(
        &["fit", "dc-motor", "--plot", text(&png)],
        &["q.png", "a directory is needed"],
    );
    assert!(!png.exists());
    // An existing directory receives the plots whatever its name.
    let dotted = dir.join("plots.d");
    std::fs::create_dir(&dotted).unwrap();
    json(&["solve", "cleaning-robot", "--plot", text(&dotted), "--json"]);
    assert!(dotted.join("value.svg").exists() && dotted.join("value.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn negative_numbers_reach_the_range_checks_of_their_flags() {
    let cases: [(&[&str], &[&str]); 10] = [
        (
            &["solve", "cleaning-robot", "--max-iterations", "-1"],
            &["--max-iterations = -1", "must be ≥ 1"],
        ),
        (
            &["fit", "dc-motor", "--ridge", "-1"],
            &["--ridge = -1", "must be ≥ 0"],
        ),
        (
            &["plan", "cleaning-robot", "--steps", "-3"],
            &["--steps = -3", "must be ≥ 0"],
        ),
        (
            &["run", "none.toml", "--seed", "-1"],
            &["--seed = -1", "must be ≥ 0"],
        ),
        (
            &[
                "learn",
                "dc-motor",
                "--algorithm",
                "approx-q-learning",
                "--centres",
                "-1,5",
            ],
            &["--centres = -1", "must be ≥ 1"],
        ),
        (
            &["fit", "dc-motor", "--samples", "-5"],
            &["--samples = -5", "must be ≥ 1"],
        ),
        (
            &[
                "fit",
                "dc-motor",
                "--algorithm",
                "cross-entropy",
                "--smoothing",
                "-0.5",
            ],
            &["--smoothing = -0.5", "(0, 1]"],
        ),
        (
            &["--threads", "-2", "list"],
            &["--threads = -2", "from 1 to 1024"],
        ),
        (
            &["solve", "cleaning-robot", "--max-iterations", "1.5"],
            &["--max-iterations = 1.5", "a whole number"],
        ),
        // The library's checks of the values it judges are reached too.
        (
            &[
                "learn",
                "cleaning-robot",
                "--algorithm",
                "q-learning",
                "--alpha",
                "-1",
            ],
            &["alpha", "= -1", "[0, 1]"],
        ),
    ];
    for (args, words) in cases {
        fails(args, words);
    }
}

#[test]
fn outputs_are_checked_first_and_never_overwritten_unasked() {
    let dir = scratch("outputs");
    let plot = dir.join("v.svg");
    std::fs::write(&plot, "earlier").unwrap();
    fails(
        &["solve", "cleaning-robot", "--plot", text(&plot)],
        &["v.svg exists", "--overwrite"],
    );
    assert_eq!(std::fs::read_to_string(&plot).unwrap(), "earlier");
    let out = rlcontrol(&[
        "solve",
        "cleaning-robot",
        "--plot",
        text(&plot),
        "--overwrite",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    // A plot into a directory that does not exist is refused before the solve.
    let nowhere = dir.join("nowhere").join("v.svg");
    fails(
        &["solve", "cleaning-robot", "--plot", text(&nowhere)],
        &["nowhere", "does not exist"],
    );
    // The path of --save is checked before the learning starts.
    let absent = dir.join("absent").join("q.json");
    fails(
        &[
            "learn",
            "cleaning-robot",
            "--algorithm",
            "q-learning",
            "--save",
            text(&absent),
        ],
        &["absent", "does not exist"],
    );
    // Two experiments of the same file name in one output folder: refused before any work.
    for sub in ["a", "b"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
        std::fs::write(dir.join(sub).join("exp.toml"), EXPERIMENT).unwrap();
    }
    let out = dir.join("out");
    fails(
        &[
            "run",
            text(&dir.join("a/exp.toml")),
            text(&dir.join("b/exp.toml")),
            "--out",
            text(&out),
        ],
        &["two experiments would write into"],
    );
    assert!(!out.join("exp").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every command that writes a named file keeps an existing one unless `--overwrite`, checks
/// that before any work, and with `--overwrite` replaces it whole.
#[test]
fn named_outputs_are_replaced_only_with_overwrite() {
    let dir = scratch("overwrite");
    let model = dir.join("forest.json");
    std::fs::write(&model, "earlier").unwrap();
    fails(
        &["export", "forest:states=3", text(&model)],
        &["forest.json", "exists"],
    );
    assert_eq!(std::fs::read_to_string(&model).unwrap(), "earlier");
    let exported = rlcontrol(&["export", "forest:states=3", text(&model), "--overwrite"]);
    assert!(exported.status.success());
    let solved = json(&["solve", text(&model), "--json"]);
    assert_eq!(solved["q"].as_array().unwrap().len(), 3);

    let saved = dir.join("q.json");
    std::fs::write(&saved, "earlier").unwrap();
    let learn = |extra: &[&str]| {
        let mut args = vec![
            "learn",
            "cleaning-robot",
            "--algorithm",
            "q-learning",
            "--trials",
            "50",
            "--save",
            text(&saved),
        ];
        args.extend_from_slice(extra);
        rlcontrol(&args)
    };
    refused(
        learn(&[]),
        "learn --save over a file",
        &["q.json", "exists"],
    );
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), "earlier");
    assert!(learn(&["--overwrite"]).status.success());
    let table: Value = serde_json::from_str(&std::fs::read_to_string(&saved).unwrap()).unwrap();
    assert_eq!(table["states"], 6);
    // clap refuses --overwrite without --save (its usage message spans several lines).
    let alone = rlcontrol(&["learn", "cleaning-robot", "--overwrite"]);
    assert_eq!(alone.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&alone.stderr).contains("--save"));

    let samples = dir.join("samples.csv");
    std::fs::write(&samples, "earlier").unwrap();
    let fit = |extra: &[&str]| {
        let mut args = vec![
            "fit",
            "dc-motor",
            "--algorithm",
            "lspi",
            "--samples",
            "200",
            "--ridge",
            "0.001",
            "--save-samples",
            text(&samples),
        ];
        args.extend_from_slice(extra);
        rlcontrol(&args)
    };
    refused(
        fit(&[]),
        "fit --save-samples over a file",
        &["samples.csv", "exists"],
    );
    assert_eq!(std::fs::read_to_string(&samples).unwrap(), "earlier");
    assert!(fit(&["--overwrite"]).status.success());
    assert_eq!(
        std::fs::read_to_string(&samples).unwrap().lines().count(),
        201
    );
    fails(
        &["fit", "dc-motor", "--overwrite"],
        &["--overwrite", "--plot", "--save-samples"],
    );
    // No temporary file is left beside the replaced ones.
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["forest.json", "q.json", "samples.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// scikit-learn's `min_samples_leaf` for extra-trees takes effect, and is refused elsewhere.
#[test]
fn min_samples_leaf_takes_effect_for_extra_trees_only() {
    let fit = |leaf: &str| {
        json(&[
            "fit",
            "dc-motor",
            "--algorithm",
            "fitted-q-iteration",
            "--approximator",
            "extra-trees",
            "--samples",
            "300",
            "--trees",
            "3",
            "--max-iterations",
            "2",
            "--min-samples-leaf",
            leaf,
            "--json",
        ])["residuals"]
            .clone()
    };
    assert_eq!(fit("1"), fit("1"));
    assert_ne!(fit("1"), fit("40"));
    fails(
        &[
            "fit",
            "dc-motor",
            "--algorithm",
            "lspi",
            "--min-samples-leaf",
            "2",
        ],
        &["--min-samples-leaf"],
    );
    fails(
        &[
            "fit",
            "dc-motor",
            "--algorithm",
            "fitted-q-iteration",
            "--approximator",
            "extra-trees",
            "--min-samples-leaf",
            "0",
        ],
        &["min_samples_leaf"],
    );
}

/// K beyond the samples is a local fit over all of them (no work beyond sorting them once
/// per query): the same fit as K = the number of samples.
#[test]
fn more_neighbours_than_samples_fit_all_of_them() {
    let fit = |k: &str| {
        let mut out = json(&[
            "fit",
            "dc-motor",
            "--algorithm",
            "fitted-q-iteration",
            "--approximator",
            "llr",
            "--samples",
            "100",
            "--max-iterations",
            "5",
            "--neighbours",
            k,
            "--json",
        ]);
        let fields = out.as_object_mut().unwrap();
        fields.remove("fit_seconds");
        fields.remove("seconds");
        fields.remove("approximator");
        out
    };
    assert_eq!(fit("1000000000"), fit("100"));
}

const EXPERIMENT: &str = r#"
system = "cleaning-robot"
runs = 4
trials = 20000
seed = 1
max_steps = 100
[algorithm]
kind = "q-learning"
"#;

/// The names of the files under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(files_under(&path));
        } else {
            found.push(path);
        }
    }
    found
}

#[test]
fn an_interrupted_run_leaves_complete_files_only() {
    let dir = scratch("interrupt");
    let file = dir.join("long.toml");
    std::fs::write(&file, EXPERIMENT).unwrap();
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(["run", text(&file), "--out", text(&out)])
        .env("RLCONTROL_MEMORY_LIMIT", "4G")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // Ctrl-C: the runs stop after their current trial and what was learned is written.
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    assert_ne!(status.code(), Some(101), "the run panicked");
    // Whenever the signal came, no file is half written and no temporary file is left.
    let written = if out.exists() {
        files_under(&out)
    } else {
        Vec::new()
    };
    for path in &written {
        let name = path.file_name().unwrap().to_string_lossy();
        // Neither a temporary file nor a staging directory (`.rlcontrol-tmp-…/`) is left.
        let relative = path
            .strip_prefix(&out)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(
            !relative.contains("tmp-"),
            "temporary file left: {relative}"
        );
        if name == "runs.csv" {
            let text = std::fs::read_to_string(path).unwrap();
            assert!(text.ends_with('\n'), "runs.csv ends mid-line");
            let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
            assert!(widths.windows(2).all(|w| w[0] == w[1]), "ragged runs.csv");
        }
        if name == "summary.json" {
            let _: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap())
                .expect("summary.json is complete JSON");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_saved_q_table_is_evaluated_and_learned_from_by_learn_load() {
    let dir = scratch("load");
    let saved = dir.join("q.json");
    let learned = json(&[
        "learn",
        "cleaning-robot",
        "--algorithm",
        "q-learning",
        "--trials",
        "30",
        "--seed",
        "3",
        "--save",
        text(&saved),
        "--json",
    ]);
    // --evaluate reads the table back and measures it as the learning run did.
    let evaluated = json(&[
        "learn",
        "cleaning-robot",
        "--load",
        text(&saved),
        "--evaluate",
        "--json",
    ]);
    assert_eq!(evaluated["q"], learned["q"]);
    assert_eq!(
        evaluated["q_error"],
        *learned["q_error"].as_array().unwrap().last().unwrap()
    );
    assert_eq!(
        evaluated["wrong_actions"].as_f64(),
        learned["wrong_actions"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
    );
    // Learning from it with α = 0 learns nothing: saved again, it is the same file.
    let again = dir.join("again.json");
    json(&[
        "learn",
        "cleaning-robot",
        "--algorithm",
        "q-learning",
        "--alpha",
        "0",
        "--trials",
        "5",
        "--load",
        text(&saved),
        "--save",
        text(&again),
        "--json",
    ]);
    assert_eq!(
        std::fs::read(&again).unwrap(),
        std::fs::read(&saved).unwrap()
    );
    // With α > 0 it goes on from the table (npz too).
    let npz = dir.join("q.npz");
    json(&[
        "learn",
        "cleaning-robot",
        "--algorithm",
        "sarsa",
        "--trials",
        "5",
        "--save",
        text(&npz),
        "--json",
    ]);
    let continued = json(&[
        "learn",
        "cleaning-robot",
        "--algorithm",
        "sarsa",
        "--trials",
        "5",
        "--load",
        text(&npz),
        "--json",
    ]);
    assert_eq!(continued["trials"], 5);
    fails(
        &[
            "learn",
            "cleaning-robot",
            "--algorithm",
            "dyna-q",
            "--load",
            text(&saved),
        ],
        &["dyna-q cannot start from a saved Q-table"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
