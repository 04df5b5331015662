//! The DARE by structure-preserving doubling for plants above the stack fast path (n > 8):
//! the first route `dare`, `dlqr`, `lqrd` and `dlqe` try there, before the Cayley/Schur route.
//!
//! **Algorithm.** With A_s = E⁻¹A − E⁻¹BR⁻¹Sᵀ, G = E⁻¹BR⁻¹BᵀE⁻ᵀ and Q_s = Q − SR⁻¹Sᵀ (the
//! reduced equation of the Schur route, [`Reduced`]) the DARE reads Y = Q_s + A_sᵀY(I + GY)⁻¹A_s
//! for Y = EᵀXE, and the structure-preserving doubling algorithm (Chu, Fan, Lin & Wang,
//! Int. J. Control 77 (2004); convergence: Lin & Xu, SIAM J. Matrix Anal. Appl. 28 (2006))
//! iterates, from (A_s, G, Q_s) under the Cayley route's norm scaling and symplectic
//! balancing ([`Balance`]),
//! Aₖ₊₁ = Aₖ(I + GₖHₖ)⁻¹Aₖ, Gₖ₊₁ = Gₖ + Aₖ(I + GₖHₖ)⁻¹GₖAₖᵀ, Hₖ₊₁ = Hₖ + AₖᵀHₖ(I + GₖHₖ)⁻¹Aₖ.
//! Hₖ → Y with error O(ρ^(2ᵏ)), ρ the closed loop's spectral radius; A may be singular. Each
//! doubling is an LU and six products of order n — about 17n³ flops in faer's blocked kernels,
//! against ~200n³ for the real Schur form of the 2n×2n Cayley transform in scalar QR sweeps —
//! so at n = 20–400 the iteration costs a fraction of the Schur route. It stops when the
//! increment of H is 10⁻⁵ of H ([`DOUBLING_CONVERGED`]). The result is then refined and
//! verified as the Cayley route's: Hewer steps while the residual of the original equation is
//! above 2ε ([`REFINED_TO`]) and above its rounding floor, each required to lower it
//! (`refined_solution`) — the first one's Stein equation summed by Smith's doubling
//! ([`smith_correction`], products only), the Schur-based step where that does not lower the
//! residual — and the closed loop's poles from A − BK (`verify_dare`).
//!
//! **Trust.** Doubling has no backward-stability guarantee, so the result is returned only
//! when it is as good as the Cayley route's would be: a relative residual at most 10ε, every
//! closed-loop pole inside the circle of radius 1 − √ε, and the condition of the solution's
//! basis ([`Balance::graph_rcond`], the rcond the Schur route reports) at least √ε. Anything
//! else — R
//! singular or ill-conditioned, a singular I + GₖHₖ, no convergence within
//! [`MAX_DOUBLINGS`] (ρ closer to 1 than ~3·10⁻⁸), a residual the refinement cannot bring
//! down — returns `None`, and the Cayley route (with its boundary test, typed errors and
//! second opinions) decides.

use super::dare::{pencil_weight, refined_solution, verify_dare, SECOND_OPINION_BELOW_RCOND};
use super::extended::Equation;
use super::problem::{basis_scaling, Problem, Reduced};
use super::small::MAX_ORDER;
use super::{verification_margin, Balancing, RiccatiSolution, BOUNDARY_TOLERANCE, REFINE_ABOVE};
use crate::linalg::lu_in_place::LuInPlace;
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::workspace::Workspace;
use crate::linalg::{lu_checked, mul_add, norm1, refuse_singular};
use crate::lyapunov::smith::stein_by_doubling;
use faer::{Mat, Par};
use std::cell::Cell;

/// Doublings at most (as for the Smith sum of a Hewer correction): ρ^(2³⁰) ≤ ε
/// for ρ ≤ 1 − 3.4·10⁻⁸, about where the pole test declines (1 − √ε). A slowly sampled plant
/// whose uncontrollable modes sit at 0.999999 needs 26; 30 doublings at n = 20 cost about
/// what the Cayley route does, so an equation declined after them costs twice its time.
const MAX_DOUBLINGS: usize = 30;
/// Relative increment ‖Hₖ₊₁ − Hₖ‖₁/‖Hₖ₊₁‖₁ at which the doubling stops. The convergence is
/// quadratic, so the next increment would be ~10⁻¹⁰ or less (random DAREs at n = 20–400:
/// 0.5–1.6·10⁻², 2–7·10⁻⁶, 10⁻¹²–10⁻¹¹ in the last three doublings), but the doubling's own
/// rounding leaves residuals of 10⁻¹⁴…10⁻¹¹ either way: one Hewer step is needed after it, and
/// takes Y from here to rounding as well as from one doubling later.
const DOUBLING_CONVERGED: f64 = 1e-5;
/// The relative residual Hewer's steps aim at from the doubling's Y: 2ε, where the Schur
/// route's solution is taken from [`REFINE_ABOVE`] = 10ε on. That solution is backward stable,
/// so above 10ε a step only removes the error of its basis; the doubling's Y comes with
/// ~10⁻¹⁵…10⁻¹¹ of accumulated rounding (random DAREs, n = 20–400), and the steps are taken
/// until the residual is at the level the refined Schur solutions reach (0.4–3ε on the same
/// equations), each required to lower it.
const REFINED_TO: f64 = 2.0 * f64::EPSILON;
/// R's reciprocal condition below which G = BR⁻¹Bᵀ is left to the Schur route (as on the stack
/// fast path).
const MIN_R_RCOND: f64 = 1e-2;

/// The stabilising solution of the DARE in `p` by doubling, or `None` when the equation is
/// outside its reach or the result is not verified (see the module documentation).
pub(super) fn solve(p: &Problem, max_residual: f64) -> Option<RiccatiSolution> {
    let n = p.n();
    if n <= MAX_ORDER || p.b.ncols() == 0 || p.e.is_some() {
        return None;
    }
    let (r, regularised) = pencil_weight(p);
    if regularised {
        return None;
    }
    let red = Reduced::new(p, &r).ok()?;
    if !(red.r_lu.rcond >= MIN_R_RCOND) {
        return None;
    }
    let balance = Balance::of(&red, Equation::Dare);
    let y0 = balance.unbalanced(&doubling(balance.data(&red))?);
    let smith = |y: &Mat<f64>, res: &Mat<f64>| smith_correction(&red, y, res);
    let (x, k, residual) = refined_solution(p, &red, y0, REFINED_TO, Some(&smith)).ok()?;
    if !(residual <= REFINE_ABOVE && residual <= max_residual) {
        return None;
    }
    let rcond = balance.graph_rcond(&p.reduced_unknown(&x))?;
    if !(rcond >= SECOND_OPINION_BELOW_RCOND) {
        return None;
    }
    let sol = verify_dare(p, &red, x, k, (residual, rcond)).ok()?;
    let radius = 1.0 - BOUNDARY_TOLERANCE.max(verification_margin(n));
    sol.poles.iter().all(|l| l.norm() < radius).then_some(sol)
}

/// The norm scaling σ and symplectic balancing D the Cayley route applies to (A_s, σG, Q_s/σ)
/// (`basis_scaling`): the doubling runs on the balanced data, whose solution is
/// Y' = D(Y/σ)D, and the basis condition is reported for it.
pub(super) struct Balance {
    sigma: f64,
    /// D, the identity where balancing changed nothing.
    d: Vec<f64>,
}

impl Balance {
    pub(super) fn of(red: &Reduced, equation: Equation) -> Self {
        let n = red.a.nrows();
        let (sigma, scaling) = basis_scaling(red, equation, Balancing::On, &Cell::new(false));
        let d = (0..n)
            .map(|i| scaling.as_ref().map_or(1.0, |s| s.d(i)))
            .collect();
        Self { sigma, d }
    }

    /// (D⁻¹A_sD, σD⁻¹GD⁻¹, DQ_sD/σ): a symplectic similarity of the pencil (exact: D holds
    /// powers of 2), so the doubling's intermediate I + GₖHₖ are those of the balanced
    /// problem — with states in units 2²⁰ apart the unbalanced one was refused as singular.
    pub(super) fn data(&self, red: &Reduced) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let (d, n) = (&self.d, self.d.len());
        (
            padded::from_fn(n, n, |i, j| red.a[(i, j)] * (d[j] / d[i])),
            padded::from_fn(n, n, |i, j| self.sigma * red.g[(i, j)] / (d[i] * d[j])),
            padded::from_fn(n, n, |i, j| d[i] * red.q[(i, j)] * d[j] / self.sigma),
        )
    }

    /// Y = σD⁻¹Y'D⁻¹ from the balanced problem's solution Y'.
    pub(super) fn unbalanced(&self, balanced: &Mat<f64>) -> Mat<f64> {
        let (d, n) = (&self.d, self.d.len());
        padded::from_fn(n, n, |i, j| self.sigma * balanced[(i, j)] / (d[i] * d[j]))
    }

    /// rcond of U₁ as the Schur route reports it for the solution Y of the reduced equation:
    /// the upper block of an orthonormal basis of the graph of Z = D(Y/σ)D. For Z symmetric
    /// the basis is [I; Z]T⁻¹ with T the triangular factor of the QR factorisation of [I; Z],
    /// so U₁ = T⁻¹ and rcond₁(U₁) = 1/(‖T‖₁‖T⁻¹‖₁), here exact where the Schur route estimates
    /// it (as `small::Data::subspace_rcond` on the stack).
    pub(super) fn graph_rcond(&self, y: &Mat<f64>) -> Option<f64> {
        let (d, n) = (&self.d, self.d.len());
        let graph = padded::from_fn(2 * n, n, |i, j| {
            if i < n {
                f64::from(u8::from(i == j))
            } else {
                d[i - n] * y[(i - n, j)] * d[j] / self.sigma
            }
        });
        let t = graph.qr().thin_R().to_padded();
        let mut t_inv = padded::identity(n, n);
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            t.as_ref(),
            t_inv.as_mut(),
            Par::Seq,
        );
        let condition = norm1(t.as_ref()) * norm1(t_inv.as_ref());
        condition.is_finite().then(|| (1.0 / condition).min(1.0))
    }
}

/// Hₖ of the doubling iteration from (A, G, H) once its increment is [`DOUBLING_CONVERGED`];
/// `None` on a singular I + GₖHₖ, a non-finite iterate or without convergence.
pub(super) fn doubling((a0, g0, h0): (Mat<f64>, Mat<f64>, Mat<f64>)) -> Option<Mat<f64>> {
    let n = a0.nrows();
    // The iterates and every temporary in one workspace (`linalg::workspace`), I + GₖHₖ
    // factored in place: no n×n allocation per doubling.
    let mut workspace = Workspace::new(n, 9);
    let [mut a, mut g, mut h, mut w, mut wa, mut wg, mut scratch, mut next_a, mut increment] =
        workspace.split();
    a.as_mut().copy_from(&a0);
    g.as_mut().copy_from(&g0);
    h.as_mut().copy_from(&h0);
    drop((a0, g0, h0));
    for _ in 0..MAX_DOUBLINGS {
        w.set_product(g.as_ref(), h.as_ref());
        let mut w_view = w.as_mut();
        for i in 0..n {
            w_view[(i, i)] += 1.0;
        }
        let anorm = norm1(w.as_ref());
        let lu = LuInPlace::factor(w.as_mut());
        refuse_singular("I + GH", n, lu.rcond(anorm)).ok()?;
        lu.solve_into(a.as_ref(), wa.as_mut());
        lu.solve_into(g.as_ref(), wg.as_mut());
        // H += Aᵀ(H(W⁻¹A)).
        scratch.set_product(h.as_ref(), wa.as_ref());
        increment.set_product(a.as_ref().transpose(), scratch.as_ref());
        // G += (A(W⁻¹G))Aᵀ.
        scratch.set_product(a.as_ref(), wg.as_ref());
        g.add_product(scratch.as_ref(), a.as_ref().transpose());
        // A ← A(W⁻¹A).
        next_a.set_product(a.as_ref(), wa.as_ref());
        std::mem::swap(&mut a, &mut next_a);
        let (mut h_view, mut g_view, d) = (h.as_mut(), g.as_mut(), increment.as_ref());
        for j in 0..n {
            for i in 0..j {
                let (hij, hji) = (h_view[(i, j)] + d[(i, j)], h_view[(j, i)] + d[(j, i)]);
                let mean = 0.5 * (hij + hji);
                h_view[(i, j)] = mean;
                h_view[(j, i)] = mean;
                let mean = 0.5 * (g_view[(i, j)] + g_view[(j, i)]);
                g_view[(i, j)] = mean;
                g_view[(j, i)] = mean;
            }
            h_view[(j, j)] += d[(j, j)];
        }
        let (step, size) = (norm1(increment.as_ref()), norm1(h.as_ref()));
        if !(step.is_finite() && size.is_finite() && norm1(a.as_ref()).is_finite()) {
            return None;
        }
        if step <= DOUBLING_CONVERGED * size {
            return Some(h.as_ref().to_padded());
        }
    }
    None
}

/// Hewer's correction Δ at Y — the solution of A_clᵀΔA_cl − Δ + Res = 0 — by Smith's doubling
/// Δ = Σₖ (A_clᵀ)ᵏ Res A_clᵏ ([`stein_by_doubling`] with F = A_clᵀ). The closed loop at Y is
/// A_cl = (I + GY)⁻¹A_s (E = I, the cross term eliminated). Three products of order n per
/// doubling and as many doublings as the DARE's own (both converge as ρ(A_cl)^(2ʲ)): at
/// n = 20 about a third of the Schur form and Bartels–Stewart solve of `hewer_step`, and more
/// at large n, where the products run at faer's blocked speed. Its accuracy needs no more than a Newton correction's (refinement
/// takes it only if it lowers the residual, and otherwise the Schur-based step); an error
/// when I + GY is singular or the sum does not converge.
fn smith_correction(red: &Reduced, y: &Mat<f64>, res: &Mat<f64>) -> crate::error::Result<Mat<f64>> {
    let n = y.nrows();
    let mut w = padded::identity(n, n);
    mul_add(&mut w, red.g.as_ref(), y.as_ref(), 1.0);
    let acl = lu_checked("I + GY", w.as_ref())?.solve(red.a.as_ref());
    stein_by_doubling(acl.transpose(), res.as_ref(), true).ok_or(
        crate::error::Error::NoConvergence {
            algorithm: "Smith's doubling for the Hewer correction",
            iterations: crate::lyapunov::smith::MAX_DOUBLINGS,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::riccati::fast_path_checks::{
        assert_dare_route_declines, assert_fast_path_agrees, random_problem, Expect,
    };

    fn cayley(p: &Problem) -> crate::error::Result<RiccatiSolution> {
        super::super::dare::solve_problem(p, Balancing::On, &Cell::new(false))
    }

    #[test]
    fn doubling_agrees_with_the_cayley_route_above_the_stack_orders() {
        assert_fast_path_agrees(
            [9, 12, 17],
            1.5,
            11,
            cayley,
            (|p: &Problem| solve(p, 1e-8), Expect::EveryDraw),
            |l| l.norm() < 1.0,
        );
    }

    #[test]
    fn doubling_declines_what_it_cannot_verify() {
        let take = |p: &Problem| solve(p, 1e-8).is_some();
        assert_dare_route_declines(10, take);
        // The stack fast path's orders are not this route's.
        let mut state = 5u64;
        assert!(take(&random_problem(10, 2, true, 1.5, &mut state)));
        assert!(!take(&random_problem(8, 2, false, 1.5, &mut state)));
    }
}
