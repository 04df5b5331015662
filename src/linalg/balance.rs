//! Diagonal balancing by powers of 2: the scaling step of LAPACK's `dgebal` (Parlett & Reinsch,
//! Numer. Math. 13 (1969); 2-norms as in LAPACK ≥ 3.5, James, Langou & Lowery,
//! arXiv:1401.5766). D⁻¹AD has the eigenvalues of A, and the QR algorithm's backward error
//! ε‖D⁻¹AD‖ can be many orders of magnitude below ε‖A‖ when A mixes physical units: a plant
//! with states in units 2³⁰ apart moves computed eigenvalues by O(1) without it. Powers of 2
//! make the similarity exact. The Riccati solvers use the same search constrained to the
//! Hamiltonian structure (`riccati::balance`).

use faer::{Mat, MatRef};

/// A change is kept only if it lowers ‖row‖ + ‖column‖ below this fraction (dgebal's 0.95), so
/// that balanced data are left exactly as given.
pub(crate) const MIN_GAIN: f64 = 0.95;
/// |log₂ dᵢ| stays below this (products dᵢdⱼ of two factors cannot overflow).
pub(crate) const MAX_EXPONENT: i32 = 256;
/// At most this many sweeps (dgebal needs a handful; the limit only guards against cycling).
pub(crate) const MAX_SWEEPS: usize = 40;

/// The k ≠ 0 that lowers `cost(k)` (the cost after multiplying a factor 2^`current` by 2ᵏ)
/// below [`MIN_GAIN`]·`cost(0)`, searched by steps of one away from 0 while the cost falls,
/// with |current + k| ≤ [`MAX_EXPONENT`]; `None` if there is none.
#[inline]
pub(crate) fn best_exponent(cost: impl Fn(i32) -> f64, current: i32) -> Option<i32> {
    let start = cost(0);
    let mut best = (0, start);
    for step in [1, -1] {
        let mut k = step;
        while (current + k).abs() <= MAX_EXPONENT {
            let c = cost(k);
            if !(c < best.1) {
                break;
            }
            best = (k, c);
            k += step;
        }
        if best.0 != 0 {
            break;
        }
    }
    (best.0 != 0 && best.1 < MIN_GAIN * start).then_some(best.0)
}

/// 2ᵏ, exactly, from the exponent bits (|k| ≤ 1022; cheaper than `powi` in the search loops).
#[inline]
pub(crate) fn pow2(k: i32) -> f64 {
    debug_assert!(k.abs() <= 1022);
    f64::from_bits(((1023 + i64::from(k)) as u64) << 52)
}

/// D = diag(dᵢ), powers of 2, such that D⁻¹AD has rows and columns of balanced 2-norms (off the
/// diagonal); `None` when A is balanced already (one O(n²) sweep).
pub(crate) fn diagonal_balance(a: MatRef<'_, f64>) -> Option<Vec<f64>> {
    let n = a.nrows();
    let balanced = sweep(n, |i, current, d, inv| {
        // (D⁻¹AD)ⱼᵢ = aⱼᵢdᵢ/dⱼ (column i), (D⁻¹AD)ᵢⱼ = aᵢⱼdⱼ/dᵢ (row i).
        let (mut column, mut row) = (0.0, 0.0);
        for j in (0..n).filter(|&j| j != i) {
            column += (a[(j, i)] * inv[j]).powi(2);
            row += (a[(i, j)] * d[j]).powi(2);
        }
        if column == 0.0 || row == 0.0 {
            return None;
        }
        let (column, row) = (column.sqrt() * d[i], row.sqrt() * inv[i]);
        best_exponent(|k| column * pow2(k) + row * pow2(-k), current)
    });
    balanced.map(|(d, _)| d)
}

/// The sweep loop of both balancings (this one and `riccati::balance`): index by index,
/// `step(i, exponent of dᵢ, d, 1/d)` proposes a change of dᵢ's exponent (`None`: keep it), and
/// sweeps repeat until one changes nothing (at most [`MAX_SWEEPS`]). Returns (d, 1/d), powers of
/// 2 kept exactly with their reciprocals so that callers' sums need no division, or `None` when
/// nothing changed.
pub(crate) fn sweep(
    n: usize,
    step: impl Fn(usize, i32, &[f64], &[f64]) -> Option<i32>,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut exponent = vec![0i32; n];
    let mut d = vec![1.0f64; n];
    let mut inv = vec![1.0f64; n];
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            if let Some(k) = step(i, exponent[i], &d, &inv) {
                exponent[i] += k;
                d[i] = pow2(exponent[i]);
                inv[i] = pow2(-exponent[i]);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    exponent.iter().any(|&k| k != 0).then_some((d, inv))
}

/// The balancing D of [`diagonal_balance`] with D⁻¹AD; `None` when A is balanced already.
pub(crate) fn balance(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let d = diagonal_balance(a)?;
    let balanced = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * d[j] / d[i]);
    Some((d, balanced))
}

/// [`balance`], kept only when it lowers ‖A‖₁: the rule of `expm` and the `lqrd` Gramian,
/// whose Padé degree, scaling and doublings follow the 1-norm.
pub(crate) fn balance_lowering_norm1(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    balance(a).filter(|(_, b)| super::norm1(b.as_ref()) < super::norm1(a))
}

/// D⁻¹AD for the balancing D of [`diagonal_balance`]; `None` when A is balanced already.
pub(crate) fn balanced(a: MatRef<'_, f64>) -> Option<Mat<f64>> {
    balance(a).map(|(_, b)| b)
}

/// ‖D⁻¹AD‖₁ (‖A‖₁ when A is balanced): the scale of an eigenvalue computation's backward error,
/// and so of stability margins. Unlike ‖A‖₁ it does not grow with a change of state units.
pub(crate) fn balanced_norm1(a: MatRef<'_, f64>) -> f64 {
    match diagonal_balance(a) {
        // max_j Σᵢ |aᵢⱼ| dⱼ/dᵢ, without forming D⁻¹AD.
        Some(d) => (0..a.ncols())
            .map(|j| {
                (0..a.nrows())
                    .map(|i| (a[(i, j)] * d[j] / d[i]).abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max),
        None => super::norm1(a),
    }
}

/// Row and column factors D_r, D_c (powers of 2) that equilibrate the n×n matrices `mats`
/// together (D_r M D_c for each): Ruiz's iteration ("A scaling algorithm to equilibrate both
/// rows and columns norms in matrices", RAL-TR-2001-034) in the max norm on the rows and columns
/// of [M₁ M₂ …], each factor the power of 2 nearest to 1/√(largest entry), until no factor
/// changes; `None` when none does (O(1)-scaled data are left as given). Why: a factorisation or
/// a QZ form is backward stable relative to the matrices' norms, so a plant whose states
/// (columns) or equations (rows) are in units 2²⁰ apart had E declared singular (rcond 10⁻²³)
/// or X wrong in all digits; powers of 2 change no digit of the data.
pub(crate) fn ruiz_equilibration(mats: &[MatRef<'_, f64>]) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = mats.first().map_or(0, |m| m.nrows());
    let (mut row_exp, mut col_exp) = (vec![0i32; n], vec![0i32; n]);
    let step = |largest: f64, current: i32| -> i32 {
        if largest > 0.0 && largest.is_finite() {
            let k = -((largest.log2() / 2.0).round() as i32);
            k.clamp(-MAX_EXPONENT - current, MAX_EXPONENT - current)
        } else {
            0
        }
    };
    // The largest |entry| of row (`by_rows`) or column k of the scaled [A E].
    let largest = |k: usize, by_rows: bool, re: &[i32], ce: &[i32]| {
        (0..n)
            .map(|l| {
                let (i, j) = if by_rows { (k, l) } else { (l, k) };
                let scale = pow2(re[i] + ce[j]);
                mats.iter()
                    .map(|m| (m[(i, j)] * scale).abs())
                    .fold(0.0f64, f64::max)
            })
            .fold(0.0f64, f64::max)
    };
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let k = step(largest(i, true, &row_exp, &col_exp), row_exp[i]);
            row_exp[i] += k;
            changed |= k != 0;
        }
        for j in 0..n {
            let k = step(largest(j, false, &row_exp, &col_exp), col_exp[j]);
            col_exp[j] += k;
            changed |= k != 0;
        }
        if !changed {
            break;
        }
    }
    let any = row_exp.iter().chain(&col_exp).any(|&k| k != 0);
    any.then(|| {
        (
            row_exp.iter().map(|&k| pow2(k)).collect(),
            col_exp.iter().map(|&k| pow2(k)).collect(),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow2_is_exact() {
        for k in [-1022, -300, -1, 0, 1, 52, 300, 1022] {
            assert_eq!(pow2(k), 2f64.powi(k));
        }
    }

    #[test]
    fn balanced_matrices_are_left_alone() {
        let a = Mat::from_fn(3, 3, |i, j| {
            [[1.0, 2.0, 0.5], [1.5, -1.0, 1.0], [0.7, 1.2, 3.0]][i][j]
        });
        assert!(diagonal_balance(a.as_ref()).is_none());
    }

    #[test]
    fn a_change_of_units_is_undone() {
        // A' = SAS⁻¹ with S = diag(2³⁰, 1, 2⁻²⁰): the balancing recovers S up to a common factor
        // and to the slack of the 0.95 rule.
        let base = Mat::from_fn(3, 3, |i, j| {
            [[1.0, 2.0, 0.5], [1.5, -1.0, 1.0], [0.7, 1.2, 3.0]][i][j]
        });
        let s = [2f64.powi(30), 1.0, 2f64.powi(-20)];
        let a = Mat::from_fn(3, 3, |i, j| s[i] * base[(i, j)] / s[j]);
        let d = diagonal_balance(a.as_ref()).unwrap();
        for i in 0..3 {
            let undone = (d[i] / d[1]).log2() - (s[i] / s[1]).log2();
            assert!(undone.abs() <= 3.0, "d = {d:?}");
        }
    }
}
