//! The finite-horizon integral I(T) = ∫₀ᵀ e^{Fᵀt} W e^{Ft} dt, accurate for stiff F.
//!
//! This one integral is behind the exact discretised LQ cost (`lqrd`: F = [[A, B], [0, 0]],
//! W = [[Q, N], [Nᵀ, R]]) and the sampled noise covariance (F = Aᵀ, W = G W Gᵀ).
//!
//! Van Loan's formula (one exponential of [[−Fᵀ, W], [0, F]]·T, as MATLAB's `lqrd`) has to form
//! e^{−FᵀT}, which for a fast stable mode is e^{+|λ|T}: 3.3·10⁴ rad/s at T = 10 ms is e^{330}, and
//! every digit of the result is lost to cancellation long before that overflows. Instead:
//!
//! 1. choose h = T/2ᵏ with ‖F‖₁ h ≤ 1/2, so nothing in the integrand grows by more than e over
//!    [0, h];
//! 2. sum the Taylor series of the integral on that step,
//!    I(h) = Σₖ h^{k+1}/(k+1)! Mₖ with M₀ = W, Mₖ₊₁ = FᵀMₖ + MₖF (one product per term: Mₖ is
//!    symmetric, so FᵀMₖ + MₖF = P + Pᵀ with P = MₖF), and e^{Fh} = Σₖ (Fh)ᵏ/k!, each to the
//!    number of terms that puts the first omitted one below h‖W‖/19! ≈ 10⁻¹⁷ h‖W‖ (18 at
//!    ‖F‖₁h = 1/2, 15 at 1/4);
//! 3. double back up: I(2h) = I(h) + e^{Fᵀh} I(h) e^{Fh}, e^{2Fh} = (e^{Fh})².
//!
//! Every step is a sum of products of the integrand's own blocks, so each block of the result is
//! accurate relative to the terms that make it up (not merely relative to the largest block):
//! this is what keeps Rd accurate next to a Qd 10⁵ times larger.

use super::dense::Dense;
use super::{norm1, transpose};
use crate::error::{Error, Result};
use crate::linalg::padded;
use faer::{Mat, MatRef};

/// The integral and the transition matrix at the horizon.
pub(crate) struct ExpGramian {
    /// e^{FT}.
    pub phi: Mat<f64>,
    /// ∫₀ᵀ e^{Fᵀt} W e^{Ft} dt (symmetric).
    pub integral: Mat<f64>,
}

/// Computes [`ExpGramian`] for a finite square `f`, symmetric `w` and horizon `t > 0`.
///
/// F is first balanced when that lowers ‖F‖₁: with F = DF̃D⁻¹ (D of powers of 2, exact),
/// e^{FT} = D e^{F̃T} D⁻¹ and I(T) = D⁻¹ Ĩ(T) D⁻¹, Ĩ the integral of F̃ with W̃ = DWD. Why: for
/// a plant in mixed units (states 2³⁰ apart) ‖F‖₁ ~ 2⁶⁰ set the number of doublings and made the
/// doubling products mix entries 2⁶⁰ apart; `lqrd` gains came out wrong by a factor ~100 in a
/// change-of-units test (now to rounding).
///
/// Orders up to [`small_gramian::MAX_ORDER`](super::small_gramian::MAX_ORDER) (`lqrd`'s n + m
/// and `sampled_noise`'s n on small plants) run the same steps on stack arrays.
pub(crate) fn exp_gramian(f: MatRef<'_, f64>, w: MatRef<'_, f64>, t: f64) -> Result<ExpGramian> {
    if let Some(on_stack) = super::small_gramian::exp_gramian(f, w, t) {
        return on_stack;
    }
    exp_gramian_by_faer(f, w, t)
}

/// [`exp_gramian`] with faer's products on heap workspaces, at every order.
pub(super) fn exp_gramian_by_faer(
    f: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    t: f64,
) -> Result<ExpGramian> {
    let n = f.nrows();
    let Some((d, balanced)) = super::balance::balance_lowering_norm1(f) else {
        return unbalanced_exp_gramian(f, w, t);
    };
    let w_balanced = padded::from_fn(n, n, |i, j| w[(i, j)] * d[i] * d[j]);
    let mut g = unbalanced_exp_gramian(balanced.as_ref(), w_balanced.as_ref(), t)?;
    for j in 0..n {
        for i in 0..n {
            g.phi[(i, j)] *= d[i] / d[j];
            g.integral[(i, j)] /= d[i] * d[j];
        }
    }
    Ok(g)
}

/// [`exp_gramian`] on `f` as given.
fn unbalanced_exp_gramian(f: MatRef<'_, f64>, w: MatRef<'_, f64>, t: f64) -> Result<ExpGramian> {
    let doublings = doublings(norm1(f), t)?;
    let h = t / 2f64.powi(doublings);
    let (mut phi, mut integral) = taylor_step(f, w, h);
    double_up(&mut phi, &mut integral, doublings);
    let (phi, integral) = (phi.to_mat(), integral.to_mat());
    for m in [&phi, &integral] {
        super::check_finite("exp_gramian", m.as_ref()).map_err(|_| overflow(t))?;
    }
    Ok(ExpGramian { phi, integral })
}

/// The number k of doublings from the step h = T/2ᵏ with ‖F‖₁h ≤ 1/2 (`fnorm` = ‖F‖₁) to T;
/// an error when ‖F‖₁T is beyond the range of f64.
pub(super) fn doublings(fnorm: f64, t: f64) -> Result<i32> {
    // More than ~1100 doublings means ‖F‖·T beyond the range of f64: e^{FT} is then 0 or ∞
    // and the integral meaningless in double precision.
    if !(2.0 * fnorm * t).is_finite() || (2.0 * fnorm * t).log2() > 1100.0 {
        return Err(Error::InvalidParameter {
            name: "ts",
            value: t,
            requirement: "is too long for this plant: ‖A‖·ts exceeds the range of f64",
        });
    }
    Ok(if 2.0 * fnorm * t > 1.0 {
        (2.0 * fnorm * t).log2().ceil() as i32
    } else {
        0
    })
}

/// The error for a transition or integral that overflowed at the horizon `t`.
pub(super) fn overflow(t: f64) -> Error {
    Error::InvalidParameter {
        name: "ts",
        value: t,
        requirement: "makes the sampled transition or its integral overflow (the plant grows like e^{λ·ts} beyond the range of f64)",
    }
}

/// `doublings` times (φ, I) ← (φ², sym(I + φᵀIφ)), i.e. from the step h to 2^doublings·h, in
/// two workspaces (the doublings were most of the allocations of an `lqrd`).
fn double_up(phi: &mut Dense, integral: &mut Dense, doublings: i32) {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Par};
    let n = phi.nrows();
    let mut half = Dense::zeros(n, n);
    let mut carried = Dense::zeros(n, n);
    for _ in 0..doublings {
        matmul(
            half.as_mat_mut(),
            Accum::Replace,
            integral.as_mat_ref(),
            phi.as_mat_ref(),
            1.0,
            Par::Seq,
        );
        matmul(
            carried.as_mat_mut(),
            Accum::Replace,
            phi.as_mat_ref().transpose(),
            half.as_mat_ref(),
            1.0,
            Par::Seq,
        );
        for j in 0..n {
            for i in 0..=j {
                let sum = integral[(i, j)] + 0.5 * (carried[(i, j)] + carried[(j, i)]);
                integral[(i, j)] = sum;
                integral[(j, i)] = sum;
            }
        }
        matmul(
            half.as_mat_mut(),
            Accum::Replace,
            phi.as_mat_ref(),
            phi.as_mat_ref(),
            1.0,
            Par::Seq,
        );
        std::mem::swap(phi, &mut half);
    }
}

/// Bound on the first omitted Taylor term relative to h‖W‖ (and to ‖e^{Fh}‖): 1/19!, the
/// value for 18 terms at the largest step ‖F‖₁h = 1/2 (with headroom for the rounding of the
/// bound itself).
const TAYLOR_TAIL: f64 = 1.000_001 / 121_645_100_408_832_000.0;
/// Most terms ever needed (‖F‖₁h = 1/2).
const MAX_TAYLOR_TERMS: usize = 18;

/// Number of terms K for the step θ = ‖F‖₁h ≤ 1/2: the smallest with (2θ)^{K+1}/(K+1)! ≤
/// [`TAYLOR_TAIL`]. ‖Mₖ‖hᵏ/k! ≤ (2θ)ᵏ‖W‖/k! (Mₖ₊₁ = FᵀMₖ + MₖF), so every series is
/// truncated at least as tightly as 18 terms at θ = 1/2.
pub(super) fn taylor_terms(theta: f64) -> usize {
    let mut bound = 2.0 * theta;
    for k in 1..=MAX_TAYLOR_TERMS {
        bound *= 2.0 * theta / (k + 1) as f64;
        if bound <= TAYLOR_TAIL {
            return k;
        }
    }
    MAX_TAYLOR_TERMS
}

/// (e^{Fh}, ∫₀ʰ e^{Fᵀt} W e^{Ft} dt) by their Taylor series, for ‖F‖₁h ≤ 1/2. Every product
/// is written into a workspace allocated once (the series' ~5 temporaries per term were most of
/// the cost for the small matrices of `lqrd`), and the workspaces are plain column-major
/// arrays: the symmetric updates below touch every entry twice per term, which through faer's
/// checked generic indexing had cost more than the products themselves at n = 7.
fn taylor_step(f: MatRef<'_, f64>, w: MatRef<'_, f64>, h: f64) -> (Dense, Dense) {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Par};
    let n = f.nrows();
    let mut fh = Dense::from_mat(f);
    fh.scale(h);
    let terms = taylor_terms(norm1(fh.as_mat_ref()));
    // Mₖ·hᵏ/k! carried as `m`, so each term is scaled once: term = h·m/(k+1).
    // Symmetric exactly from the start, so that every Mₖ is and FᵀMₖ + MₖF = P + Pᵀ.
    let mut m = Dense::zeros(n, n);
    let mut integral = Dense::zeros(n, n);
    for j in 0..n {
        for i in 0..n {
            m[(i, j)] = 0.5 * (w[(i, j)] + w[(j, i)]);
            integral[(i, j)] = h * m[(i, j)];
        }
    }
    let mut next = Dense::zeros(n, n);
    let mut power = Dense::identity(n);
    let mut phi = Dense::identity(n);
    for k in 1..=terms {
        let scale = 1.0 / k as f64;
        // power ← power·Fh/k; φ += power. (Paterson–Stockmeyer would need 7 products instead of
        // 18 for φ, but its extra workspaces cost more than the products at lqrd's sizes:
        // measured 45.4 against 43.5 µs for the truck-seat pipeline.)
        matmul(
            next.as_mat_mut(),
            Accum::Replace,
            power.as_mat_ref(),
            fh.as_mat_ref(),
            scale,
            Par::Seq,
        );
        std::mem::swap(&mut power, &mut next);
        for j in 0..n {
            let [ph] = phi.cols_mut::<1>(j);
            ph.iter_mut().zip(power.col(j)).for_each(|(x, y)| *x += y);
        }
        // m ← (Fhᵀ m + m Fh)/k = P + Pᵀ with P = m Fh/k: one product instead of two.
        matmul(
            next.as_mat_mut(),
            Accum::Replace,
            m.as_mat_ref(),
            fh.as_mat_ref(),
            scale,
            Par::Seq,
        );
        let weight = h / (k + 1) as f64;
        for j in 0..n {
            for i in 0..=j {
                let sum = next[(i, j)] + next[(j, i)];
                m[(i, j)] = sum;
                m[(j, i)] = sum;
                integral[(i, j)] += weight * sum;
                if i != j {
                    integral[(j, i)] += weight * sum;
                }
            }
        }
    }
    (phi, integral)
}

/// ∫₀ᵀ e^{At} V e^{Aᵀt} dt (the sampled covariance of continuous white noise of intensity V),
/// together with e^{AT}.
pub(crate) fn sampled_covariance(
    a: MatRef<'_, f64>,
    v: MatRef<'_, f64>,
    t: f64,
) -> Result<ExpGramian> {
    let at = transpose(a);
    let g = exp_gramian(at.as_ref(), v, t)?;
    Ok(ExpGramian {
        phi: transpose(g.phi.as_ref()),
        integral: g.integral,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_terms_meet_the_tail_bound_and_no_more() {
        assert_eq!(taylor_terms(0.5), MAX_TAYLOR_TERMS);
        let tail =
            |theta: f64, k: usize| (1..=k + 1).fold(1.0, |acc, j| acc * 2.0 * theta / j as f64);
        for i in 0..=50 {
            let theta = 0.25 + 0.005 * i as f64;
            let k = taylor_terms(theta);
            assert!(tail(theta, k) <= TAYLOR_TAIL, "θ = {theta}: {k} terms");
            assert!(
                tail(theta, k - 1) > TAYLOR_TAIL,
                "θ = {theta}: {k} terms, one fewer suffices"
            );
        }
    }

    #[test]
    fn scalar_integral_has_closed_form() {
        // ∫₀ᵀ e^{2ft} w dt = w (e^{2fT} − 1)/(2f).
        for &(fv, t) in &[(-3.0e4, 1e-2), (-1.0, 0.5), (2.0, 0.7), (-5.0, 3.0)] {
            let f = padded::from_fn(1, 1, |_, _| fv);
            let w = padded::from_fn(1, 1, |_, _| 1.7);
            let g = exp_gramian(f.as_ref(), w.as_ref(), t).unwrap();
            let exact = 1.7 * (2.0 * fv * t).exp_m1() / (2.0 * fv);
            assert!(
                (g.integral[(0, 0)] - exact).abs() <= 1e-14 * exact.abs(),
                "{fv} {t}"
            );
            assert!((g.phi[(0, 0)] - (fv * t).exp()).abs() <= 1e-13 * (fv * t).exp());
        }
    }
}
