//! Parameter sweeps: a cell's result is exactly its experiment's alone, blocks of runs
//! assemble into the sweep's result bit for bit, and bad sweep tables are named.

use rlcontrol::experiment::{CellRuns, Experiment, ExperimentResult, Sweep};
use rlcontrol::observe::NoObserver;

const TABULAR: &str = r#"
system = "cleaning-robot"
runs = 6
trials = 12
seed = 3
max_steps = 100
[algorithm]
kind = "q-lambda"
lambda = 0.5
traces = "replacing"
alpha = { kind = "constant", value = 0.5 }
exploration = { kind = "epsilon-greedy", epsilon = { kind = "constant", value = 0.3 } }
"#;

fn sweep(text: &str) -> Sweep {
    match Experiment::from_toml(text).unwrap() {
        Experiment::Sweep(sweep) => *sweep,
        other => panic!("not a sweep: {}", other.title()),
    }
}

#[test]
fn cells_are_the_cartesian_product_first_parameter_slowest() {
    let text = format!(
        "{TABULAR}[sweep]\n\"algorithm.lambda\" = [0.0, 0.9]\n\"algorithm.alpha.value\" = {{ start = 0.1, stop = 0.5, step = 0.2 }}\n"
    );
    let sweep = sweep(&text);
    let labels: Vec<String> = sweep.cells().iter().map(|c| c.label()).collect();
    assert_eq!(labels.len(), 6);
    assert_eq!(
        labels[0],
        "algorithm.lambda = 0.0, algorithm.alpha.value = 0.1"
    );
    assert_eq!(
        labels[1],
        "algorithm.lambda = 0.0, algorithm.alpha.value = 0.30000000000000004"
    );
    assert_eq!(
        labels[5],
        "algorithm.lambda = 0.9, algorithm.alpha.value = 0.5"
    );
    assert_eq!(sweep.total_trials(), 6 * 6 * 12);
}

#[test]
fn a_cell_equals_its_experiment_run_alone_bit_for_bit() {
    let text = format!("{TABULAR}[sweep]\n\"algorithm.lambda\" = [0.0, 0.9]\nseed = [3, 4]\n");
    let result = match Experiment::from_toml(&text)
        .unwrap()
        .run(&mut NoObserver)
        .unwrap()
    {
        ExperimentResult::Sweep(result) => result,
        _ => panic!("a sweep gives a sweep result"),
    };
    assert_eq!(result.results.len(), 4);
    let alone = TABULAR
        .replace("lambda = 0.5", "lambda = 0.9")
        .replace("seed = 3", "seed = 4");
    let ExperimentResult::Tabular(expected) = Experiment::from_toml(&alone)
        .unwrap()
        .run(&mut NoObserver)
        .unwrap()
    else {
        panic!("tabular")
    };
    let ExperimentResult::Tabular(cell) = &result.results[3] else {
        panic!("tabular")
    };
    assert_eq!(cell.runs, expected.runs);
    assert_eq!(cell.aggregate, expected.aggregate);
    // Another cell differs (λ changes the updates).
    let ExperimentResult::Tabular(other) = &result.results[1] else {
        panic!("tabular")
    };
    assert_ne!(other.runs, expected.runs);
    // The tidy table has a row per cell, run and trial, plus the header.
    assert_eq!(result.table_csv().lines().count(), 1 + 4 * 6 * 12);
}

#[test]
fn blocks_of_runs_assemble_into_the_sweep_result() {
    let text = format!("{TABULAR}[sweep]\n\"algorithm.lambda\" = [0.0, 0.5, 0.9]\n");
    let sweep = sweep(&text);
    let whole = sweep.run(&mut NoObserver).unwrap();
    let mut blocks = Vec::new();
    for cell in sweep.cells() {
        for range in [0..2, 2..5, 5..6] {
            blocks.push((cell.index, cell.run_block(range, None).unwrap()));
        }
    }
    // Blocks travel as JSON (as they would from other machines).
    let blocks: Vec<(usize, CellRuns)> = blocks
        .into_iter()
        .map(|(i, b)| {
            (
                i,
                serde_json::from_str(&serde_json::to_string(&b).unwrap()).unwrap(),
            )
        })
        .collect();
    let assembled = sweep.assemble(blocks.clone()).unwrap();
    for (a, b) in assembled.results.iter().zip(&whole.results) {
        let (ExperimentResult::Tabular(a), ExperimentResult::Tabular(b)) = (a, b) else {
            panic!("tabular")
        };
        assert_eq!(a, b);
    }
    assert_eq!(assembled.table_csv(), whole.table_csv());
    // A missing block is an error naming the cell.
    let err = sweep
        .assemble(blocks[1..].to_vec())
        .unwrap_err()
        .to_string();
    assert!(err.contains("cell 0") && err.contains("4 runs"), "{err}");
}

#[test]
fn online_blocks_assemble_with_the_reference_of_the_first() {
    let text = r#"
system = "dc-motor"
actions = [-10, 0, 10]
runs = 3
trials = 3
max_steps = 40
seed = 2
evaluation_steps = 40
reference = { kind = "fuzzy-q-iteration", centres = [11, 11] }
[algorithm]
kind = "approx-q-learning"
alpha = { kind = "constant", value = 0.1 }
exploration = { kind = "epsilon-greedy", epsilon = { kind = "constant", value = 0.2 } }
[approximator]
kind = "triangular"
centres = [5, 5]
[sweep]
"algorithm.alpha.value" = [0.1, 0.2]
"#;
    let sweep = sweep(text);
    let whole = sweep.run(&mut NoObserver).unwrap();
    let mut blocks = Vec::new();
    for cell in sweep.cells() {
        let CellRuns::Control { reference, runs } = cell.run_block(0..1, None).unwrap() else {
            panic!("online")
        };
        blocks.push((cell.index, CellRuns::Control { reference, runs }));
        blocks.push((cell.index, cell.run_block(1..3, Some(reference)).unwrap()));
    }
    let assembled = sweep.assemble(blocks).unwrap();
    for (a, b) in assembled.results.iter().zip(&whole.results) {
        let (ExperimentResult::Control(a), ExperimentResult::Control(b)) = (a, b) else {
            panic!("online")
        };
        assert_eq!(a.runs, b.runs);
        assert_eq!(a.greedy_return, b.greedy_return);
        assert_eq!(a.reference.to_bits(), b.reference.to_bits());
    }
}

#[test]
fn bad_sweep_tables_are_named() {
    let cases = [
        ("\"algorithm.lambda\" = []\n", "empty list"),
        ("\"algorithm.lambda\" = 0.5\n", "single value"),
        (
            "\"algorithm.lambda\" = { start = 1.0, stop = 0.0, step = 0.1 }\n",
            "empty",
        ),
        (
            "\"algorithm.lambda\" = { start = 0.0, stop = 1.0, stride = 0.1 }\n",
            "stride",
        ),
        ("\"nothing.lambda\" = [0.1]\n", "nothing"),
        (
            "\"algorithm.lambda\" = [0.5, 2.0]\n",
            "cell 1 (algorithm.lambda = 2.0)",
        ),
        ("\"algorithm.lambdas\" = [0.5]\n", "lambdas"),
        (
            "\"trials\" = { start = 1, stop = 100000000, step = 1 }\n",
            "range of",
        ),
    ];
    for (sweep, expected) in cases {
        let text = format!("{TABULAR}[sweep]\n{sweep}");
        let err = Experiment::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains(expected), "{sweep}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let text = format!(
        "{TABULAR}[sweep]\nruns = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\nseed = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\ntrials = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\nmax_steps = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]\n"
    );
    let err = Experiment::from_toml(&text).unwrap_err().to_string();
    assert!(err.contains("10000 cells"), "{err}");
}
