//! Reordering of a real Schur form: move the eigenvalues a predicate selects to the leading block.
//!
//! Direct swapping of adjacent 1×1/2×2 diagonal blocks by orthogonal similarities (Bai & Demmel,
//! "On swapping diagonal blocks in real Schur form", Linear Algebra Appl. 186 (1993) 73–95), as
//! LAPACK `dlaexc` / `dtrexc` / `dtrsen`. A swap that involves a 2×2 block solves the small
//! Sylvester equation T₁₁X − XT₂₂ = T₁₂, builds a Householder QR of [−X; I], and is accepted only
//! when the would-be-zero block of the swapped matrix is below 10·ε·‖D‖_max (LAPACK's test);
//! otherwise [`Error::SwapRejected`] is returned. Swapped 2×2 blocks are re-standardised.

// Block kernels index several arrays with the same offsets.
#![allow(clippy::needless_range_loop)]

use super::dense::Dense;
use super::schur::{
    block_eigenvalue_of, diagonal_blocks, householder, rotate_cols, rotate_rows, standardize_block,
};
use super::sylvester::solve_small;
use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;

/// Block structure of a quasi-triangular T: (first row, size) for each diagonal block.
fn blocks(t: &Dense) -> Vec<(usize, usize)> {
    diagonal_blocks(t.nrows(), |k| t[(k + 1, k)])
}
fn block_value(t: &Dense, (k, size): (usize, usize)) -> Complex64 {
    if size == 1 {
        Complex64::new(t[(k, k)], 0.0)
    } else {
        let (a, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        let (re, im) = block_eigenvalue_of(a, b, c, d);
        Complex64::new(re, im)
    }
}

/// Reorders the Schur form (T, Z) so that every eigenvalue with `select(λ)` true comes first.
/// Returns the number of selected eigenvalues (the dimension of the leading invariant subspace).
/// For a complex pair the predicate sees the member with positive imaginary part.
pub(crate) fn reorder_schur<F: Fn(Complex64) -> bool>(
    t: &mut Mat<f64>,
    z: &mut Mat<f64>,
    select: F,
) -> Result<usize> {
    let mut td = Dense::from_mat(t.as_ref());
    let mut zd = Dense::from_mat(z.as_ref());
    let result = reorder_dense(&mut td, &mut zd, select);
    td.write_to(t);
    zd.write_to(z);
    result
}

fn reorder_dense<F: Fn(Complex64) -> bool>(
    t: &mut Dense,
    z: &mut Dense,
    select: F,
) -> Result<usize> {
    loop {
        let bl = blocks(t);
        let Some(first_unselected) = bl.iter().position(|&b| !select(block_value(t, b))) else {
            return Ok(t.nrows());
        };
        let Some(offset) = bl[first_unselected..]
            .iter()
            .position(|&b| select(block_value(t, b)))
        else {
            return Ok(bl[first_unselected].0);
        };
        // Bubble the selected block up to the first unselected position, one swap at a time.
        let q = first_unselected + offset;
        let (upper, lower) = (bl[q - 1], bl[q]);
        swap_blocks(t, z, upper.0, upper.1, lower.1)?;
    }
}

/// Swaps the adjacent diagonal blocks of sizes n1 (at row j1) and n2 (LAPACK `dlaexc`).
pub(crate) fn swap_blocks(
    t: &mut Dense,
    z: &mut Dense,
    j1: usize,
    n1: usize,
    n2: usize,
) -> Result<()> {
    let n = t.nrows();
    let j2 = j1 + 1;
    if n1 == 1 && n2 == 1 {
        let (t11, t22) = (t[(j1, j1)], t[(j2, j2)]);
        let (cs, sn) = givens(t[(j1, j2)], t22 - t11);
        rotate_rows(t, j1, j2, j1 + 2..n, cs, sn);
        rotate_cols(t, j1, j2, 0..j1, cs, sn);
        t[(j1, j1)] = t22;
        t[(j2, j2)] = t11;
        rotate_cols(z, j1, j2, 0..n, cs, sn);
        return Ok(());
    }
    let nd = n1 + n2;
    let mut d = [[0.0f64; 4]; 4];
    let mut dnorm = 0.0f64;
    for i in 0..nd {
        for j in 0..nd {
            d[i][j] = t[(j1 + i, j1 + j)];
            dnorm = dnorm.max(d[i][j].abs());
        }
    }
    let eps = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE / eps;
    let thresh = (10.0 * eps * dnorm).max(smlnum);
    let x = small_sylvester(&d, n1, n2);
    let reject = |residual: f64| Error::SwapRejected {
        position: j1,
        residual,
        threshold: thresh,
    };
    match (n1, n2) {
        (1, 2) => {
            // Reflector mapping [1, x11, x12] (α = x12 last) onto the third unit vector.
            let mut tail = [1.0, x[0][0]];
            let (_, tau) = householder(x[0][1], &mut tail);
            let u = [tail[0], tail[1], 1.0];
            let t11 = t[(j1, j1)];
            apply_left_small(&mut d, &u, tau, 0, 0..3);
            apply_right_small(&mut d, &u, tau, 0, 0..3);
            let res = d[2][0].abs().max(d[2][1].abs()).max((d[2][2] - t11).abs());
            if res > thresh {
                return Err(reject(res));
            }
            apply_left(t, &u, tau, j1, j1..n);
            apply_right(t, &u, tau, j1, 0..j2 + 1);
            t[(j1 + 2, j1)] = 0.0;
            t[(j1 + 2, j1 + 1)] = 0.0;
            t[(j1 + 2, j1 + 2)] = t11;
            apply_right(z, &u, tau, j1, 0..n);
        }
        (2, 1) => {
            let mut tail = [-x[1][0], 1.0];
            let (_, tau) = householder(-x[0][0], &mut tail);
            let u = [1.0, tail[0], tail[1]];
            let t33 = t[(j1 + 2, j1 + 2)];
            apply_left_small(&mut d, &u, tau, 0, 0..3);
            apply_right_small(&mut d, &u, tau, 0, 0..3);
            let res = d[1][0].abs().max(d[2][0].abs()).max((d[0][0] - t33).abs());
            if res > thresh {
                return Err(reject(res));
            }
            apply_right(t, &u, tau, j1, 0..j1 + 3);
            apply_left(t, &u, tau, j1, j1 + 1..n);
            t[(j1, j1)] = t33;
            t[(j1 + 1, j1)] = 0.0;
            t[(j1 + 2, j1)] = 0.0;
            apply_right(z, &u, tau, j1, 0..n);
        }
        _ => {
            let mut tail1 = [-x[1][0], 1.0];
            let (_, tau1) = householder(-x[0][0], &mut tail1);
            let u1 = [1.0, tail1[0], tail1[1]];
            let temp = -tau1 * (x[0][1] + u1[1] * x[1][1]);
            let mut tail2 = [-temp * u1[2], 1.0];
            let (_, tau2) = householder(-temp * u1[1] - x[1][1], &mut tail2);
            let u2 = [1.0, tail2[0], tail2[1]];
            apply_left_small(&mut d, &u1, tau1, 0, 0..4);
            apply_right_small(&mut d, &u1, tau1, 0, 0..4);
            apply_left_small(&mut d, &u2, tau2, 1, 0..4);
            apply_right_small(&mut d, &u2, tau2, 1, 0..4);
            let res = d[2][0]
                .abs()
                .max(d[2][1].abs())
                .max(d[3][0].abs())
                .max(d[3][1].abs());
            if res > thresh {
                return Err(reject(res));
            }
            apply_left(t, &u1, tau1, j1, j1..n);
            apply_right(t, &u1, tau1, j1, 0..j1 + 4);
            apply_left(t, &u2, tau2, j1 + 1, j1..n);
            apply_right(t, &u2, tau2, j1 + 1, 0..j1 + 4);
            for (r, c) in [(2, 0), (2, 1), (3, 0), (3, 1)] {
                t[(j1 + r, j1 + c)] = 0.0;
            }
            apply_right(z, &u1, tau1, j1, 0..n);
            apply_right(z, &u2, tau2, j1 + 1, 0..n);
        }
    }
    // Re-standardise the swapped blocks (LAPACK: dlanv2 on each 2×2 block).
    if n2 == 2 {
        standardize_block(t, Some(z), j1);
    }
    if n1 == 2 {
        standardize_block(t, Some(z), j1 + n2);
    }
    Ok(())
}

/// Plane rotation (c, s) with [c s; −s c][f; g] = [r; 0] (LAPACK `dlartg`).
fn givens(f: f64, g: f64) -> (f64, f64) {
    if g == 0.0 {
        return (1.0, 0.0);
    }
    if f == 0.0 {
        return (0.0, 1.0);
    }
    let r = f.hypot(g);
    (f / r, g / r)
}

/// M[r0.., cols] ← (I − τ u uᵀ) M[r0.., cols] for a 3-vector u.
fn apply_left(m: &mut Dense, u: &[f64; 3], tau: f64, r0: usize, cols: std::ops::Range<usize>) {
    for j in cols {
        let s = tau * (u[0] * m[(r0, j)] + u[1] * m[(r0 + 1, j)] + u[2] * m[(r0 + 2, j)]);
        for (k, uk) in u.iter().enumerate() {
            m[(r0 + k, j)] -= s * uk;
        }
    }
}

/// M[rows, c0..] ← M[rows, c0..] (I − τ u uᵀ) for a 3-vector u.
fn apply_right(m: &mut Dense, u: &[f64; 3], tau: f64, c0: usize, rows: std::ops::Range<usize>) {
    for i in rows {
        let s = tau * (u[0] * m[(i, c0)] + u[1] * m[(i, c0 + 1)] + u[2] * m[(i, c0 + 2)]);
        for (k, uk) in u.iter().enumerate() {
            m[(i, c0 + k)] -= s * uk;
        }
    }
}

fn apply_left_small(
    d: &mut [[f64; 4]; 4],
    u: &[f64; 3],
    tau: f64,
    r0: usize,
    cols: std::ops::Range<usize>,
) {
    for j in cols {
        let s = tau * (u[0] * d[r0][j] + u[1] * d[r0 + 1][j] + u[2] * d[r0 + 2][j]);
        for (k, uk) in u.iter().enumerate() {
            d[r0 + k][j] -= s * uk;
        }
    }
}

fn apply_right_small(
    d: &mut [[f64; 4]; 4],
    u: &[f64; 3],
    tau: f64,
    c0: usize,
    rows: std::ops::Range<usize>,
) {
    for row in d[rows].iter_mut() {
        let s = tau * (u[0] * row[c0] + u[1] * row[c0 + 1] + u[2] * row[c0 + 2]);
        for (k, uk) in u.iter().enumerate() {
            row[c0 + k] -= s * uk;
        }
    }
}

/// Solves T₁₁X − XT₂₂ = T₁₂ for the blocks of `d` (n1, n2 ≤ 2) on its Kronecker form; tiny
/// pivots are raised to ε·‖D‖ as in `dlasy2`, and the swap's stability test then judges the result.
fn small_sylvester(d: &[[f64; 4]; 4], n1: usize, n2: usize) -> [[f64; 2]; 2] {
    let mut m = [[0.0f64; 4]; 4];
    let mut rhs = [0.0f64; 4];
    let scale = d.iter().flatten().fold(0.0f64, |acc, v| acc.max(v.abs()));
    // Unknown x[i][j] ↦ i + n1·j.
    for j in 0..n2 {
        for i in 0..n1 {
            let r = i + n1 * j;
            for k in 0..n1 {
                m[r][k + n1 * j] += d[i][k];
            }
            for l in 0..n2 {
                m[r][i + n1 * l] -= d[n1 + l][n1 + j];
            }
            rhs[r] = d[i][n1 + j];
        }
    }
    solve_small(
        &mut m,
        &mut rhs,
        n1 * n2,
        (f64::EPSILON * scale).max(f64::MIN_POSITIVE),
    );
    let mut x = [[0.0f64; 2]; 2];
    for j in 0..n2 {
        for i in 0..n1 {
            x[i][j] = rhs[i + n1 * j];
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::padded;
    use crate::linalg::schur::real_schur;

    #[test]
    fn reorder_moves_stable_eigenvalues_first() {
        let a = padded::from_fn(8, 8, |i, j| ((i * 5 + j * 7) % 13) as f64 - 6.0);
        let s = real_schur(a.as_ref()).unwrap();
        let (mut t, mut z) = (s.t, s.z);
        let before = crate::linalg::schur::quasi_triangular_eigenvalues(t.as_ref());
        let k = reorder_schur(&mut t, &mut z, |l| l.re < 0.0).unwrap();
        let after = crate::linalg::schur::quasi_triangular_eigenvalues(t.as_ref());
        assert_eq!(k, before.iter().filter(|l| l.re < 0.0).count());
        assert!(after[..k].iter().all(|l| l.re < 0.0));
        assert!(after[k..].iter().all(|l| l.re >= 0.0));
        let recon = &z * &t * z.transpose();
        assert!((&recon - &a).norm_l2() < 1e-12 * a.norm_l2());
    }
}
