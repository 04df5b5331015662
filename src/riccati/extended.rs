//! The CARE and the DARE through their extended pencils, which never form R⁻¹ nor, for the
//! DARE, invert any part of the pencil: the CARE's solver for an ill-conditioned R, and the
//! DARE's second opinion where the Cayley transform loses the subspace.
//!
//! The stabilising solution spans the stable deflating subspace [I; XE; −K] of
//!
//! ```text
//!  CARE:  [  A    0    B ]       [ E   0   0 ]      DARE:  [  A   0   B ]       [ E   0   0 ]
//!    M =  [ −Q  −Aᵀ   −S ] , L = [ 0   Eᵀ  0 ]        M =  [ −Q   Eᵀ −S ] , L = [ 0   Aᵀ  0 ]
//!         [  Sᵀ   Bᵀ   R ]       [ 0   0   0 ]             [  Sᵀ  0   R ]       [ 0  −Bᵀ  0 ]
//! ```
//!
//! (Van Dooren, SIAM J. Sci. Stat. Comput. 2 (1981); Arnold & Laub, Proc. IEEE 72 (1984)),
//! stable meaning Re λ < 0 resp. |λ| < 1. The m infinite eigenvalues are removed by a QR
//! factorisation of the last block column W = [B; −S; R] (full column rank even when R is
//! singular): Qᵂᵀ(M, L) has m leading rows [M_top, R̂] and a 2n-order pencil (M̃, L̃) below, with
//! the same finite eigenvalues (L's last block column is zero). Its stable deflating subspace,
//! from the ordered real QZ form ([`RealQz`]), gives X = U₂(EU₁)⁻¹; the leading rows give the
//! gain from the subspace too, U₃ = R̂⁻¹(L_top U Λ − M_top U), K = −U₃U₁⁻¹ with Λ = T₁₁⁻¹S₁₁ —
//! so neither X nor K is computed from R⁻¹, whose rounding error G = BR⁻¹Bᵀ carries into X. A
//! singular A only adds eigenvalues at 0 and ∞ to the DARE's pencil, which QZ handles as any
//! other.

use super::problem::{eigenvalue_condition, Problem};
use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::real_qz::RealQz;
use crate::linalg::{self, mul, norm_fro, relative_residual, symmetric_part};
use faer::Mat;
use num_complex::Complex64;

/// Which equation's pencil: it decides the blocks, the stable side and the boundary test.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Equation {
    Care,
    Dare,
}

impl Equation {
    fn name(self) -> &'static str {
        match self {
            Self::Care => "care",
            Self::Dare => "dare",
        }
    }

    fn is_stable(self, lambda: Complex64) -> bool {
        match self {
            Self::Care => lambda.re < 0.0,
            Self::Dare => lambda.norm() < 1.0,
        }
    }

    /// The distance of λ from the stability boundary: |Re λ| resp. ||λ| − 1|.
    fn boundary_distance(self, lambda: Complex64) -> f64 {
        match self {
            Self::Care => lambda.re.abs(),
            Self::Dare => (lambda.norm() - 1.0).abs(),
        }
    }
}

/// X and K of the CARE or DARE of `p` (for the CARE: R symmetric positive definite, possibly
/// ill-conditioned; for the DARE R may be singular) from the stable deflating subspace of its
/// extended pencil (see the module documentation), and the reciprocal condition of the EU₁ it
/// was computed from; not yet verified.
///
/// The pencil is first balanced as a whole ([`symplectic_balancing`]). That equalises the
/// pencil, not X: when X spans many decades across the states, the rows of the basis block U₁
/// fall to about 1/√X_ii and U₁ loses the digits X needs (DAREX 2.3, A = [[0, ε], [0, 0]],
/// X = diag(1, 1 + ε²): after balancing rcond(Ũ₁) is 7·10⁻⁹ at ε = 10¹¹ with a forward error
/// of 10⁻³, 6·10⁻¹¹ at 10¹³, singular at 10¹⁵). While the balanced basis has rcond(Ũ₁) < √ε
/// and its rows call for units spread over at least 2^[`UNIT_SPREAD`], the states are
/// therefore rescaled (x = Tx', exact powers of 2) by the units that equalise each state's rows
/// of Ũ₁ and Ũ₂ (cᵢ² = ‖row i of Ũ₁‖/‖row i of Ũ₂‖, as X' = TXT with T = D_xC would), the
/// rescaled equation's pencil is solved without further balancing, and the solution mapped
/// back (X = T⁻¹X'T⁻¹, K = K'T⁻¹); a rescaled attempt is kept only if its basis is better
/// conditioned. DAREX 2.3 is so solved after one or two rescalings to forward errors
/// ≤ 5·10⁻¹⁵ for ε up to 3.7·10¹⁷.
pub(crate) fn extended_pencil_solution(
    p: &Problem,
    equation: Equation,
    sigma: Option<f64>,
) -> Result<SubspaceSolution> {
    let mut best = pencil_attempt(p, equation, Balance::Symplectic { sigma })?;
    let mut units = vec![1.0; p.n()];
    for _ in 0..MAX_STATE_RESCALINGS {
        if best.basis_rcond >= RESCALE_STATES_BELOW {
            break;
        }
        let Some(more) = best.units.take() else {
            break;
        };
        let next_units: Vec<f64> = units.iter().zip(&more).map(|(t, c)| t * c).collect();
        let rescaled = p.in_state_units(&next_units);
        let fixed = Balance::Fixed {
            sigma: best.sigma,
            input_scale: best.input_scale.clone(),
        };
        match pencil_attempt(&rescaled, equation, fixed) {
            Ok(next) if next.basis_rcond > best.basis_rcond => {
                best = next.in_original_states(&next_units);
                units = next_units;
            }
            _ => break,
        }
    }
    best.solution
}

/// rcond of the balanced basis block Ũ₁ below which the states are rescaled
/// ([`extended_pencil_solution`]): √ε, below which X = U₂U₁⁻¹ has lost more than half its digits.
const RESCALE_STATES_BELOW: f64 = super::BOUNDARY_TOLERANCE;
/// Rescalings at most: each moves a state's units by up to 1/√ε (a row of Ũ₁ at rounding level
/// reads as ε), so three reach any X representable in double precision.
const MAX_STATE_RESCALINGS: usize = 3;

/// How the pencil is scaled before its QZ form: input equilibration, norm scaling and
/// symplectic balancing, or (for the rescaled states) the input units and σ of the attempt the
/// units came from and no balancing, which would undo the rescaling. σ is kept because the
/// units equalise the rows of the basis of the equation in X/σ; recomputed from the rescaled
/// data (Q' = TQT spans the decades X did) it mixed the state and input rows in the compression
/// (DAREX 2.3 at ε = 3.7·10¹³: forward error 2·10⁻³ instead of 10⁻¹⁶).
enum Balance {
    /// `sigma`: the caller's norm scaling, or `None` for [`norm_scaling`]'s.
    Symplectic {
        sigma: Option<f64>,
    },
    Fixed {
        sigma: f64,
        input_scale: Vec<f64>,
    },
}

/// One solution of the pencil: the solution if U₁ has a graph form, the reciprocal condition of
/// the basis block Ũ₁ it was computed from (0 if singular), and the state units that would
/// equalise the basis rows (`None` if they are all 1).
struct Attempt {
    solution: Result<SubspaceSolution>,
    basis_rcond: f64,
    units: Option<Vec<f64>>,
    /// The norm scaling and input units the pencil was built with.
    sigma: f64,
    input_scale: Vec<f64>,
}

impl Attempt {
    /// The attempt on the equation in the states x = Tx' (T = diag(`t`)) read in the original
    /// states: X = T⁻¹X'T⁻¹, K = K'T⁻¹ (exact: powers of 2).
    fn in_original_states(self, t: &[f64]) -> Self {
        let solution = self.solution.map(|sub| {
            let (n, m) = (sub.x.nrows(), sub.k.nrows());
            SubspaceSolution {
                x: padded::from_fn(n, n, |i, j| sub.x[(i, j)] / (t[i] * t[j])),
                k: padded::from_fn(m, n, |i, j| sub.k[(i, j)] / t[j]),
                rcond: sub.rcond,
            }
        });
        Self { solution, ..self }
    }
}

/// cᵢ·dᵢ with cᵢ = 2^round(½·log₂(‖row i of Ũ₁‖/‖row i of Ũ₂‖)) (row norms read as at least
/// ε) and dᵢ the balancing's state factor; `None` unless the cᵢ spread over at least
/// [`UNIT_SPREAD`]: an ill-conditioned U₁ whose rows are balanced is not a matter of units, and
/// another QZ form would be spent for nothing.
fn units_of_basis(z1: &Mat<f64>, d: &[f64]) -> Option<Vec<f64>> {
    let n = z1.ncols();
    let row_norm = |i: usize| z1.as_ref().row(i).norm_l2().max(f64::EPSILON);
    let exponents: Vec<i32> = (0..n)
        .map(|i| (0.5 * (row_norm(i) / row_norm(n + i)).log2()).round() as i32)
        .collect();
    let spread = exponents.iter().max()? - exponents.iter().min()?;
    (spread >= UNIT_SPREAD).then(|| {
        exponents
            .iter()
            .zip(d)
            .map(|(&k, di)| linalg::balance::pow2(k) * di)
            .collect()
    })
}

/// log₂ of the least spread max cᵢ/min cᵢ of the units of [`units_of_basis`] worth a rescaling:
/// basis rows 2⁸ apart (DAREX 2.3 at ε = 10¹¹: 2⁵²).
const UNIT_SPREAD: i32 = 10;

/// The pencil of `p` (balanced or not) in its ordered real QZ form, and the solution from its
/// stable deflating subspace (see [`Attempt`]).
fn pencil_attempt(p: &Problem, equation: Equation, balance: Balance) -> Result<Attempt> {
    let n = p.n();
    let m = p.b.ncols();
    let (input_scale, sigma) = match balance {
        Balance::Symplectic { sigma } => {
            let input_scale = input_equilibration(p, equation);
            let sigma =
                sigma.unwrap_or_else(|| norm_scaling(&p.in_input_units(&input_scale), equation));
            (input_scale, sigma)
        }
        Balance::Fixed {
            sigma,
            ref input_scale,
        } => (input_scale.clone(), sigma),
    };
    let equilibrated = p.in_input_units(&input_scale);
    let balanced = matches!(balance, Balance::Symplectic { .. });
    let pencil = compressed_pencil(&equilibrated, sigma, equation, balanced);
    let mut qz = RealQz::new(pencil.m.as_ref(), pencil.l.as_ref())?;
    let l_norm = linalg::norm1(pencil.l.as_ref());
    let m_norm = linalg::norm1(pencil.m.as_ref());
    check_off_boundary(&qz, &pencil, (m_norm, l_norm), equation)?;
    let count = qz.reorder(l_norm, |e| {
        e.is_some_and(|lambda| equation.is_stable(lambda))
    })?;
    if count != n {
        let infinite: usize = qz
            .blocks()
            .into_iter()
            .filter(|&b| qz.block_eigenvalue(b, l_norm).is_none())
            .map(|b| b.1)
            .sum();
        let reason = if infinite > 0 && equation == Equation::Care {
            format!(
                "{infinite} eigenvalue(s) of the extended pencil are infinite to working \
                 precision (R is singular at this precision), {count} stable, not {n}"
            )
        } else {
            format!("the extended pencil has {count} stable eigenvalues, not {n}")
        };
        return Err(Error::NoStabilizingSolution {
            equation: equation.name(),
            reason,
            unstable_poles: Vec::new(),
        });
    }
    let z1 = qz.z.as_ref().subcols(0, n).to_padded();
    // Λ = T₁₁⁻¹S₁₁: the closed loop in the basis U (T₁₁ is nonsingular, its eigenvalues finite).
    let lambda = upper_triangular_solve(
        qz.t.as_ref().submatrix(0, 0, n, n),
        qz.s.as_ref().submatrix(0, 0, n, n).to_padded(),
    );
    let lz = mul(pencil.l_top.as_ref(), z1.as_ref());
    let mz = mul(pencil.m_top.as_ref(), z1.as_ref());
    let lz_lambda = mul(lz.as_ref(), lambda.as_ref());
    let u3 = upper_triangular_solve(
        pencil.r_hat.as_ref(),
        linalg::combination(&[(1.0, lz_lambda.as_ref()), (-1.0, mz.as_ref())]),
    );
    // The basis of the unbalanced pencil's subspace: U = DŨ.
    let d = &pencil.d;
    let u1 = padded::from_fn(n, n, |i, j| z1[(i, j)] * d[i]);
    let u2 = padded::from_fn(n, n, |i, j| z1[(n + i, j)] * d[n + i]);
    let u3 = padded::from_fn(m, n, |i, j| u3[(i, j)] * d[2 * n + i]);
    let eu1 = match &p.e {
        Some(e) => mul(e.as_ref(), u1.as_ref()),
        None => u1.clone(),
    };
    // X = σ·U₂(EU₁)⁻¹ and K = −U₃U₁⁻¹, from (EU₁)ᵀXᵀ = U₂ᵀ and U₁ᵀKᵀ = −U₃ᵀ.
    let singular = |rcond: f64| Error::NoStabilizingSolution {
        equation: equation.name(),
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
    let graph = || {
        let eu1_lu = factor("E·U1", &eu1)?;
        let rcond = eu1_lu.rcond;
        let u1_lu = factor("U1", &u1)?;
        let xt = eu1_lu.solve_transpose(u2.transpose());
        let x = symmetric_part(padded::from_fn(n, n, |i, j| sigma * xt[(j, i)]).as_ref());
        let kt = u1_lu.solve_transpose(u3.transpose());
        // K = DK̃ in the original inputs u = Dũ.
        let k = padded::from_fn(m, n, |i, j| -kt[(j, i)] * input_scale[i]);
        linalg::check_result("Riccati solution", x.as_ref())?;
        Ok(SubspaceSolution { x, k, rcond })
    };
    let basis_rcond =
        linalg::lu_checked("U1", z1.as_ref().subrows(0, n)).map_or(0.0, |lu| lu.rcond);
    Ok(Attempt {
        solution: graph(),
        basis_rcond,
        units: units_of_basis(&z1, d),
        sigma,
        input_scale,
    })
}

/// What [`extended_pencil_solution`] gives: X, K and the reciprocal condition of EU₁.
pub(crate) struct SubspaceSolution {
    pub x: Mat<f64>,
    pub k: Mat<f64>,
    pub rcond: f64,
}

/// D = diag(dⱼ), powers of 2, bringing every nonzero column of B to within a factor √2 of the
/// largest column norm (CARE) or of 1 (DARE). The input change u = Dũ (B̃ = BD, R̃ = DRD,
/// S̃ = SD; X unchanged, K = DK̃) is exact, and without it inputs in very different units leave
/// ‖B‖ — and the norm scaling σ — to the largest column: when this path was first tried on
/// random CAREs with R = I and B's columns 10⁴·⁵ apart (without the Newton steps that now
/// follow it there), the forward error was 1.4·10⁻⁵ without it, 3·10⁻¹² with it; on CAREX 2.2
/// (κ(R) = 4·10⁸) it is 1.0·10⁻¹² without, 5.8·10⁻¹⁴ with (80-digit reference; scipy
/// 3.1·10⁻¹³). The DARE's columns go to unit norm because its pencil is not invariant under a
/// common input scale (the CARE's σ absorbs one): B = 10¹⁰⁰·b with R = 1 is R = 10⁻²⁰⁰ with b,
/// whose pencil (B ~ 1, σ ~ ‖Q‖) is solved, while with B's own scale both compressions of the
/// B column lost the x-rows.
fn input_equilibration(p: &Problem, equation: Equation) -> Vec<f64> {
    let column_norms: Vec<f64> = (0..p.b.ncols())
        .map(|j| p.b.as_ref().col(j).norm_l2())
        .collect();
    let largest = column_norms.iter().copied().fold(0.0f64, f64::max);
    let (target, limit) = match equation {
        Equation::Care => (largest, linalg::balance::MAX_EXPONENT),
        Equation::Dare => (1.0, 1000),
    };
    column_norms
        .iter()
        .map(|&c| {
            if c > 0.0 && largest.is_finite() {
                let k = (target / c).log2().round() as i32;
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
/// examples that the symplectic balancing below handles alone.) For the DARE σ is at least
/// ‖Q‖₁: its X ≥ Q does not vanish with R as the CARE's does (X → Q-like as R → 0), and with
/// σ ~ √R the pencil of a cheap-control DARE (R = 10⁻¹⁰⁰, B, Q ~ 1) carried Q/σ = 10⁵⁰ next to
/// R/σ = 10⁻⁵⁰ and read its stable eigenvalues as infinite.
fn norm_scaling(p: &Problem, equation: Equation) -> f64 {
    let (b, q, r) = (
        linalg::norm1(p.b.as_ref()),
        linalg::norm1(p.q.as_ref()),
        linalg::norm1(p.r.as_ref()),
    );
    let balancing_q_and_r = (q * r).sqrt() / b;
    let sigma = match equation {
        Equation::Care => balancing_q_and_r,
        Equation::Dare if balancing_q_and_r.is_finite() => balancing_q_and_r.max(q),
        Equation::Dare => q,
    };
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

fn compressed_pencil(
    p: &Problem,
    sigma: f64,
    equation: Equation,
    balanced: bool,
) -> CompressedPencil {
    let (n, m) = (p.n(), p.b.ncols());
    let dim = 2 * n + m;
    let e = |i: usize, j: usize| match &p.e {
        Some(e) => e[(i, j)],
        None => f64::from(u8::from(i == j)),
    };
    let full_m = padded::from_fn(dim, dim, |i, j| {
        let (row, col) = (i / n.max(1), j / n.max(1));
        match (row.min(2), col.min(2)) {
            (0, 0) => p.a[(i, j)],
            (0, 1) => 0.0,
            (0, _) => p.b[(i, j - 2 * n)],
            (1, 0) => -p.q[(i - n, j)] / sigma,
            (1, 1) => match equation {
                Equation::Care => -p.a[(j - n, i - n)],
                Equation::Dare => e(j - n, i - n),
            },
            (1, _) => -p.s[(i - n, j - 2 * n)] / sigma,
            (_, 0) => p.s[(j, i - 2 * n)] / sigma,
            (_, 1) if equation == Equation::Care => p.b[(j - n, i - 2 * n)],
            (_, 1) => 0.0,
            _ => p.r[(i - 2 * n, j - 2 * n)] / sigma,
        }
    });
    let full_l = padded::from_fn(dim, dim, |i, j| {
        let (row, col) = (i / n.max(1), j / n.max(1));
        match (equation, row.min(2), col.min(2)) {
            (_, 0, 0) => e(i, j),
            (Equation::Care, 1, 1) => e(j - n, i - n),
            (Equation::Dare, 1, 1) => p.a[(j - n, i - n)],
            (Equation::Dare, 2, 1) => -p.b[(j - n, i - 2 * n)],
            _ => 0.0,
        }
    });
    let d = if balanced {
        symplectic_balancing(&full_m, &full_l, n)
    } else {
        vec![1.0; dim]
    };
    let full_m = padded::from_fn(dim, dim, |i, j| full_m[(i, j)] * (d[j] / d[i]));
    let full_l = padded::from_fn(dim, dim, |i, j| full_l[(i, j)] * (d[j] / d[i]));
    let w = full_m.as_ref().subcols(2 * n, m).to_padded();
    let qw = w.qr().compute_Q();
    let qm = mul(qw.transpose(), full_m.as_ref());
    let ql = mul(qw.transpose(), full_l.as_ref());
    CompressedPencil {
        m: qm.as_ref().submatrix(m, 0, 2 * n, 2 * n).to_padded(),
        l: ql.as_ref().submatrix(m, 0, 2 * n, 2 * n).to_padded(),
        m_top: qm.as_ref().submatrix(0, 0, m, 2 * n).to_padded(),
        l_top: ql.as_ref().submatrix(0, 0, m, 2 * n).to_padded(),
        r_hat: qm.as_ref().submatrix(0, 2 * n, m, m).to_padded(),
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
    let magnitude = padded::from_fn(dim, dim, |i, j| full_m[(i, j)].abs() + full_l[(i, j)].abs());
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

/// Refuses an eigenvalue whose side of the stability boundary cannot be told: distance
/// d(λ) = |Re λ| (CARE) or ||λ| − 1| (DARE) ≤ 10·dim·ε·(‖M̃‖₁ + |λ|‖L̃‖₁)·κ(λ), κ(λ) = 1/|yᴴL̃x|
/// for unit right and left eigenvectors (the first-order bound on |δλ| for perturbations of
/// size ε‖·‖ of the pencil), as the Hamiltonian solver's boundary test does. κ is computed only
/// for eigenvalues with d(λ) ≤ √ε times their own size, or the pencil's scale for small ones
/// (the CARE), or times 1 (the DARE, whose boundary has radius 1): a close pair far from the
/// boundary has ill-conditioned members whose side is nevertheless resolved. Infinite
/// eigenvalues are not on the boundary.
fn check_off_boundary(
    qz: &RealQz,
    pencil: &CompressedPencil,
    (m_norm, l_norm): (f64, f64),
    equation: Equation,
) -> Result<()> {
    let dim = qz.order();
    for block in qz.blocks() {
        let Some(lambda) = qz.block_eigenvalue(block, l_norm) else {
            continue;
        };
        let scale = match equation {
            Equation::Care => lambda.norm().max(m_norm / l_norm),
            Equation::Dare => 1.0,
        };
        let distance = equation.boundary_distance(lambda);
        if distance > super::BOUNDARY_TOLERANCE * scale {
            continue;
        }
        let kappa = eigenvalue_condition(&pencil.m, Some(&pencil.l), lambda, m_norm);
        let tolerance =
            10.0 * dim as f64 * f64::EPSILON * (m_norm + lambda.norm() * l_norm) * kappa;
        if !(distance > tolerance) {
            return Err(Error::EigenvalueOnBoundary {
                equation: equation.name(),
                eigenvalue: lambda,
                distance,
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
