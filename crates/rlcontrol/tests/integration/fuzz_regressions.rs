//! Replays the inputs the fuzzers found worth keeping (`fuzz/regressions/<target>/`) through
//! the same checks the fuzz targets run (`fuzz/checks.rs`): no reader panics on them and what
//! parses reads back the same after a write.

#[path = "../../../../fuzz/checks.rs"]
mod checks;

use std::path::Path;

/// A fuzz target's check of one input.
type Check = fn(&[u8]);

#[test]
fn the_saved_fuzz_inputs_replay_without_a_panic() {
    let targets: [(&str, Check); 8] = [
        ("npz_model", checks::npz_model),
        ("mdp_json", checks::mdp_json),
        ("transitions", checks::transitions),
        ("samples", checks::samples),
        ("q_table", checks::q_table),
        ("toml_files", checks::toml_files),
        ("gridworld_map", checks::gridworld_map),
        ("system_spec", checks::system_spec),
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    let mut replayed = 0;
    for (target, check) in targets {
        let dir = root.join(target);
        assert!(dir.is_dir(), "{} is missing", dir.display());
        let mut inputs: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        inputs.sort();
        for input in inputs {
            check(&std::fs::read(&input).unwrap());
            replayed += 1;
        }
    }
    assert!(replayed >= 8, "only {replayed} inputs replayed");
}
