//! LU factorisation with partial pivoting in storage the caller owns.
//!
//! faer's `PartialPivLu` copies the matrix, splits the factors into two more n×n matrices and
//! allocates an n×k buffer per solve to permute the right-hand sides: four n×n allocations for
//! one factor-and-solve. Here the factors overwrite the matrix (LAPACK's `dgetrf` layout) and a
//! solve permutes its right-hand sides into the output, so a computation whose matrices live in
//! one [`Workspace`](super::workspace::Workspace) allocates nothing of order n². The
//! factorisation is faer's own `lu_in_place` (same pivots and rounding as `PartialPivLu`).

use super::padded::ToPadded;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_unit_lower_triangular_in_place,
    solve_unit_upper_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::perm::{permute_rows, PermRef};
use faer::reborrow::IntoConst;
use faer::{Mat, MatMut, MatRef, Par};

/// P A = L U, with L (unit lower) and U (upper) in the storage of A.
pub(crate) struct LuInPlace<'a> {
    factors: MatRef<'a, f64>,
    forward: Vec<usize>,
    inverse: Vec<usize>,
}

impl<'a> LuInPlace<'a> {
    /// Factors the square `a` in place.
    pub(crate) fn factor(mut a: MatMut<'a, f64>) -> Self {
        let n = a.nrows();
        debug_assert_eq!(n, a.ncols());
        let (mut forward, mut inverse) = (vec![0usize; n], vec![0usize; n]);
        let mut scratch = MemBuffer::new(lu_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
            Default::default(),
        ));
        lu_in_place(
            a.as_mut(),
            &mut forward,
            &mut inverse,
            Par::Seq,
            MemStack::new(&mut scratch),
            Default::default(),
        );
        Self {
            factors: a.into_const(),
            forward,
            inverse,
        }
    }

    fn permutation(&self) -> PermRef<'_, usize> {
        PermRef::new_checked(&self.forward, &self.inverse, self.forward.len())
    }

    /// `out ← A⁻¹ b`.
    pub(crate) fn solve_into(&self, b: MatRef<'_, f64>, mut out: MatMut<'_, f64>) {
        permute_rows(out.as_mut(), b, self.permutation());
        solve_unit_lower_triangular_in_place(self.factors, out.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(self.factors, out, Par::Seq);
    }

    /// A⁻¹ b.
    pub(crate) fn solve(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = super::padded::zeros(b.nrows(), b.ncols());
        self.solve_into(b, out.as_mut());
        out
    }

    /// A⁻ᵀ b (Aᵀ = Uᵀ Lᵀ P).
    pub(crate) fn solve_transpose(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut z = b.to_padded();
        solve_lower_triangular_in_place(self.factors.transpose(), z.as_mut(), Par::Seq);
        solve_unit_upper_triangular_in_place(self.factors.transpose(), z.as_mut(), Par::Seq);
        let mut out = super::padded::zeros(b.nrows(), b.ncols());
        permute_rows(out.as_mut(), z.as_ref(), self.permutation().inverse());
        out
    }

    /// The reciprocal condition number in the 1-norm, given `anorm` = ‖A‖₁ of the matrix that
    /// was factored ([`super::reciprocal_condition`]).
    pub(crate) fn rcond(&self, anorm: f64) -> f64 {
        super::reciprocal_condition(
            self.forward.len(),
            anorm,
            |b| self.solve(b),
            |b| self.solve_transpose(b),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{mul, norm1, padded};
    use faer::linalg::solvers::{DenseSolveCore, Solve};

    fn test_matrix(n: usize) -> Mat<f64> {
        // Pivoting is needed: the leading entry is tiny.
        padded::from_fn(n, n, |i, j| {
            if (i, j) == (0, 0) {
                1e-12
            } else {
                ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
            }
        })
    }

    #[test]
    fn solves_agree_with_faer_s_partial_pivoting_bit_for_bit() {
        for n in [1, 2, 7, 40] {
            let a = test_matrix(n);
            let b = padded::from_fn(n, 3, |i, j| (i + 2 * j) as f64 - 1.5);
            let mut storage = a.clone();
            let lu = LuInPlace::factor(storage.as_mut());
            let reference = a.partial_piv_lu();
            assert_eq!(lu.solve(b.as_ref()), reference.solve(b.as_ref()), "n = {n}");
            let x = lu.solve_transpose(b.as_ref());
            // Aᵀ x = b to rounding.
            let residual = &mul(a.transpose(), x.as_ref()) - &b;
            assert!(
                norm1(residual.as_ref()) <= 1e-12 * norm1(b.as_ref()),
                "n = {n}"
            );
            // rcond exact for n ≤ 32 (from ‖A⁻¹‖₁ of faer's inverse), estimated (from below for
            // ‖A⁻¹‖₁, so from above for rcond) beyond.
            let exact = 1.0 / (norm1(a.as_ref()) * norm1(reference.inverse().as_ref()));
            let rcond = lu.rcond(norm1(a.as_ref()));
            assert!(
                rcond >= exact * (1.0 - 1e-12) && rcond <= 3.0 * exact,
                "n = {n}"
            );
        }
    }

    #[test]
    fn a_singular_matrix_has_zero_rcond() {
        let a = padded::from_fn(3, 3, |i, j| (i + j) as f64);
        let mut storage = a.clone();
        let lu = LuInPlace::factor(storage.as_mut());
        assert!(lu.rcond(norm1(a.as_ref())) < 1e-15);
    }
}
