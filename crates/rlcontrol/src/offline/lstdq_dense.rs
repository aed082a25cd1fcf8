//! The dense accumulation of LSTD-Q's `A` (Alg. 8.4) as blocked matrix products.
//!
//! With dense features `φ(x)` (RBFs, polynomials) and the discrete-action block structure,
//! `A = Σ φ(x_i,u_i) [φ(x_i,u_i) − γ φ(x'_i, h(x'_i))]ᵀ` is made of `M × M` blocks of size
//! `N × N`: block `(u, a)` is `δ_{ua} G_u − γ Φ_{u,a}ᵀ Φ'_{u,a}`, with `G_u = Σ_{u_i=u} φ(x_i)φ(x_i)ᵀ`
//! (independent of the policy, computed once) and `Φ_{u,a}`, `Φ'_{u,a}` the rows `φ(x_i)`,
//! `φ(x'_i)` of the non-terminal samples with `u_i = u` and `h(x'_i) = a`.
//!
//! The dense feature matrices `Φ_u`, `Φ'_u` of every sample action `u` are built once. Each
//! evaluation gathers their rows by next action into preallocated buffers (a counting sort,
//! stable: rows stay in sample order within a group) and forms the `M²` block products, each
//! written by one task with a single-threaded product, so `A` is bit-identical whatever the
//! number of threads.

use std::sync::{Mutex, TryLockError};

use faer::{Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;

/// A workspace reused across calls through `&self`, made by the first call that needs it. A
/// call finding it held by another call (another thread, or a task the same thread runs while
/// it waits) works in a fresh one, so calls never wait on each other. A clone starts without
/// a workspace.
#[derive(Debug)]
pub(super) struct Reusable<T>(Mutex<Option<T>>);

impl<T> Default for Reusable<T> {
    fn default() -> Self {
        Reusable(Mutex::new(None))
    }
}

impl<T> Clone for Reusable<T> {
    fn clone(&self) -> Self {
        Reusable::default()
    }
}

impl<T> Reusable<T> {
    /// Runs `work` on the stored workspace (made by `fresh` the first time), or on a new one
    /// when another call holds it.
    pub(super) fn with<R>(&self, fresh: impl FnOnce() -> T, work: impl FnOnce(&mut T) -> R) -> R {
        let mut guard = match self.0.try_lock() {
            Ok(guard) => guard,
            Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
            Err(TryLockError::WouldBlock) => return work(&mut fresh()),
        };
        work(guard.get_or_insert_with(fresh))
    }
}

/// One sample action's rows gathered by next action: `rows[a]` local rows (indices into the
/// action's samples) have next action `a`; group `a` is stored column-major, compact, in
/// `phi[start[a]·N..]` and `phi_next[start[a]·N..]`.
#[derive(Debug, Clone)]
struct Gathered {
    order: Vec<usize>,
    start: Vec<usize>,
    phi: Vec<f64>,
    phi_next: Vec<f64>,
}

/// The per-evaluation buffers: the gathered rows of every sample action and the `M²` blocks.
#[derive(Debug, Clone)]
struct Workspace {
    gathered: Vec<Gathered>,
    blocks: Vec<Mat<f64>>,
}

impl Workspace {
    fn new(basis: usize, members: &[Vec<usize>]) -> Self {
        let actions = members.len();
        let gathered = members
            .iter()
            .map(|group| Gathered {
                order: vec![0; group.len()],
                start: vec![0; actions + 1],
                phi: vec![0.0; group.len() * basis],
                phi_next: vec![0.0; group.len() * basis],
            })
            .collect();
        let blocks = (0..actions * actions)
            .map(|_| Mat::<f64>::zeros(basis, basis))
            .collect();
        Workspace { gathered, blocks }
    }
}

/// The policy-independent data of the dense path and its workspace.
#[derive(Debug, Clone)]
pub(super) struct DenseBlocks {
    basis: usize,
    /// Per sample action `u`, the samples with `u_i = u`, in order.
    members: Vec<Vec<usize>>,
    /// Per sample action `u`, `Φ_u` (members × N, column-major).
    phi: Vec<Mat<f64>>,
    /// Per sample action `u`, `Φ'_u` (members × N, column-major).
    phi_next: Vec<Mat<f64>>,
    /// `G_u = Φ_uᵀ Φ_u`.
    gram: Vec<Mat<f64>>,
    /// `b_u = Φ_uᵀ r_u`.
    b: Vec<Vec<f64>>,
    workspace: Reusable<Workspace>,
}

impl DenseBlocks {
    /// Builds `Φ_u`, `Φ'_u`, `G_u` and `b_u` for every action from the features of the states
    /// (`phi_row(i, out)` writes the dense `φ(x_i)`) and next states (`phi_next_row`).
    pub(super) fn new(
        basis: usize,
        sample_actions: &[usize],
        actions: usize,
        rewards: &[f64],
        phi_row: impl Fn(usize, &mut [f64]) + Sync,
        phi_next_row: impl Fn(usize, &mut [f64]) + Sync,
    ) -> Self {
        let mut members = vec![Vec::new(); actions];
        for (i, &u) in sample_actions.iter().enumerate() {
            members[u].push(i);
        }
        let dense = |group: &[usize], row: &(dyn Fn(usize, &mut [f64]) + Sync)| {
            let mut m = Mat::<f64>::zeros(group.len(), basis);
            let mut values = vec![0.0; basis];
            for (r, &i) in group.iter().enumerate() {
                row(i, &mut values);
                for (k, &v) in values.iter().enumerate() {
                    m[(r, k)] = v;
                }
            }
            m
        };
        // Every action's matrices, Gram block and reward block in parallel, each on one
        // thread (the same bits for any thread count).
        let (phi, phi_next): (Vec<Mat<f64>>, Vec<Mat<f64>>) = members
            .par_iter()
            .map(|g| rayon::join(|| dense(g, &phi_row), || dense(g, &phi_next_row)))
            .unzip();
        let (gram, b): (Vec<Mat<f64>>, Vec<Vec<f64>>) = members
            .par_iter()
            .zip(&phi)
            .map(|(group, phi)| {
                let mut g = Mat::<f64>::zeros(basis, basis);
                faer::linalg::matmul::matmul(
                    &mut g,
                    Accum::Replace,
                    phi.transpose(),
                    phi,
                    1.0,
                    Par::Seq,
                );
                // Each b_u[k] summed over the group's rows in order, column by column.
                let bu = (0..basis)
                    .map(|k| {
                        let column = phi.col(k);
                        group
                            .iter()
                            .enumerate()
                            .fold(0.0, |sum, (r, &i)| sum + column[r] * rewards[i])
                    })
                    .collect();
                (g, bu)
            })
            .unzip();
        DenseBlocks {
            basis,
            members,
            phi,
            phi_next,
            gram,
            b,
            workspace: Reusable::default(),
        }
    }

    /// `b_u = Σ_{u_i=u} φ(x_i) r_i`.
    pub(super) fn reward_block(&self, u: usize) -> &[f64] {
        &self.b[u]
    }

    /// Writes `A` (unscaled) for the policy `next_actions[i] = h(x'_i)` into `a` (n × n).
    /// `terminal[i]` samples contribute no `γ φ(x'_i, ·)` term.
    pub(super) fn accumulate(
        &self,
        next_actions: &[usize],
        terminal: &[bool],
        gamma: f64,
        mut a: MatMut<'_, f64>,
    ) {
        let actions = self.members.len();
        let nb = self.basis;
        let fresh = || Workspace::new(nb, &self.members);
        self.workspace.with(fresh, |workspace| {
            workspace
                .gathered
                .par_iter_mut()
                .enumerate()
                .for_each(|(u, gathered)| {
                    self.gather(u, next_actions, terminal, gathered);
                });
            let gathered = &workspace.gathered;
            workspace
                .blocks
                .par_iter_mut()
                .enumerate()
                .for_each(|(index, block)| {
                    let (u, target) = (index / actions, index % actions);
                    if u == target {
                        block.copy_from(&self.gram[u]);
                    } else {
                        block.fill(0.0);
                    }
                    let g = &gathered[u];
                    let (start, end) = (g.start[target], g.start[target + 1]);
                    let rows = end - start;
                    if rows == 0 {
                        return;
                    }
                    let range = start * nb..end * nb;
                    let phi = MatRef::from_column_major_slice(&g.phi[range.clone()], rows, nb);
                    let phi_next = MatRef::from_column_major_slice(&g.phi_next[range], rows, nb);
                    faer::linalg::matmul::matmul(
                        block.as_mut(),
                        Accum::Add,
                        phi.transpose(),
                        phi_next,
                        -gamma,
                        Par::Seq,
                    );
                });
            for (index, block) in workspace.blocks.iter().enumerate() {
                let (u, target) = (index / actions, index % actions);
                a.as_mut()
                    .submatrix_mut(u * nb, target * nb, nb, nb)
                    .copy_from(block);
            }
        });
    }

    /// Sorts the non-terminal samples of action `u` by next action (stably) and copies their
    /// rows of `Φ_u` and `Φ'_u` into the compact column-major groups of `gathered`.
    fn gather(&self, u: usize, next_actions: &[usize], terminal: &[bool], gathered: &mut Gathered) {
        let members = &self.members[u];
        let actions = gathered.start.len() - 1;
        let nb = self.basis;
        gathered.start.fill(0);
        for &i in members {
            if !terminal[i] {
                gathered.start[next_actions[i] + 1] += 1;
            }
        }
        for a in 0..actions {
            gathered.start[a + 1] += gathered.start[a];
        }
        // Counting sort: while placing, `start[a]` is the next free slot of group `a`.
        for (local, &i) in members.iter().enumerate() {
            if !terminal[i] {
                let slot = &mut gathered.start[next_actions[i]];
                gathered.order[*slot] = local;
                *slot += 1;
            }
        }
        // `start[a]` now holds the end of group `a`; shift back to the starts.
        for a in (1..=actions).rev() {
            gathered.start[a] = gathered.start[a - 1];
        }
        gathered.start[0] = 0;
        let (phi, phi_next) = (&self.phi[u], &self.phi_next[u]);
        for a in 0..actions {
            let (start, end) = (gathered.start[a], gathered.start[a + 1]);
            let rows = end - start;
            let order = &gathered.order[start..end];
            let dst = &mut gathered.phi[start * nb..end * nb];
            let dst_next = &mut gathered.phi_next[start * nb..end * nb];
            for k in 0..nb {
                let column = phi.col(k).try_as_col_major().expect("a Mat is contiguous");
                let column = column.as_slice();
                let column_next = phi_next
                    .col(k)
                    .try_as_col_major()
                    .expect("a Mat is contiguous");
                let column_next = column_next.as_slice();
                let out = &mut dst[k * rows..(k + 1) * rows];
                let out_next = &mut dst_next[k * rows..(k + 1) * rows];
                for ((slot, slot_next), &local) in
                    out.iter_mut().zip(out_next.iter_mut()).zip(order)
                {
                    *slot = column[local];
                    *slot_next = column_next[local];
                }
            }
        }
    }
}
