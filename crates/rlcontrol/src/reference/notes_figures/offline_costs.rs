//! Chapter 8's costs and guarantees, measured: the notes' execution times of fitted
//! Q-iteration and LSPI on the DC motor beside this run's (Ex. 8.1–8.2), and the fuzzy
//! Q-iteration bound of §8.3, `‖Q* − Q̂(θ*)‖∞ ≤ 2ε / (1 − γ)` with `ε = min_θ ‖Q* − Q̂(θ)‖∞`,
//! evaluated with the DC motor's γ for coarser grids against the fine reference.

use crate::approx::basis::TriangularGrid;
use crate::approx::{ApproximatorSpec, LinearQ, q_values_batch};
use crate::error::Result;
use crate::experiment::{FitExperiment, FitResult};
use crate::mdp::{System, state_box};
use crate::numeric::compact as number;
use crate::observe::NoObserver;
use crate::reference::{Figure, Report};
use crate::systems::DcMotor;

/// What the DC-motor fits of this run took.
#[derive(Debug, Clone, Copy)]
pub(in crate::reference) struct FitTimes {
    /// Fitted Q-iteration with LLR (Ex. 8.1): seconds of the fit and its iterations.
    pub fitted: (f64, usize),
    /// LSPI (Ex. 8.2): seconds of the fit and its iterations.
    pub lspi: (f64, usize),
}

/// The coarse grids whose fuzzy-Q-iteration solutions are compared with the bound.
const GRIDS: [[usize; 2]; 4] = [[11, 6], [21, 11], [41, 21], [81, 41]];
/// The evaluation nodes: the fine reference's own 201 × 101 grid.
const NODES: [usize; 2] = [201, 101];

/// Chapter 8's table of execution times and the table of the fuzzy-Q-iteration bound.
pub(in crate::reference) fn figures(
    report: &mut Report<'_>,
    times: FitTimes,
    fuzzy: &FitExperiment,
    reference: &FitResult,
) -> Result<()> {
    times_table(report, times, reference);
    bound_table(report, fuzzy, reference)
}

fn times_table(report: &mut Report<'_>, times: FitTimes, reference: &FitResult) {
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let build = if cfg!(debug_assertions) {
        "a debug build"
    } else {
        "a release build"
    };
    let row = |name: &str, notes: &str, (seconds, iterations): (f64, usize)| {
        vec![
            name.to_string(),
            notes.to_string(),
            format!("{seconds:.2} s, {iterations} iterations"),
        ]
    };
    report.figure(Figure::table(
        "ch-8-execution-times",
        "Ex. 8.1-8.2: execution times on the DC motor, the notes' and this run's",
        format!(
            "The notes' times were measured in Matlab 7 on an Intel Core 2 Duo T9550 (2.66 GHz, \
             3 GB RAM); this run's are measured now, on a different machine ({threads} threads \
             available, {build}), for the fits alone (no evaluation), so only the ratio between \
             the two methods is comparable. The notes: LSPI (12 iterations) takes longer than \
             fitted QI (63 iterations) because each iteration is a whole policy evaluation. \
             Here LSPI / fitted QI = {:.2}.",
            times.lspi.0 / times.fitted.0
        ),
        &["method", "the notes", "this run"],
        vec![
            row(
                "fitted Q-iteration, LLR, 15000 samples",
                "about 90 s, 63 iterations",
                times.fitted,
            ),
            row(
                "LSPI, 15 x 9 RBFs, 15000 samples",
                "about 118 s, 12 iterations",
                times.lspi,
            ),
            row(
                "fuzzy Q-iteration 201 x 101 (the reference)",
                "-",
                (reference.fit_seconds, reference.iterations),
            ),
        ],
    ));
}

/// `Q(x, u)` of every node (row-major over the nodes, actions contiguous).
fn on_nodes(q: &impl crate::approx::QApproximator, nodes: &[f64]) -> Result<Vec<f64>> {
    q_values_batch(q, 2, nodes)
}

fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The bound of §8.3 for each coarse grid.
fn bound_table(
    report: &mut Report<'_>,
    fuzzy: &FitExperiment,
    reference: &FitResult,
) -> Result<()> {
    let motor = DcMotor::default();
    let gamma = motor.gamma();
    let (low, high) = state_box(&motor)?;
    let nodes_grid = TriangularGrid::uniform(&low, &high, &NODES)?;
    let nodes: Vec<f64> = (0..NODES[0] * NODES[1])
        .flat_map(|i| nodes_grid.centre(i))
        .collect();
    let q_star = reference.q.q_values_batch(&nodes)?;
    let actions = q_star.len() / (NODES[0] * NODES[1]);
    let mut rows = Vec::new();
    let mut holds = 0;
    for grid in GRIDS {
        // ε: the interpolation of Q* at the grid's centres, one θ, bounds the minimum from above.
        let basis = TriangularGrid::uniform(&low, &high, &grid)?;
        let n = grid[0] * grid[1];
        let centres: Vec<f64> = (0..n).flat_map(|i| basis.centre(i)).collect();
        let at_centres = reference.q.q_values_batch(&centres)?;
        let mut theta = vec![0.0; n * actions];
        for i in 0..n {
            for j in 0..actions {
                theta[j * n + i] = at_centres[i * actions + j];
            }
        }
        let interpolated = LinearQ {
            features: basis,
            actions,
            theta,
        };
        let epsilon = max_distance(&on_nodes(&interpolated, &nodes)?, &q_star);
        let bound = 2.0 * epsilon / (1.0 - gamma);
        // θ*: fuzzy Q-iteration on the coarse grid, the same settings as the reference.
        let coarse = FitExperiment {
            approximator: ApproximatorSpec::Triangular {
                centres: grid.to_vec(),
            },
            ..fuzzy.clone()
        }
        .run(&mut NoObserver)?;
        let error = max_distance(&coarse.q.q_values_batch(&nodes)?, &q_star);
        holds += usize::from(error <= bound);
        rows.push(vec![
            format!("{} x {}", grid[0], grid[1]),
            format!(
                "{} after {} iterations",
                coarse.termination, coarse.iterations
            ),
            number(epsilon),
            number(bound),
            number(error),
            format!("{:.3}", error / bound),
            if error <= bound { "yes" } else { "NO" }.to_string(),
        ]);
    }
    report.figure(Figure::table(
        "ch-8-3-fuzzy-bound",
        "§8.3: the fuzzy Q-iteration bound, evaluated on the DC motor",
        format!(
            "The notes (§8.3): fuzzy Q-iteration converges to theta* with ||Q* - Q(theta*)|| <= \
             2 epsilon / (1 - gamma), epsilon = min_theta ||Q* - Q(theta)||. Here gamma = {} \
             (so 2 / (1 - gamma) = {}); Q* is stood in for by the 201 x 101 reference (itself a \
             fuzzy solution: the notes' own near-optimal solution is found the same way); the \
             sup norms are taken over its {} nodes x {actions} actions; epsilon is measured for \
             theta = Q* at the centres, an upper bound on the minimum, so the bound shown is at \
             least the formula's. The bound holds on {holds} of {} grids.",
            number(gamma),
            number(2.0 / (1.0 - gamma)),
            NODES[0] * NODES[1],
            GRIDS.len()
        ),
        &[
            "grid",
            "fuzzy Q-iteration",
            "epsilon (interpolation)",
            "bound 2 eps / (1 - gamma)",
            "||Q* - Q(theta*)||",
            "error / bound",
            "within",
        ],
        rows,
    ));
    Ok(())
}
