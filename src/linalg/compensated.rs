//! Double-double ("twofold") arithmetic from error-free transformations, for residuals that
//! must be evaluated to about twice the working precision: Knuth's TwoSum and Dekker's
//! TwoProduct by splitting (no FMA needed, so the result is the same on every target), as in
//! Ogita, Rump & Oishi, "Accurate sum and dot product", SIAM J. Sci. Comput. 26 (2005).
//!
//! A [`Twofold`] is an unevaluated sum hi + lo with |lo| ≤ ulp(hi)/2; products and sums of
//! doubles accumulated in it carry an error of order ε²·Σ|terms| + ε·|result|, so a residual
//! that cancels to ε·‖terms‖ in double precision is still resolved to its own leading digits.
//! Overflow in a split (|x| > 2⁹⁹⁶) gives a non-finite result, which callers treat as failure.

use std::ops::{Add, Mul, Neg, Sub};

/// hi + lo, unevaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Twofold {
    pub hi: f64,
    pub lo: f64,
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

/// (p, e) with p = fl(a·b) and p + e = a·b exactly (Dekker), barring underflow.
#[inline(always)]
pub(crate) fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl Twofold {
    pub const ZERO: Twofold = Twofold { hi: 0.0, lo: 0.0 };

    /// The double nearest hi + lo (to within one rounding).
    #[inline(always)]
    pub fn value(self) -> f64 {
        self.hi + self.lo
    }

    /// Renormalised from a sum s + e with |e| possibly above ulp(s)/2.
    #[inline(always)]
    fn from_parts(s: f64, e: f64) -> Self {
        let (hi, lo) = two_sum(s, e);
        Self { hi, lo }
    }

    /// The exact product of two doubles.
    #[inline(always)]
    pub fn product(a: f64, b: f64) -> Self {
        let (hi, lo) = two_product(a, b);
        Self { hi, lo }
    }

    /// self + a·b for doubles a, b (the step of a twofold dot product).
    #[inline(always)]
    pub fn add_product(self, a: f64, b: f64) -> Self {
        self + Self::product(a, b)
    }
}

impl From<f64> for Twofold {
    #[inline(always)]
    fn from(x: f64) -> Self {
        Self { hi: x, lo: 0.0 }
    }
}

impl Add for Twofold {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        let (s, e) = two_sum(self.hi, other.hi);
        Self::from_parts(s, e + (self.lo + other.lo))
    }
}

impl Neg for Twofold {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Twofold {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        self + (-other)
    }
}

impl Mul for Twofold {
    type Output = Self;
    /// The product to twofold precision (the lo·lo term is below it).
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        let (p, e) = two_product(self.hi, other.hi);
        Self::from_parts(p, e + (self.hi * other.lo + self.lo * other.hi))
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
        assert_eq!(two_product(x, x), (1.0 + 2f64.powi(-29), 2f64.powi(-60)));
        // 0.1·3 in twofold: 0.1 (as a double) times 3 exactly.
        let p = Twofold::product(0.1, 3.0);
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
            .fold(Twofold::ZERO, |acc, &(a, b)| acc.add_product(a, b));
        assert_ne!(plain, 1.0);
        assert_eq!(twofold.value(), 1.0);
        // A twofold product of twofolds: (1 + 2⁻⁶⁰)·(1 − 2⁻⁶⁰) = 1 − 2⁻¹²⁰ → (1, −0 or tiny).
        let a = Twofold {
            hi: 1.0,
            lo: 2f64.powi(-60),
        };
        let b = Twofold {
            hi: 1.0,
            lo: -(2f64.powi(-60)),
        };
        let c = a * b;
        assert_eq!(c.hi, 1.0);
        assert!(c.lo.abs() < 2f64.powi(-110));
        assert_eq!((a - a).value(), 0.0);
    }
}
