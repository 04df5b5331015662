//! A plain column-major matrix for the element-wise inner loops of the Schur kernels.
//!
//! faer's `Mat` indexing goes through its generic view machinery; in the QR sweeps and block
//! swaps, which touch single entries millions of times, a `Vec<f64>` with `i + j·rows` indexing
//! is several times faster (measured: the 12×12 Hamiltonian Schur form of the truck seat went
//! from 15.6 µs to the figure in docs/performance.md). Only these kernels use it; everything at
//! the API stays `faer::Mat`.

use crate::linalg::padded;
use faer::{Mat, MatMut, MatRef};
use std::ops::{Index, IndexMut};

/// Column-major dense matrix.
#[derive(Clone, Debug)]
pub(crate) struct Dense {
    rows: usize,
    data: Vec<f64>,
}

impl Dense {
    pub fn from_mat(m: MatRef<'_, f64>) -> Self {
        let (rows, cols) = (m.nrows(), m.ncols());
        let mut data = Vec::with_capacity(rows * cols);
        match m.try_as_col_major() {
            // Contiguous columns (every owned `Mat`): copied as slices.
            Some(m) => (0..cols).for_each(|j| data.extend_from_slice(m.col(j).as_slice())),
            None => {
                for j in 0..cols {
                    for i in 0..rows {
                        data.push(m[(i, j)]);
                    }
                }
            }
        }
        Self { rows, data }
    }

    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            data: vec![0.0; rows * cols],
        }
    }

    pub fn identity(n: usize) -> Self {
        let mut data = vec![0.0; n * n];
        for i in 0..n {
            data[i + i * n] = 1.0;
        }
        Self { rows: n, data }
    }

    /// Multiplies every entry by `factor` (a no-op for 1).
    pub fn scale(&mut self, factor: f64) {
        if factor == 1.0 {
            return;
        }
        for v in self.data.iter_mut() {
            *v *= factor;
        }
    }

    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Column `j`.
    #[inline(always)]
    pub fn col(&self, j: usize) -> &[f64] {
        &self.data[j * self.rows..(j + 1) * self.rows]
    }

    /// Columns `first..first + N`, mutably and side by side (for the updates that combine a
    /// few adjacent columns, which then run on contiguous, bounds-check-free slices).
    #[inline(always)]
    pub fn cols_mut<const N: usize>(&mut self, first: usize) -> [&mut [f64]; N] {
        let rows = self.rows;
        let mut rest = &mut self.data[first * rows..(first + N) * rows];
        std::array::from_fn(|_| {
            let (col, tail) = std::mem::take(&mut rest).split_at_mut(rows);
            rest = tail;
            col
        })
    }

    /// Every column, mutably, from column `first` on.
    #[inline(always)]
    pub fn columns_from_mut(&mut self, first: usize) -> std::slice::ChunksExactMut<'_, f64> {
        let rows = self.rows.max(1);
        self.data[first * self.rows..].chunks_exact_mut(rows)
    }

    /// A faer view of the matrix (no copy).
    pub fn as_mat_ref(&self) -> MatRef<'_, f64> {
        let cols = self.data.len().checked_div(self.rows).unwrap_or(0);
        MatRef::from_column_major_slice(&self.data, self.rows, cols)
    }

    /// A mutable faer view of the matrix (no copy), e.g. as the output of a product.
    pub fn as_mat_mut(&mut self) -> MatMut<'_, f64> {
        let cols = self.data.len().checked_div(self.rows).unwrap_or(0);
        MatMut::from_column_major_slice_mut(&mut self.data, self.rows, cols)
    }

    /// The column-major entries.
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }

    pub fn to_mat(&self) -> Mat<f64> {
        let cols = self.data.len().checked_div(self.rows).unwrap_or(0);
        padded::from_fn(self.rows, cols, |i, j| self.data[i + j * self.rows])
    }

    pub fn write_to(&self, m: &mut Mat<f64>) {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                m[(i, j)] = self.data[i + j * self.rows];
            }
        }
    }
}

impl Index<(usize, usize)> for Dense {
    type Output = f64;
    #[inline(always)]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.data[i + j * self.rows]
    }
}

impl IndexMut<(usize, usize)> for Dense {
    #[inline(always)]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.data[i + j * self.rows]
    }
}

/// xᵀy.
#[inline]
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Σ f(xᵢ) in four interleaved partial sums: the compiler vectorises it, where one running sum
/// waits on the latency of every addition (a 50×50 1-norm: 3.5 µs). For estimates and norms,
/// whose last bits do not matter; not for the kernels whose rounding is analysed.
#[inline]
pub(crate) fn sum_by_lanes(x: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut lanes = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for chunk in &mut chunks {
        for (lane, &v) in lanes.iter_mut().zip(chunk) {
            *lane += f(v);
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|&v| f(v)).sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// x ← x + α y (the column update of the Schur and Sylvester kernels).
#[inline]
pub(crate) fn axpy(x: &mut [f64], alpha: f64, y: &[f64]) {
    for (a, b) in x.iter_mut().zip(y) {
        *a += alpha * b;
    }
}

/// √(a² + b²) without glibc's slow correctly-rounded `hypot`, scaling only when a² + b² could
/// overflow or underflow.
#[inline(always)]
pub(crate) fn hypot(a: f64, b: f64) -> f64 {
    let (x, y) = (a.abs(), b.abs());
    let big = x.max(y);
    if big > 1e150 || (big < 1e-150 && big > 0.0) {
        let (xs, ys) = (x / big, y / big);
        big * (xs * xs + ys * ys).sqrt()
    } else {
        (x * x + y * y).sqrt()
    }
}
