//! Numerical kernels that faer does not provide (real Schur form with reordering, quasi-triangular
//! Sylvester kernels, the matrix exponential) and the small helpers every module shares: products,
//! induced norms, validation that scales with the data.

pub(crate) mod balance;
pub(crate) mod block_triangular;
pub(crate) mod compensated;
pub(crate) mod dense;
pub mod expm;
pub(crate) mod gramian;
pub(crate) mod lu_in_place;
pub(crate) mod multishift;
pub(crate) mod padded;
pub mod quadrature;
pub(crate) mod real_qz;
pub(crate) mod reorder;
pub mod schur;
pub(crate) mod simd;
pub(crate) mod small;
pub(crate) mod small_gramian;
pub(crate) mod sylvester;
pub(crate) mod workspace;

use crate::error::{Error, Result};
use crate::linalg::padded::ToPadded;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Mat, MatRef, Par};

/// Unit roundoff of IEEE double precision (2⁻⁵³).
pub(crate) const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// `a · b`.
pub(crate) fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = padded::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    out
}

/// `a · b · c`.
pub(crate) fn mul3(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    mul(mul(a, b).as_ref(), c)
}

/// `out ← out + alpha · a · b`.
pub(crate) fn mul_add(out: &mut Mat<f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    faer::linalg::matmul::matmul(out.as_mut(), Accum::Add, a, b, alpha, Par::Seq);
}

/// Induced 1-norm (maximum absolute column sum). faer's `norm_l1` is the entrywise sum.
pub(crate) fn norm1(a: MatRef<'_, f64>) -> f64 {
    let column_sum = |j: usize| match a.col(j).try_as_col_major() {
        Some(column) => dense::sum_by_lanes(column.as_slice(), f64::abs),
        None => a.col(j).iter().map(|x| x.abs()).sum::<f64>(),
    };
    (0..a.ncols()).map(column_sum).fold(0.0f64, f64::max)
}

/// Frobenius norm.
pub(crate) fn norm_fro(a: MatRef<'_, f64>) -> f64 {
    // The plain sum of squares is exact enough whenever it neither overflows nor underflows;
    // only then is faer's scaled (slower, for small matrices markedly so) algorithm needed.
    let mut sum = 0.0;
    for j in 0..a.ncols() {
        for x in a.col(j).iter() {
            sum += x * x;
        }
    }
    if sum.is_finite() && sum > 1e-280 {
        sum.sqrt()
    } else if sum == 0.0 && a.norm_max() == 0.0 {
        0.0
    } else {
        a.norm_l2()
    }
}

/// Largest absolute entry.
pub(crate) fn norm_max(a: MatRef<'_, f64>) -> f64 {
    let mut best = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            best = best.max(a[(i, j)].abs());
        }
    }
    best
}

/// `(a + aᵀ)/2`.
pub(crate) fn symmetric_part(a: MatRef<'_, f64>) -> Mat<f64> {
    padded::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// A ← (A + Aᵀ)/2 in place ([`symmetric_part`] without the copy; the diagonal is kept as it
/// is, where `symmetric_part` would overflow an entry beyond half the largest double).
pub(crate) fn symmetrise(mut a: faer::MatMut<'_, f64>) {
    for j in 0..a.ncols() {
        for i in 0..j {
            let mean = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = mean;
            a[(j, i)] = mean;
        }
    }
}

/// Σ cₖMₖ (all of one shape) in one pass, without the temporaries of chained `+`/`−`.
pub(crate) fn combination(terms: &[(f64, MatRef<'_, f64>)]) -> Mat<f64> {
    let (rows, cols) = (terms[0].1.nrows(), terms[0].1.ncols());
    padded::from_fn(rows, cols, |i, j| combination_entry(terms, i, j))
}

/// Entry (i, j) of [`combination`].
pub(crate) fn combination_entry(terms: &[(f64, MatRef<'_, f64>)], i: usize, j: usize) -> f64 {
    terms.iter().map(|(c, m)| c * m[(i, j)]).sum::<f64>()
}

/// The symmetric part of Σ cₖMₖ (square, of one size) in one pass.
pub(crate) fn symmetric_combination(terms: &[(f64, MatRef<'_, f64>)]) -> Mat<f64> {
    let n = terms[0].1.nrows();
    padded::from_fn(n, n, |i, j| {
        0.5 * terms
            .iter()
            .map(|(c, m)| c * (m[(i, j)] + m[(j, i)]))
            .sum::<f64>()
    })
}

/// Owned transpose.
pub(crate) fn transpose(a: MatRef<'_, f64>) -> Mat<f64> {
    a.transpose().to_padded()
}

/// Checks that every entry is finite.
pub(crate) fn check_finite(argument: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let value = a[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    argument,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Refuses a computed result with a non-finite entry.
pub(crate) fn check_result(what: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    let finite = (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()));
    if finite {
        Ok(())
    } else {
        Err(Error::Overflow { what })
    }
}

/// Checks an exact shape; `expected` describes it for the message.
pub(crate) fn check_shape(
    argument: &'static str,
    a: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
    expected: &str,
) -> Result<()> {
    if a.nrows() != rows || a.ncols() != cols {
        return Err(Error::Shape {
            argument,
            expected: format!("{rows}×{cols} ({expected})"),
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    Ok(())
}

/// Checks that `a` is square and finite; returns its order.
pub(crate) fn check_square_finite(argument: &'static str, a: MatRef<'_, f64>) -> Result<usize> {
    if a.nrows() != a.ncols() {
        return Err(Error::Shape {
            argument,
            expected: "a square matrix".into(),
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    check_finite(argument, a)?;
    Ok(a.nrows())
}

/// Symmetry test that scales with the data: ‖M − Mᵀ‖_max ≤ 100·n·ε·‖M‖_max. What passes is
/// returned symmetrised, so later kernels can rely on exact symmetry.
pub(crate) fn check_symmetric(argument: &'static str, a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    require_symmetric(argument, a)?;
    Ok(symmetric_part(a))
}

/// The test of [`check_symmetric`] alone, without the symmetrised copy.
pub(crate) fn require_symmetric(argument: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    let n = a.nrows();
    let mut asymmetry = 0.0f64;
    for j in 0..n {
        for i in 0..j {
            asymmetry = asymmetry.max((a[(i, j)] - a[(j, i)]).abs());
        }
    }
    let tolerance = 100.0 * (n.max(1) as f64) * f64::EPSILON * norm_max(a);
    if asymmetry > tolerance {
        return Err(Error::NotSymmetric {
            argument,
            asymmetry,
            tolerance,
        });
    }
    Ok(())
}

/// Smallest eigenvalue of a symmetric matrix (n = 0 gives +∞).
pub(crate) fn min_eigenvalue_symmetric(a: MatRef<'_, f64>) -> f64 {
    match a.nrows() {
        0 => return f64::INFINITY,
        1 => return a[(0, 0)],
        _ => {}
    }
    match a.self_adjoint_eigenvalues(faer::Side::Lower) {
        Ok(values) => values.first().copied().unwrap_or(f64::INFINITY),
        Err(_) => f64::NAN,
    }
}

/// Checks that a symmetric matrix is positive semidefinite up to rounding, in the units that
/// give it a unit diagonal: with D = diag(dᵢ), dᵢ the power of 2 nearest √aᵢᵢ (1 where
/// aᵢᵢ ≤ 0; [`balance::sqrt_scale`]), λ_min(D⁻¹AD⁻¹) ≥ −100·n·ε·max|λ(D⁻¹AD⁻¹)|. The
/// congruence is exact and keeps the inertia; in those units every rounding of A is of order
/// ε, so the test does not depend on the units of the variables: diag(10¹⁰, −10⁻⁶) is refused (a tolerance relative to ‖A‖
/// accepted it), a singular CᵀC in mixed units accepted. The error reports the scaled
/// matrix's smallest eigenvalue and tolerance.
pub(crate) fn check_psd(argument: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    let n = a.nrows();
    if n == 0 {
        return Ok(());
    }
    let d: Vec<f64> = (0..n)
        .map(|i| balance::sqrt_scale(a[(i, i)]).unwrap_or(1.0))
        .collect();
    let scaled = padded::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]) / (d[i] * d[j]));
    let (lo, hi) = if n == 1 {
        (scaled[(0, 0)], scaled[(0, 0)])
    } else {
        let values = scaled
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .map_err(|_| Error::NoConvergence {
                algorithm: "symmetric eigenvalue decomposition",
                iterations: 0,
            })?;
        (values[0], values[n - 1])
    };
    let tolerance = 100.0 * (n as f64) * f64::EPSILON * lo.abs().max(hi.abs());
    if lo < -tolerance {
        return Err(Error::NotPositiveSemidefinite {
            argument,
            min_eigenvalue: lo,
            tolerance,
        });
    }
    Ok(())
}

/// A factor L with L Lᵀ = Q of a symmetric positive semidefinite Q, from its eigendecomposition
/// (L = V √max(Λ, 0)), so that a singular or rounding-indefinite Q needs no Cholesky: the factor
/// that turns standard normal draws into noise of covariance Q.
///
/// # Errors
/// [`Error::NoConvergence`] if the symmetric eigendecomposition fails.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::linalg::psd_factor;
/// let q = mat![[1.0, 1.0], [1.0, 1.0]]; // singular
/// let l = psd_factor(q.as_ref()).unwrap();
/// assert!((&l * l.transpose() - &q).norm_max() < 1e-15);
/// ```
pub fn psd_factor(q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = q.nrows();
    if n == 0 {
        return Ok(padded::zeros(0, 0));
    }
    let evd = q
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| Error::NoConvergence {
            algorithm: "symmetric eigendecomposition",
            iterations: 0,
        })?;
    let (u, s) = (evd.U(), evd.S());
    Ok(padded::from_fn(n, n, |i, j| {
        u[(i, j)] * s[j].max(0.0).sqrt()
    }))
}

/// An LU factorisation together with its reciprocal condition number in the 1-norm (exact for
/// n ≤ 32, the Hager–Higham estimate beyond).
pub(crate) struct CheckedLu {
    factor: Factor,
    /// Estimated 1-norm reciprocal condition number.
    pub rcond: f64,
}

/// The factorisation behind a [`CheckedLu`]: a 1×1 matrix (every single-input problem's R and
/// R + BᵀXB) is its own factor, without faer's LU machinery and its allocations.
enum Factor {
    Scalar(f64),
    Lu(PartialPivLu<f64>),
    /// The factor of D_r A D_c (powers of 2) with D_r and D_c: A⁻¹ = D_c (D_r A D_c)⁻¹ D_r.
    Equilibrated {
        inner: Box<CheckedLu>,
        rows: Vec<f64>,
        cols: Vec<f64>,
    },
}

impl CheckedLu {
    /// Solves `A X = B` ([`CheckedLu::solve_in_place`] on a zero-padded copy of B).
    pub fn solve(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut x = b.to_padded();
        self.solve_in_place(&mut x);
        x
    }
    /// Solves `A X = B`, X overwriting B (one matrix less than [`CheckedLu::solve`] for a
    /// large B).
    pub fn solve_in_place(&self, b: &mut Mat<f64>) {
        match &self.factor {
            Factor::Scalar(a) => b
                .col_iter_mut()
                .for_each(|c| c.iter_mut().for_each(|x| *x /= a)),
            Factor::Lu(lu) => lu.solve_in_place(b.as_mut()),
            Factor::Equilibrated { inner, rows, cols } => {
                scale_rows(b, rows);
                inner.solve_in_place(b);
                scale_rows(b, cols);
            }
        }
    }
    /// Solves `Aᵀ X = B`.
    pub fn solve_transpose(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        match &self.factor {
            Factor::Scalar(_) => self.solve(b),
            Factor::Lu(lu) => lu.solve_transpose(b),
            // A⁻ᵀ = D_r (D_r A D_c)⁻ᵀ D_c.
            Factor::Equilibrated { inner, rows, cols } => {
                let scaled = padded::from_fn(b.nrows(), b.ncols(), |i, j| cols[i] * b[(i, j)]);
                let y = inner.solve_transpose(scaled.as_ref());
                padded::from_fn(y.nrows(), y.ncols(), |i, j| rows[i] * y[(i, j)])
            }
        }
    }
}

/// Row i of `b` times `factors[i]`.
fn scale_rows(b: &mut Mat<f64>, factors: &[f64]) {
    for column in b.col_iter_mut() {
        column.iter_mut().zip(factors).for_each(|(x, f)| *x *= f);
    }
}

/// Factors `a` (square) and refuses it when its reciprocal condition is below `n·ε`
/// (or non-finite), naming `what` in the error.
pub(crate) fn lu_checked(what: &'static str, a: MatRef<'_, f64>) -> Result<CheckedLu> {
    let n = a.nrows();
    if n == 1 {
        let value = a[(0, 0)];
        // rcond of a nonzero scalar is 1; zero, NaN, ∞ and a subnormal whose reciprocal
        // overflows are singular (as on the general path, whose inverse would not be finite).
        let invertible = value != 0.0 && value.is_finite() && value.recip().is_finite();
        let rcond = if invertible { 1.0 } else { 0.0 };
        if rcond == 0.0 {
            return Err(Error::Singular { what, rcond });
        }
        return Ok(CheckedLu {
            factor: Factor::Scalar(value),
            rcond,
        });
    }
    let lu = a.partial_piv_lu();
    let rcond = reciprocal_condition(n, norm1(a), |b| lu.solve(b), |b| lu.solve_transpose(b));
    refuse_singular(what, n, rcond)?;
    Ok(CheckedLu {
        factor: Factor::Lu(lu),
        rcond,
    })
}

/// [`lu_checked`] of D_r A D_c, D_r and D_c the powers of 2 that equilibrate A's rows and
/// columns ([`balance::ruiz_equilibration`]); `rcond` is that of the equilibrated matrix. For a
/// matrix whose singularity is a question of the data, not of its units: E of a descriptor
/// plant with states 10⁸ apart, E = T⁻¹E₀T with E₀ = I + small, has a 1-norm rcond of 10⁻¹⁹
/// and was refused as singular; equilibrated it has E₀'s.
pub(crate) fn lu_checked_equilibrated(what: &'static str, a: MatRef<'_, f64>) -> Result<CheckedLu> {
    let Some((rows, cols)) = balance::ruiz_equilibration(&[a]) else {
        return lu_checked(what, a);
    };
    let scaled = padded::from_fn(a.nrows(), a.ncols(), |i, j| rows[i] * a[(i, j)] * cols[j]);
    let inner = lu_checked(what, scaled.as_ref())?;
    Ok(CheckedLu {
        rcond: inner.rcond,
        factor: Factor::Equilibrated {
            inner: Box::new(inner),
            rows,
            cols,
        },
    })
}

/// 1 / (‖A‖₁ ‖A⁻¹‖₁) from `anorm` = ‖A‖₁ and solves with a factorisation of A: ‖A⁻¹‖₁ exact
/// for n ≤ 32 (one solve with n right-hand sides is cheaper there than the estimator's sequence
/// of single solves), the Hager–Higham estimate beyond; 0 for a zero or non-invertible A.
pub(crate) fn reciprocal_condition(
    n: usize,
    anorm: f64,
    solve: impl Fn(MatRef<'_, f64>) -> Mat<f64>,
    solve_transpose: impl Fn(MatRef<'_, f64>) -> Mat<f64>,
) -> f64 {
    if n == 0 {
        return 1.0;
    }
    if anorm == 0.0 {
        return 0.0;
    }
    let inv_norm = if n <= 32 {
        norm1(solve(padded::identity(n, n).as_ref()).as_ref())
    } else {
        inverse_norm1_estimate(n, solve, solve_transpose)
    };
    if inv_norm.is_finite() && inv_norm > 0.0 {
        1.0 / (anorm * inv_norm)
    } else {
        0.0
    }
}

/// [`Error::Singular`] naming `what` when `rcond` is below `n·ε` (or NaN).
pub(crate) fn refuse_singular(what: &'static str, n: usize, rcond: f64) -> Result<()> {
    if rcond > (n.max(1) as f64) * f64::EPSILON {
        Ok(())
    } else {
        Err(Error::Singular { what, rcond })
    }
}

/// Hager–Higham estimate of ‖A⁻¹‖₁ from solves with A and Aᵀ (as LAPACK `dlacon`) instead of
/// the explicit inverse.
fn inverse_norm1_estimate(
    n: usize,
    solve: impl Fn(MatRef<'_, f64>) -> Mat<f64>,
    solve_transpose: impl Fn(MatRef<'_, f64>) -> Mat<f64>,
) -> f64 {
    let mut x = padded::from_fn(n, 1, |_, _| 1.0 / n as f64);
    let mut estimate = 0.0f64;
    let mut last_index = usize::MAX;
    for _ in 0..5 {
        let y = solve(x.as_ref());
        let y_norm: f64 = (0..n).map(|i| y[(i, 0)].abs()).sum();
        if !y_norm.is_finite() {
            return f64::INFINITY;
        }
        if y_norm <= estimate {
            break;
        }
        estimate = y_norm;
        let sign = padded::from_fn(n, 1, |i, _| if y[(i, 0)] >= 0.0 { 1.0 } else { -1.0 });
        let z = solve_transpose(sign.as_ref());
        let (mut j, mut zmax) = (0, -1.0);
        for i in 0..n {
            if z[(i, 0)].abs() > zmax {
                zmax = z[(i, 0)].abs();
                j = i;
            }
        }
        if j == last_index {
            break;
        }
        last_index = j;
        x = padded::zeros(n, 1);
        x[(j, 0)] = 1.0;
    }
    // Higham's alternative vector guards against the estimate being fooled by cancellation.
    let alt = padded::from_fn(n, 1, |i, _| {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        s * (1.0 + i as f64 / (n.max(2) - 1) as f64)
    });
    let y = solve(alt.as_ref());
    let alt_est = 2.0 * (0..n).map(|i| y[(i, 0)].abs()).sum::<f64>() / (3.0 * n as f64);
    estimate.max(alt_est)
}

/// |A| entrywise.
pub(crate) fn absolute(a: MatRef<'_, f64>) -> Mat<f64> {
    padded::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].abs())
}

/// Relative size of `r` against the sum of the Frobenius norms of the terms that produced it.
pub(crate) fn relative_residual(residual: MatRef<'_, f64>, term_norms: &[f64]) -> f64 {
    let scale: f64 = term_norms.iter().sum();
    let r = norm_fro(residual);
    if scale == 0.0 {
        if r == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        r / scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solving_in_place_gives_the_solve_s_result_for_every_kind_of_factor() {
        let b = padded::from_fn(3, 2, |i, j| 1.0 + (i * 2 + j) as f64);
        let scalar = padded::from_fn(1, 1, |_, _| 4.0);
        let general = padded::from_fn(3, 3, |i, j| {
            [[4.0, 1.0, 0.5], [1.0, 3.0, 0.0], [2.0, 0.0, 5.0]][i][j]
        });
        // Rows 2⁴⁰ apart: equilibrated.
        let scaled = padded::from_fn(3, 3, |i, j| {
            general[(i, j)] * if i == 0 { 2f64.powi(40) } else { 1.0 }
        });
        let cases = [
            (
                lu_checked("scalar", scalar.as_ref()).unwrap(),
                padded::from_fn(1, 2, |_, j| b[(0, j)]),
            ),
            (lu_checked("general", general.as_ref()).unwrap(), b.clone()),
            (
                lu_checked_equilibrated("scaled", scaled.as_ref()).unwrap(),
                b.clone(),
            ),
        ];
        assert!(matches!(cases[0].0.factor, Factor::Scalar(_)));
        assert!(matches!(cases[1].0.factor, Factor::Lu(_)));
        assert!(matches!(cases[2].0.factor, Factor::Equilibrated { .. }));
        let matrices = [&scalar, &general, &scaled];
        for ((lu, rhs), a) in cases.into_iter().zip(matrices) {
            let mut in_place = rhs.clone();
            lu.solve_in_place(&mut in_place);
            assert_eq!(in_place, lu.solve(rhs.as_ref()));
            // And it is the solution: A X = B to rounding.
            let residual = &mul(a.as_ref(), in_place.as_ref()) - &rhs;
            assert!(
                residual.norm_max() <= 1e-14 * rhs.norm_max(),
                "{:e}",
                residual.norm_max()
            );
        }
    }

    #[test]
    fn norm1_is_the_induced_norm() {
        let a = padded::from_fn(2, 2, |i, j| [[1.0, -7.0], [-2.0, 3.0]][i][j]);
        assert_eq!(norm1(a.as_ref()), 10.0);
    }

    #[test]
    fn lu_checked_refuses_a_singular_matrix() {
        let a = padded::from_fn(2, 2, |i, j| [[1.0, 2.0], [2.0, 4.0]][i][j]);
        assert!(matches!(
            lu_checked("a", a.as_ref()),
            Err(Error::Singular { .. })
        ));
    }

    #[test]
    fn frobenius_norm_is_right_across_the_whole_range() {
        // The fast sum of squares must hand over to the scaled algorithm where it would
        // overflow or underflow: √2·c for [[c, 0], [0, c]] at every scale c.
        for c in [1e-300, 1e-160, 1e-150, 1.0, 1e150, 1e160, 1e300] {
            let a = padded::from_fn(2, 2, |i, j| if i == j { c } else { 0.0 });
            let expected = 2f64.sqrt() * c;
            assert!(
                (norm_fro(a.as_ref()) - expected).abs() <= 4.0 * f64::EPSILON * expected,
                "{c:e}"
            );
        }
        assert_eq!(norm_fro(padded::zeros(3, 2).as_ref()), 0.0);
    }

    #[test]
    fn psd_check_does_not_depend_on_the_units() {
        let accepted = |a: Mat<f64>| check_psd("q", a.as_ref()).is_ok();
        // A negative weight on a state in small units: indefinite in every choice of units
        // (a tolerance relative to ‖A‖ = 10¹⁰ accepted it).
        assert!(!accepted(padded::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => 1e10,
            (1, 1) => -1e-6,
            _ => 0.0,
        })));
        // CᵀC for C = [10⁵, 10⁻⁵ + 10⁻²¹] (states 10¹⁰ apart): singular up to rounding,
        // [[1, 1], [1, 1]] in the units of a unit diagonal. Accepted, and so is its rounding in
        // either direction.
        let c = [1e5, 1e-5 + 1e-21];
        for nudge in [0.0, 1e-26, -1e-26] {
            assert!(accepted(padded::from_fn(2, 2, |i, j| c[i] * c[j]
                + if (i, j) == (1, 1) { nudge } else { 0.0 })));
        }
        // A clearly indefinite one in the same units is not: a 10⁻⁴ negative eigenvalue there.
        assert!(!accepted(padded::from_fn(2, 2, |i, j| c[i] * c[j]
            - if (i, j) == (1, 1) { 1e-14 } else { 0.0 })));
    }

    #[test]
    fn scalar_psd_check_accepts_zero_and_refuses_any_negative() {
        // The tolerance is relative to the matrix itself: any negative scalar is indefinite.
        for (v, ok) in [(2.0, true), (0.0, true), (-1e-300, false), (-1e-3, false)] {
            let r = check_psd("w", padded::from_fn(1, 1, |_, _| v).as_ref());
            assert_eq!(r.is_ok(), ok, "{v:e}");
        }
    }

    #[test]
    fn scalar_factor_solves_and_refuses_singular_scalars() {
        let lu = lu_checked("a", padded::from_fn(1, 1, |_, _| -4.0).as_ref()).unwrap();
        assert_eq!(lu.rcond, 1.0);
        let b = padded::from_fn(1, 3, |_, j| j as f64 + 1.0);
        assert_eq!(lu.solve(b.as_ref())[(0, 2)], -0.75);
        assert_eq!(lu.solve_transpose(b.as_ref())[(0, 1)], -0.5);
        for v in [0.0, f64::NAN, f64::INFINITY, 1e-320] {
            assert!(matches!(
                lu_checked("a", padded::from_fn(1, 1, |_, _| v).as_ref()),
                Err(Error::Singular { rcond, .. }) if rcond == 0.0
            ));
        }
    }

    #[test]
    fn rcond_estimate_matches_the_exact_value_of_a_diagonal_matrix() {
        let a = padded::from_fn(3, 3, |i, j| if i == j { [1.0, 1e-3, 10.0][i] } else { 0.0 });
        let lu = lu_checked("a", a.as_ref()).unwrap();
        assert!((lu.rcond - 1e-4).abs() < 1e-12);
    }
}
