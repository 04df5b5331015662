//! Dense kernels for matrices whose order is a compile-time constant, held on the stack as
//! arrays of columns (`[[f64; N]; N]`, entry (i, j) at `a[j][i]`): the small-CARE fast path
//! (`riccati::small`) runs a dozen 12×12 inversions and a few 6×6 products per solve, where
//! faer's per-call dispatch and allocations, and loops whose length is known only at run time,
//! cost more than the arithmetic (measured on the truck seat: a 6×6 product took 2.1 k
//! instructions with a run-time order and 0.95 k with the order a constant; a faer call
//! allocates). Run-time sizes appear only where a dimension is not the order (the inputs of
//! B, the Kronecker system of [`lyapunov`]).
//!
//! Every routine reports breakdown as `None` rather than judging it: the fast path then leaves
//! the equation to the general solver, which has the diagnostics.

// Index loops over constant bounds are the point of these kernels: the compiler unrolls and
// vectorises them (iterator chains such as `flatten().zip()` measured slower here).
#![allow(clippy::needless_range_loop)]

use super::block_triangular::{symmetric_block, Equation};
use num_complex::Complex64;

/// An N×N matrix as N columns.
pub(crate) type Square<const N: usize> = [[f64; N]; N];

/// The N×N zero matrix.
#[inline(always)]
pub(crate) fn zeros<const N: usize>() -> Square<N> {
    [[0.0; N]; N]
}

/// The N×N identity.
#[inline(always)]
pub(crate) fn identity<const N: usize>() -> Square<N> {
    let mut a = zeros::<N>();
    for (j, col) in a.iter_mut().enumerate() {
        col[j] = 1.0;
    }
    a
}

/// a·b.
#[inline(always)]
pub(crate) fn mul<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    let mut out = zeros::<N>();
    for j in 0..N {
        for k in 0..N {
            let b_kj = b[j][k];
            for i in 0..N {
                out[j][i] += a[k][i] * b_kj;
            }
        }
    }
    out
}

/// aᵀ·b.
#[inline(always)]
pub(crate) fn tmul<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    let mut out = zeros::<N>();
    for j in 0..N {
        for i in 0..N {
            out[j][i] = dot(&a[i], &b[j]);
        }
    }
    out
}

/// a·bᵀ.
#[inline(always)]
pub(crate) fn mul_t<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    let mut out = zeros::<N>();
    for k in 0..N {
        for j in 0..N {
            let b_jk = b[k][j];
            for i in 0..N {
                out[j][i] += a[k][i] * b_jk;
            }
        }
    }
    out
}

/// a + b.
#[inline(always)]
pub(crate) fn plus<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    let mut out = *a;
    for (o, v) in out.iter_mut().zip(b) {
        for (o, v) in o.iter_mut().zip(v) {
            *o += v;
        }
    }
    out
}

/// a − b.
#[inline(always)]
pub(crate) fn minus<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    let mut out = *a;
    for (o, v) in out.iter_mut().zip(b) {
        for (o, v) in o.iter_mut().zip(v) {
            *o -= v;
        }
    }
    out
}

/// The N×N matrix whose entry (i, j) is `entry(i, j)` (columns `out[j]`), in plain loops:
/// `std::array::from_fn` and `map` were left out of line in the dispatched kernels
/// (`linalg::simd`), compiled for the baseline instruction set.
#[inline(always)]
pub(crate) fn from_entries<const N: usize>(entry: impl Fn(usize, usize) -> f64) -> Square<N> {
    let mut out = zeros::<N>();
    for (j, col) in out.iter_mut().enumerate() {
        for (i, v) in col.iter_mut().enumerate() {
            *v = entry(i, j);
        }
    }
    out
}

/// aᵀ.
#[inline(always)]
pub(crate) fn transpose<const N: usize>(a: &Square<N>) -> Square<N> {
    from_entries(|i, j| a[i][j])
}

/// (a + aᵀ)/2.
#[inline(always)]
pub(crate) fn symmetric_part<const N: usize>(a: &Square<N>) -> Square<N> {
    let mut out = *a;
    for j in 0..N {
        for i in 0..j {
            let mean = 0.5 * (a[j][i] + a[i][j]);
            out[j][i] = mean;
            out[i][j] = mean;
        }
    }
    out
}

/// xᵀy.
#[inline(always)]
pub(crate) fn dot<const N: usize>(x: &[f64; N], y: &[f64; N]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// The larger of `largest` and `v`, NaN if `v` is (`f64::max` would drop it, and a NaN iterate
/// would pass a convergence test as a small change): the step of a running maximum that
/// stays NaN once it has met one.
#[inline(always)]
pub(crate) fn keep_largest(largest: f64, v: f64) -> f64 {
    if v.is_nan() || v > largest {
        v
    } else {
        largest
    }
}

/// The largest of `sums` (0 for none), NaN if any is NaN ([`keep_largest`]).
#[inline(always)]
fn largest(sums: impl Iterator<Item = f64>) -> f64 {
    sums.fold(0.0, keep_largest)
}

/// ‖a‖₁ (largest column sum of |aᵢⱼ|); NaN if an entry is NaN.
#[inline(always)]
pub(crate) fn norm1<const N: usize>(a: &Square<N>) -> f64 {
    largest(a.iter().map(|col| col.iter().map(|v| v.abs()).sum::<f64>()))
}

/// ‖a‖_F.
#[inline(always)]
pub(crate) fn norm_fro<const N: usize>(a: &Square<N>) -> f64 {
    // Nested loops rather than `flatten()`, whose adapter is not always inlined into the
    // dispatched kernels (`linalg::simd`); the same order of summation.
    let mut squares = 0.0;
    for col in a {
        for v in col {
            squares += v * v;
        }
    }
    squares.sqrt()
}

/// Whether every entry is finite.
#[inline(always)]
pub(crate) fn is_finite<const N: usize>(a: &Square<N>) -> bool {
    // A loop, as in `norm_fro`: `all` is `try_fold`, which was left out of line in the
    // dispatched kernels.
    let mut finite = true;
    for col in a {
        for v in col {
            finite &= v.is_finite();
        }
    }
    finite
}

/// a⁻¹ and ln|det a| by Gauss–Jordan elimination (see [`invert_in_place`]), with the
/// singularity threshold N·ε·max|aᵢⱼ|.
#[inline(always)]
pub(crate) fn inverse_and_log_det<const N: usize>(a: &Square<N>) -> Option<(Square<N>, f64)> {
    let largest_entry = a
        .iter()
        .map(|col| col.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        .fold(0.0f64, f64::max);
    let mut w = *a;
    let log_det = invert_in_place(&mut w, largest_entry)?;
    Some((w, log_det))
}

/// Overwrites `w` with w⁻¹ by Gauss–Jordan elimination in the exchange form (N³
/// multiply-adds, against 4N³/3 for LU and solves with the identity) with partial pivoting,
/// and returns ln|det w|; `None` when a pivot is below N·ε·`scale` (numerically singular for a
/// matrix of that size: callers pass max|wᵢⱼ| or a norm they have at hand) or the result is
/// not finite.
#[inline(always)]
pub(crate) fn invert_in_place<const N: usize>(w: &mut Square<N>, scale: f64) -> Option<f64> {
    let log_det = invert_unchecked(w, scale)?;
    is_finite(w).then_some(log_det)
}

/// [`invert_in_place`] without its final test that the inverse is finite, for a caller whose
/// own tests of the result catch non-finite entries (the sign iteration's norms do).
#[inline(always)]
pub(crate) fn invert_unchecked<const N: usize>(w: &mut Square<N>, scale: f64) -> Option<f64> {
    let tiny = N as f64 * f64::EPSILON * scale;
    let mut pivots = [0usize; N];
    let mut log_det = LogAbsProduct::default();
    for k in 0..N {
        let p = pivot_row(k, N, tiny, |i| w[k][i])?;
        pivots[k] = p;
        if p != k {
            for j in 0..N {
                w[j].swap(k, p);
            }
        }
        let pivot = w[k][k];
        log_det.times(pivot);
        let inv = 1.0 / pivot;
        let f = w[k];
        for j in 0..N {
            // Column k itself is overwritten below; updating it too keeps the loop branch-free.
            let scaled = w[j][k] * inv;
            for i in 0..N {
                w[j][i] -= f[i] * scaled;
            }
            w[j][k] = scaled;
        }
        for i in 0..N {
            w[k][i] = -f[i] * inv;
        }
        w[k][k] = inv;
    }
    // The row interchanges of the elimination are column interchanges of the inverse.
    for k in (0..N).rev() {
        if pivots[k] != k {
            w.swap(k, pivots[k]);
        }
    }
    Some(log_det.ln())
}

/// Partial pivoting at step k of an elimination of order `order`: the first row i ≥ k with
/// the largest |`entry(i)`| (the entries of column k), `None` when that is not above `tiny`
/// (numerically singular) or is NaN.
#[inline(always)]
fn pivot_row(k: usize, order: usize, tiny: f64, entry: impl Fn(usize) -> f64) -> Option<usize> {
    let (mut p, mut best) = (k, entry(k).abs());
    for i in k + 1..order {
        let v = entry(i).abs();
        if v > best {
            (p, best) = (i, v);
        }
    }
    (best > tiny).then_some(p)
}

/// ln|∏ xᵢ| accumulated as a sum of binary exponents and a product of mantissas in [1, 2),
/// with one logarithm at the end instead of one per factor (the inversion's pivots).
#[derive(Default)]
struct LogAbsProduct {
    exponent: i64,
    mantissa: f64,
    factors: u32,
}

impl LogAbsProduct {
    fn times(&mut self, x: f64) {
        let bits = x.abs().to_bits();
        let biased = (bits >> 52) as i64;
        if biased == 0 {
            // Subnormal: no implicit bit to split off.
            self.exponent += x.abs().log2().floor() as i64;
            self.multiply(x.abs() / 2f64.powf(x.abs().log2().floor()));
            return;
        }
        self.exponent += biased - 1023;
        self.multiply(f64::from_bits(
            (bits & ((1u64 << 52) - 1)) | (1023u64 << 52),
        ));
    }

    fn multiply(&mut self, mantissa: f64) {
        self.mantissa = if self.factors == 0 {
            mantissa
        } else {
            self.mantissa * mantissa
        };
        self.factors += 1;
        // Keep the product of mantissas (each < 2) far from overflow.
        if self.factors % 512 == 0 {
            let m = self.mantissa.log2().floor();
            self.exponent += m as i64;
            self.mantissa /= 2f64.powf(m);
        }
    }

    fn ln(&self) -> f64 {
        let mantissa = if self.factors == 0 {
            1.0
        } else {
            self.mantissa
        };
        (self.exponent as f64 + mantissa.log2()) * std::f64::consts::LN_2
    }
}

/// Householder QR of the R×N matrix `m` in place (LAPACK `dgeqr2`: the triangle above the
/// diagonal, the reflectors' vectors below it), each reflector applied to the columns of `also`
/// as well; returns the triangle's diagonal.
#[inline(always)]
fn householder_qr<const R: usize, const N: usize, const C: usize>(
    m: &mut [[f64; R]; N],
    also: &mut [[f64; R]; C],
) -> [f64; N] {
    let mut diagonal = [0.0; N];
    for j in 0..N {
        let (head, tail) = m.split_at_mut(j + 1);
        let col = &mut head[j];
        let (beta, tau) = super::schur::householder(col[j], &mut col[j + 1..]);
        diagonal[j] = beta;
        if tau == 0.0 {
            continue;
        }
        col[j] = 1.0;
        let v = &*col;
        for other in tail.iter_mut().chain(also.iter_mut()) {
            let s = tau * (j..R).map(|i| v[i] * other[i]).sum::<f64>();
            for i in j..R {
                other[i] -= s * v[i];
            }
        }
    }
    diagonal
}

/// The least-squares solution X (N×N) of M X = C for M, C with R rows (R ≥ N), given as N
/// columns each, by Householder QR; `None` when M's triangular factor has a diagonal entry
/// below R·ε·‖M‖_F (rank deficient at working precision).
#[inline(always)]
pub(crate) fn least_squares<const R: usize, const N: usize>(
    m: &[[f64; R]; N],
    c: &[[f64; R]; N],
) -> Option<Square<N>> {
    let (mut m, mut c) = (*m, *c);
    let tiny = R as f64 * f64::EPSILON * m.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let diagonal = householder_qr(&mut m, &mut c);
    if !diagonal.iter().all(|d| d.abs() > tiny) {
        return None;
    }
    // Back-substitution with the triangle (diagonal kept apart; above it in m).
    let mut x = zeros::<N>();
    for (x_col, c_col) in x.iter_mut().zip(&c) {
        for i in (0..N).rev() {
            let mut s = c_col[i];
            for k in i + 1..N {
                s -= m[k][i] * x_col[k];
            }
            x_col[i] = s / diagonal[i];
        }
    }
    is_finite(&x).then_some(x)
}

/// ‖T‖₁·‖T⁻¹‖₁ for the triangular factor T of the QR factorisation of [I; Z] (Z symmetric,
/// N×N): the 1-norm condition number of U₁ = T⁻¹, the upper block of the orthonormal basis
/// [I; Z]T⁻¹ of the subspace the graph of Z spans. T is the Cholesky factor of I + Z², formed
/// here by Householder QR of the 2N×N matrix, which does not square the condition.
///
/// The QR keeps to the identity's structure: before reflector j, rows j..N−1 of the upper
/// block are still the identity's (each earlier reflector touched only its own row there), so
/// reflector j's vector is 1 in row j, zero in rows j+1..N−1 and the reduced column j of Z
/// below, and it adds −s to row j of each later column. The zeros are left out of its norm and
/// of its products — terms that are exactly 0, so the same sums (and factor) as the full
/// 2N-row QR, with N-row columns instead (test against it).
#[inline(always)]
pub(crate) fn graph_basis_condition<const N: usize>(z: &Square<N>) -> f64 {
    // Column k of the lower block, and above the diagonal T's rows j < k.
    let mut lower = *z;
    let mut t = zeros::<N>();
    for j in 0..N {
        let (done, rest) = lower.split_at_mut(j + 1);
        let v = &mut done[j];
        // α = 1: row j of column j is the identity's until its own reflector.
        let (beta, tau) = super::schur::householder(1.0, v);
        t[j][j] = beta;
        if tau == 0.0 {
            continue;
        }
        for (k, other) in rest.iter_mut().enumerate() {
            // Σᵢ vᵢ·otherᵢ over the column: 1·0 in row j (row j of a later column is still
            // the identity's 0), zeros for rows j+1..N−1, then the lower block.
            let mut dot = 0.0;
            for (x, y) in v.iter().zip(other.iter()) {
                dot += x * y;
            }
            let s = tau * dot;
            t[j + 1 + k][j] = 0.0 - s;
            for (x, y) in other.iter_mut().zip(v.iter()) {
                *x -= s * y;
            }
        }
    }
    triangle_condition(&t)
}

/// ‖T‖₁·‖T⁻¹‖₁ of an upper triangular T, T⁻¹ by back-substitution column by column.
#[inline(always)]
fn triangle_condition<const N: usize>(t: &Square<N>) -> f64 {
    let mut t_inv = zeros::<N>();
    for j in 0..N {
        for i in (0..=j).rev() {
            let mut s = if i == j { 1.0 } else { 0.0 };
            for k in i + 1..=j {
                s -= t[k][i] * t_inv[j][k];
            }
            t_inv[j][i] = s / t[i][i];
        }
    }
    norm1(t) * norm1(&t_inv)
}

/// The symmetric solution X of AᵀX + XA + C = 0 (C symmetric) from its K = N(N+1)/2
/// independent entries: the Kronecker form of the equation restricted to symmetric X, solved
/// by LU with partial pivoting (`block_triangular::symmetric_block` on all of 0..N). For the
/// orders of the fast path (N ≤ 8: K ≤ 36) this costs less than a Schur form of A, and
/// backward stability for the linear system is all a Newton correction needs (its caller
/// iterates to convergence with accurate residuals). `None` when the system is numerically
/// singular (A and −A share an eigenvalue).
#[inline(always)]
pub(crate) fn lyapunov<const N: usize, const K: usize>(
    a: &Square<N>,
    c: &Square<N>,
) -> Option<Square<N>> {
    whole::<N, K>(Equation::Continuous, a, c)
}

/// The symmetric solution X of AᵀXA − X + C = 0 (C symmetric) from its K = N(N+1)/2
/// independent entries, as [`lyapunov`] does for the continuous equation (the Stein equation
/// of a Hewer step). `None` when the system is numerically singular (eigenvalues λᵢλⱼ = 1).
#[inline(always)]
pub(crate) fn stein<const N: usize, const K: usize>(
    a: &Square<N>,
    c: &Square<N>,
) -> Option<Square<N>> {
    whole::<N, K>(Equation::Discrete, a, c)
}

/// [`lyapunov`] or [`stein`]: the Kronecker system on every index; `None` when it is
/// numerically singular or the solution not finite.
#[inline(always)]
fn whole<const N: usize, const K: usize>(
    equation: Equation,
    a: &Square<N>,
    c: &Square<N>,
) -> Option<Square<N>> {
    debug_assert_eq!(K, N * (N + 1) / 2);
    let every: [usize; N] = std::array::from_fn(|i| i);
    let mut x = zeros::<N>();
    symmetric_block::<N, K>(equation, a, c, &every, &mut x)?;
    is_finite(&x).then_some(x)
}

/// The index of the independent entry (i, j) = (j, i) of a symmetric matrix in the unknowns of
/// [`lyapunov`]: j(j+1)/2 + i for i ≤ j.
#[inline(always)]
pub(crate) fn unknown(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    j * (j + 1) / 2 + i
}

/// M⁻¹b for the leading `order`×`order` block of a row-major M (capacity C ≥ `order`) by
/// Gaussian elimination with partial pivoting, b carried along, then back substitution; `None`
/// when a pivot is below `order`·ε·‖M‖∞. Every row update runs over the whole row of the
/// block, a loop of constant length where `order` is the constant C, which the compiler then
/// vectorises: the pivot row's eliminated entries are exact zeros (x − f·0 = x), so this is
/// the arithmetic of the updates of the trailing part alone, with no branches on the sparsity
/// of M (a Kronecker matrix starts with 2N of its K entries per row nonzero, and fills in).
#[inline(always)]
pub(crate) fn solve_by_elimination<const C: usize>(
    m: &mut [[f64; C]; C],
    b: &mut [f64; C],
    order: usize,
) -> Option<()> {
    debug_assert!(order <= C);
    let mut scale = 0.0f64;
    for row in &m[..order] {
        let mut sum = 0.0;
        for v in &row[..order] {
            sum += v.abs();
        }
        scale = scale.max(sum);
    }
    let tiny = order as f64 * f64::EPSILON * scale;
    for k in 0..order {
        let p = pivot_row(k, order, tiny, |i| m[i][k])?;
        m.swap(k, p);
        b.swap(k, p);
        let (done, rest) = m.split_at_mut(k + 1);
        let pivot_row = &done[k][..order];
        let (pivot, b_k) = (pivot_row[k], b[k]);
        for (row, b_i) in rest[..order - k - 1].iter_mut().zip(&mut b[k + 1..order]) {
            let f = row[k] / pivot;
            for (x, &y) in row[..order].iter_mut().zip(pivot_row) {
                *x -= f * y;
            }
            row[k] = 0.0;
            *b_i -= f * b_k;
        }
    }
    for k in (0..order).rev() {
        let mut s = 0.0;
        for j in k + 1..order {
            s += m[k][j] * b[j];
        }
        b[k] = (b[k] - s) / m[k][k];
    }
    Some(())
}

/// Sweeps of the QR iteration per eigenvalue at most (EISPACK's 30).
const MAX_QR_SWEEPS: usize = 30;

/// The eigenvalues of `a`: Householder reduction to Hessenberg form, then the Francis
/// double-shift QR iteration without Schur vectors (EISPACK `hqr`, Martin, Peters & Wilkinson,
/// Numer. Math. 14 (1970), with its exceptional shifts and its test for two consecutive small
/// subdiagonal entries), 2×2 blocks split by `dlanv2`. Complex pairs come as (re + i|im|,
/// re − i|im|). `None` when an eigenvalue has not converged in [`MAX_QR_SWEEPS`] sweeps.
#[inline(always)]
pub(crate) fn eigenvalues<const N: usize>(a: &Square<N>) -> Option<[Complex64; N]> {
    let mut h = hessenberg(a);
    let mut out = [Complex64::new(0.0, 0.0); N];
    let norm = norm1(&h).max(f64::MIN_POSITIVE);
    let eps = f64::EPSILON;
    let mut shift_total = 0.0;
    let mut hi = N;
    while hi > 0 {
        let nn = hi - 1;
        let mut sweeps = 0;
        loop {
            // The lowest l with a negligible subdiagonal entry h[l][l−1] (or l = 0).
            let mut l = nn;
            while l > 0 {
                let s = h[l - 1][l - 1].abs() + h[l][l].abs();
                let s = if s == 0.0 { norm } else { s };
                if h[l - 1][l].abs() <= eps * s {
                    h[l - 1][l] = 0.0;
                    break;
                }
                l -= 1;
            }
            let x = h[nn][nn];
            if l == nn {
                out[nn] = Complex64::new(x + shift_total, 0.0);
                hi -= 1;
                break;
            }
            if l + 1 == nn {
                let (p, q, r, s, _, _) =
                    super::schur::lanv2(h[nn - 1][nn - 1], h[nn][nn - 1], h[nn - 1][nn], x);
                if r == 0.0 {
                    out[nn - 1] = Complex64::new(p + shift_total, 0.0);
                    out[nn] = Complex64::new(s + shift_total, 0.0);
                } else {
                    let im = q.abs().sqrt() * r.abs().sqrt();
                    out[nn - 1] = Complex64::new(p + shift_total, im);
                    out[nn] = Complex64::new(s + shift_total, -im);
                }
                hi -= 2;
                break;
            }
            if sweeps == MAX_QR_SWEEPS {
                return None;
            }
            let (mut x, mut y, mut w) = (x, h[nn - 1][nn - 1], h[nn - 1][nn] * h[nn][nn - 1]);
            if sweeps == 10 || sweeps == 20 {
                // Exceptional shift.
                shift_total += x;
                for i in 0..=nn {
                    h[i][i] -= x;
                }
                let s = h[nn - 1][nn].abs() + h[nn - 2][nn - 1].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            sweeps += 1;
            francis_sweep(&mut h, l, nn, (x, y, w));
        }
    }
    out.iter()
        .all(|l| l.re.is_finite() && l.im.is_finite())
        .then_some(out)
}

/// One Francis double-shift sweep on the active block l..=nn of the Hessenberg `h`, with the
/// shifts given by (x, y, w) = (h\[nn\]\[nn\], h\[nn−1\]\[nn−1\], h\[nn\]\[nn−1\]·h\[nn−1\]\[nn\]) or the
/// exceptional values (EISPACK `hqr`'s loop, entries indexed `h[column][row]`).
#[inline(always)]
fn francis_sweep<const N: usize>(
    h: &mut Square<N>,
    l: usize,
    nn: usize,
    (x, y, w): (f64, f64, f64),
) {
    let eps = f64::EPSILON;
    // The first column of the double-shift polynomial, from row m (two small consecutive
    // subdiagonal entries let the sweep start below l).
    let mut m = nn - 2;
    let (mut p, mut q, mut r);
    loop {
        let z = h[m][m];
        let (rr, ss) = (x - z, y - z);
        p = (rr * ss - w) / h[m][m + 1] + h[m + 1][m];
        q = h[m + 1][m + 1] - z - rr - ss;
        r = h[m + 1][m + 2];
        let s = p.abs() + q.abs() + r.abs();
        p /= s;
        q /= s;
        r /= s;
        if m == l {
            break;
        }
        let u = h[m - 1][m].abs() * (q.abs() + r.abs());
        let v = p.abs() * (h[m - 1][m - 1].abs() + z.abs() + h[m + 1][m + 1].abs());
        if u <= eps * v {
            break;
        }
        m -= 1;
    }
    for i in m + 2..=nn {
        h[i - 2][i] = 0.0;
        if i != m + 2 {
            h[i - 3][i] = 0.0;
        }
    }
    for k in m..nn {
        let last = k + 1 == nn;
        let mut scale = 0.0;
        if k != m {
            p = h[k - 1][k];
            q = h[k - 1][k + 1];
            r = if last { 0.0 } else { h[k - 1][k + 2] };
            scale = p.abs() + q.abs() + r.abs();
            if scale == 0.0 {
                continue;
            }
            p /= scale;
            q /= scale;
            r /= scale;
        }
        let s = (p * p + q * q + r * r).sqrt().copysign(p);
        if s == 0.0 {
            continue;
        }
        if k == m {
            if l != m {
                h[k - 1][k] = -h[k - 1][k];
            }
        } else {
            h[k - 1][k] = -s * scale;
        }
        p += s;
        let (xr, yr, zr) = (p / s, q / s, r / s);
        q /= p;
        r /= p;
        // Rows k, k+1, k+2 from the left.
        for col in h.iter_mut().take(nn + 1).skip(k) {
            let mut t = col[k] + q * col[k + 1];
            if !last {
                t += r * col[k + 2];
                col[k + 2] -= t * zr;
            }
            col[k + 1] -= t * yr;
            col[k] -= t * xr;
        }
        // Columns k, k+1, k+2 from the right.
        let rows = nn.min(k + 3);
        for i in l..=rows {
            let mut t = xr * h[k][i] + yr * h[k + 1][i];
            if !last {
                t += zr * h[k + 2][i];
                h[k + 2][i] -= t * r;
            }
            h[k + 1][i] -= t * q;
            h[k][i] -= t;
        }
    }
}

/// QᵀAQ in upper Hessenberg form by Householder reflectors (Q not kept).
#[inline(always)]
fn hessenberg<const N: usize>(a: &Square<N>) -> Square<N> {
    let mut h = *a;
    for k in 0..N.saturating_sub(2) {
        let mut v = [0.0; N];
        v[k + 1..].copy_from_slice(&h[k][k + 1..]);
        let (beta, tau) = super::schur::householder(v[k + 1], &mut v[k + 2..]);
        if tau == 0.0 {
            continue;
        }
        v[k + 1] = 1.0;
        // From the left on columns k.. (column k becomes [.., β, 0, ..]).
        h[k][k + 1] = beta;
        for x in h[k][k + 2..].iter_mut() {
            *x = 0.0;
        }
        for col in h.iter_mut().skip(k + 1) {
            let s = tau * (k + 1..N).map(|i| v[i] * col[i]).sum::<f64>();
            for i in k + 1..N {
                col[i] -= s * v[i];
            }
        }
        // From the right on every row.
        let mut hv = [0.0; N];
        for (j, col) in h.iter().enumerate().skip(k + 1) {
            for (acc, &x) in hv.iter_mut().zip(col) {
                *acc += x * v[j];
            }
        }
        for j in k + 1..N {
            let f = tau * v[j];
            for (x, &y) in h[j].iter_mut().zip(&hv) {
                *x -= f * y;
            }
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::padded;
    use faer::Mat;

    fn square<const N: usize>(f: impl Fn(usize, usize) -> f64) -> Square<N> {
        std::array::from_fn(|j| std::array::from_fn(|i| f(i, j)))
    }

    fn to_mat<const N: usize>(a: &Square<N>) -> Mat<f64> {
        padded::from_fn(N, N, |i, j| a[j][i])
    }

    /// A deterministic pseudo-random entry in (−1, 1).
    fn noise(i: usize, j: usize, seed: usize) -> f64 {
        // splitmix64 of the position.
        let mut z = ((seed * 64 + j) * 64 + i) as u64;
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn products_and_norms_match_faer() {
        const N: usize = 5;
        let a = square::<N>(|i, j| noise(i, j, 1));
        let b = square::<N>(|i, j| noise(i, j, 2));
        let (am, bm) = (to_mat(&a), to_mat(&b));
        assert!((dot(&a[1], &b[2]) - (am.col(1).transpose() * bm.col(2))).abs() < 1e-15);
        assert!((to_mat(&mul(&a, &b)) - &am * &bm).norm_max() < 1e-15);
        assert!((to_mat(&tmul(&a, &b)) - am.transpose() * &bm).norm_max() < 1e-15);
        assert!((to_mat(&mul_t(&a, &b)) - &am * bm.transpose()).norm_max() < 1e-15);
        assert_eq!(
            to_mat(&symmetric_part(&a)),
            (&am + am.transpose()) * faer::Scale(0.5)
        );
        assert!((norm1(&a) - crate::linalg::norm1(am.as_ref())).abs() < 1e-15);
        assert!((norm_fro(&a) - am.norm_l2()).abs() < 1e-14);
        let nan = square::<N>(|i, j| if i == 2 && j == 3 { f64::NAN } else { 0.0 });
        assert!(norm1(&nan).is_nan() && !is_finite(&nan));
    }

    #[test]
    fn gauss_jordan_inverts_with_pivoting_and_refuses_a_singular_matrix() {
        const N: usize = 6;
        // A zero diagonal forces row interchanges at every step.
        let a = square::<N>(|i, j| if i == j { 0.0 } else { 1.0 + noise(i, j, 3) });
        let (inv, log_det) = inverse_and_log_det(&a).unwrap();
        let eye = padded::identity(N, N);
        assert!((to_mat(&a) * to_mat(&inv) - &eye).norm_max() < 1e-13);
        let det = to_mat(&a).determinant();
        assert!((log_det - det.abs().ln()).abs() < 1e-13);
        let singular = square::<N>(|i, j| (i + j) as f64);
        assert!(inverse_and_log_det(&singular).is_none());
    }

    #[test]
    fn least_squares_solves_a_consistent_overdetermined_system() {
        const R: usize = 8;
        const N: usize = 4;
        let m: [[f64; R]; N] = std::array::from_fn(|j| std::array::from_fn(|i| noise(i, j, 4)));
        let x_true = square::<N>(|i, j| noise(i, j, 5));
        let c: [[f64; R]; N] = std::array::from_fn(|j| {
            std::array::from_fn(|i| (0..N).map(|k| m[k][i] * x_true[j][k]).sum())
        });
        let x = least_squares(&m, &c).unwrap();
        assert!((to_mat(&x) - to_mat(&x_true)).norm_max() < 1e-13);
        let rank_one: [[f64; R]; N] = std::array::from_fn(|_| m[0]);
        assert!(least_squares(&rank_one, &c).is_none());
    }

    /// The QR of the whole 2N×N matrix [I; Z] (the structured one's reference).
    // ‖T‖₁·‖T⁻¹‖₁ for the triangular factor T of the QR factorisation of [I; Z] (Z symmetric,
    /// N×N; H = 2N): the 1-norm condition number of U₁ = T⁻¹, the upper block of the orthonormal
    /// basis [I; Z]T⁻¹ of the subspace the graph of Z spans. T is the Cholesky factor of I + Z²,
    /// formed here by Householder QR of the 2N×N matrix, which does not square the condition.
    fn full_qr_graph_basis_condition<const N: usize, const H: usize>(z: &Square<N>) -> f64 {
        let eye = identity::<N>();
        let mut graph: [[f64; H]; N] = std::array::from_fn(|j| {
            std::array::from_fn(|i| if i < N { eye[j][i] } else { z[j][i - N] })
        });
        let diagonal = householder_qr(&mut graph, &mut [[0.0; H]; 0]);
        let t: Square<N> = std::array::from_fn(|j| {
            std::array::from_fn(|i| match i.cmp(&j) {
                std::cmp::Ordering::Less => graph[j][i],
                std::cmp::Ordering::Equal => diagonal[j],
                std::cmp::Ordering::Greater => 0.0,
            })
        });
        triangle_condition(&t)
    }

    #[test]
    fn the_structured_graph_qr_is_the_full_one() {
        for seed in 0..40 {
            let scale = 10f64.powi(seed % 9 - 4);
            let z = symmetric_part(&square::<6>(|i, j| scale * noise(i, j, seed as usize)));
            let full = full_qr_graph_basis_condition::<6, 12>(&z);
            assert_eq!(
                graph_basis_condition(&z).to_bits(),
                full.to_bits(),
                "seed {seed}"
            );
        }
        let zero = zeros::<3>();
        assert_eq!(
            graph_basis_condition(&zero),
            full_qr_graph_basis_condition::<3, 6>(&zero)
        );
    }

    #[test]
    fn graph_basis_condition_is_that_of_the_cholesky_factor_of_i_plus_z_squared() {
        // Z = diag(0, 3): I + Z² = diag(1, 10), T = diag(1, √10), κ₁ = √10.
        let z = square::<2>(|i, j| if i == 1 && j == 1 { 3.0 } else { 0.0 });
        assert!((graph_basis_condition(&z) - 10f64.sqrt()).abs() < 1e-14);
        // A full Z against faer: T from the Cholesky factor of I + Z², κ₁ = ‖T‖₁‖T⁻¹‖₁.
        const N: usize = 4;
        let z = symmetric_part(&square::<N>(|i, j| 3.0 * noise(i, j, 6)));
        let zm = to_mat(&z);
        let gram = padded::identity(N, N) + &zm * &zm;
        let l = gram.llt(faer::Side::Lower).unwrap().L().to_owned();
        let t = l.transpose().to_owned();
        let t_inv = {
            use faer::linalg::solvers::DenseSolveCore;
            t.partial_piv_lu().inverse()
        };
        let expected = crate::linalg::norm1(t.as_ref()) * crate::linalg::norm1(t_inv.as_ref());
        assert!((graph_basis_condition(&z) - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn kronecker_lyapunov_solves_the_equation_and_refuses_a_singular_one() {
        const N: usize = 5;
        // A zero diagonal and a large off-diagonal coupling force row interchanges.
        let a = square::<N>(|i, j| match (i, j) {
            (i, j) if i == j => -0.01,
            (0, 4) => 30.0,
            (4, 0) => -30.0,
            _ => noise(i, j, 7),
        });
        assert!({
            // The interchanges actually happen (the test would not see a wrong permutation).
            let mut m = [[0.0; 15]; 15];
            for j in 0..N {
                for i in 0..=j {
                    for k in 0..N {
                        m[unknown(i, j)][unknown(k, j)] += a[i][k];
                        m[unknown(i, j)][unknown(i, k)] += a[j][k];
                    }
                }
            }
            // The first pivot is not on the diagonal.
            (1..15).any(|i| m[i][0].abs() > m[0][0].abs())
        });
        let c = symmetric_part(&square::<N>(|i, j| noise(i, j, 8)));
        let x = lyapunov::<N, 15>(&a, &c).unwrap();
        let (am, xm, cm) = (to_mat(&a), to_mat(&x), to_mat(&c));
        let res = am.transpose() * &xm + &xm * &am + &cm;
        let scale = 2.0 * am.norm_max() * xm.norm_max() + cm.norm_max();
        assert!(
            res.norm_max() < 1e-14 * scale,
            "{:e} of {scale:e}",
            res.norm_max()
        );
        // A with eigenvalues 1 and −1: AᵀX + XA is singular.
        let sing = square::<2>(|i, j| [[1.0, 0.0], [0.0, -1.0]][i][j]);
        assert!(
            lyapunov::<2, 3>(&sing, &symmetric_part(&square::<2>(|i, j| noise(i, j, 9)))).is_none()
        );
    }

    #[test]
    fn kronecker_stein_solves_the_equation() {
        const N: usize = 4;
        let a = square::<N>(|i, j| 0.4 * noise(i, j, 12));
        let c = symmetric_part(&square::<N>(|i, j| noise(i, j, 13)));
        let x = stein::<N, 10>(&a, &c).unwrap();
        let (am, xm, cm) = (to_mat(&a), to_mat(&x), to_mat(&c));
        let res = am.transpose() * &xm * &am - &xm + &cm;
        assert!(res.norm_max() < 1e-14 * (xm.norm_max() + cm.norm_max()));
        // Eigenvalues 2 and 1/2 of A: λᵢλⱼ = 1 makes the operator singular.
        let sing = square::<2>(|i, j| [[2.0, 0.0], [0.0, 0.5]][i][j]);
        assert!(stein::<2, 3>(&sing, &identity::<2>()).is_none());
    }

    #[test]
    fn eigenvalues_match_the_schur_form_of_random_and_structured_matrices() {
        fn check<const N: usize>(a: &Square<N>) {
            let mut mine: Vec<Complex64> = eigenvalues(a).unwrap().to_vec();
            let mut reference = crate::linalg::schur::eigenvalues(to_mat(a).as_ref()).unwrap();
            let key = |l: &Complex64| (l.re, l.im);
            mine.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
            reference.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
            let scale = norm1(a);
            for (x, y) in mine.iter().zip(&reference) {
                assert!((x - y).norm() < 1e-12 * scale, "{x} vs {y}");
            }
        }
        for seed in 0..20 {
            check(&square::<6>(|i, j| noise(i, j, seed)));
            check(&square::<8>(|i, j| noise(i, j, seed + 100)));
            check(&square::<3>(|i, j| noise(i, j, seed + 200)));
        }
        // Companion matrix of (s + 1)(s + 2)(s² + 1): a pure imaginary pair.
        check(&square::<4>(|i, j| match (i, j) {
            (0, _) => [-3.0, -3.0, -3.0, -2.0][j],
            (i, j) if i == j + 1 => 1.0,
            _ => 0.0,
        }));
        // A rotation generator (the exceptional-shift case of a 2×2 block with zero diagonal).
        check(&square::<2>(|i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]));
        check(&square::<1>(|_, _| -3.5));
        check(&identity::<5>());
    }
}
