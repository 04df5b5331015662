//! The fast path of the CARE for small plants (n ≤ [`MAX_ORDER`] states, E = I, R well
//! conditioned): the whole solve on the stack, with the order a compile-time constant, for the
//! gain-scheduling use of `lqr` (the 6-state truck seat: see docs/performance.md).
//!
//! **Algorithm.** The scaled Hamiltonian H = [[A_s, −σG], [−Q_s/σ, −A_sᵀ]] of the reduced
//! equation (as on the Schur path: A_s = A − BR⁻¹Sᵀ, Q_s = Q − SR⁻¹Sᵀ, G = BR⁻¹Bᵀ,
//! σ² = ‖Q_s‖₁/‖G‖₁) goes through the Newton iteration for its matrix sign function
//! Z ← (cZ + (cZ)⁻¹)/2 with determinant scaling c = |det Z|^(−1/2n) (Byers, "Solving the
//! algebraic Riccati equation with the matrix sign function", Linear Algebra Appl. 85 (1987);
//! Higham, *Functions of Matrices*, SIAM 2008, §5.5), each iterate projected back onto the
//! Hamiltonian matrices. The stable subspace is the kernel of sign(H) + I, the graph of X:
//! [S₁₂; S₂₂ + I]X = −[S₁₁ + I; S₂₁] (Gardiner & Laub, Int. J. Control 44 (1986)), solved by
//! Householder least squares. Kleinman's Newton steps (IEEE TAC 13 (1968)) then refine X
//! with the residual of the original equation, AᵀX + XA − (XB + S)R⁻¹(BᵀX + Sᵀ) + Q, evaluated
//! in twofold (double-double) arithmetic from the data as given: mixed-precision iterative
//! refinement (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., ch. 12), whose
//! fixed point is the exact solution for those data, to the rounding of X itself, whenever the
//! step's Lyapunov operator L (closed loop A − BK) has cond(L)·ε well below 1. The steps'
//! Lyapunov equations are solved in Kronecker form (n(n+1)/2 ≤ 36 unknowns). In double
//! precision the refinement would stop at X's error ‖L⁻¹‖·ε‖terms‖, worse than the Schur
//! method's on some ill-conditioned equations (CAREX 2.4 at ε = 10⁻³: 2·10⁻¹³ against 3·10⁻¹⁶).
//!
//! **States the inputs do not reach.** When the zero pattern of (A_s, B) shows states that no
//! input reaches, directly or through A_s — a disturbance's shaping filter appended to the
//! plant, as in the truck seat's 6-state model (4 seat states, 2 of the cab-floor filter) —
//! A_s is block upper triangular under that split and G vanishes outside the reached block
//! ([`Split::reached`], exact: no tolerance, no number changed). The equation then decouples
//! (`Data::solution_by_blocks`): the reached states' own CARE by the sign function at their
//! order (an 8×8 Hamiltonian instead of 12×12 for the truck seat, and 7 steps instead of 9:
//! the filter's lightly damped poles are no longer in it), then a Sylvester and a Lyapunov
//! equation for the other blocks; the closed loop A − BK keeps the structure for every K, so
//! Kleinman's corrections are solved by blocks too (`block_triangular::solve`). The
//! refinement, its twofold residual and every test below are those of the whole equation:
//! the split only changes where the iteration starts and how its linear systems are solved
//! (the truck seat's X, K, poles, residual and rcond come out bit for bit as without it).
//! An unreached mode that is not stable leaves no stabilising solution: its block's
//! equation is singular, or the pole test declines.
//!
//! **Trust.** The sign function is not backward stable as the Schur method is, so nothing is
//! returned on its word: X is returned only when the refinement has converged — the last
//! correction at X's own rounding (‖Δ‖_F ≤ 4ε‖X‖_F), each one at most half the one before, and
//! the residual no larger than X's rounding alone can cause (4ε‖|A − BK|ᵀ|X|‖_F over the
//! terms' norms, or 10ε) —
//! every closed-loop pole lies farther than √ε‖H‖₁ from the imaginary axis (where the Schur
//! path's boundary test accepts without a condition estimate), and the closed loop passes the
//! Schur path's stability test. Anything else — a singular iterate, no convergence of either
//! iteration, a pole near the axis — returns `None`, and the equation goes to the Schur path,
//! which has the diagnostics and the second opinions. The gain is formed from X in twofold
//! arithmetic too, and the reported residual is that of the returned X, evaluated to twofold
//! precision.
//!
//! **Instruction set.** The path runs through [`crate::linalg::simd::dispatch`]: compiled a
//! second time for AVX2 + FMA (or NEON), selected at run time where the CPU has them, with the
//! twofold products' errors found by fused multiply-adds — the same bits as the baseline
//! build (a test compares the two). Its functions are `#[inline(always)]` so that they are
//! compiled inside the dispatched kernel; one left out of line would run the baseline
//! instruction set, correctly but slower.

// Index loops over constant bounds are the point of these kernels: the compiler unrolls and
// vectorises them (iterator chains such as `flatten().zip()` measured slower here).
#![allow(clippy::needless_range_loop)]

use super::balance::SymplecticScaling;
use super::problem::{Problem, Views};
use super::{verification_margin, RiccatiSolution, BOUNDARY_TOLERANCE, REFINE_ABOVE};
use crate::linalg::balance::diagonal_balance_on_stack;
use crate::linalg::block_triangular::{self, Equation, Split};
use crate::linalg::compensated::{ProductError, Twofold, TwofoldVector};
use crate::linalg::padded;
use crate::linalg::simd::dispatch;
use crate::linalg::small::{
    eigenvalues, from_entries, graph_basis_condition, inverse_and_log_det, invert_unchecked,
    keep_largest, least_squares, lyapunov, minus, mul, norm1, norm_fro, plus, symmetric_part,
    transpose, zeros, Square,
};
use faer::MatRef;

/// The largest order the fast path takes (its Kronecker Lyapunov systems have n(n+1)/2 ≤ 36
/// unknowns; beyond that the Schur path's Bartels–Stewart steps are cheaper).
pub(super) const MAX_ORDER: usize = 8;
/// The most inputs the fast path takes.
pub(super) const MAX_INPUTS: usize = 8;
/// Reciprocal 1-norm condition of R below which the fast path declines (the Schur path's
/// threshold for the extended pencil, there applied to an estimate that is never below the
/// true value).
const MIN_R_RCOND: f64 = 1e-2;
/// Sign-function steps at most (with determinant scaling a dozen suffice for spectra spread
/// over ten decades; more means eigenvalues near the imaginary axis).
const MAX_SIGN_STEPS: usize = 30;
/// Relative change ‖Zₖ₊₁ − Zₖ‖₁/‖Zₖ₊₁‖₁ at which the sign iteration stops: the iteration
/// converges quadratically, so Zₖ₊₁ is then within ~10⁻¹⁰ of sign(H), and one Kleinman step
/// (a Lyapunov solve of order n, cheaper than a sign step of order 2n) takes X from there to
/// rounding level. (Truck seat: changes 1.1·10⁻², 1.4·10⁻⁵, 2·10⁻¹¹ in the last steps.)
const SIGN_CONVERGED: f64 = 1e-5;
/// The error ‖Zₖ₊₁ − sign(H)‖₁/‖Zₖ₊₁‖₁ the iteration's result must have: what [`SIGN_CONVERGED`]
/// guarantees one step later, predicted instead from the last two changes once they shrink
/// quadratically (see [`predicted_error`]), which saves the step that would only confirm it.
const SIGN_ACCURATE: f64 = 1e-10;
/// The largest change from which the error of the next iterate is predicted (the prediction
/// assumes eₖ₊₁ ≈ Ceₖ² with C constant: Newton's regime, where the determinant scaling is
/// already close to 1).
const PREDICT_BELOW: f64 = 1e-1;
/// Relative change below which the determinant scaling is switched off (it would slow the
/// final quadratic steps).
const SCALING_UNTIL: f64 = 1e-2;
/// Newton refinement steps at most (from the sign function's X, within ~10⁻¹⁰, two steps
/// reach X's rounding).
const MAX_NEWTON_STEPS: usize = 6;
/// The refinement has converged when its correction is below this multiple of ε‖X‖_F: the
/// exact correction of a double X is its rounding error, at most ε/2 in each entry.
const CONVERGED_CORRECTION: f64 = 4.0 * f64::EPSILON;
/// A correction below this fraction of ‖X‖_F is taken as the last one when the residual at the
/// corrected X is then at its rounding level: Newton's error after a step of relative size δ
/// is of order δ² (10⁻¹⁶ here).
const QUADRATIC_REGIME: f64 = 1e-8;

/// The stabilising solution of the CARE in `p` by the fast path, or `None` when the equation
/// is outside its reach or its result is not verified (see the module documentation);
/// `max_residual` is the caller's accepted residual.
pub(super) fn solve(p: &Problem, max_residual: f64) -> Option<RiccatiSolution> {
    solve_views(p.views()?, max_residual)
}

/// [`solve`] for data given as views (Q and R symmetrised as they are copied).
pub(super) fn solve_views(v: Views<'_>, max_residual: f64) -> Option<RiccatiSolution> {
    within_reach(&v, max_residual, |n| dispatch(AtOrder { v, n }))
}

/// Defines `AtOrder { v, n }`: [`at_order!`] of `$solve` for the order n of the data v as a
/// [`Kernel`](crate::linalg::simd::Kernel), for the instruction-set dispatch (one per fast path, the CARE's and the DARE's).
macro_rules! at_order_kernel {
    ($solve:ident) => {
        /// The fast path for the order `n` of `p`, as a kernel for the instruction-set dispatch.
        #[derive(Clone, Copy)]
        struct AtOrder<'a> {
            v: crate::riccati::problem::Views<'a>,
            n: usize,
        }

        impl crate::linalg::simd::Kernel for AtOrder<'_> {
            type Output = Option<RiccatiSolution>;
            #[inline(always)]
            fn run<P: ProductError>(self) -> Self::Output {
                at_order!(self.n, $solve, P, &self.v)
            }
        }
    };
}
pub(super) use at_order_kernel;

at_order_kernel!(solve_order);

/// `$solve::<N, 2N, N(N+1)/2, $P>($p)` for the order N = `$n` when the fast paths take it
/// (the CARE's uses 2N for its Hamiltonian, both N(N+1)/2 for their Kronecker systems; `$P`
/// finds product errors), `None` otherwise: the order becomes a compile-time constant, one
/// instance per order.
macro_rules! at_order {
    ($n:expr, $solve:ident, $P:ty, $p:expr) => {
        match $n {
            1 => $solve::<1, 2, 1, $P>($p),
            2 => $solve::<2, 4, 3, $P>($p),
            3 => $solve::<3, 6, 6, $P>($p),
            4 => $solve::<4, 8, 10, $P>($p),
            5 => $solve::<5, 10, 15, $P>($p),
            6 => $solve::<6, 12, 21, $P>($p),
            7 => $solve::<7, 14, 28, $P>($p),
            8 => $solve::<8, 16, 36, $P>($p),
            _ => None,
        }
    };
}
pub(super) use at_order;

/// `solve(n)` when the data in `v` are within the fast paths' reach (1 ≤ n ≤ [`MAX_ORDER`],
/// 1 ≤ m ≤ [`MAX_INPUTS`]; E = I, as for all [`Views`]) and its residual is within
/// `max_residual`.
pub(super) fn within_reach(
    v: &Views<'_>,
    max_residual: f64,
    solve: impl FnOnce(usize) -> Option<RiccatiSolution>,
) -> Option<RiccatiSolution> {
    let (n, m) = (v.n(), v.b.ncols());
    if n == 0 || n > MAX_ORDER || m == 0 || m > MAX_INPUTS {
        return None;
    }
    let sol = solve(n)?;
    (sol.residual <= max_residual).then_some(sol)
}

/// An m×n matrix (m ≤ [`MAX_INPUTS`]) as n columns.
pub(super) type Wide<const N: usize> = [[f64; MAX_INPUTS]; N];
/// An n×m matrix as m ≤ [`MAX_INPUTS`] columns.
pub(super) type Tall<const N: usize> = [[f64; N]; MAX_INPUTS];

/// An m×m matrix (`entry(i, j)`, m ≤ [`MAX_INPUTS`]) in the leading block of the
/// [`MAX_INPUTS`]-order identity: diag(M, I), whose inverse is diag(M⁻¹, I).
#[inline(always)]
pub(super) fn padded_inputs(
    m: usize,
    entry: impl Fn(usize, usize) -> f64,
) -> [[f64; MAX_INPUTS]; MAX_INPUTS] {
    // Loops rather than `std::array::from_fn`, whose closures were left out of line in the
    // dispatched kernels (see `small::from_entries`; `tall` below likewise).
    let mut out = [[0.0; MAX_INPUTS]; MAX_INPUTS];
    for (j, col) in out.iter_mut().enumerate() {
        for (i, v) in col.iter_mut().enumerate() {
            *v = match (i < m && j < m, i == j) {
                (true, _) => entry(i, j),
                (false, true) => 1.0,
                (false, false) => 0.0,
            };
        }
    }
    out
}

/// The inverse of diag(R, I) (m×m R, padded to [`MAX_INPUTS`] by [`padded_inputs`]),
/// symmetrised, by Gauss–Jordan elimination ([`inverse_and_log_det`]); for one input the
/// reciprocal (what the elimination gives there, to the bit) and the identity, under the same
/// singularity test (|r| and 1 above 8ε·max(|r|, 1)), without its 8×8 work.
#[inline(always)]
fn padded_inverse(
    padded: &[[f64; MAX_INPUTS]; MAX_INPUTS],
    m: usize,
) -> Option<[[f64; MAX_INPUTS]; MAX_INPUTS]> {
    if m == 1 {
        let r = padded[0][0];
        let tiny = MAX_INPUTS as f64 * f64::EPSILON * r.abs().max(1.0);
        let mut inverse = crate::linalg::small::identity::<MAX_INPUTS>();
        inverse[0][0] = 1.0 / r;
        // The padding's unit pivots face the test too: an r above 1/(8ε) is declined here as
        // by the elimination (and solved in unit input weights, `Riccati::in_unit_input_weights`).
        return (r.abs() > tiny && 1.0 > tiny).then_some(inverse);
    }
    let (inverse, _) = inverse_and_log_det(padded)?;
    Some(symmetric_part(&inverse))
}

/// The equation's data on the stack, reduced as on the Schur path.
pub(super) struct Data<const N: usize> {
    pub m: usize,
    pub a: Square<N>,
    pub q: Square<N>,
    pub b: Tall<N>,
    pub s: Option<Tall<N>>,
    /// R in its leading m×m block (the identity below and to the right).
    pub r: [[f64; MAX_INPUTS]; MAX_INPUTS],
    pub r_inv: [[f64; MAX_INPUTS]; MAX_INPUTS],
    /// A_s = A − BR⁻¹Sᵀ.
    pub a_s: Square<N>,
    /// Q_s = Q − SR⁻¹Sᵀ.
    pub q_s: Square<N>,
}

/// The entries of an n×n faer matrix as columns.
#[inline(always)]
fn square<const N: usize>(a: MatRef<'_, f64>) -> Square<N> {
    from_entries(|i, j| a[(i, j)])
}

/// The entries of the symmetric part (A + Aᵀ)/2 of an n×n faer matrix as columns (the
/// arithmetic of `linalg::symmetric_part`, so that the same values result from the caller's
/// data and from a [`Problem`]'s symmetrised copy).
#[inline(always)]
fn symmetrised<const N: usize>(a: MatRef<'_, f64>) -> Square<N> {
    from_entries(|i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// The m columns of an n×m faer matrix.
#[inline(always)]
fn tall<const N: usize>(a: MatRef<'_, f64>) -> Tall<N> {
    let mut out = [[0.0; N]; MAX_INPUTS];
    for (l, col) in out.iter_mut().enumerate().take(a.ncols()) {
        for (i, v) in col.iter_mut().enumerate() {
            *v = a[(i, l)];
        }
    }
    out
}

impl<const N: usize> Data<N> {
    /// The data of `v`; `None` when R's reciprocal condition is below [`MIN_R_RCOND`].
    #[inline(always)]
    pub fn new(v: &Views<'_>) -> Option<Self> {
        let m = v.b.ncols();
        // R⁻¹ from the inverse of diag(R, I), whose trailing block is the identity's.
        let padded = padded_inputs(m, |i, j| 0.5 * (v.r[(i, j)] + v.r[(j, i)]));
        let r_inv = padded_inverse(&padded, m)?;
        let norm1_m = |x: &[[f64; MAX_INPUTS]; MAX_INPUTS]| {
            (0..m)
                .map(|j| (0..m).map(|i| x[j][i].abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        if !(1.0 / (norm1_m(&padded) * norm1_m(&r_inv)) >= MIN_R_RCOND) {
            return None;
        }
        let (a, q) = (square(v.a), symmetrised(v.q));
        let mut data = Self {
            m,
            a,
            q,
            b: tall(v.b),
            s: v.s.filter(|s| s.norm_max() != 0.0).map(tall),
            r: padded,
            r_inv,
            a_s: a,
            q_s: q,
        };
        if let Some(s) = data.s {
            // R⁻¹Sᵀ (m×n), then A_s = A − B(R⁻¹Sᵀ) and Q_s = Q − S(R⁻¹Sᵀ).
            let r_inv_st = data.r_inv_times_transpose(&s);
            let b_part = data.times(&data.b, &r_inv_st);
            let s_part = data.times(&s, &r_inv_st);
            for j in 0..N {
                for i in 0..N {
                    data.a_s[j][i] -= b_part[j][i];
                    data.q_s[j][i] -= s_part[j][i];
                }
            }
            data.q_s = symmetric_part(&data.q_s);
        }
        Some(data)
    }

    /// R⁻¹Vᵀ (m×n) for an n×m V.
    #[inline(always)]
    pub fn r_inv_times_transpose(&self, v: &Tall<N>) -> Wide<N> {
        let mut out = [[0.0; MAX_INPUTS]; N];
        for (j, out_j) in out.iter_mut().enumerate() {
            for l in 0..self.m {
                out_j[l] = (0..self.m).map(|k| self.r_inv[k][l] * v[k][j]).sum();
            }
        }
        out
    }

    /// V·K (n×n) for an n×m V and an m×n K.
    #[inline(always)]
    pub fn times(&self, v: &Tall<N>, k: &Wide<N>) -> Square<N> {
        let mut out = zeros::<N>();
        for (out_j, k_j) in out.iter_mut().zip(k) {
            for (v_l, &k_lj) in v.iter().zip(k_j).take(self.m) {
                for (o, &x) in out_j.iter_mut().zip(v_l) {
                    *o += x * k_lj;
                }
            }
        }
        out
    }

    /// G = BR⁻¹Bᵀ.
    #[inline(always)]
    pub fn g(&self) -> Square<N> {
        let r_inv_bt = self.r_inv_times_transpose(&self.b);
        symmetric_part(&self.times(&self.b, &r_inv_bt))
    }

    /// The norm scaling σ = (‖Q_s‖₁/‖G‖₁)^½ of the Schur paths (1 when either vanishes).
    #[inline(always)]
    pub fn sigma(&self, g: &Square<N>) -> f64 {
        norm_scaling(&self.q_s, g)
    }

    /// rcond of U₁ as the Schur paths report it for the solution Y: the upper block of an
    /// orthonormal basis of the graph of D(Y/σ)D, D the symplectic balancing those paths apply
    /// to (A_s, σG, Q_s/σ) (`riccati::balance`), here exact in the 1-norm
    /// ([`graph_basis_condition`]) where they estimate it for their Schur vectors.
    #[inline(always)]
    pub fn subspace_rcond(&self, g: &Square<N>, y: &Square<N>) -> f64 {
        let sigma = self.sigma(g);
        let scaling = SymplecticScaling::d_on_stack((&self.a_s, g, &self.q_s), sigma);
        let d = |i: usize| scaling.as_ref().map_or(1.0, |d| d[i]);
        let balanced: Square<N> = from_entries(|i, j| d(i) * y[j][i] * d(j) / sigma);
        (1.0 / graph_basis_condition(&balanced)).min(1.0)
    }

    /// The scaled Hamiltonian [[A_s, −σG], [−Q_s/σ, −A_sᵀ]] and σ ([`scaled_hamiltonian`]).
    #[inline(always)]
    fn hamiltonian<const H: usize>(&self, g: &Square<N>) -> Option<(Square<H>, f64)> {
        scaled_hamiltonian(&self.a_s, g, &self.q_s)
    }

    /// The split of the states into those the inputs reach and the others, when both exist
    /// ([`Split::reached`] from the states with a nonzero row of B through A_s): then A_s
    /// vanishes in the unreached rows, reached columns, and G in the unreached rows and
    /// columns, and so does A − BK for every gain K.
    #[inline(always)]
    pub fn unreached_split(&self) -> Option<Split<N>> {
        let driven = std::array::from_fn(|i| self.b[..self.m].iter().any(|col| col[i] != 0.0));
        Split::reached(&self.a_s, driven)
    }

    /// Y with the stabilising solution Y₁₁ of the reached states' own equation (`equation`:
    /// the CARE A₁₁ᵀY₁₁ + Y₁₁A₁₁ − Y₁₁G₁₁Y₁₁ + Q₁₁ = 0, or the DARE
    /// Y₁₁ = Q₁₁ + A₁₁ᵀY₁₁(I + G₁₁Y₁₁)⁻¹A₁₁; the blocks of A_s, G, Q_s on `split.first()`) in
    /// its block and zeros elsewhere, to the sign function's or the doubling's accuracy
    /// ([`ReachedStates`]); `None` when that fails.
    #[inline(always)]
    pub fn reached_solution(
        &self,
        equation: Equation,
        split: &Split<N>,
        g: &Square<N>,
    ) -> Option<Square<N>> {
        let first = split.first();
        let leading = |m: &Square<N>| -> Square<MAX_ORDER> {
            let mut out = [[0.0; MAX_ORDER]; MAX_ORDER];
            for (b, &j) in first.iter().enumerate() {
                for (a, &i) in first.iter().enumerate() {
                    out[b][a] = m[j][i];
                }
            }
            out
        };
        let y11 = dispatch(ReachedStates {
            equation,
            a: leading(&self.a_s),
            g: leading(g),
            q: leading(&self.q_s),
            n: first.len(),
        })?;
        let mut y = zeros::<N>();
        for (b, &j) in first.iter().enumerate() {
            for (a, &i) in first.iter().enumerate() {
                y[j][i] = y11[b][a];
            }
        }
        Some(y)
    }

    /// The stabilising solution Y of the reduced equation A_sᵀY + YA_s − YGY + Q_s = 0 to the
    /// sign function's accuracy, by the blocks of `split` (1: reached, 2: unreached): Y₁₁ from
    /// the reached states' own equation A₁₁ᵀY₁₁ + Y₁₁A₁₁ − Y₁₁G₁₁Y₁₁ + Q₁₁ = 0 (the sign
    /// function of its Hamiltonian, of order 2n₁), then the Sylvester equation
    /// (A₁₁ − G₁₁Y₁₁)ᵀY₁₂ + Y₁₂A₂₂ + (Y₁₁A₁₂ + Q₁₂) = 0 and the Lyapunov equation
    /// A₂₂ᵀY₂₂ + Y₂₂A₂₂ + (A₁₂ᵀY₁₂ + Y₁₂ᵀA₁₂ − Y₁₂ᵀG₁₁Y₁₂ + Q₂₂) = 0: the blocks of the equation
    /// when A₂₁ = 0 and G vanishes outside G₁₁. `None` when one of them fails.
    #[inline(always)]
    fn solution_by_blocks<const K: usize>(
        &self,
        split: &Split<N>,
        g: &Square<N>,
    ) -> Option<Square<N>> {
        let mut y = self.reached_solution(Equation::Continuous, split, g)?;
        // F = A_s − GY₁₁: F₁₁ = A₁₁ − G₁₁Y₁₁, F₁₂ = A₁₂, F₂₂ = A₂₂ (G vanishes outside G₁₁).
        let f = minus(&self.a_s, &mul(g, &y));
        // Y₁₂ from C₁₂ = Q₁₂ + Y₁₁A₁₂, the (1, 2) block of Q_s + FᵀY + YF at Y = diag(Y₁₁, 0).
        let (first, rest) = (split.first(), split.rest());
        let c = Equation::Continuous.plus_applied_on(&self.q_s, (&f, &y), (first, rest));
        block_triangular::coupling_block::<N, K>(Equation::Continuous, &f, &c, split, &mut y)?;
        // Y₂₂ from C₂₂ = Q₂₂ + A₁₂ᵀY₁₂ + Y₁₂ᵀA₁₂ − Y₁₂ᵀG₁₁Y₁₂, the (2, 2) block of
        // Q_s + A_sᵀY + YA_s − YGY with Y₂₂ = 0.
        let c = minus(
            &Equation::Continuous.plus_applied_on(&self.q_s, (&self.a_s, &y), (rest, rest)),
            &mul(&y, &mul(g, &y)),
        );
        block_triangular::symmetric_block::<N, K>(
            Equation::Continuous,
            &self.a_s,
            &c,
            split.rest(),
            &mut y,
        )?;
        Some(symmetric_part(&y))
    }

    /// The residual of the original equation at Y (exactly symmetric), in twofold arithmetic
    /// (see [`Evaluation`]).
    #[inline(always)]
    fn evaluate<P: ProductError>(&self, y: Square<N>) -> Evaluation<N> {
        debug_assert!((0..N).all(|j| (0..N).all(|i| y[j][i] == y[i][j])));
        let m = self.m;
        // AᵀY, column j = Σₖ (row k of A)ᵀ·yₖⱼ: each step runs down a column of Aᵀ (vectorised,
        // see `TwofoldVector`), each entry summed in the order of its dot product, k = 0, 1, ….
        let at = transpose(&self.a);
        let mut aty = [TwofoldVector::<N, P>::ZERO; N];
        for (aty_j, y_j) in aty.iter_mut().zip(&y) {
            for (at_k, &y_kj) in at.iter().zip(y_j) {
                aty_j.add_products(at_k, y_kj);
            }
        }
        // L = YB + S (n×m), column c = S_c + Σₖ (column k of Y)·bₖ𝒸: Y is symmetric, so its
        // columns are its rows.
        let mut l = [TwofoldVector::<N, P>::ZERO; MAX_INPUTS];
        for (c, l_c) in l.iter_mut().enumerate().take(m) {
            if let Some(s) = &self.s {
                *l_c = TwofoldVector::from_doubles(s[c]);
            }
            for (y_k, &b_kc) in y.iter().zip(&self.b[c]) {
                l_c.add_products(y_k, b_kc);
            }
        }
        // K = R⁻¹Lᵀ (m×n), R⁻¹ as computed (its rounding is a backward error in R).
        let mut k = [[Twofold::<P>::ZERO; MAX_INPUTS]; N];
        for (j, k_j) in k.iter_mut().enumerate() {
            for (c, k_cj) in k_j.iter_mut().enumerate().take(m) {
                for p in 0..m {
                    *k_cj = *k_cj + l[p].get(j) * Twofold::from(self.r_inv[p][c]);
                }
            }
        }
        // Res = (AᵀY + YA) − LK + Q.
        let mut n_aty = 0.0;
        for col in &aty {
            for t in &col.hi {
                n_aty += t * t;
            }
        }
        self.evaluation(
            y,
            (|i, j| aty[j].get(i) + aty[i].get(j), 2.0 * n_aty.sqrt()),
            &l,
            &k,
        )
    }

    /// The evaluation at Y of a residual `linear` − LK + Q, `linear` (entry by entry, with the
    /// norm it contributes to the terms' sum) the equation's terms linear in Y, L (n×m, by
    /// columns) and K (m×n) in twofold: the CARE's AᵀY + YA − LR⁻¹Lᵀ + Q and the DARE's.
    #[inline(always)]
    pub fn evaluation<P: ProductError>(
        &self,
        y: Square<N>,
        (linear, linear_norm): (impl Fn(usize, usize) -> Twofold<P>, f64),
        l: &[TwofoldVector<N, P>; MAX_INPUTS],
        k: &[[Twofold<P>; MAX_INPUTS]; N],
    ) -> Evaluation<N> {
        let mut res = zeros::<N>();
        let mut n_lk = 0.0;
        for j in 0..N {
            // Column j of LK, all its rows at once.
            let mut lk = TwofoldVector::<N, P>::ZERO;
            for c in 0..self.m {
                lk.add_twofold_products(&l[c], k[j][c]);
            }
            for i in 0..N {
                res[j][i] = (linear(i, j) - lk.get(i) + Twofold::from(self.q[j][i])).value();
                n_lk += lk.hi[i] * lk.hi[i];
            }
        }
        let scale = linear_norm + n_lk.sqrt() + norm_fro(&self.q);
        let res = symmetric_part(&res);
        Evaluation {
            rel: relative(norm_fro(&res), scale),
            scale,
            k: {
                let mut rounded = [[0.0; MAX_INPUTS]; N];
                for (out, col) in rounded.iter_mut().zip(k) {
                    for (v, t) in out.iter_mut().zip(col) {
                        *v = t.value();
                    }
                }
                rounded
            },
            y,
            res,
        }
    }

    /// The relative residual that rounding Y to double can cause by itself: with |E| ≤ ε/2|Y|
    /// entrywise, Res(Y + E) − Res(Y) ≈ (A − BK)ᵀE + E(A − BK), at most ε‖|A − BK|ᵀ|Y|‖_F.
    #[inline(always)]
    fn rounding_residual(&self, e: &Evaluation<N>) -> f64 {
        let acl = self.closed_loop(&e.k);
        let mut t = zeros::<N>();
        for j in 0..N {
            for i in 0..N {
                t[j][i] = (0..N).map(|k| acl[i][k].abs() * e.y[j][k].abs()).sum();
            }
        }
        relative(f64::EPSILON * norm_fro(&t), e.scale)
    }

    /// Kleinman's correction at `e`: (A − BK)ᵀΔ + Δ(A − BK) + Res = 0, by the blocks of the
    /// unreached states' `split` where there is one (A − BK is block triangular under it).
    #[inline(always)]
    fn newton_correction<const K: usize>(
        &self,
        e: &Evaluation<N>,
        split: Option<&Split<N>>,
    ) -> Option<Square<N>> {
        let acl = self.closed_loop(&e.k);
        match split {
            None => lyapunov::<N, K>(&acl, &e.res),
            Some(split) => {
                block_triangular::solve::<N, K>(Equation::Continuous, split, &acl, &e.res)
            }
        }
    }

    /// A − BK (for K = R⁻¹(BᵀY + Sᵀ) also A_s − BR⁻¹BᵀY).
    #[inline(always)]
    pub fn closed_loop(&self, k: &Wide<N>) -> Square<N> {
        minus(&self.a, &self.times(&self.b, k))
    }
}

/// ‖Res‖ over the sum of the terms' norms (0/0 = 0; a residual with zero terms is infinite).
#[inline(always)]
pub(super) fn relative(residual: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        residual / scale
    } else if residual == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// One evaluation of a fast path's residual at Y — the CARE's AᵀY + YA − LR⁻¹Lᵀ + Q with
/// L = YB + S, or the DARE's — each entry to twofold precision before it is rounded.
pub(super) struct Evaluation<const N: usize> {
    pub y: Square<N>,
    /// The gain at Y (R⁻¹Lᵀ, or (R + BᵀYB)⁻¹(BᵀYA + Sᵀ)), rounded from twofold.
    pub k: Wide<N>,
    pub res: Square<N>,
    /// ‖Res‖_F over the sum of the terms' norms.
    pub rel: f64,
    /// The sum of the terms' norms.
    pub scale: f64,
}

/// The fast path at order N (H = 2N, K = N(N + 1)/2 the unknowns of its Lyapunov equations).
#[inline(always)]
fn solve_order<const N: usize, const H: usize, const K: usize, P: ProductError>(
    v: &Views<'_>,
) -> Option<RiccatiSolution> {
    let data = Data::<N>::new(v)?;
    let g = data.g();
    let split = data.unreached_split();
    // ‖H‖₁ sets the poles' margin; the split solves by blocks need H for nothing else.
    let (y0, h_norm) = match &split {
        None => {
            let (h, sigma) = data.hamiltonian::<H>(&g)?;
            let h_norm = norm1(&h);
            (stable_solution::<N, H>(h, sigma)?, h_norm)
        }
        Some(split) => {
            let h_norm = scaled_hamiltonian_norm1(&data.a_s, &g, &data.q_s)?;
            (data.solution_by_blocks::<K>(split, &g)?, h_norm)
        }
    };
    let accepted = refine_to_rounding(
        y0,
        #[inline(always)]
        |y| data.evaluate::<P>(y),
        #[inline(always)]
        |e| data.newton_correction::<K>(e, split.as_ref()),
        #[inline(always)]
        |e| data.rounding_residual(e),
    )?;
    let (k, residual) = (accepted.k, accepted.rel);
    let poles = verified_poles(&data, &k, h_norm)?;
    let rcond = data.subspace_rcond(&g, &accepted.y);
    let x = padded::from_fn(N, N, |i, j| accepted.y[j][i]);
    let k = padded::from_fn(data.m, N, |l, j| k[j][l]);
    Some(RiccatiSolution {
        x,
        k,
        poles,
        residual,
        rcond,
    })
}

/// The norm scaling σ of the Schur paths' first attempt (`problem::weights_scaling`).
#[inline(always)]
fn norm_scaling<const N: usize>(q: &Square<N>, g: &Square<N>) -> f64 {
    super::problem::weights_scaling(norm1(q), norm1(g))
}

/// The scaled Hamiltonian [[A, −σG], [−Q/σ, −Aᵀ]] of AᵀY + YA − YGY + Q = 0 and its σ
/// ([`norm_scaling`]); `None` when G = 0.
#[inline(always)]
fn scaled_hamiltonian<const N: usize, const H: usize>(
    a: &Square<N>,
    g: &Square<N>,
    q: &Square<N>,
) -> Option<(Square<H>, f64)> {
    if !(norm1(g) > 0.0) {
        return None;
    }
    let sigma = norm_scaling(q, g);
    let mut h = zeros::<H>();
    for j in 0..N {
        for i in 0..N {
            h[j][i] = a[j][i];
            h[j + N][i] = -sigma * g[j][i];
            h[j][i + N] = -q[j][i] / sigma;
            h[j + N][i + N] = -a[i][j];
        }
    }
    Some((h, sigma))
}

/// ‖H‖₁ of [`scaled_hamiltonian`]'s H without storing it: each column's entries as that
/// function stores them, summed in order and the largest sum kept as `norm1` does (NaN if any
/// is NaN; the same bits); `None` when G = 0. Plain loops, as in `small::norm_fro`: closures
/// and iterator adapters here were left out of line in the dispatched kernels.
#[inline(always)]
fn scaled_hamiltonian_norm1<const N: usize>(
    a: &Square<N>,
    g: &Square<N>,
    q: &Square<N>,
) -> Option<f64> {
    if !(norm1(g) > 0.0) {
        return None;
    }
    let sigma = norm_scaling(q, g);
    let mut norm = 0.0f64;
    // Columns j < N: [A; −Q/σ] e_j.
    for j in 0..N {
        let mut sum = 0.0;
        for i in 0..N {
            sum += a[j][i].abs();
        }
        for i in 0..N {
            sum += (-q[j][i] / sigma).abs();
        }
        norm = keep_largest(norm, sum);
    }
    // Columns N + j: [−σG; −Aᵀ] e_j.
    for j in 0..N {
        let mut sum = 0.0;
        for i in 0..N {
            sum += (-sigma * g[j][i]).abs();
        }
        for i in 0..N {
            sum += (-a[i][j]).abs();
        }
        norm = keep_largest(norm, sum);
    }
    Some(norm)
}

/// The stabilising solution Y (symmetrised) of the equation whose scaled Hamiltonian is `h`,
/// with scaling `sigma`, to the sign function's accuracy: σ times the stable graph of sign(H).
#[inline(always)]
fn stable_solution<const N: usize, const H: usize>(h: Square<H>, sigma: f64) -> Option<Square<N>> {
    let sign = matrix_sign(h)?;
    let graph = stable_graph::<N, H>(&sign)?;
    let y = from_entries(|i, j| sigma * graph[j][i]);
    Some(symmetric_part(&y))
}

/// Y₁₁ of the reached states' equation (leading n×n blocks, n < [`MAX_ORDER`]; see
/// [`Data::reached_solution`]) by [`stable_solution`] (the CARE) or the DARE's doubling at
/// order n, as a kernel of its own for the instruction-set dispatch: each order's iteration is
/// then compiled once, not again inside the fast path of every larger order. (It finds no
/// product errors: the same bits whichever set runs it.)
#[derive(Clone, Copy)]
struct ReachedStates {
    equation: Equation,
    a: Square<MAX_ORDER>,
    g: Square<MAX_ORDER>,
    q: Square<MAX_ORDER>,
    n: usize,
}

impl ReachedStates {
    #[inline(always)]
    fn at_order<const N: usize, const H: usize>(&self) -> Option<Square<MAX_ORDER>> {
        let leading = |m: &Square<MAX_ORDER>| -> Square<N> { from_entries(|i, j| m[j][i]) };
        let (a, g, q) = (leading(&self.a), leading(&self.g), leading(&self.q));
        let y = match self.equation {
            Equation::Continuous => {
                let (h, sigma) = scaled_hamiltonian::<N, H>(&a, &g, &q)?;
                stable_solution::<N, H>(h, sigma)?
            }
            Equation::Discrete => super::small_dare::doubling(a, g, q)?,
        };
        let mut out = [[0.0; MAX_ORDER]; MAX_ORDER];
        for j in 0..N {
            out[j][..N].copy_from_slice(&y[j]);
        }
        Some(out)
    }
}

impl crate::linalg::simd::Kernel for ReachedStates {
    type Output = Option<Square<MAX_ORDER>>;
    #[inline(always)]
    fn run<P: ProductError>(self) -> Self::Output {
        match self.n {
            1 => self.at_order::<1, 2>(),
            2 => self.at_order::<2, 4>(),
            3 => self.at_order::<3, 6>(),
            4 => self.at_order::<4, 8>(),
            5 => self.at_order::<5, 10>(),
            6 => self.at_order::<6, 12>(),
            7 => self.at_order::<7, 14>(),
            _ => None,
        }
    }
}

/// sign(H) by the scaled Newton iteration, each iterate projected onto the Hamiltonian
/// matrices (JZ symmetric); `None` on a singular iterate or without convergence.
#[inline(always)]
fn matrix_sign<const H: usize>(h: Square<H>) -> Option<Square<H>> {
    let mut scaling = true;
    let mut previous_change = f64::INFINITY;
    let mut z_norm = norm1(&h);
    // The iterate and the next one in two buffers that trade roles each step (a move of the
    // new iterate into the old one's place was a copy of 2N² doubles per step).
    let mut buffers = [h, h];
    let mut current = 0;
    for _ in 0..MAX_SIGN_STEPS {
        let [first, second] = &mut buffers;
        let (z, next) = if current == 0 {
            (&*first, second)
        } else {
            (&*second, first)
        };
        *next = *z;
        // A non-finite inverse makes the change below non-finite: refused there.
        let log_det = invert_unchecked(next, z_norm)?;
        let c = if scaling {
            (-log_det / H as f64).exp()
        } else {
            1.0
        };
        let (half_c, half_inv_c) = (0.5 * c, 0.5 / c);
        for j in 0..H {
            for i in 0..H {
                next[j][i] = half_c * z[j][i] + half_inv_c * next[j][i];
            }
        }
        project_on_hamiltonians(next);
        // ‖next − z‖₁ and ‖next‖₁ in one pass (NaN-propagating, as `norm1`).
        let (mut change_norm, mut next_norm) = (0.0f64, 0.0f64);
        for j in 0..H {
            let (mut d, mut s) = (0.0, 0.0);
            for i in 0..H {
                d += (next[j][i] - z[j][i]).abs();
                s += next[j][i].abs();
            }
            change_norm = keep_largest(change_norm, d);
            next_norm = keep_largest(next_norm, s);
        }
        let change = change_norm / next_norm;
        if !change.is_finite() {
            return None;
        }
        current = 1 - current;
        z_norm = next_norm;
        if change <= SIGN_CONVERGED || predicted_error(previous_change, change) <= SIGN_ACCURATE {
            return Some(buffers[current]);
        }
        scaling &= change > SCALING_UNTIL;
        previous_change = change;
    }
    None
}

/// The error of the iterate after a step whose change was `change`, the one before
/// `previous`, in Newton's quadratic regime: the change of a step is about the error of the
/// iterate it starts from, eₖ ≈ cₖ, and eₖ₊₁ ≈ Ceₖ² gives C ≈ cₖ/cₖ₋₁² and eₖ₊₁ ≈ cₖ³/cₖ₋₁².
/// Infinite (no prediction) unless both changes are below [`PREDICT_BELOW`] and shrinking
/// at least quadratically fast in the sense cₖ ≤ cₖ₋₁^(3/2), so that C is not inflated by a
/// slow step. (Truck seat: c = 1.07·10⁻², 1.41·10⁻⁵ predicts 2.4·10⁻¹¹; the next change is
/// 2.2·10⁻¹¹.)
#[inline(always)]
fn predicted_error(previous: f64, change: f64) -> f64 {
    if previous <= PREDICT_BELOW && change <= previous.powf(1.5) {
        change.powi(3) / (previous * previous)
    } else {
        f64::INFINITY
    }
}

/// The nearest Hamiltonian matrix to `z` in the Frobenius norm: [[Z₁₁, Z₁₂], [Z₂₁, Z₂₂]] with
/// Z₁₂, Z₂₁ symmetrised and Z₂₂ = −Z₁₁ᵀ (the mean of Z₁₁ and −Z₂₂ᵀ).
#[inline(always)]
fn project_on_hamiltonians<const H: usize>(z: &mut Square<H>) {
    let n = H / 2;
    for j in 0..n {
        for i in 0..n {
            let z11 = 0.5 * (z[j][i] - z[i + n][j + n]);
            z[j][i] = z11;
            z[i + n][j + n] = -z11;
        }
        for i in 0..j {
            let z12 = 0.5 * (z[j + n][i] + z[i + n][j]);
            z[j + n][i] = z12;
            z[i + n][j] = z12;
            let z21 = 0.5 * (z[j][i + n] + z[i][j + n]);
            z[j][i + n] = z21;
            z[i][j + n] = z21;
        }
    }
}

/// X with [I; X] spanning the kernel of S + I, S = sign(H): the least-squares solution of
/// [S₁₂; S₂₂ + I]X = −[S₁₁ + I; S₂₁].
#[inline(always)]
fn stable_graph<const N: usize, const H: usize>(sign: &Square<H>) -> Option<Square<N>> {
    let mut m = [[0.0; H]; N];
    let mut c = [[0.0; H]; N];
    for j in 0..N {
        m[j] = sign[j + N];
        m[j][j + N] += 1.0;
        c[j] = sign[j].map(|v| -v);
        c[j][j] -= 1.0;
    }
    least_squares(&m, &c)
}

/// Newton's iteration from `y0` — `evaluate` a Y, `correction` Δ at an iterate — until the
/// correction is at Y's rounding ([`CONVERGED_CORRECTION`]): the iterate at the final Y, if
/// its residual is no larger than X's rounding can cause (`rounding_residual`, or 10ε);
/// `None` when a correction fails, is not below half the one before, or [`MAX_NEWTON_STEPS`]
/// do not suffice. Shared by the CARE's and the DARE's fast paths.
#[inline(always)]
pub(super) fn refine_to_rounding<const N: usize>(
    y0: Square<N>,
    evaluate: impl Fn(Square<N>) -> Evaluation<N>,
    correction: impl Fn(&Evaluation<N>) -> Option<Square<N>>,
    rounding_residual: impl Fn(&Evaluation<N>) -> f64,
) -> Option<Evaluation<N>> {
    let mut e = evaluate(y0);
    let mut last_correction = f64::INFINITY;
    for _ in 0..MAX_NEWTON_STEPS {
        let delta = correction(&e)?;
        let size = norm_fro(&delta);
        let y = plus(&e.y, &delta);
        // At X's rounding; or in Newton's quadratic regime, where the step just taken leaves
        // an error of the order of the square of its size — which the residual test below
        // then confirms (it saves the Lyapunov/Stein solve that would only show a correction
        // at rounding level).
        let converged = size <= CONVERGED_CORRECTION * norm_fro(&e.y)
            || size <= QUADRATIC_REGIME * norm_fro(&e.y);
        e = evaluate(symmetric_part(&y));
        if converged {
            // A correction at X's rounding in norm can leave X's small components wrong when
            // X spans decades (cheap control with rcond ~ 10⁻⁹: relative residuals 3·10⁻¹⁰
            // after such a step); their residual shows it.
            let level = REFINE_ABOVE.max(4.0 * rounding_residual(&e));
            return (e.rel <= level).then_some(e);
        }
        if !(size < 0.5 * last_correction) {
            return None;
        }
        last_correction = size;
    }
    None
}

/// The eigenvalues of a closed loop after balancing (stack kernels) and the balanced 1-norm,
/// the scale of its stability margin; `None` when the QR iteration does not converge.
#[inline(always)]
pub(super) fn balanced_poles<const N: usize>(
    mut acl: Square<N>,
) -> Option<(Vec<num_complex::Complex64>, f64)> {
    if let Some(d) = diagonal_balance_on_stack(&acl) {
        // d holds powers of 2: their reciprocals, and the products below, are exact — the
        // quotients d[j]/d[i] with N divisions instead of N².
        let mut inv = [0.0; N];
        for (r, &d) in inv.iter_mut().zip(&d) {
            *r = 1.0 / d;
        }
        for (j, col) in acl.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().enumerate() {
                *v *= d[j] * inv[i];
            }
        }
    }
    Some((eigenvalues(&acl)?.to_vec(), norm1(&acl)))
}

/// The eigenvalues of A − BK if all lie to the left of −max(√ε‖H‖₁, 10nε‖D⁻¹(A − BK)D‖₁)
/// (D the closed loop's balancing), else `None`.
#[inline(always)]
fn verified_poles<const N: usize>(
    data: &Data<N>,
    k: &Wide<N>,
    h_norm: f64,
) -> Option<Vec<num_complex::Complex64>> {
    let (poles, scale) = balanced_poles(data.closed_loop(k))?;
    let margin = (BOUNDARY_TOLERANCE * h_norm).max(verification_margin(N) * scale);
    poles.iter().all(|l| l.re < -margin).then_some(poles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::simd::baseline;

    #[test]
    fn the_baseline_and_the_dispatched_path_give_the_same_solution() {
        crate::riccati::fast_path_checks::assert_product_errors_agree(2.0, |p| {
            let kernel = AtOrder {
                v: p.views().unwrap(),
                n: p.n(),
            };
            [baseline(kernel), dispatch(kernel)]
        });
    }

    #[test]
    fn the_hamiltonians_norm_is_the_formed_matrixs() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = move || crate::riccati::fast_path_checks::uniform(&mut state);
        for draw in 0..500 {
            let scale = |uniform: &mut dyn FnMut() -> f64| 2f64.powf(40.0 * uniform());
            let (sa, sg, sq) = (
                scale(&mut uniform),
                scale(&mut uniform),
                scale(&mut uniform),
            );
            let a: Square<5> = std::array::from_fn(|_| std::array::from_fn(|_| sa * uniform()));
            let g: Square<5> = std::array::from_fn(|_| std::array::from_fn(|_| sg * uniform()));
            let q: Square<5> = std::array::from_fn(|_| std::array::from_fn(|_| sq * uniform()));
            let g = if draw % 50 == 0 { zeros() } else { g };
            let formed = scaled_hamiltonian::<5, 10>(&a, &g, &q).map(|(h, _)| norm1(&h));
            let direct = scaled_hamiltonian_norm1(&a, &g, &q);
            assert_eq!(
                formed.map(f64::to_bits),
                direct.map(f64::to_bits),
                "draw {draw}"
            );
        }
    }

    #[test]
    fn the_one_input_inverse_is_the_eliminations() {
        let by_elimination = |r: f64| {
            let (inverse, _) = inverse_and_log_det(&padded_inputs(1, |_, _| r))?;
            Some(symmetric_part(&inverse))
        };
        // R⁻¹'s entry to the bit; the padding by value (the elimination leaves some of its
        // zeros negative; no product reads them).
        let bits = |m: Option<[[f64; MAX_INPUTS]; MAX_INPUTS]>| {
            m.map(|m| {
                (
                    m[0][0].to_bits(),
                    m.map(|col| col.map(|v| v + 0.0)).as_flattened()[1..].to_vec(),
                )
            })
        };
        let mut r = 1e-300;
        while r < 1e300 {
            for value in [r, -r, 3.0 * r, 8.0 * f64::EPSILON] {
                let padded = padded_inputs(1, |_, _| value);
                assert_eq!(
                    bits(padded_inverse(&padded, 1)),
                    bits(by_elimination(value))
                );
            }
            r *= 7.3;
        }
        for value in [0.0, f64::NAN, f64::INFINITY, 1.8e-15, 1.7e-15] {
            let padded = padded_inputs(1, |_, _| value);
            assert_eq!(
                bits(padded_inverse(&padded, 1)),
                bits(by_elimination(value))
            );
        }
    }
}
