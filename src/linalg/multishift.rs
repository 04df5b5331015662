//! Small-bulge multishift QR with aggressive early deflation, for the real Schur form of large
//! upper Hessenberg matrices.
//!
//! The double-shift iteration of [`super::schur`] (`dlahqr`) applies each 3×3 reflector to whole
//! rows and columns as it goes: level-2 work that streams the matrix through memory once per
//! bulge step. From [`MULTISHIFT_FROM`] on, as LAPACK's `dhseqr`/`dlaqr0` (Braman, Byers &
//! Mathias, "The multishift QR algorithm", SIAM J. Matrix Anal. Appl. 23 (2002), parts I and II):
//!
//! * **Aggressive early deflation** (`dlaqr3`): the trailing w×w window is reduced to Schur form
//!   T = VᵀH₂₂V; the spike s·V(1, :) that this creates next to it tells which of T's eigenvalues
//!   are converged (|s·vⱼ| negligible against the block), however large the subdiagonal. Those
//!   are deflated, the others moved to the top of the window and the rest returned to
//!   Hessenberg form — and become the shifts of the next sweep.
//! * **A chain of bulges** (`dlaqr5`): ns/2 double-shift bulges, three rows apart, are chased
//!   down together. Inside a window that follows the chain, every reflector is applied at once
//!   and accumulated into an orthogonal U; the rest of the rows and columns (and Z) receive U in
//!   one matrix product per window.
//!
//! The transformations are the same orthogonal similarities as in the double-shift method, so
//! the computed T and Z are backward stable in the same sense.

use super::dense::Dense;
use super::reorder::swap_blocks;
use super::schur::{
    householder, negligible_by_ahues_tisseur, quasi_triangular_eigenvalues, reflect2_simd,
    reflect3_simd,
};
use crate::error::{Error, Result};
use faer::linalg::matmul::matmul;
use faer::{Accum, Par};
use num_complex::Complex64;

/// Order from which the Schur form uses the multishift iteration. Measured on this project's
/// machine (instructions, random Gaussian matrices, against the double-shift iteration):
/// +4 % at n = 100, −7 % at 150, −20 % at 200, −37 % at 300; timings follow, by more at large
/// n, where the chase's windows stay in cache and the double-shift sweeps do not.
pub(crate) const MULTISHIFT_FROM: usize = 150;
/// Active blocks below this order (LAPACK's NMIN) are finished by the double-shift iteration.
const DOUBLE_SHIFT_BELOW: usize = 75;

/// Sweeps without a deflation after which exceptional shifts are used (LAPACK's KEXSH).
const EXCEPTIONAL_EVERY: usize = 6;
/// Sweeps without a deflation after which the deflation window is doubled (LAPACK's KEXNW).
const WIDEN_WINDOW_AFTER: usize = 5;
/// Percentage of the window whose deflation makes the next sweep unnecessary (LAPACK's NIBBLE).
const NIBBLE: usize = 14;

/// Shifts per sweep for an active block of order `nh` (LAPACK `iparmq`, ISPEC = 15).
fn shift_count(nh: usize) -> usize {
    let ns = match nh {
        0..=29 => 2,
        30..=59 => 4,
        60..=149 => 10,
        150..=589 => (nh / (nh as f64).log2().round() as usize).max(10),
        590..=2999 => 64,
        3000..=5999 => 128,
        _ => 256,
    };
    (ns - ns % 2).max(2)
}

/// The deflation window for an active block of order `nh` (`iparmq`, ISPEC = 13).
fn window_size(nh: usize) -> usize {
    let ns = shift_count(nh);
    if nh <= 500 {
        ns
    } else {
        3 * ns / 2
    }
}

/// Reduces the upper Hessenberg `h` to real Schur form in standard form, accumulating the
/// transformations in `z`.
///
/// # Errors
/// [`Error::NoConvergence`] after 30·max(10, n) sweeps (LAPACK's limit; not observed).
pub(crate) fn multishift_qr(h: &mut Dense, mut z: Option<&mut Dense>) -> Result<()> {
    let n = h.nrows();
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut kbot = n as isize - 1;
    let mut since_deflation = 1usize;
    let mut window = window_size(n);
    for _ in 0..itmax {
        if kbot < 0 {
            return Ok(());
        }
        let bottom = kbot as usize;
        let negligible = smlnum.max(ulp * ulp * super::schur::negligible_scale(h, 0, bottom));
        let top = split_negligible(h, bottom, negligible, ulp);
        let nh = bottom + 1 - top;
        if nh < DOUBLE_SHIFT_BELOW {
            super::schur::hessenberg_qr_range(h, z.as_deref_mut(), top, bottom)?;
            kbot = top as isize - 1;
            since_deflation = 1;
            continue;
        }
        let widest = (n - 1) / 3;
        window = if since_deflation < WIDEN_WINDOW_AFTER {
            window_size(n)
        } else {
            2 * window
        }
        .min(nh)
        .min(widest);
        let deflation = deflate_window(h, z.as_deref_mut(), top, bottom, window, smlnum);
        kbot -= deflation.deflated as isize;
        if deflation.deflated > 0 {
            since_deflation = 1;
        } else {
            since_deflation += 1;
        }
        let remaining = kbot + 1 - top as isize;
        let sweep_due = deflation.deflated == 0
            || (100 * deflation.deflated <= window * NIBBLE
                && remaining > DOUBLE_SHIFT_BELOW.min(widest) as isize);
        if !sweep_due || remaining < 3 {
            continue;
        }
        let bottom = kbot as usize;
        let wanted = shift_count(n).min(bottom - top).max(2);
        let pairs = if since_deflation % EXCEPTIONAL_EVERY == 0 {
            exceptional_shifts(h, top, bottom, wanted)
        } else {
            shift_pairs(h, top, bottom, wanted, &deflation.shifts)
                .unwrap_or_else(|| exceptional_shifts(h, top, bottom, wanted))
        };
        sweep(h, z.as_deref_mut(), top, bottom, &pairs);
    }
    Err(Error::NoConvergence {
        algorithm: "real Schur (multishift QR)",
        iterations: itmax,
    })
}

/// Sets the negligible subdiagonal entries of the block ending at `bottom` to zero (below
/// `negligible`, or by Ahues & Tisseur's test, as in `dlahqr`) and returns the first row of the
/// active block.
fn split_negligible(h: &mut Dense, bottom: usize, negligible: f64, ulp: f64) -> usize {
    let smlnum = negligible;
    let mut k = bottom;
    while k > 0 {
        let sub = h[(k, k - 1)].abs();
        if sub == 0.0 {
            return k;
        }
        let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
        if tst == 0.0 {
            if k >= 2 {
                tst += h[(k - 1, k - 2)].abs();
            }
            if k < bottom {
                tst += h[(k + 1, k)].abs();
            }
        }
        if sub <= smlnum || (sub <= ulp * tst && negligible_by_ahues_tisseur(h, k, sub, smlnum)) {
            h[(k, k - 1)] = 0.0;
            return k;
        }
        k -= 1;
    }
    0
}

/// What an aggressive early deflation achieved: how many eigenvalues it deflated at the bottom
/// of the block, and the window's other eigenvalues (top to bottom), the next sweep's shifts.
struct Deflation {
    deflated: usize,
    shifts: Vec<Complex64>,
}

/// Aggressive early deflation (`dlaqr3`) on the trailing window of order `nw` of the active
/// block `top..=bottom`.
fn deflate_window(
    h: &mut Dense,
    z: Option<&mut Dense>,
    top: usize,
    bottom: usize,
    nw: usize,
    smlnum: f64,
) -> Deflation {
    let ulp = f64::EPSILON;
    let jw = nw.min(bottom + 1 - top);
    let kwtop = bottom + 1 - jw;
    let s = if kwtop == top {
        0.0
    } else {
        h[(kwtop, kwtop - 1)]
    };
    let mut t = Dense::zeros(jw, jw);
    for j in 0..jw {
        for i in 0..=(j + 1).min(jw - 1) {
            t[(i, j)] = h[(kwtop + i, kwtop + j)];
        }
    }
    let mut v = Dense::identity(jw);
    if super::schur::hessenberg_qr_range(&mut t, Some(&mut v), 0, jw - 1).is_err() {
        // The window's own iteration failed (LAPACK's INFQR > 0): no deflation, no shifts.
        return Deflation {
            deflated: 0,
            shifts: Vec::new(),
        };
    }
    // Test the blocks from the bottom: a converged one stays there, the others move up.
    let mut undeflated = jw;
    let mut confirmed = 0;
    while confirmed < undeflated {
        let pair = undeflated >= 2 && t[(undeflated - 1, undeflated - 2)] != 0.0;
        let size = if pair { 2 } else { 1 };
        let k = undeflated - size;
        let mut magnitude = t[(undeflated - 1, undeflated - 1)].abs();
        if pair {
            magnitude += t[(k + 1, k)].abs().sqrt() * t[(k, k + 1)].abs().sqrt();
        }
        if magnitude == 0.0 {
            magnitude = s.abs();
        }
        let spike = (k..undeflated)
            .map(|c| (s * v[(0, c)]).abs())
            .fold(0.0f64, f64::max);
        if spike <= smlnum.max(ulp * magnitude) {
            undeflated -= size;
        } else if move_block_up(&mut t, &mut v, k, size, confirmed) {
            confirmed += if confirmed + 1 < jw && t[(confirmed + 1, confirmed)] != 0.0 {
                2
            } else {
                1
            };
        } else {
            // A swap refused (eigenvalues too close to separate): keep the rest undeflated.
            break;
        }
    }
    let t_view = t.as_mat_ref();
    let shifts = quasi_triangular_eigenvalues(t_view.submatrix(0, 0, undeflated, undeflated));
    let deflated = jw - undeflated;
    let s = if undeflated == 0 { 0.0 } else { s };
    if deflated == 0 && s != 0.0 {
        // Nothing converged: H is left as it was; the window's eigenvalues serve as shifts.
        return Deflation { deflated, shifts };
    }
    if undeflated > 1 && s != 0.0 {
        restore_hessenberg(&mut t, &mut v, undeflated);
    }
    if kwtop > top {
        h[(kwtop, kwtop - 1)] = s * v[(0, 0)];
    }
    for j in 0..jw {
        for i in 0..jw {
            h[(kwtop + i, kwtop + j)] = if i <= j + 1 { t[(i, j)] } else { 0.0 };
        }
    }
    apply_outside(h, z, kwtop, bottom, &v);
    Deflation { deflated, shifts }
}

/// Moves the diagonal block of `size` at row `from` of the Schur form (t, v) up to row `to`
/// by adjacent swaps; false if a swap is refused or splits the block (the form stays valid).
fn move_block_up(t: &mut Dense, v: &mut Dense, from: usize, size: usize, to: usize) -> bool {
    let mut at = from;
    while at > to {
        let above = if at >= to + 2 && t[(at - 1, at - 2)] != 0.0 {
            2
        } else {
            1
        };
        if swap_blocks(t, v, at - above, above, size).is_err() {
            return false;
        }
        at -= above;
        let still_pair = at + 1 < t.nrows() && t[(at + 1, at)] != 0.0;
        if (size == 2) != still_pair {
            return false;
        }
    }
    true
}

/// After a deflation: the spike s·V(1, 1..ns) of the undeflated part reflected onto its first
/// entry, and the leading ns×ns block of T returned to Hessenberg form, every transformation
/// applied to T's first ns rows and accumulated in V (`dlaqr3` with `dlarfg`, `dgehrd`).
fn restore_hessenberg(t: &mut Dense, v: &mut Dense, ns: usize) {
    let jw = t.nrows();
    let mut u: Vec<f64> = (0..ns).map(|c| v[(0, c)]).collect();
    let (_, tau) = householder(u[0], &mut u[1..]);
    u[0] = 1.0;
    for j in 0..jw {
        for i in (j + 2)..jw {
            t[(i, j)] = 0.0;
        }
    }
    reflect(t, v, &u, tau, 0, ns);
    let mut u = vec![0.0; ns];
    for k in 0..ns.saturating_sub(2) {
        let len = ns - k - 1;
        let alpha = t[(k + 1, k)];
        for (offset, slot) in u[1..len].iter_mut().enumerate() {
            *slot = t[(k + 2 + offset, k)];
        }
        let (beta, tau) = householder(alpha, &mut u[1..len]);
        u[0] = 1.0;
        reflect(t, v, &u[..len], tau, k + 1, ns);
        t[(k + 1, k)] = beta;
        for i in k + 2..ns {
            t[(i, k)] = 0.0;
        }
    }
}

/// T ← PTP and V ← VP for the reflector P = I − τuuᵀ on indices `first..first + u.len()`:
/// from the left on T's columns `first..`, from the right on T's rows `..rows` (below them the
/// columns are zero) and on all of V's. Column `first − 1` is left to the caller.
fn reflect(t: &mut Dense, v: &mut Dense, u: &[f64], tau: f64, first: usize, rows: usize) {
    if tau == 0.0 {
        return;
    }
    let jw = t.nrows();
    for j in first..jw {
        let s = tau * (0..u.len()).map(|r| u[r] * t[(first + r, j)]).sum::<f64>();
        for (r, &ur) in u.iter().enumerate() {
            t[(first + r, j)] -= s * ur;
        }
    }
    right_reflect(t, u, tau, first, rows);
    right_reflect(v, u, tau, first, jw);
}

/// M ← M(I − τuuᵀ) on M's columns `first..first + u.len()`, rows `..rows`.
fn right_reflect(m: &mut Dense, u: &[f64], tau: f64, first: usize, rows: usize) {
    if tau == 0.0 {
        return;
    }
    for i in 0..rows {
        let s: f64 = u
            .iter()
            .enumerate()
            .map(|(c, &uc)| uc * m[(i, first + c)])
            .sum::<f64>()
            * tau;
        for (c, &uc) in u.iter().enumerate() {
            m[(i, first + c)] -= s * uc;
        }
    }
}

/// Applies the window's orthogonal U (rows and columns `lo..=hi`) to the rest of the Schur form:
/// H[..lo, lo..=hi] ← H·U, H[lo..=hi, hi+1..] ← UᵀH, Z[:, lo..=hi] ← Z·U.
fn apply_outside(h: &mut Dense, z: Option<&mut Dense>, lo: usize, hi: usize, u: &Dense) {
    let n = h.nrows();
    let u = u.as_mat_ref();
    if lo > 0 {
        multiply_block(h, 0..lo, lo..hi + 1, u, Side::Right);
    }
    if hi + 1 < n {
        multiply_block(h, lo..hi + 1, hi + 1..n, u, Side::Left);
    }
    if let Some(z) = z {
        let rows = z.nrows();
        multiply_block(z, 0..rows, lo..hi + 1, u, Side::Right);
    }
}

/// Which side of a block its orthogonal factor multiplies.
#[derive(Clone, Copy)]
enum Side {
    /// M ← M·U
    Right,
    /// M ← Uᵀ·M
    Left,
}

/// `m[rows, cols]` ← `m[rows, cols]`·U or Uᵀ·`m[rows, cols]` (through a copy: the product
/// overwrites its operand).
fn multiply_block(
    m: &mut Dense,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    u: faer::MatRef<'_, f64>,
    side: Side,
) {
    let block = copy_block(m, rows.clone(), cols.clone());
    let (lhs, rhs) = match side {
        Side::Right => (block.as_mat_ref(), u),
        Side::Left => (u.transpose(), block.as_mat_ref()),
    };
    let mut view = m.as_mat_mut();
    matmul(
        view.as_mut()
            .submatrix_mut(rows.start, cols.start, rows.len(), cols.len()),
        Accum::Replace,
        lhs,
        rhs,
        1.0,
        Par::Seq,
    );
}

/// A copy of `m[rows, cols]` (the operand of a product that overwrites it).
fn copy_block(m: &Dense, rows: std::ops::Range<usize>, cols: std::ops::Range<usize>) -> Dense {
    let mut out = Dense::zeros(rows.len(), cols.len());
    for (j, c) in cols.enumerate() {
        let [dst] = out.cols_mut::<1>(j);
        dst.copy_from_slice(&m.col(c)[rows.clone()]);
    }
    out
}

/// A bulge's two shifts: a complex-conjugate pair or two real shifts.
type ShiftPair = [Complex64; 2];

/// Up to `wanted` shifts as pairs: the bottom-most of `from_window` (AED's undeflated
/// eigenvalues), or, when it has too few, the eigenvalues of the block's trailing
/// `wanted`×`wanted` submatrix; largest first (LAPACK sorts them so). `None` if no shift could
/// be found.
fn shift_pairs(
    h: &Dense,
    top: usize,
    bottom: usize,
    wanted: usize,
    from_window: &[Complex64],
) -> Option<Vec<ShiftPair>> {
    let computed;
    let candidates = if from_window.len() > wanted / 2 {
        from_window
    } else {
        let size = wanted.min(bottom + 1 - top);
        let first = bottom + 1 - size;
        let mut trailing = Dense::zeros(size, size);
        for j in 0..size {
            for i in 0..=(j + 1).min(size - 1) {
                trailing[(i, j)] = h[(first + i, first + j)];
            }
        }
        super::schur::hessenberg_qr_range(&mut trailing, None, 0, size - 1).ok()?;
        computed = quasi_triangular_eigenvalues(trailing.as_mat_ref());
        &computed[..]
    };
    // Whole units from the bottom: a complex pair (listed +im then −im) or one real shift.
    let mut units: Vec<&[Complex64]> = Vec::new();
    let mut i = 0;
    while i < candidates.len() {
        let width = if candidates[i].im != 0.0 && i + 1 < candidates.len() {
            2
        } else {
            1
        };
        units.push(&candidates[i..i + width]);
        i += width;
    }
    let mut chosen: Vec<Complex64> = Vec::new();
    for unit in units.iter().rev() {
        if chosen.len() + unit.len() <= wanted {
            chosen.extend_from_slice(unit);
        }
    }
    chosen.sort_by(|a, b| (b.re.abs() + b.im.abs()).total_cmp(&(a.re.abs() + a.im.abs())));
    let (complex, real): (Vec<Complex64>, Vec<Complex64>) =
        chosen.into_iter().partition(|s| s.im != 0.0);
    let mut pairs: Vec<ShiftPair> = complex
        .chunks_exact(2)
        .map(|c| [c[0], c[0].conj()])
        .collect();
    pairs.extend(real.chunks_exact(2).map(|c| [c[0], c[1]]));
    if pairs.len() == 1 && pairs[0][0].im == 0.0 {
        // Two real shifts: the one nearer H[bottom, bottom] twice (as `dlaqr0`).
        let corner = h[(bottom, bottom)];
        let near = if (pairs[0][0].re - corner).abs() <= (pairs[0][1].re - corner).abs() {
            pairs[0][0]
        } else {
            pairs[0][1]
        };
        pairs[0] = [near, near];
    }
    (!pairs.is_empty()).then_some(pairs)
}

/// Exceptional shifts (`dlaqr0`): complex pairs 0.75s + H[i, i] ± i·√0.4375·s from the
/// subdiagonal sizes s = |H[i, i−1]| + |H[i−1, i−2]| near the bottom.
fn exceptional_shifts(h: &Dense, top: usize, bottom: usize, wanted: usize) -> Vec<ShiftPair> {
    let mut pairs = Vec::new();
    let mut i = bottom;
    while pairs.len() * 2 < wanted && i >= top + 2 {
        let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
        let re = 0.75 * s + h[(i, i)];
        let im = 0.4375f64.sqrt() * s;
        let shift = Complex64::new(re, im);
        pairs.push([shift, shift.conj()]);
        i -= 2;
    }
    if pairs.is_empty() {
        let shift = Complex64::new(h[(bottom, bottom)], 0.0);
        pairs.push([shift, shift]);
    }
    pairs
}

/// One sweep of a chain of double-shift bulges (one per shift pair, three rows apart) over the
/// active block `top..=bottom` (`dlaqr5`). Bulge j enters at step 3j and sits at row
/// top + step − 3j; its reflectors at one step touch rows and columns disjoint from the other
/// bulges', so all of one step are applied in turn. The chain is chased in windows of
/// `CHUNK` steps: inside the window each reflector is applied at once and accumulated in U,
/// outside it U is applied by matrix products. Compiled for the widest vectors this CPU has, as
/// [`super::schur::hessenberg_qr_range`].
fn sweep(h: &mut Dense, z: Option<&mut Dense>, top: usize, bottom: usize, pairs: &[ShiftPair]) {
    pulp::Arch::new().dispatch(Sweep {
        h,
        z,
        top,
        bottom,
        pairs,
    })
}

/// The arguments of [`sweep`], for `pulp`'s dispatch.
struct Sweep<'a> {
    h: &'a mut Dense,
    z: Option<&'a mut Dense>,
    top: usize,
    bottom: usize,
    pairs: &'a [ShiftPair],
}

impl pulp::WithSimd for Sweep<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        sweep_in(simd, self.h, self.z, self.top, self.bottom, self.pairs)
    }
}

/// The body of [`sweep`], inlined into each instruction set's copy.
#[inline(always)]
fn sweep_in<S: pulp::Simd>(
    simd: S,
    h: &mut Dense,
    mut z: Option<&mut Dense>,
    top: usize,
    bottom: usize,
    pairs: &[ShiftPair],
) {
    let bulges = pairs.len();
    let last_step = bottom - 1 - top + 3 * (bulges - 1);
    let chunk = (3 * bulges).max(12);
    let mut start = 0;
    while start <= last_step {
        let end = (start + chunk).min(last_step + 1);
        // Bulge rows during steps start..end: from the top bulge at the first step to the
        // bottom one at the last; the window adds the column the first reflectors read.
        let k_min = (top as isize + start as isize - 3 * (bulges as isize - 1)).max(top as isize);
        let k_max = (top + end - 1).min(bottom - 1);
        let lo = (k_min as usize).saturating_sub(1).max(top);
        let hi = (k_max + 2).min(bottom);
        let mut u = Dense::identity(hi + 1 - lo);
        let mut u_extent: Vec<(usize, usize)> = (0..hi + 1 - lo).map(|c| (c, c)).collect();
        for step in start..end {
            for (j, pair) in pairs.iter().enumerate() {
                let k = top as isize + step as isize - 3 * j as isize;
                if k < top as isize || k > bottom as isize - 1 {
                    continue;
                }
                let window = Window {
                    lo,
                    hi,
                    top,
                    bottom,
                };
                chase(simd, h, (&mut u, &mut u_extent), k as usize, window, pair);
            }
        }
        apply_outside(h, z.as_deref_mut(), lo, hi, &u);
        start = end;
    }
}

/// Where a bulge step works: the active block `top..=bottom` and, inside it, the rows and
/// columns `lo..=hi` of the chase's current window.
#[derive(Clone, Copy)]
struct Window {
    lo: usize,
    hi: usize,
    top: usize,
    bottom: usize,
}

/// One bulge step at row k: the reflector that introduces the bulge (k = top, from the shifts)
/// or pushes it down (from column k − 1), applied inside the window and accumulated in U.
///
/// `u_extent[c]` is the range of rows where U's column c can be nonzero: U starts as the
/// identity, and a reflector on columns c..c+3 fills them on the union of their ranges, so it
/// is applied there only — the other rows are exact zeros it would leave unchanged (LAPACK's
/// `dlaqr5` bounds its U update the same way, by formula).
#[inline(always)]
fn chase<S: pulp::Simd>(
    simd: S,
    h: &mut Dense,
    (u, u_extent): (&mut Dense, &mut [(usize, usize)]),
    k: usize,
    Window {
        lo,
        hi,
        top,
        bottom,
    }: Window,
    pair: &ShiftPair,
) {
    let size = if k + 2 <= bottom { 3 } else { 2 };
    let mut x = [0.0f64; 3];
    if k == top {
        x = first_column(h, k, pair);
        if size == 2 {
            x[2] = 0.0;
        }
    } else {
        for (r, slot) in x.iter_mut().enumerate().take(size) {
            *slot = h[(k + r, k - 1)];
        }
    }
    let (beta, tau) = householder(x[0], &mut x[1..size]);
    if tau == 0.0 {
        return;
    }
    if k > top {
        h[(k, k - 1)] = beta;
        h[(k + 1, k - 1)] = 0.0;
        if size == 3 {
            h[(k + 2, k - 1)] = 0.0;
        }
    }
    let (v2, v3) = (x[1], x[2]);
    let t = [tau, tau * v2, tau * v3];
    let last_row = (k + 3).min(bottom);
    let first = k - lo;
    let extent = &mut u_extent[first..first + size];
    let filled = extent
        .iter()
        .fold((usize::MAX, 0), |(a, b), &(c, d)| (a.min(c), b.max(d)));
    extent.fill(filled);
    let u_rows = filled.0..filled.1 + 1;
    if size == 3 {
        // From the left: rows k..k+3 of columns k..=hi; from the right: columns k..k+3 of
        // rows lo..=last_row; and U ← U·P.
        for col in h.columns_from_mut(k).take(hi + 1 - k) {
            let x = &mut col[k..k + 3];
            let sum = x[0] + v2 * x[1] + v3 * x[2];
            x[0] -= sum * t[0];
            x[1] -= sum * t[1];
            x[2] -= sum * t[2];
        }
        let [c0, c1, c2] = h.cols_mut::<3>(k);
        let rows = lo..last_row + 1;
        let columns = [&mut c0[rows.clone()], &mut c1[rows.clone()], &mut c2[rows]];
        reflect3_simd(simd, columns, v2, v3, t);
        let [c0, c1, c2] = u.cols_mut::<3>(first);
        let rows = u_rows;
        let columns = [&mut c0[rows.clone()], &mut c1[rows.clone()], &mut c2[rows]];
        reflect3_simd(simd, columns, v2, v3, t);
    } else {
        for col in h.columns_from_mut(k).take(hi + 1 - k) {
            let x = &mut col[k..k + 2];
            let sum = x[0] + v2 * x[1];
            x[0] -= sum * t[0];
            x[1] -= sum * t[1];
        }
        let [c0, c1] = h.cols_mut::<2>(k);
        let columns = [&mut c0[lo..=last_row], &mut c1[lo..=last_row]];
        reflect2_simd(simd, columns, v2, [t[0], t[1]]);
        let [c0, c1] = u.cols_mut::<2>(first);
        let columns = [&mut c0[u_rows.clone()], &mut c1[u_rows]];
        reflect2_simd(simd, columns, v2, [t[0], t[1]]);
    }
}

/// A multiple of the first column of (H − σ₁I)(H − σ₂I) at row k, scaled against overflow
/// (LAPACK `dlaqr1`).
fn first_column(h: &Dense, k: usize, [s1, s2]: &ShiftPair) -> [f64; 3] {
    let (h11, h21, h12, h22, h32) = (
        h[(k, k)],
        h[(k + 1, k)],
        h[(k, k + 1)],
        h[(k + 1, k + 1)],
        h[(k + 2, k + 1)],
    );
    let s = (h11 - s2.re).abs() + s2.im.abs() + h21.abs();
    if s == 0.0 {
        return [0.0; 3];
    }
    let h21s = h21 / s;
    [
        h21s * h12 + (h11 - s1.re) * ((h11 - s2.re) / s) - s1.im * (s2.im / s),
        h21s * (h11 + h22 - s1.re - s2.re),
        h21s * h32,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::schur::tests::{bits, random_hessenberg};

    #[test]
    fn a_sweep_gives_the_same_bits_on_every_instruction_set() {
        // Eight bulges (complex and real shift pairs) chased over a 160×160 Hessenberg matrix,
        // in the dispatched copy and in the scalar one, with U's row extents in both.
        let n = 160;
        let pairs: Vec<ShiftPair> = (0..8)
            .map(|k| {
                let shift =
                    Complex64::new(0.1 * k as f64 - 0.3, if k % 3 == 0 { 0.0 } else { 0.4 });
                if shift.im == 0.0 {
                    [shift, Complex64::new(shift.re + 0.05, 0.0)]
                } else {
                    [shift, shift.conj()]
                }
            })
            .collect();
        let (mut h_best, mut z_best) = (random_hessenberg(n, 9), Dense::identity(n));
        let (mut h_scalar, mut z_scalar) = (h_best.clone(), z_best.clone());
        sweep(&mut h_best, Some(&mut z_best), 0, n - 1, &pairs);
        sweep_in(
            pulp::Scalar::new(),
            &mut h_scalar,
            Some(&mut z_scalar),
            0,
            n - 1,
            &pairs,
        );
        assert_eq!(bits(&h_best), bits(&h_scalar));
        assert_eq!(bits(&z_best), bits(&z_scalar));
        // The sweep is an orthogonal similarity: Z stays orthogonal.
        let z = z_best.as_mat_ref();
        let gram = z.transpose() * z - faer::Mat::<f64>::identity(n, n);
        assert!(gram.norm_max() < 1e-13, "{}", gram.norm_max());
    }
}
