//! The continuous systems through the catalog and the experiment layer: every experiment file
//! parses, a fit on the car on the hill never beats the exact optimum of its breadth-first
//! search, and the four-dimensional systems run through fits and online experiments.

use std::path::Path;

use rlcontrol::experiment::{Experiment, ExperimentResult};
use rlcontrol::observe::NoObserver;
use rlcontrol::systems::{BuiltSystem, CarOnHill, ContinuousSystem, SYSTEMS, SystemKind};
use rlcontrol::systems::{OptimalReturn, build_system};

#[test]
fn every_experiment_file_parses_and_names_a_known_system() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let neural = path.to_string_lossy().contains("neural");
        if path.extension().is_some_and(|e| e == "toml") && (cfg!(feature = "neural") || !neural) {
            // The neural fit files need the `neural` feature (candle).
            Experiment::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            count += 1;
        }
    }
    assert!(count >= 28, "{count} experiment files");
}

#[test]
fn every_continuous_catalog_entry_is_a_continuous_system_of_that_name() {
    for info in SYSTEMS.iter().filter(|s| s.kind == SystemKind::Continuous) {
        let BuiltSystem::Continuous(system) = build_system(info.name).unwrap() else {
            panic!("{} is not continuous", info.name);
        };
        assert_eq!(system.name(), info.name);
    }
    let err = build_system("cart-pole:integrator=leapfrog").unwrap_err();
    assert!(err.to_string().contains("euler or semi-implicit"), "{err}");
    assert!(build_system("car-on-hill:substeps=0").is_err());
    assert!(build_system("acrobot:gamma=1").is_err());
    let car = build_system("car-on-hill:substeps=10").unwrap();
    assert!(
        matches!(car, BuiltSystem::Continuous(ContinuousSystem::CarOnHill(c)) if c.substeps == 10)
    );
}

fn fit(text: &str) -> rlcontrol::experiment::FitResult {
    match Experiment::from_toml(text)
        .unwrap()
        .run(&mut NoObserver)
        .unwrap()
    {
        ExperimentResult::Fit(result) => *result,
        _ => panic!("not a fit"),
    }
}

#[test]
fn a_fit_on_the_car_never_beats_the_exact_optimum() {
    let result = fit(r#"
        system = "car-on-hill"
        actions = [-4, 4]
        evaluation_steps = 100
        [algorithm]
        kind = "fuzzy-q-iteration"
        tolerance = 1e-6
        [approximator]
        kind = "triangular"
        centres = [21, 21]
    "#);
    let car = CarOnHill::default();
    let optimum = car.optimal_return(&[-0.5, 0.0], 20).unwrap();
    let OptimalReturn::Reached { steps: 19, value } = optimum else {
        panic!("{optimum:?}");
    };
    // No policy does better than the optimum; the fuzzy policy's return from the bottom is
    // γ^(k−1) for the k steps it takes to the top, or ≤ 0 if it never gets there.
    assert!(
        result.return_from_x0 <= value + 1e-12,
        "{}",
        result.return_from_x0
    );
    assert_eq!(result.evaluation_states, 289);
    assert!(result.mean_return.abs() <= 1.0);
    assert_eq!(result.test_trajectory.dimension, 2);
}

#[test]
fn four_dimensional_systems_run_through_fits_and_online_experiments() {
    let result = fit(r#"
        system = "cart-pole"
        actions = [-10, 10]
        evaluation_steps = 50
        [algorithm]
        kind = "fitted-q-iteration"
        max_iterations = 5
        [approximator]
        kind = "triangular"
        centres = [3, 3, 3, 3]
        [samples]
        kind = "uniform"
        count = 400
        seed = 3
    "#);
    assert_eq!(result.evaluation_states, 81);
    assert_eq!(result.test_trajectory.dimension, 4);
    // A reward of 1 per step: returns lie in [1, 1/(1−γ)].
    assert!(result.return_from_x0 >= 1.0 && result.return_from_x0 <= 100.0);
    let online = Experiment::from_toml(
        r#"
        runs = 2
        system = "acrobot"
        actions = [-1, 0, 1]
        trials = 3
        max_steps = 50
        evaluation_steps = 50
        reference = { kind = "return", value = -10.0 }
        [algorithm]
        kind = "approx-q-learning"
        [approximator]
        kind = "rbf"
        centres = [3, 3, 3, 3]
    "#,
    )
    .unwrap()
    .run(&mut NoObserver)
    .unwrap();
    let ExperimentResult::Control(online) = online else {
        panic!("not an online experiment");
    };
    assert_eq!(online.runs.len(), 2);
    assert!(online.runs.iter().all(|r| r.trajectory.dimension == 4));
}
