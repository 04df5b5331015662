//! The continuous algebraic Riccati equation.

use super::extended::{extended_pencil_solution, two_equation_residual, Equation};
use super::problem::{
    basis_scaling, newton_step_in_subspace, poles_and_scale, schur_off_boundary,
    stable_subspace_solution, verify, Problem, Reduced, StableSubspace,
};
use super::{
    better_of, refine, rounding_floor, verification_margin, Balancing, Continuous, Correction,
    Evaluated, Evaluation, FloorWanted, Riccati, RiccatiSolution,
};
use crate::cost::check_positive_definite;
use crate::error::{Error, Result};
use crate::linalg::absolute;
use crate::linalg::padded;
use crate::linalg::sylvester::quasi_triangular_sylvester;
use crate::linalg::{
    combination, mul, norm_fro, relative_residual, symmetric_combination, transpose,
};
use crate::lyapunov::lyap_unverified;
use faer::Mat;
use std::cell::{Cell, RefCell};

/// Builder for the general CARE **Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0**,
/// gain K = R⁻¹(Bᵀ X E + Sᵀ), closed loop (A − B K, E).
///
/// # Conditions
/// R = Rᵀ > 0; Q = Qᵀ; E nonsingular; a stabilising solution exists — with
/// [[Q, S], [Sᵀ, R]] ≥ 0 this holds iff (E⁻¹A, E⁻¹B) is stabilisable and the Hamiltonian has no
/// eigenvalue on the imaginary axis.
///
/// # Algorithm
/// E is eliminated (Ã = E⁻¹A, B̃ = E⁻¹B, Y = EᵀXE) and so is S (A_s = Ã − B̃R⁻¹Sᵀ,
/// Q_s = Q − SR⁻¹Sᵀ). With the scaling X = σY, σ² = ‖Q_s‖₁/‖G‖₁, G = B̃R⁻¹B̃ᵀ, the Hamiltonian
/// H = [[A_s, −σG], [−Q_s/σ, −A_sᵀ]] is reduced to real Schur form and its n stable eigenvalues
/// are moved to the top (Laub, "A Schur method for solving algebraic Riccati equations",
/// IEEE TAC 24 (1979)); Y = U₂U₁⁻¹ from the Schur vectors. Newton steps (Kleinman, IEEE TAC 13
/// (1968)) refine Y while the relative residual exceeds 10ε, decreases, and lies above the
/// rounding floor of its own evaluation; the residual is formed as A_sᵀY + YA_s − WᵀR⁻¹W + Q_s
/// with W = B̃ᵀY, never with G, whose rounding would hide Y's error in the directions where G
/// is small (large X with a moderate gain, inputs in different units). Finally the closed loop
/// is checked to be stable.
///
/// **Small plants** (n ≤ 8, m ≤ 8, E = I, rcond₁(R) ≥ 10⁻²) are tried first on a fast path
/// on the stack: the matrix sign function of the same scaled Hamiltonian (Byers, Linear Algebra
/// Appl. 85 (1987)), then Kleinman steps whose residual of the original equation is evaluated
/// in twofold (double-double) arithmetic — mixed-precision iterative refinement, so X is the
/// exact solution for the data to X's own rounding (the truck seat's within one ulp of a
/// 60-digit reference in every entry). It returns only a converged refinement with every
/// closed-loop pole farther than √ε‖H‖₁ from the axis; anything else goes to the Schur method
/// below, so no error comes from it. See docs/algorithms.md.
///
/// **Inputs in very different units** (the singular values of B̃L⁻ᵀ, R = LLᵀ, spread over more
/// than a decade): the Hamiltonian's eigenvalues carry G's rounding, so when it refuses such an
/// equation or solves it above the accepted residual, the equation is solved once more through
/// the extended pencil below (then Newton-refined) and the better outcome kept. CAREX 4.4
/// (211 inputs), refused by the Hamiltonian's boundary test, is solved so to a residual of
/// 4·10⁻¹⁴, where scipy returns 3·10⁻⁵ and slycot refuses.
///
/// **Refused at the boundary**: when the Hamiltonian's boundary test refuses an eigenvalue,
/// the equation is solved once more through the extended pencil, which tests its own
/// eigenvalues, and the better outcome kept — so an eigenvalue on the axis is refused by both,
/// while one the Hamiltonian cannot resolve only because G dominates its norm is not. Cheap
/// control is the case: on the truck seat with r = 10⁻¹¹…10⁻¹⁶ (fast pole ~r^(−1/2), slowest
/// −0.316) the Hamiltonian refuses, the pencil solves to a forward error of 2·10⁻¹⁶ (60-digit
/// references); scipy refuses r = 10⁻¹², slycot loses every digit.
///
/// **Ill-conditioned R** (1-norm rcond < 10⁻²): G = B̃R⁻¹B̃ᵀ carries R⁻¹'s rounding error into
/// X, and Newton refinement cannot remove it (the residual it drives to zero is evaluated with
/// the same G). Such an equation is solved instead through the extended pencil
/// [[A, 0, B], [−Q, −Aᵀ, −S], [Sᵀ, Bᵀ, R]] − λ·diag(E, Eᵀ, 0) (Van Dooren, SIAM J. Sci. Stat.
/// Comput. 2 (1981); Arnold & Laub, Proc. IEEE 72 (1984)): norm scaling and symplectic
/// balancing, a QR compression of its last block column, an ordered real QZ, and
/// X = U₂(EU₁)⁻¹, K = −U₃U₁⁻¹ from the stable deflating subspace — R⁻¹ is never formed. On a
/// family with R = U diag(1, d) Uᵀ the forward error falls from 1.3·10⁻⁷ (Hamiltonian) to
/// 1.4·10⁻¹² at d = 10⁻¹⁰ (`tests/data/ill_conditioned_r.py`). See
/// [`RiccatiSolution::residual`] for what is reported then. The gain is the pencil's −U₃U₁⁻¹
/// or R⁻¹(BᵀXE + Sᵀ), whichever has the smaller residual; and when the pencil's solution is
/// above 10ε while G's rounding (≈ εκ(R)²‖B‖²‖X‖²/‖R‖) stays below that of the other terms —
/// a weak input — the Hamiltonian's refined solution is computed too and the better one kept.
///
/// # Errors
/// [`Error::Shape`], [`Error::NonFinite`], [`Error::NotSymmetric`] (Q, R);
/// [`Error::NotPositiveDefinite`] (R); [`Error::Singular`] (E, judged with its rows
/// and columns equilibrated by powers of 2, so not for its units alone);
/// [`Error::EigenvalueOnBoundary`] when the sign of Re λ of a Hamiltonian eigenvalue cannot be
/// resolved (and the extended pencil's second opinion, with its own test below, fails too):
/// |Re λ| ≤ 10·2n·ε·‖H‖₁·κ(λ), with κ(λ) the eigenvalue's condition number (computed
/// only for |Re λ| ≤ √ε‖H‖₁). An axis eigenvalue with a Jordan block is moved off the axis by
/// O(√ε‖H‖) in floating point; without the κ test the solver would return a closed loop that is
/// only marginally stable (slycot's failure on CAREX 2.5);
/// [`Error::NoStabilizingSolution`] when U₁ is singular (not stabilisable) or the closed loop is
/// not stable. On the extended-pencil path the same boundary test is made on the pencil's
/// eigenvalues (|Re λ| ≤ 10·2n·ε·(‖M̃‖₁ + |λ|‖L̃‖₁)·κ(λ), κ from the triangular form, computed
/// for |Re λ| ≤ √ε·max(|λ|, ‖M̃‖₁/‖L̃‖₁)), an eigenvalue with |β| ≤ 8ε‖L̃‖₁ counts as infinite
/// (R singular at working precision) and then gives `NoStabilizingSolution` with that reason,
/// and a rejected QZ swap gives [`Error::SwapRejected`].
/// [`Error::AccuracyNotMet`] when the verified solution's relative residual exceeds
/// [`DEFAULT_MAX_RESIDUAL`](crate::DEFAULT_MAX_RESIDUAL) (√ε), or the bound set with
/// [`max_residual`](super::Riccati::max_residual): the equation is too ill-conditioned for
/// double precision, and the error says which residual was reached.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::Care;
/// // Double integrator with a cross term and a descriptor E = 2I.
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let r = mat![[1.0]];
/// let s = mat![[0.1], [0.0]];
/// let e = mat![[2.0, 0.0], [0.0, 2.0]];
/// let sol = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
///     .cross(s.as_ref()).descriptor(e.as_ref()).solve().unwrap();
/// assert!(sol.residual < 1e-14);
/// assert!(sol.poles.iter().all(|p| p.re < 0.0));
/// ```
pub type Care<'a> = Riccati<'a, Continuous>;

impl Care<'_> {
    /// Computes the stabilising solution (see the type's documentation).
    pub fn solve(&self) -> Result<RiccatiSolution> {
        // The small-plant fast path on the caller's data first, after the definiteness test
        // the validating path starts with.
        self.fast_then_validated(
            "care",
            |v| {
                self.r_positive_definite()
                    .then(|| super::small::solve_views(v, self.max_residual))
            },
            |builder, balancing, balanced, fast_path| {
                builder.solve_with(balancing, balanced, fast_path)
            },
        )
    }

    /// [`Care::solve`] with or without symplectic balancing; `balanced` is set when balancing
    /// changed the Hamiltonian; `fast_path`: whether the small-plant fast path is still to be
    /// tried.
    fn solve_with(
        &self,
        balancing: Balancing,
        balanced: &Cell<bool>,
        fast_path: bool,
    ) -> Result<RiccatiSolution> {
        check_positive_definite("r", self.r)?;
        self.in_unit_input_weights(|p| self.solve_problem(p, balancing, balanced, fast_path))
    }

    /// [`Care::solve_with`] on validated data.
    fn solve_problem(
        &self,
        p: &Problem,
        balancing: Balancing,
        balanced: &Cell<bool>,
        fast_path: bool,
    ) -> Result<RiccatiSolution> {
        if balancing == Balancing::On && fast_path {
            if let Some(sol) = super::small::solve(p, self.max_residual) {
                return Ok(sol);
            }
        }
        let r_rcond = crate::linalg::lu_checked("r", p.r.as_ref())?.rcond;
        if balancing == Balancing::On {
            if let Some(sol) = super::care_doubling::solve(p, self.max_residual) {
                return Ok(sol);
            }
        }
        if p.n() > 0 && r_rcond < EXTENDED_PENCIL_BELOW {
            return ill_conditioned_r_solution(p, r_rcond, balancing, balanced);
        }
        let first = hamiltonian_solution(p, balancing, balanced);
        let settled = matches!(&first, Ok(sol) if sol.residual <= self.max_residual);
        let refused_at_the_boundary = matches!(first, Err(Error::EigenvalueOnBoundary { .. }));
        if settled
            || !(refused_at_the_boundary || input_spread(p) > SECOND_OPINION_ABOVE_INPUT_SPREAD)
        {
            return first;
        }
        better_of(first, pencil_second_opinion(p))
    }
}

/// The CARE with an ill-conditioned R (rcond₁ < [`EXTENDED_PENCIL_BELOW`]): the extended
/// pencil; when it fails or its solution is above 10ε, the pencil once more without the norm
/// scaling (σ = 1, scipy's pencil), and then, for rcond₁(R) ≥ √ε, the Hamiltonian's refined
/// solution as well; the best by the two-equation residual (the first error if all fail).
///
/// The norm scaling σ² = ‖Q‖‖R‖/‖B‖² balances the pencil's Q and R blocks and ignores how B
/// compares with R in the column the QR compression removes: a randomised sweep found n = 1,
/// B ~ 10⁷, Q ~ 10⁻¹⁷ with X resolved to 8·10⁻⁸ (σ = 1: 8·10⁻¹⁶), and other cases that lose
/// with σ = 1 instead. For R singular at working precision only the pencil is trusted: at
/// κ(R) = 10¹⁵ the Hamiltonian returns an X that is off by 60 % with a two-equation residual at
/// rounding level (a backward-stable answer for R + δR, ‖δR‖ ~ ε‖R‖, whose smallest eigenvalue
/// is another).
fn ill_conditioned_r_solution(
    p: &Problem,
    r_rcond: f64,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<RiccatiSolution> {
    let e_lu = match &p.e {
        Some(e) => Some(crate::linalg::lu_checked_equilibrated("e", e.as_ref())?),
        None => None,
    };
    let pencil = |sigma: Option<f64>| {
        extended_pencil_solution(p, Equation::Care, sigma).and_then(|sub| {
            let (k, residual) = better_gain(p, &sub.x, sub.k)?;
            verify_care(p, e_lu.as_ref(), sub.x, k, (residual, sub.rcond))
        })
    };
    let at_working_accuracy =
        |sol: &Result<RiccatiSolution>| matches!(sol, Ok(s) if s.residual <= super::REFINE_ABOVE);
    let first = pencil(None);
    if at_working_accuracy(&first) {
        return first;
    }
    let extended = better_of(first, pencil(Some(1.0)));
    if at_working_accuracy(&extended) || r_rcond < HAMILTONIAN_SECOND_OPINION_FROM {
        return extended;
    }
    // G carries R⁻¹'s rounding, κ(R)ε relative, which for κ(R) ≤ 1/√ε leaves the Hamiltonian's
    // refined X a backward-stable answer to the given R: a weak input (B ~ 10⁻⁸ against Q ~ 10²)
    // had the pencil at 6·10⁻¹¹ and the Hamiltonian at ε, an unstable one with B ~ 10⁻⁷ the
    // pencil at 5·10⁻⁸ (scipy 6·10⁻⁷) and the Hamiltonian at 10⁻¹⁵. Both are judged by the same
    // two-equation residual.
    let hamiltonian = hamiltonian_solution(p, balancing, balanced).map(|sol| {
        let residual = two_equation_residual(p, &sol.x, &sol.k);
        RiccatiSolution { residual, ..sol }
    });
    better_of(extended, hamiltonian)
}

/// The pencil's gain K = −U₃U₁⁻¹ or R⁻¹(BᵀXE + Sᵀ) from the pencil's X, whichever has the
/// smaller two-equation residual, with that residual. The pencil's K is accurate relative to
/// the pencil's scale, so a gain far below it loses its relative digits: R = U diag(…)Uᵀ with
/// κ(R) = 116 and B ~ 10⁻⁸ gave K with relative error 6·10⁻³ (and that residual) while
/// R⁻¹BᵀX, whose error is κ(R)·ε relative, met 10⁻¹⁵; for a nearly singular R the pencil's
/// gain is the better one.
fn better_gain(p: &Problem, x: &Mat<f64>, pencil_k: Mat<f64>) -> Result<(Mat<f64>, f64)> {
    let pencil_residual = two_equation_residual(p, x, &pencil_k);
    match gain_of(p, &p.times_e(x)) {
        Ok((_, k)) if crate::linalg::check_result("gain", k.as_ref()).is_ok() => {
            let residual = two_equation_residual(p, x, &k);
            Ok(if residual < pencil_residual {
                (k, residual)
            } else {
                (pencil_k, pencil_residual)
            })
        }
        _ => Ok((pencil_k, pencil_residual)),
    }
}

/// rcond₁(R) from which an ill-conditioned-R CARE whose pencil solution is above 10ε is also
/// solved through the Hamiltonian: √ε, where G's rounding κ(R)ε still leaves half the digits.
const HAMILTONIAN_SECOND_OPINION_FROM: f64 = 1.4901161193847656e-8;

/// Reciprocal condition (1-norm) of R below which the CARE is solved through the extended
/// pencil ([`extended_pencil_solution`]) rather than the Hamiltonian, whose G = BR⁻¹Bᵀ carries
/// the rounding error of R⁻¹ (ε‖G‖, which grows like κ(R), in every direction) into X. Measured
/// on the family R = U diag(1, d) Uᵀ of `tests/data/ill_conditioned_r.py` against its 80-digit
/// solutions: the Hamiltonian's forward error is 1·10⁻¹⁵ at d = 10⁻¹, 4·10⁻¹⁵ at 10⁻² and
/// 1.5·10⁻¹³ at 10⁻³; the extended pencil's 7·10⁻¹⁶ at 10⁻² and 1.1·10⁻¹⁵ at 10⁻³.
const EXTENDED_PENCIL_BELOW: f64 = 1e-2;

/// Spread of the input directions ([`input_spread`]) above which a CARE that the Hamiltonian
/// refuses, or solves above the accepted residual, is solved once more through the extended
/// pencil (then Newton-refined) and the better outcome kept (a refusal by the boundary test
/// takes that second opinion whatever the spread). G = BR⁻¹Bᵀ then has eigenvalues
/// spanning more than two decades, and the Hamiltonian's backward error ε‖G‖ swamps the small
/// ones — in its eigenvalues too: CAREX 4.4 (211 inputs) is refused by the Hamiltonian's
/// boundary test (eigenvalues −1.2·10⁻⁶ ± 0.19i that depend on the balancing) and solved
/// through the pencil, whose data carry B's rounding instead, to a residual of 4·10⁻¹⁴ with
/// closed-loop abscissa −0.016. Accuracy alone does not call for the pencil: with the
/// factored residual of [`reduced_residual`] Newton's method takes the Hamiltonian's solution
/// to the pencil's accuracy (`tests/data/input_spread.txt`, B's columns up to 10⁵ apart).
const SECOND_OPINION_ABOVE_INPUT_SPREAD: f64 = 10.0;

/// σ_max/σ_min over the singular values of BL⁻ᵀ (R = LLᵀ, positive definite: checked) that are
/// not negligible (above max(n, m)·ε·σ_max): √ of the spread of G's nonzero eigenvalues,
/// invariant under a change of input units. 1 for a single input or B = 0.
fn input_spread(p: &Problem) -> f64 {
    let (n, m) = (p.n(), p.b.ncols());
    if m < 2 {
        return 1.0;
    }
    let Ok(llt) = p.r.llt(faer::Side::Lower) else {
        return 1.0;
    };
    // Wᵀ = L⁻¹Bᵀ has the singular values of W = BL⁻ᵀ.
    let mut wt = transpose(p.b.as_ref());
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        llt.L(),
        wt.as_mut(),
        faer::Par::Seq,
    );
    let Ok(singular) = wt.singular_values() else {
        return 1.0;
    };
    let largest = singular.iter().copied().fold(0.0f64, f64::max);
    let negligible = n.max(m) as f64 * f64::EPSILON * largest;
    let smallest = singular
        .iter()
        .copied()
        .filter(|&s| s > negligible)
        .fold(f64::INFINITY, f64::min);
    if largest > 0.0 && smallest.is_finite() {
        largest / smallest
    } else {
        1.0
    }
}

/// Laub's method: the Hamiltonian's stable subspace, Newton-refined.
pub(super) fn hamiltonian_solution(
    p: &Problem,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<RiccatiSolution> {
    let red = Reduced::new(p, &p.r)?;
    let basis = stable_basis(&red, balancing, balanced)?;
    // The first step reuses the Hamiltonian's Schur form for the closed-loop Lyapunov
    // operator; exact Kleinman steps follow if it is not enough (or not accepted).
    // (A_s − GY₀)U₁ = U₁T₁₁: the closed loop in the stable basis is T₁₁ itself.
    let subspace_step = |_: &Mat<f64>, res: &Mat<f64>| {
        newton_step_in_subspace(&basis, &basis.t11, res, quasi_triangular_sylvester)
    };
    let (x, k, residual) = refined_solution(
        p,
        &red,
        basis.y.clone(),
        super::REFINE_ABOVE,
        Some(&subspace_step),
        None,
    )?;
    let refined = verify_care(p, red.e_lu.as_ref(), x, k, (residual, basis.rcond));
    if !matches!(refined, Err(Error::NoStabilizingSolution { .. })) {
        return refined;
    }
    // Newton's steps lower the residual but can leave the stabilising solution when the
    // closed loop is nearly singular for its Lyapunov operator (a pole near the axis: CAREX 2.4
    // at ε = 10⁻⁸ has one at −1.4·10⁻⁸, and the step that took its residual from 6·10⁻⁹ to
    // 8·10⁻¹⁷ moved it to +1.4·10⁻⁸). The subspace solution is stabilising by construction:
    // refine it again, accepting only steps whose closed loop stays stable.
    let stable_gain = |gain: &Mat<f64>| stabilising(&red, gain);
    let guarded = refined_solution(
        p,
        &red,
        basis.y.clone(),
        super::REFINE_ABOVE,
        None,
        Some(&stable_gain),
    )
    .and_then(|(x, k, residual)| verify_care(p, red.e_lu.as_ref(), x, k, (residual, basis.rcond)));
    better_of(refined, guarded)
}

/// Whether the reduced closed loop A_s − B̃K is stable by the margin of [`verify_care`].
fn stabilising(red: &Reduced, gain: &Mat<f64>) -> bool {
    let n = red.a.nrows();
    match poles_and_scale(closed_loop(red, gain)) {
        Ok((poles, scale)) => poles.iter().all(|l| l.re < -verification_margin(n) * scale),
        Err(_) => false,
    }
}

/// A test of an iterate's gain K = R⁻¹B̃ᵀY (true: accept the iterate).
type GainTest<'t> = &'t dyn Fn(&Mat<f64>) -> bool;

/// Y refined by Newton's method from `y0` towards the relative residual `target` (see
/// [`refine`]; [`super::REFINE_ABOVE`] after the backward-stable Schur solution), mapped back to X, with the gain and
/// the relative residual. Without a cross term the reduced equation is the original one written
/// in Y = EᵀXE, so the last residual evaluation at the returned Y already gave both (as in the
/// DARE); with a cross term they are formed at Y in the original equation
/// ([`gain_and_residual`]). With `accept_gain`, an iterate whose gain it refuses ends the
/// refinement at the last accepted one.
pub(super) fn refined_solution(
    p: &Problem,
    red: &Reduced,
    y0: Mat<f64>,
    target: f64,
    cheap_first: Option<Correction<'_>>,
    accept_gain: Option<GainTest<'_>>,
) -> Result<(Mat<f64>, Mat<f64>, f64)> {
    let last: RefCell<Option<Evaluation>> = RefCell::new(None);
    let y = refine(
        y0,
        target,
        |y, floor| {
            let (evaluated, gain) = reduced_residual(red, y, floor)?;
            // A refused iterate ends the refinement at the last accepted one.
            if accept_gain.is_some_and(|accept| !accept(&gain)) {
                return Err(Error::NoStabilizingSolution {
                    equation: "care",
                    reason: "a Newton step left the stabilising solution".into(),
                    unstable_poles: Vec::new(),
                });
            }
            *last.borrow_mut() = Some(Evaluation {
                y: y.clone(),
                k: gain,
                rel: evaluated.1,
            });
            Ok(evaluated)
        },
        // The evaluation at the same Y has just formed the gain the step needs (as in the DARE).
        &|y, res| {
            let cached = match &*last.borrow() {
                Some(e) if &e.y == y => Some(e.k.clone()),
                _ => None,
            };
            let gain = match cached {
                Some(k) => k,
                None => gain_at(red, y),
            };
            newton_step(red, &gain, res)
        },
        cheap_first,
    )?;
    let x = red.to_original(&y);
    crate::linalg::check_result("care solution", x.as_ref())?;
    let no_cross_term = p.s.norm_max() == 0.0;
    match last.into_inner() {
        // Without a cross term the reduced equation is the original one in Y = EᵀXE, with
        // Ã = E⁻¹A and B̃ = E⁻¹B from backward-stable solves; its gain R⁻¹B̃ᵀY is R⁻¹BᵀXE. With
        // a descriptor this is also the accurate form: BᵀXE formed from the returned X cancels
        // when X is large against the gain — under cheap control (truck seat, r = 10⁻¹⁶, E
        // well conditioned) it cost K 1.7·10⁻⁴ and the original form's evaluated residual was
        // 9.5·10⁻⁵, for a Y with residual 5·10⁻¹⁷ and an X accurate to 7·10⁻¹³. With a cross
        // term the original equation is evaluated at Y too (`gain_and_residual`).
        Some(e) if no_cross_term && e.y == y => Ok((x, e.k, e.rel)),
        _ => {
            let (k, residual) = gain_and_residual(p, red, &y)?;
            Ok((x, k, residual))
        }
    }
}

/// The extended pencil's X, Newton-refined on the reduced equation as on the Hamiltonian path
/// (the subspace solution of CAREX 4.4 has relative residual 9·10⁻⁹, two steps take it to
/// 4·10⁻¹⁴). R is well conditioned here, so the reported residual is the Riccati equation's
/// own, as on the Hamiltonian path. The pencil makes its own boundary test on its own
/// eigenvalues, so an equation with an eigenvalue on the axis is refused by both.
fn pencil_second_opinion(p: &Problem) -> Result<RiccatiSolution> {
    let sub = extended_pencil_solution(p, Equation::Care, None)?;
    let red = Reduced::new(p, &p.r)?;
    let (x, k, residual) = refined_solution(
        p,
        &red,
        p.reduced_unknown(&sub.x),
        super::REFINE_ABOVE,
        None,
        None,
    )?;
    verify_care(p, red.e_lu.as_ref(), x, k, (residual, sub.rcond))
}

/// [`verify`] with the CARE's stability test.
pub(super) fn verify_care(
    p: &Problem,
    e_lu: Option<&crate::linalg::CheckedLu>,
    x: Mat<f64>,
    k: Mat<f64>,
    (residual, rcond): (f64, f64),
) -> Result<RiccatiSolution> {
    let n = p.n();
    verify("care", p, e_lu, x, k, (residual, rcond), |l, scale| {
        l.re >= -verification_margin(n) * scale
    })
}

/// The stable invariant subspace of the scaled Hamiltonian, after the boundary test.
fn stable_basis(
    red: &Reduced,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<StableSubspace> {
    let n = red.a.nrows();
    let (sigma, scaling) = basis_scaling(red, Equation::Care, balancing, balanced);
    let h = padded::from_fn(2 * n, 2 * n, |i, j| {
        let entry = match (i < n, j < n) {
            (true, true) => red.a[(i, j)],
            (true, false) => -sigma * red.g[(i, j - n)],
            (false, true) => -red.q[(i - n, j)] / sigma,
            (false, false) => -red.a[(j - n, i - n)],
        };
        scaling.as_ref().map_or(entry, |s| entry * s.factor(i, j))
    });
    let schur = schur_off_boundary("care", &h, |lambda| lambda)?;
    let basis = stable_subspace_solution("care", "the Hamiltonian", schur, n, sigma)?;
    match scaling {
        Some(scaling) => Ok(basis.unbalanced(scaling)),
        None => Ok(basis),
    }
}

/// [`reduced_residual`] at Y with its rounding floor (the relative residual that the rounding
/// of its own terms can produce) and its gain.
pub(super) fn evaluated_with_floor(red: &Reduced, y: &Mat<f64>) -> Option<(Evaluated, Mat<f64>)> {
    reduced_residual(red, y, FloorWanted::Above(0.0)).ok()
}

/// Kleinman's correction at Y with its Lyapunov equation (A_s − B̃K)ᵀΔ + Δ(A_s − B̃K) + Res = 0
/// summed by Smith's doubling on the Cayley transform (`lyapunov::smith`, products only)
/// instead of Bartels–Stewart: about a third of the cost at n = 20–100, where the refinement's
/// Schur form of the closed loop would be the doubling route's dearest step. An error when the
/// sum does not converge (the caller then takes the Schur-based step).
pub(super) fn smith_newton_step(red: &Reduced, y: &Mat<f64>, res: &Mat<f64>) -> Result<Mat<f64>> {
    let acl = closed_loop(red, &gain_at(red, y));
    crate::lyapunov::smith::lyapunov_by_doubling(
        transpose(acl.as_ref()).as_ref(),
        res.as_ref(),
        true,
    )
    .ok_or(Error::NoConvergence {
        algorithm: "Smith's doubling for the Kleinman correction",
        iterations: crate::lyapunov::smith::MAX_DOUBLINGS,
    })
}

/// One Kleinman step from Y on the reduced equation, given the evaluation at Y
/// ([`evaluated_with_floor`]); Smith's correction ([`smith_newton_step`]), the Schur-based one
/// if that fails: (Y + Δ, the relative residual at Y + Δ), `None` if both fail.
pub(super) fn kleinman_step(
    red: &Reduced,
    y: &Mat<f64>,
    ((res, _, _), gain): &(Evaluated, Mat<f64>),
) -> Option<(Mat<f64>, f64)> {
    let delta = smith_newton_step(red, y, res)
        .or_else(|_| newton_step(red, gain, res))
        .ok()?;
    let next = crate::linalg::symmetric_combination(&[(1.0, y.as_ref()), (1.0, delta.as_ref())]);
    let ((_, next_rel, _), _) = reduced_residual(red, &next, FloorWanted::No).ok()?;
    Some((next, next_rel))
}

/// Res(Y) = A_sᵀY + YA_s − WᵀR⁻¹W + Q_s of the reduced equation, W = B̃ᵀY, with its relative
/// size and rounding floor, and the gain R⁻¹W it formed.
///
/// YGY is evaluated as WᵀR⁻¹W rather than with G = B̃R⁻¹B̃ᵀ: the rounding of G (ε‖G‖ in every
/// entry) swamps G's small directions when its eigenvalues spread over decades (inputs in
/// different units), so a residual formed with G cannot measure Y's accuracy there, while W's
/// rounding is relative to each input's own column of B̃. The floor is the first-order bound
/// on the evaluation's rounding: ε(2‖|A_s|ᵀ|Y|‖ + 2‖Pᵀ|R⁻¹||W|‖ + ‖|W|ᵀ|R⁻¹||W|‖ + ‖Q_s‖) over
/// the terms' norms, P = |B̃|ᵀ|Y| bounding W's rounding (|G| in place of these would count
/// the cancellation inside vᵀG for Y's large directions v as rounding: on a random CARE with
/// B's columns 10⁵ apart the floor was then 4.5·10⁻¹¹ against a residual of 2.4·10⁻¹⁴ for
/// the exact X rounded to double).
fn reduced_residual(
    red: &Reduced,
    y: &Mat<f64>,
    floor: FloorWanted,
) -> Result<(Evaluated, Mat<f64>)> {
    let aty = mul(red.a.transpose(), y.as_ref());
    let w = mul(red.b.transpose(), y.as_ref());
    let gain = red.r_lu.solve(w.as_ref());
    let ygy = mul(w.transpose(), gain.as_ref());
    let res = symmetric_combination(&[
        (2.0, aty.as_ref()),
        (-1.0, ygy.as_ref()),
        (1.0, red.q.as_ref()),
    ]);
    let n_aty = norm_fro(aty.as_ref());
    let terms = [
        n_aty,
        n_aty,
        norm_fro(ygy.as_ref()),
        norm_fro(red.q.as_ref()),
    ];
    let rel = relative_residual(res.as_ref(), &terms);
    if !floor.at(rel) {
        return Ok(((res, rel, 0.0), gain));
    }
    let abs_y = absolute(y.as_ref());
    let abs_w = absolute(w.as_ref());
    let m = w.nrows();
    let abs_r_inv = absolute(red.r_lu.solve(padded::identity(m, m).as_ref()).as_ref());
    let r_inv_w = mul(abs_r_inv.as_ref(), abs_w.as_ref());
    let w_rounding = mul(absolute(red.b.as_ref()).transpose(), abs_y.as_ref());
    let floor = rounding_floor(
        &[
            2.0 * norm_fro(mul(absolute(red.a.as_ref()).transpose(), abs_y.as_ref()).as_ref()),
            2.0 * norm_fro(mul(w_rounding.transpose(), r_inv_w.as_ref()).as_ref()),
            norm_fro(mul(abs_w.transpose(), r_inv_w.as_ref()).as_ref()),
            terms[3],
        ],
        &terms,
    );
    Ok(((res, rel, floor), gain))
}

/// Kleinman's Newton step: (A_s − B̃K)ᵀΔ + Δ(A_s − B̃K) + Res(Y) = 0 at the gain
/// K = R⁻¹B̃ᵀY (GY without G, as in [`reduced_residual`]).
fn newton_step(red: &Reduced, gain: &Mat<f64>, res: &Mat<f64>) -> Result<Mat<f64>> {
    let acl = closed_loop(red, gain);
    lyap_unverified(transpose(acl.as_ref()).as_ref(), res.as_ref())
}

/// The reduced gain K = R⁻¹B̃ᵀY at Y.
fn gain_at(red: &Reduced, y: &Mat<f64>) -> Mat<f64> {
    red.r_lu.solve(mul(red.b.transpose(), y.as_ref()).as_ref())
}

/// The reduced closed loop A_s − B̃K.
fn closed_loop(red: &Reduced, gain: &Mat<f64>) -> Mat<f64> {
    let bk = mul(red.b.as_ref(), gain.as_ref());
    combination(&[(1.0, red.a.as_ref()), (-1.0, bk.as_ref())])
}

/// L = EᵀXB + S and the gain K = R⁻¹Lᵀ of the original equation at X (`xe` = XE).
fn gain_of(p: &Problem, xe: &Mat<f64>) -> Result<(Mat<f64>, Mat<f64>)> {
    let xb = mul(xe.transpose(), p.b.as_ref());
    let l = combination(&[(1.0, xb.as_ref()), (1.0, p.s.as_ref())]);
    let r_lu = crate::linalg::lu_checked("r", p.r.as_ref())?;
    let k = r_lu.solve(transpose(l.as_ref()).as_ref());
    Ok((l, k))
}

/// K = R⁻¹(BᵀXE + Sᵀ) and the relative residual of the original equation at X = E⁻ᵀYE⁻¹,
/// formed from the reduced unknown Y = EᵀXE with Ã = E⁻¹A and B̃ = E⁻¹B (`red.a_e`, `red.b`):
/// XE = E⁻ᵀY makes AᵀXE = ÃᵀY and EᵀXB = YB̃ the same matrices, without the products of the
/// returned X with E, which cancel when X is large against the gain (descriptor cheap control
/// with a cross term: gains 1.3·10⁻⁴ off at r = 10⁻¹⁶ through X). Without E, Y = X.
fn gain_and_residual(p: &Problem, red: &Reduced, y: &Mat<f64>) -> Result<(Mat<f64>, f64)> {
    let yb = mul(y.as_ref(), red.b.as_ref());
    let l = combination(&[(1.0, yb.as_ref()), (1.0, p.s.as_ref())]);
    let k = red.r_lu.solve(transpose(l.as_ref()).as_ref());
    let aty = mul(red.a_e.transpose(), y.as_ref());
    let lk = mul(l.as_ref(), k.as_ref());
    let res = combination(&[
        (1.0, aty.as_ref()),
        (1.0, aty.transpose()),
        (-1.0, lk.as_ref()),
        (1.0, p.q.as_ref()),
    ]);
    let n_aty = norm_fro(aty.as_ref());
    let rel = relative_residual(
        res.as_ref(),
        &[n_aty, n_aty, norm_fro(lk.as_ref()), norm_fro(p.q.as_ref())],
    );
    Ok((k, rel))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::riccati::fast_path_checks::random_problem;

    #[test]
    fn subspace_kleinman_step_equals_the_exact_one() {
        // 3 states, a complex closed-loop pair; a synthetic Res stands in for the (rounding
        // level) residual of the Schur solution.
        let a = padded::from_fn(3, 3, |i, j| {
            [[0.1, 1.0, 0.0], [-2.0, 0.3, 0.5], [0.0, 0.4, -1.0]][i][j]
        });
        let b = padded::from_fn(3, 1, |i, _| [0.0, 1.0, 0.2][i]);
        let q = padded::identity(3, 3);
        let r = padded::from_fn(1, 1, |_, _| 0.5);
        let p = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, None).unwrap();
        let red = Reduced::new(&p, &p.r).unwrap();
        let basis = stable_basis(&red, Balancing::On, &Cell::new(false)).unwrap();
        let res = padded::from_fn(3, 3, |i, j| 1e-3 * (1.0 + (i * j) as f64));
        let gain = red
            .r_lu
            .solve(mul(red.b.transpose(), basis.y.as_ref()).as_ref());
        let exact = newton_step(&red, &gain, &res).unwrap();
        let cheap =
            newton_step_in_subspace(&basis, &basis.t11, &res, quasi_triangular_sylvester).unwrap();
        assert!((&cheap - &exact).norm_max() <= 1e-12 * exact.norm_max());
    }

    #[test]
    fn small_fast_path_agrees_with_the_schur_path_and_takes_well_conditioned_equations() {
        // (Its accuracy against high-precision references: tests/riccati_lqr.rs.)
        crate::riccati::fast_path_checks::assert_fast_path_agrees(
            1..=8,
            2.0,
            7,
            |p| hamiltonian_solution(p, Balancing::On, &Cell::new(false)),
            (
                |p: &Problem| crate::riccati::small::solve(p, 1e-8),
                crate::riccati::fast_path_checks::Expect::EveryDraw,
            ),
            |l| l.re < 0.0,
        );
    }

    #[test]
    fn small_fast_path_by_blocks_agrees_with_the_schur_path_on_unreached_states() {
        // Plants with one to n − 1 states the inputs do not reach (a disturbance model), in
        // permuted positions: the fast path splits the equation (`small::solution_by_blocks`)
        // and solves the corrections by blocks; every draw taken, to the same accuracy.
        crate::riccati::fast_path_checks::assert_fast_path_agrees_with_unreached_states(
            (2.0, (-1.5, 0.5)),
            17,
            |p| hamiltonian_solution(p, Balancing::On, &Cell::new(false)),
            |p: &Problem| crate::riccati::small::solve(p, 1e-8),
            |l| l.re < 0.0,
        );
    }

    #[test]
    fn small_fast_path_declines_what_it_cannot_verify() {
        let take = |p: &Problem| crate::riccati::small::solve(p, 1e-8).is_some();
        let eye = |n: usize| padded::identity(n, n);
        // A Hamiltonian eigenvalue near the axis: CAREX 2.4 at ε = 10⁻⁸ (pole −√2·10⁻⁸).
        let near_axis = |e: f64| {
            let a = padded::from_fn(2, 2, |i, j| if i == j { 1.0 + e } else { 1.0 });
            let q = padded::from_fn(2, 2, |i, j| if i == j { e * e } else { 0.0 });
            Problem::new(
                a.as_ref(),
                eye(2).as_ref(),
                q.as_ref(),
                eye(2).as_ref(),
                None,
                None,
            )
            .unwrap()
        };
        assert!(take(&near_axis(0.1)));
        assert!(!take(&near_axis(1e-8)));
        // Eigenvalues on the axis (an undamped oscillator without state weight): no sign.
        let a = padded::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]);
        let b = padded::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let p = Problem::new(
            a.as_ref(),
            b.as_ref(),
            padded::zeros(2, 2).as_ref(),
            eye(1).as_ref(),
            None,
            None,
        )
        .unwrap();
        assert!(!take(&p));
        // Not stabilisable: an unstable mode B does not reach.
        let a = padded::from_fn(2, 2, |i, j| [[1.0, 0.0], [0.0, -1.0]][i][j]);
        let b = padded::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let p = Problem::new(
            a.as_ref(),
            b.as_ref(),
            eye(2).as_ref(),
            eye(1).as_ref(),
            None,
            None,
        )
        .unwrap();
        assert!(!take(&p));
        // A mode the input does not reach, in a larger plant (the fast path splits it off):
        // unstable, or an undriven integrator (its Lyapunov block is singular). No stabilising
        // solution; the Schur path says so.
        for pole in [0.5, 0.0] {
            let rows = [
                [-1.0, 2.0, 0.0, 1.0],
                [0.5, -2.0, 1.0, 0.0],
                [1.0, 0.0, -3.0, 1.0],
                [0.0, 0.0, 0.0, pole],
            ];
            let a = padded::from_fn(4, 4, |i, j| rows[i][j]);
            let b = padded::from_fn(4, 1, |i, _| [1.0, 0.0, 1.0, 0.0][i]);
            let p = Problem::new(
                a.as_ref(),
                b.as_ref(),
                eye(4).as_ref(),
                eye(1).as_ref(),
                None,
                None,
            )
            .unwrap();
            assert!(!take(&p), "pole {pole}");
            let general =
                crate::riccati::care(a.as_ref(), b.as_ref(), eye(4).as_ref(), eye(1).as_ref());
            assert!(general.is_err(), "pole {pole}");
        }
        // A descriptor, an ill-conditioned R, more than 8 states, a caller's residual bound
        // below what the equation reaches: left to the Schur path.
        let mut state = 11u64;
        let p = random_problem(4, 2, false, 2.0, &mut state);
        assert!(take(&p));
        assert!(!crate::riccati::small::solve(&p, 0.0).is_some_and(|s| s.residual > 0.0));
        let with_e = Problem {
            e: Some(eye(4) * faer::Scale(2.0)),
            ..random_problem(4, 2, false, 2.0, &mut state)
        };
        assert!(!take(&with_e));
        let ill_r = Problem {
            r: padded::from_fn(2, 2, |i, j| if i == j { [1.0, 1e-3][i] } else { 0.0 }),
            ..random_problem(4, 2, false, 2.0, &mut state)
        };
        assert!(!take(&ill_r));
        assert!(!take(&random_problem(9, 2, false, 2.0, &mut state)));
    }
}
