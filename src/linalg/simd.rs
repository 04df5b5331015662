//! The instruction set of the small-plant fast paths, chosen at run time.
//!
//! The crate is compiled for the baseline of its target (SSE2 on x86-64), which every CPU of
//! that target runs; most CPUs in use have more. [`dispatch`] runs a [`Kernel`] compiled a
//! second time for AVX2 + FMA ("x86-64-v3", detected once per call by `pulp`, which faer
//! itself uses the same way) or for NEON on aarch64, and selects fused multiply-adds for
//! the error of a product ([`Fused`]) there, where they are one instruction. Elsewhere the
//! kernel runs as compiled, with Dekker's splitting ([`Split`]).
//!
//! Both product errors are exact, so a kernel gives the same bits on every CPU (see
//! [`crate::linalg::compensated`] for the ends of the exponent range), while the stack
//! kernels' loops over constant bounds use four lanes instead of two. The price is that
//! code runs in the faster instruction set only where it is inlined into the kernel: the
//! fast paths mark their functions `#[inline(always)]` for that reason (the gain, measured on
//! the truck seat, is in docs/performance.md).

use super::compensated::{Fused, ProductError, Split};

/// A computation generic in how it finds the error of a product, run by [`dispatch`].
pub(crate) trait Kernel {
    type Output;
    /// The computation with product errors found by `P`.
    fn run<P: ProductError>(self) -> Self::Output;
}

/// `kernel.run()` compiled for the best instruction set this CPU has, with [`Fused`] product
/// errors where that set has fused multiply-adds, else with [`Split`].
pub(crate) fn dispatch<K: Kernel>(kernel: K) -> K::Output {
    pulp::Arch::new().dispatch(BestSimd(kernel))
}

/// `kernel` compiled for the target's baseline, with [`Split`] product errors: what
/// [`dispatch`] runs on a CPU without the faster sets.
///
/// Kept out of line so that the dispatch and the tests share one copy of it: every kernel
/// function is `#[inline(always)]`, so each call site of `run` would otherwise compile the
/// whole kernel again (for the fast paths, the larger part of the crate's test build).
#[inline(never)]
pub(crate) fn baseline<K: Kernel>(kernel: K) -> K::Output {
    kernel.run::<Split>()
}

/// The adapter from pulp's dispatch to a [`Kernel`].
struct BestSimd<K>(K);

impl<K: Kernel> pulp::WithSimd for BestSimd<K> {
    type Output = K::Output;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> K::Output {
        // pulp's non-scalar sets on these targets (x86-64-v3 and up, NEON) include FMA.
        let fused = !S::IS_SCALAR && cfg!(any(target_arch = "x86_64", target_arch = "aarch64"));
        if fused {
            self.0.run::<Fused>()
        } else {
            baseline(self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::compensated::Twofold;

    /// (1 + 2⁻³⁰)² − 2⁻²⁹ = 1 + 2⁻⁶⁰ in twofold (1 in double precision).
    #[derive(Clone, Copy)]
    struct CancellingDot;

    impl Kernel for CancellingDot {
        type Output = (f64, f64);
        fn run<P: ProductError>(self) -> (f64, f64) {
            let x = 1.0 + 2f64.powi(-30);
            let terms = [(x, x), (-(2f64.powi(-29)), 1.0)];
            let sum = terms
                .iter()
                .fold(Twofold::<P>::ZERO, |acc, &(a, b)| acc.add_product(a, b));
            (sum.hi, sum.lo)
        }
    }

    #[test]
    fn the_dispatched_kernel_computes_what_both_product_errors_compute() {
        let expected = (1.0, 2f64.powi(-60));
        assert_eq!(CancellingDot.run::<Split>(), expected);
        assert_eq!(CancellingDot.run::<Fused>(), expected);
        assert_eq!(baseline(CancellingDot), expected);
        assert_eq!(dispatch(CancellingDot), expected);
    }
}
