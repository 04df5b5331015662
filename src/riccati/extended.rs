//! The CARE through its extended pencil, which never forms R⁻¹: the solver for an
//! ill-conditioned R.
//!
//! The stabilising solution spans the stable deflating subspace [I; XE; −K] of
//!
//! ```text
//!         [  A    0    B ]       [ E   0   0 ]
//!   M  =  [ −Q  −Aᵀ   −S ] , L = [ 0   Eᵀ  0 ]
//!         [  Sᵀ   Bᵀ   R ]       [ 0   0   0 ]
//! ```
//!
//! (Van Dooren, SIAM J. Sci. Stat. Comput. 2 (1981); Arnold & Laub, Proc. IEEE 72 (1984)).
//! The m infinite eigenvalues are removed by a QR factorisation of the last block column
//! W = [B; −S; R] (full column rank even when R is singular): Qᵂᵀ(M, L) has m leading rows
//! [M_top, R̂] and a 2n-order pencil (M̃, L̃) below, with the same finite eigenvalues. Its
//! stable deflating subspace, from the ordered QZ form ([`ComplexQz`]), gives
//! X = U₂(EU₁)⁻¹; the leading rows give the gain from the subspace too,
//! U₃ = R̂⁻¹(L_top U Λ − M_top U), K = −U₃U₁⁻¹ with Λ = T₁₁⁻¹S₁₁ — so neither X nor K is
//! computed from R⁻¹, whose rounding error the Hamiltonian G = BR⁻¹Bᵀ carries into X.

// The triangular substitutions index the eigenvector and the pencil with the same offsets.
#![allow(clippy::needless_range_loop)]

use super::problem::{verify, Problem};
use super::RiccatiSolution;
use crate::error::{Error, Result};
use crate::linalg::qz::{ComplexQz, PencilEigenvalue};
use crate::linalg::{self, mul, norm_fro, relative_residual, symmetric_part, CheckedLu};
use faer::Mat;
use num_complex::Complex64;

type C = Complex64;

/// Solves the CARE of `p` (R symmetric positive definite, possibly ill-conditioned) through the
/// extended pencil; see the module documentation.
pub(crate) fn care_extended(p: &Problem, e_lu: Option<CheckedLu>) -> Result<RiccatiSolution> {
    let n = p.n();
    let m = p.b.ncols();
    let sigma = norm_scaling(p);
    let pencil = compressed_pencil(p, sigma);
    let mut qz = ComplexQz::new(pencil.m.as_ref(), pencil.l.as_ref())?;
    let l_norm = linalg::norm1(pencil.l.as_ref());
    let m_norm = linalg::norm1(pencil.m.as_ref());
    check_off_axis(&qz, m_norm, l_norm)?;
    let stable = |e: PencilEigenvalue| e.finite(l_norm).is_some_and(|lambda| lambda.re < 0.0);
    let count = qz.reorder(stable)?;
    if count != n {
        let infinite = (0..2 * n)
            .filter(|&k| qz.eigenvalue(k).finite(l_norm).is_none())
            .count();
        let reason = if infinite > 0 {
            format!(
                "{infinite} eigenvalue(s) of the extended pencil are infinite to working \
                 precision (R is singular at this precision), {count} stable, not {n}"
            )
        } else {
            format!("the extended pencil has {count} stable eigenvalues, not {n}")
        };
        return Err(Error::NoStabilizingSolution {
            equation: "care",
            reason,
            unstable_poles: Vec::new(),
        });
    }
    let z1 = qz.z.as_ref().subcols(0, n).to_owned();
    // Λ = T₁₁⁻¹S₁₁: the closed loop in the basis U (T₁₁ is nonsingular, its eigenvalues finite).
    let lambda = upper_triangular_solve(
        qz.t.as_ref().submatrix(0, 0, n, n).to_owned(),
        qz.s.as_ref().submatrix(0, 0, n, n).to_owned(),
    );
    let lz = &pencil.l_top * &z1;
    let mz = &pencil.m_top * &z1;
    let u3 = upper_triangular_solve(pencil.r_hat.clone(), &(&lz * &lambda) - &mz);
    // The basis of the unbalanced pencil's subspace: U = DŨ.
    let d = &pencil.d;
    let u1 = Mat::from_fn(n, n, |i, j| z1[(i, j)] * d[i]);
    let u2 = Mat::from_fn(n, n, |i, j| z1[(n + i, j)] * d[n + i]);
    let u3 = Mat::from_fn(m, n, |i, j| u3[(i, j)] * d[2 * n + i]);
    let eu1 = match &p.e {
        Some(e) => complex(e.as_ref()) * &u1,
        None => u1.clone(),
    };
    let (eu1_inv_t, rcond) = transposed_inverse_times(&eu1, &u2)?;
    let (u1_inv_t, _) = transposed_inverse_times(&u1, &u3)?;
    // X = σ·U₂(EU₁)⁻¹ and K = −U₃U₁⁻¹, formed as transposes of (EU₁)⁻ᵀU₂ᵀ and U₁⁻ᵀU₃ᵀ.
    let x = symmetric_part(Mat::from_fn(n, n, |i, j| sigma * eu1_inv_t[(j, i)].re).as_ref());
    let k = Mat::from_fn(m, n, |i, j| -u1_inv_t[(j, i)].re);
    linalg::check_result("care solution", x.as_ref())?;
    let residual = two_equation_residual(p, &x, &k);
    verify(
        "care",
        p,
        e_lu.as_ref(),
        x,
        k,
        (residual, rcond),
        |l, scale| l.re >= -super::verification_margin(n) * scale,
    )
}

/// X = σY with σ² = ‖Q‖₁‖R‖₁/‖B‖₁², a power of 2: the Hamiltonian solver's ‖Q‖/‖G‖ scaling with
/// ‖G‖ ≈ ‖B‖²/‖R‖, which balances the Q block of the pencil against its R block. (Scaling the
/// input variable and row as well was tried on the CAREX collection and lost digits on
/// examples that the symplectic balancing below handles alone.)
fn norm_scaling(p: &Problem) -> f64 {
    let (b, q, r) = (
        linalg::norm1(p.b.as_ref()),
        linalg::norm1(p.q.as_ref()),
        linalg::norm1(p.r.as_ref()),
    );
    let sigma = (q * r).sqrt() / b;
    if sigma.is_finite() && sigma > 0.0 {
        linalg::balance::pow2(sigma.log2().round() as i32)
    } else {
        1.0
    }
}

/// The extended pencil of the equation in Y = X/σ (Q, S, R divided by σ), compressed.
struct CompressedPencil {
    /// The 2n-order pencil (M̃, L̃) with the finite eigenvalues.
    m: Mat<f64>,
    l: Mat<f64>,
    /// The m leading rows of Qᵂᵀ M and Qᵂᵀ L (first 2n columns) and R̂ (Qᵂᵀ W = [R̂; 0]).
    m_top: Mat<C>,
    l_top: Mat<C>,
    r_hat: Mat<C>,
    /// The balancing: the pencil above is D⁻¹(M, L)D, its subspace basis Ũ that of U = DŨ.
    d: Vec<f64>,
}

fn compressed_pencil(p: &Problem, sigma: f64) -> CompressedPencil {
    let (n, m) = (p.n(), p.b.ncols());
    let dim = 2 * n + m;
    let full_m = Mat::from_fn(dim, dim, |i, j| {
        let (row, col) = (i / n.max(1), j / n.max(1));
        match (row.min(2), col.min(2)) {
            (0, 0) => p.a[(i, j)],
            (0, 1) => 0.0,
            (0, _) => p.b[(i, j - 2 * n)],
            (1, 0) => -p.q[(i - n, j)] / sigma,
            (1, 1) => -p.a[(j - n, i - n)],
            (1, _) => -p.s[(i - n, j - 2 * n)] / sigma,
            (_, 0) => p.s[(j, i - 2 * n)] / sigma,
            (_, 1) => p.b[(j - n, i - 2 * n)],
            _ => p.r[(i - 2 * n, j - 2 * n)] / sigma,
        }
    });
    let e = |i: usize, j: usize| match &p.e {
        Some(e) => e[(i, j)],
        None => f64::from(u8::from(i == j)),
    };
    let full_l = Mat::from_fn(dim, dim, |i, j| {
        if i < n && j < n {
            e(i, j)
        } else if (n..2 * n).contains(&i) && (n..2 * n).contains(&j) {
            e(j - n, i - n)
        } else {
            0.0
        }
    });
    let d = symplectic_balancing(&full_m, &full_l, n);
    let full_m = Mat::from_fn(dim, dim, |i, j| full_m[(i, j)] * d[j] / d[i]);
    let full_l = Mat::from_fn(dim, dim, |i, j| full_l[(i, j)] * d[j] / d[i]);
    let w = full_m.as_ref().subcols(2 * n, m).to_owned();
    let qw = w.qr().compute_Q();
    let qm = qw.transpose() * &full_m;
    let ql = qw.transpose() * &full_l;
    CompressedPencil {
        m: qm.as_ref().submatrix(m, 0, 2 * n, 2 * n).to_owned(),
        l: ql.as_ref().submatrix(m, 0, 2 * n, 2 * n).to_owned(),
        m_top: complex(qm.as_ref().submatrix(0, 0, m, 2 * n)),
        l_top: complex(ql.as_ref().submatrix(0, 0, m, 2 * n)),
        r_hat: complex(qm.as_ref().submatrix(0, 2 * n, m, m)),
        d,
    }
}

/// D = diag(D_x, D_x⁻¹, D_u) of powers of 2 such that D⁻¹(M, L)D has balanced rows and
/// columns: LAPACK `dgebal`'s scaling of |M| + |L| (`linalg::balance`), with the state and
/// costate factors then replaced by their geometric compromise dᵢ = (d_xᵢ/d_μᵢ)^½ so that the
/// balanced pencil is again the extended pencil of a CARE, in Ỹ = D_xXD_x (Benner, SIAM J. Sci.
/// Comput. 22 (2001); scipy's `solve_continuous_are` does the same).
fn symplectic_balancing(full_m: &Mat<f64>, full_l: &Mat<f64>, n: usize) -> Vec<f64> {
    let dim = full_m.nrows();
    let magnitude = Mat::from_fn(dim, dim, |i, j| full_m[(i, j)].abs() + full_l[(i, j)].abs());
    let Some(mut d) = linalg::balance::diagonal_balance(magnitude.as_ref()) else {
        return vec![1.0; dim];
    };
    for i in 0..n {
        let k = ((d[i].log2() - d[n + i].log2()) / 2.0).round() as i32;
        d[i] = linalg::balance::pow2(k);
        d[n + i] = linalg::balance::pow2(-k);
    }
    d
}

fn complex(a: faer::MatRef<'_, f64>) -> Mat<C> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| C::new(a[(i, j)], 0.0))
}

/// U⁻¹B for U upper triangular (nonsingular), by back-substitution.
fn upper_triangular_solve(u: Mat<C>, mut b: Mat<C>) -> Mat<C> {
    let n = u.nrows();
    for col in 0..b.ncols() {
        for i in (0..n).rev() {
            let mut v = b[(i, col)];
            for j in i + 1..n {
                v -= u[(i, j)] * b[(j, col)];
            }
            b[(i, col)] = v / u[(i, i)];
        }
    }
    b
}

/// (A⁻ᵀBᵀ, rcond₁(A)) for square complex A; `Error::NoStabilizingSolution` when A is
/// numerically singular (the subspace is not a graph: no stabilising solution).
fn transposed_inverse_times(a: &Mat<C>, b: &Mat<C>) -> Result<(Mat<C>, f64)> {
    use faer::linalg::solvers::Solve;
    let n = a.nrows();
    let at = a.transpose().to_owned();
    let lu = at.partial_piv_lu();
    let inv = lu.solve(Mat::<C>::identity(n, n).as_ref());
    let norm1 = |x: &Mat<C>| {
        (0..x.ncols())
            .map(|j| (0..x.nrows()).map(|i| x[(i, j)].norm()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let rcond = 1.0 / (norm1(&at) * norm1(&inv));
    if !(rcond > n as f64 * f64::EPSILON) {
        return Err(Error::NoStabilizingSolution {
            equation: "care",
            reason: format!(
                "the stable deflating subspace's U1 block is numerically singular (rcond {rcond:.2e})"
            ),
            unstable_poles: Vec::new(),
        });
    }
    // A solve with the factors, not a product with the explicit inverse (which is not
    // backward stable).
    Ok((lu.solve(b.transpose().to_owned().as_ref()), rcond))
}

/// Refuses an eigenvalue whose real part cannot be told from 0: |Re λ| ≤ 10·dim·ε·(‖M̃‖ +
/// |λ|‖L̃‖)·‖x‖‖y‖/|yᴴT x| (the first-order bound on |δλ| for perturbations of size ε‖·‖ of
/// the pencil, x, y its right and left eigenvectors in the triangular form), as the Hamiltonian
/// solver's boundary test does. Infinite eigenvalues are not on the axis.
fn check_off_axis(qz: &ComplexQz, m_norm: f64, l_norm: f64) -> Result<()> {
    let dim = qz.order();
    for k in 0..dim {
        let e = qz.eigenvalue(k);
        let Some(lambda) = e.finite(l_norm) else {
            continue;
        };
        // Only eigenvalues near the axis relative to their own size (or to the pencil's scale,
        // for small ones) need their condition number: a close pair far from the axis (a
        // conjugate pair with a small imaginary part) has ill-conditioned members whose real
        // parts are nevertheless resolved.
        let screen = super::BOUNDARY_TOLERANCE * lambda.norm().max(m_norm / l_norm);
        if lambda.re.abs() > screen {
            continue;
        }
        let kappa = triangular_eigenvalue_condition(qz, k);
        let tolerance =
            10.0 * dim as f64 * f64::EPSILON * (m_norm + lambda.norm() * l_norm) * kappa;
        if !(lambda.re.abs() > tolerance) {
            return Err(Error::EigenvalueOnBoundary {
                equation: "care",
                eigenvalue: lambda,
                distance: lambda.re.abs(),
                tolerance,
            });
        }
    }
    Ok(())
}

/// ‖x‖‖y‖/|yᴴTx| for the eigenvalue at position k of the triangular pencil (S, T): x and y
/// from back- and forward substitution with βS − αT (whose k-th diagonal entry vanishes); a
/// zero pivot (a repeated eigenvalue) is replaced by ε times the matrix scale, so that a
/// defective eigenvalue gets a huge, not an infinite, condition number.
fn triangular_eigenvalue_condition(qz: &ComplexQz, k: usize) -> f64 {
    let dim = qz.order();
    let (alpha, beta) = (qz.s[(k, k)], qz.t[(k, k)]);
    let a = |i: usize, j: usize| beta * qz.s[(i, j)] - alpha * qz.t[(i, j)];
    let scale = (beta.norm() * linalg_norm(&qz.s) + alpha.norm() * linalg_norm(&qz.t))
        .max(f64::MIN_POSITIVE);
    let pivot = |i: usize| {
        let d = a(i, i);
        if d.norm() < f64::EPSILON * scale {
            C::new(f64::EPSILON * scale, 0.0)
        } else {
            d
        }
    };
    let mut x = vec![C::new(0.0, 0.0); dim];
    x[k] = C::new(1.0, 0.0);
    for i in (0..k).rev() {
        let mut v = C::new(0.0, 0.0);
        for j in i + 1..=k {
            v -= a(i, j) * x[j];
        }
        x[i] = v / pivot(i);
    }
    // yᴴA = 0 with y_k = 1: conj(y_i)·A_ii = −Σ_{k≤j<i} conj(y_j)·A_ji.
    let mut yc = vec![C::new(0.0, 0.0); dim];
    yc[k] = C::new(1.0, 0.0);
    for i in k + 1..dim {
        let mut v = C::new(0.0, 0.0);
        for j in k..i {
            v -= yc[j] * a(j, i);
        }
        yc[i] = v / pivot(i);
    }
    let mut ytx = C::new(0.0, 0.0);
    for i in k..dim {
        for j in 0..=k.min(i) {
            // T is upper triangular: only j ≤ i contributes, and x_j = 0 beyond k.
            ytx += yc[i] * qz.t[(i, j)] * x[j];
        }
    }
    let norm = |v: &[C]| v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let kappa = norm(&x) * norm(&yc) / ytx.norm();
    if kappa.is_finite() {
        kappa
    } else {
        f64::INFINITY
    }
}

fn linalg_norm(a: &Mat<C>) -> f64 {
    a.norm_l2()
}

/// The relative residual of the equation as the two it is equivalent to, evaluated without
/// R⁻¹: the closed-loop form (A − BK)ᵀXE + EᵀX(A − BK) + Q − SK − KᵀSᵀ + KᵀRK = 0 (which
/// equals the Riccati residual plus (K − K*)ᵀR(K − K*), K* the exact gain of X) and the gain
/// equation RK = BᵀXE + Sᵀ; the larger of the two relative residuals.
fn two_equation_residual(p: &Problem, x: &Mat<f64>, k: &Mat<f64>) -> f64 {
    let xe = match &p.e {
        Some(e) => mul(x.as_ref(), e.as_ref()),
        None => x.clone(),
    };
    let atxe = mul(p.a.transpose(), xe.as_ref());
    let bk = mul(p.b.as_ref(), k.as_ref());
    let kbxe = mul(bk.transpose(), xe.as_ref());
    let sk = mul(p.s.as_ref(), k.as_ref());
    let rk = mul(p.r.as_ref(), k.as_ref());
    let krk = mul(k.transpose(), rk.as_ref());
    let closed_loop = linalg::combination(&[
        (1.0, atxe.as_ref()),
        (1.0, atxe.transpose()),
        (-1.0, kbxe.as_ref()),
        (-1.0, kbxe.transpose()),
        (1.0, p.q.as_ref()),
        (-1.0, sk.as_ref()),
        (-1.0, sk.transpose()),
        (1.0, krk.as_ref()),
    ]);
    // Normwise backward error: products of norms, as the pair (X, K) is the unknown. The
    // terms themselves (e.g. KᵀRK, O(1) while ‖R‖‖K‖² is not) cannot be evaluated to
    // their own size when R is ill-conditioned.
    let (na, nb, nq, nr, ns) = (
        norm_fro(p.a.as_ref()),
        norm_fro(p.b.as_ref()),
        norm_fro(p.q.as_ref()),
        norm_fro(p.r.as_ref()),
        norm_fro(p.s.as_ref()),
    );
    let (nxe, nk) = (norm_fro(xe.as_ref()), norm_fro(k.as_ref()));
    let closed_loop_rel = relative_residual(
        closed_loop.as_ref(),
        &[
            2.0 * na * nxe,
            2.0 * nb * nk * nxe,
            nq,
            2.0 * ns * nk,
            nr * nk * nk,
        ],
    );
    let btxe = mul(p.b.transpose(), xe.as_ref());
    let gain = linalg::combination(&[
        (1.0, rk.as_ref()),
        (-1.0, btxe.as_ref()),
        (-1.0, p.s.transpose()),
    ]);
    let gain_rel = relative_residual(gain.as_ref(), &[nr * nk, nb * nxe, ns]);
    closed_loop_rel.max(gain_rel)
}
