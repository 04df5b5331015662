//! Steady-state Kalman filters, the duals of the LQ regulators: `lqe` (continuous, MATLAB's
//! `lqe`) and `dlqe` (discrete, MATLAB's `dlqe`), with the plant's process noise entering through
//! G and measurement noise on every output.

use crate::cost::{check_joint_psd, check_positive_definite};
#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::linalg::{
    check_finite, check_psd, check_shape, check_symmetric, mul, mul3, symmetric_part, transpose,
};
use crate::lti::StateSpace;
use crate::riccati::{Care, Dare};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// A steady-state Kalman filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// The filter gain: continuous L (x̂' = A x̂ + B u + L (y − C x̂)); discrete M, the
    /// measurement-update gain x̂ₖ|ₖ = x̂ₖ|ₖ₋₁ + M (yₖ − C x̂ₖ|ₖ₋₁) (MATLAB's `dlqe`).
    pub l: Mat<f64>,
    /// The steady-state error covariance: continuous P; discrete the a-priori P = E[eₖ|ₖ₋₁ eᵀ].
    pub p: Mat<f64>,
    /// Poles of the error dynamics: eig(A − L C) (continuous) or eig(A − A M C) (discrete).
    pub poles: Vec<Complex64>,
    /// Relative residual of the (dual) Riccati equation.
    pub residual: f64,
}

/// The noise data checked against the system — G (n×w), Qn (w×w) symmetric ≥ 0, Rn (p×p)
/// symmetric > 0, all finite — and Qn, Rn symmetrised.
fn noise_input(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: MatRef<'_, f64>,
    rn: MatRef<'_, f64>,
) -> Result<(Mat<f64>, Mat<f64>)> {
    let (n, p) = (sys.n_states(), sys.n_outputs());
    let w = g.ncols();
    check_shape("g", g, n, w, "states × process-noise inputs")?;
    check_shape(
        "qn",
        qn,
        w,
        w,
        "process-noise inputs × process-noise inputs",
    )?;
    check_shape("rn", rn, p, p, "outputs × outputs")?;
    for (name, m) in [("g", g), ("qn", qn), ("rn", rn)] {
        check_finite(name, m)?;
    }
    let qn = check_symmetric("qn", qn)?;
    check_psd("qn", qn.as_ref())?;
    let rn = check_symmetric("rn", rn)?;
    check_positive_definite("rn", rn.as_ref())?;
    Ok((qn, rn))
}

/// The continuous filter for validated data: the dual CARE with A → Aᵀ, B → Cᵀ, Q → GQnGᵀ,
/// R → Rn and, for correlated noise, S → GNn; L = Kᵀ.
fn continuous_filter(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: &Mat<f64>,
    rn: &Mat<f64>,
    nn: Option<MatRef<'_, f64>>,
) -> Result<Kalman> {
    let at = transpose(sys.a());
    let ct = transpose(sys.c());
    let gqg = symmetric_part(mul3(g, qn.as_ref(), g.transpose()).as_ref());
    let gn = nn.map(|nn| mul(g, nn));
    let mut care = Care::new(at.as_ref(), ct.as_ref(), gqg.as_ref(), rn.as_ref());
    if let Some(gn) = &gn {
        care = care.cross(gn.as_ref());
    }
    let sol = care.solve()?;
    Ok(Kalman {
        l: transpose(sol.k.as_ref()),
        p: sol.x,
        poles: sol.poles,
        residual: sol.residual,
    })
}

/// Continuous steady-state Kalman filter (MATLAB's `lqe(A, G, C, Qn, Rn)`) for
/// ẋ = A x + B u + G w, y = C x + v, E\[wwᵀ\] = Qn δ, E\[vvᵀ\] = Rn δ, w and v uncorrelated.
/// P solves the dual CARE A P + P Aᵀ − P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0 and L = P Cᵀ Rn⁻¹.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system, [`Error::Shape`], [`Error::NonFinite`];
/// [`Error::NotSymmetric`] (`qn`, `rn`), [`Error::NotPositiveSemidefinite`] (`qn`) and
/// [`Error::NotPositiveDefinite`] (`rn`), each naming the argument; and every error of [`Care`]
/// ((C, A) detectable).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{kalman::lqe, StateSpace};
/// // ẋ = −x + w, y = x + v, Qn = Rn = 1: p² + 2p − 1 = 0, L = p = √2 − 1.
/// let sys = StateSpace::continuous(mat![[-1.0]].as_ref(), mat![[0.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let k = lqe(&sys, mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// assert!((k.l[(0, 0)] - (2f64.sqrt() - 1.0)).abs() < 1e-14);
/// ```
pub fn lqe(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: MatRef<'_, f64>,
    rn: MatRef<'_, f64>,
) -> Result<Kalman> {
    sys.require_continuous("lqe")?;
    let (qn, rn) = noise_input(sys, g, qn, rn)?;
    continuous_filter(sys, g, &qn, &rn, None)
}

/// Continuous steady-state Kalman filter for correlated process and measurement noise
/// (MATLAB's `lqe(A, G, C, Qn, Rn, Nn)`): as [`lqe`], with E\[wvᵀ\] = Nn δ (w × p). P solves
/// A P + P Aᵀ − (P Cᵀ + G Nn) Rn⁻¹ (C P + Nnᵀ Gᵀ) + G Qn Gᵀ = 0 and L = (P Cᵀ + G Nn) Rn⁻¹, the
/// gain of x̂' = A x̂ + B u + L (y − C x̂ − D u) that minimises the error covariance P.
///
/// # Conditions
/// The joint covariance [[Qn, Nn], [Nnᵀ, Rn]] ≥ 0 with Rn > 0; (C, A − G Nn Rn⁻¹ C) detectable
/// and no eigenvalue of the dual Hamiltonian on the imaginary axis.
///
/// # Errors
/// Those of [`lqe`]; [`Error::Shape`] and [`Error::NonFinite`] for `nn`;
/// [`Error::NotPositiveSemidefinite`] (argument `"[[Qn, Nn], [Nnᵀ, Rn]]"`) when the joint
/// covariance is indefinite (judged in the units that give it a unit diagonal, so a singular
/// one — w and v fully correlated — is accepted).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{kalman::lqe_correlated, StateSpace};
/// // ẋ = −x + w, y = x + v, Qn = Rn = 1, E[wv] = ½: p² + 3p − ¾ = 0, L = p + ½.
/// let sys = StateSpace::continuous(mat![[-1.0]].as_ref(), mat![[0.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let one = mat![[1.0]];
/// let k = lqe_correlated(&sys, one.as_ref(), one.as_ref(), one.as_ref(), mat![[0.5]].as_ref())
///     .unwrap();
/// let p = (-3.0 + 12f64.sqrt()) / 2.0;
/// assert!((k.p[(0, 0)] - p).abs() < 1e-14 && (k.l[(0, 0)] - (p + 0.5)).abs() < 1e-14);
/// ```
pub fn lqe_correlated(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: MatRef<'_, f64>,
    rn: MatRef<'_, f64>,
    nn: MatRef<'_, f64>,
) -> Result<Kalman> {
    sys.require_continuous("lqe_correlated")?;
    let (qn, rn) = noise_input(sys, g, qn, rn)?;
    check_shape(
        "nn",
        nn,
        g.ncols(),
        sys.n_outputs(),
        "process-noise inputs × outputs",
    )?;
    check_finite("nn", nn)?;
    check_joint_psd("[[Qn, Nn], [Nnᵀ, Rn]]", qn.as_ref(), nn, rn.as_ref())?;
    continuous_filter(sys, g, &qn, &rn, Some(nn))
}

/// Discrete steady-state Kalman filter (MATLAB's `dlqe(A, G, C, Qn, Rn)`) for
/// xₖ₊₁ = A xₖ + B uₖ + G wₖ, yₖ = C xₖ + vₖ. The a-priori covariance P solves the dual DARE
/// A P Aᵀ − P − A P Cᵀ (C P Cᵀ + Rn)⁻¹ C P Aᵀ + G Qn Gᵀ = 0 and M = P Cᵀ (C P Cᵀ + Rn)⁻¹.
///
/// # Errors
/// [`Error::WrongDomain`] for a continuous system, [`Error::Shape`], [`Error::NonFinite`], the
/// checks of `qn` and `rn` that [`lqe`] makes, and every error of [`Dare`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{kalman::dlqe, StateSpace};
/// // Random walk xₖ₊₁ = xₖ + wₖ, yₖ = xₖ + vₖ, Qn = Rn = 1: p² − p − 1 = 0, M = p/(p + 1).
/// let sys = StateSpace::discrete(mat![[1.0]].as_ref(), mat![[0.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref(), 1.0).unwrap();
/// let k = dlqe(&sys, mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let p = (1.0 + 5f64.sqrt()) / 2.0;
/// assert!((k.p[(0, 0)] - p).abs() < 1e-14 && (k.l[(0, 0)] - p / (p + 1.0)).abs() < 1e-14);
/// ```
pub fn dlqe(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: MatRef<'_, f64>,
    rn: MatRef<'_, f64>,
) -> Result<Kalman> {
    sys.require_discrete("dlqe")?;
    let (qn, rn) = noise_input(sys, g, qn, rn)?;
    let at = transpose(sys.a());
    let ct = transpose(sys.c());
    let gqg = symmetric_part(mul3(g, qn.as_ref(), g.transpose()).as_ref());
    let sol = Dare::new(at.as_ref(), ct.as_ref(), gqg.as_ref(), rn.as_ref()).solve()?;
    // The dual gain is K = (Rn + C P Cᵀ)⁻¹ C P Aᵀ, i.e. Kᵀ = A M with M = P Cᵀ (C P Cᵀ + Rn)⁻¹.
    let pct = mul(sol.x.as_ref(), ct.as_ref());
    let cpc = mul(sys.c(), pct.as_ref());
    let s = crate::linalg::combination(&[(1.0, cpc.as_ref()), (1.0, rn.as_ref())]);
    let lu = crate::linalg::lu_checked("C P Cᵀ + Rn", s.as_ref())?;
    let m = transpose(
        lu.solve_transpose(transpose(pct.as_ref()).as_ref())
            .as_ref(),
    );
    Ok(Kalman {
        l: m,
        p: sol.x,
        poles: sol.poles,
        residual: sol.residual,
    })
}
