//! Discretisation: of a system (`c2d`), of a quadratic cost (`discretize_cost`, the heart of
//! `lqrd`) and of continuous white noise (`sampled_noise`).

use crate::cost::QuadraticCost;
use crate::error::{Error, Result};
use crate::linalg::expm::expm_unchecked;
use crate::linalg::gramian::{exp_gramian, sampled_covariance};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::{self, check_finite, lu_checked, mul};
use crate::lti::{check_sample_time, StateSpace};
use faer::{Mat, MatRef};

/// Discretisation method for [`c2d`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Zero-order hold: the input is held constant over each sample interval (exact for
    /// piecewise-constant inputs).
    Zoh,
    /// First-order hold (triangle hold): the input is interpolated linearly between samples, as
    /// scipy's `cont2discrete(method="foh")` and MATLAB's `c2d(..., 'foh')`.
    Foh,
    /// Bilinear (Tustin) transform s = (2/Ts)(z − 1)/(z + 1), as scipy's `bilinear`.
    Tustin,
}

/// Converts a continuous-time system to discrete time with sample time `ts`.
///
/// * ZOH: Ad = e^{A Ts}, Bd = ∫₀^Ts e^{At} dt B, Cd = C, Dd = D, from one exponential of
///   [[A, B], [0, 0]]·Ts (Van Loan 1978; scaling and squaring, see [`expm`](crate::expm)).
/// * FOH: the exponential of [[A, B, 0], [0, 0, I], [0, 0, 0]]·Ts (Franklin, Powell & Workman,
///   *Digital Control of Dynamic Systems*, §6.3.2), Cd = C, Dd = D + C Γ₂.
/// * Tustin: Ad = (I − ATs/2)⁻¹(I + ATs/2), Bd = (I − ATs/2)⁻¹ B Ts, Cd = C (I − ATs/2)⁻¹,
///   Dd = D + C Bd / 2.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system, [`Error::InvalidParameter`] for `ts` not finite
/// and > 0, [`Error::InvalidParameter`] if e^{A Ts} overflows, [`Error::Singular`] (Tustin) if
/// 2/Ts is an eigenvalue of A.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{c2d, Discretization, StateSpace};
/// // Double integrator: Ad = [[1, T], [0, 1]], Bd = [T²/2, T]ᵀ.
/// let sys = StateSpace::continuous(mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0], [1.0]].as_ref(),
///     mat![[1.0, 0.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let d = c2d(&sys, 0.1, Discretization::Zoh).unwrap();
/// assert!((d.a()[(0, 1)] - 0.1).abs() < 1e-16 && (d.b()[(0, 0)] - 0.005).abs() < 1e-17);
/// assert_eq!(d.ts(), Some(0.1));
/// ```
pub fn c2d(sys: &StateSpace, ts: f64, method: Discretization) -> Result<StateSpace> {
    sys.require_continuous("c2d")?;
    check_sample_time(ts)?;
    let (n, m) = (sys.n_states(), sys.n_inputs());
    match method {
        Discretization::Zoh => {
            let (ad, bd) = zoh(sys.a(), sys.b(), ts)?;
            StateSpace::discrete(ad.as_ref(), bd.as_ref(), sys.c(), sys.d(), ts)
        }
        Discretization::Foh => {
            let dim = n + 2 * m;
            let mut em = padded::zeros(dim, dim);
            for i in 0..n {
                for j in 0..n {
                    em[(i, j)] = sys.a()[(i, j)] * ts;
                }
                for j in 0..m {
                    em[(i, n + j)] = sys.b()[(i, j)] * ts;
                }
            }
            for j in 0..m {
                em[(n + j, n + m + j)] = 1.0;
            }
            let e = expm_checked(em.as_ref(), ts)?;
            let phi = e.submatrix(0, 0, n, n);
            let g1 = e.submatrix(0, n, n, m);
            let g2 = e.submatrix(0, n + m, n, m);
            let bd = &(g1 - g2) + mul(phi, g2);
            let mut dd = sys.d().to_padded();
            linalg::mul_add(&mut dd, sys.c(), g2, 1.0);
            StateSpace::discrete(phi, bd.as_ref(), sys.c(), dd.as_ref(), ts)
        }
        Discretization::Tustin => {
            let alpha = 0.5 * ts;
            let ima = padded::from_fn(
                n,
                n,
                |i, j| if i == j { 1.0 } else { 0.0 } - alpha * sys.a()[(i, j)],
            );
            let ipa = padded::from_fn(
                n,
                n,
                |i, j| if i == j { 1.0 } else { 0.0 } + alpha * sys.a()[(i, j)],
            );
            let lu = lu_checked("tustin: I − A·ts/2", ima.as_ref())?;
            let ad = lu.solve(ipa.as_ref());
            let bts = padded::from_fn(n, m, |i, j| sys.b()[(i, j)] * ts);
            let bd = lu.solve(bts.as_ref());
            let cd = linalg::transpose(
                lu.solve_transpose(linalg::transpose(sys.c()).as_ref())
                    .as_ref(),
            );
            let mut dd = sys.d().to_padded();
            linalg::mul_add(&mut dd, sys.c(), bd.as_ref(), 0.5);
            StateSpace::discrete(ad.as_ref(), bd.as_ref(), cd.as_ref(), dd.as_ref(), ts)
        }
    }
}

fn expm_checked(m: MatRef<'_, f64>, ts: f64) -> Result<Mat<f64>> {
    let e = expm_unchecked(m)?;
    check_finite("expm", e.as_ref()).map_err(|_| Error::InvalidParameter {
        name: "ts",
        value: ts,
        requirement:
            "makes e^{A·ts} overflow (the plant grows beyond the range of f64 within one sample)",
    })?;
    Ok(e)
}

/// [[A, B], [0, 0]]·scale: the generator of the state and a held input, whose exponential holds
/// Ad and Bd and whose Gramian integral holds the discretised cost.
fn hold_generator(a: MatRef<'_, f64>, b: MatRef<'_, f64>, scale: f64) -> Mat<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    padded::from_fn(n + m, n + m, |i, j| {
        if i >= n {
            0.0
        } else if j < n {
            a[(i, j)] * scale
        } else {
            b[(i, j - n)] * scale
        }
    })
}

/// (Ad, Bd) of the zero-order hold, from the exponential of [[A, B], [0, 0]]·Ts.
pub(crate) fn zoh(a: MatRef<'_, f64>, b: MatRef<'_, f64>, ts: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    let (n, m) = (a.nrows(), b.ncols());
    let e = expm_checked(hold_generator(a, b, ts).as_ref(), ts)?;
    Ok((
        e.submatrix(0, 0, n, n).to_padded(),
        e.submatrix(0, n, n, m).to_padded(),
    ))
}

/// The exactly discretised quadratic cost of a sampled (ZOH) control.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteCost {
    /// Qd = ∫₀^Ts Φᵀ Q Φ dt (the other terms below), n×n.
    pub qd: Mat<f64>,
    /// Rd (m×m).
    pub rd: Mat<f64>,
    /// Nd (n×m).
    pub nd: Mat<f64>,
    /// Ad = e^{A Ts}.
    pub ad: Mat<f64>,
    /// Bd = ∫₀^Ts e^{At} dt B.
    pub bd: Mat<f64>,
}

/// The discrete weights that make Σₖ xₖᵀQd xₖ + uₖᵀRd uₖ + 2xₖᵀNd uₖ equal the continuous cost
/// ∫ xᵀQx + uᵀRu + 2xᵀNu dt for a zero-order-hold input u(t) = uₖ on [kTs, (k+1)Ts):
///
/// [Qd Nd; Ndᵀ Rd] = ∫₀^Ts [Φ(t) Γ(t); 0 I]ᵀ [Q N; Nᵀ R] [Φ(t) Γ(t); 0 I] dt,
/// Φ(t) = e^{At}, Γ(t) = ∫₀ᵗ e^{Aτ}dτ B
///
/// (Van Loan 1978; Franklin, Powell & Workman §9.4.4; Åström & Wittenmark §11.1). The result is
/// symmetric and positive semidefinite by construction.
///
/// # Algorithm
/// Not Van Loan's single exponential (MATLAB's `lqrd`), which forms e^{−AᵀTs} and loses every
/// digit on a plant with a fast stable mode: F = [[A, B], [0, 0]] balanced when that lowers
/// ‖F‖₁, the integral over h = Ts/2ᵏ with ‖F‖₁h ≤ 1/2 by its Taylor series, then k doublings
/// I(2h) = I(h) + Φ(h)ᵀI(h)Φ(h) (see `docs/algorithms.md`).
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system, [`Error::Shape`] if the cost does not fit,
/// [`Error::InvalidParameter`] for a bad `ts` or one at which the plant overflows.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{discretize_cost, QuadraticCost, StateSpace};
/// // Integrator ẋ = u with Q = 1, R = 1: Qd = T, Nd = T²/2, Rd = T + T³/3.
/// let sys = StateSpace::continuous(mat![[0.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let cost = QuadraticCost::new(mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let d = discretize_cost(&sys, &cost, 0.5).unwrap();
/// assert!((d.qd[(0, 0)] - 0.5).abs() < 1e-15);
/// assert!((d.nd[(0, 0)] - 0.125).abs() < 1e-15);
/// assert!((d.rd[(0, 0)] - (0.5 + 0.125 / 3.0)).abs() < 1e-15);
/// ```
pub fn discretize_cost(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> Result<DiscreteCost> {
    sys.require_continuous("discretize_cost")?;
    check_sample_time(ts)?;
    let (n, m) = (sys.n_states(), sys.n_inputs());
    cost.check_fits(n, m)?;
    let f = hold_generator(sys.a(), sys.b(), 1.0);
    let w = padded::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => cost.q()[(i, j)],
        (true, false) => cost.n()[(i, j - n)],
        (false, true) => cost.n()[(j, i - n)],
        (false, false) => cost.r()[(i - n, j - n)],
    });
    let g = exp_gramian(f.as_ref(), w.as_ref(), ts)?;
    Ok(DiscreteCost {
        qd: g.integral.submatrix(0, 0, n, n).to_padded(),
        rd: g.integral.submatrix(n, n, m, m).to_padded(),
        nd: g.integral.submatrix(0, n, n, m).to_padded(),
        ad: g.phi.submatrix(0, 0, n, n).to_padded(),
        bd: g.phi.submatrix(0, n, n, m).to_padded(),
    })
}

/// Continuous white noise seen at the sample instants.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledNoise {
    /// Ad = e^{A Ts}.
    pub ad: Mat<f64>,
    /// Covariance of the sampled noise wₖ = ∫ e^{A(Ts−t)} B w(t) dt:
    /// Qd = ∫₀^Ts e^{At} B W Bᵀ e^{Aᵀt} dt.
    pub qd: Mat<f64>,
}

/// For ẋ = A x + B w with continuous white noise w of intensity W (E\[w(t)w(s)ᵀ\] = W δ(t − s)),
/// the exact discrete-time equivalent xₖ₊₁ = Ad xₖ + wₖ with E\[wₖwₖᵀ\] = Qd (see
/// [`SampledNoise`]). Uses the same stiff-safe integral as [`discretize_cost`].
///
/// # Errors
/// [`Error::WrongDomain`], [`Error::Shape`] unless W is m×m, [`Error::NotSymmetric`],
/// [`Error::NotPositiveSemidefinite`], [`Error::InvalidParameter`] for a bad `ts`.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{sampled_noise, StateSpace};
/// // ẋ = −a x + w: Qd = W (1 − e^{−2aT}) / (2a).
/// let sys = StateSpace::continuous(mat![[-2.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let s = sampled_noise(&sys, mat![[3.0]].as_ref(), 0.1).unwrap();
/// let exact = 3.0 * (1.0 - (-0.4f64).exp()) / 4.0;
/// assert!((s.qd[(0, 0)] - exact).abs() < 1e-15);
/// ```
pub fn sampled_noise(sys: &StateSpace, w: MatRef<'_, f64>, ts: f64) -> Result<SampledNoise> {
    sys.require_continuous("sampled_noise")?;
    check_sample_time(ts)?;
    let w = crate::covariance::check_noise_intensity(w, sys.n_inputs())?;
    let v = linalg::mul3(sys.b(), w.as_ref(), sys.b().transpose());
    let g = sampled_covariance(sys.a(), v.as_ref(), ts)?;
    Ok(SampledNoise {
        ad: g.phi,
        qd: g.integral,
    })
}
