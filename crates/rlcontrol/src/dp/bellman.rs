//! Synchronous Bellman sweeps over a [`FiniteMdp`]: the kernel every exact DP solver shares.
//!
//! One sweep computes, for every pair `(x, u)`,
//! `Q_new(x,u) = Σ_x' f̃(x,u,x') [ρ̃(x,u,x') + γ V_old(x')] = r̄(x,u) + γ Σ_x' f̃(x,u,x') V_old(x')`
//! where `V_old(x') = max_u' Q_old(x',u')` (the optimality backup of Q-iteration) or
//! `V_old(x') = Q_old(x', h(x'))` (the policy backup of policy evaluation). The expected reward
//! `r̄` is precomputed per row, so a sweep streams once through the successor indices and
//! probabilities; `V_new` is produced in the same pass for the next sweep. For a deterministic
//! model (one entry of probability 1 per row) this is exactly `ρ(x,u) + γ V_old(f(x,u))`.
//!
//! A third backup serves fuzzy Q-iteration, whose rows interpolate between states with
//! weights `φ_k(f(x,u))`: `Q_new(x,u) = r̄(x,u) + γ max_u' Σ_x' f̃(x,u,x') Q_old(x',u')`, the
//! maximum of the interpolated action values (not the interpolation of the maxima).
//!
//! States are split into blocks of [`BLOCK_STATES`]; blocks run on rayon's pool or in order.
//! Each block is computed the same way in both cases, and the residual is a maximum, so the
//! result is bit-identical whatever the number of threads.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::mdp::FiniteMdp;
use crate::solver::Parallelism;
use crate::tabular::QTable;

/// States per parallel task of a sweep.
pub const BLOCK_STATES: usize = 4096;

/// Which value of the successor the backup uses.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Backup<'a> {
    /// `V(x') = max_u' Q(x',u')`.
    Optimal,
    /// `V(x') = Q(x', h(x'))`.
    Policy(&'a [usize]),
    /// `max_u' Σ_x' f̃(x,u,x') Q(x',u')` in place of `Σ_x' f̃ V(x')` (fuzzy Q-iteration).
    Interpolated,
}

/// Buffers of a run of sweeps: the current and the next `Q` and `V`.
#[derive(Debug, Clone)]
pub(crate) struct Sweeper {
    pub(crate) q: Vec<f64>,
    pub(crate) v: Vec<f64>,
    q_next: Vec<f64>,
    v_next: Vec<f64>,
}

impl Sweeper {
    /// Buffers starting from `q` (with `V` derived from it by `backup`).
    pub(crate) fn new(mdp: &FiniteMdp, q: Vec<f64>, backup: Backup) -> Self {
        let a = mdp.actions;
        let v = (0..mdp.states)
            .map(|x| select(&q[x * a..(x + 1) * a], x, backup))
            .collect();
        Sweeper {
            q_next: vec![0.0; q.len()],
            v_next: vec![0.0; mdp.states],
            q,
            v,
        }
    }

    /// One sweep; afterwards `q`, `v` hold the new iterate. Returns `‖Q_new − Q_old‖∞`.
    pub(crate) fn sweep(
        &mut self,
        mdp: &FiniteMdp,
        backup: Backup,
        parallelism: Parallelism,
    ) -> f64 {
        let a = mdp.actions;
        let (v, q) = (&self.v, &self.q);
        let block = |(index, ((q_next, v_next), q_old)): BlockArgs| {
            let old = Old {
                q_all: q,
                q: q_old,
                v,
            };
            sweep_block(mdp, index * BLOCK_STATES, old, q_next, v_next, backup)
        };
        let residual = match parallelism {
            Parallelism::Rayon => self
                .q_next
                .par_chunks_mut(BLOCK_STATES * a)
                .zip(self.v_next.par_chunks_mut(BLOCK_STATES))
                .zip(q.par_chunks(BLOCK_STATES * a))
                .enumerate()
                .map(block)
                .reduce(|| 0.0, f64::max),
            Parallelism::Sequential => self
                .q_next
                .chunks_mut(BLOCK_STATES * a)
                .zip(self.v_next.chunks_mut(BLOCK_STATES))
                .zip(q.chunks(BLOCK_STATES * a))
                .enumerate()
                .map(block)
                .fold(0.0, f64::max),
        };
        std::mem::swap(&mut self.q, &mut self.q_next);
        std::mem::swap(&mut self.v, &mut self.v_next);
        residual
    }
}

/// A block of a sweep: its index, the new `Q` and `V` rows, the old `Q` rows.
type BlockArgs<'a> = (usize, ((&'a mut [f64], &'a mut [f64]), &'a [f64]));

#[inline]
fn select(row: &[f64], state: usize, backup: Backup) -> f64 {
    match backup {
        Backup::Optimal | Backup::Interpolated => {
            row.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        }
        Backup::Policy(policy) => row[policy[state]],
    }
}

/// The previous iterate as a block of a sweep reads it: all of `Q`, the block's rows, all of `V`.
#[derive(Clone, Copy)]
struct Old<'a> {
    q_all: &'a [f64],
    q: &'a [f64],
    v: &'a [f64],
}

/// `Σ_x' f̃(x,u,x') V(x')` of row `r`, or `max_u' Σ_x' f̃(x,u,x') Q(x',u')` when interpolating.
#[inline]
fn successor_value(mdp: &FiniteMdp, r: usize, old: Old<'_>, backup: Backup) -> f64 {
    let (start, end) = (mdp.row_start[r], mdp.row_start[r + 1]);
    let entries = mdp.next[start..end]
        .iter()
        .zip(&mdp.probability[start..end]);
    match backup {
        Backup::Interpolated => {
            let a = mdp.actions;
            let mut best = f64::NEG_INFINITY;
            for u in 0..a {
                let mut value = 0.0;
                for (&next, &p) in entries.clone() {
                    value += p * old.q_all[next as usize * a + u];
                }
                best = best.max(value);
            }
            best
        }
        Backup::Optimal | Backup::Policy(_) => {
            let mut expected = 0.0;
            for (&next, &p) in entries {
                expected += p * old.v[next as usize];
            }
            expected
        }
    }
}

/// The sweep of the states `first..first + v_next.len()`.
fn sweep_block(
    mdp: &FiniteMdp,
    first: usize,
    old: Old<'_>,
    q_next: &mut [f64],
    v_next: &mut [f64],
    backup: Backup,
) -> f64 {
    let a = mdp.actions;
    let gamma = mdp.gamma();
    let mut residual: f64 = 0.0;
    for (i, ((row_next, row_old), v_out)) in q_next
        .chunks_exact_mut(a)
        .zip(old.q.chunks_exact(a))
        .zip(v_next.iter_mut())
        .enumerate()
    {
        let x = first + i;
        for (u, (q_out, &q_prev)) in row_next.iter_mut().zip(row_old).enumerate() {
            let r = x * a + u;
            let expected = successor_value(mdp, r, old, backup);
            let value = mdp.expected_reward[r] + gamma * expected;
            residual = residual.max((value - q_prev).abs());
            *q_out = value;
        }
        *v_out = select(row_next, x, backup);
    }
    residual
}

/// The Bellman optimality operator `T`: `(T Q)(x,u) = Σ_x' f̃ [ρ̃ + γ max_u' Q(x',u')]`.
///
/// ```
/// use rlcontrol::dp::bellman_optimality;
/// use rlcontrol::tabular::QTable;
/// let robot = rlcontrol::systems::cleaning_robot();
/// let q1 = bellman_optimality(&robot, &QTable::zeros(6, 2)).unwrap();
/// assert_eq!(q1.row(4), &[0.0, 5.0]);
/// ```
pub fn bellman_optimality(mdp: &FiniteMdp, q: &QTable) -> Result<QTable> {
    check_shape(mdp, q)?;
    Ok(apply(mdp, q, Backup::Optimal))
}

/// The Bellman operator of policy `h`: `(T^h Q)(x,u) = Σ_x' f̃ [ρ̃ + γ Q(x', h(x'))]`.
pub fn bellman_policy(mdp: &FiniteMdp, q: &QTable, policy: &[usize]) -> Result<QTable> {
    check_shape(mdp, q)?;
    check_policy(mdp, policy)?;
    Ok(apply(mdp, q, Backup::Policy(policy)))
}

/// Checks that `q` has the shape of `mdp`'s table.
pub(crate) fn check_shape(mdp: &FiniteMdp, q: &QTable) -> Result<()> {
    if (q.num_states(), q.num_actions()) != (mdp.states, mdp.actions) {
        return Err(Error::Shape(format!(
            "a Q-table of {} states × {} actions for a model of {} × {}",
            q.num_states(),
            q.num_actions(),
            mdp.states,
            mdp.actions
        )));
    }
    Ok(())
}

/// Checks that `policy` gives a valid action for every state of `mdp`.
pub(crate) fn check_policy(mdp: &FiniteMdp, policy: &[usize]) -> Result<()> {
    if policy.len() != mdp.states {
        return Err(Error::setting(
            "policy",
            format!("{} actions", policy.len()),
            &format!("one action per state ({})", mdp.states),
        ));
    }
    if let Some((state, &action)) = policy.iter().enumerate().find(|(_, u)| **u >= mdp.actions) {
        return Err(Error::setting(
            "policy",
            format!("action {action} in state {state}"),
            &format!("an action index below {}", mdp.actions),
        ));
    }
    Ok(())
}

fn apply(mdp: &FiniteMdp, q: &QTable, backup: Backup) -> QTable {
    let mut sweeper = Sweeper::new(mdp, q.values().to_vec(), backup);
    sweeper.sweep(mdp, backup, Parallelism::Sequential);
    QTable::from_values(mdp.states, mdp.actions, sweeper.q).expect("shape kept by the sweep")
}
