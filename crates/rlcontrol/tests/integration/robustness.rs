//! Hostile input, one test per root cause: sizes checked before they are used, readers that
//! bound what they read, settings rejected with their name and a readable range, numerics that
//! end as diverged instead of converged, output paths checked before the work, saved
//! Q-tables that a learner goes on from; and property tests that random specifications and
//! random bytes fed to every reader never panic.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use proptest::prelude::*;
use rlcontrol::data::Samples;
use rlcontrol::dp::{FiniteHorizon, OptimisticPlanning, PolicySearch, ValueIteration};
use rlcontrol::experiment::{Experiment, TabularAlgorithm, TabularExperiment};
use rlcontrol::files::{
    check_new_file, parse_json, read_json, read_mdp, read_npz_from, read_q_table, read_samples,
    read_text, read_transitions, write_q_table,
};
use rlcontrol::mdp::{DiscreteActions, FiniteMdp, TransitionTable};
use rlcontrol::memory::{self, Size};
use rlcontrol::prelude::*;
use rlcontrol::systems::{DcMotor, Gridworld, build_system, cleaning_robot, forest, random_mdp};
use rlcontrol::td::QLearning;
use rlcontrol::{ModelError, explore::Schedule as S};

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rlcontrol-robust-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn message<T: std::fmt::Debug>(result: Result<T>) -> (Error, String) {
    let error = result.expect_err("expected an error");
    let text = error.to_string();
    assert!(!text.contains('\n'), "not one line: {text}");
    (error, text)
}

/// The error is a size refusal naming `what`, with the memory it would need.
fn assert_too_large<T: std::fmt::Debug>(result: Result<T>, what: &str) {
    let (error, text) = message(result);
    let error = match error {
        Error::InFile { source, .. } => *source,
        other => other,
    };
    assert!(matches!(error, Error::TooLarge { .. }), "{error:?}");
    assert!(
        text.contains(what) && text.contains("is too large"),
        "{text}"
    );
}

#[test]
fn sizes_from_users_and_files_are_checked_before_anything_is_allocated() {
    // Counts that wrapped, panicked or aborted before: each is a TooLarge naming the setting.
    assert_too_large(
        forest(usize::MAX, 4.0, 2.0, 0.1, 0.9),
        "states = 18446744073709551615",
    );
    assert_too_large(forest(999_999_999_999, 4.0, 2.0, 0.1, 0.9), "states");
    assert_too_large(
        random_mdp(10, 1 << 62, 8, 0, 0.9),
        "states × actions × successors",
    );
    assert_too_large(Gridworld::open_room(1 << 32), "size = 4294967296");
    assert_too_large(QTable::try_zeros(1 << 32, 1 << 32), "states × actions");
    let (_, text) = message(QTable::try_zeros(1 << 32, 1 << 32));
    assert!(
        text.contains("of memory") && text.contains("available"),
        "{text}"
    );
    assert_too_large(
        parse_json(
            r#"{"states":4000000000,"actions":2,"gamma":0.9,"transitions":[]}"#,
            None,
        ),
        "states × actions = 4000000000 × 2",
    );
    // Runs × trials of an experiment, samples, a planning tree, the stages of a horizon.
    let experiment = TabularExperiment {
        runs: 1_000_000_000,
        ..Experiment::from_toml(EXPERIMENT).map(tabular).unwrap()
    };
    assert_too_large(experiment.check(), "runs × trials = 1000000000 × 50");
    let motor = DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0]).unwrap();
    assert_too_large(
        Samples::uniform(&motor, 1_000_000_000_000, 1),
        "samples = 1000000000000",
    );
    let planner = OptimisticPlanning {
        expansions: usize::MAX / 2,
        hold: 1,
    };
    assert_too_large(planner.decide(&motor, &[0.0, 0.0]), "expansions");
    let stages = FiniteHorizon {
        horizon: 1 << 60,
        ..FiniteHorizon::default()
    };
    assert_too_large(stages.solve(&cleaning_robot()), "horizon");
    // The rollout of an online experiment's evaluation.
    let rollout = r#"
system = "dc-motor"
actions = [-10, 0, 10]
trials = 10
max_steps = 100
evaluation_steps = 1000000000000
[algorithm]
kind = "approx-q-learning"
[approximator]
kind = "triangular"
centres = [5, 5]
"#;
    assert_too_large(
        Experiment::from_toml(rollout),
        "evaluation_steps = 1000000000000",
    );
    // An estimate that fits is no error, and the sizes are checked products.
    assert!(memory::ensure("x", 1, Size::of(1000, 8)).is_ok());
    assert_eq!(
        Size::of(usize::MAX, usize::MAX).times(usize::MAX).get(),
        None
    );
}

fn tabular(experiment: Experiment) -> TabularExperiment {
    match experiment {
        Experiment::Tabular(e) => e,
        other => panic!("not tabular: {other:?}"),
    }
}

const EXPERIMENT: &str = r#"
system = "cleaning-robot"
runs = 3
trials = 50
[algorithm]
kind = "q-learning"
"#;

/// A stored (uncompressed) `.npz` of float64 arrays `(name, shape, data)`; the headers say
/// `shape` whatever the data holds.
fn npz_of(arrays: &[(&str, &str, Vec<u8>)]) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, shape, data) in arrays {
        let dictionary =
            format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}\n");
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        npy.extend_from_slice(&(dictionary.len() as u16).to_le_bytes());
        npy.extend_from_slice(dictionary.as_bytes());
        npy.extend_from_slice(data);
        zip.start_file(format!("{name}.npy"), options).unwrap();
        zip.write_all(&npy).unwrap();
    }
    zip.finish().unwrap().into_inner()
}

/// A one-state model whose array `name` (`P` or `R`) has a header claiming `shape`, with
/// `data` bytes after it.
fn npz_with_header(name: &str, shape: &str, data: usize) -> Vec<u8> {
    let (p, r) = (1.0f64.to_le_bytes().to_vec(), 0.0f64.to_le_bytes().to_vec());
    let claim = vec![0u8; data];
    if name == "P" {
        npz_of(&[("P", shape, claim), ("R", "(1, 1)", r)])
    } else {
        npz_of(&[("P", "(1, 1, 1)", p), ("R", shape, claim)])
    }
}

#[test]
fn readers_bound_what_they_read() {
    // An .npz header claiming 10^12 numbers in a 600-byte file is refused before reading.
    let archive = npz_with_header("P", "(1, 1000000, 1000000)", 64);
    let (_, text) = message(read_npz_from(Cursor::new(archive), Some(0.9)));
    assert!(
        text.contains("array 'P' claims shape (1, 1000000, 1000000) (8 TB)")
            && text.contains("archive holds"),
        "{text}"
    );
    // A number a file holds is reported as it is, not saturated to the largest integer.
    let terminal = npz_of(&[
        ("P", "(1, 1, 1)", 1.0f64.to_le_bytes().to_vec()),
        ("R", "(1, 1)", 0.0f64.to_le_bytes().to_vec()),
        ("terminal", "(1,)", 1e300f64.to_le_bytes().to_vec()),
    ]);
    let (_, text) = message(read_npz_from(Cursor::new(terminal), Some(0.9)));
    assert!(
        text.contains("'terminal' holds 1e300, not a state index"),
        "{text}"
    );
    let dir = scratch("bounds");
    // /dev/zero, or any file of NUL bytes, is not text: refused at its first block.
    let zeros = dir.join("zeros.json");
    std::fs::write(&zeros, vec![0u8; 1 << 20]).unwrap();
    for (what, result) in [
        ("json", read_json(&zeros, None).map(|_| ())),
        ("toml", read_text(&zeros).map(|_| ())),
        ("q-table", read_q_table(&zeros).map(|_| ())),
    ] {
        let (_, text) = message(result);
        assert!(
            text.contains("not a text file") && text.contains("offset 0"),
            "{what}: {text}"
        );
    }
    let csv = dir.join("zeros.csv");
    std::fs::write(&csv, vec![0u8; 1 << 20]).unwrap();
    let (_, text) = message(read_transitions(&csv, 2, 2));
    assert!(text.contains("not a text file"), "{text}");
    let (_, text) = message(read_samples(&csv, &[0.0]));
    assert!(text.contains("not a text file"), "{text}");
    if Path::new("/dev/zero").exists() {
        let (_, text) = message(Gridworld::from_file("/dev/zero"));
        assert!(text.contains("not a text file"), "{text}");
    }
    // A file longer than the limit is refused before it is read whole.
    let long = dir.join("long.txt");
    std::fs::write(&long, vec![b' '; 5000]).unwrap();
    assert_too_large(
        memory::read_bounded(&long, 4096, "the limit", true),
        "long.txt",
    );
    // A byte-order mark is accepted by the JSON and map readers, as by CSV and TOML.
    let bom = dir.join("bom.json");
    let model = r#"{"states": 1, "actions": 1, "gamma": 0.5,
        "transitions": [{"state": 0, "action": 0, "next": 0, "reward": 1}]}"#;
    std::fs::write(&bom, format!("\u{feff}{model}")).unwrap();
    assert_eq!(read_mdp(&bom, None).unwrap().num_states(), 1);
    assert_eq!(Gridworld::parse("\u{feff}S.G\n").unwrap().width(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn settings_are_refused_with_their_name_and_a_readable_range() {
    // A key given twice is an error, not "the last one wins".
    let (_, text) = message(build_system("forest:states=3,states=5"));
    assert!(text.contains("gives states twice"), "{text}");
    // Actions outside the system's range, not finite, or given twice.
    for (actions, words) in [
        (vec![1e300], "1e300 is outside [-10, 10]"),
        (vec![f64::NAN], "NaN is not a finite value"),
        (vec![1.0, 1.0], "1 is given twice"),
    ] {
        let (error, text) = message(DiscreteActions::new(DcMotor::default(), actions));
        assert!(matches!(error, Error::InvalidSetting { .. }), "{error:?}");
        assert!(text.contains("actions") && text.contains(words), "{text}");
    }
    // An unbounded range reads as such, never as the 309 digits of f64::MAX.
    let (_, text) = message(S::constant(f64::NAN).check("sigma", 0.0, f64::MAX));
    assert!(
        text.contains("sigma") && text.contains("a finite number ≥ 0"),
        "{text}"
    );
    assert!(text.len() < 80, "{text}");
    // Rejected values are printed exactly and compactly.
    let (_, text) = message(
        QIteration {
            tolerance: -1e300,
            ..QIteration::default()
        }
        .check(),
    );
    assert!(text.contains("tolerance = -1e300"), "{text}");
    // A NaN reference of an online experiment.
    let online = r#"
system = "dc-motor"
actions = [-10, 0, 10]
trials = 10
max_steps = 100
reference = { kind = "return", value = nan }
[algorithm]
kind = "approx-q-learning"
[approximator]
kind = "triangular"
centres = [5, 5]
"#;
    let (_, text) = message(Experiment::from_toml(online));
    assert!(text.contains("reference value = NaN"), "{text}");
    // Work without a bound: a horizon of 2·10⁸ steps over every policy of a cyclic model.
    let cycle = forest(8, 4.0, 2.0, 0.1, 0.9999999).unwrap();
    let (_, text) = message(PolicySearch::default().solve(&cycle));
    assert!(text.contains("max_backups"), "{text}");
}

#[test]
fn values_that_overflow_end_as_diverged_never_as_converged() {
    // A discounted model whose values would overflow is refused up front.
    let mut table = TransitionTable::new(1, 1);
    table.push_row([(0, 1.0, 1e308)]);
    let (error, text) = message(FiniteMdp::new(table.clone(), 0.9));
    assert!(
        matches!(
            error,
            Error::InvalidModel(ModelError::ValuesOverflow { .. })
        ),
        "{error:?}"
    );
    assert!(
        text.contains("rewards up to 1e308") && text.contains("gamma = 0.9"),
        "{text}"
    );
    // Undiscounted, the values grow by 1e307 per sweep until they overflow: the solvers say
    // diverged and keep the last finite iterate.
    let mut table = TransitionTable::new(1, 1);
    table.push_row([(0, 1.0, 1e307)]);
    let undiscounted = FiniteMdp::new(table, 1.0).unwrap();
    let q = QIteration {
        max_iterations: 100,
        ..QIteration::default()
    }
    .solve(&undiscounted)
    .unwrap();
    assert_eq!(q.termination, Termination::Diverged);
    assert!(q.q.get(0, 0).is_finite() && q.q.get(0, 0) > 1e308);
    assert!(q.residuals.iter().all(|r| r.is_finite()));
    let v = ValueIteration {
        max_iterations: 100,
        ..ValueIteration::default()
    }
    .solve(&undiscounted)
    .unwrap();
    assert_eq!(v.termination, Termination::Diverged);
    assert!(v.v[0].is_finite());
    // Distances never hide a NaN.
    assert!(rlcontrol::numeric::max_distance(&[0.0, f64::NAN], &[0.0, 0.0]).is_nan());
}

#[test]
fn output_paths_are_checked_before_the_work_and_nothing_is_overwritten() {
    let dir = scratch("outputs");
    let (_, text) = message(check_new_file(&dir.join("absent").join("q.json")));
    assert!(text.contains("does not exist"), "{text}");
    let q = dir.join("q.json");
    assert!(check_new_file(&q).is_ok());
    // The probe leaves nothing behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    write_q_table(&QTable::zeros(2, 2), &q).unwrap();
    let (_, text) = message(check_new_file(&q));
    assert!(text.contains("not overwritten"), "{text}");
    let (_, text) = message(write_q_table(&QTable::zeros(2, 2), &q));
    assert!(text.contains("not overwritten"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_saved_q_table_is_loaded_and_learning_goes_on_from_it() {
    let robot = cleaning_robot();
    let experiment = tabular(Experiment::from_toml(EXPERIMENT).unwrap());
    let first = experiment.solve(&robot).unwrap();
    let learned = &first.runs[0].final_q;
    let dir = scratch("load");
    for name in ["q.json", "q.npz"] {
        let path = dir.join(name);
        write_q_table(learned, &path).unwrap();
        let loaded = read_q_table(&path).unwrap();
        assert_eq!(&loaded, learned, "{name}");
        // With α = 0 nothing is learned: every run ends where the table started.
        let frozen = TabularExperiment {
            algorithm: TabularAlgorithm::QLearning(QLearning {
                alpha: S::constant(0.0),
                ..QLearning::default()
            }),
            ..experiment.clone()
        };
        let result = frozen.run_from(&robot, &loaded, &mut NoObserver).unwrap();
        assert!(result.runs.iter().all(|r| &r.final_q == learned));
        // Its distance to Q* is that of the saved table after every trial.
        let distance = learned.max_distance(&result.q_star);
        assert!(result.runs[0].q_error.iter().all(|&e| e == distance));
    }
    // Starting from the table of zeros is starting afresh, bit for bit: the table is where
    // learning starts, and nothing else changes.
    let afresh = experiment
        .run_from(&robot, &QTable::zeros(6, 2), &mut NoObserver)
        .unwrap();
    assert_eq!(afresh.runs, first.runs);
    let more = experiment
        .run_from(&robot, learned, &mut NoObserver)
        .unwrap();
    assert_ne!(more.runs, first.runs);
    // A table of another model, or a learner that keeps more than Q, is refused.
    let (_, text) = message(experiment.run_from(&robot, &QTable::zeros(3, 2), &mut NoObserver));
    assert!(
        text.contains("3 × 2 values") && text.contains("6 states"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Writes `bytes` to `dir/name` and returns the path.
fn file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `name:key=value` strings of known names, keys and any values never panic.
    #[test]
    fn system_specifications_never_panic(
        name in prop::sample::select(vec![
            "forest", "random", "gridworld", "cleaning-robot", "stochastic-cleaning-robot",
            "dc-motor", "pendulum", "nothing",
        ]),
        pairs in prop::collection::vec(
            (
                prop::sample::select(vec![
                    "states", "actions", "successors", "seed", "gamma", "p", "r1", "r2",
                    "size", "reward", "success", "stay", "model", "substeps", "map", "x",
                ]),
                prop_oneof![
                    Just("0".to_string()), Just("-1".to_string()), Just("nan".to_string()),
                    Just("1e308".to_string()), Just("18446744073709551615".to_string()),
                    Just("4294967296".to_string()), Just("".to_string()),
                    "[0-9]{1,3}", "[a-z=,:]{0,6}",
                ],
            ),
            0..4,
        ),
    ) {
        let spec = pairs
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",");
        let _ = build_system(&format!("{name}:{spec}"));
    }

    /// Random bytes fed to every reader never panic (errors are fine).
    #[test]
    fn random_bytes_never_panic_a_reader(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_json(&text, Some(0.9));
        let _ = Experiment::from_toml(&text);
        let _ = Gridworld::parse(&text);
        let _ = read_npz_from(Cursor::new(bytes.clone()), Some(0.9));
        let dir = std::env::temp_dir().join(format!("rlcontrol-robust-{}-bytes", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let _ = read_transitions(file(&dir, "log.csv", &bytes), 3, 2);
        let _ = read_transitions(file(&dir, "log.npz", &bytes), 3, 2);
        let _ = read_samples(file(&dir, "samples.csv", &bytes), &[0.0, 1.0]);
        let _ = read_samples(file(&dir, "samples.npz", &bytes), &[0.0, 1.0]);
        let _ = read_q_table(file(&dir, "q.json", &bytes));
        let _ = read_q_table(file(&dir, "q.npz", &bytes));
        let _ = read_mdp(file(&dir, "m.json", &bytes), None);
    }

    /// Well-formed text with random numbers in the places readers trust: headers and counts.
    #[test]
    fn random_counts_and_shapes_never_panic(
        states in any::<u64>(),
        actions in any::<u64>(),
        dims in prop::collection::vec(any::<u32>(), 0..4),
    ) {
        let json = format!(r#"{{"states":{states},"actions":{actions},"gamma":0.9,"transitions":[{{"state":0,"action":0,"next":0,"reward":1}}]}}"#);
        let _ = parse_json(&json, None);
        let shape = format!("({})", dims.iter().map(|d| format!("{d},")).collect::<String>());
        let _ = read_npz_from(Cursor::new(npz_with_header("P", &shape, 64)), Some(0.9));
        let _ = read_npz_from(Cursor::new(npz_with_header("R", &shape, 16)), Some(0.9));
    }
}
