//! Monte Carlo policy iteration (Alg. 4.1): evaluate the current deterministic policy `h` with
//! `N_MC` trials, `Q(x,u) = A(x,u)/C(x,u)` (0 for a pair not visited in the evaluation), then
//! improve it greedily, `h(x) ← argmax_u Q(x,u)`, and start a fresh evaluation with
//! `A = C = 0`.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::core::{ReturnStats, Visits};
use crate::error::{Error, Result};
use crate::learning::{Agent, TabularAgent};
use crate::mdp::{FiniteMdp, Transition};
use crate::random::{Rng, seeded};
use crate::tabular::QTable;
use crate::validate::{self, Settings};

/// Settings of Monte Carlo policy iteration (Alg. 4.1).
///
/// Update rule: every `N_MC` trials `Q = A/C` (`Q = 0` where `C = 0`), `h(x) = argmax_u Q(x,u)`,
/// `A = C = 0`.
///
/// The agent follows its current deterministic policy `h`. With exploring starts the first
/// action of every trial is uniformly random; the initial state comes from the environment
/// (the MDP's initial-state distribution: by default its non-terminal states, uniformly).
/// Exploring starts over *all* states, terminal ones included, as the notes' random initial
/// state can be read, are the same agent on the model whose initial states are all states
/// ([`FiniteMdp::with_initial_states`], or `initial_states` in a model file): a trial that
/// starts in a terminal state ends at once and adds nothing, so fewer of the `N_MC` trials
/// inform each evaluation. Without exploring starts a deterministic policy never tries the
/// actions it does not take, and the method cannot improve on them.
///
/// At the end of each trial the returns are computed backwards, `G_k = r_{k+1} + γ G_{k+1}`,
/// and each counted visit of `(x_k, u_k)` (see [`Visits`]) adds `G_k` to `A(x_k,u_k)` and 1 to
/// `C(x_k,u_k)`. A trial ends at a terminal state or when the environment truncates it; the
/// return of a truncated trial is the truncated sum (choose the step limit with
/// [`mc_horizon`](super::mc_horizon)). As in Alg. 4.1, `A` and `C` restart at zero for every
/// evaluated policy, so a pair not visited during an evaluation gets `Q = 0` (the zeros of the
/// notes' Table 4.1, which cause its sub-optimal flips); with
/// [`keep_estimates`](McPolicyIteration::keep_estimates) it keeps its previous estimate instead
/// (an estimate of an older policy; not the notes' method). Ties in the improvement go to the
/// first action ([`QTable::greedy_action`]).
///
/// ```
/// use rlcontrol::learning::run_trials;
/// use rlcontrol::mc::{McPolicyIteration, mc_horizon};
/// use rlcontrol::mdp::Environment;
/// use rlcontrol::observe::NoObserver;
/// use std::ops::ControlFlow;
///
/// let robot = rlcontrol::systems::cleaning_robot();
/// let settings = McPolicyIteration { trials_per_evaluation: 10, ..McPolicyIteration::default() };
/// let mut agent = settings.agent(&robot, 3).unwrap();
/// let mut env = Environment::new(robot.clone(), mc_horizon(&robot, 0.01).unwrap(), 4);
/// run_trials(&mut env, &mut agent, 100, &mut NoObserver, |_, _| ControlFlow::Continue(()));
/// assert_eq!(agent.improvements(), 10);
/// assert_eq!(agent.policy_history().len(), 10);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct McPolicyIteration {
    /// `N_MC`: trials per policy evaluation (at least 1).
    pub trials_per_evaluation: usize,
    /// First-visit or every-visit estimates.
    pub visits: Visits,
    /// Whether the first action of every trial is uniformly random.
    pub exploring_starts: bool,
    /// `h_0`, one action per state; `None` is action 0 everywhere.
    pub initial_policy: Option<Vec<usize>>,
    /// Keep the previous `Q` of the pairs not visited during an evaluation instead of setting
    /// it to 0 (`false`: Alg. 4.1 as written).
    pub keep_estimates: bool,
}

impl Default for McPolicyIteration {
    /// `N_MC = 10`, first visit, exploring starts, `h_0 ≡ 0`, unvisited pairs at 0.
    fn default() -> Self {
        McPolicyIteration {
            trials_per_evaluation: 10,
            visits: Visits::FirstVisit,
            exploring_starts: true,
            initial_policy: None,
            keep_estimates: false,
        }
    }
}

impl Settings for McPolicyIteration {
    fn check(&self) -> Result<()> {
        validate::at_least("trials_per_evaluation", self.trials_per_evaluation, 1)?;
        Ok(())
    }
}

impl McPolicyIteration {
    /// A learner for `mdp` with its generator seeded by `seed`, after checking the settings:
    /// `N_MC ≥ 1` and an initial policy with one valid action per state.
    pub fn agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<McPolicyIterationAgent> {
        self.agent_for(mdp.num_states(), mdp.num_actions(), mdp.gamma(), seed)
    }

    /// A learner over `states × actions` known only through the trials it observes (an
    /// environment without a model, as a Gymnasium one), returns discounted by `gamma ∈ [0, 1]`
    /// (its trials always end: terminated, or truncated at the step limit), after checking the
    /// settings as [`McPolicyIteration::agent`] does.
    pub fn agent_for(
        &self,
        states: usize,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> Result<McPolicyIterationAgent> {
        let settings = self.checked()?;
        validate::episodic_gamma("gamma", gamma, true)?;
        validate::at_least("actions", actions, 1)?;
        let policy = match &settings.initial_policy {
            None => vec![0; states],
            Some(policy) => {
                if policy.len() != states {
                    return Err(Error::setting(
                        "initial_policy",
                        format!("{} actions", policy.len()),
                        &format!("one action per state ({states} states)"),
                    ));
                }
                if let Some((x, &u)) = policy.iter().enumerate().find(|&(_, &u)| u >= actions) {
                    return Err(Error::setting(
                        "initial_policy",
                        format!("action {u} in state {x}"),
                        &format!("an action index below {actions}"),
                    ));
                }
                policy.clone()
            }
        };
        Ok(McPolicyIterationAgent {
            stats: ReturnStats::new(states, actions, gamma, settings.visits),
            q: QTable::zeros(states, actions),
            policy,
            history: Vec::new(),
            trials_per_evaluation: settings.trials_per_evaluation,
            exploring_starts: settings.exploring_starts,
            keep_estimates: settings.keep_estimates,
            evaluation_trials: 0,
            trials: 0,
            rng: seeded(seed),
        })
    }
}

/// A running Monte Carlo policy iteration (see [`McPolicyIteration`]).
#[derive(Debug, Clone)]
pub struct McPolicyIterationAgent {
    stats: ReturnStats,
    q: QTable,
    policy: Vec<usize>,
    history: Vec<Vec<usize>>,
    trials_per_evaluation: usize,
    exploring_starts: bool,
    keep_estimates: bool,
    evaluation_trials: usize,
    trials: usize,
    rng: Rng,
}

impl McPolicyIterationAgent {
    /// The current policy `h` (the one being evaluated).
    pub fn policy(&self) -> &[usize] {
        &self.policy
    }

    /// The number of improvements done so far (completed evaluations).
    pub fn improvements(&self) -> usize {
        self.history.len()
    }

    /// The policies after each improvement: entry `i` is `h_{i+1}`, the policy produced by
    /// improvement `i + 1` (`h_0` is the initial policy and is not included).
    pub fn policy_history(&self) -> &[Vec<usize>] {
        &self.history
    }

    /// Trials completed.
    pub fn trials(&self) -> usize {
        self.trials
    }

    /// Trials completed in the evaluation in progress (below `N_MC`).
    pub fn evaluation_trials(&self) -> usize {
        self.evaluation_trials
    }

    /// `A(x,u)`: the sum of the returns after the counted visits of `(x,u)` in the evaluation
    /// in progress (reset to 0 at each improvement).
    pub fn return_sum(&self, state: usize, action: usize) -> f64 {
        self.stats.sum(state, action)
    }

    /// `C(x,u)`: the number of counted visits of `(x,u)` in the evaluation in progress (reset
    /// to 0 at each improvement).
    pub fn visit_count(&self, state: usize, action: usize) -> u64 {
        self.stats.count(state, action)
    }

    /// Ends the evaluation: `Q = A/C` (0, or the previous estimate with `keep_estimates`,
    /// where `C = 0`), greedy improvement, `A = C = 0`.
    fn improve(&mut self) {
        for (pair, value) in self.q.values_mut().iter_mut().enumerate() {
            match self.stats.estimate(pair) {
                Some(estimate) => *value = estimate,
                None if self.keep_estimates => {}
                None => *value = 0.0,
            }
        }
        for (x, h) in self.policy.iter_mut().enumerate() {
            *h = self.q.greedy_action(x);
        }
        self.history.push(self.policy.clone());
        self.stats.reset();
        self.evaluation_trials = 0;
    }
}

impl Agent<usize, usize> for McPolicyIterationAgent {
    fn act(&mut self, state: &usize) -> usize {
        if self.exploring_starts && self.stats.trial_len() == 0 {
            self.rng.random_range(0..self.stats.num_actions())
        } else {
            self.policy[*state]
        }
    }

    fn observe(&mut self, transition: &Transition<usize, usize>) {
        self.stats.record(transition);
    }

    fn end_trial(&mut self) {
        self.stats.accumulate();
        self.stats.clear_trial();
        self.trials += 1;
        self.evaluation_trials += 1;
        if self.evaluation_trials == self.trials_per_evaluation {
            self.improve();
        }
    }
}

impl TabularAgent for McPolicyIterationAgent {
    /// The estimate `Q` of the last completed evaluation (0 before the first, and for pairs
    /// not visited in it unless `keep_estimates`).
    fn q(&self) -> &QTable {
        &self.q
    }
}

impl crate::learning::TabularLearner for McPolicyIteration {
    type Agent = McPolicyIterationAgent;

    fn tabular_agent(&self, mdp: &FiniteMdp, seed: u64) -> Result<McPolicyIterationAgent> {
        self.agent(mdp, seed)
    }
}
