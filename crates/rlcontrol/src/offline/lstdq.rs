//! LSTD-Q (Alg. 8.4, policy evaluation): for a linear discrete-action approximator,
//! `A = Σ φ(x_i,u_i) [φ(x_i,u_i) − γ φ(x'_i, h(x'_i))]ᵀ`, `b = Σ φ(x_i,u_i) r_i`, and
//! `(A/n_s + ridge·I) θ = b/n_s` is solved by an LU factorization. A terminal `x'_i`
//! contributes no `γ φ(x'_i, ·)` term.
//!
//! The block structure of the discrete-action approximator is exploited: `φ(x, u)` is nonzero
//! only in block `u`, so `A` is made of `N × N` blocks. Two accumulation paths:
//!
//! - *dense features* (RBFs, polynomials): the policy-independent diagonal blocks
//!   `Σ_{u_i=u} φ(x_i) φ(x_i)ᵀ` and `b` are computed once; each evaluation only forms the cross
//!   blocks `Σ_{u_i=u, h(x'_i)=a} φ(x_i) φ(x'_i)ᵀ` with matrix products over the sample groups;
//! - *sparse features* (pyramidal BFs, tiles): each sample adds its nonzero products directly,
//!   `nnz(φ)·(nnz(φ) + nnz(φ'))` operations.
//!
//! Matrix products and the factorization run on one thread, so results are bit-identical
//! whatever else runs in parallel.

use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, Par};

use crate::approx::{Features, SparseFeatures};
use crate::data::SamplesRef;
use crate::error::{Error, Result};
use crate::validate;

/// Rows of sparse feature vectors in compressed form.
#[derive(Debug, Clone, Default)]
struct FeatureRows {
    start: Vec<usize>,
    index: Vec<usize>,
    value: Vec<f64>,
}

impl FeatureRows {
    fn of<'s, F: Features>(features: &F, rows: usize, state: impl Fn(usize) -> &'s [f64]) -> Self {
        let mut out = FeatureRows {
            start: Vec::with_capacity(rows + 1),
            ..FeatureRows::default()
        };
        let mut phi = SparseFeatures::default();
        out.start.push(0);
        for i in 0..rows {
            features.eval(state(i), &mut phi);
            out.index.extend_from_slice(&phi.indices);
            out.value.extend_from_slice(&phi.values);
            out.start.push(out.index.len());
        }
        out
    }

    fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.start[i]..self.start[i + 1];
        self.index[range.clone()]
            .iter()
            .copied()
            .zip(self.value[range].iter().copied())
    }

    /// `φ(x_i)ᵀ θ[offset..offset+N]`.
    fn dot(&self, i: usize, theta: &[f64], offset: usize) -> f64 {
        self.row(i).map(|(k, v)| v * theta[offset + k]).sum()
    }

    fn average_nonzeros(&self) -> f64 {
        let rows = self.start.len().saturating_sub(1).max(1);
        self.index.len() as f64 / rows as f64
    }
}

/// The precomputed data of LSTD-Q on one sample set: features of every `x_i` and `x'_i`
/// (computed once, reused by every policy evaluation of LSPI).
#[derive(Debug, Clone)]
pub struct LstdqProblem {
    basis: usize,
    actions: usize,
    gamma: f64,
    samples: usize,
    sample_actions: Vec<usize>,
    terminal: Vec<bool>,
    phi: FeatureRows,
    phi_next: FeatureRows,
    /// Dense path: per action, the sample indices and the blocks `Σ φφᵀ`, `Σ φ r`.
    dense: Option<DenseBlocks>,
    rewards: Vec<f64>,
}

#[derive(Debug, Clone)]
struct DenseBlocks {
    members: Vec<Vec<usize>>,
    gram: Vec<Mat<f64>>,
    b: Vec<Vec<f64>>,
}

impl LstdqProblem {
    /// Computes the features of the samples for `actions` discrete actions and discount `gamma`.
    pub fn new<'s, F: Features>(
        features: &F,
        actions: usize,
        gamma: f64,
        samples: impl Into<SamplesRef<'s>>,
    ) -> Result<Self> {
        let samples = samples.into();
        samples.check(actions)?;
        if samples.dimension != features.dimension() {
            return Err(Error::Shape(format!(
                "samples of dimension {} for features of dimension {}",
                samples.dimension,
                features.dimension()
            )));
        }
        if samples.is_empty() {
            return Err(Error::Format("no samples".into()));
        }
        validate::gamma("gamma", gamma)?;
        let n = samples.len();
        let basis = features.len();
        // The linear system of LSTD-Q is dense: (N·M)² values, with its factorization.
        let parameters = basis.saturating_mul(actions);
        crate::memory::ensure(
            "parameters (basis functions × actions)",
            parameters,
            crate::memory::Size::of(parameters, parameters).times(2 * 8),
        )?;
        let phi = FeatureRows::of(features, n, |i| samples.state(i));
        let phi_next = FeatureRows::of(features, n, |i| samples.next_state(i));
        let mut problem = LstdqProblem {
            basis,
            actions,
            gamma,
            samples: n,
            sample_actions: samples.actions.to_vec(),
            terminal: samples.terminal.to_vec(),
            phi,
            phi_next,
            dense: None,
            rewards: samples.rewards.to_vec(),
        };
        if problem.phi.average_nonzeros() * 4.0 >= basis as f64 && basis <= 4096 {
            problem.dense = Some(problem.dense_blocks());
        }
        Ok(problem)
    }

    /// Number of parameters `n = N·M`.
    pub fn num_parameters(&self) -> usize {
        self.basis * self.actions
    }

    /// Number of samples.
    pub fn num_samples(&self) -> usize {
        self.samples
    }

    /// Whether the dense (matrix-product) path is used.
    pub fn uses_dense_path(&self) -> bool {
        self.dense.is_some()
    }

    fn dense_rows(&self, rows: &FeatureRows, members: &[usize]) -> Mat<f64> {
        let mut m = Mat::<f64>::zeros(members.len(), self.basis);
        for (r, &i) in members.iter().enumerate() {
            for (k, v) in rows.row(i) {
                m[(r, k)] += v;
            }
        }
        m
    }

    fn dense_blocks(&self) -> DenseBlocks {
        let mut members = vec![Vec::new(); self.actions];
        for (i, &u) in self.sample_actions.iter().enumerate() {
            members[u].push(i);
        }
        let mut gram = Vec::with_capacity(self.actions);
        let mut b = Vec::with_capacity(self.actions);
        for group in &members {
            let phi = self.dense_rows(&self.phi, group);
            let mut g = Mat::<f64>::zeros(self.basis, self.basis);
            faer::linalg::matmul::matmul(
                &mut g,
                Accum::Replace,
                phi.transpose(),
                &phi,
                1.0,
                Par::Seq,
            );
            gram.push(g);
            let mut bu = vec![0.0; self.basis];
            for (r, &i) in group.iter().enumerate() {
                for (k, slot) in bu.iter_mut().enumerate() {
                    *slot += phi[(r, k)] * self.rewards[i];
                }
            }
            b.push(bu);
        }
        DenseBlocks { members, gram, b }
    }

    /// `h(x'_i) = argmax_j φ(x'_i)ᵀ θ_j` for every sample (ties to the first action).
    pub fn greedy_next_actions(&self, theta: &[f64], out: &mut [usize]) {
        for (i, slot) in out.iter_mut().enumerate() {
            let mut best = f64::NEG_INFINITY;
            let mut arg = 0;
            for j in 0..self.actions {
                let q = self.phi_next.dot(i, theta, j * self.basis);
                if q > best {
                    best = q;
                    arg = j;
                }
            }
            *slot = arg;
        }
    }

    /// `A` and `b` for the policy giving `next_actions[i] = h(x'_i)`, divided by `n_s`.
    fn system(&self, next_actions: &[usize]) -> (Mat<f64>, Vec<f64>) {
        let n = self.num_parameters();
        let (nb, gamma) = (self.basis, self.gamma);
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = vec![0.0; n];
        match &self.dense {
            Some(blocks) => {
                for u in 0..self.actions {
                    let offset = u * nb;
                    a.as_mut()
                        .submatrix_mut(offset, offset, nb, nb)
                        .copy_from(&blocks.gram[u]);
                    b[offset..offset + nb].copy_from_slice(&blocks.b[u]);
                    for target in 0..self.actions {
                        let group: Vec<usize> = blocks.members[u]
                            .iter()
                            .copied()
                            .filter(|&i| !self.terminal[i] && next_actions[i] == target)
                            .collect();
                        if group.is_empty() {
                            continue;
                        }
                        let phi = self.dense_rows(&self.phi, &group);
                        let phi_next = self.dense_rows(&self.phi_next, &group);
                        let block = a.as_mut().submatrix_mut(offset, target * nb, nb, nb);
                        faer::linalg::matmul::matmul(
                            block,
                            Accum::Add,
                            phi.transpose(),
                            &phi_next,
                            -gamma,
                            Par::Seq,
                        );
                    }
                }
            }
            None => {
                for (i, &next_action) in next_actions.iter().enumerate() {
                    let row_offset = self.sample_actions[i] * nb;
                    let next_offset = next_action * nb;
                    for (p, v) in self.phi.row(i) {
                        let row = row_offset + p;
                        b[row] += v * self.rewards[i];
                        for (q, w) in self.phi.row(i) {
                            a[(row, row_offset + q)] += v * w;
                        }
                        if !self.terminal[i] {
                            for (q, w) in self.phi_next.row(i) {
                                a[(row, next_offset + q)] -= gamma * v * w;
                            }
                        }
                    }
                }
            }
        }
        let scale = 1.0 / self.samples as f64;
        for j in 0..n {
            for i in 0..n {
                a[(i, j)] *= scale;
            }
        }
        b.iter_mut().for_each(|v| *v *= scale);
        (a, b)
    }

    /// θ of the policy `h` given by `next_actions[i] = h(x'_i)`: solves
    /// `(A/n_s + ridge·I) θ = b/n_s`. A singular system (with `ridge = 0`) is an error.
    pub fn evaluate(&self, next_actions: &[usize], ridge: f64) -> Result<Vec<f64>> {
        if next_actions.len() != self.samples {
            return Err(Error::Shape(format!(
                "{} next actions for {} samples",
                next_actions.len(),
                self.samples
            )));
        }
        if let Some(&u) = next_actions.iter().find(|&&u| u >= self.actions) {
            return Err(Error::Format(format!("next action {u} out of range")));
        }
        validate::tolerance("ridge", ridge)?;
        let (mut a, b) = self.system(next_actions);
        let n = self.num_parameters();
        for i in 0..n {
            a[(i, i)] += ridge;
        }
        let lu = a.partial_piv_lu();
        let u = lu.U();
        let largest = (0..n).map(|i| u[(i, i)].abs()).fold(0.0, f64::max);
        let smallest = (0..n)
            .map(|i| u[(i, i)].abs())
            .fold(f64::INFINITY, f64::min);
        if largest.is_nan() || largest <= 0.0 || smallest <= 1e-13 * largest {
            let hint = if ridge == 0.0 {
                "; set a ridge term"
            } else {
                ""
            };
            return Err(Error::Singular(format!(
                "the LSTD-Q matrix A of {n} parameters is singular (pivot ratio {:.1e}){hint}: some basis functions or actions have no samples",
                smallest / largest.max(f64::MIN_POSITIVE)
            )));
        }
        let rhs = faer::Col::<f64>::from_fn(n, |i| b[i]);
        let theta = lu.solve(&rhs);
        let theta: Vec<f64> = (0..n).map(|i| theta[i]).collect();
        if theta.iter().any(|v| !v.is_finite()) {
            return Err(Error::Singular(
                "LSTD-Q produced non-finite parameters".into(),
            ));
        }
        Ok(theta)
    }
}
