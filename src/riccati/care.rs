//! The continuous algebraic Riccati equation.

use super::extended::care_extended;
use super::problem::{
    basis_scaling, newton_step_in_subspace, schur_off_boundary, stable_subspace_solution, verify,
    Problem, Reduced, StableSubspace,
};
use super::{
    absolute, refine, rounding_floor, verification_margin, with_balancing_fallback, Balancing,
    Continuous, Evaluated, FloorWanted, Riccati, RiccatiSolution,
};
use crate::cost::check_positive_definite;
use crate::error::Result;
use crate::linalg::sylvester::quasi_triangular_sylvester;
use crate::linalg::{
    combination, mul, mul3, norm_fro, relative_residual, symmetric_combination, transpose,
};
use crate::lyapunov::lyap;
use faer::Mat;
use std::cell::Cell;

/// Builder for the general CARE **Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0**,
/// gain K = R⁻¹(Bᵀ X E + Sᵀ), closed loop (A − B K, E).
///
/// # Conditions
/// R = Rᵀ > 0; Q = Qᵀ; E nonsingular; a stabilising solution exists — with
/// [[Q, S], [Sᵀ, R]] ≥ 0 this holds iff (E⁻¹A, E⁻¹B) is stabilisable and the Hamiltonian has no
/// eigenvalue on the imaginary axis.
///
/// # Algorithm
/// E is eliminated (Ã = E⁻¹A, B̃ = E⁻¹B, Y = EᵀXE) and so is S (A_s = Ã − B̃R⁻¹Sᵀ,
/// Q_s = Q − SR⁻¹Sᵀ). With the scaling X = σY, σ² = ‖Q_s‖₁/‖G‖₁, G = B̃R⁻¹B̃ᵀ, the Hamiltonian
/// H = [[A_s, −σG], [−Q_s/σ, −A_sᵀ]] is reduced to real Schur form and its n stable eigenvalues
/// are moved to the top (Laub, "A Schur method for solving algebraic Riccati equations",
/// IEEE TAC 24 (1979)); Y = U₂U₁⁻¹ from the Schur vectors. Newton steps (Kleinman, IEEE TAC 13
/// (1968)) refine Y while the relative residual exceeds 10ε and decreases. Finally the closed loop
/// is checked to be stable.
///
/// **Ill-conditioned R** (1-norm rcond < 10⁻²): G = B̃R⁻¹B̃ᵀ carries R⁻¹'s rounding error into
/// X, and Newton refinement cannot remove it (the residual it drives to zero is evaluated with
/// the same G). Such an equation is solved instead through the extended pencil
/// [[A, 0, B], [−Q, −Aᵀ, −S], [Sᵀ, Bᵀ, R]] − λ·diag(E, Eᵀ, 0) (Van Dooren, SIAM J. Sci. Stat.
/// Comput. 2 (1981); Arnold & Laub, Proc. IEEE 72 (1984)): norm scaling and symplectic
/// balancing, a QR compression of its last block column, an ordered real QZ, and
/// X = U₂(EU₁)⁻¹, K = −U₃U₁⁻¹ from the stable deflating subspace — R⁻¹ is never formed. On a
/// family with R = U diag(1, d) Uᵀ the forward error falls from 1.3·10⁻⁷ (Hamiltonian) to
/// 1.4·10⁻¹² at d = 10⁻¹⁰ (`tests/data/ill_conditioned_r.py`). See
/// [`RiccatiSolution::residual`] for what is reported then.
///
/// # Errors
/// [`Error::Shape`](crate::Error::Shape), [`Error::NonFinite`](crate::Error::NonFinite), [`Error::NotSymmetric`](crate::Error::NotSymmetric) (Q, R);
/// [`Error::NotPositiveDefinite`](crate::Error::NotPositiveDefinite) (R); [`Error::Singular`](crate::Error::Singular) (E);
/// [`Error::EigenvalueOnBoundary`](crate::Error::EigenvalueOnBoundary) when the sign of Re λ of a Hamiltonian eigenvalue cannot be
/// resolved: |Re λ| ≤ 10·2n·ε·‖H‖₁·κ(λ), with κ(λ) the eigenvalue's condition number (computed
/// only for |Re λ| ≤ √ε‖H‖₁). An axis eigenvalue with a Jordan block is moved off the axis by
/// O(√ε‖H‖) in floating point; without the κ test the solver would return a closed loop that is
/// only marginally stable (slycot's failure on CAREX 2.5);
/// [`Error::NoStabilizingSolution`](crate::Error::NoStabilizingSolution) when U₁ is singular (not stabilisable) or the closed loop is
/// not stable. On the extended-pencil path the same boundary test is made on the pencil's
/// eigenvalues (|Re λ| ≤ 10·2n·ε·(‖M̃‖₁ + |λ|‖L̃‖₁)·κ(λ), κ from the triangular form, computed
/// for |Re λ| ≤ √ε·max(|λ|, ‖M̃‖₁/‖L̃‖₁)), an eigenvalue with |β| ≤ 8ε‖L̃‖₁ counts as infinite
/// (R singular at working precision) and then gives `NoStabilizingSolution` with that reason,
/// and a rejected QZ swap gives [`Error::SwapRejected`](crate::Error::SwapRejected).
/// [`Error::AccuracyNotMet`](crate::Error::AccuracyNotMet) when the verified solution's relative residual exceeds
/// [`DEFAULT_MAX_RESIDUAL`](crate::DEFAULT_MAX_RESIDUAL) (√ε), or the bound set with
/// [`max_residual`](super::Riccati::max_residual): the equation is too ill-conditioned for
/// double precision, and the error says which residual was reached.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::Care;
/// // Double integrator with a cross term and a descriptor E = 2I.
/// let a = mat![[0.0, 1.0], [0.0, 0.0]];
/// let b = mat![[0.0], [1.0]];
/// let q = mat![[1.0, 0.0], [0.0, 1.0]];
/// let r = mat![[1.0]];
/// let s = mat![[0.1], [0.0]];
/// let e = mat![[2.0, 0.0], [0.0, 2.0]];
/// let sol = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
///     .cross(s.as_ref()).descriptor(e.as_ref()).solve().unwrap();
/// assert!(sol.residual < 1e-14);
/// assert!(sol.poles.iter().all(|p| p.re < 0.0));
/// ```
pub type Care<'a> = Riccati<'a, Continuous>;

impl Care<'_> {
    /// Computes the stabilising solution (see the type's documentation).
    pub fn solve(&self) -> Result<RiccatiSolution> {
        let sol =
            with_balancing_fallback(|balancing, balanced| self.solve_with(balancing, balanced))?;
        self.accurate_enough("care", sol)
    }

    /// [`Care::solve`] with or without symplectic balancing; `balanced` is set when balancing
    /// changed the Hamiltonian.
    fn solve_with(&self, balancing: Balancing, balanced: &Cell<bool>) -> Result<RiccatiSolution> {
        let p = self.problem()?;
        check_positive_definite("r", p.r.as_ref())?;
        if p.n() > 0 && r_is_ill_conditioned(&p)? {
            let e_lu = match &p.e {
                Some(e) => Some(crate::linalg::lu_checked("e", e.as_ref())?),
                None => None,
            };
            return care_extended(&p, e_lu);
        }
        let red = Reduced::new(&p, &p.r)?;
        let n = p.n();
        let basis = stable_basis(&red, balancing, balanced)?;
        let rcond = basis.rcond;
        // The first step reuses the Hamiltonian's Schur form for the closed-loop Lyapunov
        // operator; exact Kleinman steps follow if it is not enough (or not accepted).
        let y = refine(
            basis.y.clone(),
            |y, floor| reduced_residual(&red, y, floor),
            &|y, res| newton_step(&red, y, res),
            // (A_s − GY₀)U₁ = U₁T₁₁: the closed loop in the stable basis is T₁₁ itself.
            Some(&|_, res| {
                newton_step_in_subspace(&basis, &basis.t11, res, quasi_triangular_sylvester)
            }),
        )?;
        let x = red.to_original(&y);
        crate::linalg::check_result("care solution", x.as_ref())?;
        let (k, residual) = gain_and_residual(&p, &x)?;
        verify(
            "care",
            &p,
            red.e_lu.as_ref(),
            x,
            k,
            (residual, rcond),
            |l, scale| l.re >= -verification_margin(n) * scale,
        )
    }
}

/// Reciprocal condition (1-norm) of R below which the CARE is solved through the extended
/// pencil ([`care_extended`]) rather than the Hamiltonian, whose G = BR⁻¹Bᵀ carries the
/// rounding error of R⁻¹ (ε‖G‖, which grows like κ(R), in every direction) into X. Measured on
/// the family R = U diag(1, d) Uᵀ of `tests/data/ill_conditioned_r.py` against its 80-digit
/// solutions: the Hamiltonian's forward error is 1·10⁻¹⁵ at d = 10⁻¹, 4·10⁻¹⁵ at 10⁻² and
/// 1.5·10⁻¹³ at 10⁻³; the extended pencil's 7·10⁻¹⁶ at 10⁻² and 1.1·10⁻¹⁵ at 10⁻³.
const EXTENDED_PENCIL_BELOW: f64 = 1e-2;

fn r_is_ill_conditioned(p: &Problem) -> Result<bool> {
    Ok(crate::linalg::lu_checked("r", p.r.as_ref())?.rcond < EXTENDED_PENCIL_BELOW)
}

/// The stable invariant subspace of the scaled Hamiltonian, after the boundary test.
fn stable_basis(
    red: &Reduced,
    balancing: Balancing,
    balanced: &Cell<bool>,
) -> Result<StableSubspace> {
    let n = red.a.nrows();
    let (sigma, scaling) = basis_scaling(red, balancing, balanced);
    let h = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let entry = match (i < n, j < n) {
            (true, true) => red.a[(i, j)],
            (true, false) => -sigma * red.g[(i, j - n)],
            (false, true) => -red.q[(i - n, j)] / sigma,
            (false, false) => -red.a[(j - n, i - n)],
        };
        scaling.as_ref().map_or(entry, |s| entry * s.factor(i, j))
    });
    let schur = schur_off_boundary("care", &h, |lambda| lambda)?;
    let basis = stable_subspace_solution("care", "the Hamiltonian", schur, n, sigma)?;
    match scaling {
        Some(scaling) => Ok(basis.unbalanced(scaling)),
        None => Ok(basis),
    }
}

/// Res(Y) = A_sᵀY + YA_s − YGY + Q_s of the reduced equation, with its relative size and
/// rounding floor.
fn reduced_residual(red: &Reduced, y: &Mat<f64>, floor: FloorWanted) -> Result<Evaluated> {
    let aty = mul(red.a.transpose(), y.as_ref());
    let ygy = mul3(y.as_ref(), red.g.as_ref(), y.as_ref());
    let res = symmetric_combination(&[
        (2.0, aty.as_ref()),
        (-1.0, ygy.as_ref()),
        (1.0, red.q.as_ref()),
    ]);
    let n_aty = norm_fro(aty.as_ref());
    let terms = [
        n_aty,
        n_aty,
        norm_fro(ygy.as_ref()),
        norm_fro(red.q.as_ref()),
    ];
    let rel = relative_residual(res.as_ref(), &terms);
    if !floor.at(rel) {
        return Ok((res, rel, 0.0));
    }
    let abs_y = absolute(y.as_ref());
    let floor = rounding_floor(
        &[
            2.0 * norm_fro(mul(absolute(red.a.as_ref()).transpose(), abs_y.as_ref()).as_ref()),
            norm_fro(
                mul3(
                    abs_y.as_ref(),
                    absolute(red.g.as_ref()).as_ref(),
                    abs_y.as_ref(),
                )
                .as_ref(),
            ),
            terms[3],
        ],
        &terms,
    );
    Ok((res, rel, floor))
}

/// Kleinman's Newton step: (A_s − GY)ᵀΔ + Δ(A_s − GY) + Res(Y) = 0.
fn newton_step(red: &Reduced, y: &Mat<f64>, res: &Mat<f64>) -> Result<Mat<f64>> {
    let gy = mul(red.g.as_ref(), y.as_ref());
    let acl = combination(&[(1.0, red.a.as_ref()), (-1.0, gy.as_ref())]);
    lyap(transpose(acl.as_ref()).as_ref(), res.as_ref())
}

/// K = R⁻¹(BᵀXE + Sᵀ) and the relative residual of the original equation.
fn gain_and_residual(p: &Problem, x: &Mat<f64>) -> Result<(Mat<f64>, f64)> {
    let xe = p.times_e(x);
    // L = EᵀXB + S, K = R⁻¹Lᵀ.
    let l = &mul(xe.transpose(), p.b.as_ref()) + &p.s;
    let r_lu = crate::linalg::lu_checked("r", p.r.as_ref())?;
    let k = r_lu.solve(transpose(l.as_ref()).as_ref());
    let atxe = mul(p.a.transpose(), xe.as_ref());
    let lk = mul(l.as_ref(), k.as_ref());
    let res = combination(&[
        (1.0, atxe.as_ref()),
        (1.0, atxe.transpose()),
        (-1.0, lk.as_ref()),
        (1.0, p.q.as_ref()),
    ]);
    let n_atxe = norm_fro(atxe.as_ref());
    let rel = relative_residual(
        res.as_ref(),
        &[
            n_atxe,
            n_atxe,
            norm_fro(lk.as_ref()),
            norm_fro(p.q.as_ref()),
        ],
    );
    Ok((k, rel))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subspace_kleinman_step_equals_the_exact_one() {
        // 3 states, a complex closed-loop pair; a synthetic Res stands in for the (rounding
        // level) residual of the Schur solution.
        let a = Mat::from_fn(3, 3, |i, j| {
            [[0.1, 1.0, 0.0], [-2.0, 0.3, 0.5], [0.0, 0.4, -1.0]][i][j]
        });
        let b = Mat::from_fn(3, 1, |i, _| [0.0, 1.0, 0.2][i]);
        let q = Mat::<f64>::identity(3, 3);
        let r = Mat::from_fn(1, 1, |_, _| 0.5);
        let p = Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, None).unwrap();
        let red = Reduced::new(&p, &p.r).unwrap();
        let basis = stable_basis(&red, Balancing::On, &Cell::new(false)).unwrap();
        let res = Mat::from_fn(3, 3, |i, j| 1e-3 * (1.0 + (i * j) as f64));
        let exact = newton_step(&red, &basis.y, &res).unwrap();
        let cheap =
            newton_step_in_subspace(&basis, &basis.t11, &res, quasi_triangular_sylvester).unwrap();
        assert!((&cheap - &exact).norm_max() <= 1e-12 * exact.norm_max());
    }
}
