//! Least-squares fitting of linear parametrizations (chapter 7 of the notes):
//! `θ = argmin_θ Σ_i (g_i − φ(x_i)ᵀθ)² + λ ‖θ‖²`, solved by a column-pivoted QR
//! factorization of the design matrix `Φ` when `λ = 0` and by a Cholesky factorization of the
//! regularized normal equations `(ΦᵀΦ + λI) θ = Φᵀg` when `λ > 0` — never an explicit inverse.
//!
//! - [`least_squares`]: the solver on a dense design matrix.
//! - [`LeastSquaresFit`]: settings (ridge, fallback) to fit any [`Features`] to samples
//!   ([`LeastSquaresFit::fit_features`]) or a discrete-action [`LinearQ`] to Q-value targets
//!   ([`LeastSquaresFit::fit_linear_q`], which [`QRegressor::fit`] calls with the defaults).

use faer::linalg::solvers::{Solve, SolveLstsq};
use faer::{Mat, MatRef, Side};
use serde::{Deserialize, Serialize};

use super::{Features, LinearQ, QApproximator, QRegressor, SparseFeatures, StateActions};
use crate::error::{Error, Result};

/// `θ = argmin ‖Φθ − g‖² + λ‖θ‖²` for the design matrix `Φ` (`design`, one row `φ(x_i)ᵀ` per
/// sample), the targets `g` and the ridge `λ ≥ 0`.
///
/// - `λ = 0`: column-pivoted Householder QR, `Φ P = Q R`, then `R θ' = Qᵀ g`, `θ = P θ'`. The
///   system is declared singular ([`Error::Singular`], with a one-line reason) when it has
///   fewer rows than columns or when some `|R_kk| ≤ max(m, n) · ε · max_j |R_jj|` (the usual
///   numerical-rank tolerance, `ε` the machine epsilon): rank-deficient designs are refused
///   instead of returning NaNs or huge arbitrary parameters.
/// - `λ > 0`: `(ΦᵀΦ + λI) θ = Φᵀg` by Cholesky (`LLᵀ`); the matrix is positive definite in
///   exact arithmetic, and a failed factorization (a ridge too small to matter numerically) is
///   also an [`Error::Singular`].
///
/// A design without columns gives `θ = []`. Errors name the setting for a target count that
/// differs from the number of rows, non-finite entries, or a negative/non-finite ridge.
///
/// ```
/// use rlcontrol::approx::least_squares::least_squares;
/// // g = 1 + 2 x at x = 0, 1, 2
/// let design = faer::Mat::from_fn(3, 2, |i, j| if j == 0 { 1.0 } else { i as f64 });
/// let theta = least_squares(design.as_ref(), &[1.0, 3.0, 5.0], 0.0)?;
/// assert!((theta[0] - 1.0).abs() < 1e-12 && (theta[1] - 2.0).abs() < 1e-12);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
pub fn least_squares(design: MatRef<'_, f64>, targets: &[f64], ridge: f64) -> Result<Vec<f64>> {
    let (m, n) = design.shape();
    check_ridge("ridge", ridge)?;
    if targets.len() != m {
        return Err(Error::setting(
            "targets",
            format!("{} values", targets.len()),
            &format!("one target per row of the design matrix ({m})"),
        ));
    }
    check_finite_targets(targets)?;
    for j in 0..n {
        for i in 0..m {
            let v = design[(i, j)];
            if !v.is_finite() {
                return Err(Error::setting(
                    "design",
                    format!("{v} at row {i}, column {j}"),
                    "finite entries",
                ));
            }
        }
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    if ridge > 0.0 {
        let mut gram = design.transpose() * design;
        for k in 0..n {
            gram[(k, k)] += ridge;
        }
        let rhs = design.transpose() * Mat::from_fn(m, 1, |i, _| targets[i]);
        return solve_positive_definite(gram, rhs);
    }
    if m < n {
        return Err(Error::Singular(format!(
            "{m} equations for {n} unknowns: the least-squares problem is underdetermined \
             (add samples, remove basis functions or use a ridge)"
        )));
    }
    let qr = design.col_piv_qr();
    let r = qr.thin_R();
    let largest = (0..n).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
    if largest == 0.0 {
        return Err(Error::Singular(
            "the design matrix is zero (no basis function is active at any sample)".to_string(),
        ));
    }
    let tolerance = m.max(n) as f64 * f64::EPSILON * largest;
    let rank = (0..n).filter(|&k| r[(k, k)].abs() > tolerance).count();
    if rank < n {
        let smallest = (0..n)
            .map(|k| r[(k, k)].abs())
            .fold(f64::INFINITY, f64::min);
        return Err(Error::Singular(format!(
            "the design matrix has numerical rank {rank} < {n} columns (smallest |R_kk| = \
             {smallest:.3e} ≤ {tolerance:.3e}); add samples, remove basis functions or use a ridge"
        )));
    }
    let mut rhs = Mat::from_fn(m, 1, |i, _| targets[i]);
    qr.solve_lstsq_in_place(rhs.as_mut());
    finite_solution((0..n).map(|k| rhs[(k, 0)]).collect())
}

/// Settings of a least-squares fit of a linear parametrization: `min Σ_i (g_i − φ(x_i)ᵀθ)² +
/// ridge · ‖θ‖²` (see [`least_squares`]).
///
/// [`QRegressor::fit`] for [`LinearQ`] uses [`LeastSquaresFit::default`]: `ridge = 0` (plain
/// least squares by QR) with `singular_fallback = Some(1e-10)`, so that a singular block (fewer
/// samples than BFs, BFs never active at the samples) is still fitted, with a tiny ridge.
///
/// ```
/// use rlcontrol::approx::{LinearQ, QApproximator, StateActions, SparseFeatures};
/// use rlcontrol::approx::{basis::TriangularGrid, least_squares::LeastSquaresFit};
/// let bfs = TriangularGrid::uniform(&[0.0], &[1.0], &[2])?;
/// let mut q = LinearQ::zeros(bfs, 2);
/// // Q(x, u_0) = x, Q(x, u_1) = 1 − x, two samples per action
/// let inputs = StateActions {
///     dimension: 1,
///     states: vec![0.0, 1.0, 0.0, 1.0],
///     actions: vec![0, 0, 1, 1],
/// };
/// LeastSquaresFit::default().fit_linear_q(&mut q, &inputs, &[0.0, 1.0, 1.0, 0.0])?;
/// let mut values = [0.0; 2];
/// q.q_values(&[0.25], &mut SparseFeatures::default(), &mut values);
/// assert!((values[0] - 0.25).abs() < 1e-12 && (values[1] - 0.75).abs() < 1e-12);
/// # Ok::<(), rlcontrol::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LeastSquaresFit {
    /// The ridge `λ ≥ 0` (Tikhonov regularization). `0`: QR of the design; `> 0`: Cholesky of
    /// the regularized normal equations, accumulated from the sparse features without forming
    /// the design matrix.
    pub ridge: f64,
    /// Only with `ridge = 0`: a singular (block) problem is solved again with the ridge
    /// `singular_fallback × trace(ΦᵀΦ)` (the trace sets the scale of the features) instead of
    /// returning [`Error::Singular`]; a block whose features are all zero at its samples
    /// (`trace = 0`) then keeps `θ = 0`, the minimum-norm solution. `None`: return the error.
    pub singular_fallback: Option<f64>,
}

impl Default for LeastSquaresFit {
    /// `ridge = 0`, `singular_fallback = Some(1e-10)`.
    fn default() -> Self {
        LeastSquaresFit {
            ridge: 0.0,
            singular_fallback: Some(1e-10),
        }
    }
}

impl LeastSquaresFit {
    /// Checks `ridge` (finite, `≥ 0`) and `singular_fallback` (finite, `> 0`).
    pub fn validate(&self) -> Result<()> {
        check_ridge("ridge", self.ridge)?;
        if let Some(s) = self.singular_fallback {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::setting(
                    "singular_fallback",
                    s,
                    "a finite value > 0 (or none)",
                ));
            }
        }
        Ok(())
    }

    /// Fits `ĝ(x) = φ(x)ᵀθ` to `targets[i]` at the states `states[i·D..(i+1)·D]` (row-major):
    /// `θ = argmin Σ_i (g_i − φ(x_i)ᵀθ)² + λ‖θ‖²`, `N` parameters.
    ///
    /// Errors: invalid settings, a state array that is not `targets.len() × D`, non-finite
    /// states or targets, or a singular problem (see [`least_squares`] and `singular_fallback`).
    pub fn fit_features<F: Features>(
        &self,
        features: &F,
        states: &[f64],
        targets: &[f64],
    ) -> Result<Vec<f64>> {
        self.validate()?;
        let dims = features.dimension();
        if states.len() != targets.len() * dims {
            return Err(Error::setting(
                "states",
                format!("{} values", states.len()),
                &format!(
                    "one state of dimension {dims} per target ({} values)",
                    targets.len() * dims
                ),
            ));
        }
        check_finite_targets(targets)?;
        check_finite_states(states, dims)?;
        let rows: Vec<usize> = (0..targets.len()).collect();
        self.fit_block(features, states, targets, &rows)
    }

    /// Fits a discrete-action [`LinearQ`] to `Q̂(x_i, u_i) ≈ targets[i]`:
    /// `θ = argmin Σ_i (q_i − φ(x_i, u_i)ᵀθ)² + λ‖θ‖²`.
    ///
    /// Because `φ(x, u_j)` is zero outside block `j`, the problem decouples into `M` independent
    /// least-squares problems, one per action: `θ_j = argmin Σ_{i: u_i = j} (q_i − φ(x_i)ᵀθ_j)²
    /// + λ‖θ_j‖²`, each of `N` unknowns over the samples with that action; they are solved that
    /// way (`M` small problems instead of one of size `N·M`). A block with no samples keeps
    /// `θ_j = 0`; `singular_fallback` applies to each block separately. `q.theta` is replaced
    /// (resized to `N·M`) only when every block succeeds.
    ///
    /// Errors: invalid settings, inputs whose dimension or sizes do not fit `q` and `targets`,
    /// an action index `≥ M`, non-finite states or targets, or a singular block (the message
    /// names the action).
    pub fn fit_linear_q<F: Features>(
        &self,
        q: &mut LinearQ<F>,
        inputs: &StateActions,
        targets: &[f64],
    ) -> Result<()> {
        self.validate()?;
        let dims = q.features.dimension();
        let (samples, basis, actions) = (inputs.len(), q.features.len(), q.actions);
        if inputs.dimension != dims {
            return Err(Error::setting(
                "inputs.dimension",
                inputs.dimension,
                &format!("the dimension of the features ({dims})"),
            ));
        }
        if inputs.states.len() != samples * dims {
            return Err(Error::setting(
                "inputs.states",
                format!("{} values", inputs.states.len()),
                &format!(
                    "one state of dimension {dims} per action ({})",
                    samples * dims
                ),
            ));
        }
        if targets.len() != samples {
            return Err(Error::setting(
                "targets",
                format!("{} values", targets.len()),
                &format!("one target per state-action pair ({samples})"),
            ));
        }
        if let Some(i) = inputs.actions.iter().position(|&u| u >= actions) {
            return Err(Error::setting(
                &format!("inputs.actions[{i}]"),
                inputs.actions[i],
                &format!("an action index below {actions}"),
            ));
        }
        check_finite_targets(targets)?;
        check_finite_states(&inputs.states, dims)?;
        // Samples grouped by action (counting sort, order kept within an action).
        let mut starts = vec![0usize; actions + 1];
        for &u in &inputs.actions {
            starts[u + 1] += 1;
        }
        for j in 0..actions {
            starts[j + 1] += starts[j];
        }
        let mut next = starts.clone();
        let mut order = vec![0usize; samples];
        for (i, &u) in inputs.actions.iter().enumerate() {
            order[next[u]] = i;
            next[u] += 1;
        }
        let mut theta = vec![0.0; basis * actions];
        for j in 0..actions {
            let rows = &order[starts[j]..starts[j + 1]];
            let block = self
                .fit_block(&q.features, &inputs.states, targets, rows)
                .map_err(|e| match e {
                    Error::Singular(reason) => {
                        Error::Singular(format!("action {j} ({} samples): {reason}", rows.len()))
                    }
                    other => other,
                })?;
            theta[j * basis..(j + 1) * basis].copy_from_slice(&block);
        }
        q.theta = theta;
        Ok(())
    }

    /// `θ` of one block: least squares over the samples `rows` (validated inputs).
    fn fit_block<F: Features>(
        &self,
        features: &F,
        states: &[f64],
        targets: &[f64],
        rows: &[usize],
    ) -> Result<Vec<f64>> {
        let (dims, basis) = (features.dimension(), features.len());
        if rows.is_empty() || basis == 0 {
            return Ok(vec![0.0; basis]);
        }
        let state = |i: usize| &states[i * dims..(i + 1) * dims];
        let mut phi = SparseFeatures::default();
        if self.ridge > 0.0 {
            // Normal equations accumulated from the sparse features: O(nnz²) per sample.
            let mut gram = Mat::<f64>::zeros(basis, basis);
            let mut rhs = Mat::<f64>::zeros(basis, 1);
            for &i in rows {
                features.eval(state(i), &mut phi);
                for (a, va) in phi.iter() {
                    rhs[(a, 0)] += va * targets[i];
                    for (b, vb) in phi.iter() {
                        gram[(a, b)] += va * vb;
                    }
                }
            }
            for k in 0..basis {
                gram[(k, k)] += self.ridge;
            }
            return solve_positive_definite(gram, rhs);
        }
        let mut design = Mat::<f64>::zeros(rows.len(), basis);
        let mut block_targets = Vec::with_capacity(rows.len());
        for (r, &i) in rows.iter().enumerate() {
            features.eval(state(i), &mut phi);
            for (a, v) in phi.iter() {
                design[(r, a)] += v;
            }
            block_targets.push(targets[i]);
        }
        match (
            least_squares(design.as_ref(), &block_targets, 0.0),
            self.singular_fallback,
        ) {
            (Err(Error::Singular(_)), Some(scale)) => {
                let mut gram = design.transpose() * &design;
                let trace: f64 = (0..basis).map(|k| gram[(k, k)]).sum();
                if trace == 0.0 {
                    return Ok(vec![0.0; basis]);
                }
                for k in 0..basis {
                    gram[(k, k)] += scale * trace;
                }
                let rhs = design.transpose() * Mat::from_fn(rows.len(), 1, |r, _| block_targets[r]);
                solve_positive_definite(gram, rhs)
            }
            (result, _) => result,
        }
    }
}

/// Least-squares fit of the discrete-action approximator: [`LeastSquaresFit::fit_linear_q`] with
/// [`LeastSquaresFit::default`], i.e. plain least squares (QR) per action block, a block with a
/// singular problem refitted with the ridge `1e-10 · trace(Φ_jᵀΦ_j)`, a block without samples
/// kept at `θ_j = 0`.
impl<F: Features> QRegressor for LinearQ<F> {
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        LeastSquaresFit::default().fit_linear_q(self, inputs, targets)
    }
}

/// Solves `A θ = b` for a symmetric positive definite `A` by Cholesky.
fn solve_positive_definite(gram: Mat<f64>, mut rhs: Mat<f64>) -> Result<Vec<f64>> {
    let llt = gram.llt(Side::Lower).map_err(|e| {
        Error::Singular(format!(
            "the regularized normal equations are not numerically positive definite ({e}); \
             use a larger ridge"
        ))
    })?;
    llt.solve_in_place(rhs.as_mut());
    finite_solution((0..rhs.nrows()).map(|k| rhs[(k, 0)]).collect())
}

/// The solution, or [`Error::Singular`] if rounding made it non-finite.
fn finite_solution(theta: Vec<f64>) -> Result<Vec<f64>> {
    if theta.iter().all(|v| v.is_finite()) {
        Ok(theta)
    } else {
        Err(Error::Singular(
            "the solution is not finite (the system is too ill-conditioned)".to_string(),
        ))
    }
}

fn check_ridge(name: &str, ridge: f64) -> Result<()> {
    crate::validate::tolerance(name, ridge).map(|_| ())
}

fn check_finite_targets(targets: &[f64]) -> Result<()> {
    match targets.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::setting(
            &format!("targets[{i}]"),
            targets[i],
            "a finite target",
        )),
        None => Ok(()),
    }
}

fn check_finite_states(states: &[f64], dims: usize) -> Result<()> {
    match states.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(Error::setting(
            &format!("state {}", k / dims.max(1)),
            format!("component {} = {}", k % dims.max(1), states[k]),
            "finite state components",
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qr_and_ridge_agree_for_a_tiny_ridge() {
        let design = Mat::from_fn(5, 2, |i, j| if j == 0 { 1.0 } else { i as f64 * 0.5 });
        let targets = [0.1, 0.9, 2.2, 2.8, 4.1];
        let a = least_squares(design.as_ref(), &targets, 0.0).unwrap();
        let b = least_squares(design.as_ref(), &targets, 1e-12).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-9);
        }
    }

    #[test]
    fn underdetermined_without_ridge_is_singular() {
        let design = Mat::from_fn(1, 2, |_, j| j as f64 + 1.0);
        let err = least_squares(design.as_ref(), &[1.0], 0.0).unwrap_err();
        assert!(matches!(err, Error::Singular(_)), "{err}");
        assert!(least_squares(design.as_ref(), &[1.0], 0.1).is_ok());
    }

    #[test]
    fn bad_inputs_name_the_setting() {
        let design = Mat::from_fn(2, 1, |_, _| 1.0);
        let err = least_squares(design.as_ref(), &[1.0], 0.0).unwrap_err();
        assert!(err.to_string().contains("targets"), "{err}");
        let err = least_squares(design.as_ref(), &[1.0, 2.0], -1.0).unwrap_err();
        assert!(err.to_string().contains("ridge"), "{err}");
        let err = least_squares(design.as_ref(), &[1.0, f64::NAN], 0.0).unwrap_err();
        assert!(err.to_string().contains("targets[1]"), "{err}");
    }
}

/// A linear discrete-action approximator whose least-squares fits reuse one factorization
/// while the inputs stay the same, as in fitted Q-iteration, where only the targets change.
///
/// The first fit on a set of inputs factors, per action `j`, the regularized normal matrix
/// `Φ_jᵀ Φ_j + ε I` (Cholesky, `ε = 1e-10 · trace / N`, which keeps BFs that no sample
/// activates at exactly 0 and a rank-deficient block solvable); every later fit on the same
/// inputs costs `nnz(Φ_j)` for `Φ_jᵀ q_j` and two triangular solves, instead of a new QR.
/// The solutions equal [`LeastSquaresFit`]'s up to that tiny ridge.
#[derive(Debug, Clone)]
pub struct FactoredLinearQ<F> {
    /// The approximator; `θ` holds the last fit.
    pub q: LinearQ<F>,
    inputs: Option<StateActions>,
    /// Per action: the sample indices, their sparse features and the factorization.
    blocks: Vec<FactoredBlock>,
}

#[derive(Debug, Clone)]
struct FactoredBlock {
    members: Vec<usize>,
    start: Vec<usize>,
    index: Vec<usize>,
    value: Vec<f64>,
    factor: Option<faer::linalg::solvers::Llt<f64>>,
}

impl<F: Features> FactoredLinearQ<F> {
    /// Wraps `q` (its θ is kept until the first fit).
    pub fn new(q: LinearQ<F>) -> Self {
        FactoredLinearQ {
            q,
            inputs: None,
            blocks: Vec::new(),
        }
    }

    fn factor(&mut self, inputs: &StateActions) -> Result<()> {
        let n = self.q.features.len();
        let mut phi = SparseFeatures::default();
        let mut blocks = Vec::with_capacity(self.q.actions);
        for j in 0..self.q.actions {
            let members: Vec<usize> = (0..inputs.len())
                .filter(|&i| inputs.actions[i] == j)
                .collect();
            let mut block = FactoredBlock {
                members,
                start: vec![0],
                index: Vec::new(),
                value: Vec::new(),
                factor: None,
            };
            let mut normal = Mat::<f64>::zeros(n, n);
            for &i in &block.members {
                self.q.features.eval(inputs.state(i), &mut phi);
                for (a, va) in phi.iter() {
                    for (b, vb) in phi.iter() {
                        normal[(a, b)] += va * vb;
                    }
                }
                block.index.extend_from_slice(&phi.indices);
                block.value.extend_from_slice(&phi.values);
                block.start.push(block.index.len());
            }
            if !block.members.is_empty() {
                let trace: f64 = (0..n).map(|k| normal[(k, k)]).sum();
                let ridge = 1e-10 * trace.max(f64::MIN_POSITIVE) / n as f64;
                for k in 0..n {
                    normal[(k, k)] += ridge;
                }
                block.factor = Some(normal.llt(Side::Lower).map_err(|_| {
                    Error::Singular(format!(
                        "the normal matrix of action {j} is not positive definite"
                    ))
                })?);
            }
            blocks.push(block);
        }
        self.blocks = blocks;
        self.inputs = Some(inputs.clone());
        Ok(())
    }
}

impl<F: Features> QApproximator for FactoredLinearQ<F> {
    type Scratch = SparseFeatures;

    fn num_actions(&self) -> usize {
        self.q.actions
    }

    fn q_values(&self, x: &[f64], scratch: &mut SparseFeatures, out: &mut [f64]) {
        self.q.q_values(x, scratch, out)
    }
}

impl<F: Features> QRegressor for FactoredLinearQ<F> {
    fn fit(&mut self, inputs: &StateActions, targets: &[f64]) -> Result<()> {
        if targets.len() != inputs.len() {
            return Err(Error::setting(
                "targets",
                format!("{} values", targets.len()),
                &format!("one per input ({})", inputs.len()),
            ));
        }
        if self.inputs.as_ref() != Some(inputs) {
            self.factor(inputs)?;
        }
        let n = self.q.features.len();
        for (j, block) in self.blocks.iter().enumerate() {
            let Some(factor) = &block.factor else {
                continue;
            };
            // Φ_jᵀ q_j from the sparse rows.
            let mut rhs = faer::Col::<f64>::zeros(n);
            for (r, &i) in block.members.iter().enumerate() {
                for k in block.start[r]..block.start[r + 1] {
                    rhs[block.index[k]] += block.value[k] * targets[i];
                }
            }
            let theta = factor.solve(&rhs);
            for k in 0..n {
                self.q.theta[j * n + k] = theta[k];
            }
        }
        Ok(())
    }
}
