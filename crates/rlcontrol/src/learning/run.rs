//! [`run_trials`]: the learning loop.

use std::ops::ControlFlow;

use super::Agent;
use crate::mdp::{Environment, System};
use crate::observe::{Observer, TrialSummary};
use crate::solver::Termination;

/// What [`run_trials`] returns: one summary per trial run and how the loop ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Trials {
    /// The trials run, in order (the last one cut short when the loop was stopped during it).
    pub summaries: Vec<TrialSummary>,
    /// Environment steps taken over all trials.
    pub steps: u64,
    /// [`Termination::IterationLimit`] when every requested trial ran,
    /// [`Termination::Stopped`] when the observer or `after_trial` stopped the loop.
    pub termination: Termination,
}

/// Runs `trials` trials of `agent` on `env`.
///
/// Each trial resets the environment (its initial-state distribution), then repeats
/// `act → step → observe` until the transition is terminated or truncated, and calls
/// `agent.end_trial()`. The observer sees every step and every trial; `after_trial` may
/// inspect the agent (for metrics). Either may stop the loop by returning
/// [`ControlFlow::Break`]: after the step (the trial then ends there, `end_trial` is still
/// called) or after the trial.
///
/// ```
/// use rlcontrol::explore::{Exploration, Schedule};
/// use rlcontrol::learning::run_trials;
/// use rlcontrol::mdp::Environment;
/// use rlcontrol::observe::NoObserver;
/// use rlcontrol::td::QLearning;
/// use std::ops::ControlFlow;
///
/// let robot = rlcontrol::systems::cleaning_robot();
/// let learner = QLearning {
///     alpha: Schedule::constant(0.5),
///     exploration: Exploration::epsilon_greedy(Schedule::constant(0.3)),
///     initial_q: 0.0,
/// };
/// let mut agent = learner.agent(&robot, 7).unwrap();
/// let mut env = Environment::new(robot, 100, 8);
/// let run = run_trials(&mut env, &mut agent, 20, &mut NoObserver, |_, _| ControlFlow::Continue(()));
/// assert_eq!(run.summaries.len(), 20);
/// assert!(run.summaries.iter().all(|t| t.terminated));
/// ```
pub fn run_trials<S, A>(
    env: &mut Environment<S>,
    agent: &mut A,
    trials: usize,
    observer: &mut dyn Observer,
    mut after_trial: impl FnMut(&TrialSummary, &A) -> ControlFlow<()>,
) -> Trials
where
    S: System,
    A: Agent<S::State, S::Action> + ?Sized,
{
    let gamma = env.system().gamma();
    let mut run = Trials {
        summaries: Vec::with_capacity(trials.min(1 << 20)),
        steps: 0,
        termination: Termination::IterationLimit,
    };
    for trial in 0..trials {
        let mut state = env.reset();
        let mut summary = TrialSummary::start(trial, env.system().is_terminal(&state));
        let mut discount = 1.0;
        let mut stopped = false;
        while !summary.terminated && !summary.truncated {
            let action = agent.act(&state);
            let transition = env.step(action);
            agent.observe(&transition);
            stopped = observer
                .on_step(summary.steps, transition.reward)
                .is_break();
            summary.steps += 1;
            summary.total_reward += transition.reward;
            summary.discounted_return += discount * transition.reward;
            discount *= gamma;
            summary.terminated = transition.terminated;
            summary.truncated = transition.truncated;
            state = transition.next_state;
            if stopped {
                break;
            }
        }
        agent.end_trial();
        run.steps += summary.steps as u64;
        run.summaries.push(summary);
        stopped |= observer.on_trial_end(&summary).is_break();
        stopped |= after_trial(&summary, agent).is_break();
        if stopped {
            run.termination = Termination::Stopped;
            break;
        }
    }
    run
}
