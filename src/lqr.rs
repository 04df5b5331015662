//! Linear-quadratic regulators: continuous (`lqr`), discrete (`dlqr`) and the exact digital design
//! for a continuous plant and cost (`lqrd`).

use crate::cost::QuadraticCost;
use crate::discretize::discretize_cost;
use crate::error::{Error, Result};
use crate::linalg::padded;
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
    sys.require_continuous("lqr")?;
    cost.check_fits(sys.n_states(), sys.n_inputs())?;
    Ok(Care::new(sys.a(), sys.b(), cost.q(), cost.r())
        .cross(cost.n())
        .validated_by_construction()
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
    sys.require_discrete("dlqr")?;
    cost.check_fits(sys.n_states(), sys.n_inputs())?;
    Ok(Dare::new(sys.a(), sys.b(), cost.q(), cost.r())
        .cross(cost.n())
        .validated_by_construction()
        .solve()?
        .into())
}

/// Output-weighted LQR (MATLAB's `lqry(sys, Q, R, N)`): minimises J = ∫₀^∞ yᵀQy + uᵀRu +
/// 2yᵀNu dt (the sum over samples for a discrete system) with y = C x + D u, `cost` holding the
/// weights on the outputs (Q p×p, R m×m, N p×m). With z = [x; u] the integrand is
/// zᵀ[C, D; 0, I]ᵀ[[Q, N], [Nᵀ, R]][C, D; 0, I]z, i.e. the state cost
/// Q_x = CᵀQC, N_x = Cᵀ(QD + N), R_x = R + DᵀQD + DᵀN + NᵀD, which [`lqr`] (continuous) or
/// [`dlqr`] (discrete) then solves — no separate algorithm, the same Riccati solvers and their
/// diagnostics. The joint weight of the state cost is positive semidefinite whenever the
/// output cost's is (it is a congruence of it).
///
/// # Errors
/// [`Error::Shape`] unless the cost is for p outputs and m inputs; [`Error::NotPositiveDefinite`]
/// (argument `"R + DᵀQD + DᵀN + NᵀD"`) when the feedthrough makes the input weight of the state
/// cost singular (y = u with Q = 1, N = −1, R = 1 weighs u not at all); every error of [`Care`]
/// or [`Dare`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::{lqr, lqry, QuadraticCost, StateSpace};
/// // Double integrator measured in position: weighing y = x₁ by 1 is the state weight diag(1, 0).
/// let sys = StateSpace::continuous(mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0], [1.0]].as_ref(),
///     mat![[1.0, 0.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let on_outputs = QuadraticCost::new(mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// let design = lqry(&sys, &on_outputs).unwrap();
/// // K = [1, √2] (the Butterworth pair of poles).
/// assert!((design.k[(0, 0)] - 1.0).abs() < 1e-14 && (design.k[(0, 1)] - 2f64.sqrt()).abs() < 1e-14);
/// ```
pub fn lqry(sys: &StateSpace, cost: &QuadraticCost) -> Result<Lqr> {
    use crate::linalg::{check_shape, combination, mul, symmetric_part, transpose};
    let (p, m) = (sys.n_outputs(), sys.n_inputs());
    check_shape("cost.q", cost.q(), p, p, "outputs × outputs of the system")?;
    check_shape("cost.r", cost.r(), m, m, "inputs × inputs of the system")?;
    let (c, d) = (sys.c(), sys.d());
    let qd = mul(cost.q(), d);
    let q_x = symmetric_part(mul(transpose(c).as_ref(), mul(cost.q(), c).as_ref()).as_ref());
    let n_x = mul(transpose(c).as_ref(), (&qd + cost.n()).as_ref());
    let dt_n = mul(transpose(d).as_ref(), cost.n());
    let r_x = symmetric_part(
        combination(&[
            (1.0, cost.r()),
            (1.0, mul(transpose(d).as_ref(), qd.as_ref()).as_ref()),
            (1.0, dt_n.as_ref()),
            (1.0, transpose(dt_n.as_ref()).as_ref()),
        ])
        .as_ref(),
    );
    crate::cost::check_positive_definite("R + DᵀQD + DᵀN + NᵀD", r_x.as_ref())?;
    let solution = if sys.is_continuous() {
        Care::new(sys.a(), sys.b(), q_x.as_ref(), r_x.as_ref())
            .cross(n_x.as_ref())
            .solve()?
    } else {
        Dare::new(sys.a(), sys.b(), q_x.as_ref(), r_x.as_ref())
            .cross(n_x.as_ref())
            .solve()?
    };
    Ok(solution.into())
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
/// # Accuracy as Ts → 0
/// The sampled data limit what any solver can return: Ad = e^{ATs} is stored to ε absolute, so
/// I − Ad, which carries the dynamics, has relative error ~ε/(Ts‖A‖), and the gain inherits
/// about ε/(Ts|λ|) for the slowest closed-loop pole λ. For ẋ = −x + u, Q = R = 1 the gain's
/// error against the exact sampled problem (80-digit reference) is 2·10⁻¹³ at Ts = 10⁻⁴,
/// 4·10⁻⁹ at 10⁻⁸, 1.6·10⁻⁵ at 10⁻¹² and 5.7·10⁻⁴ at 10⁻¹⁴ — within that limit, which the
/// tests assert. The discrete closed loop Ad − BdK stays accurate to ε (a gain error of δ moves
/// it by Ts·δ); for a controller meant to approximate the continuous design at such sample
/// times, [`lqr`] is the accurate route.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete plant; [`Error::InvalidParameter`] for `ts` not finite
/// and > 0, one at which the plant overflows, or one at which the sampled data no longer
/// determine the controller: an unstable plant that grows by decades within one sample gives
/// weights Qd, Nd, Rd so nearly proportional that their rounding moves the closed loop
/// Ad − BdK by more than √ε (first-order estimate; see `SampledDataRounding` in the source) —
/// Table 1's printed truck-seat actuator (+3.27·10⁴ rad/s) from Ts ≈ 0.35 ms, where ε-sized
/// perturbations of the sampled data move the closed loop by 1.6·10⁻⁷ relative (2.3·10⁻³ at
/// 0.5 ms); [`Error::InvalidParameter`] also for a `ts` so short that the sampled closed-loop
/// poles e^{λ·ts} cannot be told from the unit circle (the DARE refuses them at the boundary
/// while the continuous CARE solves the problem, e.g. ts = 10⁻³⁰⁰); [`Error::Shape`];
/// every other error of [`Dare::solve`] (reported as the sample-time error when the data have
/// lost half their digits).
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
    sys.require_continuous("lqrd")?;
    let d = discretize_cost(sys, cost, ts)?;
    let rounding = SampledDataRounding::of(&d)?;
    let sol = Dare::new(d.ad.as_ref(), d.bd.as_ref(), d.qd.as_ref(), d.rd.as_ref())
        .cross(d.nd.as_ref())
        .solve()
        // A DARE refused on data that lost half their digits was refused for that reason; one
        // refused at the unit circle, for a problem the continuous CARE solves, because the
        // sample is too short for its poles e^{λ·ts} to be told from the circle.
        .map_err(|e| {
            if rounding.lost_half() {
                rounding.refusal(ts)
            } else if refused_at_the_circle(&e) && too_short_for_the_closed_loop(sys, cost, ts) {
                Error::InvalidParameter {
                    name: "ts",
                    value: ts,
                    requirement: "must be long enough for the sampled closed-loop poles e^{λ·ts} \
                        to be resolved from the unit circle in double precision (the continuous \
                        problem is solvable: `lqr`, or a longer ts)",
                }
            } else {
                e
            }
        })?;
    rounding.check_closed_loop(&d, &sol, ts)?;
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

/// Whether a DARE error is a refusal of eigenvalues at the unit circle (on it within rounding,
/// or a computed closed loop that is not inside it).
fn refused_at_the_circle(e: &Error) -> bool {
    matches!(
        e,
        Error::EigenvalueOnBoundary { .. } | Error::NoStabilizingSolution { .. }
    )
}

/// Whether `ts` is too short for the sampled closed loop to be resolved: the continuous
/// problem is solvable and its slowest closed-loop mode, decaying at rate σ, is sampled at
/// e^{−σ·ts}, within [`SAMPLED_DATA_TOLERANCE`] (√ε) of the unit circle. (A DARE refused at
/// longer sample times, e.g. for a mode that sampling makes unreachable, keeps its own error.)
/// Called only after a refusal: it solves the CARE.
fn too_short_for_the_closed_loop(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> bool {
    lqr(sys, cost).is_ok_and(|continuous| {
        let slowest = continuous
            .poles
            .iter()
            .map(|p| p.re.abs())
            .fold(f64::INFINITY, f64::min);
        slowest * ts <= SAMPLED_DATA_TOLERANCE
    })
}

/// First-order error of the closed loop Ad − BdK, from the rounding of the sampled data, above
/// which `lqrd` refuses the sample time: √ε·max(1, ‖Ad − BdK‖_F) (half the digits of a
/// discrete closed loop, whose poles are O(1)).
const SAMPLED_DATA_TOLERANCE: f64 = 1.4901161193847656e-8;
/// Relative rounding of the reduced data below which the error estimate is skipped (it needs a
/// Stein solve): 10⁻¹², at most four digits lost.
const CANCELLATION_WORTH_CHECKING: f64 = 1e-12;

/// The rounding of the reduced data the DARE of `lqrd` sees, Sd = Qd − NdRd⁻¹Ndᵀ and
/// As = Ad − BdRd⁻¹Ndᵀ (normwise bounds for the cheap tests, entry by entry for the estimate,
/// so that states in mixed units are judged in their own units): what tells a sample time at
/// which the sampled data no longer determine the controller (see
/// [`SampledDataRounding::check_closed_loop`]).
struct SampledDataRounding {
    /// Rd⁻¹Ndᵀ, the cross term's share of the feedback.
    r_inv_nt: Mat<f64>,
    /// ε(‖Qd‖ + ‖Nd‖‖Rd⁻¹Ndᵀ‖) and ε(‖Ad‖ + ‖Bd‖‖Rd⁻¹Ndᵀ‖) (Frobenius norms): bounds on the
    /// norms of the entrywise roundings, for the cheap tests.
    bound_s: f64,
    bound_a: f64,
    /// ‖Sd‖_F and ‖As‖_F.
    reduced_s: f64,
    reduced_a: f64,
    /// ‖Ad‖_F, the plant's growth within one sample.
    growth: f64,
}

impl SampledDataRounding {
    fn of(d: &crate::discretize::DiscreteCost) -> Result<Self> {
        use crate::linalg::{combination, lu_checked, mul, norm_fro, transpose};
        let r_inv_nt = lu_checked("rd", d.rd.as_ref())?.solve(transpose(d.nd.as_ref()).as_ref());
        let nrn = mul(d.nd.as_ref(), r_inv_nt.as_ref());
        let brn = mul(d.bd.as_ref(), r_inv_nt.as_ref());
        let reduced_s = combination(&[(1.0, d.qd.as_ref()), (-1.0, nrn.as_ref())]);
        let reduced_a = combination(&[(1.0, d.ad.as_ref()), (-1.0, brn.as_ref())]);
        let cross = norm_fro(r_inv_nt.as_ref());
        let growth = norm_fro(d.ad.as_ref());
        Ok(Self {
            bound_s: f64::EPSILON * (norm_fro(d.qd.as_ref()) + norm_fro(d.nd.as_ref()) * cross),
            bound_a: f64::EPSILON * (growth + norm_fro(d.bd.as_ref()) * cross),
            reduced_s: norm_fro(reduced_s.as_ref()),
            reduced_a: norm_fro(reduced_a.as_ref()),
            growth,
            r_inv_nt,
        })
    }

    /// ε(|M| + |L||Rd⁻¹Ndᵀ|) entry by entry: the rounding of M − L·Rd⁻¹Ndᵀ in its own units.
    fn rounding(&self, m: &Mat<f64>, l: &Mat<f64>) -> Mat<f64> {
        use crate::linalg::absolute;
        let product = crate::linalg::mul(
            absolute(l.as_ref()).as_ref(),
            absolute(self.r_inv_nt.as_ref()).as_ref(),
        );
        padded::from_fn(m.nrows(), m.ncols(), |i, j| {
            f64::EPSILON * (m[(i, j)].abs() + product[(i, j)])
        })
    }

    /// Whether either reduced term's relative rounding (bound) exceeds `fraction`.
    fn exceeds(&self, fraction: f64) -> bool {
        !(self.bound_s <= fraction * self.reduced_s && self.bound_a <= fraction * self.reduced_a)
    }

    /// Whether a reduced term lost more than half its digits (relative rounding above √ε).
    fn lost_half(&self) -> bool {
        self.exceeds(SAMPLED_DATA_TOLERANCE)
    }

    /// The error for a sample time whose sampled data do not determine the controller; it names
    /// the plant's growth within one sample as the cause when ‖Ad‖ exceeds ε^(−1/4) ≈ 8·10³
    /// (the weights grow like ‖Ad‖², so their cancellation then costs half the digits).
    fn refusal(&self, ts: f64) -> Error {
        let requirement = if self.growth >= f64::EPSILON.powf(-0.25) {
            "must not be so long that the plant grows by many decades within one sample: the \
             sampled weights Qd, Nd, Rd then cancel below their rounding and no longer determine \
             the controller"
        } else {
            "gives sampled weights Qd, Nd, Rd that cancel below their rounding and no longer \
             determine the controller"
        };
        Error::InvalidParameter {
            name: "ts",
            value: ts,
            requirement,
        }
    }

    /// Refuses the sample time when the rounding of the sampled data moves the closed loop by
    /// more than [`SAMPLED_DATA_TOLERANCE`].
    ///
    /// When the plant grows by many decades within one sample, Qd, Nd, Rd are all ~e^{2λTs} and
    /// nearly proportional (one growing direction dominates the cost, and the optimal input
    /// nearly cancels it), so Sd is a difference of nearly equal numbers that their rounding
    /// swamps: for ẋ = x + u, Q = R = 1 at Ts = 20 s, Sd/Qd = 3·10⁻¹⁶, the DARE of the rounded
    /// data is solved exactly by X = 0 with the closed-loop pole at −1.0, while the exact
    /// sampled problem (80-digit iteration) has X = 38.49 and the pole at −0.0128.
    ///
    /// The data's rounding is taken as the representative perturbation E_S of Sd and E_A of As
    /// (the entrywise bounds above). Its first-order effect on X is Δ with
    /// A_clᵀΔA_cl − Δ + E_S + A_clᵀXE_A + E_AᵀXA_cl = 0; the gain K = G⁻¹(BdᵀXAd + Ndᵀ),
    /// G = Rd + BdᵀXBd, then moves by G⁻¹BdᵀΔA_cl, and the closed loop by Bd times that plus the
    /// rounding ε(|Ad| + |Bd||K|) of Ad − BdK itself (which alone exposes Ts = 200 s above, where
    /// the rounded data give A_cl = 0 and X = 0). Only the closed loop is judged: a cost whose
    /// reduced weight vanishes (Q = NR⁻¹Nᵀ, e.g. (x₁ + x₂ + u)²) has X ~ Ts², whose relative
    /// accuracy is poor at small Ts, while the gain and the closed loop are accurate. Skipped when
    /// neither reduced term lost more than four digits (the common case: no Stein solve).
    fn check_closed_loop(
        &self,
        d: &crate::discretize::DiscreteCost,
        sol: &RiccatiSolution,
        ts: f64,
    ) -> Result<()> {
        use crate::linalg::{
            absolute, combination, lu_checked, mul, mul3, norm_fro, symmetric_part, transpose,
        };
        if !self.exceeds(CANCELLATION_WORTH_CHECKING) {
            return Ok(());
        }
        let bk = mul(d.bd.as_ref(), sol.k.as_ref());
        let acl = combination(&[(1.0, d.ad.as_ref()), (-1.0, bk.as_ref())]);
        let n = acl.nrows();
        let (rounding_s, rounding_a) = (self.rounding(&d.qd, &d.nd), self.rounding(&d.ad, &d.bd));
        let acl_t_x_ea = mul3(acl.transpose(), sol.x.as_ref(), rounding_a.as_ref());
        let e = padded::from_fn(n, n, |i, j| {
            0.5 * (rounding_s[(i, j)] + rounding_s[(j, i)])
                + acl_t_x_ea[(i, j)]
                + acl_t_x_ea[(j, i)]
        });
        let Ok(delta_x) =
            crate::lyapunov::dlyap_unverified(transpose(acl.as_ref()).as_ref(), e.as_ref())
        else {
            return Err(self.refusal(ts));
        };
        let g = &d.rd + mul3(d.bd.transpose(), sol.x.as_ref(), d.bd.as_ref());
        let Ok(g_lu) = lu_checked("Rd + BdᵀXBd", symmetric_part(g.as_ref()).as_ref()) else {
            return Err(self.refusal(ts));
        };
        let delta_k = g_lu.solve(mul3(d.bd.transpose(), delta_x.as_ref(), acl.as_ref()).as_ref());
        let abs_bk = mul(
            absolute(d.bd.as_ref()).as_ref(),
            absolute(sol.k.as_ref()).as_ref(),
        );
        let own_rounding = padded::from_fn(n, n, |i, j| {
            f64::EPSILON * (d.ad[(i, j)].abs() + abs_bk[(i, j)])
        });
        let delta_acl = norm_fro(mul(d.bd.as_ref(), delta_k.as_ref()).as_ref())
            + norm_fro(own_rounding.as_ref());
        if delta_acl <= SAMPLED_DATA_TOLERANCE * norm_fro(acl.as_ref()).max(1.0) {
            Ok(())
        } else {
            Err(self.refusal(ts))
        }
    }
}
