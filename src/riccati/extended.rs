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
//! stable deflating subspace, from the ordered real QZ form ([`RealQz`]), gives
//! X = U₂(EU₁)⁻¹; the leading rows give the gain from the subspace too,
//! U₃ = R̂⁻¹(L_top U Λ − M_top U), K = −U₃U₁⁻¹ with Λ = T₁₁⁻¹S₁₁ — so neither X nor K is
//! computed from R⁻¹, whose rounding error the Hamiltonian G = BR⁻¹Bᵀ carries into X.

use super::problem::{eigenvalue_condition, Problem};
use crate::error::{Error, Result};
use crate::linalg::real_qz::RealQz;
use crate::linalg::{self, mul, norm_fro, relative_residual, symmetric_part};
use faer::Mat;

/// X and K of the CARE of `p` (R symmetric positive definite, possibly ill-conditioned) from the
/// stable deflating subspace of its extended pencil (see the module documentation), and the
/// reciprocal condition of EU₁; not yet verified.
pub(crate) fn extended_pencil_solution(p: &Problem) -> Result<SubspaceSolution> {
    let n = p.n();
    let m = p.b.ncols();
    let input_scale = input_equilibration(p);
    let equilibrated = p.in_input_units(&input_scale);
    let sigma = norm_scaling(&equilibrated);
    let pencil = compressed_pencil(&equilibrated, sigma);
    let mut qz = RealQz::new(pencil.m.as_ref(), pencil.l.as_ref())?;
    let l_norm = linalg::norm1(pencil.l.as_ref());
    let m_norm = linalg::norm1(pencil.m.as_ref());
    check_off_axis(&qz, &pencil, m_norm, l_norm)?;
    let count = qz.reorder(l_norm, |e| e.is_some_and(|lambda| lambda.re < 0.0))?;
    if count != n {
        let infinite: usize = qz
            .blocks()
            .into_iter()
            .filter(|&b| qz.block_eigenvalue(b, l_norm).is_none())
            .map(|b| b.1)
            .sum();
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
        qz.t.as_ref().submatrix(0, 0, n, n),
        qz.s.as_ref().submatrix(0, 0, n, n).to_owned(),
    );
    let lz = &pencil.l_top * &z1;
    let mz = &pencil.m_top * &z1;
    let u3 = upper_triangular_solve(pencil.r_hat.as_ref(), &(&lz * &lambda) - &mz);
    // The basis of the unbalanced pencil's subspace: U = DŨ.
    let d = &pencil.d;
    let u1 = Mat::from_fn(n, n, |i, j| z1[(i, j)] * d[i]);
    let u2 = Mat::from_fn(n, n, |i, j| z1[(n + i, j)] * d[n + i]);
    let u3 = Mat::from_fn(m, n, |i, j| u3[(i, j)] * d[2 * n + i]);
    let eu1 = match &p.e {
        Some(e) => e * &u1,
        None => u1.clone(),
    };
    // X = σ·U₂(EU₁)⁻¹ and K = −U₃U₁⁻¹, from (EU₁)ᵀXᵀ = U₂ᵀ and U₁ᵀKᵀ = −U₃ᵀ.
    let singular = |rcond: f64| Error::NoStabilizingSolution {
        equation: "care",
        reason: format!(
            "the stable deflating subspace's U1 block is numerically singular (rcond {rcond:.2e})"
        ),
        unstable_poles: Vec::new(),
    };
    let factor = |what, a: &Mat<f64>| {
        linalg::lu_checked(what, a.as_ref()).map_err(|e| match e {
            Error::Singular { rcond, .. } => singular(rcond),
            other => other,
        })
    };
    let eu1_lu = factor("E·U1", &eu1)?;
    let rcond = eu1_lu.rcond;
    let u1_lu = factor("U1", &u1)?;
    let xt = eu1_lu.solve_transpose(u2.transpose());
    let x = symmetric_part(Mat::from_fn(n, n, |i, j| sigma * xt[(j, i)]).as_ref());
    let kt = u1_lu.solve_transpose(u3.transpose());
    // K = DK̃ in the original inputs u = Dũ.
    let k = Mat::from_fn(m, n, |i, j| -kt[(j, i)] * input_scale[i]);
    linalg::check_result("care solution", x.as_ref())?;
    Ok(SubspaceSolution { x, k, rcond })
}

/// What [`extended_pencil_solution`] gives: X, K and the reciprocal condition of EU₁.
pub(crate) struct SubspaceSolution {
    pub x: Mat<f64>,
    pub k: Mat<f64>,
    pub rcond: f64,
}

/// D = diag(dⱼ), powers of 2, bringing every nonzero column of B to within a factor √2 of the
/// largest column norm. The input change u = Dũ (B̃ = BD, R̃ = DRD, S̃ = SD; X unchanged,
/// K = DK̃) is exact, and without it inputs in very different units leave ‖B‖ — and the norm
/// scaling σ — to the largest column: when this path was first tried on random CAREs with
/// R = I and B's columns 10⁴·⁵ apart (without the Newton steps that now follow it there), the
/// forward error was 1.4·10⁻⁵ without it, 3·10⁻¹² with it; on CAREX 2.2 (κ(R) = 4·10⁸) it is
/// 1.0·10⁻¹² without, 5.8·10⁻¹⁴ with (80-digit reference; scipy 3.1·10⁻¹³).
fn input_equilibration(p: &Problem) -> Vec<f64> {
    let column_norms: Vec<f64> = (0..p.b.ncols())
        .map(|j| p.b.as_ref().col(j).norm_l2())
        .collect();
    let largest = column_norms.iter().copied().fold(0.0f64, f64::max);
    let limit = linalg::balance::MAX_EXPONENT;
    column_norms
        .iter()
        .map(|&c| {
            if c > 0.0 && largest.is_finite() {
                let k = (largest / c).log2().round() as i32;
                linalg::balance::pow2(k.clamp(-limit, limit))
            } else {
                1.0
            }
        })
        .collect()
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
    m_top: Mat<f64>,
    l_top: Mat<f64>,
    r_hat: Mat<f64>,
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
        m_top: qm.as_ref().submatrix(0, 0, m, 2 * n).to_owned(),
        l_top: ql.as_ref().submatrix(0, 0, m, 2 * n).to_owned(),
        r_hat: qm.as_ref().submatrix(0, 2 * n, m, m).to_owned(),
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

/// U⁻¹B for U upper triangular (nonsingular): faer's triangular solve.
fn upper_triangular_solve(u: faer::MatRef<'_, f64>, mut b: Mat<f64>) -> Mat<f64> {
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(u, b.as_mut(), faer::Par::Seq);
    b
}

/// Refuses an eigenvalue whose real part cannot be told from 0:
/// |Re λ| ≤ 10·dim·ε·(‖M̃‖₁ + |λ|‖L̃‖₁)·κ(λ), κ(λ) = 1/|yᴴL̃x| for unit right and left
/// eigenvectors (the first-order bound on |δλ| for perturbations of size ε‖·‖ of the pencil),
/// as the Hamiltonian solver's boundary test does. κ is computed only for eigenvalues near the
/// axis relative to their own size, or to the pencil's scale for small ones: a close pair far
/// from the axis has ill-conditioned members whose real parts are nevertheless resolved.
/// Infinite eigenvalues are not on the axis.
fn check_off_axis(qz: &RealQz, pencil: &CompressedPencil, m_norm: f64, l_norm: f64) -> Result<()> {
    let dim = qz.order();
    for block in qz.blocks() {
        let Some(lambda) = qz.block_eigenvalue(block, l_norm) else {
            continue;
        };
        let screen = super::BOUNDARY_TOLERANCE * lambda.norm().max(m_norm / l_norm);
        if lambda.re.abs() > screen {
            continue;
        }
        let kappa = eigenvalue_condition(&pencil.m, Some(&pencil.l), lambda, m_norm);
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

/// The relative residual of the equation as the two it is equivalent to, evaluated without
/// R⁻¹: the closed-loop form (A − BK)ᵀXE + EᵀX(A − BK) + Q − SK − KᵀSᵀ + KᵀRK = 0 (which
/// equals the Riccati residual plus (K − K*)ᵀR(K − K*), K* the exact gain of X) and the gain
/// equation RK = BᵀXE + Sᵀ; the larger of the two relative residuals.
pub(crate) fn two_equation_residual(p: &Problem, x: &Mat<f64>, k: &Mat<f64>) -> f64 {
    let xe = p.times_e(x);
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
