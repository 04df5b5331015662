//! Generalized (descriptor) Lyapunov equations: E ≠ I.

use super::{check_pairs, check_rhs, is_symmetric};
use crate::error::{Error, Result};
use crate::linalg::padded;
use crate::linalg::real_qz::RealQz;
use crate::linalg::sylvester::quasi_triangular_pencil_lyapunov;
use crate::linalg::{self, check_shape, check_square_finite, mul3, norm1, symmetric_part};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solves the generalized continuous Lyapunov equation **A X Eᵀ + E X Aᵀ + Q = 0** (MATLAB's
/// `lyap(A, Q, [], E)`, python-control's `lyap(A, Q, E=E)`), E nonsingular.
///
/// A unique solution exists iff λᵢ + λⱼ ≠ 0 for all eigenvalues λ of the pencil A − λE; if they
/// all have Re λ < 0 and Q ≥ 0, X ≥ 0 is the Gramian of the descriptor system E ẋ = A x + w,
/// E\[wwᵀ\] = Q: X = ∫₀^∞ e^{E⁻¹At} E⁻¹QE⁻ᵀ e^{(E⁻¹A)ᵀt} dt. With E = I it is [`lyap`](super::lyap).
///
/// # Algorithm
/// The generalized Bartels–Stewart method (Penzl, "Numerical solution of generalized Lyapunov
/// equations", Adv. Comput. Math. 8 (1998); SLICOT `sg03ad`): the real QZ form A = Q₀SZᵀ,
/// E = Q₀TZᵀ (S quasi-triangular, T triangular; `linalg::real_qz`), then
/// S Y Tᵀ + T Y Sᵀ = −Q₀ᵀQQ₀ by block back-substitution and X = Z Y Zᵀ. E⁻¹ is never formed,
/// so an ill-conditioned (but nonsingular) E costs no more accuracy than the equation's own
/// conditioning implies. Backward stable in the sense of [`lyap`](super::lyap): residual
/// O(ε(‖A‖‖X‖‖E‖ + ‖Q‖)).
///
/// # Errors
/// [`Error::Shape`], [`Error::NonFinite`]; [`Error::Singular`] when E is singular to working
/// precision (rcond₁ ≤ n·ε, or a diagonal entry of the QZ form's T at or below 8ε‖E‖₁);
/// [`Error::SingularEquation`] when some |λᵢ + λⱼ| ≤ 10·n·ε·max|λ|;
/// [`Error::NoConvergence`] if the QZ iteration fails; [`Error::Overflow`] if X does not fit;
/// [`Error::AccuracyNotMet`] when X leaves a relative residual above √ε (as [`lyap`](crate::lyap)).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::lyap_descriptor;
/// // E ẋ = A x + w with E = diag(2, 1): the scalar Gramians q/(−2aₖeₖ) on the diagonal.
/// let a = mat![[-1.0, 0.0], [0.0, -3.0]];
/// let e = mat![[2.0, 0.0], [0.0, 1.0]];
/// let q = mat![[4.0, 0.0], [0.0, 6.0]];
/// let x = lyap_descriptor(a.as_ref(), e.as_ref(), q.as_ref()).unwrap();
/// assert!((x[(0, 0)] - 1.0).abs() < 1e-15 && (x[(1, 1)] - 1.0).abs() < 1e-15);
/// let res = &a * &x * e.transpose() + &e * &x * a.transpose() + &q;
/// assert!(res.norm_max() < 1e-14);
/// ```
pub fn lyap_descriptor(
    a: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    solve(a, e, q, false)
}

/// Solves the generalized discrete Lyapunov equation **A X Aᵀ − E X Eᵀ + Q = 0** (MATLAB's
/// `dlyap(A, Q, [], E)`), E nonsingular.
///
/// A unique solution exists iff λᵢλⱼ ≠ 1 for all eigenvalues of the pencil A − λE; if all
/// |λ| < 1 and Q ≥ 0, X ≥ 0 is the stationary covariance of E xₖ₊₁ = A xₖ + wₖ, E\[wwᵀ\] = Q.
/// With E = I it is [`dlyap`](super::dlyap).
///
/// # Algorithm
/// As [`lyap_descriptor`], with S Y Sᵀ − T Y Tᵀ = −Q₀ᵀQQ₀ (Penzl 1998; SLICOT `sg03ad`).
///
/// # Errors
/// As [`lyap_descriptor`], with [`Error::SingularEquation`] when some
/// |λᵢλⱼ − 1| ≤ 10·n·ε·max(1, max|λ|)² (its `gap` and `tolerance` reported over
/// max(1, max|λ|)², which keeps them finite for eigenvalues beyond 10¹⁵⁴).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::dlyap_descriptor;
/// // 2 xₖ₊₁ = xₖ + wₖ, var w = 3: x = 3/(4 − 1) = 1.
/// let x = dlyap_descriptor(mat![[1.0]].as_ref(), mat![[2.0]].as_ref(), mat![[3.0]].as_ref())
///     .unwrap();
/// assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
/// ```
pub fn dlyap_descriptor(
    a: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    solve(a, e, q, true)
}

/// Both equations: validation, then [`solve_equilibrated`] on the equilibrated pencil, verified
/// in the original units.
fn solve(
    a: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    discrete: bool,
) -> Result<Mat<f64>> {
    let n = check_square_finite("a", a)?;
    check_shape("e", e, n, n, "the size of A")?;
    linalg::check_finite("e", e)?;
    check_rhs("q", q, n, n)?;
    if n == 0 {
        return Ok(padded::zeros(0, 0));
    }
    let symmetric = is_symmetric(q);
    let solver = if discrete { "dlyap" } else { "lyap" };
    let verified = |x: Mat<f64>| {
        let rel = relative_residual(a, e, q, &x, discrete);
        super::accurate_enough(solver, x, rel)
    };
    let Some((rows, cols)) = crate::linalg::balance::ruiz_equilibration(&[a, e]) else {
        return verified(solve_equilibrated(a, e, q, discrete, symmetric)?);
    };
    // D_r(A − λE)D_c has the eigenvalues of A − λE; X = D_c X̃ D_c solves the equation with
    // D_r Q D_r (powers of 2: exact).
    let a_s = padded::from_fn(n, n, |i, j| rows[i] * a[(i, j)] * cols[j]);
    let e_s = padded::from_fn(n, n, |i, j| rows[i] * e[(i, j)] * cols[j]);
    let q_s = padded::from_fn(n, n, |i, j| rows[i] * q[(i, j)] * rows[j]);
    // An error here is final: the equilibrated pencil's tests are the meaningful ones.
    let x = solve_equilibrated(
        a_s.as_ref(),
        e_s.as_ref(),
        q_s.as_ref(),
        discrete,
        symmetric,
    )?;
    let x = padded::from_fn(n, n, |i, j| cols[i] * x[(i, j)] * cols[j]);
    let rel = relative_residual(a, e, q, &x, discrete);
    if rel <= 100.0 * n as f64 * f64::EPSILON {
        return Ok(x);
    }
    // As for the standard equations: equilibration follows A and E alone, so a solution it
    // produced is checked in the original units and the unequilibrated one kept if better.
    match solve_equilibrated(a, e, q, discrete, symmetric) {
        Ok(plain) if relative_residual(a, e, q, &plain, discrete) < rel => verified(plain),
        _ => super::accurate_enough(solver, x, rel),
    }
}

/// ‖Res‖_F over the sum of its terms' norms: A X Eᵀ + E X Aᵀ + Q, resp. A X Aᵀ − E X Eᵀ + Q.
fn relative_residual(
    a: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: &Mat<f64>,
    discrete: bool,
) -> f64 {
    use crate::linalg::{combination, norm_fro};
    let (first, second) = if discrete {
        (
            mul3(a, x.as_ref(), a.transpose()),
            mul3(e, x.as_ref(), e.transpose()),
        )
    } else {
        (
            mul3(a, x.as_ref(), e.transpose()),
            mul3(e, x.as_ref(), a.transpose()),
        )
    };
    let sign = if discrete { -1.0 } else { 1.0 };
    let res = combination(&[(1.0, first.as_ref()), (sign, second.as_ref()), (1.0, q)]);
    linalg::relative_residual(
        res.as_ref(),
        &[
            norm_fro(first.as_ref()),
            norm_fro(second.as_ref()),
            norm_fro(q),
        ],
    )
}

/// The QZ form, the singularity tests and the kernel, on the pencil as given.
fn solve_equilibrated(
    a: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    discrete: bool,
    symmetric: bool,
) -> Result<Mat<f64>> {
    let n = a.nrows();
    linalg::lu_checked("e", e)?;
    let qz = RealQz::new(a, e)?;
    let eigenvalues = pencil_eigenvalues(&qz, norm1(e))?;
    let largest = eigenvalues.iter().map(|l| l.norm()).fold(0.0f64, f64::max);
    let scale = 10.0 * n as f64 * f64::EPSILON;
    if discrete {
        // |λμ − 1| ≤ 10nε·max(1, |λ|)², both sides over max(1, |λ|)² so that eigenvalues beyond
        // 10¹⁵⁴ do not overflow the test into "inf ≤ inf" (gap and tolerance are reported so).
        let big = largest.max(1.0);
        check_pairs(
            "dlyap",
            &eigenvalues,
            &eigenvalues,
            |_, _| scale,
            |l, mu| ((l / big) * (mu / big) - 1.0 / (big * big)).norm(),
        )?;
    } else {
        check_pairs(
            "lyap",
            &eigenvalues,
            &eigenvalues,
            |_, _| scale * largest,
            |l, mu| (l + mu).norm(),
        )?;
    }
    let rhs = mul3(qz.q.transpose(), q, qz.q.as_ref());
    let rhs = padded::from_fn(n, n, |i, j| -rhs[(i, j)]);
    let y = quasi_triangular_pencil_lyapunov(qz.s.as_ref(), qz.t.as_ref(), rhs.as_ref(), discrete);
    let x = mul3(qz.z.as_ref(), y.as_ref(), qz.z.transpose());
    linalg::check_result("Lyapunov solution", x.as_ref())?;
    Ok(if symmetric {
        symmetric_part(x.as_ref())
    } else {
        x
    })
}

/// The pencil's eigenvalues from its QZ form (both members of a complex pair); an infinite one
/// means E is singular to working precision.
fn pencil_eigenvalues(qz: &RealQz, e_norm: f64) -> Result<Vec<Complex64>> {
    let mut out = Vec::with_capacity(qz.order());
    for block in qz.blocks() {
        let Some(lambda) = qz.block_eigenvalue(block, e_norm) else {
            let (k, _) = block;
            return Err(Error::Singular {
                what: "e",
                rcond: qz.t[(k, k)].abs() / e_norm,
            });
        };
        out.push(lambda);
        if block.1 == 2 {
            out.push(lambda.conj());
        }
    }
    Ok(out)
}
