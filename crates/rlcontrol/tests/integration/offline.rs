//! Exact references of the batch methods (SPEC §8): on finite MDPs embedded as 1-D
//! continuous systems, with one-hot (tabular) features, the approximate methods must equal the
//! tabular ones.

use rlcontrol::approx::LinearQ;
use rlcontrol::approx::basis::OneHot;
use rlcontrol::approx::{QApproximator, QRegressor, StateActions};
use rlcontrol::data::Samples;
use rlcontrol::dp::{EvaluationMethod, FixedPolicy, PolicyEvaluation, PolicyIteration, QIteration};
use rlcontrol::mdp::{Embedded, FiniteMdp};
use rlcontrol::offline::{
    Batch, FittedQIteration, FuzzyQIteration, InitialPolicy, Lspi, LstdqProblem, ModelBased,
};
use rlcontrol::solver::{Solver, Termination};
use rlcontrol::systems::{cleaning_robot, stochastic_cleaning_robot};
use rlcontrol::tabular::QTable;

/// Every (x, u, x') of `mdp` as samples, each repeated in proportion to its probability
/// (`copies` per unit of probability), so the samples' empirical distribution is the model's.
fn exhaustive_samples(mdp: &FiniteMdp, copies: f64) -> Samples {
    let mut samples = Samples {
        dimension: 1,
        ..Samples::default()
    };
    for x in 0..mdp.num_states() {
        for u in 0..mdp.num_actions() {
            let row = mdp.row(x, u);
            for ((&next, &p), &r) in row.next.iter().zip(row.probability).zip(row.reward) {
                let count = (p * copies).round() as usize;
                assert!(
                    ((count as f64) - p * copies).abs() < 1e-9,
                    "probability {p} is not a multiple of 1/{copies}"
                );
                for _ in 0..count {
                    samples.push(
                        &[x as f64],
                        u,
                        r,
                        &[next as f64],
                        mdp.terminal_states()[next as usize],
                    );
                }
            }
        }
    }
    samples
}

fn as_table(theta: &[f64], states: usize, actions: usize) -> QTable {
    // LinearQ layout θ[j·N + i] → Q(i, j).
    let mut q = QTable::zeros(states, actions);
    for j in 0..actions {
        for i in 0..states {
            q.set(i, j, theta[j * states + i]);
        }
    }
    q
}

#[test]
fn fuzzy_q_iteration_on_the_robot_grid_is_q_iteration() {
    let robot = cleaning_robot();
    let fuzzy = FuzzyQIteration {
        tolerance: 0.0,
        max_iterations: 100,
        ..Default::default()
    }
    .solve(&ModelBased {
        system: &Embedded(robot.clone()),
        basis: OneHot::new(6),
    })
    .unwrap();
    let exact = QIteration {
        tolerance: 0.0,
        ..QIteration::default()
    }
    .solve(&robot)
    .unwrap();
    assert_eq!(fuzzy.termination, Termination::Converged);
    assert_eq!(fuzzy.iterations, exact.iterations);
    assert_eq!(fuzzy.residuals, exact.residuals);
    assert_eq!(as_table(&fuzzy.q.theta, 6, 2), exact.q);
}

#[test]
fn lstdq_with_one_hot_features_is_exact_policy_evaluation() {
    let robot = stochastic_cleaning_robot();
    // Probabilities 0.8 / 0.15 / 0.05: 20 copies per unit reproduce them exactly.
    let samples = exhaustive_samples(&robot, 20.0);
    let problem = LstdqProblem::new(&OneHot::new(6), 2, robot.gamma(), &samples).unwrap();
    for policy in [
        [0usize, 0, 0, 0, 0, 0],
        [0, 0, 1, 1, 1, 0],
        [1, 1, 0, 1, 0, 1],
    ] {
        let next_actions: Vec<usize> = (0..samples.len())
            .map(|i| policy[samples.next_state(i)[0] as usize])
            .collect();
        let theta = problem.evaluate(&next_actions, 0.0).unwrap();
        let exact = PolicyEvaluation {
            method: EvaluationMethod::Exact,
            ..Default::default()
        }
        .solve(&FixedPolicy {
            mdp: &robot,
            policy: &policy,
        })
        .unwrap()
        .q;
        let lstdq = as_table(&theta, 6, 2);
        assert!(
            lstdq.max_distance(&exact) < 1e-12,
            "policy {policy:?}: {}",
            lstdq.max_distance(&exact)
        );
    }
}

#[test]
fn lspi_with_one_hot_features_reaches_the_optimal_policy() {
    let robot = stochastic_cleaning_robot();
    let samples = exhaustive_samples(&robot, 20.0);
    let result = Lspi {
        initial_policy: InitialPolicy::Constant(0),
        ..Lspi::default()
    }
    .solve(&Batch::new(
        &samples,
        robot.gamma(),
        LinearQ::zeros(OneHot::new(6), 2),
    ))
    .unwrap();
    assert_eq!(result.termination, Termination::Converged);
    let q = as_table(&result.q.theta, 6, 2);
    let optimal = PolicyIteration {
        evaluation: EvaluationMethod::Exact,
        ..Default::default()
    }
    .solve(&robot)
    .unwrap();
    assert_eq!(&q.greedy_policy()[1..5], &optimal.policy[1..5]);
    assert!(q.max_distance(&optimal.q) < 1e-10);
}

#[test]
fn a_singular_lstdq_system_is_an_error_unless_a_ridge_is_set() {
    // Cleaning-robot moves to the left; only action 0 is ever sampled: the block of action 1 is all zero.
    let mut samples = Samples {
        dimension: 1,
        ..Samples::default()
    };
    for x in 1..5 {
        samples.push(
            &[x as f64],
            0,
            if x == 1 { 1.0 } else { 0.0 },
            &[(x - 1) as f64],
            x == 1,
        );
    }
    let problem = LstdqProblem::new(&OneHot::new(6), 2, 0.5, &samples).unwrap();
    let err = problem.evaluate(&vec![0; samples.len()], 0.0).unwrap_err();
    assert!(
        matches!(err, rlcontrol::Error::Singular(_)) && err.to_string().contains("ridge"),
        "{err}"
    );
    assert!(problem.evaluate(&vec![0; samples.len()], 1e-6).is_ok());
}

/// A tabular regressor: Q(x, u) is the mean of the targets of the samples at (x, u).
#[derive(Clone)]
struct Tabular {
    q: QTable,
}

impl QApproximator for Tabular {
    type Scratch = ();
    fn num_actions(&self) -> usize {
        self.q.num_actions()
    }
    fn q_values(&self, x: &[f64], _: &mut (), out: &mut [f64]) {
        out.copy_from_slice(self.q.row(x[0].round() as usize));
    }
}

impl QRegressor for Tabular {
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> rlcontrol::Result<()> {
        let mut sums = QTable::zeros(self.q.num_states(), self.q.num_actions());
        let mut counts = QTable::zeros(self.q.num_states(), self.q.num_actions());
        for (i, &t) in targets.iter().enumerate() {
            let (x, u) = (inputs.state(i)[0].round() as usize, inputs.actions[i]);
            sums.set(x, u, sums.get(x, u) + t);
            counts.set(x, u, counts.get(x, u) + 1.0);
        }
        for x in 0..self.q.num_states() {
            for u in 0..self.q.num_actions() {
                if counts.get(x, u) > 0.0 {
                    self.q.set(x, u, sums.get(x, u) / counts.get(x, u));
                }
            }
        }
        Ok(())
    }
}

#[test]
fn fitted_q_iteration_with_a_tabular_regressor_is_q_iteration() {
    let robot = cleaning_robot();
    let samples = exhaustive_samples(&robot, 1.0);
    let fitted = FittedQIteration {
        tolerance: 0.0,
        max_iterations: 100,
        oscillation_window: 0,
        ..Default::default()
    }
    .solve(&Batch::new(
        &samples,
        robot.gamma(),
        Tabular {
            q: QTable::zeros(6, 2),
        },
    ))
    .unwrap();
    let exact = QIteration {
        tolerance: 0.0,
        ..QIteration::default()
    }
    .solve(&robot)
    .unwrap();
    assert_eq!(fitted.termination, Termination::Converged);
    assert_eq!(fitted.q.q, exact.q);
    assert_eq!(fitted.iterations, exact.iterations);
}

#[test]
fn fitted_q_iteration_reports_a_limit_cycle() {
    // A regressor that alternates between two fits: the targets cycle with period 2.
    #[derive(Clone)]
    struct Flip {
        phase: bool,
    }
    impl QApproximator for Flip {
        type Scratch = ();
        fn num_actions(&self) -> usize {
            1
        }
        fn q_values(&self, _: &[f64], _: &mut (), out: &mut [f64]) {
            out[0] = if self.phase { 1.0 } else { 0.0 };
        }
    }
    impl QRegressor for Flip {
        fn fit(&mut self, _: &StateActions, _: &[f64]) -> rlcontrol::Result<()> {
            self.phase = !self.phase;
            Ok(())
        }
    }
    let mut samples = Samples {
        dimension: 1,
        ..Samples::default()
    };
    samples.push(&[0.0], 0, 0.0, &[0.0], false);
    let result = FittedQIteration {
        tolerance: 1e-3,
        max_iterations: 50,
        oscillation_window: 5,
        ..Default::default()
    }
    .solve(&Batch::new(&samples, 0.5, Flip { phase: true }))
    .unwrap();
    assert_eq!(
        result.termination,
        Termination::Oscillating {
            period: 2,
            amplitude: 0.5
        }
    );
}

#[test]
fn approximate_policy_iteration_with_a_tabular_regressor_finds_h_star() {
    use rlcontrol::offline::ApproximatePolicyIteration;
    let robot = cleaning_robot();
    let samples = exhaustive_samples(&robot, 1.0);
    let result = ApproximatePolicyIteration {
        tolerance: 0.0,
        ..Default::default()
    }
    .solve(&Batch::new(
        &samples,
        robot.gamma(),
        Tabular {
            q: QTable::zeros(6, 2),
        },
    ))
    .unwrap();
    assert_eq!(result.termination, Termination::Converged);
    let exact = QIteration::default().solve(&robot).unwrap().q;
    assert_eq!(
        &result.q.q.greedy_policy()[1..5],
        &exact.greedy_policy()[1..5]
    );
    assert_eq!(result.q.q, exact);
}
