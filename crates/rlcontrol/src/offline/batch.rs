//! What the sample-based methods share: the [`Batch`] problem, the one sample backup
//! `q_i = r_i + γ Q̂(x'_i, ·)` and the one tracker of iterates that detects convergence,
//! limit cycles and divergence.

use std::collections::VecDeque;

use rayon::prelude::*;

use crate::approx::{QApproximator, StateActions};
use crate::data::SamplesRef;
use crate::error::Result;
use crate::numeric::{max, max_distance};
use crate::solver::Termination;
use crate::validate;

/// The problem of a batch method: transition samples, the discount factor and the
/// approximator to fit (its initial state: usually `Q̂_0 = 0`).
#[derive(Debug, Clone)]
pub struct Batch<'a, A> {
    /// The samples `(x_i, u_i, r_i, x'_i, terminal_i)`.
    pub samples: SamplesRef<'a>,
    /// The discount factor `γ ∈ [0, 1)`.
    pub gamma: f64,
    /// The approximator, as the solver starts from it.
    pub approximator: A,
}

impl<'a, A> Batch<'a, A> {
    /// The problem of fitting `approximator` to `samples` with discount `gamma`.
    pub fn new(samples: impl Into<SamplesRef<'a>>, gamma: f64, approximator: A) -> Self {
        Batch {
            samples: samples.into(),
            gamma,
            approximator,
        }
    }

    /// Checks `γ` and the samples against `actions` discrete actions.
    pub(crate) fn check(&self, actions: usize) -> Result<()> {
        validate::gamma("gamma", self.gamma)?;
        self.samples.check(actions)
    }

    /// The regression inputs `(x_i, u_i)` of the samples.
    pub(crate) fn inputs(&self) -> StateActions {
        StateActions {
            dimension: self.samples.dimension,
            states: self.samples.states.to_vec(),
            actions: self.samples.actions.to_vec(),
        }
    }
}

/// Which value of the next state a sample backup uses.
#[derive(Debug, Clone, Copy)]
pub(crate) enum NextValue<'a> {
    /// `max_u' Q̂(x'_i, u')` (fitted Q-iteration).
    Greedy,
    /// `Q̂(x'_i, h(x'_i))` with `h(x'_i) = next_actions[i]` (fitted policy evaluation).
    Policy(&'a [usize]),
}

/// Samples per block of [`sample_targets`]: one [`QApproximator::q_values_many`] call.
const BLOCK: usize = 256;

/// The sample backup `q_i = r_i + γ V̂(x'_i)` (0 bootstrap at a terminal `x'_i`), in parallel
/// over blocks of samples (each block's next states evaluated by one
/// [`QApproximator::q_values_many`] call); the value is that of `next`.
pub(crate) fn sample_targets<R: QApproximator>(
    q: &R,
    gamma: f64,
    samples: SamplesRef<'_>,
    next: NextValue<'_>,
    out: &mut [f64],
) {
    let (actions, dimension) = (q.num_actions(), samples.dimension);
    out.par_chunks_mut(BLOCK).enumerate().for_each_init(
        || (R::Scratch::default(), vec![0.0; BLOCK * actions]),
        |(scratch, values), (block, slots)| {
            let first = block * BLOCK;
            let n = slots.len();
            let values = &mut values[..n * actions];
            let states = &samples.next_states[first * dimension..(first + n) * dimension];
            q.q_values_many(states, scratch, values);
            for (k, (slot, row)) in slots
                .iter_mut()
                .zip(values.chunks_exact(actions.max(1)))
                .enumerate()
            {
                *slot = backup(gamma, samples, next, first + k, row);
            }
        },
    );
}

/// The sample backup `q_i = r_i + γ V̂(x'_i)` of sample `i` from `row = Q̂(x'_i, ·)` (`r_i`
/// at a terminal `x'_i`).
#[inline]
fn backup(gamma: f64, samples: SamplesRef<'_>, next: NextValue<'_>, i: usize, row: &[f64]) -> f64 {
    if samples.terminal[i] {
        samples.rewards[i]
    } else {
        let value = match next {
            NextValue::Greedy => max(row),
            NextValue::Policy(next_actions) => row[next_actions[i]],
        };
        samples.rewards[i] + gamma * value
    }
}

/// [`sample_targets`] from the Q-values of the next states already computed,
/// `values[i·M + j] = Q̂(x'_i, u_j)` (as [`QRegressor::fit_and_evaluate`] gives them), in
/// parallel over the samples: the same bits.
///
/// [`QRegressor::fit_and_evaluate`]: crate::approx::QRegressor::fit_and_evaluate
pub(crate) fn targets_from_values(
    values: &[f64],
    actions: usize,
    gamma: f64,
    samples: SamplesRef<'_>,
    next: NextValue<'_>,
    out: &mut [f64],
) {
    out.par_chunks_mut(BLOCK)
        .zip(values.par_chunks(BLOCK * actions.max(1)))
        .enumerate()
        .for_each(|(block, (slots, rows))| {
            for (k, (slot, row)) in slots
                .iter_mut()
                .zip(rows.chunks_exact(actions.max(1)))
                .enumerate()
            {
                *slot = backup(gamma, samples, next, block * BLOCK + k, row);
            }
        });
}

/// `10 (max |r| + 1) / (1 − γ)`, well above `max |r| / (1 − γ)`, which bounds every true
/// Q-value: iterates beyond it are diverging (an approximator that extrapolates can amplify
/// the targets).
pub(crate) fn divergence_bound(rewards: &[f64], gamma: f64) -> f64 {
    let largest = rewards.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    10.0 * (largest + 1.0) / (1.0 - gamma)
}

/// Whether an iterate holds a NaN or a value beyond `bound`.
pub(crate) fn diverged(values: &[f64], bound: f64) -> bool {
    values.iter().any(|v| v.is_nan() || v.abs() > bound)
}

/// The outcome of comparing a new iterate with the earlier ones.
pub(crate) struct Verdict {
    /// Distance to the previous iterate (the first is compared with 0).
    pub(crate) residual: f64,
    /// [`Termination::Converged`] when the residual is within the tolerance,
    /// [`Termination::Oscillating`] when the iterate is within the tolerance of an earlier
    /// (but not the previous) one; `None` to go on.
    pub(crate) ending: Option<Termination>,
}

/// The last few iterates (targets, parameters or greedy actions) of an iterative batch method:
/// detects convergence (`‖it_ℓ − it_{ℓ−1}‖∞ ≤ ε`) and limit cycles (`‖it_ℓ − it_{ℓ−p}‖∞ ≤ ε`
/// for some `2 ≤ p ≤ window`, with the amplitude the largest step within the cycle).
pub(crate) struct Tracker {
    window: usize,
    tolerance: f64,
    past: VecDeque<Vec<f64>>,
    steps: VecDeque<f64>,
    size: usize,
}

impl Tracker {
    /// A tracker of iterates of `size` values comparing with the last `window` ones (a window
    /// of 0 or 1 detects no cycle).
    pub(crate) fn new(window: usize, size: usize, tolerance: f64) -> Self {
        Tracker {
            window,
            tolerance,
            past: VecDeque::new(),
            steps: VecDeque::new(),
            size,
        }
    }

    /// Records the starting point without a verdict (the first residual is measured from it
    /// instead of from 0).
    pub(crate) fn start(&mut self, iterate: &[f64]) {
        self.past.push_back(iterate.to_vec());
        self.steps.push_back(0.0);
    }

    /// Records `iterate` and compares it with the earlier ones.
    pub(crate) fn push(&mut self, iterate: &[f64]) -> Verdict {
        let residual = match self.past.back() {
            Some(previous) => max_distance(iterate, previous),
            None => max_distance(iterate, &vec![0.0; self.size]),
        };
        // Earlier iterates, most recent first, skipping the previous one.
        let cycle = self
            .past
            .iter()
            .rev()
            .skip(1)
            .position(|old| max_distance(old, iterate) <= self.tolerance)
            .map(|back| {
                let period = back + 2;
                let amplitude = self
                    .steps
                    .iter()
                    .rev()
                    .take(period - 1)
                    .fold(residual, |m, &s| m.max(s));
                Termination::Oscillating { period, amplitude }
            });
        self.past.push_back(iterate.to_vec());
        self.steps.push_back(residual);
        while self.past.len() > self.window.max(1) {
            self.past.pop_front();
            self.steps.pop_front();
        }
        let ending = if residual <= self.tolerance {
            Some(Termination::Converged)
        } else {
            cycle
        };
        Verdict { residual, ending }
    }
}
