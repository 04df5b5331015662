//! Stationary covariance of an LTI system driven by white noise, rms responses and the H2 norm —
//! exact, from one Lyapunov equation, no simulation.

use crate::error::{Error, Result};
use crate::linalg::padded;
use crate::linalg::{self, check_shape, check_square_finite, check_symmetric, mul3};
use crate::lti::{Domain, StateSpace};
use crate::lyapunov::BalancedSchur;
use faer::{Mat, MatRef};

/// Stationary covariances of state and output.
#[derive(Debug, Clone, PartialEq)]
pub struct Covariance {
    /// State covariance P = E[x xᵀ] (n×n).
    pub state: Mat<f64>,
    /// Output covariance C P Cᵀ + D W Dᵀ (p×p). For a continuous system, an output with white
    /// noise feedthrough (a nonzero diagonal of D W Dᵀ) has infinite variance: its row and
    /// column are `f64::INFINITY`, all other entries stay exact.
    pub output: Mat<f64>,
}

impl Covariance {
    /// Root-mean-square value of each output, √(output[(i, i)]) (∞ where undefined).
    pub fn output_rms(&self) -> Vec<f64> {
        (0..self.output.nrows())
            .map(|i| self.output[(i, i)].max(0.0).sqrt())
            .collect()
    }
    /// Root-mean-square value of each state.
    pub fn state_rms(&self) -> Vec<f64> {
        (0..self.state.nrows())
            .map(|i| self.state[(i, i)].max(0.0).sqrt())
            .collect()
    }
}

/// Stationary response of `sys` to zero-mean white noise on all its inputs with intensity W
/// (MATLAB's `covar(sys, W)`).
///
/// * Continuous: E\[w(t)w(s)ᵀ\] = W δ(t − s); P solves A P + P Aᵀ + B W Bᵀ = 0.
/// * Discrete: E\[wₖwⱼᵀ\] = W δₖⱼ; P solves A P Aᵀ − P + B W Bᵀ = 0.
///
/// Output covariance C P Cᵀ + D W Dᵀ (continuous: infinite for outputs with feedthrough).
/// W need only be positive semidefinite (singular W is fine).
///
/// # Errors
/// [`Error::Shape`] unless W is m×m; [`Error::NonFinite`]; [`Error::NotSymmetric`];
/// [`Error::NotPositiveSemidefinite`] for W; [`Error::Unstable`] naming the unstable poles;
/// [`Error::AccuracyNotMet`] when the Lyapunov solution leaves a relative residual above √ε
/// (see [`lyap`](crate::lyap)).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{covar, StateSpace};
/// // First-order lag ẋ = −a x + w: variance W / (2a).
/// let sys = StateSpace::continuous(mat![[-2.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let cov = covar(&sys, mat![[3.0]].as_ref()).unwrap();
/// assert!((cov.output[(0, 0)] - 0.75).abs() < 1e-15);
/// assert!((cov.output_rms()[0] - 0.75f64.sqrt()).abs() < 1e-15);
/// ```
pub fn covar(sys: &StateSpace, w: MatRef<'_, f64>) -> Result<Covariance> {
    let w = check_noise_intensity(w, sys.n_inputs())?;
    // One Schur form (of the balanced A) serves the stability test and the Lyapunov solve.
    let balanced = BalancedSchur::new(sys.a())?;
    let unstable = sys.unstable_among(&balanced.schur.eigenvalues(), balanced.a_norm);
    if !unstable.is_empty() {
        return Err(Error::Unstable {
            context: "covar",
            poles: unstable,
        });
    }
    let bwb = mul3(sys.b(), w.as_ref(), sys.b().transpose());
    linalg::check_result("B W Bᵀ", bwb.as_ref())?;
    let state = match sys.domain() {
        Domain::Continuous => balanced.lyap(bwb.as_ref())?,
        Domain::Discrete { .. } => balanced.dlyap(bwb.as_ref())?,
    };
    let state = linalg::symmetric_part(state.as_ref());
    let mut output = mul3(sys.c(), state.as_ref(), sys.c().transpose());
    let dwd = mul3(sys.d(), w.as_ref(), sys.d().transpose());
    let p = sys.n_outputs();
    match sys.domain() {
        Domain::Discrete { .. } => output += &dwd,
        Domain::Continuous => {
            let white: Vec<bool> = (0..p).map(|i| dwd[(i, i)] > 0.0).collect();
            for i in 0..p {
                for j in 0..p {
                    if white[i] || white[j] {
                        output[(i, j)] = f64::INFINITY;
                    }
                }
            }
        }
    }
    Ok(Covariance { state, output })
}

/// The H2 norm: √trace(C P Cᵀ + D Dᵀ) with P the Gramian for unit-intensity noise (the rms
/// response to unit white noise on every input). Continuous systems with D ≠ 0 and unstable
/// systems have an infinite H2 norm, returned as `f64::INFINITY` (as MATLAB's `norm(sys)`).
///
/// # Errors
/// [`Error::NoConvergence`] only if the Schur iteration fails.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{h2_norm, StateSpace};
/// // 1/(s + a): ‖G‖₂² = 1/(2a).
/// let sys = StateSpace::continuous(mat![[-0.5]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// assert!((h2_norm(&sys).unwrap() - 1.0).abs() < 1e-15);
/// ```
pub fn h2_norm(sys: &StateSpace) -> Result<f64> {
    let m = sys.n_inputs();
    if sys.is_continuous() && linalg::norm_max(sys.d()) > 0.0 {
        return Ok(f64::INFINITY);
    }
    let w = padded::identity(m, m);
    match covar(sys, w.as_ref()) {
        Ok(cov) => {
            let tr: f64 = (0..cov.output.nrows()).map(|i| cov.output[(i, i)]).sum();
            Ok(tr.max(0.0).sqrt())
        }
        Err(Error::Unstable { .. }) => Ok(f64::INFINITY),
        Err(e) => Err(e),
    }
}

/// Validates a noise intensity: m×m, finite, symmetric (symmetrised), positive semidefinite.
pub(crate) fn check_noise_intensity(w: MatRef<'_, f64>, m: usize) -> Result<Mat<f64>> {
    check_shape("w", w, m, m, "inputs × inputs")?;
    check_square_finite("w", w)?;
    let w = check_symmetric("w", w)?;
    linalg::check_psd("w", w.as_ref())?;
    Ok(w)
}
