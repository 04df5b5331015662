//! The discrete algebraic Riccati equation.

use super::extended::{extended_pencil_solution, Equation};
use super::problem::{
    basis_scaling, newton_step_in_subspace, schur_off_boundary, stable_subspace_solution, verify,
    Problem, Reduced, StableSubspace,
};
use super::{
    better_of, refine, rounding_floor, verification_margin, Balancing, Correction, Discrete,
    Evaluated, Evaluation, FloorWanted, Riccati, RiccatiSolution, REFINE_ABOVE,
    RETRY_UNBALANCED_ABOVE,
};
use crate::error::{Error, Result};
use crate::linalg::absolute;
use crate::linalg::padded;
use crate::linalg::sylvester::quasi_triangular_stein;
use crate::linalg::{
    combination, lu_checked, mul, mul3, norm1, norm_fro, relative_residual, symmetric_part,
    transpose,
};
use crate::lyapunov::dlyap_unverified;
use faer::Mat;
use num_complex::Complex64;
use std::cell::{Cell, RefCell};

/// Builder for the general DARE
/// **Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0**,
/// gain K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ), closed loop (A − B K, E).
///
/// # Conditions
/// R = Rᵀ (possibly singular), R + BᵀXB nonsingular at the solution, Q = Qᵀ, E nonsingular, and a
/// stabilising solution exists (for [[Q, S], [Sᵀ, R]] ≥ 0, R > 0: (E⁻¹A, E⁻¹B) stabilisable and
/// no eigenvalue of the symplectic pencil on the unit circle). A may be singular.
///
/// # Algorithm
/// **Small plants** (n ≤ 8, m ≤ 8, E = I, rcond₁(R) ≥ 10⁻²) are tried first on a fast path on
/// the stack: the structure-preserving doubling algorithm (Chu, Fan, Lin & Wang, Int. J.
/// Control 77 (2004)) for X = Q_s + A_sᵀX(I + GX)⁻¹A_s, then Hewer steps whose residual of the
/// original equation is evaluated in twofold arithmetic, so X is the exact solution for the data
/// to X's own rounding. It returns only a converged refinement with every closed-loop pole
/// inside |z| < 1 − √ε; anything else goes to the method below, so no error comes from it.
///
/// **Larger plants** (n > 8, E = I, rcond₁(R) ≥ 10⁻²) are tried next by the same doubling in
/// faer's blocked kernels (an LU and six products of order n per doubling, against the real
/// Schur form of order 2n below), then Hewer steps on the original equation until its
/// relative residual is 2ε or stops decreasing (the first with its Stein equation summed by
/// Smith's doubling), and the verification of the method below. It returns only a relative residual ≤ 10ε with every
/// closed-loop pole inside |z| < 1 − √ε and rcond(U₁) ≥ √ε (of the graph basis of the balanced
/// solution, the quantity the method below estimates); anything else goes to that method.
///
/// E and S are eliminated as for [`Care`](super::Care), then the scaling X = σY is applied.
/// The stable deflating subspace of the symplectic pencil M − zL, M = [[A_s, 0], [−Q_s/σ, I]],
/// L = [[I, σG], [0, A_sᵀ]], is that of the Cayley transform C = (M ± L)⁻¹(M ∓ L) (the sign with
/// the better conditioned factor), whose eigenvalues (z ∓ 1)/(z ± 1) lie in the open left half
/// plane exactly for |z| < 1; singular A only moves eigenvalues to z = 0 and z = ∞, which the
/// transform maps to −1 and 1. A real Schur form of C with the stable eigenvalues moved to the top
/// gives Y = U₂U₁⁻¹; Newton steps (Hewer, IEEE TAC 16 (1971)) on the equation with its cross
/// term then refine Y while the relative residual exceeds 10ε and decreases, which restores
/// working accuracy lost in the transform. A singular or nearly singular R (rcond < 10⁻⁸) is
/// regularised to R + δI, δ = √ε·max(‖R‖₁, ‖B‖₁²‖Q‖₁), for the pencil only: its stabilising
/// solution is a stabilising start for the Newton iteration on the true equation, which needs
/// (R + BᵀXB)⁻¹ but never R⁻¹.
///
/// **Second opinion.** When this route fails, or its basis has rcond(U₁) < √ε, or its residual
/// exceeds 10⁻¹⁰, the equation is solved once more through the extended pencil
/// [[A, 0, B], [−Q, Eᵀ, −S], [Sᵀ, 0, R]] − z·[[E, 0, 0], [0, Aᵀ, 0], [0, −Bᵀ, 0]]
/// (Van Dooren, SIAM J. Sci. Stat. Comput. 2 (1981); scipy's method) with an ordered real QZ
/// form, which inverts nothing; its states are rescaled by powers of 2 while the basis rows of
/// U₁ and U₂ are decades apart (X spanning many decades: DAREX 2.3 with A = [[0, ε], [0, 0]],
/// X = diag(1, 1 + ε²), refused at ε = 10¹¹ and from 10¹³ without it, is solved to ≤ 5·10⁻¹⁵
/// for ε up to 3.7·10¹⁷). Hewer's steps then refine it and the better outcome is kept.
///
/// # Errors
/// [`Error::Shape`], [`Error::NonFinite`], [`Error::NotSymmetric`] (Q, R); [`Error::Singular`]
/// for E (judged with its rows and columns equilibrated by powers of 2), R, both Cayley
/// factors, or R + BᵀXB; [`Error::EigenvalueOnBoundary`] when for some
/// pencil eigenvalue z the side of the unit circle cannot be resolved (the test of
/// [`Care`](super::Care) applied to the Cayley transform, whose eigenvalue c has
/// Re c ≈ (|z|² − 1)/|z + 1|²; the error's distance and tolerance are those of Re c); [`Error::NoStabilizingSolution`];
/// [`Error::AccuracyNotMet`] above the accepted residual (see [`Care`](super::Care)).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::Dare;
/// // A singular A (a pure delay) with a cross term.
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 0.0]];
/// let r = mat![[1.0]];
/// let s = mat![[0.0], [0.2]];
/// let sol = Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).cross(s.as_ref()).solve().unwrap();
/// assert!(sol.residual < 1e-14);
/// assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
/// ```
pub type Dare<'a> = Riccati<'a, Discrete>;

impl Dare<'_> {
    /// Computes the stabilising solution (see the type's documentation).
    pub fn solve(&self) -> Result<RiccatiSolution> {
        self.fast_then_validated(
            "dare",
            |v| Some(super::small_dare::solve_views(v, self.max_residual)),
            |builder, balancing, balanced, fast_path| {
                builder.solve_with(balancing, balanced, fast_path)
            },
        )
    }

    /// [`Dare::solve`] with or without symplectic balancing; `balanced` is set when balancing
    /// changed the pencil; `fast_path`: whether the small-plant fast path is still to be tried.
    fn solve_with(
        &self,
        balancing: Balancing,
        balanced: &Cell<bool>,
        fast_path: bool,
    ) -> Result<RiccatiSolution> {
        self.in_unit_input_weights(|p| {
            if balancing == Balancing::On {
                if fast_path {
                    if let Some(sol) = super::small_dare::solve(p, self.max_residual) {
                        return Ok(sol);
                    }
                }
                if let Some(sol) = super::doubling::solve(p, self.max_residual) {
                    return Ok(sol);
                }
            }
            solve_problem(p, balancing, balanced)
        })
    }
}

/// [`Dare::solve_with`] on validated data: the Cayley route, and where it fails or its basis is
/// ill-conditioned, the extended pencil as a second opinion (the better outcome is kept).
pub(super) fn solve_problem(
    p: &Problem,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<RiccatiSolution> {
    let (r_pencil, regularised) = pencil_weight(p);
    let red = Reduced::new(p, &r_pencil)?;
    let first = cayley_solution(p, &red, regularised, balancing, balanced);
    let settled = matches!(&first, Ok(sol)
        if sol.rcond >= SECOND_OPINION_BELOW_RCOND && sol.residual <= RETRY_UNBALANCED_ABOVE);
    if settled || p.n() == 0 {
        return first;
    }
    better_of(first, extended_solution(p, &red))
}

/// rcond of the stable basis below which the Cayley route's solution is checked against the
/// extended pencil's: √ε, below which Y = U₂U₁⁻¹ has lost more than half its digits. When X
/// spans many decades across the states the basis rows of U₁ fall to 1/√X_ii; the Cayley
/// route, whose balancing equalises the matrix rather than X, then meets a numerically
/// singular U₁ (DAREX 2.3, A = [[0, ε], [0, 0]], X = diag(1, 1 + ε²): rcond 3·10⁻⁴ at
/// ε = 10³, 10⁻⁶ at 10⁶, 10⁻¹² at 10¹², singular at 10¹¹ and from 10¹³), while the extended
/// pencil with its states rescaled ([`extended_pencil_solution`]) is solved there.
pub(super) const SECOND_OPINION_BELOW_RCOND: f64 = 1.4901161193847656e-8;

/// The DARE through the Cayley transform of its symplectic pencil (see [`Dare`]).
fn cayley_solution(
    p: &Problem,
    red: &Reduced,
    regularised: bool,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<RiccatiSolution> {
    let (basis, use_plus) = stable_basis(red, balancing, balanced)?;
    let rcond = basis.rcond;
    // First Hewer step: the closed loop at the Schur solution is U₁ZU₁⁻¹ (see
    // `cayley_closed_loop`), so its Stein equation needs no new Schur form.
    let subspace_step = |_: &Mat<f64>, res: &Mat<f64>| {
        let z = cayley_closed_loop(&basis.t11, use_plus);
        newton_step_in_subspace(&basis, &z, res, quasi_triangular_stein)
    };
    // The pencil's closed loop is the equation's only when R was not regularised.
    let cheap_first = (!regularised).then_some(&subspace_step as Correction<'_>);
    let (x, k, residual) = refined_solution(p, red, basis.y.clone(), REFINE_ABOVE, cheap_first)?;
    let refined = verify_dare(p, red, x, k, (residual, rcond));
    if regularised || !matches!(refined, Err(Error::NoStabilizingSolution { .. })) {
        return refined;
    }
    // As for the CARE: Hewer's steps can leave the stabilising solution when a closed-loop pole
    // is near the unit circle; the subspace solution is stabilising by construction (unless R
    // was regularised for the pencil: then it solves another equation).
    let x0 = red.to_original(&basis.y);
    let subspace =
        gain_and_residual(p, &x0).and_then(|(k0, res0)| verify_dare(p, red, x0, k0, (res0, rcond)));
    better_of(refined, subspace)
}

/// The DARE through its extended pencil ([`extended_pencil_solution`]), refined by Hewer's
/// steps on the reduced equation as on the Cayley route; the unrefined solution if the
/// refined one is not stabilising.
fn extended_solution(p: &Problem, red: &Reduced) -> Result<RiccatiSolution> {
    let sub = extended_pencil_solution(p, Equation::Dare, None)?;
    let (x, k, residual) = refined_solution(p, red, p.reduced_unknown(&sub.x), REFINE_ABOVE, None)?;
    let refined = verify_dare(p, red, x, k, (residual, sub.rcond));
    if !matches!(refined, Err(Error::NoStabilizingSolution { .. })) {
        return refined;
    }
    let (k0, res0) = gain_and_residual(p, &sub.x)?;
    better_of(refined, verify_dare(p, red, sub.x, k0, (res0, sub.rcond)))
}

/// [`verify`] with the DARE's stability test.
pub(super) fn verify_dare(
    p: &Problem,
    red: &Reduced,
    x: Mat<f64>,
    k: Mat<f64>,
    (residual, rcond): (f64, f64),
) -> Result<RiccatiSolution> {
    let n = p.n();
    verify(
        "dare",
        p,
        red.e_lu.as_ref(),
        x,
        k,
        (residual, rcond),
        |l, _| l.norm() >= 1.0 - verification_margin(n),
    )
}

/// Y refined by Hewer's method from `y0` towards the relative residual `target` (see
/// [`refine`]; `cheap_first` is an optional first correction), mapped back to X, with the gain
/// and the original equation's relative residual.
pub(super) fn refined_solution(
    p: &Problem,
    red: &Reduced,
    y0: Mat<f64>,
    target: f64,
    cheap_first: Option<Correction<'_>>,
) -> Result<(Mat<f64>, Mat<f64>, f64)> {
    // The residual evaluation forms the gain K(Y) the Hewer step needs: keep the last one.
    let last: RefCell<Option<Evaluation>> = RefCell::new(None);
    let y = refine(
        y0,
        target,
        |y, wanted| {
            let ((res, rel, floor), k) = s_form(p, red, y, wanted)?;
            *last.borrow_mut() = Some(Evaluation {
                y: y.clone(),
                k,
                rel,
            });
            Ok((res, rel, floor))
        },
        &|y, res| {
            let cached = match &*last.borrow() {
                Some(e) if &e.y == y => Some(e.k.clone()),
                _ => None,
            };
            let k = match cached {
                Some(k) => k,
                None => s_form(p, red, y, FloorWanted::No)?.1,
            };
            hewer_step(red, &k, res)
        },
        cheap_first,
    )?;
    let x = red.to_original(&y);
    crate::linalg::check_result("dare solution", x.as_ref())?;
    // Without a descriptor the reduced equation *is* the original one (same data, same
    // operations), so the last evaluation at the returned Y already gave K and the residual.
    match (last.into_inner(), &p.e) {
        (Some(e), None) if e.y == y => Ok((x, e.k, e.rel)),
        _ => {
            let (k, residual) = gain_and_residual(p, &x)?;
            Ok((x, k, residual))
        }
    }
}

/// The stable deflating subspace of the (scaled) symplectic pencil through its Cayley
/// transform, and which transform was used (`true`: C = (M + L)⁻¹(M − L)).
fn stable_basis(
    red: &Reduced,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<(StableSubspace, bool)> {
    let n = red.a.nrows();
    let (sigma, scaling) = basis_scaling(red, Equation::Dare, balancing, balanced);
    // M ± L for M = [[A_s, 0], [−Q_s/σ, I]], L = [[I, σG], [0, A_sᵀ]], formed entry by entry
    // (and balanced: T⁻¹(M ± L)T, whose identity blocks stay identities).
    let pencil = |sign: f64| {
        padded::from_fn(2 * n, 2 * n, |i, j| {
            let eye = f64::from(u8::from(i == j));
            let entry = match (i < n, j < n) {
                (true, true) => red.a[(i, j)] + sign * eye,
                (true, false) => sign * sigma * red.g[(i, j - n)],
                (false, true) => -red.q[(i - n, j)] / sigma,
                (false, false) => eye + sign * red.a[(j - n, i - n)],
            };
            scaling.as_ref().map_or(entry, |s| entry * s.factor(i, j))
        })
    };
    let (plus, minus) = (pencil(1.0), pencil(-1.0));
    let (cayley, use_plus) = cayley_transform(&plus, &minus)?;
    let to_z = |c: Complex64| {
        let one = Complex64::new(1.0, 0.0);
        if use_plus {
            (one + c) / (one - c)
        } else {
            (c + one) / (c - one)
        }
    };
    let schur = schur_off_boundary("dare", &cayley, to_z)?;
    let basis = stable_subspace_solution("dare", "the symplectic pencil", schur, n, sigma)?;
    let basis = match scaling {
        Some(scaling) => basis.unbalanced(scaling),
        None => basis,
    };
    Ok((basis, use_plus))
}

/// The closed loop in the stable basis of the Cayley form: with C U = U T (Re λ(T) < 0) and
/// c = (z − 1)/(z + 1) (`use_plus`) the pencil satisfies M U = L U Z, Z = (I − T)⁻¹(I + T), and
/// the first block row gives A_cl = (I + GY)⁻¹A_s = U₁ Z U₁⁻¹; for c = (z + 1)/(z − 1), Z is the
/// negative. I − T has eigenvalues 1 − c with |1 − c| > 1, so the block back-substitution is
/// well conditioned, and it keeps T's block structure exactly (zeros stay zeros).
fn cayley_closed_loop(t: &Mat<f64>, use_plus: bool) -> Mat<f64> {
    let n = t.nrows();
    let blocks = crate::linalg::schur::diagonal_blocks(n, |k| t[(k + 1, k)]);
    let eye = |i: usize, j: usize| f64::from(u8::from(i == j));
    let lhs = |i: usize, j: usize| eye(i, j) - t[(i, j)];
    let sign = if use_plus { 1.0 } else { -1.0 };
    let mut z = padded::zeros(n, n);
    for j in 0..n {
        for &(k0, p) in blocks.iter().rev() {
            let mut rhs = [0.0f64; 2];
            for (ii, slot) in rhs.iter_mut().enumerate().take(p) {
                let i = k0 + ii;
                let mut v = eye(i, j) + t[(i, j)];
                for r in k0 + p..n {
                    v -= lhs(i, r) * z[(r, j)];
                }
                *slot = v;
            }
            if p == 1 {
                z[(k0, j)] = rhs[0] / lhs(k0, k0);
            } else {
                let (a, b, c, d) = (
                    lhs(k0, k0),
                    lhs(k0, k0 + 1),
                    lhs(k0 + 1, k0),
                    lhs(k0 + 1, k0 + 1),
                );
                let det = a * d - b * c;
                z[(k0, j)] = (d * rhs[0] - b * rhs[1]) / det;
                z[(k0 + 1, j)] = (a * rhs[1] - c * rhs[0]) / det;
            }
        }
    }
    padded::from_fn(n, n, |i, j| sign * z[(i, j)])
}

/// rcond above which M + L is used for the Cayley transform without trying M − L.
const WELL_CONDITIONED_CAYLEY: f64 = 1e-3;

/// The Cayley transform of the pencil M − zL: C = (M + L)⁻¹(M − L), eigenvalues
/// c = (z − 1)/(z + 1) (flag `true`), or C = (M − L)⁻¹(M + L), c = (z + 1)/(z − 1) (`false`).
/// M + L is used when it is well conditioned, otherwise the better conditioned of the two.
fn cayley_transform(plus: &Mat<f64>, minus: &Mat<f64>) -> Result<(Mat<f64>, bool)> {
    let lu_plus = lu_checked("M + L (Cayley transform)", plus.as_ref());
    if let Ok(lp) = &lu_plus {
        if lp.rcond >= WELL_CONDITIONED_CAYLEY {
            return Ok((lp.solve(minus.as_ref()), true));
        }
    }
    match (
        lu_plus,
        lu_checked("M − L (Cayley transform)", minus.as_ref()),
    ) {
        (Ok(lp), Ok(lm)) if lp.rcond >= lm.rcond => Ok((lp.solve(minus.as_ref()), true)),
        (_, Ok(lm)) => Ok((lm.solve(plus.as_ref()), false)),
        (Ok(lp), Err(_)) => Ok((lp.solve(minus.as_ref()), true)),
        (Err(e), Err(_)) => Err(e),
    }
}

/// Parts of the DARE at Y: (AᵀYA, AᵀYB, R + BᵀYB) for the given A, B, R.
struct DareTerms {
    atya: Mat<f64>,
    atyb: Mat<f64>,
    gain_lu: crate::linalg::CheckedLu,
}

fn terms(a: &Mat<f64>, b: &Mat<f64>, r: &Mat<f64>, y: &Mat<f64>) -> Result<DareTerms> {
    let ya = mul(y.as_ref(), a.as_ref());
    let yb = mul(y.as_ref(), b.as_ref());
    let atya = mul(a.transpose(), ya.as_ref());
    let atyb = mul(a.transpose(), yb.as_ref());
    let rbyb = r + mul(b.transpose(), yb.as_ref());
    let gain_lu = lu_checked("R + BᵀXB", symmetric_part(rbyb.as_ref()).as_ref())?;
    Ok(DareTerms {
        atya,
        atyb,
        gain_lu,
    })
}

/// The R used to build the pencil: R itself, or R + δI with δ = √ε·max(‖R‖₁, ‖B‖₁²‖Q‖₁) when R
/// is singular or nearly so (rcond < 10⁻⁸). The regularised problem has a stabilising gain for
/// the same (A, B), from which Hewer's Newton iteration on the *true* equation — which needs only
/// (R + BᵀXB)⁻¹, never R⁻¹ — converges to the true solution (DAREX 1.1, 1.2, 1.4).
/// The flag says whether R was regularised.
pub(super) fn pencil_weight(p: &Problem) -> (Mat<f64>, bool) {
    match lu_checked("r", p.r.as_ref()) {
        Ok(lu) if lu.rcond >= 1e-8 => (p.r.clone(), false),
        _ => {
            let scale = norm1(p.r.as_ref())
                .max(norm1(p.b.as_ref()).powi(2) * norm1(p.q.as_ref()))
                .max(f64::MIN_POSITIVE);
            let delta = f64::EPSILON.sqrt() * scale;
            let m = p.r.nrows();
            let regularised =
                padded::from_fn(m, m, |i, j| p.r[(i, j)] + if i == j { delta } else { 0.0 });
            (regularised, true)
        }
    }
}

/// The E-reduced equation with its cross term, (Ã, B̃, Q, R, S), at Y: the residual
/// ÃᵀYÃ − Y − (ÃᵀYB̃ + S)(R + B̃ᵀYB̃)⁻¹(B̃ᵀYÃ + Sᵀ) + Q, its relative size, and the gain.
fn s_form(
    p: &Problem,
    red: &Reduced,
    y: &Mat<f64>,
    floor: FloorWanted,
) -> Result<(Evaluated, Mat<f64>)> {
    let t = terms(&red.a_e, &red.b, &p.r, y)?;
    let l = combination(&[(1.0, t.atyb.as_ref()), (1.0, p.s.as_ref())]);
    let k = t.gain_lu.solve(transpose(l.as_ref()).as_ref());
    let quad = mul(l.as_ref(), k.as_ref());
    // The relative size is that of the residual as computed (as `gain_and_residual` reports
    // it); the Newton step gets its symmetric part.
    let res = combination(&[
        (1.0, t.atya.as_ref()),
        (-1.0, y.as_ref()),
        (-1.0, quad.as_ref()),
        (1.0, p.q.as_ref()),
    ]);
    let terms = [
        norm_fro(t.atya.as_ref()),
        norm_fro(y.as_ref()),
        norm_fro(quad.as_ref()),
        norm_fro(p.q.as_ref()),
    ];
    let rel = relative_residual(res.as_ref(), &terms);
    if !floor.at(rel) {
        return Ok(((symmetric_part(res.as_ref()), rel, 0.0), k));
    }
    let abs_a = absolute(red.a_e.as_ref());
    let floor = rounding_floor(
        &[
            norm_fro(
                mul3(
                    abs_a.transpose(),
                    absolute(y.as_ref()).as_ref(),
                    abs_a.as_ref(),
                )
                .as_ref(),
            ),
            terms[1],
            norm_fro(mul(absolute(l.as_ref()).as_ref(), absolute(k.as_ref()).as_ref()).as_ref()),
            terms[3],
        ],
        &terms,
    );
    Ok(((symmetric_part(res.as_ref()), rel, floor), k))
}

/// Hewer's Newton step at the gain K = K(Y): A_clᵀ Δ A_cl − Δ + Res(Y) = 0, A_cl = Ã − B̃K.
fn hewer_step(red: &Reduced, k: &Mat<f64>, res: &Mat<f64>) -> Result<Mat<f64>> {
    let bk = mul(red.b.as_ref(), k.as_ref());
    let acl = combination(&[(1.0, red.a_e.as_ref()), (-1.0, bk.as_ref())]);
    dlyap_unverified(transpose(acl.as_ref()).as_ref(), res.as_ref())
}

/// K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ) and the relative residual of the original equation.
fn gain_and_residual(p: &Problem, x: &Mat<f64>) -> Result<(Mat<f64>, f64)> {
    let t = terms(&p.a, &p.b, &p.r, x)?;
    let l = combination(&[(1.0, t.atyb.as_ref()), (1.0, p.s.as_ref())]);
    let k = t.gain_lu.solve(transpose(l.as_ref()).as_ref());
    let etxe = match &p.e {
        Some(e) => mul3(e.transpose(), x.as_ref(), e.as_ref()),
        None => x.clone(),
    };
    let quad = mul(l.as_ref(), k.as_ref());
    let res = combination(&[
        (1.0, t.atya.as_ref()),
        (-1.0, etxe.as_ref()),
        (-1.0, quad.as_ref()),
        (1.0, p.q.as_ref()),
    ]);
    let rel = relative_residual(
        res.as_ref(),
        &[
            norm_fro(t.atya.as_ref()),
            norm_fro(etxe.as_ref()),
            norm_fro(quad.as_ref()),
            norm_fro(p.q.as_ref()),
        ],
    );
    Ok((k, rel))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::riccati::fast_path_checks::random_problem;

    #[test]
    fn reused_last_evaluation_is_exactly_the_final_check() {
        // Without E the Cayley path reports K and the residual from refine's last evaluation;
        // they must be bit for bit what the original equation's check computes at the
        // returned X. (The fast path for small plants forms them in twofold arithmetic.)
        let a = padded::from_fn(3, 3, |i, j| {
            [[1.1, 0.4, 0.0], [-0.6, 0.9, 0.3], [0.2, 0.0, 0.5]][i][j]
        });
        let b = padded::from_fn(3, 2, |i, j| [[0.0, 1.0], [1.0, 0.0], [0.5, 0.3]][i][j]);
        let q = padded::identity(3, 3);
        let r = padded::from_fn(2, 2, |i, j| [[2.0, 0.1], [0.1, 1.0]][i][j]);
        let s = padded::from_fn(3, 2, |i, j| 0.05 * (i + j) as f64);
        let p = Problem::new(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
            Some(s.as_ref()),
            None,
        )
        .unwrap();
        let sol = solve_problem(&p, Balancing::On, &Cell::new(false)).unwrap();
        let (k, residual) = gain_and_residual(&p, &sol.x).unwrap();
        assert_eq!(k, sol.k);
        assert_eq!(residual, sol.residual);
    }

    #[test]
    fn extended_pencil_route_agrees_with_the_cayley_route() {
        // The second opinion must solve the same general equation: a descriptor, a cross term,
        // a singular A (eigenvalues at 0 and ∞ in the pencil) and a singular R.
        let a = padded::from_fn(3, 3, |i, j| {
            [[1.1, 0.4, 0.0], [-0.6, 0.9, 0.3], [0.0, 0.0, 0.0]][i][j]
        });
        let b = padded::from_fn(3, 2, |i, j| [[0.0, 1.0], [1.0, 0.0], [0.5, 0.3]][i][j]);
        let q = padded::from_fn(3, 3, |i, j| if i == j { 1.0 + i as f64 } else { 0.1 });
        let e = padded::from_fn(3, 3, |i, j| {
            [[2.0, 0.1, 0.0], [0.0, 1.5, -0.2], [0.1, 0.0, 1.0]][i][j]
        });
        let s = padded::from_fn(3, 2, |i, j| 0.05 * (i + j) as f64);
        for r in [
            padded::from_fn(2, 2, |i, j| [[2.0, 0.1], [0.1, 1.0]][i][j]),
            padded::from_fn(2, 2, |i, j| [[1.0, 0.0], [0.0, 0.0]][i][j]),
        ] {
            let p = Problem::new(
                a.as_ref(),
                b.as_ref(),
                q.as_ref(),
                r.as_ref(),
                Some(s.as_ref()),
                Some(e.as_ref()),
            )
            .unwrap();
            let (r_pencil, _) = pencil_weight(&p);
            let red = Reduced::new(&p, &r_pencil).unwrap();
            let extended = extended_solution(&p, &red).unwrap();
            let reference = Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .cross(s.as_ref())
                .descriptor(e.as_ref())
                .solve()
                .unwrap();
            assert!(extended.residual < 1e-14, "{:e}", extended.residual);
            // The subspace itself, before Hewer's steps (which would repair a wrong start).
            let sub = extended_pencil_solution(&p, Equation::Dare, None).unwrap();
            let (x_err, k_err) = (
                (&sub.x - &reference.x).norm_max() / reference.x.norm_max(),
                (&sub.k - &reference.k).norm_max() / reference.k.norm_max(),
            );
            assert!(x_err <= 1e-13 && k_err <= 1e-13, "{x_err:e} {k_err:e}");
            assert!((&extended.x - &reference.x).norm_max() <= 1e-13 * reference.x.norm_max());
            assert!((&extended.k - &reference.k).norm_max() <= 1e-13 * reference.k.norm_max());
        }
    }

    #[test]
    fn subspace_hewer_step_equals_the_exact_one() {
        // A 3-state DARE with a complex closed-loop pair; the Schur solution's residual is
        // rounding-level, so compare the two steps for a synthetic, well-scaled Res instead.
        let a = padded::from_fn(3, 3, |i, j| {
            [[1.1, 0.4, 0.0], [-0.6, 0.9, 0.3], [0.2, 0.0, 0.5]][i][j]
        });
        let b = padded::from_fn(3, 1, |i, _| [0.0, 1.0, 0.5][i]);
        let q = padded::identity(3, 3);
        let r = padded::from_fn(1, 1, |_, _| 2.0);
        let p = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, None).unwrap();
        let red = Reduced::new(&p, &p.r).unwrap();
        let (basis, use_plus) = stable_basis(&red, Balancing::On, &Cell::new(false)).unwrap();
        let res = padded::from_fn(3, 3, |i, j| 1e-3 * (1.0 + (i + j) as f64));
        let (_, k) = s_form(&p, &red, &basis.y, FloorWanted::No).unwrap();
        let exact = hewer_step(&red, &k, &res).unwrap();
        let z = cayley_closed_loop(&basis.t11, use_plus);
        let cheap = newton_step_in_subspace(&basis, &z, &res, quasi_triangular_stein).unwrap();
        assert!((&cheap - &exact).norm_max() <= 1e-12 * exact.norm_max());
    }

    #[test]
    fn cayley_closed_loop_inverts_the_transform_block_by_block() {
        // Stable quasi-triangular T with a 2×2 block (eigenvalues −0.5 ± 0.8i) and two 1×1.
        let t = padded::from_fn(4, 4, |i, j| {
            [
                [-0.3, 0.7, 0.2, -0.1],
                [0.0, -0.5, 0.4, 0.3],
                [0.0, 0.0, -0.5, 0.8],
                [0.0, 0.0, -0.8, -0.5],
            ][i][j]
        });
        let eye = padded::identity(4, 4);
        for use_plus in [true, false] {
            let z = cayley_closed_loop(&t, use_plus);
            let sign = if use_plus { 1.0 } else { -1.0 };
            // (I − T) Z = ±(I + T), and Z keeps T's block structure exactly.
            let lhs = mul((&eye - &t).as_ref(), z.as_ref());
            let rhs = padded::from_fn(4, 4, |i, j| sign * (eye[(i, j)] + t[(i, j)]));
            assert!((&lhs - &rhs).norm_max() < 1e-15);
            for (i, j) in [(1, 0), (2, 0), (2, 1), (3, 0), (3, 1)] {
                assert_eq!(z[(i, j)], 0.0, "({i}, {j})");
            }
            assert!(z[(3, 2)] != 0.0);
        }
    }

    #[test]
    fn cayley_transform_avoids_a_singular_factor() {
        let singular = padded::from_fn(2, 2, |_, _| 1.0);
        let eye = padded::identity(2, 2);
        // M + L singular: C = (M − L)⁻¹(M + L).
        let (c, use_plus) = cayley_transform(&singular, &eye).unwrap();
        assert!(!use_plus);
        assert_eq!(c, singular);
        // M + L well conditioned: it is used without looking at M − L.
        let (c, use_plus) = cayley_transform(&eye, &singular).unwrap();
        assert!(use_plus);
        assert_eq!(c, singular);
        // Both singular: the error names M + L.
        assert!(matches!(
            cayley_transform(&singular, &singular),
            Err(Error::Singular { .. })
        ));
    }

    #[test]
    fn small_fast_path_agrees_with_the_cayley_path_and_takes_well_conditioned_equations() {
        // (Its accuracy against high-precision references: tests/riccati_lqr.rs.)
        crate::riccati::fast_path_checks::assert_fast_path_agrees(
            1..=8,
            1.5,
            5,
            |p| solve_problem(p, Balancing::On, &Cell::new(false)),
            (
                |p: &Problem| crate::riccati::small_dare::solve(p, 1e-8),
                crate::riccati::fast_path_checks::Expect::EveryDraw,
            ),
            |l| l.norm() < 1.0,
        );
    }

    #[test]
    fn small_fast_path_by_blocks_agrees_with_the_cayley_path_on_unreached_states() {
        // Sampled plants with one to n − 1 states the inputs do not reach, in permuted
        // positions: the fast path splits the equation (`small_dare::solution_by_blocks`) and
        // solves the Hewer corrections by blocks; every draw taken, to the same accuracy.
        crate::riccati::fast_path_checks::assert_fast_path_agrees_with_unreached_states(
            (1.5, (0.5, 0.15)),
            29,
            |p| solve_problem(p, Balancing::On, &Cell::new(false)),
            |p: &Problem| crate::riccati::small_dare::solve(p, 1e-8),
            |l| l.norm() < 1.0,
        );
    }

    #[test]
    fn small_fast_path_declines_what_it_cannot_verify() {
        let take = |p: &Problem| crate::riccati::small_dare::solve(p, 1e-8).is_some();
        crate::riccati::fast_path_checks::assert_dare_route_declines(4, take);
        // More than 8 states: left to the doubling and Cayley routes.
        let mut state = 3u64;
        assert!(!take(&random_problem(9, 2, false, 1.5, &mut state)));
    }
}
