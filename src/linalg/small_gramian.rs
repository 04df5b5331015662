//! The integral of [`gramian`](super::gramian) for F of order ≤ [`MAX_ORDER`] on stack
//! arrays: the same steps — F balanced when that lowers ‖F‖₁, the Taylor series of the
//! integral and of e^{Fh} on the step h = T/2ᵏ with ‖F‖₁h ≤ 1/2, the k doublings — with the
//! products of [`small`](super::small) instead of faer's, compiled for the best instruction
//! set ([`dispatch`]).
//!
//! Why: an `lqrd` of the truck seat integrates over F of order n + m = 7, where the faer
//! version's ~57 products (18 Taylor terms of two products, 7 doublings of three) and its
//! heap workspaces cost more than the arithmetic: 93 k of the 258 k instructions of the whole
//! `lqrd`. The results agree with that version's to rounding, not bit for bit (the products
//! sum in another order); a unit test compares the two.

// Index loops over constant bounds, as in `small`.
#![allow(clippy::needless_range_loop)]

use super::balance::diagonal_balance_on_stack;
use super::compensated::ProductError;
use super::gramian::{doublings, overflow, taylor_terms, ExpGramian};
use super::padded;
use super::simd::{dispatch, Kernel};
use super::small::{from_entries, identity, is_finite, mul, norm1, plus, tmul, Square};
use crate::error::Result;
use faer::MatRef;

/// The largest order of F taken on the stack: that of the small-plant Riccati paths (an
/// `lqrd`'s F has order n + m, so a plant of up to 8 states and inputs together; larger ones
/// stay with faer).
pub(crate) const MAX_ORDER: usize = 8;

/// [`gramian::exp_gramian`](super::gramian::exp_gramian) on stack arrays for
/// 1 ≤ order ≤ [`MAX_ORDER`], `None` for other orders.
pub(super) fn exp_gramian(
    f: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    t: f64,
) -> Option<Result<ExpGramian>> {
    if !(1..=MAX_ORDER).contains(&f.nrows()) {
        return None;
    }
    dispatch(OnStack { f, w, t })
}

/// The integral's data as a kernel for the instruction-set dispatch.
struct OnStack<'a> {
    f: MatRef<'a, f64>,
    w: MatRef<'a, f64>,
    t: f64,
}

impl Kernel for OnStack<'_> {
    type Output = Option<Result<ExpGramian>>;
    #[inline(always)]
    fn run<P: ProductError>(self) -> Self::Output {
        Some(match self.f.nrows() {
            1 => at_order::<1>(self),
            2 => at_order::<2>(self),
            3 => at_order::<3>(self),
            4 => at_order::<4>(self),
            5 => at_order::<5>(self),
            6 => at_order::<6>(self),
            7 => at_order::<7>(self),
            8 => at_order::<8>(self),
            _ => return None,
        })
    }
}

/// The integral at order N, balancing as `balance_lowering_norm1` does: with
/// F = DF̃D⁻¹, e^{FT} = D e^{F̃T} D⁻¹ and I(T) = D⁻¹ Ĩ(T) D⁻¹, Ĩ the integral of F̃ with
/// W̃ = DWD (D of powers of 2: every scaling exact).
#[inline(always)]
fn at_order<const N: usize>(data: OnStack<'_>) -> Result<ExpGramian> {
    let f: Square<N> = from_entries(|i, j| data.f[(i, j)]);
    let w: Square<N> = from_entries(|i, j| data.w[(i, j)]);
    let balancing = diagonal_balance_on_stack(&f).and_then(|d| {
        let balanced: Square<N> = from_entries(|i, j| f[j][i] * (d[j] / d[i]));
        (norm1(&balanced) < norm1(&f)).then_some((d, balanced))
    });
    let (phi, integral) = match balancing {
        None => unbalanced(&f, &w, data.t)?,
        Some((d, balanced)) => {
            let w_balanced: Square<N> = from_entries(|i, j| w[j][i] * d[i] * d[j]);
            let (phi, integral) = unbalanced(&balanced, &w_balanced, data.t)?;
            (
                from_entries(|i, j| phi[j][i] * (d[i] / d[j])),
                from_entries(|i, j| integral[j][i] / (d[i] * d[j])),
            )
        }
    };
    Ok(ExpGramian {
        phi: padded::from_fn(N, N, |i, j| phi[j][i]),
        integral: padded::from_fn(N, N, |i, j| integral[j][i]),
    })
}

/// (e^{FT}, I(T)) for F as given: the Taylor step and the doublings of `gramian`.
#[inline(always)]
fn unbalanced<const N: usize>(
    f: &Square<N>,
    w: &Square<N>,
    t: f64,
) -> Result<(Square<N>, Square<N>)> {
    let doublings = doublings(norm1(f), t)?;
    let h = t / 2f64.powi(doublings);
    let (mut phi, mut integral) = taylor_step(f, w, h);
    for _ in 0..doublings {
        // (φ, I) ← (φ², sym(I + φᵀIφ)).
        let carried = tmul(&phi, &mul(&integral, &phi));
        for j in 0..N {
            for i in 0..=j {
                let sum = integral[j][i] + 0.5 * (carried[j][i] + carried[i][j]);
                integral[j][i] = sum;
                integral[i][j] = sum;
            }
        }
        phi = mul(&phi, &phi);
    }
    if !(is_finite(&phi) && is_finite(&integral)) {
        return Err(overflow(t));
    }
    Ok((phi, integral))
}

/// (e^{Fh}, ∫₀ʰ e^{Fᵀt} W e^{Ft} dt) by their Taylor series for ‖F‖₁h ≤ 1/2, as `gramian`'s
/// `taylor_step`: Mₖhᵏ/k! carried as `m` (symmetric from the start, so that
/// FᵀMₖ + MₖF = P + Pᵀ with P = MₖF, one product per term), each term h·m/(k + 1).
#[inline(always)]
fn taylor_step<const N: usize>(f: &Square<N>, w: &Square<N>, h: f64) -> (Square<N>, Square<N>) {
    let fh: Square<N> = from_entries(|i, j| f[j][i] * h);
    let terms = taylor_terms(norm1(&fh));
    let mut m: Square<N> = from_entries(|i, j| 0.5 * (w[j][i] + w[i][j]));
    let mut integral: Square<N> = from_entries(|i, j| h * m[j][i]);
    let mut power = identity::<N>();
    let mut phi = identity::<N>();
    for k in 1..=terms {
        let scale = 1.0 / k as f64;
        let product = mul(&power, &fh);
        power = from_entries(|i, j| scale * product[j][i]);
        phi = plus(&phi, &power);
        let p = mul(&m, &fh);
        let weight = h / (k + 1) as f64;
        for j in 0..N {
            for i in 0..=j {
                let sum = scale * p[j][i] + scale * p[i][j];
                m[j][i] = sum;
                m[i][j] = sum;
                integral[j][i] += weight * sum;
                if i != j {
                    integral[i][j] += weight * sum;
                }
            }
        }
    }
    (phi, integral)
}

#[cfg(test)]
mod tests {
    use super::super::gramian::exp_gramian_by_faer;
    use super::*;
    use faer::Mat;

    fn noise(i: usize, j: usize, seed: usize) -> f64 {
        let x = ((i * 7919 + j * 104_729 + seed * 1_299_709) % 1_000_003) as f64;
        (x * 0.618_033_988_749_895).fract() - 0.5
    }

    fn relative_difference(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
        (a - b).norm_max() / a.norm_max().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn the_stack_integral_is_faers_to_rounding() {
        // Orders 1…8; stiff (a fast mode, many doublings), mixed units (balanced) and mild.
        let mut compared = 0;
        for n in 1..=MAX_ORDER {
            for seed in 0..12 {
                let units: Vec<f64> = (0..n)
                    .map(|i| {
                        if seed % 3 == 1 {
                            2f64.powi(10 * i as i32)
                        } else {
                            1.0
                        }
                    })
                    .collect();
                let f = Mat::from_fn(n, n, |i, j| {
                    let fast = if seed % 3 == 0 && i == j && i == 0 {
                        -4e4
                    } else {
                        0.0
                    };
                    (3.0 * noise(i, j, seed) - if i == j { 1.0 } else { 0.0 } + fast) * units[i]
                        / units[j]
                });
                let g = Mat::from_fn(n, n, |i, j| noise(i, j, seed + 100));
                let w = &g * g.transpose();
                let t = [1e-3, 0.05, 0.7][seed % 3];
                let ours = exp_gramian(f.as_ref(), w.as_ref(), t).unwrap().unwrap();
                let faers = exp_gramian_by_faer(f.as_ref(), w.as_ref(), t).unwrap();
                let (dp, di) = (
                    relative_difference(&faers.phi, &ours.phi),
                    relative_difference(&faers.integral, &ours.integral),
                );
                assert!(
                    dp <= 1e-13 && di <= 1e-13,
                    "n {n} seed {seed}: {dp:.1e} {di:.1e}"
                );
                compared += 1;
            }
        }
        assert_eq!(compared, 96);
        let big = Mat::<f64>::identity(MAX_ORDER + 1, MAX_ORDER + 1);
        assert!(exp_gramian(big.as_ref(), big.as_ref(), 1.0).is_none());
    }

    #[test]
    fn the_stack_integral_refuses_what_faers_refuses() {
        // ‖F‖·T beyond f64's range, and a transition that overflows.
        for (fv, t) in [(1e300, 1e300), (800.0, 1.0)] {
            let f = Mat::from_fn(2, 2, |i, j| if i == j { fv } else { 0.0 });
            let w = Mat::<f64>::identity(2, 2);
            let ours = exp_gramian(f.as_ref(), w.as_ref(), t).unwrap().err();
            let faers = exp_gramian_by_faer(f.as_ref(), w.as_ref(), t).err();
            assert!(ours.is_some(), "{fv} {t}");
            assert_eq!(format!("{ours:?}"), format!("{faers:?}"));
        }
    }
}
