//! An observer that returns `Break` stops every kind of solver after the iteration (or step,
//! or trial) it was told about, and the result says so in its `Termination`.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use rlcontrol::approx::basis::{OneHot, RbfGrid, TriangularGrid};
use rlcontrol::approx::least_squares::FactoredLinearQ;
use rlcontrol::dp::{ClosedLoop, EvaluationMethod, FixedPolicy, Sweep};
use rlcontrol::experiment::{Experiment, TabularExperiment};
use rlcontrol::learning::run_trials;
use rlcontrol::offline::{ApproximatePolicyIteration, Batch, ModelBased};
use rlcontrol::prelude::*;
use rlcontrol::systems::{DcMotor, cleaning_robot, random_mdp, stochastic_cleaning_robot};
use rlcontrol::td::QLearning;

/// Breaks at the `n`-th report of the kind it watches.
#[derive(Default)]
struct BreakAt {
    iteration: Option<usize>,
    inner: Option<usize>,
    step: Option<usize>,
    trial: Option<usize>,
    seen: [usize; 4],
}

fn flow(seen: &mut usize, at: Option<usize>) -> ControlFlow<()> {
    *seen += 1;
    if at == Some(*seen) {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

impl Observer for BreakAt {
    fn on_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        flow(&mut self.seen[0], self.iteration)
    }
    fn on_inner_iteration(&mut self, _: &Iteration<'_>) -> ControlFlow<()> {
        flow(&mut self.seen[1], self.inner)
    }
    fn on_step(&mut self, _: usize, _: f64) -> ControlFlow<()> {
        flow(&mut self.seen[2], self.step)
    }
    fn on_trial_end(&mut self, _: &TrialSummary) -> ControlFlow<()> {
        flow(&mut self.seen[3], self.trial)
    }
}

fn at_iteration(n: usize) -> BreakAt {
    BreakAt {
        iteration: Some(n),
        ..BreakAt::default()
    }
}

#[test]
fn exact_dp_stops_when_asked() {
    let robot = stochastic_cleaning_robot();
    let q = QIteration::default()
        .solve_observed(&robot, &mut at_iteration(3))
        .unwrap();
    assert_eq!((q.iterations, q.termination), (3, Termination::Stopped));
    assert_eq!(q.residuals.len(), 3);

    let pi = PolicyIteration::default()
        .solve_observed(&robot, &mut at_iteration(1))
        .unwrap();
    assert_eq!((pi.iterations, pi.termination), (1, Termination::Stopped));
    // A long inner evaluation stops too: after its second sweep.
    let mut inner = BreakAt {
        inner: Some(2),
        ..BreakAt::default()
    };
    let pi = PolicyIteration::default()
        .solve_observed(&robot, &mut inner)
        .unwrap();
    assert_eq!((pi.iterations, pi.termination), (0, Termination::Stopped));

    let policy = vec![0; 6];
    let pe = PolicyEvaluation {
        method: EvaluationMethod::Iterative {
            tolerance: 0.0,
            max_sweeps: 1000,
        },
        ..PolicyEvaluation::default()
    }
    .solve_observed(
        &FixedPolicy {
            mdp: &robot,
            policy: &policy,
        },
        &mut at_iteration(4),
    )
    .unwrap();
    assert_eq!((pe.sweeps, pe.termination), (4, Termination::Stopped));

    // 2^17 policies: the search reports after every 65536 of them.
    let mdp = random_mdp(17, 2, 2, 3, 0.5).unwrap();
    let search = PolicySearch::default()
        .solve_observed(&mdp, &mut at_iteration(1))
        .unwrap();
    assert_eq!(search.termination, Termination::Stopped);
    assert_eq!(search.policies, 1 << 16);

    let planner = OptimisticPlanning {
        expansions: 10,
        hold: 1,
    };
    let run = planner
        .solve_observed(
            &ClosedLoop {
                system: &cleaning_robot(),
                initial: 2,
                steps: 10,
            },
            &mut BreakAt {
                step: Some(1),
                ..BreakAt::default()
            },
        )
        .unwrap();
    assert_eq!(
        (run.steps.len(), run.termination),
        (1, Termination::Stopped)
    );
}

#[test]
fn the_other_exact_solvers_stop_when_asked() {
    let robot = stochastic_cleaning_robot();
    for sweep in [Sweep::Jacobi, Sweep::GaussSeidel] {
        let vi = ValueIteration {
            sweep,
            ..ValueIteration::default()
        }
        .solve_observed(&robot, &mut at_iteration(3))
        .unwrap();
        assert_eq!((vi.iterations, vi.termination), (3, Termination::Stopped));
        assert_eq!(vi.residuals.len(), 3);
    }

    let rvi = RelativeValueIteration::default()
        .solve_observed(&robot, &mut at_iteration(2))
        .unwrap();
    assert_eq!((rvi.iterations, rvi.termination), (2, Termination::Stopped));

    let mpi = ModifiedPolicyIteration::default()
        .solve_observed(&robot, &mut at_iteration(2))
        .unwrap();
    assert_eq!((mpi.iterations, mpi.termination), (2, Termination::Stopped));
    assert_eq!(mpi.evaluation_sweeps.len(), 2);
    // An evaluation stops too, after its second sweep.
    let mut inner = BreakAt {
        inner: Some(2),
        ..BreakAt::default()
    };
    let mpi = ModifiedPolicyIteration::default()
        .solve_observed(&robot, &mut inner)
        .unwrap();
    assert_eq!(mpi.termination, Termination::Stopped);
    assert_eq!(mpi.evaluation_sweeps, vec![2]);

    // Backward induction stops after the stages computed; the others stay empty.
    let fh = FiniteHorizon {
        horizon: 6,
        ..FiniteHorizon::default()
    }
    .solve_observed(&robot, &mut at_iteration(2))
    .unwrap();
    assert_eq!((fh.stages, fh.termination), (2, Termination::Stopped));
    assert_eq!(fh.v.len(), 7);
    assert!(fh.v[..4].iter().all(Vec::is_empty));
    assert!(fh.v[4..].iter().all(|v| v.len() == 6));
    assert!(fh.policy[..4].iter().all(Vec::is_empty));
    // A request to stop after the last stage changes nothing: every stage is computed.
    let fh = FiniteHorizon {
        horizon: 2,
        ..FiniteHorizon::default()
    }
    .solve_observed(&robot, &mut at_iteration(2))
    .unwrap();
    assert_eq!((fh.stages, fh.termination), (2, Termination::Converged));
}

fn motor() -> DiscreteActions<DcMotor> {
    DiscreteActions::new(DcMotor::default(), vec![-10.0, 0.0, 10.0]).unwrap()
}

#[test]
fn offline_solvers_stop_when_asked() {
    let system = motor();
    let (low, high) = ([-PI, -16.0 * PI], [PI, 16.0 * PI]);
    let grid = TriangularGrid::uniform(&low, &high, &[11, 11]).unwrap();
    let fuzzy = FuzzyQIteration::default()
        .solve_observed(
            &ModelBased {
                system: &system,
                basis: grid,
            },
            &mut at_iteration(3),
        )
        .unwrap();
    assert_eq!(
        (fuzzy.iterations, fuzzy.termination),
        (3, Termination::Stopped)
    );

    let samples = Samples::uniform(&system, 500, 1).unwrap();
    let rbf = RbfGrid::uniform(&low, &high, &[5, 5], 1.0).unwrap();
    let linear = || LinearQ::zeros(rbf.clone(), 3);
    let fitted = FittedQIteration::default()
        .solve_observed(
            &Batch::new(&samples, 0.95, FactoredLinearQ::new(linear())),
            &mut at_iteration(2),
        )
        .unwrap();
    assert_eq!(
        (fitted.iterations, fitted.termination),
        (2, Termination::Stopped)
    );

    let lspi = Lspi {
        ridge: 1e-6,
        ..Lspi::default()
    }
    .solve_observed(&Batch::new(&samples, 0.95, linear()), &mut at_iteration(1))
    .unwrap();
    assert_eq!(
        (lspi.iterations, lspi.termination),
        (1, Termination::Stopped)
    );

    // Approximate policy iteration on the robot seen as a 1-D system, with one-hot features.
    let robot = cleaning_robot();
    let mut samples = Samples::with_dimension(1);
    for x in 1..5 {
        for u in 0..2 {
            let step = robot.step(&x, &u, &mut rlcontrol::random::seeded(0));
            samples.push(
                &[x as f64],
                u,
                step.reward,
                &[step.next_state as f64],
                step.terminated,
            );
        }
    }
    let one_hot = LinearQ::zeros(OneHot::new(6), 2);
    let api = ApproximatePolicyIteration::default()
        .solve_observed(
            &Batch::new(&samples, 0.5, FactoredLinearQ::new(one_hot)),
            &mut at_iteration(1),
        )
        .unwrap();
    assert_eq!((api.iterations, api.termination), (1, Termination::Stopped));
}

#[test]
fn learning_runs_stop_when_asked() {
    let robot = cleaning_robot();
    let mut agent = QLearning::default().agent(&robot, 1).unwrap();
    let mut env = Environment::new(robot.clone(), 100, 2);
    let mut observer = BreakAt {
        trial: Some(3),
        ..BreakAt::default()
    };
    let run = run_trials(&mut env, &mut agent, 50, &mut observer, |_, _| {
        ControlFlow::Continue(())
    });
    assert_eq!(
        (run.summaries.len(), run.termination),
        (3, Termination::Stopped)
    );
    // A stop at a step ends the trial there.
    let mut observer = BreakAt {
        step: Some(1),
        ..BreakAt::default()
    };
    let run = run_trials(&mut env, &mut agent, 50, &mut observer, |_, _| {
        ControlFlow::Continue(())
    });
    assert_eq!(run.summaries.len(), 1);
    assert_eq!(
        (run.summaries[0].steps, run.termination),
        (1, Termination::Stopped)
    );
}

#[test]
fn experiments_stop_when_asked() {
    let text = r#"
        system = "cleaning-robot"
        runs = 4
        trials = 200
        [algorithm]
        kind = "q-learning"
    "#;
    let Experiment::Tabular(experiment) = Experiment::from_toml(text).unwrap() else {
        panic!("a tabular experiment")
    };
    let experiment: TabularExperiment = experiment;
    let mut observer = BreakAt {
        trial: Some(10),
        ..BreakAt::default()
    };
    let result = experiment.run(&mut observer).unwrap();
    assert_eq!(result.termination, Termination::Stopped);
    let trials = result.runs[0].trials();
    assert!(trials < 200, "stopped after {trials} trials");
    assert!(result.runs.iter().all(|r| r.trials() == trials));
    assert_eq!(result.aggregate[0].len(), trials);
    // Without an observer that stops, every trial runs.
    let full = experiment.run(&mut NoObserver).unwrap();
    assert_eq!(full.termination, Termination::IterationLimit);
    assert_eq!(full.runs[0].trials(), 200);
}
