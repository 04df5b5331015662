//! Back-substitution kernels for Sylvester and Stein equations with quasi-upper-triangular
//! coefficients (the inner step of Bartels–Stewart, as LAPACK `dtrsyl`, and of its discrete
//! analogue, Barraud 1977). Each diagonal block pair is a Kronecker system of order ≤ 4 solved by
//! Gaussian elimination with complete pivoting. Callers check beforehand that the equation is not
//! singular (from the eigenvalues), so the kernels only guard against exact zero pivots.

// Block kernels index several arrays with the same offsets.
#![allow(clippy::needless_range_loop)]

use super::dense::{axpy, Dense};
use super::schur::diagonal_blocks;
use crate::linalg::padded::{self, ToPadded};
use faer::{Mat, MatRef};

/// Solves the dense system `m · y = rhs` of order `dim ≤ N` in place (solution in `rhs`) by
/// Gaussian elimination with complete pivoting; pivots below `smin` are raised to `smin`
/// (LAPACK `dlasy2`'s device: a perturbation within the backward error the caller accepts).
/// N = 4 for the Sylvester blocks and block swaps, 8 for the generalized swaps of `real_qz`.
pub(crate) fn solve_small<const N: usize>(
    m: &mut [[f64; N]; N],
    rhs: &mut [f64; N],
    dim: usize,
    smin: f64,
) {
    let mut perm = [0usize; N];
    for (k, slot) in perm.iter_mut().enumerate() {
        *slot = k;
    }
    for p in 0..dim {
        let (mut bi, mut bj, mut best) = (p, p, -1.0);
        for (i, row) in m.iter().enumerate().take(dim).skip(p) {
            for (j, v) in row.iter().enumerate().take(dim).skip(p) {
                if v.abs() > best {
                    best = v.abs();
                    bi = i;
                    bj = j;
                }
            }
        }
        m.swap(p, bi);
        rhs.swap(p, bi);
        if bj != p {
            for row in m.iter_mut() {
                row.swap(p, bj);
            }
            perm.swap(p, bj);
        }
        if m[p][p].abs() < smin {
            m[p][p] = if m[p][p] < 0.0 { -smin } else { smin };
        }
        for i in p + 1..dim {
            let f = m[i][p] / m[p][p];
            if f != 0.0 {
                for j in p..dim {
                    m[i][j] -= f * m[p][j];
                }
                rhs[i] -= f * rhs[p];
            }
        }
    }
    let mut y = [0.0f64; N];
    for p in (0..dim).rev() {
        let mut s = rhs[p];
        for j in p + 1..dim {
            s -= m[p][j] * y[j];
        }
        y[p] = s / m[p][p];
    }
    for p in 0..dim {
        rhs[perm[p]] = y[p];
    }
}

/// Which equation a block solve is for.
#[derive(Clone, Copy)]
enum Kind {
    /// S Y + Y R = C
    Sylvester,
    /// S Y R − Y = C
    Stein,
}

/// Solves the p×q block equation `s_kk Y + Y r_ll = rhs` (Sylvester) or `s_kk Y r_ll − Y = rhs`
/// (Stein) with p, q ≤ 2; `rhs` is overwritten by Y.
fn solve_block(
    kind: Kind,
    s: &[[f64; 2]; 2],
    r: &[[f64; 2]; 2],
    p: usize,
    q: usize,
    rhs: &mut [[f64; 2]; 2],
    smin: f64,
) {
    if p == 1 && q == 1 {
        // The scalar case of the elimination below, without assembling it (most blocks of a
        // real spectrum): the same pivot, the same guard, the same quotient.
        let pivot = match kind {
            Kind::Sylvester => s[0][0] + r[0][0],
            Kind::Stein => s[0][0] * r[0][0] - 1.0,
        };
        let pivot = if pivot.abs() < smin {
            if pivot < 0.0 {
                -smin
            } else {
                smin
            }
        } else {
            pivot
        };
        rhs[0][0] /= pivot;
        return;
    }
    let dim = p * q;
    let mut m = [[0.0f64; 4]; 4];
    let mut b = [0.0f64; 4];
    // Unknown Y[i][j] ↦ index i + p·j.
    for j in 0..q {
        for i in 0..p {
            let row = i + p * j;
            b[row] = rhs[i][j];
            for jj in 0..q {
                for ii in 0..p {
                    let col = ii + p * jj;
                    m[row][col] += match kind {
                        Kind::Sylvester => {
                            (if jj == j { s[i][ii] } else { 0.0 })
                                + if ii == i { r[jj][j] } else { 0.0 }
                        }
                        Kind::Stein => {
                            s[i][ii] * r[jj][j] - if ii == i && jj == j { 1.0 } else { 0.0 }
                        }
                    };
                }
            }
        }
    }
    solve_small(&mut m, &mut b, dim, smin);
    for j in 0..q {
        for i in 0..p {
            rhs[i][j] = b[i + p * j];
        }
    }
}

fn block_of(t: MatRef<'_, f64>, (k, size): (usize, usize)) -> [[f64; 2]; 2] {
    let mut out = [[0.0; 2]; 2];
    for (i, row) in out.iter_mut().enumerate().take(size) {
        for (j, v) in row.iter_mut().enumerate().take(size) {
            *v = t[(k + i, k + j)];
        }
    }
    out
}

fn smin_for(s: MatRef<'_, f64>, r: MatRef<'_, f64>) -> f64 {
    // Relative to the data (no floor at 1: tiny but well-scaled problems must not be perturbed).
    let scale = super::norm_max(s).max(super::norm_max(r));
    (f64::EPSILON * f64::EPSILON * scale).max(f64::MIN_POSITIVE)
}

/// Column-major copy of `a`.
fn columns(a: MatRef<'_, f64>) -> Vec<f64> {
    Dense::from_mat(a).into_data()
}

/// The p×q right-hand side of block row (k0, p) from the column block `current` (q columns of
/// height m, column-major).
fn block_rhs(current: &[f64], m: usize, (k0, p): (usize, usize), q: usize) -> [[f64; 2]; 2] {
    let mut rhs = [[0.0f64; 2]; 2];
    for jj in 0..q {
        for ii in 0..p {
            rhs[ii][jj] = current[jj * m + k0 + ii];
        }
    }
    rhs
}

/// Order from which the kernels below work in square tiles ([`TILE`]) whose couplings are matrix
/// products (LAPACK `dtrsyl3`'s scheme), rather than in 1–2-column strips updated by axpys:
/// the O(mn(m + n)) updates become level-3 work.
const TILED_FROM: usize = 128;
/// Tile order of the tiled kernels (a tile never splits a 2×2 diagonal block).
const TILE: usize = 64;

/// Consecutive index ranges of at most [`TILE`] (one more to keep a 2×2 block whole) covering
/// the diagonal blocks of an upper quasi-triangular T.
fn tiles(t: MatRef<'_, f64>) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (k, size) in diagonal_blocks(t.nrows(), |k| t[(k + 1, k)]) {
        if k + size - start >= TILE {
            out.push(start..k + size);
            start = k + size;
        }
    }
    if start < t.nrows() {
        out.push(start..t.nrows());
    }
    out
}

/// Solves S Y + Y R = C with S (m×m) and R (n×n) upper quasi-triangular.
///
/// From [`TILED_FROM`] on, by tiles: for each column tile L (left to right) C[:, L] −=
/// Y\[:, <L\]·R\[<L, L\], then for each row tile K (bottom up) the tile equation
/// S_KK Y_KL + Y_KL R_LL = C_KL by the strip kernel below and C\[<K, L\] −= S\[<K, K\]·Y_KL.
pub(crate) fn quasi_triangular_sylvester(
    s: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Mat<f64> {
    tiled(Kind::Sylvester, s, r, c)
}

/// Solves S Y R − Y = C with S (m×m) and R (n×n) upper quasi-triangular; tiled from
/// [`TILED_FROM`] on as [`quasi_triangular_sylvester`], the couplings being
/// C\[:, L\] −= S·(Y\[:, <L\]·R\[<L, L\]) and C\[<K, L\] −= S\[<K, K\]·(Y_KL·R_LL).
pub(crate) fn quasi_triangular_stein(
    s: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Mat<f64> {
    tiled(Kind::Stein, s, r, c)
}

/// The tiled driver of both kernels (see [`quasi_triangular_sylvester`]).
fn tiled(kind: Kind, s: MatRef<'_, f64>, r: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, Par};
    let strip = |s: MatRef<'_, f64>, r: MatRef<'_, f64>, c: MatRef<'_, f64>| match kind {
        Kind::Sylvester => sylvester_strips(s, r, c),
        Kind::Stein => stein_strips(s, r, c),
    };
    let (m, n) = (s.nrows(), r.nrows());
    if m.max(n) < TILED_FROM {
        return strip(s, r, c);
    }
    let mut y = c.to_padded();
    let (row_tiles, col_tiles) = (tiles(s), tiles(r));
    for cols in &col_tiles {
        let width = cols.len();
        if cols.start > 0 {
            let (done, mut rest) = y.as_mut().split_at_col_mut(cols.start);
            let current = rest.as_mut().subcols_mut(0, width);
            let coupling = r.submatrix(0, cols.start, cols.start, width);
            match kind {
                Kind::Sylvester => {
                    matmul(current, Accum::Add, done.as_ref(), coupling, -1.0, Par::Seq)
                }
                Kind::Stein => {
                    let u = super::mul(done.as_ref(), coupling);
                    matmul(current, Accum::Add, s, u.as_ref(), -1.0, Par::Seq);
                }
            }
        }
        let r_ll = r.submatrix(cols.start, cols.start, width, width);
        for rows in row_tiles.iter().rev() {
            let height = rows.len();
            let s_kk = s.submatrix(rows.start, rows.start, height, height);
            let y_kl = strip(
                s_kk,
                r_ll,
                y.as_ref().submatrix(rows.start, cols.start, height, width),
            );
            y.as_mut()
                .submatrix_mut(rows.start, cols.start, height, width)
                .copy_from(y_kl.as_ref());
            if rows.start > 0 {
                let above = y.as_mut().submatrix_mut(0, cols.start, rows.start, width);
                let s_above = s.submatrix(0, rows.start, rows.start, height);
                match kind {
                    Kind::Sylvester => {
                        matmul(above, Accum::Add, s_above, y_kl.as_ref(), -1.0, Par::Seq)
                    }
                    Kind::Stein => {
                        let yr = super::mul(y_kl.as_ref(), r_ll);
                        matmul(above, Accum::Add, s_above, yr.as_ref(), -1.0, Par::Seq);
                    }
                }
            }
        }
    }
    y
}

/// [`quasi_triangular_sylvester`] in strips of one or two columns (as LAPACK `dtrsyl`): the
/// finished columns' term −Y R is subtracted first, then the block rows are solved bottom-up,
/// each solved block updating the rows above it. Every update is an axpy on contiguous columns
/// of Y and S.
fn sylvester_strips(s: MatRef<'_, f64>, r: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let (m, n) = (s.nrows(), r.nrows());
    let sb = diagonal_blocks(m, |k| s[(k + 1, k)]);
    let rb = diagonal_blocks(n, |k| r[(k + 1, k)]);
    let smin = smin_for(s, r);
    let s_cols = columns(s);
    // Holds C, then (column block by block) the right-hand sides, then Y.
    let mut y = columns(c);
    for &(l0, q) in &rb {
        let (done, current) = y.split_at_mut(l0 * m);
        for jj in 0..q {
            let col = &mut current[jj * m..(jj + 1) * m];
            for t in 0..l0 {
                let rt = r[(t, l0 + jj)];
                if rt != 0.0 {
                    axpy(col, -rt, &done[t * m..(t + 1) * m]);
                }
            }
        }
        for &(k0, p) in sb.iter().rev() {
            let mut rhs = block_rhs(current, m, (k0, p), q);
            solve_block(
                Kind::Sylvester,
                &block_of(s, (k0, p)),
                &block_of(r, (l0, q)),
                p,
                q,
                &mut rhs,
                smin,
            );
            for jj in 0..q {
                let col = &mut current[jj * m..(jj + 1) * m];
                for ii in 0..p {
                    col[k0 + ii] = rhs[ii][jj];
                    let s_col = &s_cols[(k0 + ii) * m..(k0 + ii) * m + k0];
                    axpy(&mut col[..k0], -rhs[ii][jj], s_col);
                }
            }
        }
    }
    padded::from_fn(m, n, |i, j| y[i + j * m])
}

/// [`quasi_triangular_stein`] in strips of one or two columns. Column block l: with U = Y\[:, <l\]R\[<l, l\] from the finished columns, block row k satisfies
/// S_kk Y_kl R_ll − Y_kl = C_kl − (S U)_k − Σ_{t>k} S_kt Y_tl R_ll; S U is subtracted first, then
/// the block rows are solved bottom-up, each subtracting S[:k, k]·(Y_kl R_ll) from the rows above.
fn stein_strips(s: MatRef<'_, f64>, r: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let (m, n) = (s.nrows(), r.nrows());
    let sb = diagonal_blocks(m, |k| s[(k + 1, k)]);
    let rb = diagonal_blocks(n, |k| r[(k + 1, k)]);
    let smin = smin_for(s, r);
    let s_cols = columns(s);
    let mut y = columns(c);
    let mut u = vec![0.0f64; m];
    for &(l0, q) in &rb {
        let (done, current) = y.split_at_mut(l0 * m);
        for jj in 0..q {
            u.fill(0.0);
            for t in 0..l0 {
                let rt = r[(t, l0 + jj)];
                if rt != 0.0 {
                    axpy(&mut u, rt, &done[t * m..(t + 1) * m]);
                }
            }
            // S is upper quasi-triangular: column t has rows 0..=t+1.
            let col = &mut current[jj * m..(jj + 1) * m];
            for (t, &ut) in u.iter().enumerate() {
                if ut != 0.0 {
                    let top = (t + 2).min(m);
                    axpy(&mut col[..top], -ut, &s_cols[t * m..t * m + top]);
                }
            }
        }
        for &(k0, p) in sb.iter().rev() {
            let mut rhs = block_rhs(current, m, (k0, p), q);
            let r_ll = block_of(r, (l0, q));
            solve_block(
                Kind::Stein,
                &block_of(s, (k0, p)),
                &r_ll,
                p,
                q,
                &mut rhs,
                smin,
            );
            for jj in 0..q {
                let col = &mut current[jj * m..(jj + 1) * m];
                for ii in 0..p {
                    col[k0 + ii] = rhs[ii][jj];
                    // (Y_kl R_ll)[ii][jj], which the rows above see through S.
                    let yr: f64 = (0..q).map(|t| rhs[ii][t] * r_ll[t][jj]).sum();
                    let s_col = &s_cols[(k0 + ii) * m..(k0 + ii) * m + k0];
                    axpy(&mut col[..k0], -yr, s_col);
                }
            }
        }
    }
    padded::from_fn(m, n, |i, j| y[i + j * m])
}

/// Solves the pencil Lyapunov equation in generalized Schur form: S Y Tᵀ + T Y Sᵀ = C
/// (`discrete` false) or S Y Sᵀ − T Y Tᵀ = C (true), S upper quasi-triangular, T upper
/// triangular (a real QZ pair), C n×n.
///
/// Both are Σₚ cₚ Lₚ Y Rₚᵀ = C with two terms whose factors share S's block structure, solved
/// as in Penzl, "Numerical solution of generalized Lyapunov equations", Adv. Comput. Math. 8
/// (1998) (SLICOT `sg03ad` without its symmetric storage): column blocks J from the last, the
/// finished columns entering as C\[:, J\] − Σₚ cₚ Lₚ (Y\[:, >J\] Rₚ\[J, >J\]ᵀ); then row blocks I
/// from the last, each a Kronecker system of order ≤ 4 (complete pivoting, as the other
/// kernels), whose solution updates the rows above it.
pub(crate) fn quasi_triangular_pencil_lyapunov(
    s: MatRef<'_, f64>,
    t: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
) -> Mat<f64> {
    let n = s.nrows();
    let blocks = diagonal_blocks(n, |k| s[(k + 1, k)]);
    let terms: [(MatRef<'_, f64>, MatRef<'_, f64>, f64); 2] = if discrete {
        [(s, s, 1.0), (t, t, -1.0)]
    } else {
        [(s, t, 1.0), (t, s, 1.0)]
    };
    // The coefficients are products of an entry of S or T with one of T or S (resp. S, S and
    // T, T): their scale is that of the products, not of the larger factor (a pencil with
    // ‖S‖ ~ 10⁻¹⁰⁰ and ‖T‖ ~ 1 had every pivot raised to ε²).
    let (s_max, t_max) = (super::norm_max(s), super::norm_max(t));
    let product_scale = if discrete {
        s_max.max(t_max).powi(2)
    } else {
        s_max * t_max
    };
    let smin = (f64::EPSILON * f64::EPSILON * product_scale).max(f64::MIN_POSITIVE);
    let mut y = padded::zeros(n, n);
    for &(j0, q) in blocks.iter().rev() {
        let done = j0 + q;
        let mut rhs = c.subcols(j0, q).to_padded();
        if done < n {
            for &(l, r, sign) in &terms {
                let w = super::mul(
                    y.as_ref().subcols(done, n - done),
                    r.submatrix(j0, done, q, n - done).transpose(),
                );
                super::mul_add(&mut rhs, l, w.as_ref(), -sign);
            }
        }
        for &(i0, p) in blocks.iter().rev() {
            let mut m = [[0.0f64; 4]; 4];
            let mut b = [0.0f64; 4];
            // Unknown Y[i0 + ii][j0 + jj] ↦ index ii + p·jj; (L Y Rᵀ)ᵢⱼ = Σ L[i][i'] Y[i'][j'] R[j][j'].
            for jj in 0..q {
                for ii in 0..p {
                    let row = ii + p * jj;
                    b[row] = rhs[(i0 + ii, jj)];
                    for jj2 in 0..q {
                        for ii2 in 0..p {
                            m[row][ii2 + p * jj2] = terms
                                .iter()
                                .map(|&(l, r, sign)| {
                                    sign * l[(i0 + ii, i0 + ii2)] * r[(j0 + jj, j0 + jj2)]
                                })
                                .sum();
                        }
                    }
                }
            }
            solve_small(&mut m, &mut b, p * q, smin);
            for jj in 0..q {
                for ii in 0..p {
                    y[(i0 + ii, j0 + jj)] = b[ii + p * jj];
                }
            }
            // The rows above see Y_IJ through Σₚ cₚ Lₚ[<I, I] (Y_IJ Rₚ[J, J]ᵀ).
            for &(l, r, sign) in &terms {
                for jj in 0..q {
                    for ii in 0..p {
                        let yr: f64 = (0..q)
                            .map(|k| y[(i0 + ii, j0 + k)] * r[(j0 + jj, j0 + k)])
                            .sum();
                        if yr != 0.0 {
                            for row in 0..i0 {
                                rhs[(row, jj)] -= sign * l[(row, i0 + ii)] * yr;
                            }
                        }
                    }
                }
            }
        }
    }
    y
}

/// `out ← c·A J`: A's columns in reverse order (J the exchange matrix), times c.
pub(crate) fn reverse_columns_into(a: MatRef<'_, f64>, c: f64, mut out: faer::MatMut<'_, f64>) {
    let n = a.ncols();
    for j in 0..n {
        for i in 0..a.nrows() {
            out[(i, j)] = c * a[(i, n - 1 - j)];
        }
    }
}

/// J Tᵀ J: the transpose of an upper quasi-triangular T, flipped back to upper quasi-triangular.
pub(crate) fn flipped_transpose(t: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = padded::zeros(t.nrows(), t.nrows());
    flipped_transpose_into(t, out.as_mut());
    out
}

/// `out ← J Tᵀ J` ([`flipped_transpose`] into an existing matrix).
pub(crate) fn flipped_transpose_into(t: MatRef<'_, f64>, mut out: faer::MatMut<'_, f64>) {
    let n = t.nrows();
    for j in 0..n {
        for i in 0..n {
            out[(i, j)] = t[(n - 1 - j, n - 1 - i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::mul;

    fn upper_quasi(n: usize, seed: usize) -> Mat<f64> {
        let mut t = padded::from_fn(n, n, |i, j| {
            if j >= i {
                ((i * 3 + j * 5 + seed) % 7) as f64 - 3.0
            } else {
                0.0
            }
        });
        if n >= 3 {
            t[(1, 0)] = -2.0;
            t[(0, 0)] = t[(1, 1)];
        }
        t
    }

    #[test]
    fn sylvester_kernel_solves_its_equation() {
        let s = upper_quasi(5, 1);
        let mut r = upper_quasi(4, 2);
        for i in 0..4 {
            r[(i, i)] += 10.0;
        }
        let c = padded::from_fn(5, 4, |i, j| (i + 2 * j) as f64 - 3.0);
        let y = quasi_triangular_sylvester(s.as_ref(), r.as_ref(), c.as_ref());
        let res = &(mul(s.as_ref(), y.as_ref()) + mul(y.as_ref(), r.as_ref())) - &c;
        assert!(res.norm_l2() < 1e-12 * c.norm_l2());
    }

    /// An upper quasi-triangular matrix of order n with 2×2 blocks at every third position.
    fn with_blocks(n: usize, seed: usize, diag_shift: f64, scale: f64) -> Mat<f64> {
        let mut t = padded::from_fn(n, n, |i, j| {
            if j >= i {
                scale * (((i * 7 + j * 11 + seed) % 13) as f64 - 6.0) / 6.0
            } else {
                0.0
            }
        });
        for i in 0..n {
            t[(i, i)] += diag_shift;
        }
        let mut k = 0;
        while k + 1 < n {
            t[(k + 1, k)] = -0.5 * scale;
            t[(k + 1, k + 1)] = t[(k, k)];
            t[(k, k + 1)] = t[(k, k + 1)].abs() + 0.1;
            k += 3;
        }
        t
    }

    #[test]
    fn kernels_solve_larger_systems_with_many_blocks() {
        // From 128 on the kernels are tiled (tiles of 64 that keep 2×2 blocks whole). These
        // triangular matrices are far from normal (‖Y‖ ~ 10¹¹ at 140×129), so the test is the
        // backward error ‖Res‖/(‖S‖‖Y‖ + ‖Y‖‖R‖ + ‖C‖), for the tiles and the strips alike.
        let backward = |res: Mat<f64>, terms: f64| res.norm_l2() / terms;
        for (m, n) in [
            (1, 1),
            (2, 5),
            (17, 9),
            (30, 31),
            (130, 7),
            (9, 150),
            (140, 129),
        ] {
            let c = padded::from_fn(m, n, |i, j| ((i * 5 + j * 3) % 11) as f64 - 5.0);
            let s = with_blocks(m, 1, 2.0, 1.0);
            let r = with_blocks(n, 4, 1.5, 1.0);
            let (ns, nr, nc) = (s.norm_l2(), r.norm_l2(), c.norm_l2());
            let mut solutions = vec![quasi_triangular_sylvester(
                s.as_ref(),
                r.as_ref(),
                c.as_ref(),
            )];
            if m.max(n) >= TILED_FROM {
                solutions.push(sylvester_strips(s.as_ref(), r.as_ref(), c.as_ref()));
            }
            for y in solutions {
                let res = &(mul(s.as_ref(), y.as_ref()) + mul(y.as_ref(), r.as_ref())) - &c;
                let err = backward(res, (ns + nr) * y.norm_l2() + nc);
                assert!(err < 1e-15, "sylvester {m}×{n}: {err:e}");
            }
            let s = with_blocks(m, 2, 0.1, 0.05);
            let r = with_blocks(n, 5, 0.1, 0.05);
            let (ns, nr) = (s.norm_l2(), r.norm_l2());
            let mut solutions = vec![quasi_triangular_stein(s.as_ref(), r.as_ref(), c.as_ref())];
            if m.max(n) >= TILED_FROM {
                solutions.push(stein_strips(s.as_ref(), r.as_ref(), c.as_ref()));
            }
            for y in solutions {
                let res = &(mul(mul(s.as_ref(), y.as_ref()).as_ref(), r.as_ref()) - &y) - &c;
                let err = backward(res, (ns * nr + 1.0) * y.norm_l2() + nc);
                assert!(err < 1e-15, "stein {m}×{n}: {err:e}");
            }
        }
    }

    #[test]
    fn stein_kernel_solves_its_equation() {
        let s = padded::from_fn(5, 5, |i, j| upper_quasi(5, 1)[(i, j)] * 0.1);
        let r = padded::from_fn(4, 4, |i, j| upper_quasi(4, 3)[(i, j)] * 0.1);
        let c = padded::from_fn(5, 4, |i, j| (i + 2 * j) as f64 - 3.0);
        let y = quasi_triangular_stein(s.as_ref(), r.as_ref(), c.as_ref());
        let res = &(mul(mul(s.as_ref(), y.as_ref()).as_ref(), r.as_ref()) - &y) - &c;
        assert!(res.norm_l2() < 1e-12 * c.norm_l2());
    }
}
