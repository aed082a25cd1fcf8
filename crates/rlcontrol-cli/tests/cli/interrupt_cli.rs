//! `rlcontrol run` interrupted by Ctrl-C (SIGINT, sent with `kill -INT`) over the results of
//! an earlier run: the earlier files stay untouched until new ones are complete, and no
//! truncated or temporary file is left, whenever the signals come.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "rlcontrol-cli-interrupt-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Every file under `dir`, recursively, with its bytes: equal maps mean that no file was
/// changed, added (a temporary one) or removed.
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut found = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(contents(&path));
        } else {
            found.insert(path.clone(), std::fs::read(&path).unwrap());
        }
    }
    found
}

/// A Q-learning experiment file of `trials` trials of 2 runs on `system`.
fn experiment(dir: &Path, system: &str, trials: usize, max_steps: usize) -> PathBuf {
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        format!(
            "system = \"{system}\"\nruns = 2\ntrials = {trials}\nseed = 1\nmax_steps = {max_steps}\n\
             [algorithm]\nkind = \"q-learning\"\n"
        ),
    )
    .unwrap();
    file
}

/// The results of a short run of `file` in `out`, complete, as the earlier results.
fn earlier_results(file: &Path, out: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let done = Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(["run", text(file), "--out", text(out), "--trials", "20"])
        .output()
        .unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let earlier = contents(out);
    assert_eq!(earlier.len(), 11, "{:?}", earlier.keys());
    earlier
}

/// `run FILE --out OUT --overwrite`, started.
fn overwrite(file: &Path, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rlcontrol"))
        .args(["run", text(file), "--out", text(out), "--overwrite"])
        .env("RLCONTROL_MEMORY_LIMIT", "4G")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Ctrl-C.
fn interrupt(child: &Child) {
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn an_interrupted_overwrite_keeps_every_earlier_file() {
    let dir = scratch("overwrite");
    // 2 × 200000 trials of up to 1000 steps: minutes of learning, interrupted after a second.
    let file = experiment(&dir, "gridworld", 200_000, 1000);
    let out = dir.join("out");
    let earlier = earlier_results(&file, &out);
    let child = overwrite(&file, &out);
    std::thread::sleep(Duration::from_secs(1));
    // The runs stop after their current trial; the partial results replace nothing.
    interrupt(&child);
    let output = child.wait_with_output().unwrap();
    assert_ne!(
        output.status.code(),
        Some(101),
        "panicked: {}",
        stderr(&output)
    );
    assert!(
        contents(&out) == earlier,
        "an earlier file changed, or a file was left: {:?}",
        contents(&out).keys()
    );
    if output.status.success() {
        let message = stderr(&output);
        assert!(
            message.contains("nothing written; the earlier results") && message.contains("kept"),
            "{message}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_ctrl_c_while_results_are_written_leaves_no_part_of_them() {
    let dir = scratch("writing");
    // 2 × 100000 short trials: a second of learning, then a runs.csv of 34 MB to write.
    let file = experiment(&dir, "cleaning-robot", 100_000, 100);
    let out = dir.join("out");
    let earlier = earlier_results(&file, &out);
    let mut child = overwrite(&file, &out);
    // The learning is over when the files of its result begin to be written.
    let deadline = Instant::now() + Duration::from_secs(300);
    let writing = loop {
        let staging = std::fs::read_dir(&out)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().starts_with('.'));
        if staging {
            break true;
        }
        if child.try_wait().unwrap().is_some() || Instant::now() > deadline {
            break false;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    assert!(writing, "the results were never written");
    // The first Ctrl-C lets the complete result be written; the second ends the process.
    interrupt(&child);
    std::thread::sleep(Duration::from_millis(20));
    interrupt(&child);
    let output = child.wait_with_output().unwrap();
    let after = contents(&out);
    match output.status.code() {
        // Ended while writing: the earlier results are whole and nothing else is left.
        Some(130) => assert!(
            after == earlier,
            "an earlier file changed, or a file was left: {:?}",
            after.keys()
        ),
        // The new files were all in place before the second signal: complete ones, by the
        // same names, no temporary file.
        Some(0) => {
            assert_eq!(
                after.keys().collect::<Vec<_>>(),
                earlier.keys().collect::<Vec<_>>()
            );
            let runs = String::from_utf8(after[&out.join("runs.csv")].clone()).unwrap();
            assert_eq!(runs.lines().count(), 1 + 2 * 100_000);
            assert!(runs.ends_with('\n'));
        }
        other => panic!("exit {other:?}: {}", stderr(&output)),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
