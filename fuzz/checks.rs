//! What every fuzz target checks, shared by the fuzz targets (`fuzz_targets/*.rs`) and the
//! test that replays the saved inputs (`crates/rlcontrol/tests/integration/fuzz_regressions.rs`): a reader
//! given any bytes returns an error or a value, never panics, and never takes memory beyond
//! what the input can describe (the fuzzer's `-rss_limit_mb` enforces it, run with
//! `RLCONTROL_MEMORY_LIMIT` set); what parses is written and read back to the same object.

#![allow(dead_code)]

use std::io::Cursor;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use rlcontrol::experiment::Experiment;
use rlcontrol::files::{
    parse_json, read_npz_from, read_q_table, read_samples, read_transitions, to_json, write_npz,
    write_q_table, write_samples, write_transitions_csv,
};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::systems::{Gridworld, build_system};

/// The discrete actions the sample files are read with.
const ACTIONS: [f64; 5] = [-10.0, -5.0, 0.0, 5.0, 10.0];

/// A path of a fresh scratch file of this process with extension `extension` (in memory where
/// the system offers it); the caller removes it.
fn scratch(extension: &str) -> PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let shm = std::path::Path::new("/dev/shm");
    let dir = if shm.is_dir() {
        shm.to_path_buf()
    } else {
        std::env::temp_dir()
    };
    dir.join(format!(
        "rlcontrol-fuzz-{}-{}.{extension}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Runs `check` on a scratch file holding `data`, then removes the files it made.
fn with_file(data: &[u8], extension: &str, check: impl FnOnce(&std::path::Path)) {
    let path = scratch(extension);
    std::fs::write(&path, data).expect("the scratch file is written");
    check(&path);
    let _ = std::fs::remove_file(&path);
}

/// Two models are the same: the same table (successors, probabilities, rewards), expected
/// rewards, discount, terminal and initial states.
fn assert_same_model(a: &FiniteMdp, b: &FiniteMdp, what: &str) {
    assert_eq!(
        (a.num_states(), a.num_actions(), a.num_entries()),
        (b.num_states(), b.num_actions(), b.num_entries()),
        "{what}: sizes"
    );
    for x in 0..a.num_states() {
        for u in 0..a.num_actions() {
            let (ra, rb) = (a.row(x, u), b.row(x, u));
            assert_eq!(ra.next, rb.next, "{what}: successors of ({x}, {u})");
            assert_eq!(
                ra.probability, rb.probability,
                "{what}: probabilities of ({x}, {u})"
            );
            assert_eq!(ra.reward, rb.reward, "{what}: rewards of ({x}, {u})");
            assert_eq!(
                a.expected_reward(x, u).to_bits(),
                b.expected_reward(x, u).to_bits(),
                "{what}: expected reward of ({x}, {u})"
            );
        }
    }
    assert_eq!(a.gamma().to_bits(), b.gamma().to_bits(), "{what}: gamma");
    assert_eq!(
        a.terminal_states(),
        b.terminal_states(),
        "{what}: terminal states"
    );
    assert_eq!(
        a.initial_states(),
        b.initial_states(),
        "{what}: initial states"
    );
}

/// `.npz` models (MDPToolbox layout), written back as `.npz`.
pub fn npz_model(data: &[u8]) {
    let Ok(mdp) = read_npz_from(Cursor::new(data), Some(0.9)) else {
        return;
    };
    let path = scratch("npz");
    if write_npz(&mdp, &path).is_ok() {
        let back = rlcontrol::files::read_npz(&path, None).expect("a written model reads back");
        let _ = std::fs::remove_file(&path);
        // Dense arrays keep the transitions. The expected rewards given by R[s, a] come back
        // as the sums Σ p·R[a, s, s'] of the written arrays: equal within the model's
        // tolerance on the probabilities (their sum is 1 within 1e-9).
        assert_eq!(
            mdp.num_entries(),
            back.num_entries(),
            "npz round trip: entries"
        );
        for x in 0..mdp.num_states() {
            for u in 0..mdp.num_actions() {
                assert_eq!(mdp.row(x, u).next, back.row(x, u).next);
                assert_eq!(mdp.row(x, u).probability, back.row(x, u).probability);
                let (a, b) = (mdp.expected_reward(x, u), back.expected_reward(x, u));
                assert!(
                    (a - b).abs() <= 1e-8 * a.abs().max(1.0),
                    "npz round trip: expected reward {a} became {b}"
                );
            }
        }
    }
}

/// Sparse JSON models, written back as JSON.
pub fn mdp_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mdp) = parse_json(text, Some(0.9)) else {
        return;
    };
    let back = parse_json(&to_json(&mdp), None).expect("written JSON reads back");
    assert_same_model(&mdp, &back, "json round trip");
    assert_eq!(
        mdp.state_names(),
        back.state_names(),
        "json round trip: names"
    );
}

/// Logs of transitions (the first byte picks CSV or `.npz`), CSV written back.
pub fn transitions(data: &[u8]) {
    let (extension, rest) = match data.split_first() {
        Some((b, rest)) if b % 2 == 0 => ("csv", rest),
        Some((_, rest)) => ("npz", rest),
        None => return,
    };
    with_file(rest, extension, |path| {
        let Ok(log) = read_transitions(path, 5, 3) else {
            return;
        };
        let written = scratch("csv");
        write_transitions_csv(&written, &log).expect("a log that was read is written");
        let back = read_transitions(&written, 5, 3).expect("a written log reads back");
        let _ = std::fs::remove_file(&written);
        assert_eq!(log, back, "transitions round trip");
    });
}

/// Samples of continuous systems (CSV or `.npz`), written back in the same format.
pub fn samples(data: &[u8]) {
    let (extension, rest) = match data.split_first() {
        Some((b, rest)) if b % 2 == 0 => ("csv", rest),
        Some((_, rest)) => ("npz", rest),
        None => return,
    };
    with_file(rest, extension, |path| {
        let Ok(samples) = read_samples(path, &ACTIONS) else {
            return;
        };
        let written = scratch(extension);
        write_samples(&written, &samples, &ACTIONS).expect("samples that were read are written");
        let back = read_samples(&written, &ACTIONS).expect("written samples read back");
        let _ = std::fs::remove_file(&written);
        assert_eq!(samples, back, "samples round trip");
    });
}

/// Q-tables (JSON or `.npz`), written back in the same format.
pub fn q_table(data: &[u8]) {
    let (extension, rest) = match data.split_first() {
        Some((b, rest)) if b % 2 == 0 => ("json", rest),
        Some((_, rest)) => ("npz", rest),
        None => return,
    };
    with_file(rest, extension, |path| {
        let Ok(q) = read_q_table(path) else {
            return;
        };
        let written = scratch(extension);
        write_q_table(&q, &written).expect("a table that was read is written");
        let back = read_q_table(&written).expect("a written table reads back");
        let _ = std::fs::remove_file(&written);
        assert_eq!(q, back, "q-table round trip");
    });
}

/// Experiment, sweep and fit files (TOML).
pub fn toml_files(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Experiment::from_toml(text);
    }
}

/// Gridworld maps, and the model of what parses.
pub fn gridworld_map(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(world) = Gridworld::parse(text) {
            let _ = world.to_mdp(1.0, 0.9);
        }
    }
}

/// `name:key=value,...` specifications of the built-in systems.
pub fn system_spec(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        // A map file named by the input is not what this target reads.
        if !text.contains("map") {
            let _ = build_system(text);
        }
    }
}
