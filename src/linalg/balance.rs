//! Diagonal balancing by powers of 2: the scaling step of LAPACK's `dgebal` (Parlett & Reinsch,
//! Numer. Math. 13 (1969); 2-norms as in LAPACK ≥ 3.5, James, Langou & Lowery,
//! arXiv:1401.5766). D⁻¹AD has the eigenvalues of A, and the QR algorithm's backward error
//! ε‖D⁻¹AD‖ can be many orders of magnitude below ε‖A‖ when A mixes physical units: a plant
//! with states in units 2³⁰ apart moves computed eigenvalues by O(1) without it. Powers of 2
//! make the similarity exact. The Riccati solvers use the same search constrained to the
//! Hamiltonian structure (`riccati::balance`).

use crate::linalg::padded;
use crate::linalg::small::Square;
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
#[inline(always)]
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
#[inline(always)]
pub(crate) fn pow2(k: i32) -> f64 {
    debug_assert!(k.abs() <= 1022);
    f64::from_bits(((1023 + i64::from(k)) as u64) << 52)
}

/// The power of 2 nearest √`x` for a positive finite `x`, else `None`: the exact scaling that
/// gives a symmetric matrix's row and column i a diagonal entry x/d² in [½, 2] (the unit
/// diagonal of van der Sluis, by which weights and covariances are judged).
pub(crate) fn sqrt_scale(x: f64) -> Option<f64> {
    (x > 0.0 && x.is_finite()).then(|| pow2((x.log2() / 2.0).round() as i32))
}

/// The power of 2 nearest to 1/`largest` (exponent within ±1022), 1 for a zero or non-finite
/// `largest`: the exact scaling that brings a matrix whose largest entry is `largest` to unit
/// size (balancing sums, the QZ form, the Schur pipeline's safe range).
pub(crate) fn unit_scale(largest: f64) -> f64 {
    if largest > 0.0 && largest.is_finite() {
        pow2((-largest.log2().round() as i32).clamp(-1022, 1022))
    } else {
        1.0
    }
}

/// D = diag(dᵢ), powers of 2, such that D⁻¹AD has rows and columns of balanced 2-norms (off the
/// diagonal); `None` when A is balanced already (one O(n²) sweep).
///
/// The norms are those of 2ˢA, 2ˢ the power of 2 nearest to 1/max|aᵢⱼ| (the same D balances
/// both, and the scaled sums are exactly the scaled originals): entries near 10³⁰⁰ squared to ∞
/// and made the balanced matrix, and the eigenvalues computed from it, NaN. A row or column
/// whose squares all underflow is summed relative to its own largest entry.
#[inline(always)]
pub(crate) fn diagonal_balance(a: MatRef<'_, f64>) -> Option<Vec<f64>> {
    diagonal_balance_entries(a.nrows(), |i, j| a[(i, j)])
}

/// [`diagonal_balance`] of the N×N stack array `a` (columns `a[j]`, the small-plant kernels'
/// layout), on stack arrays and inlined whole into the kernel: the same factors.
#[inline(always)]
pub(crate) fn diagonal_balance_on_stack<const N: usize>(a: &Square<N>) -> Option<[f64; N]> {
    let unit = unit_scale_of_entries(N, |i, j| a[j][i])?;
    // 2ˢA once (exact, as the product with 2ˢ at each use it replaces).
    let scaled: Square<N> = crate::linalg::small::from_entries(|i, j| a[j][i] * unit);
    let (mut exponent, mut d, mut inv) = ([0i32; N], [1.0f64; N], [1.0f64; N]);
    let changed = sweep_in(
        (&mut exponent, &mut d, &mut inv),
        #[inline(always)]
        |i, current, d, inv| diagonal_step(N, i, current, (d, inv), |i, j| scaled[j][i]),
    );
    changed.then_some(d)
}

/// [`diagonal_balance`] of the n×n matrix whose (i, j) entry is `entry(i, j)`.
#[inline(always)]
fn diagonal_balance_entries(n: usize, entry: impl Fn(usize, usize) -> f64) -> Option<Vec<f64>> {
    let unit = unit_scale_of_entries(n, &entry)?;
    let balanced = sweep(
        n,
        #[inline(always)]
        |i, current, d, inv| diagonal_step(n, i, current, (d, inv), |i, j| entry(i, j) * unit),
    );
    balanced.map(|(d, _)| d)
}

/// The power of 2 nearest to 1/max|aᵢⱼ| ([`unit_scale`]) for the n×n matrix of `entry`; `None`
/// when its largest entry is zero or not finite (nothing to balance).
#[inline(always)]
fn unit_scale_of_entries(n: usize, entry: impl Fn(usize, usize) -> f64) -> Option<f64> {
    let mut largest = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            largest = largest.max(entry(i, j).abs());
        }
    }
    (largest > 0.0 && largest.is_finite()).then(|| unit_scale(largest))
}

/// The exponent step for dᵢ of [`diagonal_balance`] ([`best_exponent`] of the sum of the 2-norms
/// of row i and column i off the diagonal), `scaled(i, j)` the entries of 2ˢA; `None` also when
/// the row or the column is empty. (Marked for inlining, as the closures that call it: left out
/// of line, it would be compiled for the baseline instruction set inside the fast paths'
/// dispatched kernels, `crate::linalg::simd`.)
#[inline(always)]
fn diagonal_step(
    n: usize,
    i: usize,
    current: i32,
    (d, inv): (&[f64], &[f64]),
    scaled: impl Fn(usize, usize) -> f64,
) -> Option<i32> {
    // (D⁻¹AD)ⱼᵢ = aⱼᵢdᵢ/dⱼ (column i), (D⁻¹AD)ᵢⱼ = aᵢⱼdⱼ/dᵢ (row i).
    let column = norm2_off_diagonal(n, i, |j| scaled(j, i) * inv[j]);
    let row = norm2_off_diagonal(n, i, |j| scaled(i, j) * d[j]);
    if column == 0.0 || row == 0.0 {
        return None;
    }
    let (column, row) = (column * d[i], row * inv[i]);
    best_exponent(
        #[inline(always)]
        |k| column * pow2(k) + row * pow2(-k),
        current,
    )
}

/// The 2-norm of (`value(j)`, j ≠ i, j < n) (entries of order 1 or below, as [`diagonal_balance`]
/// scales them): the plain sum of squares, or, when that underflows below 2⁻⁹⁰⁰, the sum relative
/// to the largest entry. Plain loops: the iterator chains they replace were left out of line in
/// the fast paths' dispatched kernels, compiled for the baseline instruction set.
#[inline(always)]
fn norm2_off_diagonal(n: usize, i: usize, value: impl Fn(usize) -> f64) -> f64 {
    let mut squares = 0.0;
    for j in 0..n {
        if j != i {
            let v = value(j);
            squares += v * v;
        }
    }
    if squares >= pow2(-900) {
        return squares.sqrt();
    }
    let mut big = 0.0f64;
    for j in 0..n {
        if j != i {
            big = big.max(value(j).abs());
        }
    }
    if big == 0.0 {
        return 0.0;
    }
    let mut relative = 0.0;
    for j in 0..n {
        if j != i {
            relative += (value(j) / big).powi(2);
        }
    }
    big * relative.sqrt()
}

/// The sweep loop of both balancings (this one and `riccati::balance`): index by index,
/// `step(i, exponent of dᵢ, d, 1/d)` proposes a change of dᵢ's exponent (`None`: keep it), and
/// sweeps repeat until one changes nothing (at most [`MAX_SWEEPS`]). Returns (d, 1/d), powers of
/// 2 kept exactly with their reciprocals so that callers' sums need no division, or `None` when
/// nothing changed. (On the heap: the Schur paths' orders; the stack kernels call [`sweep_in`].)
#[inline(always)]
pub(crate) fn sweep(
    n: usize,
    step: impl Fn(usize, i32, &[f64], &[f64]) -> Option<i32>,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let (mut exponent, mut d, mut inv) = (vec![0i32; n], vec![1.0f64; n], vec![1.0f64; n]);
    sweep_in((&mut exponent, &mut d, &mut inv), step).then_some((d, inv))
}

/// [`sweep`] in the caller's arrays (exponents 0 and factors 1 on entry); whether an exponent
/// changed.
///
/// The loop stops once n indices in a row, counted across sweep boundaries, have proposed
/// nothing: each of them was then evaluated on the factors as they now are, so every later
/// evaluation would repeat one of those and propose nothing as well. That is the factors of
/// sweeping until a whole sweep changes nothing, without the rest of that last sweep.
#[inline(always)]
pub(crate) fn sweep_in(
    (exponent, d, inv): (&mut [i32], &mut [f64], &mut [f64]),
    step: impl Fn(usize, i32, &[f64], &[f64]) -> Option<i32>,
) -> bool {
    let n = exponent.len();
    let mut unchanged = 0;
    'sweeps: for _ in 0..MAX_SWEEPS {
        for i in 0..n {
            if let Some(k) = step(i, exponent[i], d, inv) {
                exponent[i] += k;
                d[i] = pow2(exponent[i]);
                inv[i] = pow2(-exponent[i]);
                unchanged = 0;
            } else {
                unchanged += 1;
                if unchanged == n {
                    break 'sweeps;
                }
            }
        }
    }
    exponent.iter().any(|&k| k != 0)
}

/// The balancing D of [`diagonal_balance`] with D⁻¹AD; `None` when A is balanced already.
pub(crate) fn balance(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let d = diagonal_balance(a)?;
    let balanced = padded::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * (d[j] / d[i]));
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
                    .map(|i| (a[(i, j)] * (d[j] / d[i])).abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max),
        None => super::norm1(a),
    }
}

/// Row and column factors D_r, D_c (powers of 2) that equilibrate the n×n matrices `mats`
/// together (D_r M D_c for each) in the 2-norm: the unique (up to a common factor) scaling in
/// which W = Σ |D_r M D_c|² (entrywise squares) has unit row and column sums, reached by
/// Sinkhorn–Knopp iterations on W (Sinkhorn & Knopp, Pacific J. Math. 21 (1967); the pencil
/// balancing of Lemonnier & Van Dooren, "Balancing regular matrix pencils", SIAM J. Matrix Anal.
/// Appl. 28 (2006)) and rounded to powers of 2, after a start by Ruiz's iteration in the max
/// norm ("A scaling algorithm to equilibrate both rows and columns norms in matrices",
/// RAL-TR-2001-034), which brings every row's and column's largest entry near 1 so that W
/// cannot overflow. `None` when every factor is 1 (O(1)-scaled data are left as given).
///
/// Why: a factorisation or a QZ form is backward stable relative to the matrices' norms, so a
/// plant whose states (columns) or equations (rows) are in units 2²⁰ apart had E declared
/// singular (rcond 10⁻²³) or X wrong in all digits; powers of 2 change no digit of the data.
/// Why the 2-norm stage: the max-norm iteration stops at *a* scaling with every row and column
/// maximum near 1, and such scalings are many; which one it reaches depends on the units it
/// started from. A descriptor Lyapunov equation in units 2¹⁹ apart reached one whose Kronecker
/// operator was 84 times worse conditioned than the one reached from the original units, and
/// its solution was 3.6·10⁻¹⁰ off where the original's was 10⁻¹³. The Sinkhorn scaling is
/// unique, so data that differ by a change of units end in nearly the same pencil.
pub(crate) fn ruiz_equilibration(mats: &[MatRef<'_, f64>]) -> Option<(Vec<f64>, Vec<f64>)> {
    let (mut row_exp, mut col_exp) = max_norm_equilibration(mats);
    let (row_step, col_step) = sinkhorn_exponents(mats, &row_exp, &col_exp);
    let clamp = |k: i32| k.clamp(-MAX_EXPONENT, MAX_EXPONENT);
    for (k, step) in row_exp.iter_mut().zip(row_step) {
        *k = clamp(*k + step);
    }
    for (k, step) in col_exp.iter_mut().zip(col_step) {
        *k = clamp(*k + step);
    }
    let any = row_exp.iter().chain(&col_exp).any(|&k| k != 0);
    any.then(|| {
        (
            row_exp.iter().map(|&k| pow2(k)).collect(),
            col_exp.iter().map(|&k| pow2(k)).collect(),
        )
    })
}

/// Ruiz's iteration in the max norm on the rows and columns of [M₁ M₂ …], each factor the power
/// of 2 nearest to 1/√(largest entry), until no factor changes: the exponents of D_r and D_c.
fn max_norm_equilibration(mats: &[MatRef<'_, f64>]) -> (Vec<i32>, Vec<i32>) {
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
    (row_exp, col_exp)
}

/// Sinkhorn–Knopp iterations at most (each two O(n²) passes). Where W has total support they
/// converge linearly; where it has not (a triangular pencil) the factors drift slowly, and the
/// limit only bounds that drift.
const SINKHORN_ITERATIONS: usize = 100;
/// The iteration stops when every row sum of the scaled W is within this of 1 (its column sums
/// are 1 after each step): the factors are then within ~0.5 % of the limit, far inside the
/// rounding to powers of 2.
const SINKHORN_TOLERANCE: f64 = 1e-2;

/// The exponent steps (rows, columns) that take the data scaled by 2^`row_exp`, 2^`col_exp` to
/// the Sinkhorn scaling of W = Σ |M|²: D_r = diag(√rᵢ), D_c = diag(√cⱼ) with rᵢ(Wc)ᵢ = 1 and
/// cⱼ(Wᵀr)ⱼ = 1, each rounded to the nearest power of 2. Rows or columns of zeros keep 1.
fn sinkhorn_exponents(
    mats: &[MatRef<'_, f64>],
    row_exp: &[i32],
    col_exp: &[i32],
) -> (Vec<i32>, Vec<i32>) {
    let n = row_exp.len();
    // W column by column; after the max-norm start its entries are at most ~2 per matrix.
    let w: Vec<f64> = (0..n)
        .flat_map(|j| {
            (0..n).map(move |i| {
                let scale = pow2(row_exp[i] + col_exp[j]);
                mats.iter()
                    .map(|m| (m[(i, j)] * scale).powi(2))
                    .sum::<f64>()
            })
        })
        .collect();
    let column = |j: usize| &w[j * n..(j + 1) * n];
    let reciprocal = |sum: f64| {
        if sum > 0.0 && sum.is_finite() {
            1.0 / sum
        } else {
            1.0
        }
    };
    let (mut r, mut c) = (vec![1.0f64; n], vec![1.0f64; n]);
    let mut row_sums = vec![0.0f64; n];
    for iteration in 0..=SINKHORN_ITERATIONS {
        row_sums.fill(0.0);
        for (j, &cj) in c.iter().enumerate() {
            for (sum, &wij) in row_sums.iter_mut().zip(column(j)) {
                *sum += wij * cj;
            }
        }
        // The row sums of diag(r) W diag(c) (its column sums are 1; zero rows excepted).
        let converged = iteration > 0
            && r.iter()
                .zip(&row_sums)
                .all(|(ri, &sum)| sum == 0.0 || (ri * sum - 1.0).abs() <= SINKHORN_TOLERANCE);
        if converged || iteration == SINKHORN_ITERATIONS {
            break;
        }
        for (ri, &sum) in r.iter_mut().zip(&row_sums) {
            *ri = reciprocal(sum);
        }
        for (j, cj) in c.iter_mut().enumerate() {
            *cj = reciprocal(column(j).iter().zip(&r).map(|(wij, ri)| wij * ri).sum());
        }
    }
    let exponent = |x: f64| (x.log2() / 2.0).round().clamp(-1022.0, 1022.0) as i32;
    (
        r.iter().map(|&x| exponent(x)).collect(),
        c.iter().map(|&x| exponent(x)).collect(),
    )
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

    /// Seeded pseudo-random numbers in (−½, ½) (xorshift64).
    fn uniform_from(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// Random 6×6 matrices with states in units up to 2³⁰ apart, some with zero entries.
    fn badly_scaled_matrices(count: usize) -> Vec<Square<6>> {
        let mut uniform = uniform_from(0x9e37_79b9_7f4a_7c15);
        (0..count)
            .map(|t| {
                let units: [f64; 6] = std::array::from_fn(|_| pow2((uniform() * 60.0) as i32));
                std::array::from_fn(|j| {
                    std::array::from_fn(|i| {
                        let zero = t % 2 == 1 && uniform() < 0.0;
                        if zero {
                            0.0
                        } else {
                            uniform() * units[i] / units[j]
                        }
                    })
                })
            })
            .collect()
    }

    #[test]
    fn the_early_stop_gives_the_factors_of_whole_sweeps() {
        // The loop sweep_in replaced: sweeps until a whole one changes nothing.
        let whole_sweeps = |a: &Square<6>| {
            let unit = unit_scale_of_entries(6, |i, j| a[j][i])?;
            let (mut exponent, mut d, mut inv) = ([0i32; 6], [1.0; 6], [1.0; 6]);
            for _ in 0..MAX_SWEEPS {
                let mut changed = false;
                for i in 0..6 {
                    let step = diagonal_step(6, i, exponent[i], (&d, &inv), |i, j| a[j][i] * unit);
                    if let Some(k) = step {
                        exponent[i] += k;
                        (d[i], inv[i]) = (pow2(exponent[i]), pow2(-exponent[i]));
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            exponent.iter().any(|&k| k != 0).then_some(d)
        };
        let mut rebalanced = 0;
        for a in badly_scaled_matrices(400) {
            let d = diagonal_balance_on_stack(&a);
            assert_eq!(d, whole_sweeps(&a));
            let heap = diagonal_balance_entries(6, |i, j| a[j][i]);
            assert_eq!(d.map(|d| d.to_vec()), heap);
            rebalanced += usize::from(d.is_some());
        }
        assert!(rebalanced > 300, "{rebalanced} of 400 rebalanced");
    }

    #[test]
    fn equilibration_is_covariant_under_a_change_of_units() {
        // D_r M D_c for a pencil M and its copy in units 2^k apart (rows ρ, columns γ) reach
        // the same scaled entries, up to the rounding of each factor to a power of 2: the
        // max-norm stage alone ended 2⁵ apart on such data (see `ruiz_equilibration`).
        let mut uniform = uniform_from(0x2545_f491_4f6c_dd1d);
        let n = 6;
        let a = padded::from_fn(n, n, |_, _| uniform());
        let e = padded::from_fn(n, n, |i, j| uniform() + if i == j { 3.0 } else { 0.0 });
        let rho = [12, -12, 0, 2, -6, 3];
        let gamma = [-7, 1, -19, 1, -12, 5];
        let in_units =
            |m: &Mat<f64>| padded::from_fn(n, n, |i, j| pow2(rho[i]) * m[(i, j)] * pow2(gamma[j]));
        let (r1, c1) = ruiz_equilibration(&[a.as_ref(), e.as_ref()]).unwrap_or_default();
        let (r2, c2) = ruiz_equilibration(&[in_units(&a).as_ref(), in_units(&e).as_ref()]).unwrap();
        let exponent = |v: &[f64], i: usize| v.get(i).map_or(0.0, |x| x.log2());
        for (i, &rho_i) in rho.iter().enumerate() {
            for (j, &gamma_j) in gamma.iter().enumerate() {
                let total =
                    exponent(&r2, i) + f64::from(rho_i) + exponent(&c2, j) + f64::from(gamma_j);
                let original = exponent(&r1, i) + exponent(&c1, j);
                assert!(
                    (total - original).abs() <= 2.0,
                    "entry ({i}, {j}): {total} vs {original}"
                );
            }
        }
    }

    #[test]
    fn balanced_matrices_are_left_alone() {
        let a = padded::from_fn(3, 3, |i, j| {
            [[1.0, 2.0, 0.5], [1.5, -1.0, 1.0], [0.7, 1.2, 3.0]][i][j]
        });
        assert!(diagonal_balance(a.as_ref()).is_none());
    }

    #[test]
    fn a_change_of_units_is_undone() {
        // A' = SAS⁻¹ with S = diag(2³⁰, 1, 2⁻²⁰): the balancing recovers S up to a common factor
        // and to the slack of the 0.95 rule.
        let base = padded::from_fn(3, 3, |i, j| {
            [[1.0, 2.0, 0.5], [1.5, -1.0, 1.0], [0.7, 1.2, 3.0]][i][j]
        });
        let s = [2f64.powi(30), 1.0, 2f64.powi(-20)];
        let a = padded::from_fn(3, 3, |i, j| s[i] * base[(i, j)] / s[j]);
        let d = diagonal_balance(a.as_ref()).unwrap();
        for i in 0..3 {
            let undone = (d[i] / d[1]).log2() - (s[i] / s[1]).log2();
            assert!(undone.abs() <= 3.0, "d = {d:?}");
        }
    }
}
