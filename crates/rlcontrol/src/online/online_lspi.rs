//! Online LSPI (optimistic; chapter 9 of the notes): the LSTD-Q statistics `A`, `b` are updated at every step
//! with the transition just observed, `A += φ(x,u) [φ(x,u) − γ φ(x', h(x'))]ᵀ`,
//! `b += φ(x,u) r` (`h` the current greedy policy; no `γ φ(x', ·)` term when `x'` is
//! terminal), and every `K` steps the policy is improved by solving
//! `(A/n + ridge·I) θ = b/n`; actions are chosen ε-greedily on `φ(x,u)ᵀθ`. `A` and `b` are never
//! reset, so older samples keep the policies of their time (the optimistic variant of the
//! batch method).
//!
//! With dense features the per-step updates of `A` are deferred and added as blocked matrix
//! products (see [`PendingUpdates`](super::online_lspi_pending::PendingUpdates)) before each
//! solve: `h` does not change between solves, so only the rounding of `A` differs from the
//! per-step sums (relative differences of order 1e-15 in `A`; the test
//! `deferred_updates_give_the_per_step_solution` bounds the parameters' relative difference by
//! 1e-9). The solve stays a dense LU: a rank-one Sherman–Morrison update of
//! `(A/n + ridge·I)^{-1}` costs `6n²` flops per step, and the rescaling by `1/n` changes the
//! ridge's share every step, so it is neither cheaper nor exact here.

use faer::Mat;

use super::online_lspi_pending::PendingUpdates;
use faer::linalg::solvers::Solve;
use serde::{Deserialize, Serialize};

use crate::approx::{Features, LinearQ, SparseFeatures};
use crate::data::VectorState;
use crate::error::{Error, Result};
use crate::explore::{Counts, Exploration};
use crate::learning::Agent;
use crate::mdp::Transition;
use crate::numeric::first_argmax;
use crate::random::{Rng, seeded};
use crate::validate::{self, Settings};

fn interval() -> usize {
    100
}

fn ridge() -> f64 {
    crate::systems::LSPI_RIDGE
}

/// Settings of online LSPI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OnlineLspi {
    /// How actions are chosen (ε-greedy with a decaying ε in the literature).
    #[serde(default = "default_exploration")]
    pub exploration: Exploration,
    /// `K`: steps between policy improvements.
    #[serde(default = "interval")]
    pub improvement_interval: usize,
    /// Ridge term added to `A/n` (keeps early solves, with few samples, well posed).
    #[serde(default = "ridge")]
    pub ridge: f64,
}

fn default_exploration() -> Exploration {
    Exploration::epsilon_greedy(crate::explore::Schedule::constant(0.1))
}

impl Default for OnlineLspi {
    /// ε-greedy with a constant ε = 0.1, an improvement every 100 steps, ridge 1e-6.
    fn default() -> Self {
        OnlineLspi {
            exploration: default_exploration(),
            improvement_interval: interval(),
            ridge: ridge(),
        }
    }
}

impl Settings for OnlineLspi {
    fn check(&self) -> Result<()> {
        self.exploration.check()?;
        validate::at_least("improvement_interval", self.improvement_interval, 1)?;
        validate::tolerance("ridge", self.ridge)?;
        Ok(())
    }
}

impl OnlineLspi {
    /// A learner over `features` × `actions` discrete actions with discount `gamma`, its
    /// generator seeded by `seed`, from `θ = 0`.
    pub fn agent<F: Features>(
        &self,
        features: F,
        actions: usize,
        gamma: f64,
        seed: u64,
    ) -> Result<OnlineLspiAgent<F>> {
        let settings = self.checked()?;
        validate::gamma("gamma", gamma)?;
        validate::at_least("actions", actions, 1)?;
        let basis = features.len();
        let n = basis * actions;
        if n > 8192 {
            return Err(Error::TooLarge {
                what: "online LSPI".into(),
                detail: format!("{n} parameters (the dense A matrix is n × n; at most 8192)"),
            });
        }
        Ok(OnlineLspiAgent {
            q: LinearQ::zeros(features, actions),
            settings: *settings,
            gamma,
            a: Mat::zeros(n, n),
            system: Mat::zeros(n, n),
            b: vec![0.0; n],
            pending: PendingUpdates::new(basis, actions),
            dense: None,
            samples: 0,
            steps: 0,
            trials: 0,
            improvements: 0,
            failed_solves: 0,
            rng: seeded(seed),
            phi: SparseFeatures::default(),
            phi_next: SparseFeatures::default(),
            cached: SparseFeatures::default(),
            cached_state: Vec::new(),
            values: vec![0.0; actions],
        })
    }
}

/// A running online-LSPI learner.
#[derive(Debug, Clone)]
pub struct OnlineLspiAgent<F> {
    q: LinearQ<F>,
    settings: OnlineLspi,
    gamma: f64,
    a: Mat<f64>,
    /// `A/n + ridge·I`, rebuilt at each solve (kept to reuse its memory).
    system: Mat<f64>,
    b: Vec<f64>,
    /// Dense features only: the transitions not yet added to `A`.
    pending: PendingUpdates,
    /// Whether the features are dense (decided at the first transition, as in LSTD-Q:
    /// nonzeros ≥ N/4), so that updates of `A` are deferred.
    dense: Option<bool>,
    samples: u64,
    steps: u64,
    trials: u64,
    improvements: usize,
    failed_solves: usize,
    rng: Rng,
    phi: SparseFeatures,
    phi_next: SparseFeatures,
    /// `ψ(x)` of the state `cached_state` (empty until the first evaluation).
    cached: SparseFeatures,
    cached_state: Vec<f64>,
    values: Vec<f64>,
}

impl<F: Features> OnlineLspiAgent<F> {
    /// The current approximator.
    pub fn q(&self) -> &LinearQ<F> {
        &self.q
    }

    /// Policy improvements performed.
    pub fn improvements(&self) -> usize {
        self.improvements
    }

    /// Improvements skipped because `A` was singular.
    pub fn failed_solves(&self) -> usize {
        self.failed_solves
    }

    /// Solves `(A/n + ridge·I) θ = b/n` (LU with partial pivoting) and installs θ (a singular
    /// system keeps the old θ).
    pub fn improve(&mut self) {
        self.pending.flush(self.gamma, self.a.as_mut());
        let n = self.q.theta.len();
        let scale = 1.0 / self.samples.max(1) as f64;
        for j in 0..n {
            for i in 0..n {
                self.system[(i, j)] = self.a[(i, j)] * scale;
            }
            self.system[(j, j)] += self.settings.ridge;
        }
        let lu = self.system.partial_piv_lu();
        let rhs = faer::Col::<f64>::from_fn(n, |i| self.b[i] * scale);
        let theta = lu.solve(&rhs);
        if (0..n).all(|i| theta[i].is_finite()) {
            for i in 0..n {
                self.q.theta[i] = theta[i];
            }
            self.improvements += 1;
        } else {
            self.failed_solves += 1;
        }
    }
}

impl<X: VectorState, F: Features> Agent<X, usize> for OnlineLspiAgent<F> {
    fn act(&mut self, state: &X) -> usize {
        self.cache_features(state.as_slice());
        let n = self.q.features.len();
        for (j, q) in self.values.iter_mut().enumerate() {
            *q = self.cached.dot(&self.q.theta, j * n);
        }
        let counts = Counts {
            steps: self.steps,
            trials: self.trials,
            visits: 0,
        };
        self.settings
            .exploration
            .choose(&self.values, counts, &mut self.rng)
            .action
    }

    fn observe(&mut self, t: &Transition<X, usize>) {
        let (x, next) = (t.state.as_slice(), t.next_state.as_slice());
        let basis = self.q.features.len();
        self.cache_features(x);
        shifted(&self.cached, t.action * basis, &mut self.phi);
        let mut next_action = None;
        if !t.terminated {
            self.cache_features(next);
            for (j, q) in self.values.iter_mut().enumerate() {
                *q = self.cached.dot(&self.q.theta, j * basis);
            }
            let h = first_argmax(&self.values);
            shifted(&self.cached, h * basis, &mut self.phi_next);
            next_action = Some(h);
        } else {
            self.phi_next.clear();
        }
        for (i, v) in self.phi.iter() {
            self.b[i] += v * t.reward;
        }
        if *self.dense.get_or_insert(self.phi.len() * 4 >= basis) {
            let next = next_action.map(|h| (h, &self.phi_next));
            if self.pending.push(t.action, &self.phi, next) {
                self.pending.flush(self.gamma, self.a.as_mut());
            }
        } else {
            self.add_now();
        }
        self.samples += 1;
        self.steps += 1;
        if self.steps % self.settings.improvement_interval as u64 == 0 {
            self.improve();
        }
    }

    fn end_trial(&mut self) {
        self.trials += 1;
    }
}

/// `out = ψ` with every index moved by `offset` (`φ(x, u)` from `ψ(x)` with `offset = u·N`).
fn shifted(features: &SparseFeatures, offset: usize, out: &mut SparseFeatures) {
    out.clear();
    for (i, v) in features.iter() {
        out.push(i + offset, v);
    }
}

impl<F: Features> OnlineLspiAgent<F> {
    /// Makes `cached` hold `ψ(x)`, evaluating the features only when `x` is not the state
    /// they were last evaluated at (the next state of a transition is the state acted on next).
    fn cache_features(&mut self, x: &[f64]) {
        let same = !self.cached_state.is_empty()
            && self.cached_state.len() == x.len()
            && self
                .cached_state
                .iter()
                .zip(x)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            self.q.features.eval(x, &mut self.cached);
            self.cached_state.clear();
            self.cached_state.extend_from_slice(x);
        }
    }

    /// `A += φ φᵀ − γ φ φ'ᵀ` for the transition in `phi`, `phi_next` (sparse features).
    fn add_now(&mut self) {
        // A += φ φᵀ − γ φ φ'ᵀ, column by column: `A` is column-major, so the inner loop over the
        // rows i of φ walks down one column. Each entry gets the same additions in the same
        // order (the φφᵀ term, then the φφ'ᵀ term) as a row-by-row loop would give it.
        for (j, w) in self.phi.iter() {
            let column = self
                .a
                .col_mut(j)
                .try_as_col_major_mut()
                .expect("a Mat is contiguous");
            let column = column.as_slice_mut();
            for (i, v) in self.phi.iter() {
                column[i] += v * w;
            }
        }
        for (j, w) in self.phi_next.iter() {
            let column = self
                .a
                .col_mut(j)
                .try_as_col_major_mut()
                .expect("a Mat is contiguous");
            let column = column.as_slice_mut();
            for (i, v) in self.phi.iter() {
                column[i] -= self.gamma * v * w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::basis::RbfGrid;
    use rand::RngExt;

    /// Feeds the same transitions (random states on `[-1, 1]²`, some terminal) to an agent
    /// with deferred updates and one adding every transition at once.
    #[test]
    fn deferred_updates_give_the_per_step_solution() {
        let rbf = RbfGrid::uniform(&[-1.0, -1.0], &[1.0, 1.0], &[7, 6], 1.0).unwrap();
        let settings = OnlineLspi {
            improvement_interval: 250,
            ..OnlineLspi::default()
        };
        let mut deferred = settings.agent(rbf.clone(), 3, 0.95, 1).unwrap();
        let mut per_step = settings.agent(rbf, 3, 0.95, 1).unwrap();
        per_step.dense = Some(false);
        let mut rng = seeded(3);
        let mut largest_difference: f64 = 0.0;
        for step in 0..3000 {
            let state: [f64; 2] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            let next_state = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            let t = Transition {
                state,
                action: rng.random_range(0..3),
                reward: -state[0] * state[0] - 0.5 * state[1].abs(),
                next_state,
                terminated: step % 97 == 5,
                truncated: false,
            };
            deferred.observe(&t);
            per_step.observe(&t);
            if (step + 1) % 250 == 0 {
                let (a, b) = (&deferred.q.theta, &per_step.q.theta);
                let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let difference = a
                    .iter()
                    .zip(b)
                    .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
                largest_difference = largest_difference.max(difference / scale);
                assert!(scale > 0.0);
            }
        }
        assert_eq!(deferred.dense, Some(true));
        assert_eq!(deferred.improvements(), 12);
        assert!(
            largest_difference <= 1e-9,
            "relative difference {largest_difference:e}"
        );
    }
}
