//! The `.npz` (MDPToolbox layout) and JSON readers and writers of `rlcontrol::files`.
//!
//! Every test works in its own directory under the system temporary directory, removed when
//! the test ends (also when it fails).

use std::fs::File;
use std::path::{Path, PathBuf};

use ndarray::{Array1, Array2, Array3, arr0, array};
use ndarray_npy::NpzWriter;
use rlcontrol::dp::{EvaluationMethod, PolicyIteration, QIteration};
use rlcontrol::files::{parse_json, read_json, read_mdp, read_npz, to_json, write_mdp, write_npz};
use rlcontrol::mdp::{FiniteMdp, FiniteMdpBuilder};
use rlcontrol::systems::{BuiltSystem, build_system, forest, stochastic_cleaning_robot};
use rlcontrol::{Error, ModelError, Solver};

/// A scratch directory, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "rlcontrol-files-test-{}-{test}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the scratch directory");
        Scratch(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Writes the named arrays into an uncompressed `.npz`.
macro_rules! npz {
    ($path:expr, $($name:literal => $array:expr),* $(,)?) => {{
        let mut writer = NpzWriter::new(File::create(&$path).unwrap());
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

fn assert_mentions(message: &str, path: &Path, words: &[&str]) {
    let path = path.display().to_string();
    assert!(message.contains(&path), "'{message}' does not name {path}");
    for word in words {
        assert!(
            message.contains(word),
            "'{message}' does not mention '{word}'"
        );
    }
}

/// Every row (successors, probabilities, rewards) of `mdp`.
fn rows(mdp: &FiniteMdp) -> Vec<(Vec<u32>, Vec<f64>, Vec<f64>)> {
    (0..mdp.num_states())
        .flat_map(|x| (0..mdp.num_actions()).map(move |u| (x, u)))
        .map(|(x, u)| {
            let row = mdp.row(x, u);
            (
                row.next.to_vec(),
                row.probability.to_vec(),
                row.reward.to_vec(),
            )
        })
        .collect()
}

fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0, |m, (x, y)| f64::max(m, (x - y).abs()))
}

/// A 3-state, 2-action model in the MDPToolbox layout: `P[a, s, s']` and `R[s, a]`.
fn three_state_arrays() -> (Array3<f64>, Array2<f64>) {
    let p = array![
        [[0.5, 0.5, 0.0], [0.0, 0.25, 0.75], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.125, 0.375, 0.5]],
    ];
    let r = array![[1.0, -2.0], [0.5, 3.0], [0.0, 4.0]];
    (p, r)
}

/// The same model built by hand, with the rewards of `R[s, a]` on every successor.
fn three_state_by_hand(gamma: f64) -> FiniteMdp {
    let mut b = FiniteMdpBuilder::new(3, 2);
    b.transition(0, 0, 0, 0.5, 1.0)
        .transition(0, 0, 1, 0.5, 1.0)
        .transition(0, 1, 2, 1.0, -2.0)
        .transition(1, 0, 1, 0.25, 0.5)
        .transition(1, 0, 2, 0.75, 0.5)
        .transition(1, 1, 0, 1.0, 3.0)
        .transition(2, 0, 2, 1.0, 0.0)
        .transition(2, 1, 0, 0.125, 4.0)
        .transition(2, 1, 1, 0.375, 4.0)
        .transition(2, 1, 2, 0.5, 4.0);
    b.build(gamma).unwrap()
}

/// MDPToolbox's `example.forest()`: `P` of shape (2, 3, 3) and `R` of shape (3, 2).
fn forest_arrays() -> (Array3<f64>, Array2<f64>) {
    let p = array![
        [[0.1, 0.9, 0.0], [0.1, 0.0, 0.9], [0.1, 0.0, 0.9]],
        [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    ];
    let r = array![[0.0, 0.0], [0.0, 1.0], [4.0, 2.0]];
    (p, r)
}

/// What MDPToolbox's documentation prints for `mdp.PolicyIteration(P, R, 0.9)` on the forest.
const FOREST_V: [f64; 3] = [26.244, 29.484, 33.484];

fn exact_policy_iteration(mdp: &FiniteMdp) -> (Vec<f64>, Vec<usize>) {
    let result = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..Default::default()
    }
    .solve(mdp)
    .unwrap();
    (result.q.policy_values(&result.policy), result.policy)
}

fn assert_forest_solution(mdp: &FiniteMdp) {
    let (v, policy) = exact_policy_iteration(mdp);
    assert!(
        max_abs_difference(&v, &FOREST_V) <= 1e-9,
        "V = {v:?}, MDPToolbox gives {FOREST_V:?}"
    );
    assert_eq!(policy, vec![0, 0, 0]);
}

// ---------------------------------------------------------------------------------------------
// .npz: valid files

#[test]
fn npz_with_state_action_rewards_reads_back_the_model() {
    let dir = Scratch::new("npz-sa");
    let path = dir.file("model.npz");
    let (p, r) = three_state_arrays();
    npz!(path, "P" => p, "R" => r, "gamma" => arr0(0.8));
    let mdp = read_npz(&path, None).unwrap();
    assert_eq!((mdp.num_states(), mdp.num_actions()), (3, 2));
    assert_eq!(mdp.gamma(), 0.8);
    // Zero probabilities are dropped; the successors stay in increasing order.
    assert_eq!(mdp.num_entries(), 10);
    assert_eq!(mdp.row(0, 0).next, &[0, 1]);
    assert_eq!(mdp.row(1, 0).next, &[1, 2]);
    assert_eq!(mdp.row(1, 0).probability, &[0.25, 0.75]);
    assert_eq!(mdp.row(2, 1).next, &[0, 1, 2]);
    assert_eq!(mdp.row(2, 1).probability, &[0.125, 0.375, 0.5]);
    assert_eq!(mdp.row(2, 1).reward, &[4.0, 4.0, 4.0]);
    for s in 0..3 {
        for a in 0..2 {
            assert_eq!(mdp.expected_reward(s, a), r[[s, a]], "R[{s}, {a}]");
        }
    }
    assert!(mdp.terminal_states().iter().all(|t| !t));

    let by_hand = three_state_by_hand(0.8);
    assert_eq!(rows(&mdp), rows(&by_hand));
    let solve = |m: &FiniteMdp| {
        QIteration {
            tolerance: 1e-12,
            ..QIteration::default()
        }
        .solve(m)
        .unwrap()
    };
    let (from_file, from_hand) = (solve(&mdp), solve(&by_hand));
    assert_eq!(from_file.iterations, from_hand.iterations);
    assert!(from_file.q.max_distance(&from_hand.q) <= 1e-12);
    assert_eq!(from_file.q.greedy_policy(), from_hand.q.greedy_policy());
}

#[test]
fn npz_with_transition_rewards_reads_back_the_model() {
    let dir = Scratch::new("npz-ass");
    let path = dir.file("model.npz");
    let (p, _) = three_state_arrays();
    // R[a, s, s'] = 10 a + 3 s + s' (also where P is 0, which must not matter).
    let r = Array3::from_shape_fn((2, 3, 3), |(a, s, t)| (10 * a + 3 * s + t) as f64);
    npz!(path, "P" => p, "R" => r);
    let mdp = read_npz(&path, Some(0.6)).unwrap();
    assert_eq!(mdp.gamma(), 0.6);
    assert_eq!(mdp.num_entries(), 10);
    assert_eq!(mdp.row(1, 0).reward, &[4.0, 5.0]);
    assert_eq!(mdp.row(2, 1).reward, &[16.0, 17.0, 18.0]);
    for s in 0..3 {
        for a in 0..2 {
            let expected: f64 = (0..3).map(|t| p[[a, s, t]] * r[[a, s, t]]).sum();
            assert!(
                (mdp.expected_reward(s, a) - expected).abs() <= 1e-12,
                "expected reward of ({s}, {a}): {} vs {expected}",
                mdp.expected_reward(s, a)
            );
        }
    }
    let mut b = FiniteMdpBuilder::new(3, 2);
    for a in 0..2 {
        for s in 0..3 {
            for t in 0..3 {
                if p[[a, s, t]] > 0.0 {
                    b.transition(s, a, t, p[[a, s, t]], r[[a, s, t]]);
                }
            }
        }
    }
    let by_hand = b.build(0.6).unwrap();
    assert_eq!(rows(&mdp), rows(&by_hand));
    let q = |m: &FiniteMdp| QIteration::default().solve(m).unwrap().q;
    assert!(q(&mdp).max_distance(&q(&by_hand)) <= 1e-12);
}

#[test]
fn npz_with_state_rewards_reads_back_the_model() {
    let dir = Scratch::new("npz-s");
    let path = dir.file("model.npz");
    let (p, _) = three_state_arrays();
    let r: Array1<f64> = array![-1.0, 0.0, 2.5];
    // Compressed, as `np.savez_compressed` writes it.
    let mut writer = NpzWriter::new_compressed(File::create(&path).unwrap());
    writer.add_array("P", &p).unwrap();
    writer.add_array("R", &r).unwrap();
    writer.add_array("gamma", &array![0.9]).unwrap();
    writer.finish().unwrap();
    let mdp = read_npz(&path, None).unwrap();
    assert_eq!(mdp.gamma(), 0.9);
    for s in 0..3 {
        for a in 0..2 {
            assert_eq!(mdp.expected_reward(s, a), r[s]);
            assert!(mdp.row(s, a).reward.iter().all(|&x| x == r[s]));
        }
    }
    // The gamma argument overrides the file's.
    assert_eq!(read_npz(&path, Some(0.3)).unwrap().gamma(), 0.3);
}

#[test]
fn npz_accepts_float32_and_int64_arrays() {
    let dir = Scratch::new("npz-types");
    let (p, r) = three_state_arrays();
    let path = dir.file("f32-i64.npz");
    let r_int = r.mapv(|v| (2.0 * v) as i64); // integer rewards
    npz!(path, "P" => p.mapv(|v| v as f32), "R" => r_int, "gamma" => arr0(0.5f32));
    let mdp = read_npz(&path, None).unwrap();
    assert_eq!(mdp.gamma(), 0.5);
    assert_eq!(mdp.row(2, 1).probability, &[0.125, 0.375, 0.5]);
    for s in 0..3 {
        for a in 0..2 {
            assert_eq!(mdp.expected_reward(s, a), r_int[[s, a]] as f64);
        }
    }
    // A 0/1 integer P and float32 rewards.
    let path = dir.file("i64-f32.npz");
    let p_int: Array3<i64> = array![[[0, 1], [0, 1]], [[1, 0], [1, 0]]];
    let r32: Array2<f32> = array![[0.5, 1.5], [-2.0, 0.25]];
    npz!(path, "P" => p_int, "R" => r32);
    let mdp = read_npz(&path, Some(0.9)).unwrap();
    assert!(mdp.is_deterministic());
    assert_eq!(mdp.row(0, 0).next, &[1]);
    assert_eq!(mdp.row(1, 1).next, &[0]);
    assert_eq!(mdp.expected_reward(1, 0), -2.0);
}

/// A float32 `P` whose rows sum to 1 in float32 (as NumPy and MDPToolbox check it), but whose
/// float64 conversion is only within ~1e-8 of 1, as with `forest()[0].astype(np.float32)`.
#[test]
fn npz_accepts_a_float32_forest() {
    let dir = Scratch::new("npz-f32-forest");
    let path = dir.file("forest32.npz");
    let (p, r) = forest_arrays();
    let p32 = p.mapv(|v| v as f32);
    // In float32 every row of the file sums to 1.
    for a in 0..2 {
        for s in 0..3 {
            let sum: f32 = (0..3).map(|t| p32[[a, s, t]]).sum();
            assert_eq!(sum, 1.0f32);
        }
    }
    npz!(path, "P" => p32, "R" => r.mapv(|v| v as f32), "gamma" => arr0(0.9));
    let mdp = read_npz(&path, None).unwrap_or_else(|e| panic!("a float32 forest is rejected: {e}"));
    let (v, policy) = exact_policy_iteration(&mdp);
    assert!(max_abs_difference(&v, &FOREST_V) <= 1e-4, "{v:?}");
    assert_eq!(policy, vec![0, 0, 0]);
}

#[test]
fn npz_terminal_states_are_read() {
    let dir = Scratch::new("npz-terminal");
    let path = dir.file("terminal.npz");
    let p = array![[[0.0, 1.0], [0.0, 1.0]]];
    let r = array![[1.0], [0.0]];
    npz!(path, "P" => p, "R" => r, "gamma" => arr0(0.9), "terminal" => array![1i64]);
    let mdp = read_npz(&path, None).unwrap();
    assert_eq!(mdp.terminal_states(), &[false, true]);
    assert_eq!(mdp.initial_states(), &[0]);
}

// ---------------------------------------------------------------------------------------------
// MDPToolbox cross-check: the forest

#[test]
fn forest_policy_iteration_matches_mdptoolbox() {
    let mdp = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
    assert_forest_solution(&mdp);
}

#[test]
fn forest_in_the_mdptoolbox_layout_matches_mdptoolbox() {
    let dir = Scratch::new("forest-arrays");
    let path = dir.file("forest.npz");
    let (p, r) = forest_arrays();
    npz!(path, "P" => p, "R" => r);
    let mdp = read_npz(&path, Some(0.9)).unwrap();
    assert_eq!(rows(&mdp), rows(&forest(3, 4.0, 2.0, 0.1, 0.9).unwrap()));
    assert_forest_solution(&mdp);
}

#[test]
fn forest_written_and_read_back_matches_mdptoolbox() {
    let dir = Scratch::new("forest-roundtrip");
    let path = dir.file("forest.npz");
    let original = forest(3, 4.0, 2.0, 0.1, 0.9).unwrap();
    write_npz(&original, &path).unwrap();
    let mdp = read_npz(&path, None).unwrap();
    assert_eq!(mdp.gamma(), 0.9);
    assert_eq!(rows(&mdp), rows(&original));
    assert_eq!(mdp.terminal_states(), original.terminal_states());
    assert_forest_solution(&mdp);
    // read_mdp picks the same reader from the extension.
    assert_eq!(rows(&read_mdp(&path, None).unwrap()), rows(&original));
}

#[test]
fn write_npz_keeps_terminal_states_and_merges_duplicate_successors() {
    let dir = Scratch::new("npz-merge");
    let path = dir.file("robot.npz");
    let robot = stochastic_cleaning_robot();
    write_npz(&robot, &path).unwrap();
    let back = read_npz(&path, None).unwrap();
    assert_eq!(back.terminal_states(), robot.terminal_states());
    for x in 0..6 {
        for u in 0..2 {
            assert!(
                (back.expected_reward(x, u) - robot.expected_reward(x, u)).abs() <= 1e-15,
                "({x}, {u})"
            );
        }
    }
    // A row that names the same successor twice is stored once, with the weighted reward.
    let mut b = FiniteMdpBuilder::new(2, 1);
    b.transition(0, 0, 1, 0.25, 4.0)
        .transition(0, 0, 1, 0.75, 0.0)
        .transition(1, 0, 1, 1.0, 0.0);
    let doubled = b.build(0.5).unwrap();
    let path = dir.file("doubled.npz");
    write_npz(&doubled, &path).unwrap();
    let back = read_npz(&path, None).unwrap();
    assert_eq!(back.row(0, 0).next, &[1]);
    assert_eq!(back.row(0, 0).probability, &[1.0]);
    assert_eq!(back.row(0, 0).reward, &[1.0]);
}

// ---------------------------------------------------------------------------------------------
// .npz: bad files

#[test]
fn npz_with_a_non_stochastic_row_names_the_row() {
    let dir = Scratch::new("bad-sum");
    let path = dir.file("sum.npz");
    let (mut p, r) = three_state_arrays();
    p[[1, 2, 2]] = 0.4; // state 2, action 1 sums to 0.9
    npz!(path, "P" => p, "R" => r, "gamma" => arr0(0.9));
    let err = read_npz(&path, None).unwrap_err();
    let message = err.to_string();
    assert_mentions(&message, &path, &["sum", "state 2, action 1"]);
    let Error::InFile { source, .. } = &err else {
        panic!("{err:?} is not an InFile error")
    };
    assert!(matches!(
        **source,
        Error::InvalidModel(ModelError::RowNotStochastic {
            state: 2,
            action: 1,
            ..
        })
    ));
}

#[test]
fn npz_with_negative_or_nan_probabilities_is_rejected() {
    let dir = Scratch::new("bad-probability");
    for (name, value) in [
        ("negative", -0.5),
        ("nan", f64::NAN),
        ("inf", f64::INFINITY),
    ] {
        let path = dir.file(&format!("{name}.npz"));
        let (mut p, r) = three_state_arrays();
        p[[0, 1, 1]] = value;
        npz!(path, "P" => p, "R" => r, "gamma" => arr0(0.9));
        let message = error_text(read_npz(&path, None));
        assert_mentions(&message, &path, &["state 1, action 0", "probability"]);
    }
}

#[test]
fn npz_with_a_non_finite_reward_is_rejected() {
    let dir = Scratch::new("bad-reward");
    let path = dir.file("reward.npz");
    let (p, mut r) = three_state_arrays();
    r[[1, 1]] = f64::NAN;
    npz!(path, "P" => p, "R" => r, "gamma" => arr0(0.9));
    let message = error_text(read_npz(&path, None));
    assert_mentions(&message, &path, &["state 1, action 1", "reward", "NaN"]);
}

#[test]
fn npz_with_a_badly_shaped_p_is_rejected() {
    let dir = Scratch::new("bad-p-shape");
    let (_, r) = three_state_arrays();
    let two_dimensional = dir.file("p2d.npz");
    npz!(two_dimensional, "P" => Array2::<f64>::eye(3), "R" => r, "gamma" => arr0(0.9));
    let message = error_text(read_npz(&two_dimensional, None));
    assert_mentions(&message, &two_dimensional, &["P", "shape", "(3, 3)"]);

    let not_square = dir.file("p-not-square.npz");
    let p = Array3::from_shape_fn((2, 3, 4), |(_, _, t)| if t == 0 { 1.0 } else { 0.0 });
    npz!(not_square, "P" => p, "R" => r, "gamma" => arr0(0.9));
    let message = error_text(read_npz(&not_square, None));
    assert_mentions(&message, &not_square, &["P", "shape", "(2, 3, 4)"]);

    let four_dimensional = dir.file("p4d.npz");
    let p = ndarray::Array4::<f64>::zeros((2, 3, 3, 1));
    npz!(four_dimensional, "P" => p, "R" => r, "gamma" => arr0(0.9));
    let message = error_text(read_npz(&four_dimensional, None));
    assert_mentions(&message, &four_dimensional, &["P", "shape"]);
}

#[test]
fn npz_with_a_badly_shaped_r_is_rejected() {
    let dir = Scratch::new("bad-r-shape");
    let (p, r) = three_state_arrays();
    let cases: Vec<(&str, ndarray::ArrayD<f64>, &str)> = vec![
        ("transposed", r.t().to_owned().into_dyn(), "(2, 3)"),
        ("vector", Array1::zeros(2).into_dyn(), "(2,)"),
        ("cube", Array3::zeros((2, 3, 2)).into_dyn(), "(2, 3, 2)"),
        ("scalar", arr0(1.0).into_dyn(), "()"),
    ];
    for (name, reward, shape) in cases {
        let path = dir.file(&format!("{name}.npz"));
        npz!(path, "P" => p, "R" => reward, "gamma" => arr0(0.9));
        let message = error_text(read_npz(&path, None));
        assert_mentions(&message, &path, &["R has shape", shape]);
    }
}

#[test]
fn npz_without_r_or_p_is_rejected() {
    let dir = Scratch::new("missing-array");
    let (p, r) = three_state_arrays();
    let no_r = dir.file("no-r.npz");
    npz!(no_r, "P" => p, "gamma" => arr0(0.9));
    let message = error_text(read_npz(&no_r, None));
    assert_mentions(&message, &no_r, &["'R'"]);
    let no_p = dir.file("no-p.npz");
    npz!(no_p, "R" => r, "rewards" => r);
    let message = error_text(read_npz(&no_p, Some(0.9)));
    assert_mentions(&message, &no_p, &["'P'"]);
}

#[test]
fn a_file_that_is_not_a_zip_is_rejected() {
    let dir = Scratch::new("not-zip");
    let path = dir.file("text.npz");
    std::fs::write(&path, "P = [[1.0]]\n").unwrap();
    let message = error_text(read_npz(&path, Some(0.9)));
    assert_mentions(&message, &path, &["not a .npz"]);
    let empty = dir.file("empty.npz");
    std::fs::write(&empty, "").unwrap();
    let message = error_text(read_npz(&empty, Some(0.9)));
    assert_mentions(&message, &empty, &["not a .npz"]);
}

#[test]
fn a_missing_file_is_rejected() {
    let dir = Scratch::new("missing");
    let path = dir.file("absent.npz");
    let err = read_npz(&path, Some(0.9)).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err:?}");
    assert_mentions(&err.to_string(), &path, &["cannot open"]);
    let json = dir.file("absent.json");
    assert_mentions(
        &error_text(read_mdp(&json, Some(0.9))),
        &json,
        &["cannot read"],
    );
}

#[test]
fn npz_without_gamma_needs_one() {
    let dir = Scratch::new("no-gamma");
    let path = dir.file("model.npz");
    let (p, r) = three_state_arrays();
    npz!(path, "P" => p, "R" => r);
    let message = error_text(read_npz(&path, None));
    assert_mentions(&message, &path, &["gamma"]);
    assert!(read_npz(&path, Some(0.9)).is_ok());
    // A gamma outside [0, 1], from the file or the argument, is a model error; γ = 1 is an
    // undiscounted model.
    assert_eq!(read_npz(&path, Some(1.0)).unwrap().gamma(), 1.0);
    assert_mentions(
        &error_text(read_npz(&path, Some(1.5))),
        &path,
        &["gamma = 1.5"],
    );
    let bad = dir.file("gamma-two.npz");
    let (p, r) = three_state_arrays();
    npz!(bad, "P" => p, "R" => r, "gamma" => arr0(2.0));
    assert_mentions(&error_text(read_npz(&bad, None)), &bad, &["gamma = 2"]);
    let pair = dir.file("gamma-pair.npz");
    let (p, r) = three_state_arrays();
    npz!(pair, "P" => p, "R" => r, "gamma" => array![0.9, 0.8]);
    assert_mentions(
        &error_text(read_npz(&pair, None)),
        &pair,
        &["gamma", "2 elements"],
    );
}

#[test]
fn npz_with_a_bad_terminal_list_is_rejected() {
    let dir = Scratch::new("bad-terminal");
    let (p, r) = three_state_arrays();
    let out_of_range = dir.file("range.npz");
    npz!(out_of_range, "P" => p, "R" => r, "gamma" => arr0(0.9), "terminal" => array![7i64]);
    assert_mentions(
        &error_text(read_npz(&out_of_range, None)),
        &out_of_range,
        &["terminal state 7"],
    );
    // State 0 can be left, so it cannot be terminal.
    let leaves = dir.file("leaves.npz");
    npz!(leaves, "P" => p, "R" => r, "gamma" => arr0(0.9), "terminal" => array![0i64]);
    assert_mentions(
        &error_text(read_npz(&leaves, None)),
        &leaves,
        &["state 0 is terminal"],
    );
    let fractional = dir.file("fraction.npz");
    npz!(fractional, "P" => p, "R" => r, "gamma" => arr0(0.9), "terminal" => array![1.5]);
    assert_mentions(
        &error_text(read_npz(&fractional, None)),
        &fractional,
        &["terminal", "1.5"],
    );
}

// ---------------------------------------------------------------------------------------------
// JSON

const SMALL_JSON: &str = r#"{
  "states": 3,
  "actions": 2,
  "gamma": 0.9,
  "terminal": [2],
  "state_names": ["low", "high", "done"],
  "action_names": ["wait", "go"],
  "transitions": [
    {"state": 0, "action": 0, "next": 0, "probability": 1.0, "reward": 0.0},
    {"state": 0, "action": 1, "next": 1, "probability": 0.7, "reward": 1.0},
    {"state": 0, "action": 1, "next": 0, "probability": 0.3, "reward": 0.0},
    {"state": 1, "action": 0, "next": 1, "reward": -1},
    {"state": 1, "action": 1, "next": 2, "probability": 1, "reward": 10},
    {"state": 2, "action": 0, "next": 2, "reward": 0},
    {"state": 2, "action": 1, "next": 2, "reward": 0}
  ]
}"#;

#[test]
fn json_small_model_parses() {
    let mdp = parse_json(SMALL_JSON, None).unwrap();
    assert_eq!((mdp.num_states(), mdp.num_actions()), (3, 2));
    assert_eq!(mdp.gamma(), 0.9);
    assert_eq!(mdp.terminal_states(), &[false, false, true]);
    assert_eq!(mdp.initial_states(), &[0, 1]);
    assert_eq!(mdp.state_name(1), "high");
    assert_eq!(mdp.action_label(1), "go");
    // Entries keep the order of the file within a row.
    assert_eq!(mdp.row(0, 1).next, &[1, 0]);
    assert_eq!(mdp.row(0, 1).probability, &[0.7, 0.3]);
    assert!((mdp.expected_reward(0, 1) - 0.7).abs() <= 1e-15);
    // `probability` defaults to 1.
    assert_eq!(mdp.row(1, 0).probability, &[1.0]);
    assert_eq!(mdp.expected_reward(1, 0), -1.0);
    assert_eq!(mdp.expected_reward(1, 1), 10.0);
    // The gamma argument overrides the text's.
    assert_eq!(parse_json(SMALL_JSON, Some(0.25)).unwrap().gamma(), 0.25);

    // From a file, through read_json and read_mdp.
    let dir = Scratch::new("json-small");
    let path = dir.file("small.json");
    std::fs::write(&path, SMALL_JSON).unwrap();
    assert_eq!(rows(&read_json(&path, None).unwrap()), rows(&mdp));
    assert_eq!(rows(&read_mdp(&path, None).unwrap()), rows(&mdp));
}

fn assert_round_trip(mdp: &FiniteMdp) {
    let text = to_json(mdp);
    let back = parse_json(&text, None).unwrap();
    assert_eq!(
        (back.num_states(), back.num_actions()),
        (mdp.num_states(), mdp.num_actions())
    );
    assert_eq!(back.gamma(), mdp.gamma());
    for (i, (a, b)) in rows(&back).iter().zip(rows(mdp).iter()).enumerate() {
        assert_eq!(
            a,
            b,
            "row {i} (state {}, action {}) changed",
            i / mdp.num_actions(),
            i % mdp.num_actions()
        );
    }
    assert_eq!(back.terminal_states(), mdp.terminal_states());
    assert_eq!(back.initial_states(), mdp.initial_states());
    assert_eq!(back.state_names(), mdp.state_names());
    assert_eq!(back.action_labels(), mdp.action_labels());
    assert_eq!(to_json(&back), text);
}

#[test]
fn json_round_trips_the_stochastic_cleaning_robot() {
    let robot = stochastic_cleaning_robot();
    assert!(robot.action_labels().is_some());
    assert_round_trip(&robot);
}

#[test]
fn json_round_trips_the_gridworld() {
    let BuiltSystem::Finite(_, grid) = build_system("gridworld").unwrap() else {
        panic!("gridworld is a finite MDP")
    };
    assert!(grid.state_names().is_some() && grid.action_labels().is_some());
    assert_round_trip(&grid);
}

#[test]
fn json_round_trips_through_a_file() {
    let dir = Scratch::new("json-file");
    let path = dir.file("robot.json");
    let robot = stochastic_cleaning_robot();
    write_mdp(&robot, &path).unwrap();
    let back = read_mdp(&path, None).unwrap();
    assert_eq!(rows(&back), rows(&robot));
    assert_eq!(back.action_labels(), robot.action_labels());
}

#[test]
fn npz_round_trip_keeps_the_start_cell_of_a_gridworld() {
    let dir = Scratch::new("npz-initial");
    let path = dir.file("grid.npz");
    let BuiltSystem::Finite(_, grid) = build_system("gridworld").unwrap() else {
        panic!("gridworld is a finite MDP")
    };
    assert_eq!(grid.initial_states().len(), 1);
    write_mdp(&grid, &path).unwrap();
    let back = read_mdp(&path, None).unwrap();
    assert_eq!(back.initial_states(), grid.initial_states());
    assert_eq!(back.terminal_states(), grid.terminal_states());
}

/// Replaces `from` by `to` in the small model (which must contain `from`).
fn edited(from: &str, to: &str) -> String {
    assert!(SMALL_JSON.contains(from), "{from}");
    SMALL_JSON.replacen(from, to, 1)
}

#[test]
fn malformed_json_is_rejected_with_the_reason() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "syntax error",
            edited("\"states\": 3,", "\"states\": 3"),
            vec!["line", "column"],
        ),
        (
            "truncated",
            SMALL_JSON[..SMALL_JSON.len() / 2].to_string(),
            vec!["EOF"],
        ),
        (
            "misspelt key",
            edited("\"transitions\"", "\"transition\""),
            vec!["unknown field", "transition"],
        ),
        (
            "misspelt key in a transition",
            edited(
                "\"next\": 2, \"probability\": 1",
                "\"nxt\": 2, \"probability\": 1",
            ),
            vec!["unknown field", "nxt"],
        ),
        (
            "row summing to 0.9",
            edited("\"probability\": 0.3", "\"probability\": 0.2"),
            vec!["state 0, action 1", "sum", "not 1"],
        ),
        (
            "state out of range",
            edited(
                "{\"state\": 2, \"action\": 1",
                "{\"state\": 5, \"action\": 1",
            ),
            vec!["state 5", "outside"],
        ),
        (
            "action out of range",
            edited(
                "{\"state\": 2, \"action\": 1",
                "{\"state\": 2, \"action\": 2",
            ),
            vec!["action 2", "outside"],
        ),
        (
            "next state out of range",
            edited(
                "\"next\": 2, \"probability\": 1",
                "\"next\": 3, \"probability\": 1",
            ),
            vec!["state 1, action 1", "next state 3", "out of range"],
        ),
        (
            "missing pair",
            edited(
                "\n    {\"state\": 2, \"action\": 1, \"next\": 2, \"reward\": 0}",
                "",
            )
            .replace("\"reward\": 0},\n  ]", "\"reward\": 0}\n  ]"),
            vec!["state 2, action 1", "no transitions"],
        ),
        ("no gamma", edited("\"gamma\": 0.9,", ""), vec!["gamma"]),
        (
            "gamma above 1",
            edited("\"gamma\": 0.9,", "\"gamma\": 1.25,"),
            vec!["gamma = 1.25"],
        ),
        (
            "negative probability",
            edited("\"probability\": 0.7", "\"probability\": -0.7"),
            vec!["state 0, action 1", "-0.7"],
        ),
        (
            "terminal state that can be left",
            edited("\"terminal\": [2]", "\"terminal\": [0]"),
            vec!["state 0 is terminal"],
        ),
        (
            "wrong number of names",
            edited("[\"low\", \"high\", \"done\"]", "[\"low\", \"high\"]"),
            vec!["2 state names for 3 states"],
        ),
        (
            "missing states",
            edited("\"states\": 3,", ""),
            vec!["missing field", "states"],
        ),
        (
            "string for a number",
            edited("\"states\": 3,", "\"states\": \"three\","),
            vec!["invalid type"],
        ),
    ];
    let dir = Scratch::new("json-bad");
    for (what, text, words) in cases {
        let message = error_text(parse_json(&text, None));
        for word in &words {
            assert!(
                message.contains(word),
                "{what}: '{message}' does not mention '{word}'"
            );
        }
        // From a file, the message also names the file.
        let path = dir.file("bad.json");
        std::fs::write(&path, &text).unwrap();
        let message = error_text(read_json(&path, None));
        assert_mentions(&message, &path, &words);
    }
    // The no-gamma file is fine once gamma is given.
    assert!(parse_json(&edited("\"gamma\": 0.9,", ""), Some(0.9)).is_ok());
}

#[test]
fn write_mdp_refuses_to_overwrite() {
    let dir = Scratch::new("no-overwrite");
    let robot = stochastic_cleaning_robot();
    for name in ["existing.json", "existing.npz"] {
        let path = dir.file(name);
        std::fs::write(&path, "keep me\n").unwrap();
        let err = write_mdp(&robot, &path).unwrap_err();
        assert!(matches!(err, Error::Io { .. }), "{err:?}");
        assert_mentions(&err.to_string(), &path, &["exists"]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep me\n");
    }
    // A new file is written, and refused the second time.
    let path = dir.file("new.npz");
    write_mdp(&robot, &path).unwrap();
    let written = std::fs::read(&path).unwrap();
    assert!(write_mdp(&forest(3, 4.0, 2.0, 0.1, 0.9).unwrap(), &path).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), written);
    assert_eq!(rows(&read_mdp(&path, None).unwrap()).len(), 12);
    // An unknown extension is refused, and nothing is created.
    let other = dir.file("model.txt");
    assert!(write_mdp(&robot, &other).is_err());
    assert!(!other.exists());
}
