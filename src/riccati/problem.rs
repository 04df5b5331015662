//! Validation of Riccati data and its reduction to the standard form both solvers work on:
//! E eliminated (Ã = E⁻¹A, B̃ = E⁻¹B, Y = EᵀXE) and the cross term eliminated
//! (A_s = Ã − B̃R⁻¹Sᵀ, Q_s = Q − SR⁻¹Sᵀ), with G = B̃R⁻¹B̃ᵀ.

use super::balance::SymplecticScaling;
use super::extended::Equation;
use super::Balancing;
use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::schur::{eigenvalues, real_schur, RealSchur};
use crate::linalg::{
    self, check_finite, check_shape, lu_checked, mul, require_symmetric, symmetric_part, transpose,
    CheckedLu,
};
use faer::{Mat, MatRef};
use num_complex::Complex64;
use std::cell::Cell;

/// Validated data of a Riccati equation (owned; Q, R symmetrised).
pub(crate) struct Problem {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub q: Mat<f64>,
    pub r: Mat<f64>,
    pub s: Mat<f64>,
    pub e: Option<Mat<f64>>,
    /// The norm scaling X = σY of the paths that compute a basis of the graph of Y.
    pub norm_scaling: NormScaling,
}

/// How σ in X = σY is chosen ([`norm_scaling`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NormScaling {
    /// σ = (‖Q‖₁/‖G‖₁)^½, balancing σG against Q/σ: the Hamiltonian's or pencil's
    /// off-diagonal blocks of equal size, which resolves eigenvalues near the boundary that
    /// their coupling sets (CAREX 2.4: ±√2·ε from blocks εI instead of ε²I and I).
    Weights,
    /// σ the estimate of ‖X‖ from the scalar equation of the norms, which keeps Y of order one
    /// where the dynamics set X rather than the weights: the second attempt when the first
    /// fails ([`norm_scaling`]).
    SolutionSize,
}

/// The data of an equation without descriptor (E = I) as views, for the small-plant fast
/// paths, which copy them onto the stack: either a [`Problem`]'s or the caller's own after
/// [`Problem::validate`] has accepted them, in which case Q and R are symmetric only to the
/// validation's tolerance and the copies symmetrise them, with the arithmetic of
/// [`Problem::new`].
#[derive(Clone, Copy)]
pub(crate) struct Views<'a> {
    pub a: MatRef<'a, f64>,
    pub b: MatRef<'a, f64>,
    pub q: MatRef<'a, f64>,
    pub r: MatRef<'a, f64>,
    pub s: Option<MatRef<'a, f64>>,
}

impl Views<'_> {
    pub fn n(&self) -> usize {
        self.a.nrows()
    }
}

/// The scaling w of [`crate::cost::unit_weight_scaling`] when
/// [`Problem::in_unit_input_weights`] changes the input units by it (more than one input and
/// a diagonal of R not already in [½, 2]), `None` when it keeps them.
fn unit_change(r: MatRef<'_, f64>) -> Option<Vec<f64>> {
    crate::cost::unit_weight_scaling(r).filter(|w| w.len() > 1 && w.iter().any(|&x| x != 1.0))
}

impl Problem {
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
        s: Option<MatRef<'_, f64>>,
        e: Option<MatRef<'_, f64>>,
    ) -> Result<Self> {
        Self::validate(a, b, q, r, s, e)?;
        let (n, m) = (a.nrows(), b.ncols());
        Ok(Self {
            a: a.to_padded(),
            b: b.to_padded(),
            q: symmetric_part(q),
            r: symmetric_part(r),
            s: s.map(|s| s.to_padded())
                .unwrap_or_else(|| padded::zeros(n, m)),
            e: e.map(|e| e.to_padded()),
            norm_scaling: NormScaling::Weights,
        })
    }

    /// The tests of [`Problem::new`], in its order, without the copies: shapes, finite
    /// entries, Q and R symmetric to [`require_symmetric`]'s tolerance.
    pub fn validate(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
        s: Option<MatRef<'_, f64>>,
        e: Option<MatRef<'_, f64>>,
    ) -> Result<()> {
        let n = a.nrows();
        check_shape("a", a, n, n, "square")?;
        let m = b.ncols();
        check_shape("b", b, n, m, "rows = order of a")?;
        check_shape("q", q, n, n, "same as a")?;
        check_shape("r", r, m, m, "inputs × inputs (columns of b)")?;
        if let Some(s) = s {
            check_shape("s", s, n, m, "same as b")?;
        }
        if let Some(e) = e {
            check_shape("e", e, n, n, "same as a")?;
        }
        for (name, mat) in [
            ("a", Some(a)),
            ("b", Some(b)),
            ("q", Some(q)),
            ("r", Some(r)),
            ("s", s),
            ("e", e),
        ] {
            if let Some(mat) = mat {
                check_finite(name, mat)?;
            }
        }
        require_symmetric("q", q)?;
        require_symmetric("r", r)
    }

    /// The data as views, `None` with a descriptor.
    pub fn views(&self) -> Option<Views<'_>> {
        self.e.is_none().then(|| Views {
            a: self.a.as_ref(),
            b: self.b.as_ref(),
            q: self.q.as_ref(),
            r: self.r.as_ref(),
            s: Some(self.s.as_ref()),
        })
    }

    /// Whether [`Problem::in_unit_input_weights`] leaves an equation whose weight is `r` in
    /// its units.
    pub fn keeps_input_units(r: MatRef<'_, f64>) -> bool {
        unit_change(r).is_none()
    }

    pub fn n(&self) -> usize {
        self.a.nrows()
    }

    /// The same equation in the inputs u = Dũ, D = diag(`d`) of powers of 2 (exact):
    /// B̃ = BD, R̃ = DRD, S̃ = SD; X is unchanged and K = DK̃.
    pub fn in_input_units(&self, d: &[f64]) -> Problem {
        let (n, m) = (self.n(), self.b.ncols());
        Problem {
            a: self.a.clone(),
            b: padded::from_fn(n, m, |i, j| self.b[(i, j)] * d[j]),
            q: self.q.clone(),
            r: padded::from_fn(m, m, |i, j| d[i] * self.r[(i, j)] * d[j]),
            s: padded::from_fn(n, m, |i, j| self.s[(i, j)] * d[j]),
            e: self.e.clone(),
            norm_scaling: self.norm_scaling,
        }
    }

    /// The same equation in the states x = Tx', T = diag(`t`) of powers of 2 (exact):
    /// A' = T⁻¹AT, B' = T⁻¹B, Q' = TQT, S' = TS, E' = T⁻¹ET; X' = TXT and K' = KT.
    pub fn in_state_units(&self, t: &[f64]) -> Problem {
        let (n, m) = (self.n(), self.b.ncols());
        let similar = |a: &Mat<f64>| padded::from_fn(n, n, |i, j| a[(i, j)] * t[j] / t[i]);
        Problem {
            a: similar(&self.a),
            b: padded::from_fn(n, m, |i, j| self.b[(i, j)] / t[i]),
            q: padded::from_fn(n, n, |i, j| t[i] * self.q[(i, j)] * t[j]),
            r: self.r.clone(),
            s: padded::from_fn(n, m, |i, j| t[i] * self.s[(i, j)]),
            e: self.e.as_ref().map(similar),
            norm_scaling: self.norm_scaling,
        }
    }

    /// The equation in the input units that give R a diagonal in [½, 2]
    /// ([`unit_weight_scaling`](crate::cost::unit_weight_scaling)), and those units D
    /// (u = Dũ, so K = DK̃): the solvers see a weight R = diag(1, 10⁻²⁰) — a choice of units —
    /// as the identity, and their conditioning tests (rcond of R, of R + BᵀXB) as what they
    /// are in every choice of units. Unchanged (D = I) when a diagonal entry of R is not
    /// positive (a DARE's singular R), and for a single input, whose scale no test or
    /// routing decision depends on (a scalar R has condition 1).
    pub fn in_unit_input_weights(self) -> (Problem, Vec<f64>) {
        match unit_change(self.r.as_ref()) {
            Some(w) => {
                let d: Vec<f64> = w.iter().map(|x| 1.0 / x).collect();
                (self.in_input_units(&d), d)
            }
            None => {
                let m = self.r.nrows();
                (self, vec![1.0; m])
            }
        }
    }

    /// Y = EᵀXE, the unknown of the reduced equation ([`Reduced`]) from X.
    pub fn reduced_unknown(&self, x: &Mat<f64>) -> Mat<f64> {
        match &self.e {
            None => x.clone(),
            Some(e) => symmetric_part(mul(e.transpose(), self.times_e(x).as_ref()).as_ref()),
        }
    }

    /// X·E (X itself without a descriptor).
    pub fn times_e(&self, x: &Mat<f64>) -> Mat<f64> {
        match &self.e {
            Some(e) => mul(x.as_ref(), e.as_ref()),
            None => x.clone(),
        }
    }
}

/// The standard-form problem the deflating-subspace methods solve, and how to map back.
pub(crate) struct Reduced {
    /// Ã = E⁻¹A (before the cross term is eliminated).
    pub a_e: Mat<f64>,
    /// A_s = E⁻¹A − E⁻¹B R⁻¹ Sᵀ.
    pub a: Mat<f64>,
    /// B̃ = E⁻¹B.
    pub b: Mat<f64>,
    /// Q_s = Q − S R⁻¹ Sᵀ.
    pub q: Mat<f64>,
    /// G = B̃ R⁻¹ B̃ᵀ.
    pub g: Mat<f64>,
    /// LU of the R the cross term was eliminated with.
    pub r_lu: CheckedLu,
    /// LU of E, if a descriptor was given.
    pub e_lu: Option<CheckedLu>,
    /// The problem's choice of σ.
    pub norm_scaling: NormScaling,
}

impl Reduced {
    /// Reduces `p`, eliminating the cross term with `r` (p.r itself, or a regularised R for a
    /// DARE whose R is singular).
    pub fn new(p: &Problem, r: &Mat<f64>) -> Result<Self> {
        let e_lu = match &p.e {
            Some(e) => Some(crate::linalg::lu_checked_equilibrated("e", e.as_ref())?),
            None => None,
        };
        let (a, b) = match &e_lu {
            Some(lu) => (lu.solve(p.a.as_ref()), lu.solve(p.b.as_ref())),
            None => (p.a.clone(), p.b.clone()),
        };
        let r_lu = lu_checked("r", r.as_ref())?;
        let r_inv_st = r_lu.solve(transpose(p.s.as_ref()).as_ref());
        let r_inv_bt = r_lu.solve(transpose(b.as_ref()).as_ref());
        let b_r_inv_st = mul(b.as_ref(), r_inv_st.as_ref());
        let a_s = linalg::combination(&[(1.0, a.as_ref()), (-1.0, b_r_inv_st.as_ref())]);
        let s_r_inv_st = mul(p.s.as_ref(), r_inv_st.as_ref());
        let q_s =
            linalg::symmetric_combination(&[(1.0, p.q.as_ref()), (-1.0, s_r_inv_st.as_ref())]);
        let g = symmetric_part(mul(b.as_ref(), r_inv_bt.as_ref()).as_ref());
        Ok(Self {
            a_e: a,
            a: a_s,
            b,
            q: q_s,
            g,
            r_lu,
            e_lu,
            norm_scaling: p.norm_scaling,
        })
    }

    /// X = E⁻ᵀ Y E⁻¹ (the solution of the original equation from the reduced one).
    pub fn to_original(&self, y: &Mat<f64>) -> Mat<f64> {
        match &self.e_lu {
            None => y.clone(),
            Some(lu) => {
                let z = lu.solve_transpose(y.as_ref());
                let x = transpose(lu.solve_transpose(transpose(z.as_ref()).as_ref()).as_ref());
                symmetric_part(x.as_ref())
            }
        }
    }
}

/// σ of [`NormScaling::SolutionSize`]: the positive solution of the scalar equation whose data
/// are the norms a = ‖A_s‖₁, g = ‖G‖₁ and q = ‖Q_s‖₁ — 2ax − gx² + q = 0 (CARE),
/// x = a²x/(1 + gx) + q (DARE) — an estimate of ‖X‖, exact for one state, rounded to a power
/// of 2 so that σG and Q/σ are exact.
///
/// Where the weights set X (gq ≫ a²) this is about the classical (q/g)^½ of
/// [`NormScaling::Weights`]. Where unstable dynamics set it (q → 0, or g → 0 with R large) it
/// is ~2a/g (CARE) or ~(a² − 1)/g (DARE), the size of the solution that only stabilises; the
/// classical σ there makes Y = X/σ as large as (a²/gq)^½ — for a random unstable plant with
/// Q = 10⁻³⁰(CCᵀ + I), ‖Y‖ ~ 10¹⁵, U₁ numerically singular and the equation refused, which
/// scipy and slycot solve (`tests/riccati_lqr.rs`, the weight-scaling sweep). Where A is
/// stable and the weights tiny, X ~ q/a is far below σ ~ a/g: Y is then small, its relative
/// digits are lost in the basis, and Newton's refinement, which converges from Y = 0 there,
/// restores them. It is the second choice, not the first, because it unbalances the blocks
/// that resolve eigenvalues near the boundary (CAREX 2.4 is refused with it from ε = 10⁻¹⁰).
///
/// 1 when G = 0, or when the root is not a positive finite number (overflowing data).
fn solution_size_scaling(equation: Equation, a: f64, g: f64, q: f64) -> f64 {
    if !(g > 0.0) {
        return 1.0;
    }
    // √(gq) as a product of roots: no overflow where the root itself is representable.
    let root_gq = g.sqrt() * q.sqrt();
    let x = match equation {
        Equation::Care => (a + a.hypot(root_gq)) / g,
        // g x² − c x − q = 0 with c = a² + gq − 1; the form without cancellation for c < 0.
        Equation::Dare => {
            let c = a * a + root_gq * root_gq - 1.0;
            let discriminant = c.hypot(2.0 * root_gq);
            if c >= 0.0 {
                (c + discriminant) / (2.0 * g)
            } else {
                2.0 * q / (discriminant - c)
            }
        }
    };
    if x.is_finite() && x > 0.0 {
        linalg::balance::pow2(x.log2().round() as i32)
    } else {
        1.0
    }
}

/// σ of the reduced data's [`NormScaling`] (1 when Q or G vanishes, for the weights' σ).
fn norm_scaling(red: &Reduced, equation: Equation) -> f64 {
    let norm = |m: &Mat<f64>| linalg::norm1(m.as_ref());
    let (qn, gn) = (norm(&red.q), norm(&red.g));
    match red.norm_scaling {
        NormScaling::Weights => weights_scaling(qn, gn),
        NormScaling::SolutionSize => solution_size_scaling(equation, norm(&red.a), gn, qn),
    }
}

/// σ of [`NormScaling::Weights`] from ‖Q‖₁ and ‖G‖₁: (q/g)^½, or √q/√g where the quotient
/// under- or overflows (Q and R both scaled by 10⁻³⁰⁰: q/g = 10⁻⁶⁰⁰ rounded to 0 made Q/σ
/// infinite); 1 when either vanishes.
#[inline(always)]
pub(crate) fn weights_scaling(q: f64, g: f64) -> f64 {
    if !(q > 0.0 && g > 0.0) {
        return 1.0;
    }
    let sigma = (q / g).sqrt();
    if sigma > 0.0 && sigma.is_finite() {
        sigma
    } else {
        q.sqrt() / g.sqrt()
    }
}

/// The norm scaling σ ([`norm_scaling`]) and, with [`Balancing::On`], the symplectic
/// balancing of the matrix both solvers build from (A_s, σG, Q_s/σ); `balanced` records whether
/// the balancing changed anything (for `with_balancing_fallback`).
pub(crate) fn basis_scaling(
    red: &Reduced,
    equation: Equation,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> (f64, Option<SymplecticScaling>) {
    let sigma = norm_scaling(red, equation);
    let scaling = match balancing {
        Balancing::On => SymplecticScaling::balance(&red.a, &red.g, &red.q, sigma),
        Balancing::Off => None,
    };
    balanced.set(scaling.is_some());
    (sigma, scaling)
}

/// The stable invariant subspace of a reordered Schur form and the solution it defines.
pub(crate) struct StableSubspace {
    /// Y = σ·U₂U₁⁻¹ (symmetrised).
    pub y: Mat<f64>,
    /// Reciprocal condition number of U₁.
    pub rcond: f64,
    /// The leading n×n block T₁₁ of the reordered form (the stable eigenvalues).
    pub t11: Mat<f64>,
    /// U₁, the upper half of the basis (of the balanced matrix if `scaling` is set).
    pub u1: Mat<f64>,
    /// The LU factors of U₁.
    pub u1_lu: CheckedLu,
    /// The balancing the basis was computed under, if any.
    pub scaling: Option<SymplecticScaling>,
}

impl StableSubspace {
    /// The subspace of H from that of the balanced T⁻¹HT, T = diag(D, D⁻¹): U = TU', so
    /// Y = D⁻¹Y'D⁻¹ and U₁ = DU₁' (kept as U₁' and D, see [`newton_step_in_subspace`]);
    /// `rcond` stays that of the balanced U₁', the matrix Y was computed from.
    pub fn unbalanced(self, scaling: SymplecticScaling) -> Self {
        let n = self.y.nrows();
        let y = padded::from_fn(n, n, |i, j| self.y[(i, j)] / (scaling.d(i) * scaling.d(j)));
        Self {
            y,
            scaling: Some(scaling),
            ..self
        }
    }
}

/// The invariant subspace of the eigenvalues with Re < 0 of `schur` (of the scaled Hamiltonian,
/// or of the Cayley transform of the symplectic pencil) and Y = σ·U₂U₁⁻¹ from it. The subspace
/// must have dimension n; `spectrum` names the matrix in the error otherwise.
pub(crate) fn stable_subspace_solution(
    equation: &'static str,
    spectrum: &str,
    mut schur: RealSchur,
    n: usize,
    sigma: f64,
) -> Result<StableSubspace> {
    let stable = schur.reorder(|l| l.re < 0.0)?;
    if stable != n {
        return Err(Error::NoStabilizingSolution {
            equation,
            reason: format!("{spectrum} has {stable} stable eigenvalues, not {n}"),
            unstable_poles: Vec::new(),
        });
    }
    let u1 = schur.z.submatrix(0, 0, n, n);
    let u2 = schur.z.submatrix(n, 0, n, n);
    let u1_lu = lu_checked("U11", u1).map_err(|err| match err {
        Error::Singular { rcond, .. } => Error::NoStabilizingSolution {
            equation,
            reason: format!(
                "the stable subspace has no graph form (U11 singular, rcond {rcond:.3e}): (A, B) is not stabilisable or the solution is unbounded"
            ),
            unstable_poles: Vec::new(),
        },
        other => other,
    })?;
    // X U₁ = U₂ ⇔ U₁ᵀ X = U₂ᵀ (X symmetric).
    let y = u1_lu.solve_transpose(transpose(u2.as_ref()).as_ref());
    let y = padded::from_fn(n, n, |i, j| sigma * 0.5 * (y[(i, j)] + y[(j, i)]));
    Ok(StableSubspace {
        y,
        rcond: u1_lu.rcond,
        t11: schur.t.submatrix(0, 0, n, n).to_padded(),
        u1: u1.to_padded(),
        u1_lu,
        scaling: None,
    })
}

/// A Newton step for either equation in the coordinates of the stable basis. When the closed
/// loop at the Schur solution is A_cl = U₁ Z U₁⁻¹ with Z upper quasi-triangular (Z = T₁₁ for the
/// CARE, a rational function of T₁₁ for the DARE), Δ = U₁⁻ᵀEU₁⁻¹ turns the step's Lyapunov or
/// Stein equation into one for E with coefficient Z: with J the reversal and F = JZᵀJ (upper
/// quasi-triangular), `kernel(F, Z, −J·U₁ᵀ Res U₁)` returns JE by back-substitution.
/// No Schur form is computed; the operator carries the subspace's rounding amplified by κ(U₁),
/// which is why callers accept the step only if it lowers the residual.
pub(crate) fn newton_step_in_subspace(
    basis: &StableSubspace,
    z: &Mat<f64>,
    res: &Mat<f64>,
    kernel: fn(MatRef<'_, f64>, MatRef<'_, f64>, MatRef<'_, f64>) -> Mat<f64>,
) -> Result<Mat<f64>> {
    use crate::linalg::sylvester::flipped_transpose;
    let n = z.nrows();
    // Under a balancing the basis is DU₁': U₁ᵀResU₁ = U₁'ᵀ(DResD)U₁' and Δ = D⁻¹Δ'D⁻¹.
    let d = |i: usize| basis.scaling.as_ref().map_or(1.0, |s| s.d(i));
    let res = match &basis.scaling {
        Some(_) => padded::from_fn(n, n, |i, j| d(i) * res[(i, j)] * d(j)),
        None => res.clone(),
    };
    let m = linalg::mul3(basis.u1.transpose(), res.as_ref(), basis.u1.as_ref());
    let rhs = padded::from_fn(n, n, |i, j| -m[(n - 1 - i, j)]);
    let je = kernel(
        flipped_transpose(z.as_ref()).as_ref(),
        z.as_ref(),
        rhs.as_ref(),
    );
    let e = padded::from_fn(n, n, |i, j| je[(n - 1 - i, j)]);
    // Δ = U₁⁻ᵀ E U₁⁻¹ = U₁⁻ᵀ (U₁⁻ᵀ Eᵀ)ᵀ.
    let w = basis.u1_lu.solve_transpose(transpose(e.as_ref()).as_ref());
    let delta = basis.u1_lu.solve_transpose(transpose(w.as_ref()).as_ref());
    let delta = padded::from_fn(n, n, |i, j| {
        0.5 * (delta[(i, j)] + delta[(j, i)]) / (d(i) * d(j))
    });
    linalg::check_result("Newton correction", delta.as_ref())?;
    Ok(delta)
}

/// The common end of both solvers: K and the residual finite, the closed loop stable
/// (`unstable(λ, ‖E⁻¹(A − BK)‖₁)` tells an unstable pole), then the solution with its diagnostics.
pub(crate) fn verify(
    equation: &'static str,
    p: &Problem,
    e_lu: Option<&CheckedLu>,
    x: Mat<f64>,
    k: Mat<f64>,
    (residual, rcond): (f64, f64),
    unstable: impl Fn(Complex64, f64) -> bool,
) -> Result<super::RiccatiSolution> {
    linalg::check_result("Riccati gain", k.as_ref())?;
    if !residual.is_finite() {
        // The solution is finite but its terms (e.g. AᵀX with ‖A‖ near 1e300) are not: the
        // result cannot be verified in double precision.
        return Err(Error::Overflow {
            what: "Riccati residual (the equation's terms)",
        });
    }
    let (poles, scale) = closed_loop_poles(p, e_lu, &k)?;
    let unstable_poles: Vec<_> = poles
        .iter()
        .copied()
        .filter(|&l| unstable(l, scale))
        .collect();
    if !unstable_poles.is_empty() {
        return Err(Error::NoStabilizingSolution {
            equation,
            reason: "the computed solution does not stabilise the closed loop".into(),
            unstable_poles,
        });
    }
    Ok(super::RiccatiSolution {
        x,
        k,
        poles,
        residual,
        rcond,
    })
}

/// Eigenvalues of E⁻¹(A − B K), the closed loop, and the closed loop's 1-norm (the scale of the
/// continuous stability margin).
fn closed_loop_poles(
    p: &Problem,
    e_lu: Option<&CheckedLu>,
    k: &Mat<f64>,
) -> Result<(Vec<Complex64>, f64)> {
    let acl = &p.a - mul(p.b.as_ref(), k.as_ref());
    let acl = match e_lu {
        Some(lu) => lu.solve(acl.as_ref()),
        None => acl,
    };
    poles_and_scale(acl)
}

/// The eigenvalues of a closed-loop matrix and the scale of its stability margin: the balanced
/// 1-norm, since ‖A − BK‖₁ itself grows with a change of state units and would call well-damped
/// poles of a plant in mixed units unresolved.
pub(crate) fn poles_and_scale(acl: Mat<f64>) -> Result<(Vec<Complex64>, f64)> {
    let acl = linalg::balance::balanced(acl.as_ref()).unwrap_or(acl);
    Ok((eigenvalues(acl.as_ref())?, linalg::norm1(acl.as_ref())))
}

/// The real Schur form of `h` (the scaled Hamiltonian, or the Cayley transform of the symplectic
/// pencil) once no eigenvalue is on the imaginary axis by [`unresolved_axis_eigenvalue`];
/// otherwise [`Error::EigenvalueOnBoundary`], with the eigenvalue mapped back to the equation's
/// own spectrum by `to_spectrum` (the identity for the CARE, the inverse Cayley map for the DARE).
pub(crate) fn schur_off_boundary(
    equation: &'static str,
    h: &Mat<f64>,
    to_spectrum: impl Fn(Complex64) -> Complex64,
) -> Result<RealSchur> {
    // Finite data can still scale to an infinite entry (σG near the top of the range): an
    // overflow of the solver's own matrix, not a non-finite argument of the caller's.
    if !h.as_ref().is_all_finite() {
        return Err(Error::Overflow {
            what: "the scaled Hamiltonian or Cayley-transformed symplectic pencil",
        });
    }
    let schur = real_schur(h.as_ref())?;
    if let Some((lambda, distance, tolerance)) = unresolved_axis_eigenvalue(h, &schur.eigenvalues())
    {
        return Err(Error::EigenvalueOnBoundary {
            equation,
            eigenvalue: to_spectrum(lambda),
            distance,
            tolerance,
        });
    }
    Ok(schur)
}

/// The first eigenvalue of `h` whose real part cannot be told from zero: |Re λ| ≤ 10·N·ε·‖H‖₁·κ(λ),
/// κ(λ) = ‖x‖‖y‖/|yᴴx| the eigenvalue's condition number from its right and left eigenvectors.
///
/// Eigenvalues with |Re λ| > √ε·‖H‖₁ are accepted without computing κ. For the others the
/// condition number decides: an eigenvalue pair on the axis with a Jordan block is split by
/// floating point into ±δ with δ ~ √(ε‖H‖) and has κ ~ 1/δ, so it is refused (CAREX 2.5), while a
/// well-conditioned eigenvalue genuinely 10⁻¹² from the axis is accepted (CAREX 2.8).
/// Returns (λ, |Re λ|, threshold).
fn unresolved_axis_eigenvalue(
    h: &Mat<f64>,
    eigenvalues: &[Complex64],
) -> Option<(Complex64, f64, f64)> {
    let dim = h.nrows();
    let hnorm = linalg::norm1(h.as_ref()).max(f64::MIN_POSITIVE);
    let screen = super::BOUNDARY_TOLERANCE * hnorm;
    for &lambda in eigenvalues {
        if lambda.re.abs() > screen {
            continue;
        }
        let kappa = eigenvalue_condition(h, None, lambda, hnorm);
        let threshold = 10.0 * dim as f64 * f64::EPSILON * hnorm * kappa;
        if !(lambda.re.abs() > threshold) {
            return Some((lambda, lambda.re.abs(), threshold));
        }
    }
    None
}

/// κ(λ) by two steps of inverse iteration for the right and left eigenvectors (complex LU of
/// H − μL, L = I unless given, with μ a hair off λ): 1/|yᴴLx| for unit x, y, the first-order
/// sensitivity of λ to perturbations of the pencil; ∞ when the iteration breaks down. `scale`
/// is the pencil's norm (the size of the offset of μ).
pub(crate) fn eigenvalue_condition(
    h: &Mat<f64>,
    l: Option<&Mat<f64>>,
    lambda: Complex64,
    scale: f64,
) -> f64 {
    use faer::linalg::solvers::Solve;
    let dim = h.nrows();
    let zero = Complex64::new(0.0, 0.0);
    let l_entry = |i: usize, j: usize| match l {
        Some(l) => Complex64::new(l[(i, j)], 0.0),
        None if i == j => Complex64::new(1.0, 0.0),
        None => zero,
    };
    let mu = lambda + Complex64::new(1e-10 * scale, 1e-10 * scale);
    let shifted = padded::from_fn(dim, dim, |i, j| {
        Complex64::new(h[(i, j)], 0.0) - mu * l_entry(i, j)
    });
    let lu = shifted.partial_piv_lu();
    let normalize = |v: Mat<Complex64>| {
        let nrm = v.norm_l2();
        padded::from_fn(dim, 1, |i, _| v[(i, 0)] / nrm)
    };
    let start = padded::from_fn(dim, 1, |i, _| {
        Complex64::new(1.0 + (i as f64 * 0.618).fract(), 0.3)
    });
    let mut x = normalize(lu.solve(start.as_ref()));
    let mut y = normalize(lu.solve_adjoint(start.as_ref()));
    for _ in 0..2 {
        x = normalize(lu.solve(x.as_ref()));
        y = normalize(lu.solve_adjoint(y.as_ref()));
    }
    let mut dot = zero;
    for i in 0..dim {
        let lx: Complex64 = (0..dim).map(|j| l_entry(i, j) * x[(j, 0)]).sum();
        dot += y[(i, 0)].conj() * lx;
    }
    let kappa = 1.0 / dot.norm();
    if kappa.is_finite() {
        kappa
    } else {
        f64::INFINITY
    }
}
