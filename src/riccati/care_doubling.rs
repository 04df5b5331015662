//! The CARE by structure-preserving doubling for plants above the stack fast path (n > 8): the
//! first route `care`, `Care::solve`, `lqr` and `lqe` try there, before Laub's Schur method.
//!
//! **Algorithm.** The reduced equation A_sᵀY + YA_s − YGY + Q_s = 0 (A_s = A − BR⁻¹Sᵀ,
//! G = BR⁻¹Bᵀ, Q_s = Q − SR⁻¹Sᵀ; [`Reduced`]), norm-scaled and symplectically balanced as the
//! Schur route's Hamiltonian ([`Balance`]: (A, G, Q) below), has the Hamiltonian
//! H = [[A, −G], [−Q, −Aᵀ]] with H[I; Y] = [I; Y](A − GY). Its Cayley transform
//! (H − γI)⁻¹(H + γI), γ > 0, maps the stable eigenvalues into the unit disk, and the pencil
//! (H + γI) − λ(H − γI) has the standard symplectic form [[A₀, 0], [−H₀, I]] − λ[[I, G₀],
//! [0, A₀ᵀ]] after a left multiplication: with A₋ = A − γI and V = A₋ + GA₋⁻ᵀQ,
//! A₀ = I + 2γV⁻¹, G₀ = 2γV⁻¹GA₋⁻ᵀ, H₀ = 2γV⁻ᵀQA₋⁻¹ (SDA-1 of Chu, Fan & Lin, "A
//! structure-preserving doubling algorithm for continuous-time algebraic Riccati equations",
//! Linear Algebra Appl. 396 (2005); derived here from N(H + γI) = M, N(H − γI) = L). That is the
//! DARE Y = H₀ + A₀ᵀY(I + G₀Y)⁻¹A₀ with the same solution, which the DARE's doubling
//! iteration (`doubling::doubling`) solves; its convergence goes as ρ^(2ᵏ) with
//! ρ = max |(μ + γ)/(μ − γ)| over the closed-loop poles μ, so γ is set to the RMS size of the
//! Hamiltonian's eigenvalues, ‖H‖_F/√(2n) (as the Cayley parameter of `lyap`'s Smith sums).
//! Then Kleinman's steps on the original equation (`care::refined_solution`) and the Schur
//! route's verification (`care::verify_care`).
//!
//! **Trust.** As for the DARE's doubling route: returned only with a relative residual at most
//! 10ε or the rounding floor of its own evaluation (and the caller's bound), the rcond of the
//! solution's basis at least √ε (an ill-conditioned X is left to the backward-stable Schur
//! route: on a random 9-state CARE with ‖X‖ = 5.5·10⁹ and rcond 8·10⁻¹⁰ the refined doubling
//! solution had residual 2.1·10⁻¹² against that route's 7.2·10⁻¹³, and the two differed by
//! 3·10⁻⁸), and every
//! closed-loop pole to the left of −√ε‖H‖₁ (where the Schur route's boundary test accepts
//! without a second opinion). Anything else — R ill-conditioned, E present, A₋ or V
//! ill-conditioned, a singular I + GₖHₖ, no convergence — returns `None`, and the Schur route
//! decides, with its errors and second opinions.

use super::care::{
    evaluated_with_floor, kleinman_step, refined_solution, smith_newton_step, verify_care,
};
use super::dare::SECOND_OPINION_BELOW_RCOND;
use super::doubling::{doubling, Balance};
use super::extended::Equation;
use super::problem::{Problem, Reduced};
use super::small::MAX_ORDER;
use super::{RiccatiSolution, BOUNDARY_TOLERANCE, REFINE_ABOVE};
use crate::linalg::padded;
use crate::linalg::{lu_checked, mul, transpose};
use faer::Mat;

/// The relative residual Kleinman's steps aim at from the doubling's Y (not backward stable, so
/// not left at 10ε as the Schur route's is): 2ε, as the DARE's doubling route.
const REFINED_TO: f64 = 2.0 * f64::EPSILON;
/// R's reciprocal condition below which G = BR⁻¹Bᵀ is left to the Schur route.
const MIN_R_RCOND: f64 = 1e-2;
/// Reciprocal condition of A − γI and of V below which the symplectic form is not trusted
/// (its A₀, G₀, H₀ would carry errors of ε/rcond).
const MIN_CAYLEY_RCOND: f64 = 1e-8;

/// The stabilising solution of the CARE in `p` by doubling, or `None` when the equation is
/// outside its reach or the result is not verified (see the module documentation).
pub(super) fn solve(p: &Problem, max_residual: f64) -> Option<RiccatiSolution> {
    let n = p.n();
    if n <= MAX_ORDER || p.b.ncols() == 0 || p.e.is_some() {
        return None;
    }
    let red = Reduced::new(p, &p.r).ok()?;
    if !(red.r_lu.rcond >= MIN_R_RCOND) {
        return None;
    }
    let balance = Balance::of(&red, Equation::Care);
    let (a, g, q) = balance.data(&red);
    let h_norm = hamiltonian_norm1(&a, &g, &q);
    let y0 = balance.unbalanced(&doubling(symplectic_form(&a, &g, &q)?)?);
    // The first step's Lyapunov equation by Smith's doubling (the Schur-based step where that
    // fails or does not lower the residual, and for any later step).
    let smith = |y: &Mat<f64>, res: &Mat<f64>| smith_newton_step(&red, y, res);
    let refined = |y| refined_solution(p, &red, y, REFINED_TO, Some(&smith), None).ok();
    let (mut x, mut k, mut residual) = refined(y0)?;
    // Refinement stops at the rounding floor of its first evaluation, which for the Schur
    // route's backward-stable start is where steps begin to follow rounding noise. The
    // doubling's Y is not backward stable, and a step near that floor can still be a real
    // Newton correction: CAREX 4.2 (n = 100) stopped at 1.7·10⁻¹³, its floor 1.9·10⁻¹³, where
    // the Schur route reached 2.2·10⁻¹⁴. So when the residual is within a factor 4 of the floor
    // (far below it, as on random CAREs — 1.2·10⁻¹⁴ against 2.8·10⁻¹³ at n = 50 — rounding
    // level is reached) one more step is taken if it lowers the residual at least fourfold:
    // quadratic convergence, not the 1.5-fold drifts of noise-following steps.
    // At 10ε or at the floor — where the Schur route's refinement stops too: CARE residuals
    // formed with YGY sit at 10⁻¹⁵…10⁻¹³ on random equations (docs/performance.md).
    let y = p.reduced_unknown(&x);
    let mut at_x = evaluated_with_floor(&red, &y)?;
    let ((_, rel, floor), _) = &at_x;
    if residual > REFINE_ABOVE && residual > floor / 4.0 {
        if let Some((next, next_rel)) = kleinman_step(&red, &y, &at_x) {
            if next_rel <= rel / 4.0 {
                (x, k, residual) = refined(next)?;
                at_x = evaluated_with_floor(&red, &p.reduced_unknown(&x))?;
            }
        }
    }
    let ((_, _, floor), _) = at_x;
    if !(residual <= REFINE_ABOVE.max(floor) && residual <= max_residual) {
        return None;
    }
    let rcond = balance.graph_rcond(&p.reduced_unknown(&x))?;
    if !(rcond >= SECOND_OPINION_BELOW_RCOND) {
        return None;
    }
    let sol = verify_care(p, red.e_lu.as_ref(), x, k, (residual, rcond)).ok()?;
    let margin = BOUNDARY_TOLERANCE * h_norm;
    sol.poles.iter().all(|l| l.re < -margin).then_some(sol)
}

/// (A₀, G₀, H₀) of the standard symplectic form of the Cayley-transformed Hamiltonian (see the
/// module documentation), G₀ and H₀ symmetrised; `None` when A − γI or V is ill-conditioned.
fn symplectic_form(
    a: &Mat<f64>,
    g: &Mat<f64>,
    q: &Mat<f64>,
) -> Option<(Mat<f64>, Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    let frobenius = |m: &Mat<f64>| m.norm_l2();
    let gamma = (2.0 * frobenius(a).powi(2) + frobenius(g).powi(2) + frobenius(q).powi(2)).sqrt()
        / (2.0 * n as f64).sqrt();
    if !(gamma > 0.0 && gamma.is_finite()) {
        return None;
    }
    let mut a_minus = a.clone();
    for i in 0..n {
        a_minus[(i, i)] -= gamma;
    }
    let lu_a = lu_checked("A − γI", a_minus.as_ref()).ok()?;
    if !(lu_a.rcond >= MIN_CAYLEY_RCOND) {
        return None;
    }
    // A₋⁻ᵀQ, and QA₋⁻¹ = (A₋⁻ᵀQ)ᵀ (Q symmetric); GA₋⁻ᵀ = (A₋⁻¹G)ᵀ.
    let am_t_q = lu_a.solve_transpose(q.as_ref());
    let g_am_t = transpose(lu_a.solve(g.as_ref()).as_ref());
    let v = &a_minus + mul(g.as_ref(), am_t_q.as_ref());
    let lu_v = lu_checked("V = A₋ + GA₋⁻ᵀQ", v.as_ref()).ok()?;
    if !(lu_v.rcond >= MIN_CAYLEY_RCOND) {
        return None;
    }
    let two_gamma = 2.0 * gamma;
    let mut a0 = lu_v.solve(padded::identity(n, n).as_ref()) * faer::Scale(two_gamma);
    for i in 0..n {
        a0[(i, i)] += 1.0;
    }
    let g0 = lu_v.solve(g_am_t.as_ref()) * faer::Scale(two_gamma);
    let h0 = lu_v.solve_transpose(transpose(am_t_q.as_ref()).as_ref()) * faer::Scale(two_gamma);
    let symmetric = |m: Mat<f64>| crate::linalg::symmetric_part(m.as_ref());
    Some((a0, symmetric(g0), symmetric(h0)))
}

/// ‖[[A, −G], [−Q, −Aᵀ]]‖₁ (the balanced, norm-scaled Hamiltonian's), the scale of the
/// boundary margin.
fn hamiltonian_norm1(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> f64 {
    let n = a.nrows();
    let column_sum = |m: &Mat<f64>, j: usize| (0..n).map(|i| m[(i, j)].abs()).sum::<f64>();
    let row_sum = |m: &Mat<f64>, i: usize| (0..n).map(|j| m[(i, j)].abs()).sum::<f64>();
    (0..n)
        .map(|j| (column_sum(a, j) + column_sum(q, j)).max(column_sum(g, j) + row_sum(a, j)))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::riccati::fast_path_checks::{assert_fast_path_agrees, random_problem, Expect};
    use crate::riccati::Balancing;
    use std::cell::Cell;

    fn schur(p: &Problem) -> crate::error::Result<RiccatiSolution> {
        super::super::care::hamiltonian_solution(p, Balancing::On, &Cell::new(false))
    }

    #[test]
    fn doubling_agrees_with_the_schur_route_above_the_stack_orders() {
        // Draws with one input reach ‖X‖ ~ 10⁸ (agreement to ε/rcond there); the accuracy on
        // such an equation against a 60-digit solution: tests/riccati_lqr.rs,
        // `medium_cares_are_solved_to_the_accuracy_their_condition_allows`.
        assert_fast_path_agrees(
            [9, 12, 17],
            1.5,
            23,
            schur,
            (|p: &Problem| solve(p, 1e-8), Expect::AtLeast(0.8)),
            |l| l.re < 0.0,
        );
    }

    #[test]
    fn doubling_declines_what_it_cannot_verify() {
        let take = |p: &Problem| solve(p, 1e-8).is_some();
        let mut state = 7u64;
        assert!(take(&random_problem(10, 2, true, 1.5, &mut state)));
        // The stack fast path's orders are not this route's.
        assert!(!take(&random_problem(8, 2, false, 1.5, &mut state)));
        // An unstabilisable mode (A = I + ..., B = 0 in one state) has no stabilising solution.
        let n = 10;
        let mut a = padded::zeros(n, n);
        for i in 0..n {
            a[(i, i)] = if i == 0 { 1.0 } else { -1.0 - i as f64 };
        }
        let b = padded::from_fn(n, 1, |i, _| if i == 0 { 0.0 } else { 1.0 });
        let eye = padded::identity(n, n);
        let p = Problem::new(
            a.as_ref(),
            b.as_ref(),
            eye.as_ref(),
            padded::identity(1, 1).as_ref(),
            None,
            None,
        )
        .unwrap();
        assert!(!take(&p));
        // A caller's bound below what any solution reaches.
        let p = random_problem(12, 1, false, 1.5, &mut state);
        assert!(solve(&p, 0.0).is_none_or(|s| s.residual == 0.0));
    }
}
