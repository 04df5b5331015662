//! The fast path of the DARE for small plants (n ≤ 8 states, E = I, R well conditioned), the
//! discrete counterpart of the CARE's (`small.rs`, whose data, refinement loop and stack
//! kernels it shares): `dlqr`, `lqrd` and `dlqe` of the truck seat solve a 6-state DARE.
//!
//! **Algorithm.** With A_s = A − BR⁻¹Sᵀ, G = BR⁻¹Bᵀ, Q_s = Q − SR⁻¹Sᵀ the DARE is
//! X = Q_s + A_sᵀX(I + GX)⁻¹A_s, and the structure-preserving doubling algorithm (Chu, Fan,
//! Lin & Wang, Int. J. Control 77 (2004); convergence: Lin & Xu, SIAM J. Matrix Anal. Appl.
//! 28 (2006)) iterates
//! Aₖ₊₁ = Aₖ(I + GₖHₖ)⁻¹Aₖ, Gₖ₊₁ = Gₖ + Aₖ(I + GₖHₖ)⁻¹GₖAₖᵀ, Hₖ₊₁ = Hₖ + AₖᵀHₖ(I + GₖHₖ)⁻¹Aₖ
//! from (A_s, G, Q_s); Hₖ → X with error O(ρ^(2ᵏ)), ρ the closed loop's spectral radius, and
//! A may be singular. It stops when the increment of H is 10⁻⁵ of H (the next would be at
//! ~10⁻¹⁰). Hewer's Newton steps (IEEE TAC 16 (1971)) then refine X with the residual of the
//! original equation AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q evaluated in twofold
//! arithmetic — the solve with R + BᵀXB refined once with a twofold residual, so that its
//! conditioning does not limit the gain — and their Stein equations solved in Kronecker form.
//!
//! States the inputs do not reach are split off as on the CARE's path (`small.rs`): doubling
//! for the reached states' own DARE, then a Stein–Sylvester and a Stein block
//! (`solution_by_blocks`), and Hewer's corrections by blocks; the refinement and its tests are
//! the whole equation's.
//!
//! **Trust.** As for the CARE: returned only when the refinement converged to X's rounding
//! with a residual no larger than that rounding causes, and every closed-loop pole lies inside
//! the circle of radius 1 − √ε (the Schur path's boundary test judges the rest); anything else
//! — a singular I + GₖHₖ or R + BᵀXB, no convergence, a pole near the circle — returns `None`
//! and the Cayley/Schur path runs.
//!
//! **Instruction set.** Dispatched at run time as the CARE's (`small.rs`), with the same bits.

// Index loops over constant bounds are the point of these kernels (see `small.rs`).
#![allow(clippy::needless_range_loop)]

use super::problem::{Problem, Views};
use super::small::{
    at_order, at_order_kernel, balanced_poles, padded_inputs, refine_to_rounding, relative,
    within_reach, Data, Evaluation, MAX_INPUTS,
};
use super::{verification_margin, RiccatiSolution, BOUNDARY_TOLERANCE};
use crate::linalg::block_triangular::{self, Equation, Split};
use crate::linalg::compensated::{ProductError, Twofold, TwofoldVector};
use crate::linalg::padded;
use crate::linalg::simd::dispatch;
use crate::linalg::small::{
    inverse_and_log_det, mul, mul_t, norm1, norm_fro, plus, stein, symmetric_part, tmul, transpose,
    zeros, Square,
};

/// Doubling steps at most (ρ = 1 − 10⁻⁸ needs ~31; the pole test declines anything closer).
const MAX_DOUBLINGS: usize = 36;
/// Relative increment ‖Hₖ₊₁ − Hₖ‖₁/‖Hₖ₊₁‖₁ at which the doubling stops: the convergence is
/// quadratic, so Hₖ₊₁ is then within ~10⁻⁸, and Hewer steps (order n, each cheaper than a
/// doubling) take it to rounding (truck seat, Ts = 1 ms: increments 8.5·10⁻³, 4.8·10⁻⁵,
/// 1.5·10⁻⁹ in the last doublings).
const DOUBLING_CONVERGED: f64 = 1e-4;

/// The stabilising solution of the DARE in `p` by the fast path, or `None` when the equation
/// is outside its reach or its result is not verified (see the module documentation).
pub(super) fn solve(p: &Problem, max_residual: f64) -> Option<RiccatiSolution> {
    solve_views(p.views()?, max_residual)
}

/// [`solve`] for data given as views (Q and R symmetrised as they are copied).
pub(super) fn solve_views(v: Views<'_>, max_residual: f64) -> Option<RiccatiSolution> {
    within_reach(&v, max_residual, |n| dispatch(AtOrder { v, n }))
}

at_order_kernel!(solve_order);

/// The fast path at order N (K = N(N + 1)/2 the unknowns of its Stein equations, H = 2N the
/// rows of the basis whose condition is reported).
#[inline(always)]
fn solve_order<const N: usize, const H: usize, const K: usize, P: ProductError>(
    v: &Views<'_>,
) -> Option<RiccatiSolution> {
    let data = Data::<N>::new(v)?;
    let g = data.g();
    let split = data.unreached_split();
    let y0 = match &split {
        None => doubling(data.a_s, g, data.q_s)?,
        Some(split) => solution_by_blocks::<N, K>(&data, split, &g)?,
    };
    let accepted = refine_to_rounding(
        y0,
        #[inline(always)]
        |y| evaluate::<N, P>(&data, y),
        #[inline(always)]
        |e| {
            let acl = data.closed_loop(&e.k);
            match &split {
                None => stein::<N, K>(&acl, &e.res),
                Some(split) => {
                    block_triangular::solve::<N, K>(Equation::Discrete, split, &acl, &e.res)
                }
            }
        },
        #[inline(always)]
        |e| rounding_residual(&data, e),
    )?;
    let (poles, _) = balanced_poles(data.closed_loop(&accepted.k))?;
    let radius = 1.0 - BOUNDARY_TOLERANCE.max(verification_margin(N));
    if !poles.iter().all(|l| l.norm() < radius) {
        return None;
    }
    let rcond = data.subspace_rcond(&g, &accepted.y);
    Some(RiccatiSolution {
        x: padded::from_fn(N, N, |i, j| accepted.y[j][i]),
        k: padded::from_fn(data.m, N, |c, j| accepted.k[j][c]),
        poles,
        residual: accepted.rel,
        rcond,
    })
}

/// The stabilising solution Y of the reduced DARE Y = Q_s + A_sᵀY(I + GY)⁻¹A_s to the
/// doubling's accuracy, by the blocks of the unreached states' `split` (1: reached, 2: the
/// others; A_s₂₁ = 0 and G vanishes outside G₁₁): Y₁₁ from the reached states' own DARE
/// ([`Data::reached_solution`]), then with F = (I + GY)⁻¹A_s at Y = diag(Y₁₁, 0) — whose
/// blocks are F₁₁ = (I + G₁₁Y₁₁)⁻¹A₁₁ and F₂₂ = A₂₂ — the Stein–Sylvester equation
/// F₁₁ᵀY₁₂A₂₂ − Y₁₂ + (Q₁₂ + F₁₁ᵀY₁₁A₁₂) = 0, and with F' = (I + GY)⁻¹A_s at Y with Y₁₂ in place
/// the Stein equation A₂₂ᵀY₂₂A₂₂ − Y₂₂ + (Q_s + A_sᵀYF')₂₂ = 0: the blocks of the DARE, whose
/// (2, 2) block of A_sᵀY(I + GY)⁻¹A_s is A₂₂ᵀY₂₂A₂₂ plus that of A_sᵀYF' with Y₂₂ = 0.
/// `None` when one of them fails.
#[inline(always)]
fn solution_by_blocks<const N: usize, const K: usize>(
    data: &Data<N>,
    split: &Split<N>,
    g: &Square<N>,
) -> Option<Square<N>> {
    let mut y = data.reached_solution(Equation::Discrete, split, g)?;
    let closed_loop = |y: &Square<N>| -> Option<Square<N>> {
        let mut w = mul(g, y);
        for (i, col) in w.iter_mut().enumerate() {
            col[i] += 1.0;
        }
        let (w_inv, _) = inverse_and_log_det(&w)?;
        Some(mul(&w_inv, &data.a_s))
    };
    let f = closed_loop(&y)?;
    let c = plus(&data.q_s, &tmul(&f, &mul(&y, &data.a_s)));
    block_triangular::coupling_block::<N, K>(Equation::Discrete, &f, &c, split, &mut y)?;
    let f = closed_loop(&y)?;
    let c = plus(&data.q_s, &tmul(&data.a_s, &mul(&y, &f)));
    block_triangular::symmetric_block::<N, K>(
        Equation::Discrete,
        &data.a_s,
        &c,
        split.rest(),
        &mut y,
    )?;
    Some(symmetric_part(&y))
}

/// Hₖ of the doubling iteration once its increment is [`DOUBLING_CONVERGED`]; `None` on a
/// singular I + GₖHₖ or without convergence.
#[inline(always)]
pub(super) fn doubling<const N: usize>(
    mut a: Square<N>,
    mut g: Square<N>,
    mut h: Square<N>,
) -> Option<Square<N>> {
    for _ in 0..MAX_DOUBLINGS {
        let mut w = mul(&g, &h);
        for i in 0..N {
            w[i][i] += 1.0;
        }
        let (w_inv, _) = inverse_and_log_det(&w)?;
        let wa = mul(&w_inv, &a);
        let wg = mul(&w_inv, &g);
        let increment = tmul(&a, &mul(&h, &wa));
        g = symmetric_part(&plus(&mul_t(&mul(&a, &wg), &a), &g));
        a = mul(&a, &wa);
        h = symmetric_part(&plus(&h, &increment));
        let (step, size) = (norm1(&increment), norm1(&h));
        if !(step.is_finite() && size.is_finite()) {
            return None;
        }
        if step <= DOUBLING_CONVERGED * size {
            return Some(h);
        }
    }
    None
}

/// The residual of the original DARE at Y (exactly symmetric) in twofold arithmetic. (Loops
/// rather than `fold`, which was left out of line once everything around it is inlined into
/// the dispatched kernel: compiled for the baseline, its fused products became library calls.)
#[inline(always)]
fn evaluate<const N: usize, P: ProductError>(data: &Data<N>, y: Square<N>) -> Evaluation<N> {
    debug_assert!((0..N).all(|j| (0..N).all(|i| y[j][i] == y[i][j])));
    let m = data.m;
    let zero_wide = || [[Twofold::<P>::ZERO; MAX_INPUTS]; N];
    // The products run down columns (vectorised, see `TwofoldVector`), each entry summed in
    // the order of its dot product, k = 0, 1, …; Y is symmetric, so its columns are its rows,
    // and Aᵀ holds the rows of A as columns.
    let at = transpose(&data.a).map(TwofoldVector::<N, P>::from_doubles);
    // YA, column j = Σₖ (column k of Y)·aₖⱼ.
    let mut ya = [TwofoldVector::<N, P>::ZERO; N];
    for (ya_j, a_j) in ya.iter_mut().zip(&data.a) {
        for (y_k, &a_kj) in y.iter().zip(a_j) {
            ya_j.add_products(y_k, a_kj);
        }
    }
    // AᵀYA, column j = Σₖ (row k of A)ᵀ·(YA)ₖⱼ.
    let mut atya = [TwofoldVector::<N, P>::ZERO; N];
    for (atya_j, ya_j) in atya.iter_mut().zip(&ya) {
        for (k, at_k) in at.iter().enumerate() {
            atya_j.add_twofold_products(at_k, ya_j.get(k));
        }
    }
    // YB, L = AᵀYB + S, M = R + BᵀYB.
    let mut yb = [TwofoldVector::<N, P>::ZERO; MAX_INPUTS];
    for (yb_c, b_c) in yb.iter_mut().zip(&data.b).take(m) {
        for (y_k, &b_kc) in y.iter().zip(b_c) {
            yb_c.add_products(y_k, b_kc);
        }
    }
    let mut l = [TwofoldVector::<N, P>::ZERO; MAX_INPUTS];
    for (c, (l_c, yb_c)) in l.iter_mut().zip(&yb).enumerate().take(m) {
        if let Some(s) = &data.s {
            *l_c = TwofoldVector::from_doubles(s[c]);
        }
        for (k, at_k) in at.iter().enumerate() {
            l_c.add_twofold_products(at_k, yb_c.get(k));
        }
    }
    let mut gram = [[Twofold::<P>::ZERO; MAX_INPUTS]; MAX_INPUTS];
    for d in 0..m {
        for c in 0..m {
            let mut t = Twofold::<P>::from(data.r[d][c]);
            for k in 0..N {
                t = t + Twofold::from(data.b[c][k]) * yb[d].get(k);
            }
            gram[d][c] = t;
        }
    }
    // K = M⁻¹Lᵀ: a solve in double, refined once with the twofold residual Lᵀ − MK₀.
    let padded = padded_inputs(m, |c, d| gram[d][c].value());
    let Some((m_inv, _)) = inverse_and_log_det(&padded) else {
        // R + BᵀYB singular: an iterate the refinement rejects (its residual is NaN).
        return Evaluation {
            y,
            k: [[0.0; MAX_INPUTS]; N],
            res: zeros::<N>(),
            rel: f64::NAN,
            scale: f64::NAN,
        };
    };
    let apply_inverse =
        |v: &dyn Fn(usize) -> f64, c: usize| -> f64 { (0..m).map(|d| m_inv[d][c] * v(d)).sum() };
    let mut k = zero_wide();
    for j in 0..N {
        let k0: [f64; MAX_INPUTS] = std::array::from_fn(|c| {
            if c < m {
                apply_inverse(&|d| l[d].get(j).value(), c)
            } else {
                0.0
            }
        });
        let defect: [f64; MAX_INPUTS] = std::array::from_fn(|c| {
            if c >= m {
                return 0.0;
            }
            let mut t = l[c].get(j);
            for d in 0..m {
                t = t - gram[d][c] * Twofold::from(k0[d]);
            }
            t.value()
        });
        for c in 0..m {
            let correction = apply_inverse(&|d| defect[d], c);
            k[j][c] = Twofold::<P>::from(k0[c]) + Twofold::<P>::from(correction);
        }
    }
    // Res = (AᵀYA − Y) − LK + Q.
    let mut n_atya = 0.0;
    for col in &atya {
        for t in &col.hi {
            n_atya += t * t;
        }
    }
    data.evaluation(
        y,
        (
            |i, j| atya[j].get(i) - Twofold::<P>::from(y[j][i]),
            n_atya.sqrt() + norm_fro(&y),
        ),
        &l,
        &k,
    )
}

/// The relative residual that rounding Y to double can cause by itself: with |E| ≤ ε/2|Y|,
/// Res(Y + E) − Res(Y) ≈ A_clᵀEA_cl − E, at most ε(‖|A_cl|ᵀ|Y||A_cl|‖_F + ‖Y‖_F)/2.
#[inline(always)]
fn rounding_residual<const N: usize>(data: &Data<N>, e: &Evaluation<N>) -> f64 {
    let acl = data.closed_loop(&e.k).map(|c| c.map(f64::abs));
    let abs_y = e.y.map(|c| c.map(f64::abs));
    let t = tmul(&acl, &mul(&abs_y, &acl));
    relative(f64::EPSILON * (norm_fro(&t) + norm_fro(&e.y)), e.scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::simd::baseline;

    #[test]
    fn the_baseline_and_the_dispatched_path_give_the_same_solution() {
        crate::riccati::fast_path_checks::assert_product_errors_agree(1.5, |p| {
            let kernel = AtOrder {
                v: p.views().unwrap(),
                n: p.n(),
            };
            [baseline(kernel), dispatch(kernel)]
        });
    }
}
