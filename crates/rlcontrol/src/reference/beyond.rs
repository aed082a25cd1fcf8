//! Beyond the notes: the benchmarks and methods of the book the notes follow (Buşoniu,
//! Babuška, De Schutter & Ernst 2010) and of the papers it cites, checked against exact
//! references — the car on the hill's optimum by breadth-first search (Ernst et al. 2005),
//! cross-entropy policy search against the fuzzy-Q-iteration reference of the DC motor, and
//! the online variants against the learners they reduce to (approximate SARSA(λ) with λ = 0,
//! replay-only ER with N = 0, approximate Dyna-Q with N = 0) — and the further benchmark
//! systems: fuzzy Q-iteration on the cart-pole, mountain car, acrobot and robot arm.

use super::{Check, Report, Source, experiment, wrong_kind};
use crate::eval::greedy_return;
use crate::experiment::{Experiment, ExperimentResult, FitAlgorithm};
use crate::mdp::{DiscreteActions, System};
use crate::observe::NoObserver;
use crate::offline::{CrossEntropyPolicySearch, ModelBased};
use crate::solver::Solver;
use crate::systems::{CarOnHill, DcMotor, OptimalReturn};

const CAR: &str = "car on the hill";
const CE: &str = "cross-entropy policy search";
const ONLINE: &str = "online variants";

/// The car's fuzzy-Q-iteration fit file.
const CAR_FUZZY: (&str, &str) = experiment_file!("car_on_hill_fuzzy_q_iteration.toml");
/// The DC motor's fuzzy-Q-iteration reference file.
const MOTOR_FUZZY: (&str, &str) = experiment_file!("dc_motor_fuzzy_q_iteration.toml");

/// The checks of the section, pushed into `report` one by one.
pub fn checks(report: &mut Report<'_>) -> Result<(), crate::Error> {
    car_checks(report)?;
    cross_entropy_checks(report)?;
    online_checks(report)?;
    super::benchmarks::checks(report)
}

fn car_checks(report: &mut Report<'_>) -> crate::Result<()> {
    let car = CarOnHill::default();
    let optimum = car.optimal_return(&[-0.5, 0.0], 20)?;
    let (steps, value) = match optimum {
        OptimalReturn::Reached { steps, value } => (steps, value),
        _ => (0, f64::NAN),
    };
    report.push(Check::new(
        CAR,
        Source::Toolbox,
        "fewest steps from (-0.5, 0) to the top, breadth-first search (optimal return 0.95^(k-1))",
        format!("{steps} steps, {value:.6}"),
        "a finite number of steps",
        steps > 0,
    ));
    // Policies that reach the top in the fewest steps attain the optimum exactly.
    let Experiment::Fit(fit) = experiment(CAR_FUZZY)? else {
        return Err(wrong_kind(CAR_FUZZY.0, "a fit experiment"));
    };
    let result = fit.run(&mut NoObserver)?;
    report.push(Check::new(
        CAR,
        Source::Toolbox,
        "fuzzy Q-iteration, 41 x 41 grid: greedy return from (-0.5, 0)",
        format!("{:.6}", result.return_from_x0),
        format!("{value:.6} (the optimum)"),
        (result.return_from_x0 - value).abs() < 1e-12,
    ));
    let system = DiscreteActions::from_list(car.clone(), &car.preset().actions)?;
    let search = CrossEntropyPolicySearch::default().solve(&system)?;
    let ce = greedy_return(&system, &search.policy, system.test_state(), 100);
    report.push(Check::new(
        CAR,
        Source::Toolbox,
        "cross-entropy policy search, 9 RBFs: return from (-0.5, 0)",
        format!("{ce:.6}"),
        format!("{value:.6} (the optimum)"),
        (ce - value).abs() < 1e-12,
    ));
    Ok(())
}

fn cross_entropy_checks(report: &mut Report<'_>) -> crate::Result<()> {
    let Experiment::Fit(fit) = experiment(MOTOR_FUZZY)? else {
        return Err(wrong_kind(MOTOR_FUZZY.0, "a fit experiment"));
    };
    let FitAlgorithm::FuzzyQIteration(settings) = &fit.algorithm else {
        return Err(wrong_kind(MOTOR_FUZZY.0, "fuzzy Q-iteration"));
    };
    let system = DiscreteActions::from_list(DcMotor::default(), &fit.actions)?;
    let (low, high) = crate::mdp::state_box(&system)?;
    let crate::approx::AnyFeatures::Triangular(grid) = fit.approximator.build(&low, &high)? else {
        return Err(wrong_kind(MOTOR_FUZZY.0, "a triangular grid"));
    };
    let reference = settings.solve(&ModelBased {
        system: &system,
        basis: grid,
    })?;
    let steps = fit.evaluation_steps;
    let x0 = system.test_state();
    let reference_return = greedy_return(&system, &reference.q, x0, steps);
    let search = CrossEntropyPolicySearch::default().solve(&system)?;
    let value = greedy_return(&system, &search.policy, x0, steps);
    let gap = (value - reference_return).abs() / reference_return.abs();
    report.push(Check::new(
        CE,
        Source::Toolbox,
        "DC motor, 9 RBFs, X0 = {[-pi, 0]}: return from [-pi, 0] against fuzzy QI 201 x 101",
        format!(
            "{value:.4} vs {reference_return:.4} ({:.2}% below, {} rollouts)",
            100.0 * gap,
            search.rollouts
        ),
        "within 2%",
        gap <= 0.02,
    ));
    Ok(())
}

/// A short online experiment on the DC motor with the learner `algorithm` (TOML lines).
fn online(algorithm: &str) -> crate::Result<Vec<Vec<f64>>> {
    let text = format!(
        "runs = 2\nsystem = \"dc-motor\"\nactions = [-10, 0, 10]\ntrials = 20\nmax_steps = 100\n\
         evaluation_steps = 100\nseed = 4\nreference = {{ kind = \"return\", value = -450.0 }}\n\
         [algorithm]\n{algorithm}\n[approximator]\nkind = \"triangular\"\ncentres = [7, 7]\n"
    );
    match Experiment::from_toml(&text)?.run(&mut NoObserver)? {
        ExperimentResult::Control(result) => {
            Ok(result.runs.into_iter().map(|r| r.greedy_return).collect())
        }
        _ => Err(crate::Error::Unsupported("not an online experiment".into())),
    }
}

fn online_checks(report: &mut Report<'_>) -> crate::Result<()> {
    let sarsa = online("kind = \"approx-sarsa\"")?;
    let zero = online("kind = \"approx-sarsa-lambda\"\nlambda = 0.0")?;
    report.push(Check::new(
        ONLINE,
        Source::Toolbox,
        "approximate SARSA(lambda) with lambda = 0: greedy returns of 2 runs x 20 trials",
        if sarsa == zero {
            "identical"
        } else {
            "different"
        },
        "identical to approximate SARSA (Alg. 9.2)",
        sarsa == zero,
    ));
    let none = online(
        "kind = \"approx-replay\"\nrule = \"sarsa\"\nreplays = 0\nreplay_only = true\norder = \"recent\"",
    )?;
    let flat = none.iter().all(|run| run.iter().all(|&v| v == run[0]));
    report.push(Check::new(
        ONLINE,
        Source::Toolbox,
        "replay-only ER-SARSA with N = 0: greedy return over 20 trials",
        if flat { "constant" } else { "changing" },
        "constant (nothing is learned)",
        flat,
    ));
    let q_learning = online("kind = \"approx-q-learning\"")?;
    let no_planning = online("kind = \"approx-dyna\"\nplanning_steps = 0\nmodel = \"llr\"")?;
    report.push(Check::new(
        ONLINE,
        Source::Toolbox,
        "approximate Dyna-Q with N = 0: greedy returns of 2 runs x 20 trials",
        if q_learning == no_planning {
            "identical"
        } else {
            "different"
        },
        "identical to approximate Q-learning (Alg. 9.1)",
        q_learning == no_planning,
    ));
    Ok(())
}
