//! Algebraic Riccati equations: the continuous (CARE) and discrete (DARE) ones, in their general
//! forms with a cross term S and a nonsingular descriptor E.
//!
//! * CARE: Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0, K = R⁻¹(Bᵀ X E + Sᵀ).
//! * DARE: Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0,
//!   K = (R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ).
//!
//! Both return the *stabilising* solution (closed loop A − B K stable, in the E-pencil sense) or
//! an error that says why there is none. The algorithms are described in `docs/algorithms.md`:
//! a Schur-vector method on the Hamiltonian matrix (CARE, Laub 1979) or on the Cayley transform of
//! the symplectic pencil (DARE), with norm scaling, followed by Newton refinement (Kleinman 1968,
//! Hewer 1971) whenever the residual is above working accuracy; a CARE whose R is
//! ill-conditioned (rcond < 10⁻²) is solved through the extended pencil with an ordered real
//! QZ instead (Van Dooren 1981, Arnold & Laub 1984), which never forms R⁻¹. A CARE with at most
//! 8 states (E = I, R well conditioned) is tried first on a fast path on the stack: the matrix
//! sign function (CARE) or structure-preserving doubling (DARE), then Newton steps with
//! residuals in twofold arithmetic, verified before it is returned (`small.rs`,
//! `small_dare.rs`).

mod balance;
mod care;
mod care_doubling;
mod dare;
mod doubling;
mod extended;
#[cfg(test)]
mod fast_path_checks;
mod problem;
mod small;
mod small_dare;

pub use care::Care;
pub use dare::Dare;

use crate::error::Result;
use faer::{Mat, MatRef};
use num_complex::Complex64;
use std::marker::PhantomData;

/// Marker of the continuous-time equation (see [`Care`]).
#[derive(Debug, Clone, Copy)]
pub enum Continuous {}

/// Marker of the discrete-time equation (see [`Dare`]).
#[derive(Debug, Clone, Copy)]
pub enum Discrete {}

/// The data of a Riccati equation, built up before solving: [`Care`] and [`Dare`] are this
/// builder for the continuous and the discrete equation.
#[derive(Debug, Clone, Copy)]
pub struct Riccati<'a, Equation> {
    a: MatRef<'a, f64>,
    b: MatRef<'a, f64>,
    q: MatRef<'a, f64>,
    r: MatRef<'a, f64>,
    s: Option<MatRef<'a, f64>>,
    e: Option<MatRef<'a, f64>>,
    max_residual: f64,
    /// Set by [`Riccati::validated_by_construction`]: the checks of
    /// [`problem::Problem::validate`] and R's definiteness hold by the types the data came from.
    validated: bool,
    /// The choice of σ in X = σY for the problems it builds (the weights' first, the
    /// solution size's in the second attempt of [`Riccati::fast_then_validated`]).
    norm_scaling: problem::NormScaling,
    equation: PhantomData<Equation>,
}

/// The relative residual above which a solution is refused by default with
/// [`Error::AccuracyNotMet`](crate::Error::AccuracyNotMet): √ε ≈ 1.5·10⁻⁸ (the line MATLAB's
/// `care` draws for "solution may be inaccurate"). Every solvable CAREX/DAREX example is solved
/// to ≤ 2.1·10⁻¹⁴; beyond this bound lie equations too ill-conditioned for double precision —
/// e.g. random 28-state single-input plants with ‖X‖ ~ 10¹⁴ and rcond(U₁₁) ~ 10⁻¹⁴, whose
/// solutions from this crate and from scipy alike have forward errors of 10⁻⁵…10⁻³.
pub const DEFAULT_MAX_RESIDUAL: f64 = 1.4901161193847656e-8;

impl<'a, Equation> Riccati<'a, Equation> {
    /// The equation with data (A, B, Q, R), without cross term (S = 0) or descriptor (E = I).
    pub fn new(
        a: MatRef<'a, f64>,
        b: MatRef<'a, f64>,
        q: MatRef<'a, f64>,
        r: MatRef<'a, f64>,
    ) -> Self {
        Self {
            a,
            b,
            q,
            r,
            s: None,
            e: None,
            max_residual: DEFAULT_MAX_RESIDUAL,
            validated: false,
            norm_scaling: problem::NormScaling::Weights,
            equation: PhantomData,
        }
    }
    /// Adds the cross term S (n×m).
    pub fn cross(mut self, s: MatRef<'a, f64>) -> Self {
        self.s = Some(s);
        self
    }
    /// Adds the descriptor E (n×n, nonsingular).
    pub fn descriptor(mut self, e: MatRef<'a, f64>) -> Self {
        self.e = Some(e);
        self
    }
    /// Accepts a solution whose relative residual ([`RiccatiSolution::residual`]) is at most
    /// `tolerance` instead of [`DEFAULT_MAX_RESIDUAL`]; `f64::INFINITY` accepts any verified
    /// stabilising solution (the closed loop is checked regardless). A larger residual gives
    /// [`Error::AccuracyNotMet`](crate::Error::AccuracyNotMet) with the residual achieved.
    pub fn max_residual(mut self, tolerance: f64) -> Self {
        self.max_residual = tolerance;
        self
    }
    /// Marks data that a [`StateSpace`](crate::StateSpace) and a
    /// [`QuadraticCost`](crate::QuadraticCost) fitted to it (`QuadraticCost::check_fits`) have
    /// validated already — consistent shapes, finite entries, Q and R exactly symmetric (the
    /// cost's symmetrised copies), R positive definite (`check_positive_definite`, the fast
    /// paths' own test) — so that the small-plant fast paths do not repeat those tests: for
    /// the truck seat's `lqr` they were 1.7 % of its time. Results are the same bit for bit;
    /// the validating path, should the fast path decline, checks everything as before. Debug
    /// builds assert the invariants.
    pub(crate) fn validated_by_construction(mut self) -> Self {
        self.validated = true;
        self
    }
    /// Whether R passes the fast paths' definiteness test: by construction
    /// ([`Riccati::validated_by_construction`]) or by the test itself.
    fn r_positive_definite(&self) -> bool {
        let tested = || crate::cost::check_positive_definite("r", self.r).is_ok();
        if self.validated {
            debug_assert!(tested(), "r validated by construction");
            true
        } else {
            tested()
        }
    }
    /// `Err(AccuracyNotMet)` for a solution above the accepted residual.
    fn accurate_enough(
        &self,
        solver: &'static str,
        sol: RiccatiSolution,
    ) -> Result<RiccatiSolution> {
        if sol.residual <= self.max_residual {
            Ok(sol)
        } else {
            Err(crate::Error::AccuracyNotMet {
                solver,
                residual: sol.residual,
                tolerance: self.max_residual,
            })
        }
    }
    /// The caller's data as views for the small-plant fast paths, before any copy: `Some`
    /// when they are within the fast paths' reach, have no descriptor, pass
    /// [`problem::Problem::validate`] and keep their input units
    /// ([`problem::Problem::keeps_input_units`]) — when the fast path on them gives what it
    /// would give on the validated problem, bit for bit (the copies symmetrise Q and R with
    /// the same arithmetic). Everything else, every error included, is left to the
    /// validating path. For the 6-state truck seat the validated copies (five matrices) and
    /// the symmetrised ones were most of the time spent outside the fast path's kernel.
    fn as_given(&self) -> Option<problem::Views<'a>> {
        let (n, m) = (self.a.nrows(), self.b.ncols());
        let within_reach =
            (1..=small::MAX_ORDER).contains(&n) && (1..=small::MAX_INPUTS).contains(&m);
        if !within_reach || self.e.is_some() {
            return None;
        }
        let validate = || problem::Problem::validate(self.a, self.b, self.q, self.r, self.s, None);
        if self.validated {
            debug_assert!(validate().is_ok(), "data validated by construction");
        } else {
            validate().ok()?;
        }
        problem::Problem::keeps_input_units(self.r).then_some(problem::Views {
            a: self.a,
            b: self.b,
            q: self.q,
            r: self.r,
            s: self.s,
        })
    }
    /// The solution: `fast(views)` on the caller's data when [`Riccati::as_given`] passes them
    /// (its `None`: a test of its own left the data to the validating path), else — or when
    /// the fast path declined — `validated(builder, balancing, balanced, whether the fast path
    /// is still to be tried)` through [`with_balancing_fallback`]; either checked against the
    /// accepted residual. When the validated attempt fails numerically or misses that residual,
    /// it is made once more with σ from the solution's estimated size
    /// ([`problem::NormScaling::SolutionSize`]; the fast paths, which keep the weights' σ, are
    /// not retried) and the better outcome kept — the first error if both fail, so a refusal
    /// keeps its reason.
    fn fast_then_validated(
        &self,
        solver: &'static str,
        fast: impl FnOnce(problem::Views<'a>) -> Option<Option<RiccatiSolution>>,
        validated: impl Fn(&Self, Balancing, &std::cell::Cell<bool>, bool) -> Result<RiccatiSolution>,
    ) -> Result<RiccatiSolution> {
        let attempt = self.as_given().and_then(fast);
        if let Some(Some(sol)) = attempt {
            return self.accurate_enough(solver, sol);
        }
        let fast_path = attempt.is_none();
        let solve = |builder: &Self, fast_path: bool| {
            with_balancing_fallback(|balancing, balanced| {
                validated(builder, balancing, balanced, fast_path)
            })
        };
        let first = solve(self, fast_path);
        match &first {
            Ok(sol) if sol.residual <= self.max_residual => return first,
            Err(e) if !is_numerical_failure(e) => return first,
            _ => {}
        }
        let sized = Self {
            norm_scaling: problem::NormScaling::SolutionSize,
            ..*self
        };
        self.accurate_enough(solver, better_of(first, solve(&sized, false))?)
    }
    /// The validated data.
    fn problem(&self) -> Result<problem::Problem> {
        let mut p = problem::Problem::new(self.a, self.b, self.q, self.r, self.s, self.e)?;
        p.norm_scaling = self.norm_scaling;
        Ok(p)
    }
    /// `solve(p)` on the validated data in the input units that give R a unit diagonal
    /// ([`problem::Problem::in_unit_input_weights`]), with the gain mapped back (K = DK̃).
    fn in_unit_input_weights(
        &self,
        solve: impl FnOnce(&problem::Problem) -> Result<RiccatiSolution>,
    ) -> Result<RiccatiSolution> {
        let (p, units) = self.problem()?.in_unit_input_weights();
        let mut sol = solve(&p)?;
        for (i, &d) in units.iter().enumerate() {
            for j in 0..sol.k.ncols() {
                sol.k[(i, j)] *= d;
            }
        }
        Ok(sol)
    }
}

/// The stabilising solution of a Riccati equation, with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct RiccatiSolution {
    /// The stabilising solution X (symmetric).
    pub x: Mat<f64>,
    /// The optimal gain K (u = −K x).
    pub k: Mat<f64>,
    /// Closed-loop poles: eigenvalues of (A − B K, E).
    pub poles: Vec<Complex64>,
    /// Relative residual ‖Res(X)‖_F / (sum of the Frobenius norms of the equation's terms).
    ///
    /// For a CARE with a descriptor E this residual, and the gain, are formed from the reduced
    /// unknown Y = EᵀXE with Ã = E⁻¹A and B̃ = E⁻¹B (backward-stable solves with E): XE = E⁻ᵀY
    /// makes AᵀXE = ÃᵀY and EᵀXB = YB̃, so it is the same residual, without the products of
    /// the returned X with E, which cancel when X is large against the gain (cheap control on
    /// the truck seat, r = 10⁻¹⁶: through X the gain was 1.7·10⁻⁴ off and the residual
    /// 9.5·10⁻⁵, for an X accurate to 7·10⁻¹³ whose residual is 5·10⁻¹⁷).
    ///
    /// For a CARE solved through the extended pencil (R with rcond < 10⁻²) the equation is
    /// checked in the two-equation form that needs no R⁻¹ — the closed-loop equation
    /// (A − BK)ᵀXE + EᵀX(A − BK) + Q − SK − KᵀSᵀ + KᵀRK = 0 and the gain equation
    /// RK = BᵀXE + Sᵀ — and this is the larger of their normwise backward errors
    /// ‖Res‖_F / (sum of the products of the Frobenius norms of each term's factors). With
    /// ill-conditioned R the Riccati residual itself cannot be evaluated to better than about
    /// ε‖R‖‖K‖²: CAREX 2.2 (κ(R) = 4·10⁸) has forward error 6·10⁻¹⁴ and an exactly evaluated
    /// Riccati residual of 5·10⁻¹¹. (A CARE with well-conditioned R that takes the extended
    /// pencil as a second opinion — see [`Care`] — reports the Riccati residual.)
    ///
    /// On the fast paths for small plants (see [`Care`], [`Dare`]) the residual is evaluated
    /// in twofold arithmetic: the residual of the returned X itself, not of its evaluation in
    /// double, so it can lie below ε (the truck seat's CARE: 2.6·10⁻¹⁷).
    pub residual: f64,
    /// Reciprocal condition number (1-norm estimate) of U₁₁, the upper half of the basis of the
    /// stable subspace, in the symplectically balanced, norm-scaled coordinates the solvers
    /// work in; small values signal a nearly unbounded X. (The Schur vectors' basis; on the
    /// fast paths for n ≤ 8 the exact value for an orthonormal basis of the same balanced
    /// subspace — the two differ by a factor of a few, e.g. 0.25 against 0.16 for the truck
    /// seat's CARE, and are meant as an order of magnitude.)
    pub rcond: f64,
}

/// Solves the continuous algebraic Riccati equation **Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0** for
/// its stabilising solution (MATLAB's `icare(A, B, Q, R)`, scipy's `solve_continuous_are`).
///
/// Conditions: R = Rᵀ > 0, Q = Qᵀ, and a stabilising solution exists — for Q ≥ 0 iff (A, B) is
/// stabilisable and (Q, A) has no unobservable mode on the imaginary axis. See [`Care`] for the
/// cross term and descriptor forms, the algorithm and every error.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::care;
/// // Scalar: 2ax − b²x²/r + q = 0 ⇒ x = r(a + √(a² + b²q/r))/b².
/// let sol = care(mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[3.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// assert!((sol.x[(0, 0)] - 3.0).abs() < 1e-14);
/// assert!((sol.poles[0].re + 2.0).abs() < 1e-14);
/// assert!(sol.residual < 1e-15);
/// ```
pub fn care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<RiccatiSolution> {
    Care::new(a, b, q, r).solve()
}

/// Solves the discrete algebraic Riccati equation
/// **Aᵀ X A − X − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0** for its stabilising solution (MATLAB's
/// `idare(A, B, Q, R)`, scipy's `solve_discrete_are`). A may be singular.
///
/// Conditions: R = Rᵀ (singular allowed) with R + BᵀXB nonsingular at the solution, Q = Qᵀ, (A, B)
/// stabilisable and no symplectic eigenvalue on the unit circle. See [`Dare`] for the general
/// form, the algorithm and every error.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::dare;
/// // Scalar x⁺ = 2x + u, q = r = 1: x = 2 + √5 (from x² − 4x − 1 = 0).
/// let sol = dare(mat![[2.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// assert!((sol.x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-14);
/// assert!(sol.poles[0].norm() < 1.0);
/// ```
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<RiccatiSolution> {
    Dare::new(a, b, q, r).solve()
}

/// Whether the stable basis is computed from the symplectically balanced matrix.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Balancing {
    On,
    Off,
}

/// Relative residual above which a solution computed with symplectic balancing is recomputed
/// without it and the better one kept (also when the balanced attempt fails). Balancing looks at
/// the matrix alone and can be driven by rounding-level entries — the Lyapunov solver's was, on
/// DAREX 1.4 (`lyapunov.rs`); Newton refinement normally repairs that, and this is the net for
/// when it cannot. Well-solved problems never pay for it.
const RETRY_UNBALANCED_ABOVE: f64 = 1e-10;

/// Runs `solve(Balancing::On)` — which also reports whether balancing changed anything — and,
/// if it did and the outcome is an error or a residual above [`RETRY_UNBALANCED_ABOVE`],
/// `solve(Balancing::Off)`, returning the better of the two (the first error if both fail).
fn with_balancing_fallback(
    solve: impl Fn(Balancing, &std::cell::Cell<bool>) -> Result<RiccatiSolution>,
) -> Result<RiccatiSolution> {
    let balanced = std::cell::Cell::new(false);
    let first = solve(Balancing::On, &balanced);
    let acceptable = matches!(&first, Ok(s) if s.residual <= RETRY_UNBALANCED_ABOVE);
    if acceptable || !balanced.get() {
        return first;
    }
    better_of(first, solve(Balancing::Off, &std::cell::Cell::new(false)))
}

/// Whether `e` is a failure of the numerical method on valid data (the equation, or its
/// solution with the chosen scaling, refused), as opposed to invalid input, which no second
/// attempt changes.
fn is_numerical_failure(e: &crate::Error) -> bool {
    use crate::Error::*;
    !matches!(
        e,
        Shape { .. }
            | NonFinite { .. }
            | InvalidParameter { .. }
            | NotSymmetric { .. }
            | NotPositiveDefinite { .. }
            | NotPositiveSemidefinite { .. }
            | WrongDomain { .. }
            | DomainMismatch { .. }
            | IndexOutOfRange { .. }
    )
}

/// The better of two attempts at the same equation: the smaller residual if both succeeded,
/// else the one that did, else the first error.
fn better_of(
    first: Result<RiccatiSolution>,
    second: Result<RiccatiSolution>,
) -> Result<RiccatiSolution> {
    match (first, second) {
        (Ok(a), Ok(b)) => Ok(if b.residual < a.residual { b } else { a }),
        (Err(_), Ok(b)) => Ok(b),
        (first, Err(_)) => first,
    }
}

/// Relative residual above which the Schur solution is refined by Newton's method.
const REFINE_ABOVE: f64 = 10.0 * f64::EPSILON;
/// Relative distance from the stability boundary below which an eigenvalue of the Hamiltonian
/// or symplectic spectrum counts as on it: √ε (the perturbation a 2×2 Jordan block suffers).
const BOUNDARY_TOLERANCE: f64 = 1.4901161193847656e-8;
/// Relative margin of the final closed-loop stability check, 10·n·ε (times the balanced
/// ‖D⁻¹(A − BK)D‖₁ for the CARE): rounding level, since near-axis eigenvalues have already been judged by their condition
/// number (CAREX 2.8's genuine closed-loop poles at −5·10⁻¹³ ± i must pass).
fn verification_margin(n: usize) -> f64 {
    10.0 * (n.max(1) as f64) * f64::EPSILON
}
/// Below this relative residual Newton's method is in its quadratic regime, so an accepted step
/// that does not at least halve the residual ([`STAGNATION_RATIO`]) has reached the rounding floor
/// of the residual's own evaluation, and refinement stops. Random CAREs at n ≥ 20 have floors of
/// 10⁻¹³…10⁻¹⁰ (‖X‖²‖G‖ ≫ ‖XGX‖; docs/performance.md), where steps otherwise kept shaving 15 %
/// off for two more Lyapunov solves (n = 20: 4 steps instead of 2, 542 µs instead of ~360 µs).
const STAGNATION_BELOW: f64 = 1e-10;
/// See [`STAGNATION_BELOW`].
const STAGNATION_RATIO: f64 = 0.5;
/// Newton refinement steps at most (each costs one Lyapunov/Stein solve).
const MAX_NEWTON_STEPS: usize = 12;

/// One residual evaluation of the refinement: at `y`, the gain K(Y) and the relative residual
/// (kept so that the final gain and residual need not be formed again).
struct Evaluation {
    y: Mat<f64>,
    k: Mat<f64>,
    rel: f64,
}

/// A Newton correction: Δ from (Y, Res(Y)).
type Correction<'c> = &'c dyn Fn(&Mat<f64>, &Mat<f64>) -> Result<Mat<f64>>;

/// A residual evaluation for [`refine`]: (Res(Y), its relative size, the relative size below
/// which the evaluation itself cannot resolve it). The last is ε times the first-order bound on
/// the rounding of each term as it is formed (e.g. 2‖(|B̃|ᵀ|Y|)ᵀ|R⁻¹||W|‖ + ‖|W|ᵀ|R⁻¹||W|‖
/// for WᵀR⁻¹W, W = B̃ᵀY) over the sum of the terms' norms (Higham, *Accuracy and Stability of
/// Numerical Algorithms*, 2nd ed., §3.5); Newton steps below it are driven by rounding.
/// Only the first evaluation's floor is used, and only when refinement is due, so the floor
/// (three extra products) is computed only when asked for ([`FloorWanted::Above`]) and the
/// relative residual exceeds the refinement's target; otherwise it is reported as 0.
type Evaluated = (Mat<f64>, f64, f64);

/// Whether a residual evaluation for [`refine`] should compute the rounding floor: for a
/// relative residual above the given target (the one refinement aims at), or not at all.
#[derive(Clone, Copy, PartialEq)]
enum FloorWanted {
    Above(f64),
    No,
}

impl FloorWanted {
    /// True when the floor is needed for a residual of relative size `rel`.
    fn at(self, rel: f64) -> bool {
        matches!(self, FloorWanted::Above(target) if rel > target)
    }
}

/// The rounding floor of an [`Evaluated`] residual: ε·Σ`absolute_terms` / Σ`term_norms`.
fn rounding_floor(absolute_terms: &[f64], term_norms: &[f64]) -> f64 {
    let scale: f64 = term_norms.iter().sum();
    if scale > 0.0 {
        f64::EPSILON * absolute_terms.iter().sum::<f64>() / scale
    } else {
        0.0
    }
}

/// Newton refinement shared by both equations: `residual(Y)` returns an [`Evaluated`] and
/// `correction(Y, Res)` the Newton step Δ. Steps are taken while the relative residual is above
/// `target` ([`REFINE_ABOVE`] after a backward-stable Schur solution) and above the rounding
/// floor of the first evaluation (the Schur solution is
/// backward stable; below the floor a step lowers the computed residual by moving Y along
/// rounding noise — on random CAREs with ‖X‖ ~ 10⁹ such steps took the forward error from
/// 7·10⁻⁹ to 1.5·10⁻⁵ while the residual fell from 3.8·10⁻⁹ to 2.6·10⁻⁹), each step lowers it
/// and the last one did not stagnate
/// ([`STAGNATION_BELOW`]); a failed correction (e.g. a singular Lyapunov
/// equation) keeps the best iterate so far. `cheap_first`, if given, is tried as the first step
/// (a step that reuses the factorisations of the Schur solution); when it does not lower the
/// residual, the full `correction` is taken from the same iterate instead.
fn refine(
    mut y: Mat<f64>,
    target: f64,
    residual: impl Fn(&Mat<f64>, FloorWanted) -> Result<Evaluated>,
    correction: Correction<'_>,
    mut cheap_first: Option<Correction<'_>>,
) -> Result<Mat<f64>> {
    let (mut res, mut rel, floor) = residual(&y, FloorWanted::Above(target))?;
    for _ in 0..MAX_NEWTON_STEPS {
        if !(rel > target && rel > floor) {
            break;
        }
        // The step's outcome if it lowers the residual: (Y + Δ, Res, relative residual).
        let lowering = |step: Correction<'_>| {
            let delta = step(&y, &res).ok()?;
            let candidate =
                crate::linalg::symmetric_combination(&[(1.0, y.as_ref()), (1.0, delta.as_ref())]);
            let (cand_res, cand_rel, _) = residual(&candidate, FloorWanted::No).ok()?;
            (cand_rel < rel).then_some((candidate, cand_res, cand_rel))
        };
        let next = cheap_first
            .take()
            .and_then(lowering)
            .or_else(|| lowering(correction));
        let Some((candidate, cand_res, cand_rel)) = next else {
            break;
        };
        let stagnating = cand_rel < STAGNATION_BELOW && cand_rel > STAGNATION_RATIO * rel;
        y = candidate;
        res = cand_res;
        rel = cand_rel;
        if stagnating {
            break;
        }
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::linalg::padded;
    use problem::Problem;
    use std::cell::Cell;

    fn solution(residual: f64) -> Result<RiccatiSolution> {
        Ok(RiccatiSolution {
            x: padded::zeros(1, 1),
            k: padded::zeros(1, 1),
            poles: Vec::new(),
            residual,
            rcond: 1.0,
        })
    }

    fn refused() -> Result<RiccatiSolution> {
        Err(Error::NoStabilizingSolution {
            equation: "care",
            reason: "test".into(),
            unstable_poles: Vec::new(),
        })
    }

    /// `with_balancing_fallback` on scripted outcomes: (balanced result, whether balancing
    /// changed anything, unbalanced result) → (residual returned or None for Err, calls made).
    fn run(
        first: fn() -> Result<RiccatiSolution>,
        changed: bool,
        second: fn() -> Result<RiccatiSolution>,
    ) -> (Option<f64>, usize) {
        let calls = Cell::new(0);
        let out = with_balancing_fallback(|balancing, balanced| {
            calls.set(calls.get() + 1);
            match balancing {
                Balancing::On => {
                    balanced.set(changed);
                    first()
                }
                Balancing::Off => second(),
            }
        });
        (out.ok().map(|s| s.residual), calls.get())
    }

    #[test]
    fn the_fast_paths_on_the_callers_data_give_the_validated_problems_solutions() {
        // Q and R asymmetric within the validation's tolerance (symmetrised as they are
        // copied), with and without a cross term, one and several inputs: `solve` takes the
        // fast path on the caller's views, and returns what the fast path gives on the
        // validated (symmetrised) problem, to the bit.
        let mut state = 0x5eed_u64;
        let mut taken = [0; 2];
        for n in 1..=8 {
            for m in 1..=3 {
                for cross in [false, true] {
                    let p = fast_path_checks::random_problem(n, m, cross, 1.5, &mut state);
                    let skew = |x: &Mat<f64>| {
                        let mut x = x.clone();
                        let (r, c) = (x.nrows() - 1, 0);
                        x[(r, c)] += 10.0 * f64::EPSILON * x.norm_max();
                        x
                    };
                    // R with a unit diagonal, which the solvers keep in its units.
                    let unit = padded::from_fn(m, m, |i, j| {
                        p.r[(i, j)] / (p.r[(i, i)] * p.r[(j, j)]).sqrt()
                    });
                    let (q, r) = (skew(&p.q), skew(&unit));
                    let s = cross.then_some(p.s.as_ref());
                    let given =
                        Problem::new(p.a.as_ref(), p.b.as_ref(), q.as_ref(), r.as_ref(), s, None)
                            .unwrap();
                    let care = |p: &Problem| small::solve(p, DEFAULT_MAX_RESIDUAL);
                    let dare = |p: &Problem| small_dare::solve(p, DEFAULT_MAX_RESIDUAL);
                    let outcomes = [
                        (care(&given), {
                            let c = Care::new(p.a.as_ref(), p.b.as_ref(), q.as_ref(), r.as_ref());
                            s.map_or(c, |s| c.cross(s)).solve()
                        }),
                        (dare(&given), {
                            let d = Dare::new(p.a.as_ref(), p.b.as_ref(), q.as_ref(), r.as_ref());
                            s.map_or(d, |s| d.cross(s)).solve()
                        }),
                    ];
                    assert!(Problem::keeps_input_units(r.as_ref()));
                    for (taken, (validated, solved)) in taken.iter_mut().zip(outcomes) {
                        if let Some(validated) = validated {
                            *taken += 1;
                            assert_eq!(solved.unwrap(), validated, "n = {n}, m = {m}");
                        }
                    }
                }
            }
        }
        assert!(
            taken.iter().all(|&t| t >= 40),
            "fast paths taken: {taken:?}"
        );
    }

    #[test]
    fn balancing_fallback_only_retries_when_balancing_acted_and_failed() {
        // A well-solved balanced problem: one call.
        assert_eq!(
            run(|| solution(1e-16), true, || solution(1e-17)),
            (Some(1e-16), 1)
        );
        // Balancing did nothing: its result stands, good or bad.
        assert_eq!(
            run(|| solution(1e-8), false, || solution(1e-17)),
            (Some(1e-8), 1)
        );
        assert_eq!(run(refused, false, || solution(1e-17)), (None, 1));
        // Balanced and poor: the better of the two.
        assert_eq!(
            run(|| solution(1e-8), true, || solution(1e-15)),
            (Some(1e-15), 2)
        );
        assert_eq!(
            run(|| solution(1e-8), true, || solution(1e-6)),
            (Some(1e-8), 2)
        );
        assert_eq!(run(|| solution(1e-8), true, refused), (Some(1e-8), 2));
        // Balanced and refused: the unbalanced solution if there is one, else the refusal.
        assert_eq!(run(refused, true, || solution(1e-15)), (Some(1e-15), 2));
        assert_eq!(run(refused, true, refused), (None, 2));
    }
}
