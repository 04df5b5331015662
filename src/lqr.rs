//! Linear-quadratic regulators: continuous (`lqr`), discrete (`dlqr`) and the exact digital design
//! for a continuous plant and cost (`lqrd`).

use crate::cost::QuadraticCost;
use crate::discretize::discretize_cost;
use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::riccati::{Care, Dare, RiccatiSolution};
use faer::Mat;
use num_complex::Complex64;

/// An optimal state-feedback design u = −K x.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// The gain K (m×n).
    pub k: Mat<f64>,
    /// The Riccati solution X (the optimal cost is x₀ᵀ X x₀).
    pub x: Mat<f64>,
    /// Closed-loop poles, eigenvalues of A − B K.
    pub poles: Vec<Complex64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    /// Reciprocal condition of the Riccati basis U₁₁.
    pub rcond: f64,
}

impl From<RiccatiSolution> for Lqr {
    fn from(s: RiccatiSolution) -> Self {
        Self {
            k: s.k,
            x: s.x,
            poles: s.poles,
            residual: s.residual,
            rcond: s.rcond,
        }
    }
}

/// Continuous LQR: minimises J = ∫₀^∞ xᵀQx + uᵀRu + 2xᵀNu dt for ẋ = A x + B u
/// (MATLAB's `lqr(sys, Q, R, N)`), via the CARE AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0,
/// K = R⁻¹(BᵀX + Nᵀ). See [`Care`] for the algorithm and the conditions.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system (use [`dlqr`] or [`lqrd`]); [`Error::Shape`] if
/// the cost does not fit the system; every error of [`Care::solve`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{lqr, QuadraticCost, StateSpace};
/// // Double integrator, Q = I, R = 1: K = [1, √3].
/// let sys = StateSpace::continuous(mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0], [1.0]].as_ref(),
///     mat![[1.0, 0.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let cost = QuadraticCost::new(mat![[1.0, 0.0], [0.0, 1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let design = lqr(&sys, &cost).unwrap();
/// assert!((design.k[(0, 0)] - 1.0).abs() < 1e-14 && (design.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-14);
/// ```
pub fn lqr(sys: &StateSpace, cost: &QuadraticCost) -> Result<Lqr> {
    if !sys.is_continuous() {
        return Err(Error::WrongDomain {
            function: "lqr",
            expected: "continuous",
        });
    }
    cost.check_fits(sys.n_states(), sys.n_inputs())?;
    Ok(Care::new(sys.a(), sys.b(), cost.q(), cost.r())
        .cross(cost.n())
        .solve()?
        .into())
}

/// Discrete LQR: minimises Σₖ xₖᵀQxₖ + uₖᵀRuₖ + 2xₖᵀNuₖ for xₖ₊₁ = A xₖ + B uₖ (MATLAB's
/// `dlqr(A, B, Q, R, N)`), via the DARE, K = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ). See [`Dare`].
///
/// # Errors
/// [`Error::WrongDomain`] for a continuous system; [`Error::Shape`]; every error of [`Dare::solve`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{dlqr, QuadraticCost, StateSpace};
/// let sys = StateSpace::discrete(mat![[2.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref(), 0.1).unwrap();
/// let cost = QuadraticCost::new(mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let d = dlqr(&sys, &cost).unwrap();
/// let x = 2.0 + 5f64.sqrt();
/// assert!((d.k[(0, 0)] - 2.0 * x / (1.0 + x)).abs() < 1e-14);
/// ```
pub fn dlqr(sys: &StateSpace, cost: &QuadraticCost) -> Result<Lqr> {
    if sys.is_continuous() {
        return Err(Error::WrongDomain {
            function: "dlqr",
            expected: "discrete",
        });
    }
    cost.check_fits(sys.n_states(), sys.n_inputs())?;
    Ok(Dare::new(sys.a(), sys.b(), cost.q(), cost.r())
        .cross(cost.n())
        .solve()?
        .into())
}

/// A digital (sample-and-hold) controller for a continuous plant, optimal for the continuous cost.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalLqr {
    /// The gain K (uₖ = −K xₖ, held over each sample).
    pub k: Mat<f64>,
    /// The DARE solution X.
    pub x: Mat<f64>,
    /// Closed-loop poles of Ad − Bd K (discrete, |z| < 1).
    pub poles: Vec<Complex64>,
    /// Ad = e^{A Ts}.
    pub ad: Mat<f64>,
    /// Bd = ∫₀^Ts e^{At} dt B.
    pub bd: Mat<f64>,
    /// Discretised state weight.
    pub qd: Mat<f64>,
    /// Discretised input weight.
    pub rd: Mat<f64>,
    /// Discretised cross weight.
    pub nd: Mat<f64>,
    /// Sample time.
    pub ts: f64,
    /// Relative residual of the DARE.
    pub residual: f64,
    /// Reciprocal condition of the Riccati basis U₁₁.
    pub rcond: f64,
}

/// Exact digital LQ design (MATLAB's `lqrd(A, B, Q, R, N, Ts)`): the zero-order-hold controller
/// uₖ = −K xₖ that minimises the *continuous* cost ∫₀^∞ xᵀQx + uᵀRu + 2xᵀNu dt of the
/// continuous plant. The cost is discretised exactly ([`discretize_cost`]: [Qd Nd; Ndᵀ Rd]),
/// the plant by ZOH, then the DARE with the cross term Nd is solved ([`Dare`]).
///
/// Unlike MATLAB's Van Loan implementation, the cost integrals stay accurate on stiff plants (see
/// [`discretize_cost`]); unlike ControlSystems.jl's approximation Rd = R·Ts, nothing is dropped.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete plant; [`Error::InvalidParameter`] for `ts` not finite
/// and > 0 or one at which the plant overflows; [`Error::Shape`]; every error of [`Dare::solve`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{lqr, lqrd, QuadraticCost, StateSpace};
/// let sys = StateSpace::continuous(mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0], [1.0]].as_ref(),
///     mat![[1.0, 0.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let cost = QuadraticCost::new(mat![[1.0, 0.0], [0.0, 1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let digital = lqrd(&sys, &cost, 1e-4).unwrap();
/// let continuous = lqr(&sys, &cost).unwrap();
/// // As Ts → 0 the digital gain tends to the continuous one.
/// assert!((&digital.k - &continuous.k).norm_max() < 1e-3);
/// ```
pub fn lqrd(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> Result<DigitalLqr> {
    if !sys.is_continuous() {
        return Err(Error::WrongDomain {
            function: "lqrd",
            expected: "continuous",
        });
    }
    let d = discretize_cost(sys, cost, ts)?;
    let sol = Dare::new(d.ad.as_ref(), d.bd.as_ref(), d.qd.as_ref(), d.rd.as_ref())
        .cross(d.nd.as_ref())
        .solve()?;
    Ok(DigitalLqr {
        k: sol.k,
        x: sol.x,
        poles: sol.poles,
        ad: d.ad,
        bd: d.bd,
        qd: d.qd,
        rd: d.rd,
        nd: d.nd,
        ts,
        residual: sol.residual,
        rcond: sol.rcond,
    })
}
