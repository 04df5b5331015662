//! Double-double ("twofold") arithmetic from error-free transformations, for residuals that
//! must be evaluated to about twice the working precision: Knuth's TwoSum and TwoProduct, as in
//! Ogita, Rump & Oishi, "Accurate sum and dot product", SIAM J. Sci. Comput. 26 (2005).
//!
//! A [`Twofold`] is an unevaluated sum hi + lo with |lo| ≤ ulp(hi)/2; products and sums of
//! doubles accumulated in it carry an error of order ε²·Σ|terms| + ε·|result|, so a residual
//! that cancels to ε·‖terms‖ in double precision is still resolved to its own leading digits.
//!
//! The error of a product is found by one of two [`ProductError`]s that give the same exact
//! error: [`Split`] (Dekker's splitting, no FMA needed: 17 operations) and [`Fused`] (one fused
//! multiply-add), which the small-plant fast paths select where the CPU has FMA
//! ([`crate::linalg::simd`]); elsewhere a fused multiply-add would be a library call. The two
//! agree bit for bit except at the ends of the exponent range: a split overflows for
//! |x| > 2⁹⁹⁶ (a non-finite result, which callers treat as failure) and loses the error's low
//! bits where it underflows, where the fused error is exact.

use std::marker::PhantomData;
use std::ops::{Add, Mul, Neg, Sub};

/// How the rounding error of a product of two doubles is found exactly.
pub(crate) trait ProductError: Copy {
    /// (p, e) with p = fl(a·b) and p + e = a·b exactly (barring overflow and underflow).
    fn two_product(a: f64, b: f64) -> (f64, f64);
}

/// Dekker's TwoProduct by Veltkamp's splitting: exact on every target, without FMA.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Split;

/// TwoProduct by one fused multiply-add, e = fma(a, b, −p): exact, and a single instruction
/// where the code is compiled for a CPU with FMA (a slow library call elsewhere).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Fused;

impl ProductError for Split {
    /// Dekker's product, barring underflow (and overflow of a split, |x| > 2⁹⁹⁶).
    #[inline(always)]
    fn two_product(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        let (ah, al) = split(a);
        let (bh, bl) = split(b);
        (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
    }
}

impl ProductError for Fused {
    #[inline(always)]
    fn two_product(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        (p, a.mul_add(b, -p))
    }
}

/// hi + lo, unevaluated; products formed with the error `P`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Twofold<P = Split> {
    pub hi: f64,
    pub lo: f64,
    product: PhantomData<P>,
}

/// (s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth).
#[inline(always)]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// x = hi + lo with hi holding the leading 26 bits (Veltkamp's splitting, factor 2²⁷ + 1).
#[inline(always)]
fn split(x: f64) -> (f64, f64) {
    let c = 134_217_729.0 * x;
    let hi = c - (c - x);
    (hi, x - hi)
}

impl<P: ProductError> Twofold<P> {
    pub const ZERO: Self = Self::new(0.0, 0.0);

    /// hi + lo as given (|lo| ≤ ulp(hi)/2, as the operations leave it).
    #[inline(always)]
    pub const fn new(hi: f64, lo: f64) -> Self {
        Self {
            hi,
            lo,
            product: PhantomData,
        }
    }

    /// The double nearest hi + lo (to within one rounding).
    #[inline(always)]
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }

    /// Renormalised from a sum s + e with |e| possibly above ulp(s)/2.
    #[inline(always)]
    fn from_parts(s: f64, e: f64) -> Self {
        let (hi, lo) = two_sum(s, e);
        Self::new(hi, lo)
    }

    /// The exact product of two doubles.
    #[inline(always)]
    pub fn product(a: f64, b: f64) -> Self {
        let (hi, lo) = P::two_product(a, b);
        Self::new(hi, lo)
    }

    /// self + a·b for doubles a, b (the step of a twofold dot product).
    #[inline(always)]
    pub fn add_product(self, a: f64, b: f64) -> Self {
        self + Self::product(a, b)
    }
}

impl<P: ProductError> From<f64> for Twofold<P> {
    #[inline(always)]
    fn from(x: f64) -> Self {
        Self::new(x, 0.0)
    }
}

impl<P: ProductError> Add for Twofold<P> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        let (s, e) = two_sum(self.hi, other.hi);
        Self::from_parts(s, e + (self.lo + other.lo))
    }
}

impl<P: ProductError> Neg for Twofold<P> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }
}

impl<P: ProductError> Sub for Twofold<P> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        self + (-other)
    }
}

impl<P: ProductError> Mul for Twofold<P> {
    type Output = Self;
    /// The product to twofold precision (the lo·lo term is below it).
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        let (p, e) = P::two_product(self.hi, other.hi);
        Self::from_parts(p, e + (self.hi * other.lo + self.lo * other.hi))
    }
}

/// N twofold numbers held as an array of leading parts and an array of trailing parts
/// (structure of arrays): entry by entry the arithmetic of N [`Twofold`]s, bit for bit, in loops
/// over the entries that the compiler vectorises — an array of `Twofold` interleaves the parts,
/// and its dot products (one dependent chain per entry) did not vectorise: the small-plant
/// residuals took 2.6 times as long that way (docs/performance.md).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TwofoldVector<const N: usize, P = Split> {
    pub hi: [f64; N],
    pub lo: [f64; N],
    product: PhantomData<P>,
}

impl<const N: usize, P: ProductError> TwofoldVector<N, P> {
    pub const ZERO: Self = Self::from_doubles([0.0; N]);

    /// The doubles x, exactly.
    #[inline(always)]
    pub const fn from_doubles(x: [f64; N]) -> Self {
        Self {
            hi: x,
            lo: [0.0; N],
            product: PhantomData,
        }
    }

    /// Entry i.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Twofold<P> {
        Twofold::new(self.hi[i], self.lo[i])
    }

    #[inline(always)]
    fn set(&mut self, i: usize, t: Twofold<P>) {
        self.hi[i] = t.hi;
        self.lo[i] = t.lo;
    }

    /// selfᵢ + xᵢ·s for every i: one step of N twofold dot products at once.
    #[inline(always)]
    pub fn add_products(&mut self, x: &[f64; N], s: f64) {
        for (i, &x_i) in x.iter().enumerate() {
            self.set(i, self.get(i).add_product(x_i, s));
        }
    }

    /// selfᵢ + xᵢ·s for every i, x and s in twofold.
    #[inline(always)]
    pub fn add_twofold_products(&mut self, x: &Self, s: Twofold<P>) {
        for i in 0..N {
            self.set(i, self.get(i) + x.get(i) * s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_free_transformations_are_exact() {
        // 1 + 2⁻⁶⁰ is not a double: the sum keeps the tail.
        let tiny = 2f64.powi(-60);
        assert_eq!(two_sum(1.0, tiny), (1.0, tiny));
        // (1 + 2⁻³⁰)² = 1 + 2⁻²⁹ + 2⁻⁶⁰: the product's tail is 2⁻⁶⁰.
        let x = 1.0 + 2f64.powi(-30);
        assert_eq!(
            Split::two_product(x, x),
            (1.0 + 2f64.powi(-29), 2f64.powi(-60))
        );
        // 0.1·3 in twofold: 0.1 (as a double) times 3 exactly.
        let p = Twofold::<Split>::product(0.1, 3.0);
        assert_eq!(p.hi, 0.30000000000000004);
        assert_eq!(p.lo, -2.7755575615628914e-17);
    }

    #[test]
    fn a_cancelling_dot_product_keeps_its_leading_digits() {
        // x·y = 1e16·1 + 1·1 − 1e16·1: exactly 1, which double precision loses (0 or 2).
        let terms = [(1e16, 1.0), (1.0, 1.0), (-1e16, 1.0)];
        let plain: f64 = terms.iter().map(|(a, b)| a * b).sum();
        let twofold = terms
            .iter()
            .fold(Twofold::<Split>::ZERO, |acc, &(a, b)| acc.add_product(a, b));
        assert_ne!(plain, 1.0);
        assert_eq!(twofold.value(), 1.0);
        // A twofold product of twofolds: (1 + 2⁻⁶⁰)·(1 − 2⁻⁶⁰) = 1 − 2⁻¹²⁰ → (1, −0 or tiny).
        let a = Twofold::<Split>::new(1.0, 2f64.powi(-60));
        let b = Twofold::<Split>::new(1.0, -(2f64.powi(-60)));
        let c = a * b;
        assert_eq!(c.hi, 1.0);
        assert!(c.lo.abs() < 2f64.powi(-110));
        assert_eq!((a - a).value(), 0.0);
    }

    #[test]
    fn twofold_vectors_do_the_arithmetic_of_twofolds_entry_by_entry() {
        // Entries of all signs and six decades, cancelling dot products among them.
        let x: [f64; 7] = std::array::from_fn(|i| (i as f64 - 3.1) * 10f64.powi(i as i32 - 3));
        let mut v = TwofoldVector::<7>::from_doubles(x);
        let mut w = TwofoldVector::<7>::ZERO;
        let mut scalars: [Twofold; 7] = std::array::from_fn(|i| Twofold::from(x[i]));
        let mut twofold_scalars = [Twofold::<Split>::ZERO; 7];
        for step in 0..5 {
            let s = 0.3 - 0.7 * step as f64;
            v.add_products(&x, s);
            let t = Twofold::<Split>::product(s, 1.0 / 3.0);
            w.add_twofold_products(&v, t);
            for i in 0..7 {
                scalars[i] = scalars[i].add_product(x[i], s);
                twofold_scalars[i] = twofold_scalars[i] + scalars[i] * t;
            }
        }
        for i in 0..7 {
            assert_eq!(v.get(i), scalars[i]);
            assert_eq!(w.get(i), twofold_scalars[i]);
        }
    }

    #[test]
    fn split_and_fused_product_errors_agree_bit_for_bit() {
        // Products across the exponent range where Dekker's splitting is exact (|x| ≤ 2⁹⁹⁵,
        // errors above the subnormals), of mantissas that fill all 53 bits.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..20_000 {
            let mantissa = |bits: u64| 1.0 + (bits >> 12) as f64 / (1u64 << 52) as f64;
            let exponent = |bits: u64| ((bits % 900) as i32) - 450;
            let (ra, rb) = (next(), next());
            let a =
                mantissa(ra) * 2f64.powi(exponent(ra >> 3)) * if ra & 1 == 0 { 1.0 } else { -1.0 };
            let b = mantissa(rb) * 2f64.powi(exponent(rb >> 3));
            let (split, fused) = (Split::two_product(a, b), Fused::two_product(a, b));
            assert_eq!(split.0.to_bits(), fused.0.to_bits(), "{a:e}·{b:e}");
            assert_eq!(split.1.to_bits(), fused.1.to_bits(), "{a:e}·{b:e}");
        }
        // Beyond 2⁹⁹⁶ the split overflows; the fused error stays exact.
        let big = 2f64.powi(1000) * (1.0 + f64::EPSILON);
        assert!(!Split::two_product(big, 0.5).1.is_finite());
        assert_eq!(Fused::two_product(big, 0.5), (big * 0.5, 0.0));
    }
}
