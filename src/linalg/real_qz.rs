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
//! (right) and [−L; I] (left), after which T is made upper triangular as a whole by an RQ or a
//! QR factorisation, whichever leaves the smaller S₂₁. Every swap is accepted only if it passes
//! the weak test (the would-be-zero S₂₁ — and for two 1×1 blocks T₂₁ — below 20·ε times the
//! Frobenius norm of its matrix's blocks) and the strong test (the equivalence reproduces the
//! original S and T blocks to the same tolerances); otherwise [`Error::SwapRejected`]. Unlike the complex form it keeps a conjugate pair together, so the
//! selected deflating subspace is exactly real.

// Block kernels index several small arrays with the same offsets.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// An m×m block (m ≤ 4) of the swap kernels, stored in the leading part of a 4×4 array.
type Block = [[f64; 4]; 4];

/// The real generalized Schur form of M − λL: M = Q S Zᵀ, L = Q T Zᵀ.
pub(crate) struct RealQz {
    pub s: Mat<f64>,
    pub t: Mat<f64>,
    pub q: Mat<f64>,
    pub z: Mat<f64>,
}

/// Tolerance factor of the swap tests (LAPACK `dtgex2`'s TWENTY).
const SWAP_TOLERANCE: f64 = 20.0;

/// 2ᵏ·`a` with 2ᵏ the power of 2 nearest to 1/max|aᵢⱼ| (1 for a zero matrix), and 2ᵏ: the
/// QZ form of (αM, βL) is (αS, βT) with the same Q and Z, so each member of the pencil is
/// decomposed at unit scale and its form scaled back exactly — a pencil with ‖M‖ ~ 2⁻¹⁰⁰⁰
/// next to ‖L‖ ~ 1 otherwise ran into subnormal arithmetic. Subnormal entries of the scaled
/// matrix (|aᵢⱼ| < 2⁻¹⁰²² ≪ ε) are set to zero, a perturbation far inside the iteration's
/// own backward error, without which faer's iteration returned NaN on a pencil with entries of
/// 10⁻³¹⁰ next to entries of order 1.
fn at_unit_scale(a: MatRef<'_, f64>) -> (Mat<f64>, f64) {
    let scale = super::balance::unit_scale(super::norm_max(a));
    let scaled = padded::from_fn(a.nrows(), a.ncols(), |i, j| {
        let v = a[(i, j)] * scale;
        if v.abs() < f64::MIN_POSITIVE {
            0.0
        } else {
            v
        }
    });
    (scaled, scale)
}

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
        let ((m, m_scale), (l, l_scale)) = (at_unit_scale(m), at_unit_scale(l));
        let qr = l.qr();
        let q0 = qr.compute_Q();
        let mut t = qr.R().to_padded();
        let mut s = crate::linalg::mul(q0.transpose(), m.as_ref());
        let mut q = q0;
        let mut z = padded::identity(n, n);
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
        // Back to the pencil's own scale (powers of 2: exact but for underflow of entries that
        // are negligible at this scale).
        for (form, scale) in [(&mut qz.s, m_scale), (&mut qz.t, l_scale)] {
            for j in 0..n {
                form.col_as_slice_mut(j)
                    .iter_mut()
                    .for_each(|v| *v /= scale);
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
        let (mut norm2_s, mut norm2_t) = (0.0f64, 0.0f64);
        for i in 0..m {
            for k in 0..m {
                s[i][k] = self.s[(j + i, j + k)];
                t[i][k] = self.t[(j + i, j + k)];
                norm2_s += s[i][k].powi(2);
                norm2_t += t[i][k].powi(2);
            }
        }
        // LAPACK `dtgex2`'s thresholds, one per matrix of the pencil.
        let threshold = |norm2: f64| {
            (SWAP_TOLERANCE * f64::EPSILON * norm2.sqrt()).max(f64::MIN_POSITIVE / f64::EPSILON)
        };
        let (thresh_s, thresh_t) = (threshold(norm2_s), threshold(norm2_t));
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
        let new_s = small_equivalence(&ql, &s, &zr, m, false);
        let new_t = small_equivalence(&ql, &t, &zr, m, false);
        let reject = |residual: f64, threshold: f64| Error::SwapRejected {
            position: j,
            residual,
            threshold,
        };
        let (ql, zr, mut new_s, mut new_t) = if m == 2 {
            // Weak test: both lower-left entries are negligible.
            if !(new_s[1][0].abs() <= thresh_s) {
                return Err(reject(new_s[1][0].abs(), thresh_s));
            }
            if !(new_t[1][0].abs() <= thresh_t) {
                return Err(reject(new_t[1][0].abs(), thresh_t));
            }
            (ql, zr, new_s, new_t)
        } else {
            // T is made upper triangular exactly, by an RQ or a QR factorisation of the whole
            // block, whichever leaves the smaller S₂₁ (LAPACK `dtgex2`): T₂₁ of the tentative
            // swap carries the same rounding as S₂₁, and absorbing it keeps the equivalence
            // exact. Weak test: S₂₁ is negligible.
            let from_right = triangularize_from_right(new_s, new_t, zr, m);
            let from_left = triangularize_from_left(new_s, new_t, ql, m);
            let lower = |a: &Block| {
                (n2..m)
                    .flat_map(|i| (0..n2).map(move |k| (i, k)))
                    .map(|(i, k)| a[i][k].powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let (right_lower, left_lower) = (lower(&from_right.0), lower(&from_left.0));
            let best = right_lower.min(left_lower);
            if !(best <= thresh_s) {
                return Err(reject(best, thresh_s));
            }
            if left_lower <= right_lower {
                let (new_s, new_t, ql) = from_left;
                (ql, zr, new_s, new_t)
            } else {
                let (new_s, new_t, zr) = from_right;
                (ql, zr, new_s, new_t)
            }
        };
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
        let gap = |back: &Block, orig: &Block| {
            (0..m)
                .flat_map(|i| (0..m).map(move |k| (i, k)))
                .map(|(i, k)| (back[i][k] - orig[i][k]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let (gap_s, gap_t) = (gap(&back_s, &s), gap(&back_t, &t));
        if !(gap_s <= thresh_s) {
            return Err(reject(gap_s, thresh_s));
        }
        if !(gap_t <= thresh_t) {
            return Err(reject(gap_t, thresh_t));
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
    fn apply(&mut self, j: usize, m: usize, ql: &Block, zr: &Block, new_s: &Block, new_t: &Block) {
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

/// (S·G, T·G, Z·G) with G orthogonal (Givens rotations of columns) making T·G upper
/// triangular: an RQ factorisation of the m×m block T.
fn triangularize_from_right(
    mut s: Block,
    mut t: Block,
    mut z: Block,
    m: usize,
) -> (Block, Block, Block) {
    for i in (1..m).rev() {
        for k in 0..i {
            // Columns (k, i): T[i][k] → 0 against T[i][i]; the rows below keep their zeros.
            let (c, sn) = givens(t[i][i], t[i][k]);
            for a in [&mut s, &mut t, &mut z] {
                for row in a.iter_mut().take(m) {
                    let (x, y) = (row[i], row[k]);
                    row[i] = c * x + sn * y;
                    row[k] = -sn * x + c * y;
                }
            }
            t[i][k] = 0.0;
        }
    }
    (s, t, z)
}

/// (GᵀS, GᵀT, Q·G) with G orthogonal (Givens rotations of rows) making GᵀT upper triangular:
/// a QR factorisation of the m×m block T.
fn triangularize_from_left(
    mut s: Block,
    mut t: Block,
    mut q: Block,
    m: usize,
) -> (Block, Block, Block) {
    for k in 0..m {
        for i in k + 1..m {
            // Rows (k, i): T[i][k] → 0 against T[k][k]; the columns left keep their zeros.
            let (c, sn) = givens(t[k][k], t[i][k]);
            for a in [&mut s, &mut t] {
                for col in 0..m {
                    let (x, y) = (a[k][col], a[i][col]);
                    a[k][col] = c * x + sn * y;
                    a[i][col] = -sn * x + c * y;
                }
            }
            for row in q.iter_mut().take(m) {
                let (x, y) = (row[k], row[i]);
                row[k] = c * x + sn * y;
                row[i] = -sn * x + c * y;
            }
            t[i][k] = 0.0;
        }
    }
    (s, t, q)
}

/// Qₗ and Zᵣ swapping two 1×1 blocks: Zᵣ's first column is the right eigenvector of the lower
/// eigenvalue, Qₗ's first column the direction of S z (or T z, whichever is larger relative to
/// its block).
fn single_swap_rotations(s: &Block, t: &Block) -> (Block, Block) {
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
    s: &Block,
    t: &Block,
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
fn orthonormal_completion(v: &Block, m: usize, cols: usize) -> Block {
    let mat = padded::from_fn(m, cols, |i, j| v[i][j]);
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
fn small_equivalence(q: &Block, a: &Block, z: &Block, m: usize, inverse: bool) -> Block {
    let entry = |u: &Block, i: usize, k: usize, transposed: bool| {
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
        let m = padded::from_fn(n, n, |_, _| next());
        let l = padded::from_fn(n, n, |i, j| next() + if i == j { 2.0 } else { 0.0 });
        (m, l)
    }

    fn backward_error(qz: &RealQz, m: &Mat<f64>, l: &Mat<f64>) -> f64 {
        let n = m.nrows();
        let mut worst = 0.0f64;
        for (a, f) in [(m, &qz.s), (l, &qz.t)] {
            let back = &qz.q * f * qz.z.transpose();
            worst = worst.max((&back - a).norm_l2() / a.norm_l2());
        }
        let orthogonal = |u: &Mat<f64>| (u.transpose() * u - padded::identity(n, n)).norm_l2();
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
    #[test]
    fn a_swap_of_badly_scaled_pairs_absorbs_the_rounding_of_t() {
        // Two 2×2 blocks met while reordering the extended pencil of a random CARE with B's
        // columns 10⁵ apart (tests/data/input_spread.txt, s = 1e+05, case 0): the first block
        // has a column of size 10⁻⁴. Zeroing T's new lower-left block by rotations within the
        // diagonal blocks left an error of 6.6·10⁻¹⁴ against a tolerance of 1.7·10⁻¹⁴, and the
        // swap was rejected; triangularising T as a whole (as LAPACK `dtgex2`) passes both tests.
        let s_block = [
            [
                1.6116940209196808,
                0.00015788438902773825,
                -0.40695817280186036,
                -0.8358397702964886,
            ],
            [
                -0.43319873315344815,
                0.0001443226320021611,
                0.7569233725128093,
                0.6848987478884763,
            ],
            [0.0, 0.0, -1.5439786518497127, 0.6710188861356764],
            [0.0, 0.0, -0.843146897468555, -1.763083050159414],
        ];
        let t_block = [
            [
                0.9999999901129369,
                0.0,
                1.1129447026318475e-9,
                2.986373870417225e-9,
            ],
            [
                0.0,
                0.00014984489874497503,
                -3.095938822570977e-10,
                0.5429077546727954,
            ],
            [0.0, 0.0, 0.9999999999686797, 0.0],
            [0.0, 0.0, 0.0, 0.8397923331675428],
        ];
        let m = padded::from_fn(4, 4, |i, j| s_block[i][j]);
        let l = padded::from_fn(4, 4, |i, j| t_block[i][j]);
        let mut qz = RealQz {
            s: m.clone(),
            t: l.clone(),
            q: padded::identity(4, 4),
            z: padded::identity(4, 4),
        };
        let before = spectrum(&qz);
        qz.swap(0, 2, 2).unwrap();
        assert!(backward_error(&qz, &m, &l) < 1e-14);
        let after = spectrum(&qz);
        for (x, y) in before[2..].iter().zip(&after[..2]) {
            assert!((x - y).norm() < 1e-12 * x.norm(), "{x} moved to {y}");
        }
        for j in 0..4 {
            for i in j + 1..4 {
                assert_eq!(qz.t[(i, j)], 0.0);
            }
        }
    }
}
