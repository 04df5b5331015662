//! Real Schur decomposition A = Z T Zᵀ.
//!
//! T is quasi-upper-triangular in LAPACK's *standard form*: 1×1 blocks for real eigenvalues and
//! 2×2 blocks `[[a, b], [c, a]]` with b·c < 0 for complex pairs a ± i√(−bc); Z is orthogonal.
//!
//! faer 0.24 keeps its own Schur form private, so this is a port of the LAPACK path: Householder
//! reduction to Hessenberg form (`dgehrd`), then the Francis double-shift QR iteration with
//! Ahues–Tisseur deflation and exceptional shifts (`dlahqr`) — from n = 150 on the multishift QR
//! with aggressive early deflation of LAPACK's `dlaqr0` (`docs/algorithms.md`) — and the
//! standardisation of 2×2 blocks by a plane rotation (`dlanv2`). The iteration is backward stable: the computed T and Z satisfy
//! ‖A − Z T Zᵀ‖ = O(ε‖A‖) and ‖ZᵀZ − I‖ = O(ε).

// LAPACK-style index loops.
#![allow(clippy::needless_range_loop)]

use super::dense::{axpy, dot, hypot, Dense};
use crate::error::{Error, Result};
use crate::linalg::padded;
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// A real Schur decomposition A = Z T Zᵀ.
#[derive(Debug, Clone)]
pub struct RealSchur {
    /// The quasi-upper-triangular factor in standard form.
    pub t: Mat<f64>,
    /// The orthogonal factor.
    pub z: Mat<f64>,
}

impl RealSchur {
    /// Eigenvalues in the order of T's diagonal (complex pairs with positive imaginary part first).
    pub fn eigenvalues(&self) -> Vec<Complex64> {
        quasi_triangular_eigenvalues(self.t.as_ref())
    }

    /// Reorders the form (as MATLAB's `ordschur`, LAPACK `dtrsen`) so that the eigenvalues for
    /// which `select` is true lead the diagonal; Z's leading columns then span their invariant
    /// subspace. Returns how many eigenvalues were selected. For a complex pair the predicate sees
    /// the member with positive imaginary part and the pair moves together.
    ///
    /// # Algorithm
    /// Adjacent 1×1/2×2 block swaps by orthogonal similarities (Bai & Demmel 1993, as LAPACK
    /// `dlaexc`), each checked for stability; swapped 2×2 blocks are re-standardised.
    ///
    /// # Errors
    /// [`Error::SwapRejected`] when a swap would not be backward stable (the blocks' eigenvalues
    /// are too close to be separated); the form is then left as far as it was reordered.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::linalg::schur::real_schur;
    /// let a = mat![[1.0, 2.0, 0.0], [0.0, -1.0, 3.0], [0.0, 0.0, -2.0]];
    /// let mut s = real_schur(a.as_ref()).unwrap();
    /// let k = s.reorder(|l| l.re < 0.0).unwrap();
    /// assert_eq!(k, 2);
    /// assert!(s.eigenvalues()[..2].iter().all(|l| l.re < 0.0));
    /// ```
    pub fn reorder(&mut self, select: impl Fn(Complex64) -> bool) -> Result<usize> {
        super::reorder::reorder_schur(&mut self.t, &mut self.z, select)
    }
}

/// Computes the real Schur decomposition of a square matrix.
///
/// # Errors
/// [`Error::Shape`] for a non-square matrix, [`Error::NonFinite`] for NaN/∞ entries,
/// [`Error::NoConvergence`] if the QR iteration needs more than 30·n sweeps per eigenvalue
/// (not observed in practice; LAPACK's limit).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::linalg::schur::real_schur;
/// let a = mat![[1.0, 2.0], [-3.0, 1.0]];
/// let s = real_schur(a.as_ref()).unwrap();
/// let recon = &s.z * &s.t * s.z.transpose();
/// assert!((&recon - &a).norm_max() < 1e-14);
/// let ev = s.eigenvalues(); // 1 ± i√6
/// assert!((ev[0].re - 1.0).abs() < 1e-14 && (ev[0].im.abs() - 6f64.sqrt()).abs() < 1e-14);
/// ```
pub fn real_schur(a: MatRef<'_, f64>) -> Result<RealSchur> {
    super::check_square_finite("a", a)?;
    let (mut t, z, scale) = scaled_schur(a, true)?;
    t.scale(1.0 / scale);
    Ok(RealSchur {
        t: t.to_mat(),
        z: z.expect("Z requested").to_mat(),
    })
}

/// The real Schur form T of `scale`·A, with Z when `want_z`, and `scale`: the pipeline shared by
/// [`real_schur`] and [`eigenvalues`]. Like LAPACK's dgees, the entries are first brought to a
/// safe range: the QR iteration squares entries (overflow near 1e300) and treats subdiagonals
/// below ~1e-292 as zero. A power of two scales exactly, so T is scaled back without rounding and
/// Z is unchanged.
fn scaled_schur(a: MatRef<'_, f64>, want_z: bool) -> Result<(Dense, Option<Dense>, f64)> {
    let n = a.nrows();
    let scale = safe_range_scale(super::norm_max(a));
    let (mut t, mut z) = if n >= BLOCKED_HESSENBERG_FROM {
        blocked_hessenberg(a, scale, want_z)
    } else {
        let mut t = Dense::from_mat(a);
        t.scale(scale);
        let mut z = want_z.then(|| Dense::identity(n));
        hessenberg_reduce(&mut t, z.as_mut());
        (t, z)
    };
    hessenberg_qr(&mut t, z.as_mut())?;
    Ok((t, z, scale))
}

/// The eigenvalues of a square matrix, in the order of its real Schur form's diagonal.
///
/// # Algorithm
/// A diagonal balancing D⁻¹AD by powers of 2 (the scaling step of LAPACK's `dgebal`, as numpy's
/// `eigvals` and MATLAB's `eig` do by default), then the reduction and QR iteration of
/// [`real_schur`] without accumulating Z (about a third less work). Balancing matters for
/// matrices in mixed physical units: the QR algorithm's backward error is ε‖D⁻¹AD‖ instead of
/// ε‖A‖ (a closed loop with states in units 2³⁰ apart had its computed poles moved by O(1)
/// without it). Balanced input is left exactly as given.
///
/// # Errors
/// As [`real_schur`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::linalg::schur::eigenvalues;
/// let ev = eigenvalues(mat![[0.0, 1.0], [-2.0, -2.0]].as_ref()).unwrap(); // −1 ± i
/// assert!(ev.iter().all(|l| (l.re + 1.0).abs() < 1e-15 && (l.im.abs() - 1.0).abs() < 1e-15));
/// ```
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<Complex64>> {
    super::check_square_finite("a", a)?;
    let balanced = super::balance::balanced(a);
    let (t, _, scale) = scaled_schur(balanced.as_ref().map_or(a, |b| b.as_ref()), false)?;
    Ok(quasi_triangular_eigenvalues(t.as_mat_ref())
        .into_iter()
        .map(|l| l / scale)
        .collect())
}

/// The power of two that brings entries of size `amax` into [1e-100, 1e100] (1 if they are).
/// The exponent stays within ±1022 (a 1×1 matrix of 4·10⁻³²⁰ asked for 2¹⁰⁶¹ = ∞, and its
/// eigenvalue came out NaN).
fn safe_range_scale(amax: f64) -> f64 {
    if amax > 0.0 && !(1e-100..=1e100).contains(&amax) {
        super::balance::unit_scale(amax)
    } else {
        1.0
    }
}

/// Eigenvalues of a quasi-upper-triangular matrix in standard form, block by block.
pub(crate) fn quasi_triangular_eigenvalues(t: MatRef<'_, f64>) -> Vec<Complex64> {
    let mut out = Vec::with_capacity(t.nrows());
    for (k, size) in diagonal_blocks(t.nrows(), |k| t[(k + 1, k)]) {
        if size == 2 {
            let (re, im) = block_eigenvalue(t, k);
            out.push(Complex64::new(re, im));
            out.push(Complex64::new(re, -im));
        } else {
            out.push(Complex64::new(t[(k, k)], 0.0));
        }
    }
    out
}

/// Diagonal blocks (first row, size) of an n×n quasi-upper-triangular matrix, read from its
/// subdiagonal entries `subdiagonal(k)` = T[k+1, k]: a nonzero one opens a 2×2 block.
pub(crate) fn diagonal_blocks(n: usize, subdiagonal: impl Fn(usize) -> f64) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        let size = if k + 1 < n && subdiagonal(k) != 0.0 {
            2
        } else {
            1
        };
        out.push((k, size));
        k += size;
    }
    out
}

/// The eigenvalue (re, |im|) of the standardised 2×2 block whose first row is `k`.
pub(crate) fn block_eigenvalue(t: MatRef<'_, f64>, k: usize) -> (f64, f64) {
    block_eigenvalue_of(t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)])
}

/// The eigenvalue (re, |im|) of a standardised 2×2 block [[a, b], [c, d]].
pub(crate) fn block_eigenvalue_of(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    (0.5 * (a + d), b.abs().sqrt() * c.abs().sqrt())
}

/// Generates a Householder reflector H = I − τ v vᵀ, v = [1, x...], with H [α; x] = [β; 0]
/// (LAPACK `dlarfg`). Overwrites `x` with v's tail and returns (β, τ). (Inlined: the small
/// fast paths' dispatched kernels then compile it for their instruction set, without a call.)
#[inline(always)]
pub(crate) fn householder(alpha: f64, x: &mut [f64]) -> (f64, f64) {
    let xnorm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if xnorm == 0.0 {
        return (alpha, 0.0);
    }
    let beta = -alpha.signum() * hypot(alpha, xnorm);
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for v in x.iter_mut() {
        *v *= scale;
    }
    (beta, tau)
}

/// Order from which the Hessenberg reduction is faer's blocked one (LAPACK `dgehrd`'s
/// algorithm: panels of reflectors applied as matrix products) rather than the unblocked loop
/// below, which wins for small matrices (no workspace or block setup). Measured on this
/// project's machine: at n = 400 the blocked reduction with Z takes 13 ms, the unblocked ~60 ms.
const BLOCKED_HESSENBERG_FROM: usize = 64;

/// `scale`·A reduced to Hessenberg form H = ZᵀAZ by faer's blocked reduction, with Z formed
/// from the block reflectors when `want_z`.
fn blocked_hessenberg(a: MatRef<'_, f64>, scale: f64, want_z: bool) -> (Dense, Option<Dense>) {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::hessenberg;
    use faer::linalg::householder;
    use faer::{Conj, Par};
    let n = a.nrows();
    let mut h = padded::from_fn(n, n, |i, j| scale * a[(i, j)]);
    let block = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut reflectors = padded::zeros(block, n - 1);
    let scratch =
        hessenberg::hessenberg_in_place_scratch::<f64>(n, block, Par::Seq, Default::default()).or(
            householder::apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
                n - 1,
                block,
                n - 1,
            ),
        );
    let mut buffer = MemBuffer::new(scratch);
    let stack = MemStack::new(&mut buffer);
    hessenberg::hessenberg_in_place(
        h.as_mut(),
        reflectors.as_mut(),
        Par::Seq,
        stack,
        Default::default(),
    );
    let z = want_z.then(|| {
        let mut z = padded::identity(n, n);
        householder::apply_block_householder_sequence_on_the_right_in_place_with_conj(
            h.as_ref().submatrix(1, 0, n - 1, n - 1),
            reflectors.as_ref(),
            Conj::No,
            z.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
            Par::Seq,
            stack,
        );
        Dense::from_mat(z.as_ref())
    });
    // Below the subdiagonal h holds the reflectors' vectors.
    for j in 0..n {
        for i in j + 2..n {
            h[(i, j)] = 0.0;
        }
    }
    (Dense::from_mat(h.as_ref()), z)
}

/// Reduces `h` to upper Hessenberg form by Householder similarities, accumulating them in `z`.
fn hessenberg_reduce(h: &mut Dense, mut z: Option<&mut Dense>) {
    let n = h.nrows();
    if n < 3 {
        return;
    }
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 0..n - 2 {
        let len = n - k - 1;
        let alpha = h[(k + 1, k)];
        for (t, slot) in v[1..len].iter_mut().enumerate() {
            *slot = h[(k + 2 + t, k)];
        }
        let (beta, tau) = householder(alpha, &mut v[1..len]);
        if tau == 0.0 {
            continue;
        }
        v[0] = 1.0;
        let v = &v[..len];
        // H ← P H P with P = I − τ v vᵀ acting on rows/columns k+1..n. Both products are
        // formed column by column (contiguous memory): the left one as one dot product per
        // column, the right one as w = H v accumulated from columns, then a rank-1 update.
        for col in h.columns_from_mut(k) {
            let part = &mut col[k + 1..k + 1 + len];
            let s = tau * dot(part, v);
            axpy(part, -s, v);
        }
        apply_reflector_right(h, k + 1, v, tau, &mut w);
        if let Some(z) = z.as_deref_mut() {
            apply_reflector_right(z, k + 1, v, tau, &mut w);
        }
        h[(k + 1, k)] = beta;
        for i in k + 2..n {
            h[(i, k)] = 0.0;
        }
    }
}

/// M ← M (I − τ v vᵀ) on the columns `first..first + v.len()` (all rows); `w` is workspace of
/// M's row count.
fn apply_reflector_right(m: &mut Dense, first: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    w.fill(0.0);
    for (t, &vt) in v.iter().enumerate() {
        axpy(w, vt, m.col(first + t));
    }
    for (t, &vt) in v.iter().enumerate() {
        let [col] = m.cols_mut::<1>(first + t);
        axpy(col, -tau * vt, w);
    }
}

/// Applies the plane rotation [c s; −s c] to rows `r1`, `r2` of `m`, columns `cols`.
pub(crate) fn rotate_rows(
    m: &mut Dense,
    r1: usize,
    r2: usize,
    cols: std::ops::Range<usize>,
    c: f64,
    s: f64,
) {
    for j in cols {
        let (x, y) = (m[(r1, j)], m[(r2, j)]);
        m[(r1, j)] = c * x + s * y;
        m[(r2, j)] = c * y - s * x;
    }
}

/// Applies the plane rotation to columns `c1`, `c2` of `m`, rows `rows` (M ← M Gᵀ).
pub(crate) fn rotate_cols(
    m: &mut Dense,
    c1: usize,
    c2: usize,
    rows: std::ops::Range<usize>,
    c: f64,
    s: f64,
) {
    for i in rows {
        let (x, y) = (m[(i, c1)], m[(i, c2)]);
        m[(i, c1)] = c * x + s * y;
        m[(i, c2)] = c * y - s * x;
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix (LAPACK `dlahqr`, wantt = wantz = true);
/// from [`super::multishift::MULTISHIFT_FROM`] on, the multishift QR of [`super::multishift`].
fn hessenberg_qr(h: &mut Dense, z: Option<&mut Dense>) -> Result<()> {
    let n = h.nrows();
    if n >= super::multishift::MULTISHIFT_FROM {
        super::multishift::multishift_qr(h, z)
    } else if n > 0 {
        hessenberg_qr_range(h, z, 0, n - 1)
    } else {
        Ok(())
    }
}

/// The second half of the Ahues–Tisseur deflation test for H[k, k−1] of size `sub` (`dlahqr`),
/// once `sub` ≤ ε(|H[k−1, k−1]| + |H[k, k]|).
pub(crate) fn negligible_by_ahues_tisseur(h: &Dense, k: usize, sub: f64, smlnum: f64) -> bool {
    let ulp = f64::EPSILON;
    let ab = sub.max(h[(k - 1, k)].abs());
    let ba = sub.min(h[(k - 1, k)].abs());
    let diff = (h[(k - 1, k - 1)] - h[(k, k)]).abs();
    let aa = h[(k, k)].abs().max(diff);
    let bb = h[(k, k)].abs().min(diff);
    let s = aa + ab;
    ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s)))
}

/// The largest entry of the active block `ilo..=ihi` of `h`: a subdiagonal entry below ε² times
/// it is a perturbation far inside the iteration's backward error ε‖H‖, and is set to zero even
/// where the relative (Ahues–Tisseur) test would keep it. That test compares it with the two
/// diagonal entries beside it, which for a block whose eigenvalues come from its off-diagonal
/// entries (±i from [[0, 1], [−1, 0]]) are themselves at rounding level: a Hamiltonian of CAREX
/// 2.8 (ε = 10⁻¹⁰) kept a subdiagonal of 2.6·10⁻¹⁷² between two such blocks for 300 sweeps and
/// was refused as not converging (LAPACK's `dhseqr` retries such a failure with `dlaqr0`).
pub(crate) fn negligible_scale(h: &Dense, ilo: usize, ihi: usize) -> f64 {
    let mut largest = 0.0f64;
    for j in ilo..=ihi {
        for i in ilo..=(j + 1).min(ihi) {
            largest = largest.max(h[(i, j)].abs());
        }
    }
    largest
}

/// [`hessenberg_qr`]'s double-shift iteration (`dlahqr`) on the active block `ilo..=ihi` of an
/// upper Hessenberg matrix whose subdiagonal entries at `ilo` and `ihi + 1` are zero: the
/// transformations are applied to all of `h` (the full Schur form) and `z`.
///
/// Compiled for the widest vectors this CPU has (`pulp`'s dispatch, AVX2 on most x86-64): the
/// reflectors' column updates ([`reflect3_simd`]) then run four entries at a time, with the
/// same operations per entry as on the baseline, so the same bits.
pub(crate) fn hessenberg_qr_range(
    h: &mut Dense,
    z: Option<&mut Dense>,
    ilo: usize,
    ihi: usize,
) -> Result<()> {
    pulp::Arch::new().dispatch(DoubleShiftQr { h, z, ilo, ihi })
}

/// The arguments of [`hessenberg_qr_range`], for `pulp`'s dispatch.
struct DoubleShiftQr<'a> {
    h: &'a mut Dense,
    z: Option<&'a mut Dense>,
    ilo: usize,
    ihi: usize,
}

impl pulp::WithSimd for DoubleShiftQr<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Result<()> {
        double_shift_qr(simd, self.h, self.z, self.ilo, self.ihi)
    }
}

/// The body of [`hessenberg_qr_range`], inlined into each instruction set's copy.
#[inline(always)]
fn double_shift_qr<S: pulp::Simd>(
    simd: S,
    h: &mut Dense,
    mut z: Option<&mut Dense>,
    ilo: usize,
    ihi: usize,
) -> Result<()> {
    let n = h.nrows();
    for j in ilo..(ihi + 1).saturating_sub(3) {
        h[(j + 2, j)] = 0.0;
        h[(j + 3, j)] = 0.0;
    }
    if ihi >= ilo + 2 {
        h[(ihi, ihi - 2)] = 0.0;
    }
    const KEXSH: usize = 10;
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let negligible = smlnum.max(ulp * ulp * negligible_scale(h, ilo, ihi));
    let itmax = 30 * (ihi + 1 - ilo).max(10);
    let mut kdefl = 0usize;
    let mut i = ihi as isize;
    while i >= ilo as isize {
        let iu = i as usize;
        let mut l = ilo;
        let mut converged = false;
        for _its in 0..=itmax {
            // Look for a single small subdiagonal element (Ahues & Tisseur criterion).
            let mut k = iu;
            while k > l {
                let hkk1 = h[(k, k - 1)].abs();
                if hkk1 <= negligible {
                    break;
                }
                let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[(k + 1, k)].abs();
                    }
                }
                if hkk1 <= ulp * tst && negligible_by_ahues_tisseur(h, k, hkk1, smlnum) {
                    break;
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[(l, l - 1)] = 0.0;
            }
            if l + 1 >= iu {
                converged = true;
                break;
            }
            kdefl += 1;
            let (h11, h12, h21, h22);
            if kdefl % (2 * KEXSH) == 0 {
                let s = h[(iu, iu - 1)].abs() + h[(iu - 1, iu - 2)].abs();
                h11 = 0.75 * s + h[(iu, iu)];
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % KEXSH == 0 {
                let s = h[(l + 1, l)].abs() + h[(l + 2, l + 1)].abs();
                h11 = 0.75 * s + h[(l, l)];
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[(iu - 1, iu - 1)];
                h21 = h[(iu, iu - 1)];
                h12 = h[(iu - 1, iu)];
                h22 = h[(iu, iu)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                rt1r = 0.0;
                rt1i = 0.0;
                rt2r = 0.0;
                rt2i = 0.0;
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    let a1 = tr + rtdisc;
                    let a2 = tr - rtdisc;
                    let pick = if (a1 - h22).abs() <= (a2 - h22).abs() {
                        a1
                    } else {
                        a2
                    };
                    rt1r = pick * s;
                    rt2r = rt1r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }
            // Look for two consecutive small subdiagonal elements.
            let mut v = [0.0f64; 3];
            let mut m = iu - 2;
            loop {
                let h21s = h[(m + 1, m)];
                let s = (h[(m, m)] - rt2r).abs() + rt2i.abs() + h21s.abs();
                let h21s = h21s / s;
                v[0] = h21s * h[(m, m + 1)] + (h[(m, m)] - rt1r) * ((h[(m, m)] - rt2r) / s)
                    - rt1i * (rt2i / s);
                v[1] = h21s * (h[(m, m)] + h[(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v[0] /= s;
                v[1] /= s;
                v[2] /= s;
                if m == l {
                    break;
                }
                let h00 = h[(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = v[0].abs()
                    * (h[(m - 1, m - 1)].abs() + h[(m, m)].abs() + h[(m + 1, m + 1)].abs());
                if h00 <= ulp * h01 {
                    break;
                }
                m -= 1;
            }
            // Double-shift QR sweep.
            for k in m..iu {
                let nr = 3.min(iu - k + 1);
                if k > m {
                    for (t, vt) in v.iter_mut().enumerate().take(nr) {
                        *vt = h[(k + t, k - 1)];
                    }
                }
                let (beta, t1) = householder(v[0], &mut v[1..nr]);
                v[0] = beta;
                if k > m {
                    h[(k, k - 1)] = beta;
                    h[(k + 1, k - 1)] = 0.0;
                    if k + 2 < iu + 1 && k < iu - 1 {
                        h[(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    h[(k, k - 1)] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    // Rows k..k+3 of columns k..n: three adjacent entries of each column.
                    for col in h.columns_from_mut(k) {
                        let x = &mut col[k..k + 3];
                        let sum = x[0] + v2 * x[1] + v3 * x[2];
                        x[0] -= sum * t1;
                        x[1] -= sum * t2;
                        x[2] -= sum * t3;
                    }
                    let rows = (k + 3).min(iu) + 1;
                    let [c0, c1, c2] = h.cols_mut::<3>(k);
                    reflect3_simd(
                        simd,
                        [&mut c0[..rows], &mut c1[..rows], &mut c2[..rows]],
                        v2,
                        v3,
                        [t1, t2, t3],
                    );
                    if let Some(z) = z.as_deref_mut() {
                        let [c0, c1, c2] = z.cols_mut::<3>(k);
                        reflect3_simd(simd, [c0, c1, c2], v2, v3, [t1, t2, t3]);
                    }
                } else if nr == 2 {
                    for col in h.columns_from_mut(k) {
                        let x = &mut col[k..k + 2];
                        let sum = x[0] + v2 * x[1];
                        x[0] -= sum * t1;
                        x[1] -= sum * t2;
                    }
                    let [c0, c1] = h.cols_mut::<2>(k);
                    reflect2_simd(simd, [&mut c0[..=iu], &mut c1[..=iu]], v2, [t1, t2]);
                    if let Some(z) = z.as_deref_mut() {
                        let [c0, c1] = z.cols_mut::<2>(k);
                        reflect2_simd(simd, [c0, c1], v2, [t1, t2]);
                    }
                }
            }
        }
        if !converged {
            return Err(Error::NoConvergence {
                algorithm: "real Schur (Francis double-shift QR)",
                iterations: itmax,
            });
        }
        if l + 1 == iu {
            standardize_block(h, z.as_deref_mut(), l);
        }
        kdefl = 0;
        i = l as isize - 1;
    }
    Ok(())
}

/// Applies a 3-element reflector from the right to three columns (one row at a time).
#[inline(always)]
fn reflect3(c0: &mut [f64], c1: &mut [f64], c2: &mut [f64], v2: f64, v3: f64, t: [f64; 3]) {
    for ((a, b), c) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
        let sum = *a + v2 * *b + v3 * *c;
        *a -= sum * t[0];
        *b -= sum * t[1];
        *c -= sum * t[2];
    }
}

/// [`reflect3`] on `S`'s vectors, the remainder entry by entry. Explicit vectors, because the
/// compiler's own vectorisation of [`reflect3`] guards itself with a run-time test that the
/// three columns do not overlap, and inside the multishift sweep that test failed on every call
/// (perf: the scalar loop took half of `multishift_qr`'s time at n = 400). Every entry sees the
/// operations of [`reflect3`] in its order, so the bits are the same.
#[inline(always)]
pub(crate) fn reflect3_simd<S: pulp::Simd>(
    simd: S,
    [c0, c1, c2]: [&mut [f64]; 3],
    v2: f64,
    v3: f64,
    t: [f64; 3],
) {
    let (head0, tail0) = S::as_mut_simd_f64s(c0);
    let (head1, tail1) = S::as_mut_simd_f64s(c1);
    let (head2, tail2) = S::as_mut_simd_f64s(c2);
    let (v2s, v3s) = (simd.splat_f64s(v2), simd.splat_f64s(v3));
    let ts = t.map(|t| simd.splat_f64s(t));
    for ((a, b), c) in head0.iter_mut().zip(head1.iter_mut()).zip(head2.iter_mut()) {
        let sum = simd.add_f64s(
            simd.add_f64s(*a, simd.mul_f64s(v2s, *b)),
            simd.mul_f64s(v3s, *c),
        );
        *a = simd.sub_f64s(*a, simd.mul_f64s(sum, ts[0]));
        *b = simd.sub_f64s(*b, simd.mul_f64s(sum, ts[1]));
        *c = simd.sub_f64s(*c, simd.mul_f64s(sum, ts[2]));
    }
    reflect3(tail0, tail1, tail2, v2, v3, t);
}

/// [`reflect2`] on `S`'s vectors (see [`reflect3_simd`]).
#[inline(always)]
pub(crate) fn reflect2_simd<S: pulp::Simd>(
    simd: S,
    [c0, c1]: [&mut [f64]; 2],
    v2: f64,
    t: [f64; 2],
) {
    let (head0, tail0) = S::as_mut_simd_f64s(c0);
    let (head1, tail1) = S::as_mut_simd_f64s(c1);
    let v2s = simd.splat_f64s(v2);
    let ts = t.map(|t| simd.splat_f64s(t));
    for (a, b) in head0.iter_mut().zip(head1.iter_mut()) {
        let sum = simd.add_f64s(*a, simd.mul_f64s(v2s, *b));
        *a = simd.sub_f64s(*a, simd.mul_f64s(sum, ts[0]));
        *b = simd.sub_f64s(*b, simd.mul_f64s(sum, ts[1]));
    }
    reflect2(tail0, tail1, v2, t);
}

/// Applies a 2-element reflector from the right to two columns.
#[inline(always)]
fn reflect2(c0: &mut [f64], c1: &mut [f64], v2: f64, t: [f64; 2]) {
    for (a, b) in c0.iter_mut().zip(c1.iter_mut()) {
        let sum = *a + v2 * *b;
        *a -= sum * t[0];
        *b -= sum * t[1];
    }
}

/// Brings the 2×2 diagonal block at rows/columns (k, k+1) of `t` to standard form by a rotation
/// (LAPACK `dlanv2`), applying it to the rest of `t` and to `z`. A block with real eigenvalues
/// becomes upper triangular (its subdiagonal exactly zero).
pub(crate) fn standardize_block(t: &mut Dense, z: Option<&mut Dense>, k: usize) {
    let n = t.nrows();
    let (a, b, c, d, cs, sn) = lanv2(t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
    t[(k, k)] = a;
    t[(k, k + 1)] = b;
    t[(k + 1, k)] = c;
    t[(k + 1, k + 1)] = d;
    rotate_rows(t, k, k + 1, k + 2..n, cs, sn);
    rotate_cols(t, k, k + 1, 0..k, cs, sn);
    if let Some(z) = z {
        rotate_cols(z, k, k + 1, 0..n, cs, sn);
    }
}

/// LAPACK `dlanv2`: Schur factorisation of a real 2×2 matrix in standard form.
/// Returns (a, b, c, d, cs, sn) with [a b; c d]_old = [cs −sn; sn cs] [a b; c d]_new [cs sn; −sn cs].
/// (Inlined, as [`householder`], for the small fast paths' eigenvalues.)
#[allow(clippy::many_single_char_names)]
#[inline(always)]
pub(crate) fn lanv2(
    mut a: f64,
    mut b: f64,
    mut c: f64,
    mut d: f64,
) -> (f64, f64, f64, f64, f64, f64) {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    let (mut cs, mut sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
        cs = 1.0;
        sn = 0.0;
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut zz = (p / scale) * p + (bcmax / scale) * bcmis;
        if zz >= MULTPL * eps {
            // Real eigenvalues: compute a and d.
            zz = p + (scale.sqrt() * zz.sqrt()).copysign(p);
            a = d + zz;
            d -= (bcmax / zz) * bcmis;
            let tau = hypot(c, zz);
            cs = zz / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or nearly equal real eigenvalues: make the diagonal equal.
            let sigma = b + c;
            let tau = hypot(sigma, temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * if sigma >= 0.0 { 1.0 } else { -1.0 };
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues: reduce to upper triangular form.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    (a, b, c, d, cs, sn)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn check(a: &Mat<f64>) {
        let s = real_schur(a.as_ref()).unwrap();
        let n = a.nrows();
        let recon = &s.z * &s.t * s.z.transpose();
        let scale = crate::linalg::norm_fro(a.as_ref()).max(1.0);
        assert!((&recon - a).norm_l2() <= 50.0 * n as f64 * f64::EPSILON * scale);
        let orth = s.z.transpose() * &s.z - padded::identity(n, n);
        assert!(orth.norm_l2() <= 50.0 * n as f64 * f64::EPSILON);
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(s.t[(i, j)], 0.0);
            }
        }
        for j in 0..n.saturating_sub(1) {
            if s.t[(j + 1, j)] != 0.0 {
                assert_eq!(s.t[(j, j)], s.t[(j + 1, j + 1)]);
                assert!(s.t[(j, j + 1)] * s.t[(j + 1, j)] < 0.0);
                if j + 2 < n {
                    assert_eq!(s.t[(j + 2, j + 1)], 0.0);
                }
            }
        }
    }

    #[test]
    fn companion_and_random_like_matrices() {
        let a = padded::from_fn(7, 7, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 }
        });
        check(&a);
        let mut c = padded::zeros(5, 5);
        for i in 1..5 {
            c[(i, i - 1)] = 1.0;
        }
        for j in 0..5 {
            c[(0, j)] = -[5.0, 10.0, 10.0, 5.0, 1.0][j];
        }
        check(&c); // (s+1)^5: a defective eigenvalue
    }

    /// A seeded upper Hessenberg matrix with entries in (−½, ½) (xorshift64).
    pub(crate) fn random_hessenberg(n: usize, seed: u64) -> Dense {
        let mut state = seed;
        let mut h = Dense::zeros(n, n);
        for j in 0..n {
            for i in 0..n.min(j + 2) {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                h[(i, j)] = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
        }
        h
    }

    /// The bits of a matrix, for comparisons that must be exact.
    pub(crate) fn bits(m: &Dense) -> Vec<u64> {
        m.as_mat_ref()
            .col_iter()
            .flat_map(|c| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .collect()
    }

    #[test]
    fn the_double_shift_iteration_gives_the_same_bits_on_every_instruction_set() {
        // The dispatched copy (AVX2 on most x86-64) against the scalar one: the vectors must not
        // change the rounding.
        for (n, seed) in [(7, 1), (40, 2), (73, 3)] {
            let (mut h_best, mut z_best) = (random_hessenberg(n, seed), Dense::identity(n));
            let (mut h_scalar, mut z_scalar) = (h_best.clone(), z_best.clone());
            hessenberg_qr_range(&mut h_best, Some(&mut z_best), 0, n - 1).unwrap();
            double_shift_qr(
                pulp::Scalar::new(),
                &mut h_scalar,
                Some(&mut z_scalar),
                0,
                n - 1,
            )
            .unwrap();
            assert_eq!(bits(&h_best), bits(&h_scalar), "T, n = {n}");
            assert_eq!(bits(&z_best), bits(&z_scalar), "Z, n = {n}");
        }
    }

    #[test]
    fn trivial_sizes() {
        check(&padded::zeros(0, 0));
        check(&padded::from_fn(1, 1, |_, _| 3.0));
        check(&padded::from_fn(2, 2, |i, j| {
            [[0.0, 1.0], [-1.0, 0.0]][i][j]
        }));
        check(&padded::from_fn(2, 2, |i, j| {
            [[1.0, 1.0], [0.0, 1.0]][i][j]
        }));
    }
}
