//! Steady-state Kalman filters, the duals of the LQ regulators: `lqe` (continuous, MATLAB's
//! `lqe`) and `dlqe` (discrete, MATLAB's `dlqe`), with the plant's process noise entering through
//! G and measurement noise on every output.

use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_shape, mul, mul3, transpose};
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

fn noise_input(
    sys: &StateSpace,
    g: MatRef<'_, f64>,
    qn: MatRef<'_, f64>,
    rn: MatRef<'_, f64>,
) -> Result<()> {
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
    Ok(())
}

/// Continuous steady-state Kalman filter (MATLAB's `lqe(A, G, C, Qn, Rn)`) for
/// ẋ = A x + B u + G w, y = C x + v, E\[wwᵀ\] = Qn δ, E\[vvᵀ\] = Rn δ, w and v uncorrelated.
/// P solves the dual CARE A P + P Aᵀ − P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0 and L = P Cᵀ Rn⁻¹.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system, [`Error::Shape`], [`Error::NonFinite`], and every
/// error of [`Care`] (with R = Rn > 0; (C, A) detectable).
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
    if !sys.is_continuous() {
        return Err(Error::WrongDomain {
            function: "lqe",
            expected: "continuous",
        });
    }
    noise_input(sys, g, qn, rn)?;
    let at = transpose(sys.a());
    let ct = transpose(sys.c());
    let gqg = mul3(g, qn, g.transpose());
    let sol = Care::new(at.as_ref(), ct.as_ref(), gqg.as_ref(), rn).solve()?;
    Ok(Kalman {
        l: transpose(sol.k.as_ref()),
        p: sol.x,
        poles: sol.poles,
        residual: sol.residual,
    })
}

/// Discrete steady-state Kalman filter (MATLAB's `dlqe(A, G, C, Qn, Rn)`) for
/// xₖ₊₁ = A xₖ + B uₖ + G wₖ, yₖ = C xₖ + vₖ. The a-priori covariance P solves the dual DARE
/// A P Aᵀ − P − A P Cᵀ (C P Cᵀ + Rn)⁻¹ C P Aᵀ + G Qn Gᵀ = 0 and M = P Cᵀ (C P Cᵀ + Rn)⁻¹.
///
/// # Errors
/// [`Error::WrongDomain`] for a continuous system, [`Error::Shape`], [`Error::NonFinite`], and
/// every error of [`Dare`].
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
    if sys.is_continuous() {
        return Err(Error::WrongDomain {
            function: "dlqe",
            expected: "discrete",
        });
    }
    noise_input(sys, g, qn, rn)?;
    let at = transpose(sys.a());
    let ct = transpose(sys.c());
    let gqg = mul3(g, qn, g.transpose());
    let sol = Dare::new(at.as_ref(), ct.as_ref(), gqg.as_ref(), rn).solve()?;
    // The dual gain is K = (Rn + C P Cᵀ)⁻¹ C P Aᵀ, i.e. Kᵀ = A M with M = P Cᵀ (C P Cᵀ + Rn)⁻¹.
    let pct = mul(sol.x.as_ref(), ct.as_ref());
    let s = &mul(sys.c(), pct.as_ref()) + &rn.to_owned();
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
