//! Quadratic cost weights J = ∫ (xᵀQx + uᵀRu + 2xᵀNu) dt (or the sum over samples), validated once.

use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::{self, check_finite, check_shape, check_square_finite, check_symmetric};
use faer::{Mat, MatRef};

/// Validated LQ weights: Q = Qᵀ ≥ 0 (n×n), R = Rᵀ > 0 (m×m) and an optional cross weight N
/// (n×m) with the joint weight [[Q, N], [Nᵀ, R]] ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticCost {
    q: Mat<f64>,
    r: Mat<f64>,
    n: Mat<f64>,
}

impl QuadraticCost {
    /// Weights without cross term (N = 0).
    ///
    /// # Errors
    /// [`Error::Shape`] if Q or R is not square, [`Error::NonFinite`] for NaN/∞,
    /// [`Error::NotSymmetric`] beyond rounding (what passes is symmetrised),
    /// [`Error::NotPositiveSemidefinite`] for Q, [`Error::NotPositiveDefinite`] for R.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::QuadraticCost;
    /// let cost = QuadraticCost::new(mat![[1.0, 0.0], [0.0, 2.0]].as_ref(), mat![[0.5]].as_ref()).unwrap();
    /// assert_eq!(cost.r()[(0, 0)], 0.5);
    /// assert!(QuadraticCost::new(mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).is_err()); // R = 0
    /// ```
    pub fn new(q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Self> {
        check_square_finite("q", q)?;
        check_square_finite("r", r)?;
        let q = check_symmetric("q", q)?;
        let r = check_symmetric("r", r)?;
        linalg::check_psd("q", q.as_ref())?;
        check_positive_definite("r", r.as_ref())?;
        let n = padded::zeros(q.nrows(), r.nrows());
        Ok(Self { q, r, n })
    }

    /// Adds the cross weight N (n×m): J = ∫ xᵀQx + uᵀRu + 2xᵀNu.
    ///
    /// # Errors
    /// [`Error::Shape`], [`Error::NonFinite`], and [`Error::NotPositiveSemidefinite`] (argument
    /// `"[[Q, N], [Nᵀ, R]]"`) when the joint weight is indefinite, i.e. the cost is unbounded
    /// below. The joint weight itself is tested, scaled by powers of 2 to a unit diagonal
    /// (exact, independent of the units), against 100(n + m)ε times its largest eigenvalue, so
    /// a singular one — that of a cost on outputs y = Cx + Du, [C D]ᵀW[C D] — is accepted.
    pub fn with_cross(mut self, n: MatRef<'_, f64>) -> Result<Self> {
        check_shape("n", n, self.q.nrows(), self.r.nrows(), "states × inputs")?;
        check_finite("n", n)?;
        check_joint_psd("[[Q, N], [Nᵀ, R]]", self.q.as_ref(), n, self.r.as_ref())?;
        self.n = n.to_padded();
        Ok(self)
    }

    /// State weight Q.
    pub fn q(&self) -> MatRef<'_, f64> {
        self.q.as_ref()
    }
    /// Input weight R.
    pub fn r(&self) -> MatRef<'_, f64> {
        self.r.as_ref()
    }
    /// Cross weight N (zero unless set).
    pub fn n(&self) -> MatRef<'_, f64> {
        self.n.as_ref()
    }
    /// Number of states the cost is for.
    pub fn n_states(&self) -> usize {
        self.q.nrows()
    }
    /// Number of inputs the cost is for.
    pub fn n_inputs(&self) -> usize {
        self.r.nrows()
    }

    /// Checks that the cost fits a system with `n` states and `m` inputs.
    pub(crate) fn check_fits(&self, n: usize, m: usize) -> Result<()> {
        check_shape("cost.q", self.q(), n, n, "states × states of the system")?;
        check_shape("cost.r", self.r(), m, m, "inputs × inputs of the system")
    }
}

/// R > 0, tested on its Jacobi scaling C = D⁻¹RD⁻¹ (D = diag(√rⱼⱼ) rounded to powers of 2,
/// so C is exact): a positive diagonal, a Cholesky factorisation of C, and C's smallest
/// eigenvalue above m·ε·‖C‖₁. Scaling is a change of input units (u = D⁻¹û turns uᵀRu into
/// ûᵀCû), so R = diag(1, 10⁻²⁰) is as positive definite as the identity — MATLAB's and
/// slycot's Cholesky-based checks accept it too — while a C whose smallest eigenvalue is at
/// rounding level is singular in every choice of units. The error reports R's own smallest
/// eigenvalue.
pub(crate) fn check_positive_definite(argument: &'static str, r: MatRef<'_, f64>) -> Result<()> {
    let m = r.nrows();
    if m == 0 {
        return Ok(());
    }
    let refuse = || Error::NotPositiveDefinite {
        argument,
        min_eigenvalue: linalg::min_eigenvalue_symmetric(r),
    };
    let Some(d) = unit_weight_scaling(r) else {
        return Err(refuse());
    };
    if m == 1 {
        // A positive finite scalar (what `unit_weight_scaling` accepted) is positive definite:
        // c = r/d² lies in [½, 2], and c > ε·|c| below; no copy needed.
        return Ok(());
    }
    let c = padded::from_fn(m, m, |i, j| r[(i, j)] / (d[i] * d[j]));
    let lo = linalg::min_eigenvalue_symmetric(c.as_ref());
    let hi = linalg::norm1(c.as_ref());
    let cholesky_fails = c.llt(faer::Side::Lower).is_err();
    if cholesky_fails || !(lo > (m as f64) * f64::EPSILON * hi) {
        return Err(refuse());
    }
    Ok(())
}

/// That the joint weight (or covariance) J = [[Q, N], [Nᵀ, R]] is positive semidefinite, by
/// [`linalg::check_psd`] on J itself (in the units that give J a unit diagonal), which accepts
/// a singular J — the joint weight of a cost on outputs y = Cx + Du, [C D]ᵀW[C D], whose Schur
/// complement Q − NR⁻¹Nᵀ is zero up to rounding (a test of that complement with a tolerance
/// relative to its own size refused it).
pub(crate) fn check_joint_psd(
    argument: &'static str,
    q: MatRef<'_, f64>,
    n: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<()> {
    let k = q.nrows();
    let joint = padded::from_fn(k + r.nrows(), k + r.nrows(), |i, j| match (i < k, j < k) {
        (true, true) => q[(i, j)],
        (true, false) => n[(i, j - k)],
        (false, true) => n[(j, i - k)],
        (false, false) => r[(i - k, j - k)],
    });
    linalg::check_psd(argument, joint.as_ref())
}

/// D = diag(dⱼ), dⱼ the power of 2 nearest √rⱼⱼ, so that D⁻¹RD⁻¹ has a diagonal in [½, 2]:
/// the input units in which a weight R is best conditioned for a diagonal scaling (van der
/// Sluis). `None` when a diagonal entry is not positive (R is then not positive definite).
pub(crate) fn unit_weight_scaling(r: MatRef<'_, f64>) -> Option<Vec<f64>> {
    (0..r.nrows())
        .map(|j| linalg::balance::sqrt_scale(r[(j, j)]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_definiteness_does_not_depend_on_the_input_units() {
        let accepted = |r: Mat<f64>| check_positive_definite("r", r.as_ref()).is_ok();
        // A weight in units 10¹⁰ apart is the identity in other units.
        assert!(accepted(padded::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => 1.0,
            (1, 1) => 1e-20,
            _ => 0.0,
        })));
        // So is a correlated one: D⁻¹RD⁻¹ = [[1, ½], [½, 1]].
        assert!(accepted(padded::from_fn(2, 2, |i, j| {
            let d = [1e6, 1e-6];
            d[i] * d[j] * if i == j { 1.0 } else { 0.5 }
        })));
        // Singular in every choice of units: the scaled matrix is [[1, 1], [1, 1 + 1e-15]].
        assert!(!accepted(padded::from_fn(2, 2, |i, j| {
            let d = [1e6, 1e-6];
            d[i] * d[j] * if i == 1 && j == 1 { 1.0 + 1e-15 } else { 1.0 }
        })));
        for bad in [-1e-30, 0.0, f64::NAN] {
            let r = padded::from_fn(2, 2, |i, j| match (i, j) {
                (0, 0) => 1.0,
                (1, 1) => bad,
                _ => 0.0,
            });
            match check_positive_definite("r", r.as_ref()) {
                Err(Error::NotPositiveDefinite { argument, .. }) => assert_eq!(argument, "r"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }
}
