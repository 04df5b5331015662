//! Matrices whose padding rows are zero.
//!
//! faer rounds a matrix's column stride up to a multiple of 8 rows (64-byte columns) and leaves
//! the rows beyond `nrows` uninitialised. Its matrix-product micro-kernels load whole 8-row
//! vectors of the left operand, padding included, and discard the extra lanes — so the speed
//! of a product depends on what the allocator left in that memory: freed heap chunks hold
//! pointers, which read as subnormal doubles, and every multiplication by one costs a microcode
//! assist. Measured on this machine (`docs/performance.md`): a 20×20 product took 0.35 µs on
//! fresh memory and 11.5 µs after the heap had been churned, `dlyap` at n = 20 19 µs against
//! 200 µs. Results are bitwise the same either way; only time changes. Every matrix of
//! the crate is therefore built here, with the padding rows written as zeros (a matrix of
//! `stride` rows filled, then truncated to `nrows`: safe code, the same stride faer chooses).

use faer::Mat;

/// The rows faer allocates per column for `nrows` entries of `T`: 64-byte columns.
pub(crate) fn padded_rows<T>(nrows: usize) -> usize {
    let per_line = (64 / std::mem::size_of::<T>()).max(1);
    nrows.div_ceil(per_line) * per_line
}

/// `Mat::from_fn` with zero padding rows (`T::default()` is zero for f64 and Complex64).
pub(crate) fn from_fn<T: Default>(
    nrows: usize,
    ncols: usize,
    mut f: impl FnMut(usize, usize) -> T,
) -> Mat<T> {
    let mut m = Mat::from_fn(padded_rows::<T>(nrows), ncols, |i, j| {
        if i < nrows {
            f(i, j)
        } else {
            T::default()
        }
    });
    m.truncate(nrows, ncols);
    m
}

/// `Mat::zeros` with zero padding rows.
pub(crate) fn zeros<T: Default>(nrows: usize, ncols: usize) -> Mat<T> {
    from_fn(nrows, ncols, |_, _| T::default())
}

/// `Mat::identity` with zero padding rows.
pub(crate) fn identity(nrows: usize, ncols: usize) -> Mat<f64> {
    from_fn(nrows, ncols, |i, j| if i == j { 1.0 } else { 0.0 })
}

/// Whether `a` may have rows between its columns (padding, or the rest of a larger matrix):
/// false only for contiguous columns stored one after the other, where a clean copy would
/// change nothing.
pub(crate) fn has_gaps(a: faer::MatRef<'_, f64>) -> bool {
    !(a.row_stride() == 1 && a.col_stride() == a.nrows() as isize)
}

/// A copy with zero padding rows, for the `to_owned` of faer's views (which leaves them
/// uninitialised).
pub(crate) trait ToPadded {
    fn to_padded(&self) -> Mat<f64>;
}

impl ToPadded for faer::MatRef<'_, f64> {
    fn to_padded(&self) -> Mat<f64> {
        from_fn(self.nrows(), self.ncols(), |i, j| self[(i, j)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_matrices_have_faer_s_stride_and_their_entries() {
        for n in [1, 6, 8, 20, 57] {
            let m = from_fn(n, 3, |i, j| (i * 3 + j) as f64);
            let complex = from_fn(n, 3, |i, j| num_complex::Complex64::new(i as f64, j as f64));
            assert_eq!(
                complex.col_stride(),
                Mat::<num_complex::Complex64>::zeros(n, 3).col_stride()
            );
            let plain = Mat::<f64>::zeros(n, 3);
            assert_eq!((m.nrows(), m.ncols()), (n, 3));
            assert_eq!(m.col_stride(), plain.col_stride());
            assert!((0..n).all(|i| (0..3).all(|j| m[(i, j)] == (i * 3 + j) as f64)));
        }
        assert_eq!(identity(3, 3), Mat::<f64>::identity(3, 3));
        assert_eq!(zeros::<f64>(0, 4).ncols(), 4);
    }
}
