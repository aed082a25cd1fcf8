//! The car on the hill: fitted Q-iteration with extra-trees (Ernst et al. 2005's setup), LSPI
//! and fuzzy Q-iteration against the exact optimum, state by state over Ernst et al.'s 289
//! evaluation states.
//!
//! Each method is the fit file `experiments/car_on_hill_<method>.toml`; the optimum of each
//! state is the breadth-first search of `CarOnHill::optimal_return` to `DEPTH` steps (default
//! 20; a state unresolved at that depth is left out of the comparison and counted).
//! `cargo run --release --example car_on_hill_methods [DEPTH]`
use rlcontrol::eval::greedy_return;
use rlcontrol::experiment::Experiment;
use rlcontrol::mdp::DiscreteActions;
use rlcontrol::observe::NoObserver;
use rlcontrol::systems::{CarOnHill, OptimalReturn};

const METHODS: [&str; 3] = ["fitted_trees", "lspi", "fuzzy_q_iteration"];

fn main() -> rlcontrol::Result<()> {
    let depth = match std::env::args().nth(1) {
        Some(d) => d.parse::<usize>().expect("DEPTH is a number of steps"),
        None => 20,
    };
    let car = CarOnHill::default();
    let states = CarOnHill::evaluation_states();
    let start = std::time::Instant::now();
    let optimum: Vec<OptimalReturn> = states
        .iter()
        .map(|x| car.optimal_return(x, depth))
        .collect::<rlcontrol::Result<_>>()?;
    let resolved: Vec<usize> = (0..states.len())
        .filter(|&i| optimum[i].value().is_some())
        .collect();
    let mean_optimum = resolved
        .iter()
        .filter_map(|&i| optimum[i].value())
        .sum::<f64>()
        / resolved.len() as f64;
    println!(
        "exact optimum by breadth-first search to depth {depth}: {} of {} states resolved ({:.1} s), mean optimal return over them {mean_optimum:.4}",
        resolved.len(),
        states.len(),
        start.elapsed().as_secs_f64()
    );
    println!(
        "{:<20} {:>8} {:>10} {:>12} {:>12} {:>9} {:>8}",
        "method", "fit (s)", "J(x0)", "mean J(289)", "mean J(res.)", "mean gap", "optimal"
    );
    for method in METHODS {
        let path = format!("experiments/car_on_hill_{method}.toml");
        let Experiment::Fit(fit) = Experiment::from_file(&path)? else {
            panic!("{path} is not a fit file");
        };
        let result = fit.run(&mut NoObserver)?;
        let system = DiscreteActions::from_list(car.clone(), &fit.actions)?;
        let returns: Vec<f64> = states
            .iter()
            .map(|&x| greedy_return(&system, &result.q, x, fit.evaluation_steps))
            .collect();
        let mean_resolved =
            resolved.iter().map(|&i| returns[i]).sum::<f64>() / resolved.len() as f64;
        let gaps: Vec<f64> = resolved
            .iter()
            .map(|&i| optimum[i].value().unwrap_or(f64::NAN) - returns[i])
            .collect();
        let optimal = gaps.iter().filter(|g| g.abs() < 1e-9).count();
        println!(
            "{:<20} {:>8.1} {:>10.4} {:>12.4} {:>12.4} {:>9.4} {:>4}/{:<3}",
            method,
            result.fit_seconds,
            result.return_from_x0,
            result.mean_return,
            mean_resolved,
            gaps.iter().sum::<f64>() / gaps.len() as f64,
            optimal,
            gaps.len()
        );
    }
    Ok(())
}
