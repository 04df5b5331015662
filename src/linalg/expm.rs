//! The matrix exponential by scaling and squaring with Padé approximants.
//!
//! Algorithm 6.1 of Al-Mohy & Higham, "A new scaling and squaring algorithm for the matrix
//! exponential", SIAM J. Matrix Anal. Appl. 31 (2009) 970–989 — the algorithm behind MATLAB's
//! `expm` and scipy's `expm`. The Padé degree m ∈ {3, 5, 7, 9, 13} and the number of squarings s
//! are chosen from dₚ = ‖Aᵖ‖₁^{1/p} rather than ‖A‖₁, which avoids the over-scaling that ruins
//! accuracy on non-normal (stiff, badly scaled) matrices, and the ℓ correction adds squarings only
//! where the backward-error bound says the Padé step would otherwise lose accuracy.
//!
//! Unlike scipy (issue #19584, NaN on a 2×2 stiff matrix), every norm used here is the *exact*
//! induced 1-norm (‖Aᵖ‖₁ of computed powers, ‖|A|ᵖ‖₁ by vector products), so the choice of s never
//! depends on a randomised estimate.

// The constants are quoted digit for digit from the papers.
#![allow(clippy::excessive_precision)]

use super::dense::axpy;
use super::lu_in_place::LuInPlace;
use super::workspace::{Slot, Workspace};
use super::{norm1, UNIT_ROUNDOFF};
use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use faer::{Mat, MatRef};

const PADE3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const PADE9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// θₘ of Al-Mohy & Higham (2009), Table 3.1 (θ₁₃ as revised in their Algorithm 6.1).
const THETA3: f64 = 1.495585217958292e-2;
const THETA5: f64 = 2.539398330063230e-1;
const THETA7: f64 = 9.504178996162932e-1;
const THETA9: f64 = 2.097847961257068e0;
const THETA13: f64 = 4.25;

/// Computes e^A for a square real matrix.
///
/// # Algorithm
/// Scaling and squaring with a diagonal Padé approximant rₘ(A/2ˢ)^(2ˢ), m and s chosen by
/// Al-Mohy & Higham (2009), Algorithm 6.1, with exact 1-norms, after a diagonal balancing by
/// powers of 2 when it lowers ‖A‖₁ (Higham, *Functions of Matrices*, Algorithm 10.20, step 0). The relative backward error is at
/// the level of the unit roundoff; the forward error is bounded by the condition of the
/// exponential times the unit roundoff.
///
/// # Errors
/// [`Error::Shape`] if `a` is not square, [`Error::NonFinite`] if it has NaN or ±∞,
/// [`Error::Singular`] if the Padé denominator cannot be factored (only possible for overflowing
/// input), [`Error::Overflow`] if e^A itself overflows.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::expm;
/// // A rotation generator: e^{[[0, θ], [−θ, 0]]} = [[cos θ, sin θ], [−sin θ, cos θ]].
/// let theta = 0.7;
/// let e = expm(mat![[0.0, theta], [-theta, 0.0]].as_ref()).unwrap();
/// assert!((e[(0, 0)] - theta.cos()).abs() < 1e-15);
/// assert!((e[(0, 1)] - theta.sin()).abs() < 1e-15);
/// ```
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = super::check_square_finite("a", a)?;
    if n == 0 {
        return Ok(padded::zeros(0, 0));
    }
    // The caller's matrix may carry heap garbage in faer's padding rows, which slows every
    // product it enters (`linalg::padded`): work on a clean copy (O(n²) against O(n³)) unless
    // it has none.
    let copy = padded::has_gaps(a).then(|| a.to_padded());
    let out = expm_unchecked(copy.as_ref().map_or(a, |c| c.as_ref()))?;
    super::check_result("e^A", out.as_ref())?;
    Ok(out)
}

/// [`expm`] without the input checks (the caller guarantees a finite square matrix).
///
/// A is first balanced, e^A = D e^{D⁻¹AD} D⁻¹ with D of powers of 2 (exact), when that lowers
/// ‖A‖₁ — step 0 of Higham's Algorithm 10.20 (*Functions of Matrices*, 2008), as Julia's `exp`
/// does. Why: a matrix in mixed units (states 2³⁰ apart) has ‖A‖₁ ~ 2⁶⁰ with O(1) eigenvalues;
/// unbalanced, the Padé denominator V − U of the scaled matrix inherits that spread and was
/// refused as singular (rcond 7·10⁻¹⁷) in a change-of-units test.
pub(crate) fn expm_unchecked(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    if a.nrows() <= 1 {
        return scaling_and_squaring(a, None);
    }
    match super::balance::balance_lowering_norm1(a) {
        Some((d, balanced)) => scaling_and_squaring(balanced.as_ref(), Some(&d)),
        None => scaling_and_squaring(a, None),
    }
}

/// The n×n matrices of one exponential, all from one [`Workspace`]: the even powers, then
/// three work matrices for the degree tests (|A|ᵀ, A¹⁰), the approximant's factors and the
/// squarings. e^A ends in `w1`.
struct Matrices<'w> {
    a2: Slot<'w>,
    a4: Slot<'w>,
    a6: Slot<'w>,
    /// A⁸ where the degree tests or degree 9 need it; 2⁻ˢA where A's powers overflowed.
    a8: Slot<'w>,
    w1: Slot<'w>,
    w2: Slot<'w>,
    w3: Slot<'w>,
}

/// The approximant chosen by the degree tests.
#[derive(Clone, Copy)]
enum Approximant {
    /// rₘ(A) for m ∈ {3, 5, 7, 9}, no squaring.
    Low { degree: usize },
    /// r₁₃(2⁻ˢA)^(2ˢ).
    Degree13 { squarings: i32 },
}

/// Algorithm 6.1 of Al-Mohy & Higham (2009) on `a` as given; with `balancing` = D, returns
/// D e^A D⁻¹ (the exponential of the matrix `a` was balanced from).
fn scaling_and_squaring(a: MatRef<'_, f64>, balancing: Option<&[f64]>) -> Result<Mat<f64>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(padded::zeros(0, 0));
    }
    if n == 1 {
        return Ok(padded::from_fn(1, 1, |_, _| a[(0, 0)].exp()));
    }
    let a1 = norm1(a);
    if a1 == 0.0 {
        return Ok(padded::identity(n, n));
    }
    let mut workspace = Workspace::new(n, 7);
    let [a2, a4, a6, a8, w1, w2, w3] = workspace.split();
    let mut m = Matrices {
        a2,
        a4,
        a6,
        a8,
        w1,
        w2,
        w3,
    };
    even_powers(a, &mut m.a2, &mut m.a4, &mut m.a6);
    match evaluate(a, choose_approximant(a, a1, &mut m), &mut m) {
        // The choice by ‖Aᵏ‖^(1/k) can leave ‖2⁻ˢA‖ far above θₘ for a nonnormal A, and the
        // Padé denominator qₘ(2⁻ˢA) then as ill-conditioned as A is nonnormal: [[1, 10¹⁰],
        // [0, 1]] has A² − 2A + I = 0, so degree 3 without scaling, and rcond(q₃) = 2.5·10⁻¹⁸
        // (scipy, whose denominator solve has no such check, returns e·A to 1.4·10⁻¹⁶). Then
        // the scaling of Higham (2005), ‖2⁻ˢA‖₁ ≤ θ₁₃, which bounds κ(q₁₃(2⁻ˢA)) by a small
        // constant (Higham, *Functions of Matrices*, §10.3), and degree 13 (the even powers
        // are intact: the approximants work in w1–w3).
        Err(Error::Singular { .. }) => {
            let squarings = ((a1 / THETA13).log2().ceil()).max(0.0) as i32;
            evaluate(a, Approximant::Degree13 { squarings }, &mut m)?;
        }
        other => other?,
    }
    debug_assert!([&m.a2, &m.a4, &m.a6, &m.a8, &m.w1, &m.w2, &m.w3]
        .iter()
        .all(|slot| slot.padding_is_zero()));
    let e = m.w1.as_ref();
    Ok(match balancing {
        Some(d) => padded::from_fn(n, n, |i, j| e[(i, j)] * (d[i] / d[j])),
        None => e.to_padded(),
    })
}

/// A², A⁴, A⁶.
fn even_powers(a: MatRef<'_, f64>, a2: &mut Slot, a4: &mut Slot, a6: &mut Slot) {
    a2.set_product(a, a);
    a4.set_product(a2.as_ref(), a2.as_ref());
    a6.set_product(a4.as_ref(), a2.as_ref());
}

/// Al-Mohy & Higham's choice of degree and scaling from ‖Aᵏ‖^(1/k), given A², A⁴, A⁶ in `m`;
/// leaves A⁸ in `m.a8` when it chooses degree 9.
fn choose_approximant(a: MatRef<'_, f64>, a1: f64, m: &mut Matrices) -> Approximant {
    let n = a.nrows();
    let d4 = norm1(m.a4.as_ref()).powf(0.25);
    let d6 = norm1(m.a6.as_ref()).powf(1.0 / 6.0);

    let eta1 = d4.max(d6);
    // ‖|A|ᵖ‖₁ for p = 7, 11, 15, 19, computed incrementally as the degrees are tried.
    let mut abs_powers = AbsPowers::new(a, &mut m.w1);
    let low = |degree| Approximant::Low { degree };
    if eta1 <= THETA3 && ell(&mut abs_powers, a1, 3) == 0 {
        return low(3);
    }
    if eta1 <= THETA5 && ell(&mut abs_powers, a1, 5) == 0 {
        return low(5);
    }
    // η₃ = max(d₆, d₈) ≤ max(d₆, d₄) = η₁, as d₈ ≤ d₄ (‖A⁸‖ ≤ ‖A⁴‖²): when η₁ ≤ θ₇ (with a
    // margin for the rounding of d₈ ≤ d₄) degree 7 passes the norm test whatever d₈ is, and A⁸ —
    // a fifth of the products at this degree — is not formed (the same degree the exact test
    // takes).
    if eta1 <= 0.999 * THETA7 && ell(&mut abs_powers, a1, 7) == 0 {
        return low(7);
    }
    // η₃ ≥ d₆ and d₈ ≤ d₄: when d₆ > θ₉ degrees 7 and 9 are out and, with max(d₄, d₆) below
    // θ₁₃ (with a margin for the rounding of d₈ ≤ d₄), so is any squaring — the same m = 13,
    // s = 0 the full test would find, without forming A⁸.
    let s = if d6 > THETA9 && d4.max(d6) <= 0.999 * THETA13 {
        0
    } else {
        // Below [`BOUND_D8_FROM`] ‖A⁸‖₁ exactly from the product; from there the bound
        // d₈ ≤ min(d₄, (‖A²‖₁‖A⁶‖₁)^(1/8)) of the powers formed already, and A⁸ only if
        // degree 9 needs it. The bound is never below d₈, so the choice errs towards a higher
        // degree or more squarings, never towards a larger backward error; scipy (from
        // n = 400) and Al-Mohy & Higham's Algorithm 6.1 estimate ‖A⁸‖₁ instead, which can
        // fall short of it.
        let a8_formed = n < BOUND_D8_FROM;
        if a8_formed {
            m.a8.set_product(m.a4.as_ref(), m.a4.as_ref());
        }
        let d8 = if a8_formed {
            norm1(m.a8.as_ref()).powf(0.125)
        } else {
            d4.min((norm1(m.a2.as_ref()) * norm1(m.a6.as_ref())).powf(0.125))
        };
        let eta3 = d6.max(d8);
        if eta3 <= THETA7 && ell(&mut abs_powers, a1, 7) == 0 {
            return low(7);
        }
        if eta3 <= THETA9 && ell(&mut abs_powers, a1, 9) == 0 {
            if !a8_formed {
                m.a8.set_product(m.a4.as_ref(), m.a4.as_ref());
            }
            return low(9);
        }
        // η₅ = min(η₃, max(d₈, d₁₀)) ≤ η₃, so when η₃ ≤ θ₁₃ no squaring is needed whatever
        // d₁₀ is, and A¹⁰ (one product, ~1/8 of the work at this degree) is not formed.
        let d10 = if eta3 <= THETA13 {
            f64::INFINITY
        } else {
            m.w2.set_product(m.a4.as_ref(), m.a6.as_ref());
            norm1(m.w2.as_ref()).powf(0.1)
        };
        // Powers of a matrix with entries near 1e300 overflow: then the 1-norm itself (finite)
        // sets the scaling, which is always a valid, if less economical, bound.
        let mut eta5 = eta3.min(d8.max(d10));
        if !eta5.is_finite() {
            eta5 = a1;
        }
        if eta5 > 0.0 {
            ((eta5 / THETA13).log2().ceil()).max(0.0) as i32
        } else {
            0
        }
    };
    let extra = ell_of_scaled(&mut abs_powers, a1, s, 13).unwrap_or_else(|| {
        let scaled = padded::from_fn(n, n, |i, j| a[(i, j)] * 2f64.powi(-s));
        let mut storage = Workspace::new(n, 1);
        let [mut abs_t] = storage.split();
        ell(
            &mut AbsPowers::new(scaled.as_ref(), &mut abs_t),
            norm1(scaled.as_ref()),
            13,
        )
    });
    Approximant::Degree13 {
        squarings: s + extra as i32,
    }
}

/// Order from which d₈ = ‖A⁸‖₁^(1/8) is bounded from the powers already formed instead of
/// computed from A⁸ = A⁴A⁴: there the product is a seventh of the work at degree 13, and the
/// bound usually decides as the exact value would (at n = 400, ‖A‖₁ = 4: degree 13 without
/// squaring either way). Below it the exact value costs relatively little and can only save.
const BOUND_D8_FROM: usize = 200;

/// The chosen approximant of e^A into `m.w1`.
fn evaluate(a: MatRef<'_, f64>, approximant: Approximant, m: &mut Matrices) -> Result<()> {
    match approximant {
        Approximant::Low { degree } => pade_low(a, degree, m),
        Approximant::Degree13 { squarings } => pade13_and_square(a, squarings, m),
    }
}

/// r₁₃(2⁻ˢA) squared s times, with the diagonal and first off-diagonal of a triangular A
/// recomputed exactly at every step.
///
/// Powers of A that overflowed (‖A‖ beyond ~10⁷⁷: A = diag(−10¹⁰⁰, −1), whose exponential
/// diag(0, e⁻¹) is representable) are formed again from 2⁻ˢA, whose norm is below θ₁₃.
fn pade13_and_square(a: MatRef<'_, f64>, s: i32, m: &mut Matrices) -> Result<()> {
    let f = 2f64.powi(-s);
    // ‖2⁻ˢA‖₁ ≤ θ₁₃ bounds κ₁(q₁₃(2⁻ˢA)) by a small constant (Higham 2005, §2; *Functions of
    // Matrices*, §10.3): the denominator's condition need not be estimated then (one solve
    // with n right-hand sides less). A scaling chosen from ‖Aᵏ‖^(1/k) below that bound keeps
    // the check, which is what catches a nonnormal A (see `scaling_and_squaring`).
    let denominator = if norm1(a) * f <= THETA13 {
        Denominator::WellConditioned
    } else {
        Denominator::Checked
    };
    let finite = |slot: &Slot| {
        slot.as_ref()
            .col_iter()
            .all(|c| c.iter().all(|x| x.is_finite()))
    };
    if [&m.a2, &m.a4, &m.a6].into_iter().all(finite) {
        let powers = [m.a2.as_ref(), m.a4.as_ref(), m.a6.as_ref()];
        pade13(a, powers, f, denominator, [&mut m.w1, &mut m.w2, &mut m.w3])?;
    } else {
        let n = a.nrows();
        for j in 0..n {
            for (i, x) in m.a8.col_mut(j).iter_mut().enumerate() {
                *x = a[(i, j)] * f;
            }
        }
        let scaled = m.a8.as_ref();
        even_powers(scaled, &mut m.a2, &mut m.a4, &mut m.a6);
        let powers = [m.a2.as_ref(), m.a4.as_ref(), m.a6.as_ref()];
        pade13(
            scaled,
            powers,
            1.0,
            denominator,
            [&mut m.w1, &mut m.w2, &mut m.w3],
        )?;
    }
    let triangle = triangular_structure(a);
    fix_triangular(&mut m.w1, a, f, triangle);
    for k in 1..=s {
        m.w2.set_product(m.w1.as_ref(), m.w1.as_ref());
        std::mem::swap(&mut m.w1, &mut m.w2);
        fix_triangular(&mut m.w1, a, 2f64.powi(k - s), triangle);
    }
    Ok(())
}

#[derive(Clone, Copy, PartialEq)]
enum Triangle {
    Upper,
    Lower,
    Neither,
}

fn triangular_structure(a: MatRef<'_, f64>) -> Triangle {
    let n = a.nrows();
    let upper = (0..n).all(|j| (j + 1..n).all(|i| a[(i, j)] == 0.0));
    let lower = (0..n).all(|j| (0..j).all(|i| a[(i, j)] == 0.0));
    match (upper, lower) {
        (true, _) => Triangle::Upper,
        (false, true) => Triangle::Lower,
        _ => Triangle::Neither,
    }
}

/// For triangular A, replaces the diagonal and first off-diagonal of the squaring iterate
/// r ≈ e^{cA} by their exact values (Al-Mohy & Higham 2009, Code Fragment 2.1): the repeated
/// squaring otherwise loses relative accuracy in tiny diagonal entries such as e^{−494}.
fn fix_triangular(r: &mut Slot, a: MatRef<'_, f64>, c: f64, triangle: Triangle) {
    if triangle == Triangle::Neither {
        return;
    }
    let n = a.nrows();
    let mut r = r.as_mut();
    for i in 0..n {
        r[(i, i)] = (c * a[(i, i)]).exp();
    }
    for i in 0..n.saturating_sub(1) {
        let (x, y) = (c * a[(i, i)], c * a[(i + 1, i + 1)]);
        // (e^y − e^x)/(y − x); for close x, y as e^{(x+y)/2} sinh(δ)/δ, δ = (y − x)/2, which
        // avoids the cancellation (for distant x, y the direct form has none and cannot overflow).
        let delta = 0.5 * (y - x);
        let divided = if delta.abs() < 0.5 {
            let sinhc = if delta.abs() < 1e-8 {
                1.0 + delta * delta / 6.0
            } else {
                delta.sinh() / delta
            };
            (0.5 * (x + y)).exp() * sinhc
        } else {
            (y.exp() - x.exp()) / (y - x)
        };
        match triangle {
            Triangle::Upper => r[(i, i + 1)] = c * a[(i, i + 1)] * divided,
            _ => r[(i + 1, i)] = c * a[(i + 1, i)] * divided,
        }
    }
}

/// 1/|c₂ₘ₊₁|, the denominator of the Padé error coefficient (Al-Mohy & Higham 2009, Table).
fn pade_error_recip(m: u32) -> f64 {
    match m {
        3 => 100800.0,
        5 => 10059033600.0,
        7 => 4487938430976000.0,
        9 => 5914384781877411840000.0,
        _ => 113250775606021113483283660800000000.0,
    }
}

/// [`ell`] of 2⁻ˢA from the powers of |A| itself: ‖|2⁻ˢA|ᵖ‖₁ = 2^{−ps}‖|A|ᵖ‖₁ exactly (a power
/// of 2), so ℓₘ follows from log₂ of the unscaled norm — the products the degree tests formed
/// are reused, and no scaled copy of |A| is built (at n = 20 these were a fifth of `expm`).
/// `None` when |A|^{2m+1} overflows: then the scaled powers must be formed.
fn ell_of_scaled(abs_powers: &mut AbsPowers, a_norm1: f64, s: i32, m: u32) -> Option<u32> {
    if a_norm1 == 0.0 {
        return Some(0);
    }
    let power = 2 * m + 1;
    let norm = abs_powers.norm1(power);
    if norm == 0.0 {
        return Some(0);
    }
    if !norm.is_finite() {
        return None;
    }
    // log₂ α, α = ‖|2⁻ˢA|ᵖ‖₁ / (‖2⁻ˢA‖₁ |c|⁻¹), in logarithms (the unscaled factors may overflow).
    let log2_alpha = norm.log2()
        - f64::from(power - 1) * f64::from(s)
        - a_norm1.log2()
        - pade_error_recip(m).log2();
    let value = ((log2_alpha - UNIT_ROUNDOFF.log2()) / f64::from(2 * m)).ceil();
    Some(value.max(0.0) as u32)
}

/// ℓₘ of Al-Mohy & Higham (2009), eq. (5.3): extra squarings needed so that the truncation term
/// |c₂ₘ₊₁| ‖|A|^{2m+1}‖₁ / ‖A‖₁ stays below the unit roundoff.
fn ell(abs_powers: &mut AbsPowers, a_norm1: f64, m: u32) -> u32 {
    if a_norm1 == 0.0 {
        return 0;
    }
    let c_recip = pade_error_recip(m);
    let power = 2 * m + 1;
    let abs_power_norm = abs_powers.norm1(power);
    let alpha = abs_power_norm / (a_norm1 * c_recip);
    if alpha == 0.0 || !alpha.is_finite() {
        return 0;
    }
    let value = ((alpha / UNIT_ROUNDOFF).log2() / (2.0 * m as f64)).ceil();
    value.max(0.0) as u32
}

/// ‖ |A|ᵖ ‖₁ computed exactly as the largest entry of the row vector 1ᵀ|A|ᵖ, for increasing p:
/// the row vector is kept, so asking for p = 7, 11, 15, 19 costs 19 vector products, not 52.
/// Each product is (1ᵀ|A|ᵖ)ᵀ = |A|ᵀ(1ᵀ|A|ᵖ⁻¹)ᵀ as n `axpy`s over the contiguous columns of
/// |A|ᵀ, which vectorise (a dot product per column of |A| waits on every addition), or from
/// n = [`GEMV_FROM`] as faer's matrix–vector product, which costs more in dispatch than in
/// arithmetic below that (callgrind, 20 calls: n = 6 1.99 M instructions with `axpy`, 2.33 M
/// with faer; n = 50 41.8 M and 37.4 M; 2.05 M and 48.6 M with a dot per column).
struct AbsPowers<'s> {
    /// |A|ᵀ: column k is row k of |A|.
    abs_t: &'s Slot<'s>,
    row: Vec<f64>,
    next: Vec<f64>,
    power: u32,
}

/// next = rowᵀ|A| for [`AbsPowers`] below [`GEMV_FROM`], compiled for the widest vectors the
/// CPU has (pulp's dispatch; AVX2 doubles SSE2's entries per instruction, and this product was
/// a third of `expm`'s time at n = 20). The same bits: each entry is the same sum in the same
/// order.
struct AbsProduct<'a> {
    row: &'a [f64],
    next: &'a mut [f64],
    abs_t: &'a Slot<'a>,
}

impl pulp::WithSimd for AbsProduct<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        self.next.fill(0.0);
        for (k, &weight) in self.row.iter().enumerate() {
            axpy(self.next, weight, self.abs_t.col(k));
        }
    }
}

/// Order from which [`AbsPowers`] uses faer's matrix–vector product.
const GEMV_FROM: usize = 32;

impl<'s> AbsPowers<'s> {
    /// The powers of |A|, with |A|ᵀ kept in `storage`.
    fn new(a: MatRef<'_, f64>, storage: &'s mut Slot) -> Self {
        let n = a.nrows();
        for k in 0..n {
            for (j, x) in storage.col_mut(k).iter_mut().enumerate() {
                *x = a[(k, j)].abs();
            }
        }
        let abs_t: &'s Slot = storage;
        Self {
            abs_t,
            row: vec![1.0; n],
            next: vec![0.0; n],
            power: 0,
        }
    }

    /// ‖ |A|ᵖ ‖₁ (∞ when it overflows); `p` must not decrease between calls.
    fn norm1(&mut self, p: u32) -> f64 {
        let n = self.row.len();
        if n == 0 {
            return 0.0;
        }
        debug_assert!(p >= self.power);
        while self.power < p {
            if n < GEMV_FROM {
                pulp::Arch::new().dispatch(AbsProduct {
                    row: &self.row,
                    next: &mut self.next,
                    abs_t: self.abs_t,
                });
            } else {
                faer::linalg::matmul::matmul(
                    faer::MatMut::from_column_major_slice_mut(&mut self.next, n, 1),
                    faer::Accum::Replace,
                    self.abs_t.as_ref(),
                    faer::MatRef::from_column_major_slice(&self.row, n, 1),
                    1.0,
                    faer::Par::Seq,
                );
            }
            std::mem::swap(&mut self.row, &mut self.next);
            self.power += 1;
        }
        // An overflowed power is ∞ (its products with zeros are NaN, which `max` would skip).
        self.row
            .iter()
            .try_fold(0.0f64, |m, &v| v.is_finite().then(|| m.max(v)))
            .unwrap_or(f64::INFINITY)
    }
}

/// rₘ(A) = (V − U)⁻¹(V + U) with U = A Σ b₂ₖ₊₁ A²ᵏ, V = Σ b₂ₖ A²ᵏ, for m ≤ 9, into `m.w1`.
fn pade_low(a: MatRef<'_, f64>, degree: usize, m: &mut Matrices) -> Result<()> {
    let b: &[f64] = match degree {
        3 => &PADE3,
        5 => &PADE5,
        7 => &PADE7,
        _ => &PADE9,
    };
    let all = [m.a2.as_ref(), m.a4.as_ref(), m.a6.as_ref(), m.a8.as_ref()];
    let powers = &all[..(degree - 1) / 2];
    let odd: Vec<f64> = (0..powers.len()).map(|k| b[2 * k + 3]).collect();
    let even: Vec<f64> = (0..powers.len()).map(|k| b[2 * k + 2]).collect();
    power_combination(&mut m.w1, powers, &odd, b[1], Accumulate::No);
    m.w2.set_product(a, m.w1.as_ref());
    power_combination(&mut m.w3, powers, &even, b[0], Accumulate::No);
    solve_pade(&mut m.w2, &mut m.w3, &mut m.w1, Denominator::Checked)
}

/// Whether [`power_combination`] adds to its output or replaces it.
#[derive(Clone, Copy, PartialEq)]
enum Accumulate {
    Yes,
    No,
}

/// `out` (+)= Σₖ cₖPₖ + c₀I, one pass per column, each entry of the sum formed from the last
/// power to the first and the identity term last (the order of the degree-13 step's original
/// expression), then stored or added: no n×n temporary.
fn power_combination(
    out: &mut Slot,
    powers: &[MatRef<'_, f64>],
    coefficients: &[f64],
    identity: f64,
    accumulate: Accumulate,
) {
    pulp::Arch::new().dispatch(PowerCombination {
        out,
        powers,
        coefficients,
        identity,
        accumulate,
    })
}

/// The arguments of [`power_combination`], whose loops are compiled for the widest vectors
/// the CPU has, as [`AbsProduct`] (18 % of `expm` at n = 20 in SSE2).
struct PowerCombination<'a, 's> {
    out: &'a mut Slot<'s>,
    powers: &'a [MatRef<'a, f64>],
    coefficients: &'a [f64],
    identity: f64,
    accumulate: Accumulate,
}

impl pulp::WithSimd for PowerCombination<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self {
            out,
            powers,
            coefficients,
            identity,
            accumulate,
        } = self;
        match powers.len() {
            1 => combine::<1>(out, powers, coefficients, identity, accumulate),
            2 => combine::<2>(out, powers, coefficients, identity, accumulate),
            3 => combine::<3>(out, powers, coefficients, identity, accumulate),
            _ => combine::<4>(out, powers, coefficients, identity, accumulate),
        }
    }
}

/// [`power_combination`] of `K` powers: with the count known at compile time each column is
/// one vectorised pass that reads the K powers and writes `out` once (a running column sum
/// updated power by power took three to five passes: 7 % of `expm` at n = 50, perf).
#[inline(always)]
fn combine<const K: usize>(
    out: &mut Slot,
    powers: &[MatRef<'_, f64>],
    coefficients: &[f64],
    identity: f64,
    accumulate: Accumulate,
) {
    let n = out.as_ref().nrows();
    let c: [f64; K] = std::array::from_fn(|k| coefficients[k]);
    for j in 0..n {
        let columns: [&[f64]; K] = std::array::from_fn(|k| {
            let column = powers[k]
                .col(j)
                .try_as_col_major()
                .expect("unit row stride");
            &column.as_slice()[..n]
        });
        let entry = |i: usize| {
            let mut x = 0.0;
            for k in (0..K).rev() {
                x += c[k] * columns[k][i];
            }
            x
        };
        let out_j = &mut out.col_mut(j)[..n];
        let diagonal = out_j[j];
        match accumulate {
            Accumulate::Yes => (0..n).for_each(|i| out_j[i] += entry(i)),
            Accumulate::No => (0..n).for_each(|i| out_j[i] = entry(i)),
        }
        // The identity term joins the sum before it is stored or added.
        let with_identity = entry(j) + identity;
        out_j[j] = match accumulate {
            Accumulate::Yes => diagonal + with_identity,
            Accumulate::No => with_identity,
        };
    }
}

/// The degree-13 approximant of e^{fA} (f a power of 2) into `w[0]`, evaluated with the 6
/// products of Higham (2005), eq. (3.4), from the unscaled powers `[A², A⁴, A⁶]`: the scale
/// factors fᵏ are folded into the coefficients and into the last product's left factor (exact,
/// as f is a power of 2, so the result is the one from scaled powers bit for bit, without
/// forming them).
fn pade13(
    a: MatRef<'_, f64>,
    powers: [MatRef<'_, f64>; 3],
    f: f64,
    denominator: Denominator,
    [w1, w2, w3]: [&mut Slot; 3],
) -> Result<()> {
    let b = &PADE13;
    let scale = [f * f, f.powi(4), f.powi(6)];
    // (Σ cₖ(f^{2k}A^{2k}) + c₀I)·`outer` over k = 1, 2, 3 (f and `outer` powers of 2: exact).
    let combination = |out: &mut Slot, c: [f64; 3], c0: f64, outer: f64, accumulate| {
        let coefficients: [f64; 3] = std::array::from_fn(|k| outer * c[k] * scale[k]);
        power_combination(out, &powers, &coefficients, outer * c0, accumulate)
    };
    let f6 = scale[2];
    // U = fA·(f⁶A⁶·(b₁₃f⁶A⁶ + b₁₁f⁴A⁴ + b₉f²A²) + b₇f⁶A⁶ + … + b₁I), with f and f⁶ moved into
    // the right factors; U in w3.
    combination(w1, [b[9], b[11], b[13]], 0.0, f * f6, Accumulate::No);
    w2.set_product(powers[2], w1.as_ref());
    combination(w2, [b[3], b[5], b[7]], b[1], f, Accumulate::Yes);
    w3.set_product(a, w2.as_ref());
    // V in w2.
    combination(w1, [b[8], b[10], b[12]], 0.0, f6, Accumulate::No);
    w2.set_product(powers[2], w1.as_ref());
    combination(w2, [b[2], b[4], b[6]], b[0], 1.0, Accumulate::Yes);
    solve_pade(w3, w2, w1, denominator)
}

/// Whether the Padé denominator's conditioning is known (by a norm bound) or must be checked.
#[derive(Clone, Copy)]
enum Denominator {
    WellConditioned,
    Checked,
}

/// `out ← (V − U)⁻¹(V + U)`, V − U and V + U formed in the storage of U and V and V − U
/// factored in place; with [`Denominator::Checked`], [`Error::Singular`] when V − U is
/// numerically singular.
fn solve_pade(u: &mut Slot, v: &mut Slot, out: &mut Slot, denominator: Denominator) -> Result<()> {
    let n = u.as_ref().nrows();
    for j in 0..n {
        for (p, q) in u.col_mut(j).iter_mut().zip(v.col_mut(j).iter_mut()) {
            (*p, *q) = (*q - *p, *q + *p);
        }
    }
    let anorm = match denominator {
        Denominator::Checked => norm1(u.as_ref()),
        Denominator::WellConditioned => 0.0,
    };
    let lu = LuInPlace::factor(u.as_mut());
    if let Denominator::Checked = denominator {
        super::refuse_singular("Padé denominator V − U", n, lu.rcond(anorm))?;
    }
    lu.solve_into(v.as_ref(), out.as_mut());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::mul;
    use faer::mat;

    /// Q with Q Qᵀ = I to rounding: three Householder reflections of the identity.
    fn orthogonal(n: usize) -> Mat<f64> {
        let mut q = padded::identity(n, n);
        for k in 0..3 {
            let v: Vec<f64> = (0..n)
                .map(|i| ((i * (2 * k + 3) + k) % 7) as f64 - 2.5)
                .collect();
            let vv: f64 = v.iter().map(|x| x * x).sum();
            for j in 0..n {
                let dot: f64 = (0..n).map(|i| v[i] * q[(i, j)]).sum();
                for i in 0..n {
                    q[(i, j)] -= 2.0 * v[i] * dot / vv;
                }
            }
        }
        q
    }

    #[test]
    fn large_matrices_bound_the_norm_of_a8_and_stay_accurate() {
        // From n = BOUND_D8_FROM on, d₈ is bounded instead of computed. A = Q T Qᵀ with T of
        // nonnormal 2×2 blocks [[λ, β], [0, λ]], whose exponential e^λ[[1, β], [0, 1]] gives
        // e^A = Q e^T Qᵀ in closed form; the scales run from a low degree to degree 13 with
        // squarings.
        let n = BOUND_D8_FROM;
        let q = orthogonal(n);
        for scale in [0.15, 0.4, 1.0, 6.0] {
            let block = |i: usize| {
                let lambda = scale * (((i / 2) % 5) as f64 / 4.0 - 0.75);
                let beta = scale * (1.0 + ((i / 2) % 3) as f64) / 2.0;
                (lambda, beta)
            };
            let t = |exp: bool| {
                padded::from_fn(n, n, |i, j| {
                    let (lambda, beta) = block(i);
                    let (diag, off) = if exp {
                        (lambda.exp(), lambda.exp() * beta)
                    } else {
                        (lambda, beta)
                    };
                    match (i == j, i % 2 == 0 && j == i + 1) {
                        (true, _) => diag,
                        (false, true) => off,
                        _ => 0.0,
                    }
                })
            };
            let similar = |m: &Mat<f64>| mul(mul(q.as_ref(), m.as_ref()).as_ref(), q.transpose());
            let (a, exact) = (similar(&t(false)), similar(&t(true)));
            let e = expm(a.as_ref()).unwrap();
            let error = (&e - &exact).norm_l2() / exact.norm_l2();
            assert!(error < 1e-13, "scale {scale}: relative error {error:.2e}");
        }
    }

    #[test]
    fn exponential_of_zero_is_identity() {
        let e = expm(padded::zeros(3, 3).as_ref()).unwrap();
        assert_eq!(e, padded::identity(3, 3));
    }

    #[test]
    fn the_correction_of_the_scaled_matrix_follows_from_the_unscaled_powers() {
        // ℓ₁₃(2⁻ˢA) from |A|'s own powers equals the value from the scaled matrix (the scaling
        // by 2⁻ˢ is exact), and a matrix whose |A|²⁷ overflows asks for the scaled powers.
        for (k, s_exp) in [(1usize, 0i32), (2, 3), (3, 7), (4, 12)] {
            let a = padded::from_fn(5, 5, |i, j| {
                (((i * 7 + j * 3 + k) % 11) as f64 - 5.0) * 10f64.powi(k as i32 - 1)
            });
            let scaled = padded::from_fn(5, 5, |i, j| a[(i, j)] * 2f64.powi(-s_exp));
            let mut storage = Workspace::new(5, 2);
            let [mut first, mut second] = storage.split();
            let direct = ell(
                &mut AbsPowers::new(scaled.as_ref(), &mut first),
                norm1(scaled.as_ref()),
                13,
            );
            let reused = ell_of_scaled(
                &mut AbsPowers::new(a.as_ref(), &mut second),
                norm1(a.as_ref()),
                s_exp,
                13,
            );
            assert_eq!(reused, Some(direct), "case {k}");
        }
        let huge = padded::from_fn(3, 3, |i, j| if i <= j { 1e13 } else { 0.0 });
        let mut storage = Workspace::new(3, 1);
        let [mut abs_t] = storage.split();
        assert_eq!(
            ell_of_scaled(
                &mut AbsPowers::new(huge.as_ref(), &mut abs_t),
                norm1(huge.as_ref()),
                40,
                13
            ),
            None
        );
        // …and still gets its exponential: e^{−10¹³}-sized entries are 0.
        let stiff = padded::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => -1e13,
            (0, 1) => 1e13,
            (1, 1) => -2e13,
            _ => 0.0,
        });
        assert_eq!(expm(stiff.as_ref()).unwrap(), padded::zeros(2, 2));
    }

    #[test]
    fn small_norm_takes_a_low_degree_and_is_accurate() {
        let e = expm(mat![[1e-3, 0.0], [0.0, -2e-3]].as_ref()).unwrap();
        assert!(
            (e[(0, 0)] - 1e-3f64.exp()).abs() <= 2.0 * f64::EPSILON,
            "{}",
            e[(0, 0)] - 1e-3f64.exp()
        );
        assert!((e[(1, 1)] - (-2e-3f64).exp()).abs() <= 2.0 * f64::EPSILON);
    }
}
