//! The n×n matrices of one computation, carved from a single allocation.
//!
//! Why: from n ≈ 128 an n×n matrix is a block glibc serves by `mmap`, or returns to the kernel
//! when it is freed at the top of the heap, so a computation that allocates its intermediates
//! one by one takes them as fresh pages on every call: `expm` had ~620 / ~2 600 page faults
//! per call at n = 200 / 400 (`docs/performance.md`). One block of the total size is a single
//! request, which glibc's adaptive thresholds then keep on the heap from call to call; it is
//! zeroed once, so the padding rows faer's kernels read (`linalg::padded`) are zero, and they
//! stay so: products, LU factorisations, triangular solves and row permutations write only a
//! matrix's own rows.

use faer::{MatMut, MatRef};

/// Storage for a fixed number of n×n matrices with faer's padded column stride.
pub(crate) struct Workspace {
    data: Vec<f64>,
    n: usize,
    stride: usize,
    count: usize,
}

impl Workspace {
    /// Room for `count` zero n×n matrices.
    pub(crate) fn new(n: usize, count: usize) -> Self {
        let stride = super::padded::padded_rows::<f64>(n);
        Self {
            data: vec![0.0; stride * n * count],
            n,
            stride,
            count,
        }
    }

    /// The `K` matrices (`K` must be the count the workspace was made for).
    pub(crate) fn split<const K: usize>(&mut self) -> [Slot<'_>; K] {
        assert_eq!(K, self.count, "workspace made for {} matrices", self.count);
        let (n, stride) = (self.n, self.stride);
        let len = (stride * n).max(1);
        let mut chunks = self.data.chunks_exact_mut(len);
        std::array::from_fn(|_| Slot {
            data: chunks.next().unwrap_or_default(),
            n,
            stride,
        })
    }
}

/// One n×n matrix of a [`Workspace`]: column j is `data[j·stride .. j·stride + n]`.
pub(crate) struct Slot<'w> {
    data: &'w mut [f64],
    n: usize,
    stride: usize,
}

impl Slot<'_> {
    pub(crate) fn as_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice_with_stride(self.data, self.n, self.n, self.stride)
    }

    pub(crate) fn as_mut(&mut self) -> MatMut<'_, f64> {
        MatMut::from_column_major_slice_with_stride_mut(self.data, self.n, self.n, self.stride)
    }

    /// `self ← a · b`.
    pub(crate) fn set_product(&mut self, a: MatRef<'_, f64>, b: MatRef<'_, f64>) {
        faer::linalg::matmul::matmul(
            self.as_mut(),
            faer::Accum::Replace,
            a,
            b,
            1.0,
            faer::Par::Seq,
        );
    }

    /// `self ← self + a · b`.
    pub(crate) fn add_product(&mut self, a: MatRef<'_, f64>, b: MatRef<'_, f64>) {
        faer::linalg::matmul::matmul(self.as_mut(), faer::Accum::Add, a, b, 1.0, faer::Par::Seq);
    }

    /// `self ← Σ cₖMₖ` (as [`super::combination`]).
    pub(crate) fn set_combination(&mut self, terms: &[(f64, MatRef<'_, f64>)]) {
        let mut out = self.as_mut();
        for j in 0..out.ncols() {
            for i in 0..out.nrows() {
                out[(i, j)] = super::combination_entry(terms, i, j);
            }
        }
    }

    pub(crate) fn col(&self, j: usize) -> &[f64] {
        &self.data[j * self.stride..j * self.stride + self.n]
    }

    pub(crate) fn col_mut(&mut self, j: usize) -> &mut [f64] {
        &mut self.data[j * self.stride..j * self.stride + self.n]
    }

    /// Whether the padding rows are still zero (the invariant of the module's comment).
    pub(crate) fn padding_is_zero(&self) -> bool {
        (0..self.n).all(|j| {
            self.data[j * self.stride + self.n..(j + 1) * self.stride]
                .iter()
                .all(|&x| x == 0.0)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_disjoint_zero_matrices_with_faer_s_stride() {
        for n in [0, 1, 5, 8, 13] {
            let mut workspace = Workspace::new(n, 3);
            let [mut a, b, c] = workspace.split::<3>();
            let expected_stride = faer::Mat::<f64>::zeros(n, n).col_stride();
            if n > 0 {
                assert_eq!(a.as_ref().col_stride(), expected_stride, "n = {n}");
            }
            a.as_mut().fill(1.0);
            for slot in [&b, &c] {
                assert!(slot
                    .as_ref()
                    .col_iter()
                    .all(|col| col.iter().all(|&x| x == 0.0)));
            }
            assert!(a.padding_is_zero() && b.padding_is_zero() && c.padding_is_zero());
        }
    }
}
