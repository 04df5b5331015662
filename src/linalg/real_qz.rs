//! Real generalized Schur form (real QZ) of a real pencil, and its reordering.
//!
//! M − λL = Q (S − λT) Zᵀ with Q, Z orthogonal, T upper triangular and S upper quasi-triangular
//! (1×1 blocks and 2×2 blocks of complex conjugate pairs): faer's QR of L, its generalized
//! Hessenberg reduction and its real QZ iteration (Moler & Stewart 1973; LAPACK `dgges`). The
//! reordering, which faer does not provide, swaps adjacent diagonal blocks by orthogonal
//! equivalences (Kågström, "A direct method for reordering eigenvalues in the generalized real
//! Schur form of a regular matrix pair (A, B)", 1993; Kågström & Poromaa, ACM TOMS 22 (1996);
//! LAPACK `dtgex2`/`dtgexc`/`dtgsen`): two 1×1 blocks by Givens rotations from their
//! eigenvector; otherwise through the generalized Sylvester equations
//! S₁₁R − LS₂₂ = S₁₂, T₁₁R − LT₂₂ = T₁₂, whose solution gives the deflating subspaces [−R; I]
//! (right) and [−L; I] (left). Every swap is accepted only if it passes the weak test (the
//! would-be-zero block is below 20·ε·‖(S, T)‖_F of the blocks) and the strong test (the
//! equivalence reproduces the original blocks to the same tolerance); otherwise
//! [`Error::SwapRejected`]. Unlike the complex form it keeps a conjugate pair together, so the
//! selected deflating subspace is exactly real.

// Block kernels index several small arrays with the same offsets.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// The real generalized Schur form of M − λL: M = Q S Zᵀ, L = Q T Zᵀ.
pub(crate) struct RealQz {
    pub s: Mat<f64>,
    pub t: Mat<f64>,
    pub q: Mat<f64>,
    pub z: Mat<f64>,
}

/// Tolerance factor of the swap tests (LAPACK `dtgex2`'s TWENTY).
const SWAP_TOLERANCE: f64 = 20.0;

impl RealQz {
    /// The real QZ decomposition of the pencil (m, l), both square of the same order.
    pub fn new(m: MatRef<'_, f64>, l: MatRef<'_, f64>) -> Result<Self> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::evd::ComputeEigenvectors;
        use faer::linalg::gevd::{gen_hessenberg, qz_real, GeneralizedSchurParams};
        use faer::{Auto, Par};
        let n = m.nrows();
        // The iteration's convergence tests assume finite data (a scaled pencil of extreme data
        // can overflow).
        super::check_result("the pencil of the QZ iteration", m)?;
        super::check_result("the pencil of the QZ iteration", l)?;
        let qr = l.qr();
        let q0 = qr.compute_Q();
        let mut t = qr.R().to_owned();
        let mut s = q0.transpose() * m;
        let mut q = q0;
        let mut z = Mat::<f64>::identity(n, n);
        let hessenberg_params = <gen_hessenberg::GeneralizedHessenbergParams as Auto<f64>>::auto();
        // Always faer's unblocked (double-shift, `dhgeqz`-like) iteration: its blocked one
        // (multishift with aggressive early deflation) took 2–4 s instead of ~4 ms on random
        // pencils of order 76, 80 and 88 (and 3–7× too long at 64, 84, 116, 140) on this
        // project's machine with faer 0.24.4, while at 200–300 it is only ~2× faster.
        let mut schur_params = <GeneralizedSchurParams as Auto<f64>>::auto();
        schur_params.blocking_threshold = usize::MAX;
        let scratch =
            gen_hessenberg::generalized_hessenberg_scratch::<f64>(n, hessenberg_params).or(
                qz_real::hessenberg_to_qz_scratch::<f64>(n, Par::Seq, schur_params),
            );
        let mut buffer = MemBuffer::new(scratch);
        let stack = MemStack::new(&mut buffer);
        gen_hessenberg::generalized_hessenberg(
            s.as_mut(),
            t.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            Par::Seq,
            stack,
            hessenberg_params,
        );
        let (mut alphar, mut alphai, mut beta) = (
            faer::Col::<f64>::zeros(n),
            faer::Col::<f64>::zeros(n),
            faer::Col::<f64>::zeros(n),
        );
        qz_real::hessenberg_to_qz(
            s.as_mut(),
            t.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            alphar.as_mut(),
            alphai.as_mut(),
            beta.as_mut(),
            ComputeEigenvectors::Yes,
            Par::Seq,
            schur_params,
            stack,
        );
        for j in 0..n {
            for i in j + 1..n {
                t[(i, j)] = 0.0;
                if i > j + 1 {
                    s[(i, j)] = 0.0;
                }
            }
        }
        if ![&s, &t, &q, &z].iter().all(|a| a.is_all_finite()) {
            return Err(Error::NoConvergence {
                algorithm: "QZ iteration",
                iterations: 30 * n,
            });
        }
        let mut qz = Self { s, t, q, z };
        // A 2×2 block whose pair came out real (or nearly so) is split.
        let mut k = 0;
        while k + 1 < n {
            if qz.s[(k + 1, k)] != 0.0 {
                qz.standardize(k);
                k += if qz.s[(k + 1, k)] != 0.0 { 2 } else { 1 };
            } else {
                k += 1;
            }
        }
        Ok(qz)
    }

    pub fn order(&self) -> usize {
        self.s.nrows()
    }

    /// The diagonal blocks as (first row, size).
    pub fn blocks(&self) -> Vec<(usize, usize)> {
        let n = self.order();
        let mut out = Vec::new();
        let mut k = 0;
        while k < n {
            let size = if k + 1 < n && self.s[(k + 1, k)] != 0.0 {
                2
            } else {
                1
            };
            out.push((k, size));
            k += size;
        }
        out
    }

    /// The eigenvalue of a diagonal block (for a 2×2 block the member with Im λ > 0), or
    /// `None` when it is infinite to working precision (a diagonal entry of T at or below
    /// 8ε‖L‖, `l_norm`).
    pub fn block_eigenvalue(&self, (k, size): (usize, usize), l_norm: f64) -> Option<Complex64> {
        let tiny = 8.0 * f64::EPSILON * l_norm;
        if size == 1 {
            let beta = self.t[(k, k)];
            return (beta.abs() > tiny).then(|| Complex64::new(self.s[(k, k)] / beta, 0.0));
        }
        if !(self.t[(k, k)].abs() > tiny && self.t[(k + 1, k + 1)].abs() > tiny) {
            return None;
        }
        let (a, b, c) = self.characteristic(k);
        // A complex pair (the block is standardised): λ = (−b ± i√(4ac − b²))/(2a).
        let im = (4.0 * a * c - b * b).max(0.0).sqrt() / (2.0 * a.abs());
        Some(Complex64::new(-b / (2.0 * a), im))
    }

    /// det(S_b − λT_b) = aλ² + bλ + c for the 2×2 block at k (T_b upper triangular).
    fn characteristic(&self, k: usize) -> (f64, f64, f64) {
        let (s11, s12, s21, s22) = (
            self.s[(k, k)],
            self.s[(k, k + 1)],
            self.s[(k + 1, k)],
            self.s[(k + 1, k + 1)],
        );
        let (t11, t12, t22) = (self.t[(k, k)], self.t[(k, k + 1)], self.t[(k + 1, k + 1)]);
        (
            t11 * t22,
            -(s11 * t22 + s22 * t11) + t12 * s21,
            s11 * s22 - s12 * s21,
        )
    }

    /// Reorders the form so that every block `select` accepts comes first (as `dtgsen`);
    /// returns the dimension of the selected leading subspace. `select` sees each block's
    /// eigenvalue (`None`: infinite), re-read after every swap.
    pub fn reorder(
        &mut self,
        l_norm: f64,
        select: impl Fn(Option<Complex64>) -> bool,
    ) -> Result<usize> {
        // Each swap moves a selected block up one place; n² bounds them (with splits of 2×2
        // blocks adding at most n more).
        let n = self.order();
        for _ in 0..n * n + n + 1 {
            let blocks = self.blocks();
            let chosen: Vec<bool> = blocks
                .iter()
                .map(|&b| select(self.block_eigenvalue(b, l_norm)))
                .collect();
            let Some(first_unselected) = chosen.iter().position(|&c| !c) else {
                return Ok(self.order());
            };
            let Some(offset) = chosen[first_unselected..].iter().position(|&c| c) else {
                return Ok(blocks[first_unselected].0);
            };
            // Move the selected block one position up; the loop re-reads the structure, as a
            // swapped 2×2 block may split.
            let q = first_unselected + offset;
            let (upper, lower) = (blocks[q - 1], blocks[q]);
            self.swap(upper.0, upper.1, lower.1)?;
        }
        Err(Error::NoConvergence {
            algorithm: "generalized Schur reordering",
            iterations: n * n + n + 1,
        })
    }

    /// Swaps the adjacent blocks of sizes n1 (at row j) and n2.
    fn swap(&mut self, j: usize, n1: usize, n2: usize) -> Result<()> {
        let m = n1 + n2;
        let mut s = [[0.0f64; 4]; 4];
        let mut t = [[0.0f64; 4]; 4];
        let mut norm2 = 0.0f64;
        for i in 0..m {
            for k in 0..m {
                s[i][k] = self.s[(j + i, j + k)];
                t[i][k] = self.t[(j + i, j + k)];
                norm2 += s[i][k].powi(2) + t[i][k].powi(2);
            }
        }
        let thresh =
            (SWAP_TOLERANCE * f64::EPSILON * norm2.sqrt()).max(f64::MIN_POSITIVE / f64::EPSILON);
        let (ql, zr) = if m == 2 {
            single_swap_rotations(&s, &t)
        } else {
            let (r, l) = generalized_sylvester(&s, &t, n1, n2);
            // [−L; I] spans the left and [−R; I] the right deflating subspace of (S₂₂, T₂₂).
            let basis = |x: &[[f64; 2]; 2]| {
                let mut v = [[0.0f64; 4]; 4];
                for i in 0..n1 {
                    for c in 0..n2 {
                        v[i][c] = -x[i][c];
                    }
                }
                for c in 0..n2 {
                    v[n1 + c][c] = 1.0;
                }
                v
            };
            (
                orthonormal_completion(&basis(&l), m, n2),
                orthonormal_completion(&basis(&r), m, n2),
            )
        };
        let mut new_s = small_equivalence(&ql, &s, &zr, m, false);
        let mut new_t = small_equivalence(&ql, &t, &zr, m, false);
        // Triangularise T within each new diagonal block by a rotation from the left.
        let mut ql = ql;
        for (start, size) in [(0, n2), (n2, n1)] {
            if size == 2 {
                let (c, sn) = givens(new_t[start][start], new_t[start + 1][start]);
                for a in [&mut new_s, &mut new_t] {
                    for k in 0..m {
                        let (x, y) = (a[start][k], a[start + 1][k]);
                        a[start][k] = c * x + sn * y;
                        a[start + 1][k] = -sn * x + c * y;
                    }
                }
                for i in 0..m {
                    let (x, y) = (ql[i][start], ql[i][start + 1]);
                    ql[i][start] = c * x + sn * y;
                    ql[i][start + 1] = -sn * x + c * y;
                }
                new_t[start + 1][start] = 0.0;
            }
        }
        // Weak test: the lower-left block (and T's lower triangle) are negligible.
        let mut lower = 0.0f64;
        for i in 0..m {
            for k in 0..i {
                if k < n2 && i >= n2 {
                    lower += new_s[i][k].powi(2);
                }
                lower += new_t[i][k].powi(2);
            }
        }
        let reject = |residual: f64| Error::SwapRejected {
            position: j,
            residual,
            threshold: thresh,
        };
        if !(lower.sqrt() <= thresh) {
            return Err(reject(lower.sqrt()));
        }
        for i in 0..m {
            for k in 0..i {
                if k < n2 && i >= n2 {
                    new_s[i][k] = 0.0;
                }
                new_t[i][k] = 0.0;
            }
        }
        // Strong test: Q·(S', T')·Zᵀ reproduces the original blocks.
        let back_s = small_equivalence(&ql, &new_s, &zr, m, true);
        let back_t = small_equivalence(&ql, &new_t, &zr, m, true);
        let mut gap = 0.0f64;
        for i in 0..m {
            for k in 0..m {
                gap += (back_s[i][k] - s[i][k]).powi(2) + (back_t[i][k] - t[i][k]).powi(2);
            }
        }
        if !(gap.sqrt() <= thresh) {
            return Err(reject(gap.sqrt()));
        }
        self.apply(j, m, &ql, &zr, &new_s, &new_t);
        for (start, size) in [(j, n2), (j + n2, n1)] {
            if size == 2 {
                self.standardize(start);
            }
        }
        Ok(())
    }

    /// Writes the swapped m×m blocks at j and applies Qₗ, Zᵣ to the rest of (S, T), Q and Z.
    fn apply(
        &mut self,
        j: usize,
        m: usize,
        ql: &[[f64; 4]; 4],
        zr: &[[f64; 4]; 4],
        new_s: &[[f64; 4]; 4],
        new_t: &[[f64; 4]; 4],
    ) {
        let n = self.order();
        for (a, new) in [(&mut self.s, new_s), (&mut self.t, new_t)] {
            // Rows j..j+m right of the block: Qₗᵀ·A.
            for k in j + m..n {
                let mut col = [0.0f64; 4];
                for i in 0..m {
                    col[i] = a[(j + i, k)];
                }
                for i in 0..m {
                    a[(j + i, k)] = (0..m).map(|p| ql[p][i] * col[p]).sum();
                }
            }
            // Columns j..j+m above the block: A·Zᵣ.
            for r in 0..j {
                let mut row = [0.0f64; 4];
                for k in 0..m {
                    row[k] = a[(r, j + k)];
                }
                for k in 0..m {
                    a[(r, j + k)] = (0..m).map(|p| row[p] * zr[p][k]).sum();
                }
            }
            for i in 0..m {
                for k in 0..m {
                    a[(j + i, j + k)] = new[i][k];
                }
            }
        }
        for (a, u) in [(&mut self.q, ql), (&mut self.z, zr)] {
            for r in 0..n {
                let mut row = [0.0f64; 4];
                for k in 0..m {
                    row[k] = a[(r, j + k)];
                }
                for k in 0..m {
                    a[(r, j + k)] = (0..m).map(|p| row[p] * u[p][k]).sum();
                }
            }
        }
    }

    /// Makes T upper triangular in the 2×2 block at k and splits the block when its pair of
    /// eigenvalues is real (as LAPACK `dlagv2`), so that every remaining 2×2 block holds a
    /// complex conjugate pair.
    fn standardize(&mut self, k: usize) {
        let n = self.order();
        let (c, sn) = givens(self.t[(k, k)], self.t[(k + 1, k)]);
        self.rotate_rows(k, c, sn, k..n);
        self.t[(k + 1, k)] = 0.0;
        let (a, b, cc) = self.characteristic(k);
        let disc = b * b - 4.0 * a * cc;
        if disc < 0.0 {
            return;
        }
        // A real pair: deflate one eigenvalue λ (the finite one when the other is infinite).
        let qv = -0.5 * (b + b.signum() * disc.sqrt());
        let lambda = if qv != 0.0 {
            cc / qv
        } else if a != 0.0 {
            0.0
        } else {
            return;
        };
        let m00 = self.s[(k, k)] - lambda * self.t[(k, k)];
        let m01 = self.s[(k, k + 1)] - lambda * self.t[(k, k + 1)];
        let m10 = self.s[(k + 1, k)];
        let m11 = self.s[(k + 1, k + 1)] - lambda * self.t[(k + 1, k + 1)];
        // The kernel of the (singular) 2×2 S − λT, from its larger row.
        let (zc, zs) = if m00.hypot(m01) >= m10.hypot(m11) {
            givens(m01, -m00)
        } else {
            givens(m11, -m10)
        };
        self.rotate_cols(k, zc, zs, 0..k + 2);
        // S z and T z are parallel: rotate their direction onto e₁.
        let sz = (self.s[(k, k)], self.s[(k + 1, k)]);
        let tz = (self.t[(k, k)], self.t[(k + 1, k)]);
        let (dir_c, dir_s) = if sz.0.hypot(sz.1) >= tz.0.hypot(tz.1) {
            givens(sz.0, sz.1)
        } else {
            givens(tz.0, tz.1)
        };
        self.rotate_rows(k, dir_c, dir_s, k..n);
        self.s[(k + 1, k)] = 0.0;
        self.t[(k + 1, k)] = 0.0;
    }

    /// Rows k, k+1 of S and T (columns in `cols`) ← G·rows with G = [[c, s], [−s, c]]; Q ← Q·Gᵀ.
    fn rotate_rows(&mut self, k: usize, c: f64, s: f64, cols: std::ops::Range<usize>) {
        for a in [&mut self.s, &mut self.t] {
            for col in cols.clone() {
                let (x, y) = (a[(k, col)], a[(k + 1, col)]);
                a[(k, col)] = c * x + s * y;
                a[(k + 1, col)] = -s * x + c * y;
            }
        }
        for r in 0..self.q.nrows() {
            let (x, y) = (self.q[(r, k)], self.q[(r, k + 1)]);
            self.q[(r, k)] = c * x + s * y;
            self.q[(r, k + 1)] = -s * x + c * y;
        }
    }

    /// Columns k, k+1 of S and T (rows in `rows`) and of Z ← ·[[c, −s], [s, c]].
    fn rotate_cols(&mut self, k: usize, c: f64, s: f64, rows: std::ops::Range<usize>) {
        for a in [&mut self.s, &mut self.t] {
            for r in rows.clone() {
                let (x, y) = (a[(r, k)], a[(r, k + 1)]);
                a[(r, k)] = c * x + s * y;
                a[(r, k + 1)] = -s * x + c * y;
            }
        }
        for r in 0..self.z.nrows() {
            let (x, y) = (self.z[(r, k)], self.z[(r, k + 1)]);
            self.z[(r, k)] = c * x + s * y;
            self.z[(r, k + 1)] = -s * x + c * y;
        }
    }
}

/// (c, s) with [[c, s], [−s, c]]·(a, b) = (r, 0), i.e. (a, b)/‖(a, b)‖; (1, 0) for a zero vector.
fn givens(a: f64, b: f64) -> (f64, f64) {
    let r = a.hypot(b);
    if r == 0.0 {
        (1.0, 0.0)
    } else {
        (a / r, b / r)
    }
}

/// Qₗ and Zᵣ swapping two 1×1 blocks: Zᵣ's first column is the right eigenvector of the lower
/// eigenvalue, Qₗ's first column the direction of S z (or T z, whichever is larger relative to
/// its block).
fn single_swap_rotations(s: &[[f64; 4]; 4], t: &[[f64; 4]; 4]) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let f = t[1][1] * s[0][0] - s[1][1] * t[0][0];
    let g = t[1][1] * s[0][1] - s[1][1] * t[0][1];
    let (zc, zs) = givens(g, -f);
    let sz = (s[0][0] * zc + s[0][1] * zs, s[1][1] * zs);
    let tz = (t[0][0] * zc + t[0][1] * zs, t[1][1] * zs);
    let s_norm = (s[0][0].powi(2) + s[0][1].powi(2) + s[1][1].powi(2)).sqrt();
    let t_norm = (t[0][0].powi(2) + t[0][1].powi(2) + t[1][1].powi(2)).sqrt();
    let (qc, qs) = if sz.0.hypot(sz.1) * t_norm >= tz.0.hypot(tz.1) * s_norm {
        givens(sz.0, sz.1)
    } else {
        givens(tz.0, tz.1)
    };
    let mut ql = [[0.0f64; 4]; 4];
    let mut zr = [[0.0f64; 4]; 4];
    ql[0][0] = qc;
    ql[1][0] = qs;
    ql[0][1] = -qs;
    ql[1][1] = qc;
    zr[0][0] = zc;
    zr[1][0] = zs;
    zr[0][1] = -zs;
    zr[1][1] = zc;
    (ql, zr)
}

/// (R, L) with S₁₁R − LS₂₂ = S₁₂ and T₁₁R − LT₂₂ = T₁₂ (orders n1, n2 ≤ 2): the Kronecker
/// system of order 2·n1·n2 by Gaussian elimination with complete pivoting, tiny pivots raised
/// to ε times the largest entry (as LAPACK `dtgsy2`/`dlasy2`).
fn generalized_sylvester(
    s: &[[f64; 4]; 4],
    t: &[[f64; 4]; 4],
    n1: usize,
    n2: usize,
) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let p = n1 * n2;
    let dim = 2 * p;
    let mut a = [[0.0f64; 8]; 8];
    let mut rhs = [0.0f64; 8];
    let r_index = |i: usize, c: usize| i + n1 * c;
    for (eq, m) in [(0, s), (1, t)] {
        for i in 0..n1 {
            for c in 0..n2 {
                let row = eq * p + r_index(i, c);
                for k in 0..n1 {
                    a[row][r_index(k, c)] += m[i][k];
                }
                for k in 0..n2 {
                    a[row][p + r_index(i, k)] -= m[n1 + k][n1 + c];
                }
                rhs[row] = m[i][n1 + c];
            }
        }
    }
    let biggest = a
        .iter()
        .take(dim)
        .flat_map(|row| row.iter().take(dim))
        .fold(0.0f64, |acc, v| acc.max(v.abs()));
    super::sylvester::solve_small(
        &mut a,
        &mut rhs,
        dim,
        (f64::EPSILON * biggest).max(f64::MIN_POSITIVE),
    );
    let x = rhs;
    let mut r = [[0.0f64; 2]; 2];
    let mut l = [[0.0f64; 2]; 2];
    for i in 0..n1 {
        for c in 0..n2 {
            r[i][c] = x[r_index(i, c)];
            l[i][c] = x[p + r_index(i, c)];
        }
    }
    (r, l)
}

/// An orthogonal m×m matrix whose first `cols` columns span those of `v` (full column rank),
/// by Householder QR.
fn orthonormal_completion(v: &[[f64; 4]; 4], m: usize, cols: usize) -> [[f64; 4]; 4] {
    let mat = Mat::from_fn(m, cols, |i, j| v[i][j]);
    let q = mat.qr().compute_Q();
    let mut out = [[0.0f64; 4]; 4];
    for i in 0..m {
        for j in 0..m {
            out[i][j] = q[(i, j)];
        }
    }
    out
}

/// Qᵀ A Z for m×m blocks (`inverse` false) or Q A Zᵀ (`inverse` true, undoing the former).
fn small_equivalence(
    q: &[[f64; 4]; 4],
    a: &[[f64; 4]; 4],
    z: &[[f64; 4]; 4],
    m: usize,
    inverse: bool,
) -> [[f64; 4]; 4] {
    let entry = |u: &[[f64; 4]; 4], i: usize, k: usize, transposed: bool| {
        if transposed {
            u[k][i]
        } else {
            u[i][k]
        }
    };
    let mut az = [[0.0f64; 4]; 4];
    for i in 0..m {
        for k in 0..m {
            az[i][k] = (0..m).map(|p| a[i][p] * entry(z, p, k, inverse)).sum();
        }
    }
    let mut out = [[0.0f64; 4]; 4];
    for i in 0..m {
        for k in 0..m {
            out[i][k] = (0..m).map(|p| entry(q, i, p, !inverse) * az[p][k]).sum();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pencil(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>) {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let m = Mat::from_fn(n, n, |_, _| next());
        let l = Mat::from_fn(n, n, |i, j| next() + if i == j { 2.0 } else { 0.0 });
        (m, l)
    }

    fn backward_error(qz: &RealQz, m: &Mat<f64>, l: &Mat<f64>) -> f64 {
        let n = m.nrows();
        let mut worst = 0.0f64;
        for (a, f) in [(m, &qz.s), (l, &qz.t)] {
            let back = &qz.q * f * qz.z.transpose();
            worst = worst.max((&back - a).norm_l2() / a.norm_l2());
        }
        let orthogonal = |u: &Mat<f64>| (u.transpose() * u - Mat::<f64>::identity(n, n)).norm_l2();
        worst.max(orthogonal(&qz.q)).max(orthogonal(&qz.z))
    }

    fn spectrum(qz: &RealQz) -> Vec<Complex64> {
        let mut out = Vec::new();
        for b in qz.blocks() {
            let l = qz.block_eigenvalue(b, 1.0).unwrap();
            out.push(l);
            if b.1 == 2 {
                out.push(l.conj());
            }
        }
        out
    }

    #[test]
    fn real_qz_is_quasi_triangular_and_backward_stable() {
        for seed in 1..8 {
            let (m, l) = pencil(11, seed);
            let qz = RealQz::new(m.as_ref(), l.as_ref()).unwrap();
            assert!(backward_error(&qz, &m, &l) < 1e-14, "seed {seed}");
            for b in qz.blocks() {
                if b.1 == 2 {
                    assert!(qz.block_eigenvalue(b, 1.0).unwrap().im > 0.0);
                }
            }
        }
    }

    #[test]
    fn reordering_moves_the_selected_blocks_first_and_keeps_the_equivalence() {
        let mut pairs_moved = 0;
        for seed in 1..25 {
            let (m, l) = pencil(12, seed);
            let mut qz = RealQz::new(m.as_ref(), l.as_ref()).unwrap();
            let before = spectrum(&qz);
            let count = qz.reorder(1.0, |e| e.is_some_and(|l| l.re < 0.0)).unwrap();
            assert_eq!(
                count,
                before.iter().filter(|l| l.re < 0.0).count(),
                "seed {seed}"
            );
            let mut row = 0;
            for b in qz.blocks() {
                let lambda = qz.block_eigenvalue(b, 1.0).unwrap();
                assert_eq!(lambda.re < 0.0, row < count, "seed {seed}, row {row}");
                let nearest = before
                    .iter()
                    .map(|x| (x - lambda).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-11 * (1.0 + lambda.norm()), "seed {seed}");
                pairs_moved += usize::from(b.1 == 2);
                row += b.1;
            }
            assert!(backward_error(&qz, &m, &l) < 1e-14, "seed {seed}");
            for j in 0..12 {
                for i in j + 1..12 {
                    assert_eq!(qz.t[(i, j)], 0.0);
                    if i > j + 1 {
                        assert_eq!(qz.s[(i, j)], 0.0);
                    }
                }
            }
        }
        // The swaps exercised 2×2 blocks, not only 1×1 ones.
        assert!(pairs_moved > 20, "{pairs_moved}");
    }
}
