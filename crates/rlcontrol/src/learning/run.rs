//! [`run_trials`]: the learning loop.

use serde::Serialize;

use super::Agent;
use crate::mdp::{Environment, System};
use crate::observe::Observer;

/// What happened in one trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrialSummary {
    /// Index of the trial, from 0.
    pub trial: usize,
    /// Steps taken.
    pub steps: usize,
    /// Sum of the rewards.
    pub total_reward: f64,
    /// `Σ_k γ^k r_{k+1}` from the initial state of the trial.
    pub discounted_return: f64,
    /// The trial ended in a terminal state.
    pub terminated: bool,
    /// The trial was cut by the step limit.
    pub truncated: bool,
}

/// Whether the loop goes on after a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Run the next trial.
    Continue,
    /// Stop now (early stopping).
    Stop,
}

/// Runs `trials` trials of `agent` on `env`.
///
/// Each trial resets the environment (its initial-state distribution), then repeats
/// `act → step → observe` until the transition is terminated or truncated, and calls
/// `agent.end_trial()`. The observer sees every step and every trial; `after_trial` may
/// inspect the agent (for metrics) and stop early. Returns the summaries of the trials run.
///
/// ```
/// use rlcontrol::explore::{Exploration, Schedule};
/// use rlcontrol::learning::{Flow, run_trials};
/// use rlcontrol::mdp::Environment;
/// use rlcontrol::observe::NoObserver;
/// use rlcontrol::td::QLearning;
///
/// let robot = rlcontrol::systems::cleaning_robot();
/// let learner = QLearning {
///     alpha: Schedule::constant(0.5),
///     exploration: Exploration::epsilon_greedy(Schedule::constant(0.3)),
///     initial_q: 0.0,
/// };
/// let mut agent = learner.agent(&robot, 7).unwrap();
/// let mut env = Environment::new(robot, 100, 8);
/// let trials = run_trials(&mut env, &mut agent, 20, &mut NoObserver, |_, _| Flow::Continue);
/// assert_eq!(trials.len(), 20);
/// assert!(trials.iter().all(|t| t.terminated));
/// ```
pub fn run_trials<S, A>(
    env: &mut Environment<S>,
    agent: &mut A,
    trials: usize,
    observer: &mut dyn Observer,
    mut after_trial: impl FnMut(&TrialSummary, &A) -> Flow,
) -> Vec<TrialSummary>
where
    S: System,
    A: Agent<S::State, S::Action>,
{
    let gamma = env.system().gamma();
    let mut summaries = Vec::with_capacity(trials);
    for trial in 0..trials {
        let mut state = env.reset();
        let mut summary = TrialSummary {
            trial,
            steps: 0,
            total_reward: 0.0,
            discounted_return: 0.0,
            terminated: env.system().is_terminal(&state),
            truncated: false,
        };
        let mut discount = 1.0;
        while !summary.terminated && !summary.truncated {
            let action = agent.act(&state);
            let transition = env.step(action);
            agent.observe(&transition);
            observer.on_step(summary.steps, transition.reward);
            summary.steps += 1;
            summary.total_reward += transition.reward;
            summary.discounted_return += discount * transition.reward;
            discount *= gamma;
            summary.terminated = transition.terminated;
            summary.truncated = transition.truncated;
            state = transition.next_state;
        }
        agent.end_trial();
        observer.on_trial_end(&summary);
        summaries.push(summary);
        if after_trial(&summary, agent) == Flow::Stop {
            break;
        }
    }
    summaries
}
