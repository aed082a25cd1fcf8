//! Files of the learning side of `rlcontrol::files`: logged transitions (CSV and `.npz`) and
//! saved Q-tables (JSON and `.npz`).
//!
//! Every test works in its own directory under the system temporary directory, removed when
//! the test ends (also when it fails).

use std::fs::File;
use std::path::{Path, PathBuf};

use ndarray::{Array1, Array2, array};
use ndarray_npy::NpzWriter;
use rlcontrol::data::LoggedTransition;
use rlcontrol::files::{read_q_table, read_transitions, write_q_table, write_transitions_csv};
use rlcontrol::tabular::QTable;

/// A scratch directory, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "rlcontrol-learning-files-{}-{test}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the scratch directory");
        Scratch(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Writes `text` into a new file `name` and returns its path.
    fn text(&self, name: &str, text: &str) -> PathBuf {
        let path = self.file(name);
        std::fs::write(&path, text).expect("write a test file");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Writes the named arrays into a `.npz` (compressed or not).
macro_rules! npz {
    ($path:expr, compressed = $compressed:expr, $($name:literal => $array:expr),* $(,)?) => {{
        let file = File::create(&$path).unwrap();
        let mut writer = if $compressed {
            NpzWriter::new_compressed(file)
        } else {
            NpzWriter::new(file)
        };
        $(writer.add_array($name, &$array).unwrap();)*
        writer.finish().unwrap();
    }};
}

/// The error of `result`, as text; fails if it is `Ok`.
fn error_text<T: std::fmt::Debug>(result: rlcontrol::Result<T>) -> String {
    match result {
        Ok(value) => panic!("expected an error, got {value:?}"),
        Err(e) => e.to_string(),
    }
}

/// Checks that `message` is one line, starts with the path and mentions every word.
fn assert_mentions(message: &str, path: &Path, words: &[&str]) {
    let path = path.display().to_string();
    assert!(
        message.starts_with(&format!("{path}: ")),
        "'{message}' does not start with '{path}: '"
    );
    assert!(!message.contains('\n'), "'{message}' is not one line");
    for word in words {
        assert!(
            message.contains(word),
            "'{message}' does not mention '{word}'"
        );
    }
}

fn t(
    state: usize,
    action: usize,
    reward: f64,
    next_state: usize,
    terminated: bool,
    episode_end: bool,
    next_action: Option<usize>,
) -> LoggedTransition {
    LoggedTransition {
        state: state as u32,
        action: action as u32,
        reward,
        next_state: next_state as u32,
        terminated,
        episode_end,
        next_action: next_action.map(|u| u as u32),
    }
}

/// Two episodes on 4 states × 2 actions: one terminated, one cut by a time limit; rewards that
/// are hard to print exactly.
fn episodes() -> Vec<LoggedTransition> {
    vec![
        t(0, 1, 1e-300, 1, false, false, Some(1)),
        t(1, 1, -0.0, 2, false, false, Some(0)),
        t(2, 0, 0.1 + 0.2, 1, false, false, None),
        t(1, 1, 12345.678901234567, 3, true, true, None),
        t(2, 0, 3.9661064030103885, 2, false, false, Some(1)),
        t(2, 1, -1.7976931348623157e308, 0, false, true, Some(0)),
        t(0, 0, 5e-324, 0, false, true, None),
    ]
}

/// `a == b` with rewards compared bit for bit.
fn assert_same_transitions(a: &[LoggedTransition], b: &[LoggedTransition]) {
    assert_eq!(a, b);
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.reward.to_bits(), y.reward.to_bits(), "{x:?} vs {y:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Transitions: round trips

#[test]
fn transitions_round_trip_through_csv_exactly() {
    let scratch = Scratch::new("transitions-csv-round-trip");
    let path = scratch.file("log.csv");
    let log = episodes();
    write_transitions_csv(&path, &log).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("state,action,reward,next_state,terminated,episode_end,next_action")
    );
    assert_eq!(lines.next(), Some("0,1,1e-300,1,0,0,1"));
    assert_eq!(lines.next(), Some("1,1,-0.0,2,0,0,0"));
    assert_eq!(lines.next(), Some("2,0,0.30000000000000004,1,0,0,"));
    let back = read_transitions(&path, 4, 2).unwrap();
    assert_same_transitions(&back, &log);
    assert!(back[1].reward.is_sign_negative());

    // An empty log is a header only, and reads back empty.
    let empty = scratch.file("empty.csv");
    write_transitions_csv(&empty, &[]).unwrap();
    assert_eq!(read_transitions(&empty, 4, 2).unwrap(), vec![]);
}

#[test]
fn csv_columns_in_any_order_with_or_without_next_action() {
    let scratch = Scratch::new("transitions-csv-order");
    // Columns shuffled, spaces around fields, flags in every accepted spelling, integral floats
    // (as pandas writes them), an empty next_action, a byte-order mark and an empty line.
    let path = scratch.text(
        "shuffled.csv",
        "\u{feff}episode_end, next_action ,reward,terminated,next_state,action,state\n\
         0,1,0.5,0,1,1,0\n\
         \n\
         FALSE,0.0,-2,false,2,1.0,1\n\
         True,,7,TRUE,3,0,2\n\
         1,1,0.25,0.0,0,1,3\n",
    );
    assert_eq!(
        read_transitions(&path, 4, 2).unwrap(),
        vec![
            t(0, 1, 0.5, 1, false, false, Some(1)),
            t(1, 1, -2.0, 2, false, false, Some(0)),
            t(2, 0, 7.0, 3, true, true, None),
            t(3, 1, 0.25, 0, false, true, Some(1)),
        ]
    );

    // Without the optional column every next_action is None.
    let path = scratch.text(
        "no_next_action.csv",
        "reward,state,action,next_state,episode_end,terminated\n\
         1.5,0,0,1,0,0\n\
         -1e-3,1,1,3,1,1\n",
    );
    assert_eq!(
        read_transitions(&path, 4, 2).unwrap(),
        vec![
            t(0, 0, 1.5, 1, false, false, None),
            t(1, 1, -1e-3, 3, true, true, None),
        ]
    );

    // "-0" keeps its sign, quoted fields are fields.
    let path = scratch.text(
        "quoted.csv",
        "state,action,reward,next_state,terminated,episode_end\n\"0\",\"1\",-0,\"0\",\"0\",\"0\"\n",
    );
    let read = read_transitions(&path, 4, 2).unwrap();
    assert!(read[0].reward == 0.0 && read[0].reward.is_sign_negative());
}

#[test]
fn transitions_round_trip_through_npz_with_next_action() {
    let scratch = Scratch::new("transitions-npz-next-action");
    let log = episodes();
    let path = scratch.file("log.npz");
    // Mixed element types, as NumPy users produce them: int64, int32, float64, uint8, bool,
    // float64 flags and -1 for "no next action"; arrays in an order of their own.
    npz!(path, compressed = true,
        "next_action" => log.iter().map(|t| t.next_action.map_or(-1, |a| a as i64)).collect::<Array1<i64>>(),
        "reward" => log.iter().map(|t| t.reward).collect::<Array1<f64>>(),
        "state" => log.iter().map(|t| t.state as i64).collect::<Array1<i64>>(),
        "action" => log.iter().map(|t| t.action as i32).collect::<Array1<i32>>(),
        "next_state" => log.iter().map(|t| t.next_state as u8).collect::<Array1<u8>>(),
        "terminated" => log.iter().map(|t| t.terminated).collect::<Array1<bool>>(),
        "episode_end" => log.iter().map(|t| f64::from(u8::from(t.episode_end))).collect::<Array1<f64>>(),
    );
    let back = read_transitions(&path, 4, 2).unwrap();
    assert_same_transitions(&back, &log);

    // The same log through CSV reads back identically.
    let csv = scratch.file("log.csv");
    write_transitions_csv(&csv, &back).unwrap();
    assert_same_transitions(&read_transitions(&csv, 4, 2).unwrap(), &log);
}

#[test]
fn transitions_round_trip_through_npz_without_next_action() {
    let scratch = Scratch::new("transitions-npz-plain");
    let path = scratch.file("log.npz");
    // Uncompressed, float index arrays with integral values, float32 rewards, int flags.
    npz!(path, compressed = false,
        "state" => array![0.0f64, 3.0, 2.0],
        "action" => array![1i64, 0, 1],
        "reward" => array![0.5f32, -1.0, 0.25],
        "next_state" => array![3i16, 2, 2],
        "terminated" => array![0i64, 0, 1],
        "episode_end" => array![0i8, 1, 1],
    );
    assert_eq!(
        read_transitions(&path, 4, 2).unwrap(),
        vec![
            t(0, 1, 0.5, 3, false, false, None),
            t(3, 0, -1.0, 2, false, true, None),
            t(2, 1, 0.25, 2, true, true, None),
        ]
    );
}

// ---------------------------------------------------------------------------------------------
// Transitions: validation

const HEADER: &str = "state,action,reward,next_state,terminated,episode_end,next_action";

/// A CSV file of the header, two good rows, then `bad`.
fn csv_with_bad_third_row(bad: &str) -> String {
    format!("{HEADER}\n0,1,0.5,1,0,0,1\n1,0,1,2,0,0,\n{bad}\n")
}

#[test]
fn every_bad_csv_value_is_named_by_row_and_column() {
    let scratch = Scratch::new("transitions-csv-values");
    // (third data row, column, words the message must contain); 4 states, 2 actions.
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "4,0,0,1,0,0,",
            "column state",
            &["4 is outside [0, 4)", "4 states"],
        ),
        ("-1,0,0,1,0,0,", "column state", &["-1 is outside [0, 4)"]),
        ("1.5,0,0,1,0,0,", "column state", &["1.5 is not an integer"]),
        (",0,0,1,0,0,", "column state", &["empty", "state index"]),
        (
            "0,2,0,1,0,0,",
            "column action",
            &["2 is outside [0, 2)", "2 actions"],
        ),
        (
            "0,left,0,1,0,0,",
            "column action",
            &["'left' is not an integer"],
        ),
        (
            "0,0.5,0,1,0,0,",
            "column action",
            &["0.5 is not an integer"],
        ),
        ("0,0,nan,1,0,0,", "column reward", &["NaN is not finite"]),
        ("0,0,-inf,1,0,0,", "column reward", &["-inf is not finite"]),
        ("0,0,1e400,1,0,0,", "column reward", &["inf is not finite"]),
        (
            "0,0,lots,1,0,0,",
            "column reward",
            &["'lots' is not a number"],
        ),
        ("0,0,,1,0,0,", "column reward", &["empty", "number"]),
        (
            "0,0,0,9,0,0,",
            "column next_state",
            &["9 is outside [0, 4)"],
        ),
        (
            "0,0,0,2.25,0,0,",
            "column next_state",
            &["2.25 is not an integer"],
        ),
        ("0,0,0,1,2,1,", "column terminated", &["2 is not a flag"]),
        (
            "0,0,0,1,yes,1,",
            "column terminated",
            &["'yes' is not a flag", "0, 1, true or false"],
        ),
        (
            "0,0,0,1,0,0.5,",
            "column episode_end",
            &["0.5 is not a flag"],
        ),
        ("0,0,0,1,0,,", "column episode_end", &["empty"]),
        (
            "0,0,0,1,0,0,2",
            "column next_action",
            &["2 is outside [0, 2)"],
        ),
        (
            "0,0,0,1,0,0,-1",
            "column next_action",
            &["-1 is outside", "leave the field empty"],
        ),
        (
            "0,0,0,1,0,0,1.5",
            "column next_action",
            &["1.5 is not an integer"],
        ),
        (
            "0,0,0,1,1,0,",
            "columns terminated and episode_end",
            &[
                "terminated is true but episode_end is false",
                "ends its episode",
            ],
        ),
        ("0,0,0,1,0,0", "", &["6 fields", "the header has 7 columns"]),
        (
            "0,0,0,1,0,0,,9",
            "",
            &["8 fields", "the header has 7 columns"],
        ),
    ];
    for (k, (bad, column, words)) in cases.iter().enumerate() {
        let path = scratch.text(&format!("bad{k}.csv"), &csv_with_bad_third_row(bad));
        let message = error_text(read_transitions(&path, 4, 2));
        // Data row 3 is line 4 of the file (line 1 is the header).
        assert_mentions(&message, &path, &["row 3 (line 4)"]);
        assert_mentions(&message, &path, &[column]);
        assert_mentions(&message, &path, words);
    }

    // The row and line differ when empty lines are skipped; the first bad row is reported.
    let path = scratch.text(
        "lines.csv",
        &format!("{HEADER}\r\n\r\n0,1,0.5,1,0,0,1\r\n   \n\r\n0,7,0,0,0,0,\r\n9,9,0,0,0,0,\r\n"),
    );
    let message = error_text(read_transitions(&path, 4, 2));
    assert_mentions(&message, &path, &["row 2 (line 6), column action: 7"]);
}

#[test]
fn bad_csv_headers_name_the_columns() {
    let scratch = Scratch::new("transitions-csv-header");
    let row = "0,1,0.5,1,0,0";
    let cases: &[(&str, &[&str])] = &[
        (
            "state,action,reward,next_state,terminated",
            &["missing column 'episode_end'"],
        ),
        (
            "state,action,next_state,episode_end",
            &["missing columns 'reward', 'terminated'"],
        ),
        (
            "state,action,reward,next_state,terminated,episode_end,weather",
            &["unknown column 'weather'"],
        ),
        (
            "state,action,rewrd,next_state,terminated,episode_end",
            &["unknown column 'rewrd'", "missing column 'reward'"],
        ),
        (
            "state,action,reward,next_state,terminated,episode_end,state",
            &["column 'state' appears twice"],
        ),
        ("0,1,0.5,1,0,0", &["no header row", "state, action, reward"]),
    ];
    for (k, (header, words)) in cases.iter().enumerate() {
        let path = scratch.text(&format!("header{k}.csv"), &format!("{header}\n{row}\n"));
        let message = error_text(read_transitions(&path, 4, 2));
        assert_mentions(&message, &path, words);
    }
    let path = scratch.text("empty.csv", "");
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["empty", "name the columns"],
    );
    let path = scratch.text("log.txt", "state\n");
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["unknown file type", ".csv or .npz"],
    );
    let path = scratch.file("absent.csv");
    let message = error_text(read_transitions(&path, 4, 2));
    assert!(
        message.starts_with("cannot read") && message.contains(&path.display().to_string()),
        "{message}"
    );
    let path = scratch.text("zero.csv", &format!("{HEADER}\n"));
    assert!(error_text(read_transitions(&path, 0, 2)).contains("states = 0"));
    assert!(error_text(read_transitions(&path, 4, 0)).contains("actions = 0"));
}

/// A valid `.npz` log of three transitions, with `replace` arrays substituted (or added).
fn npz_log(path: &Path, replace: &[(&str, Array1<f64>)]) {
    let mut arrays: Vec<(&str, Array1<f64>)> = vec![
        ("state", array![0.0, 1.0, 2.0]),
        ("action", array![0.0, 1.0, 0.0]),
        ("reward", array![1.0, 0.5, -2.0]),
        ("next_state", array![1.0, 2.0, 3.0]),
        ("terminated", array![0.0, 0.0, 1.0]),
        ("episode_end", array![0.0, 0.0, 1.0]),
    ];
    for (name, array) in replace {
        match arrays.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = array.clone(),
            None => arrays.push((name, array.clone())),
        }
    }
    let mut writer = NpzWriter::new(File::create(path).unwrap());
    for (name, array) in &arrays {
        writer.add_array(*name, array).unwrap();
    }
    writer.finish().unwrap();
}

#[test]
fn every_bad_npz_value_is_named_by_index_and_array() {
    let scratch = Scratch::new("transitions-npz-values");
    let cases: &[(&str, Array1<f64>, &str, &[&str])] = &[
        (
            "state",
            array![0.0, 4.0, 2.0],
            "index 1, array state",
            &["4.0 is outside [0, 4)"],
        ),
        (
            "state",
            array![0.0, 1.0, -3.0],
            "index 2, array state",
            &["-3.0 is outside"],
        ),
        (
            "state",
            array![0.5, 1.0, 2.0],
            "index 0, array state",
            &["0.5 is not an integer"],
        ),
        (
            "action",
            array![0.0, 2.0, 0.0],
            "index 1, array action",
            &["2.0 is outside [0, 2)"],
        ),
        (
            "reward",
            array![1.0, f64::NAN, 0.0],
            "index 1, array reward",
            &["NaN is not finite"],
        ),
        (
            "reward",
            array![f64::INFINITY, 0.0, 0.0],
            "index 0, array reward",
            &["inf is not finite"],
        ),
        (
            "next_state",
            array![1.0, 2.0, 8.0],
            "index 2, array next_state",
            &["8.0 is outside"],
        ),
        (
            "terminated",
            array![0.0, 2.0, 1.0],
            "index 1, array terminated",
            &["2.0 is not a flag"],
        ),
        (
            "episode_end",
            array![0.0, 0.0, 0.0],
            "index 2, arrays terminated and episode_end",
            &["terminated is true but episode_end is false"],
        ),
        (
            "next_action",
            array![0.0, -2.0, -1.0],
            "index 1, array next_action",
            &["-2.0 is outside [0, 2)", "-1 means no next action"],
        ),
        (
            "next_action",
            array![0.0, 1.0, 2.0],
            "index 2, array next_action",
            &["2.0 is outside [0, 2)"],
        ),
    ];
    for (k, (name, array, place, words)) in cases.iter().enumerate() {
        let path = scratch.file(&format!("bad{k}.npz"));
        npz_log(&path, &[(name, array.clone())]);
        let message = error_text(read_transitions(&path, 4, 2));
        assert_mentions(&message, &path, &[place]);
        assert_mentions(&message, &path, words);
    }
    // -1 is "no next action" in .npz.
    let path = scratch.file("minus_one.npz");
    npz_log(&path, &[("next_action", array![1.0, -1.0, -1.0])]);
    let read = read_transitions(&path, 4, 2).unwrap();
    assert_eq!(
        read.iter().map(|t| t.next_action).collect::<Vec<_>>(),
        vec![Some(1), None, None]
    );
    // Integer arrays are checked the same way.
    let path = scratch.file("int.npz");
    let mut writer = NpzWriter::new(File::create(&path).unwrap());
    for (name, values) in [
        ("state", [0i64, 1, 2]),
        ("action", [0, 1, 0]),
        ("next_state", [1, 2, -7]),
        ("terminated", [0, 0, 0]),
        ("episode_end", [0, 0, 1]),
    ] {
        writer
            .add_array(name, &Array1::from(values.to_vec()))
            .unwrap();
    }
    writer.add_array("reward", &array![0.0, 0.0, 0.0]).unwrap();
    writer.finish().unwrap();
    let message = error_text(read_transitions(&path, 4, 2));
    assert_mentions(
        &message,
        &path,
        &["index 2, array next_state: -7 is outside [0, 4)"],
    );
}

#[test]
fn bad_npz_arrays_are_named() {
    let scratch = Scratch::new("transitions-npz-arrays");
    let path = scratch.file("missing.npz");
    npz!(path, compressed = false,
        "state" => array![0i64], "action" => array![0i64], "next_state" => array![0i64],
        "terminated" => array![false], "episode_end" => array![false],
    );
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["missing array 'reward'"],
    );

    let path = scratch.file("extra.npz");
    npz_log(&path, &[("weather", array![1.0, 2.0, 3.0])]);
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["unknown array 'weather'"],
    );

    let path = scratch.file("length.npz");
    npz_log(&path, &[("reward", array![1.0, 2.0])]);
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["array 'reward' has 2 elements but 'state' has 3"],
    );

    let path = scratch.file("length_next_action.npz");
    npz_log(&path, &[("next_action", array![1.0])]);
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["array 'next_action' has 1 elements"],
    );

    let path = scratch.file("shape.npz");
    npz!(path, compressed = false,
        "state" => Array2::<i64>::zeros((2, 3)), "action" => array![0i64], "reward" => array![0.0],
        "next_state" => array![0i64], "terminated" => array![false], "episode_end" => array![false],
    );
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["array 'state' has shape (2, 3)", "1-D"],
    );

    let path = scratch.text("garbage.npz", "state,action\n");
    assert_mentions(
        &error_text(read_transitions(&path, 4, 2)),
        &path,
        &["not a .npz archive"],
    );
}

#[test]
fn writing_transitions_refuses_overwrite_and_bad_values() {
    let scratch = Scratch::new("transitions-write");
    let path = scratch.file("log.csv");
    write_transitions_csv(&path, &episodes()).unwrap();
    let before = std::fs::read(&path).unwrap();
    let message = error_text(write_transitions_csv(&path, &episodes()[..1]));
    assert!(
        message.contains("exists") && message.contains("not overwritten"),
        "{message}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);

    // Nothing that the reader would reject is written; no file is left behind.
    let nan = scratch.file("nan.csv");
    let message = error_text(write_transitions_csv(
        &nan,
        &[
            t(0, 0, 0.0, 1, false, false, None),
            t(0, 0, f64::NAN, 1, false, false, None),
        ],
    ));
    assert_mentions(
        &message,
        &nan,
        &["transition 1", "reward NaN is not finite"],
    );
    assert!(!nan.exists());
    let cut = scratch.file("cut.csv");
    let message = error_text(write_transitions_csv(
        &cut,
        &[t(0, 0, 0.0, 1, true, false, None)],
    ));
    assert_mentions(
        &message,
        &cut,
        &[
            "transition 0",
            "terminated is true but episode_end is false",
        ],
    );
    assert!(!cut.exists());
}

// ---------------------------------------------------------------------------------------------
// Q-tables

/// A table with values that are hard to print and read back exactly, and ties (including
/// `-0.0` against `0.0`) that decide the greedy action.
fn awkward_table() -> QTable {
    QTable::from_rows(&[
        [1e-300, -0.0, 0.1 + 0.2],
        [12345.678901234567, 12345.678901234567, -1e-300],
        [-0.0, 0.0, -0.0],
        [3.9661064030103885, 1e-301, 9.070832376358855],
        [5e-324, -5e-324, 2.2250738585072014e-308],
        [-1.7976931348623157e308, 1.7976931348623157e308, 0.1],
    ])
}

fn assert_bit_identical(a: &QTable, b: &QTable) {
    assert_eq!(
        (a.num_states(), a.num_actions()),
        (b.num_states(), b.num_actions())
    );
    for (k, (x, y)) in a.values().iter().zip(b.values()).enumerate() {
        assert_eq!(x.to_bits(), y.to_bits(), "value {k}: {x:?} became {y:?}");
    }
    for x in 0..a.num_states() {
        assert_eq!(a.greedy_action(x), b.greedy_action(x), "state {x}");
    }
}

#[test]
fn q_tables_round_trip_bit_exactly_through_json_and_npz() {
    let scratch = Scratch::new("q-round-trip");
    let q = awkward_table();
    for name in ["q.json", "q.npz", "Q.JSON"] {
        let path = scratch.file(name);
        write_q_table(&q, &path).unwrap();
        let back = read_q_table(&path).unwrap();
        assert_bit_identical(&q, &back);
        assert_eq!(back.greedy_policy(), q.greedy_policy());
    }
    assert_eq!(q.greedy_policy(), vec![2, 0, 0, 2, 2, 1]);

    // The JSON layout, with the shortest round-trip forms of the values.
    let text = std::fs::read_to_string(scratch.file("q.json")).unwrap();
    assert!(
        text.starts_with("{\n  \"states\": 6,\n  \"actions\": 3,\n  \"q\": [\n"),
        "{text}"
    );
    assert!(
        text.contains("[1e-300, -0.0, 0.30000000000000004]"),
        "{text}"
    );
    assert!(text.contains("12345.678901234567"), "{text}");
    assert!(text.contains("\"policy\": [2, 0, 0, 2, 2, 1]"), "{text}");
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(value["q"].as_array().unwrap().len(), 6);
}

#[test]
fn many_random_values_round_trip_bit_exactly_through_json() {
    // Every finite bit pattern class: random signs, exponents (subnormals included) and
    // mantissas. A plain decimal-to-binary conversion gets a large share of these wrong.
    let scratch = Scratch::new("q-random");
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let values: Vec<f64> = std::iter::repeat_with(|| f64::from_bits(next()))
        .filter(|v| v.is_finite())
        .take(4000)
        .collect();
    let q = QTable::from_values(1000, 4, values).unwrap();
    let path = scratch.file("random.json");
    write_q_table(&q, &path).unwrap();
    assert_bit_identical(&q, &read_q_table(&path).unwrap());
}

#[test]
fn q_json_written_by_others_is_read() {
    let scratch = Scratch::new("q-json-foreign");
    // Keys in another order, no policy, integers, exponents, Python's repr of floats.
    let path = scratch.text(
        "python.json",
        r#"{"q": [[1, -2.5E-3], [0.1, 1e+2], [-0, 3.9661064030103885]], "actions": 2, "states": 3}"#,
    );
    let q = read_q_table(&path).unwrap();
    assert_bit_identical(
        &q,
        &QTable::from_rows(&[[1.0, -2.5e-3], [0.1, 100.0], [-0.0, 3.9661064030103885]]),
    );
    assert!(q.get(2, 0).is_sign_negative());
}

#[test]
fn writing_a_q_table_refuses_overwrite_and_non_finite_values() {
    let scratch = Scratch::new("q-write");
    let q = awkward_table();
    for name in ["q.json", "q.npz"] {
        let path = scratch.file(name);
        write_q_table(&q, &path).unwrap();
        let before = std::fs::read(&path).unwrap();
        let message = error_text(write_q_table(&QTable::zeros(2, 2), &path));
        assert!(
            message.contains(&path.display().to_string()) && message.contains("not overwritten"),
            "{message}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), before);
        assert_bit_identical(&read_q_table(&path).unwrap(), &q);
    }
    for (name, value) in [("nan.json", f64::NAN), ("inf.npz", f64::NEG_INFINITY)] {
        let path = scratch.file(name);
        let mut bad = QTable::zeros(3, 2);
        bad.set(2, 1, value);
        let message = error_text(write_q_table(&bad, &path));
        assert_mentions(&message, &path, &["state 2, action 1", "not finite"]);
        assert!(!path.exists());
    }
    let path = scratch.file("q.csv");
    assert_mentions(
        &error_text(write_q_table(&q, &path)),
        &path,
        &["unknown file type", ".json or .npz"],
    );
    assert!(!path.exists());
    let path = scratch.file("empty.json");
    assert_mentions(
        &error_text(write_q_table(&QTable::zeros(2, 0), &path)),
        &path,
        &["no actions"],
    );
}

#[test]
fn corrupted_or_inconsistent_json_q_files_are_rejected() {
    let scratch = Scratch::new("q-json-bad");
    let cases: &[(&str, &[&str])] = &[
        (
            r#"{"states": 2, "actions": 2, "q": [[0, 1], [3, 2]], "policy": [1, 1]}"#,
            &[
                "inconsistent",
                "policy gives action 1 in state 1",
                "greedy action of Q there is 0",
            ],
        ),
        (
            r#"{"states": 2, "actions": 2, "q": [[0, 1], [3, 2]], "policy": [1]}"#,
            &["inconsistent", "policy has 1 entries but Q has 2 states"],
        ),
        (
            r#"{"states": 3, "actions": 2, "q": [[0, 1], [3, 2]]}"#,
            &["\"q\" has 2 rows but \"states\" is 3"],
        ),
        (
            r#"{"states": 2, "actions": 2, "q": [[0, 1], [3]]}"#,
            &["row 1 of \"q\" (state 1) has 1 values but \"actions\" is 2"],
        ),
        (
            r#"{"states": 2, "actions": 2, "q": [[0, 1], [3, null]]}"#,
            &["invalid type: null", "line 1"],
        ),
        (
            r#"{"states": 1, "actions": 1, "q": [[1e999]]}"#,
            &["out of range"],
        ),
        (
            r#"{"states": 1, "actions": 1, "q": [[1]], "polcy": [0]}"#,
            &["unknown field `polcy`"],
        ),
        (r#"{"states": 1, "actions": 1}"#, &["missing field `q`"]),
        (
            r#"{"states": 0, "actions": 1, "q": []}"#,
            &["\"states\" is 0", "at least 1"],
        ),
        (
            r#"{"states": 2, "actions": 2, "q": [[0, 1], [3, 2]"#,
            &["EOF", "line 1"],
        ),
    ];
    for (k, (text, words)) in cases.iter().enumerate() {
        let path = scratch.text(&format!("bad{k}.json"), text);
        let message = error_text(read_q_table(&path));
        assert_mentions(&message, &path, words);
    }
    // A file cut short in the middle of a number.
    let good = scratch.file("good.json");
    write_q_table(&awkward_table(), &good).unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    let path = scratch.text("cut.json", &text[..text.len() / 2]);
    assert_mentions(&error_text(read_q_table(&path)), &path, &["line"]);
    let path = scratch.file("absent.json");
    assert!(error_text(read_q_table(&path)).starts_with("cannot read"));
}

#[test]
fn corrupted_or_inconsistent_npz_q_files_are_rejected() {
    let scratch = Scratch::new("q-npz-bad");
    let q = array![[0.0, 1.0], [3.0, 2.0]];
    let path = scratch.file("policy.npz");
    npz!(path, compressed = true, "Q" => q, "policy" => array![1i64, 1]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &[
            "inconsistent",
            "policy gives action 1 in state 1",
            "greedy action of Q there is 0",
        ],
    );

    let path = scratch.file("policy_shape.npz");
    npz!(path, compressed = false, "Q" => q, "policy" => array![1i64, 0, 0]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &["inconsistent", "policy has shape (3,)", "expected (2,)"],
    );

    let path = scratch.file("nan.npz");
    npz!(path, compressed = false, "Q" => array![[0.0, 1.0], [f64::NAN, 2.0]]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &["state 1, action 0", "NaN, not finite"],
    );

    let path = scratch.file("shape.npz");
    npz!(path, compressed = false, "Q" => array![0.0, 1.0]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &["Q has shape (2,)", "expected (S, A)"],
    );

    let path = scratch.file("no_q.npz");
    npz!(path, compressed = false, "policy" => array![0i64]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &["missing array 'Q'"],
    );

    let path = scratch.file("extra.npz");
    npz!(path, compressed = false, "Q" => q, "V" => array![1.0, 3.0]);
    assert_mentions(
        &error_text(read_q_table(&path)),
        &path,
        &["unknown array 'V'"],
    );

    // Without a policy the table is read; float32 values widen exactly.
    let path = scratch.file("f32.npz");
    npz!(path, compressed = false, "Q" => array![[0.1f32, 2.0], [-0.5, 0.25]]);
    let read = read_q_table(&path).unwrap();
    assert_eq!(read.get(0, 0), f64::from(0.1f32));
    assert_eq!(read.greedy_policy(), vec![1, 1]);

    // Damaged archives: cut short, or bytes of the compressed data overwritten.
    let good = scratch.file("good.npz");
    write_q_table(
        &QTable::from_values(50, 4, (0..200).map(f64::from).collect()).unwrap(),
        &good,
    )
    .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let path = scratch.file("cut.npz");
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    assert_mentions(&error_text(read_q_table(&path)), &path, &[".npz"]);
    let mut damaged = bytes.clone();
    for b in &mut damaged[60..100] {
        *b ^= 0x5a;
    }
    let path = scratch.file("damaged.npz");
    std::fs::write(&path, &damaged).unwrap();
    let message = error_text(read_q_table(&path));
    assert_mentions(&message, &path, &[]);
}

/// A logged row takes 32 bytes in memory, so a log read from a CSV of rows of 17 bytes or more
/// stays below twice the size of its text.
#[test]
fn a_logged_transition_takes_32_bytes() {
    assert_eq!(std::mem::size_of::<LoggedTransition>(), 32);
}
