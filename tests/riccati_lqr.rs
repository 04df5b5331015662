//! CARE/DARE against scipy, general forms (cross term, descriptor), random stabilisable systems,
//! LQR wrappers and every kind of bad input.

mod common;
use common::{mat, read_reference, rel_err, Rng};
use faer::Mat;
use lqcontrol::{care, dare, dlqr, lqr, Care, Dare, Error, QuadraticCost, StateSpace};
use proptest::prelude::*;

#[test]
fn care_and_dare_agree_with_scipy() {
    let r = read_reference("reference.txt");
    for n in [4, 8] {
        let g = |s: &str| &r[&format!("ric{n}_{s}")];
        let (a, b, q, rr, s) = (g("a"), g("b"), g("q"), g("r"), g("s"));
        let x = care(a.as_ref(), b.as_ref(), q.as_ref(), rr.as_ref()).unwrap();
        assert!(
            rel_err(&x.x, g("care_x")) < 1e-10,
            "care n = {n}: {:e}",
            rel_err(&x.x, g("care_x"))
        );
        let xs = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), rr.as_ref())
            .cross(s.as_ref())
            .solve()
            .unwrap();
        assert!(rel_err(&xs.x, g("care_s_x")) < 1e-10, "care+s n = {n}");
        let ad = g("ad");
        let xd = dare(ad.as_ref(), b.as_ref(), q.as_ref(), rr.as_ref()).unwrap();
        assert!(
            rel_err(&xd.x, g("dare_x")) < 1e-10,
            "dare n = {n}: {:e}",
            rel_err(&xd.x, g("dare_x"))
        );
        let xds = Dare::new(ad.as_ref(), b.as_ref(), q.as_ref(), rr.as_ref())
            .cross(s.as_ref())
            .solve()
            .unwrap();
        assert!(rel_err(&xds.x, g("dare_s_x")) < 1e-10, "dare+s n = {n}");
        for sol in [&x, &xs, &xd, &xds] {
            assert!(sol.residual < 1e-13);
        }
    }
}

#[test]
fn descriptor_forms_are_equivalent_to_the_reduced_equations() {
    // With E nonsingular, Aᵀ X E + Eᵀ X A − … has the solution X = E⁻ᵀ Y E⁻¹ where Y solves the
    // standard CARE for (E⁻¹A, E⁻¹B): check the residual of the general equation directly.
    let mut rng = Rng::new(5);
    let (n, m) = (5, 2);
    let a = rng.matrix(n, n);
    let b = rng.matrix(n, m);
    let e = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.0 })
        + Mat::from_fn(n, n, |i, j| 0.1 * ((i + 2 * j) % 3) as f64);
    let g = rng.matrix(n, n);
    let q = &g * g.transpose();
    let r = Mat::<f64>::identity(m, m);
    let s = Mat::from_fn(n, m, |i, j| 0.05 * (i as f64 - j as f64));
    let sol = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .cross(s.as_ref())
        .descriptor(e.as_ref())
        .solve()
        .unwrap();
    let l = e.transpose() * &sol.x * &b + &s;
    let res = a.transpose() * &sol.x * &e + e.transpose() * &sol.x * &a - &l * l.transpose() + &q;
    assert!(res.norm_l2() < 1e-12 * q.norm_l2().max(1.0) * sol.x.norm_l2().max(1.0));
    assert!(sol.poles.iter().all(|p| p.re < 0.0));
    let ad = Mat::from_fn(n, n, |i, j| a[(i, j)] / 3.0);
    let sol = Dare::new(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .cross(s.as_ref())
        .descriptor(e.as_ref())
        .solve()
        .unwrap();
    let l = ad.transpose() * &sol.x * &b + &s;
    let gain = &r + b.transpose() * &sol.x * &b;
    let k = gain.partial_piv_lu();
    let quad = &l * faer::linalg::solvers::Solve::solve(&k, l.transpose());
    let res = ad.transpose() * &sol.x * &ad - e.transpose() * &sol.x * &e - quad + &q;
    assert!(res.norm_l2() < 1e-12 * sol.x.norm_l2().max(1.0));
    assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
    assert!(sol.residual < 1e-13);
}

/// The rounding floor of *evaluating* the CARE residual in double precision, relative to the sum
/// of its terms: n·ε·(2‖|Aᵀ||X|‖ + ‖|X||G||X|‖ + ‖Q‖)/(2‖AᵀX‖ + ‖XGX‖ + ‖Q‖). No solver can
/// certify a residual below it. On random systems with a nearly uncontrollable mode (rcond of the
/// Riccati basis ~1e-6) it reaches 1e-14…1e-13: there the bound is 100× this floor. Example:
/// a case found during development (n = 7, m = 1, rcond 2.6e-6, ‖X‖ = 2.9e5) has an exact
/// (40-digit) relative residual of 3.0e-13
/// with this crate and 1.2e-11 with scipy 1.17.
fn care_rounding_floor(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> f64 {
    use common::abs;
    let n = a.nrows() as f64;
    let atx = a.transpose() * x;
    let xgx = x * g * x;
    let floor = n
        * f64::EPSILON
        * (2.0 * (abs(&a.transpose().to_owned()) * abs(x)).norm_l2()
            + (abs(x) * abs(g) * abs(x)).norm_l2()
            + q.norm_l2());
    floor / (2.0 * atx.norm_l2() + xgx.norm_l2() + q.norm_l2())
}

/// The same floor for the DARE: n·ε·(‖|A|ᵀ|X||A|‖ + ‖X‖ + ‖|AᵀXB| |(R + BᵀXB)⁻¹| |BᵀXA|‖ + ‖Q‖)
/// over the sum of the terms' norms.
fn dare_rounding_floor(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    x: &Mat<f64>,
) -> f64 {
    use common::abs;
    let n = a.nrows() as f64;
    let m = b.ncols();
    let atxa = a.transpose() * x * a;
    let atxb = a.transpose() * x * b;
    let gain = r + b.transpose() * x * b;
    let inv =
        faer::linalg::solvers::Solve::solve(&gain.partial_piv_lu(), Mat::<f64>::identity(m, m));
    let quad = &atxb * &inv * atxb.transpose();
    let big = abs(&a.transpose().to_owned()) * abs(x) * abs(a);
    let abig = abs(&a.transpose().to_owned()) * abs(x) * abs(b);
    let floor = n
        * f64::EPSILON
        * (big.norm_l2()
            + x.norm_l2()
            + (&abig * abs(&inv) * abig.transpose()).norm_l2()
            + q.norm_l2());
    floor / (atxa.norm_l2() + x.norm_l2() + quad.norm_l2() + q.norm_l2())
}

/// A seeded random Riccati equation: A Gaussian·`a_scale`, B Gaussian, Q = CCᵀ + I and
/// R = DDᵀ + I with C, D Gaussian (stabilisable and detectable with probability 1).
fn random_equation(
    seed: u64,
    n: usize,
    m: usize,
    a_scale: f64,
) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut rng = Rng::new(seed);
    let a = rng.matrix(n, n) * faer::Scale(a_scale);
    let b = rng.matrix(n, m);
    let c = rng.matrix(n, n);
    let q = &c * c.transpose() + Mat::<f64>::identity(n, n);
    let d = rng.matrix(m, m);
    let r = &d * d.transpose() + Mat::<f64>::identity(m, m);
    (a, b, q, r)
}

proptest! {
    #![proptest_config(common::proptest_config(32))]

    #[test]
    fn random_stabilisable_systems(seed in any::<u64>(), n in 1usize..9, m in 1usize..4) {
        let (a, b, q, r) = random_equation(seed, n, m, 1.0);
        let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let g = &b * faer::linalg::solvers::Solve::solve(&r.partial_piv_lu(), b.transpose());
        let bound = 1e-13f64.max(100.0 * care_rounding_floor(&a, &g, &q, &sol.x));
        prop_assert!(sol.residual < bound, "care residual {:e} > {:e} (rcond {:e})", sol.residual, bound, sol.rcond);
        prop_assert!(sol.poles.iter().all(|p| p.re < 0.0));
        prop_assert_eq!((&sol.x - sol.x.transpose()).norm_max(), 0.0);
        let min_eig = sol.x.as_ref().self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
        prop_assert!(min_eig > -1e-12 * sol.x.norm_l2());
        let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let bound = 1e-13f64.max(100.0 * dare_rounding_floor(&a, &b, &q, &r, &sol.x));
        prop_assert!(sol.residual < bound, "dare residual {:e} > {:e} (rcond {:e})", sol.residual, bound, sol.rcond);
        prop_assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
        let min_eig = sol.x.as_ref().self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
        prop_assert!(min_eig > -1e-12 * sol.x.norm_l2());
    }

    #[test]
    fn lqr_and_dlqr_return_the_builders_solutions_to_the_bit(seed in any::<u64>(), n in 1usize..10, m in 1usize..4, cross in any::<bool>()) {
        // lqr and dlqr skip the checks their StateSpace and QuadraticCost made already (on the
        // fast paths); the builders on the same data check everything: the same results.
        let (a, b, q, r) = random_equation(seed, n, m, 1.0);
        let mut cost = QuadraticCost::new(q.as_ref(), r.as_ref()).unwrap();
        if cross {
            // ‖N‖₂ < 1 keeps [[Q, N], [Nᵀ, R]] positive definite for these Q ⪰ I, R ⪰ I.
            cost = cost.with_cross((&b * faer::Scale(0.1 / (1.0 + b.norm_l2()))).as_ref()).unwrap();
        }
        let c = Mat::<f64>::identity(n, n);
        let d = Mat::<f64>::zeros(n, m);
        for discrete in [false, true] {
            let (sys, builder) = if discrete {
                let sys = StateSpace::discrete(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), 0.1).unwrap();
                (sys, Dare::new(a.as_ref(), b.as_ref(), cost.q(), cost.r()).cross(cost.n()).solve())
            } else {
                let sys = StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
                (sys, Care::new(a.as_ref(), b.as_ref(), cost.q(), cost.r()).cross(cost.n()).solve())
            };
            let design = if discrete { dlqr(&sys, &cost) } else { lqr(&sys, &cost) };
            match (design, builder) {
                (Ok(design), Ok(sol)) => {
                    prop_assert_eq!(&design.k, &sol.k);
                    prop_assert_eq!(&design.x, &sol.x);
                    prop_assert_eq!(&design.poles, &sol.poles);
                    prop_assert_eq!(design.residual.to_bits(), sol.residual.to_bits());
                    prop_assert_eq!(design.rcond.to_bits(), sol.rcond.to_bits());
                }
                (Err(e), Err(f)) => prop_assert_eq!(format!("{e:?}"), format!("{f:?}")),
                (design, sol) => prop_assert!(false, "lqr {:?} against the builder {:?}", design.map(|d| d.residual), sol.map(|s| s.residual)),
            }
        }
    }

    #[test]
    fn dares_above_the_stack_orders_agree_with_the_cayley_route(seed in any::<u64>(), n in 9usize..17, m in 1usize..4) {
        // The doubling route (n > 8) against the Cayley/Schur route (forced by E = I), on
        // unstable plants (A Gaussian·1.5/√n, spectral radius ~1.5). With A unscaled and one
        // input (n = 12: |λ| up to 3.6) X reaches 10¹⁵ with rcond 10⁻¹⁵ and both routes end
        // in AccuracyNotMet (scipy: residual 4·10⁻³), which is why A is scaled here.
        let (a, b, q, r) = random_equation(seed, n, m, 1.5 / (n as f64).sqrt());
        let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let eye = Mat::<f64>::identity(n, n);
        let cayley = Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .descriptor(eye.as_ref())
            .solve()
            .unwrap();
        let bound = 1e-13f64.max(100.0 * dare_rounding_floor(&a, &b, &q, &r, &sol.x));
        prop_assert!(sol.residual < bound, "dare residual {:e} > {:e} (rcond {:e})", sol.residual, bound, sol.rcond);
        prop_assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
        prop_assert_eq!((&sol.x - sol.x.transpose()).norm_max(), 0.0);
        let min_eig = sol.x.as_ref().self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
        prop_assert!(min_eig > -1e-12 * sol.x.norm_l2());
        let err = rel_err(&sol.x, &cayley.x);
        prop_assert!(err < 1e-13 / cayley.rcond, "X differs by {:e} (rcond {:e})", err, cayley.rcond);
    }

    #[test]
    fn inputs_in_other_units_give_the_same_solution(seed in any::<u64>(), n in 1usize..8, m in 2usize..4, decades in 2u32..7) {
        // The input change u = Tũ, T = VΛ^(-1/2) (V orthogonal, Λ spanning 10^(-2·decades)),
        // turns (B, R = VΛVᵀ) into (BT, I) with the same X (and K = TK̃). The first form has
        // R with rcond 10^(-2·decades) and is solved through the extended pencil alone; the
        // second has R = I and inputs whose directions spread over `decades` decades, and is
        // solved through the extended pencil with Newton refinement — the Hamiltonian, which
        // took it before, loses ~2 digits per decade (docs/algorithms.md: 4·10⁻⁷ at 4 decades,
        // 2·10⁻² at 6, where this bound is 10⁻⁷ and 10⁻⁴). The two paths check each other.
        let mut rng = Rng::new(seed);
        let a = rng.matrix(n, n);
        let b = rng.matrix(n, m);
        let c = rng.matrix(n, n);
        let q = &c * c.transpose() + Mat::<f64>::identity(n, n);
        let v = rng.matrix(m, m).qr().compute_Q();
        let lambda: Vec<f64> = (0..m)
            .map(|i| 10f64.powf(-2.0 * decades as f64 * i as f64 / (m - 1) as f64))
            .collect();
        let r = Mat::from_fn(m, m, |i, j| (0..m).map(|k| v[(i, k)] * lambda[k] * v[(j, k)]).sum::<f64>());
        let r = Mat::from_fn(m, m, |i, j| 0.5 * (r[(i, j)] + r[(j, i)]));
        let t = Mat::from_fn(m, m, |i, k| v[(i, k)] / lambda[k].sqrt());
        let bt = &b * &t;
        let ill = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let spread = Care::new(a.as_ref(), bt.as_ref(), q.as_ref(), Mat::<f64>::identity(m, m).as_ref())
            .max_residual(f64::INFINITY)
            .solve()
            .unwrap();
        let err = rel_err(&spread.x, &ill.x);
        let bound = (1e-13 * 10f64.powf(1.5 * decades as f64)).max(1e-11);
        prop_assert!(err < bound, "X differs by {:e} > {:e}", err, bound);
        let k_from_spread = &t * &spread.k;
        prop_assert!(rel_err(&k_from_spread, &ill.k) < 100.0 * bound);
        prop_assert!(spread.poles.iter().all(|p| p.re < 0.0));
    }

    #[test]
    fn solutions_follow_a_change_of_input_units(seed in any::<u64>(), n in 1usize..7, m in 2usize..4, spread in 4i32..40) {
        // Inputs in units 2^k (|k| ≤ spread): u = Dũ, D = diag(2^kⱼ), so B' = BD, R' = DRD,
        // S' = SD, and X' = X, K' = D⁻¹K exactly. R' has condition up to 2^(4·spread) without
        // being any harder: a diagonal R with a wide range is a choice of units, and MATLAB's
        // and slycot's Cholesky-based checks accept it. With a cross term and a descriptor.
        let mut rng = Rng::new(seed);
        let a = rng.matrix(n, n);
        let b = rng.matrix(n, m);
        let c = rng.matrix(n, n);
        let q = &c * c.transpose() + Mat::<f64>::identity(n, n);
        let g = rng.matrix(m, m);
        let r = &g * g.transpose() + Mat::<f64>::identity(m, m);
        let s_cross = Mat::from_fn(n, m, |i, j| 0.1 * b[(i, j)]);
        let e_noise = rng.matrix(n, n);
        let e = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.0 } + 0.1 * e_noise[(i, j)]);
        let d: Vec<f64> = (0..m)
            .map(|_| 2f64.powi((rng.normal() * spread as f64 / 2.0).round().clamp(-(spread as f64), spread as f64) as i32))
            .collect();
        let b_d = Mat::from_fn(n, m, |i, j| b[(i, j)] * d[j]);
        let r_d = Mat::from_fn(m, m, |i, j| d[i] * r[(i, j)] * d[j]);
        let s_d = Mat::from_fn(n, m, |i, j| s_cross[(i, j)] * d[j]);
        for discrete in [false, true] {
            let (plain, scaled) = if discrete {
                (
                    Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).cross(s_cross.as_ref()).descriptor(e.as_ref()).solve(),
                    Dare::new(a.as_ref(), b_d.as_ref(), q.as_ref(), r_d.as_ref()).cross(s_d.as_ref()).descriptor(e.as_ref()).solve(),
                )
            } else {
                (
                    Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).cross(s_cross.as_ref()).descriptor(e.as_ref()).solve(),
                    Care::new(a.as_ref(), b_d.as_ref(), q.as_ref(), r_d.as_ref()).cross(s_d.as_ref()).descriptor(e.as_ref()).solve(),
                )
            };
            let plain = plain.unwrap();
            let scaled = scaled.unwrap_or_else(|e| panic!("discrete {discrete}, units {d:?}: {e}"));
            prop_assert!(scaled.residual < 1e-12, "discrete {discrete}: residual {:e}", scaled.residual);
            if plain.rcond < 1e-6 {
                continue;
            }
            let bound = 1e-10 / plain.rcond.min(1.0);
            let err = rel_err(&scaled.x, &plain.x);
            prop_assert!(err < bound, "discrete {discrete}: X error {err:e} (rcond {:e}, units {d:?})", plain.rcond);
            let k = Mat::from_fn(m, n, |i, j| scaled.k[(i, j)] * d[i]);
            prop_assert!(rel_err(&k, &plain.k) < bound, "discrete {discrete}: K error {:e}", rel_err(&k, &plain.k));
        }
    }

    #[test]
    fn solutions_follow_a_change_of_state_units(seed in any::<u64>(), n in 2usize..8, spread in 10i32..40, descriptor in any::<bool>()) {
        // States in units 2^k (|k| ≤ spread): x' = Sx, S = diag(2^kᵢ), so A' = SAS⁻¹, B' = SB,
        // Q' = S⁻¹QS⁻¹, E' = SES⁻¹ and X' = S⁻¹XS⁻¹, K' = KS⁻¹ exactly. The balancing must
        // recover the information an unscaled Hamiltonian (‖H‖ ~ 2^(2·spread)) would lose, and
        // E' (1-norm rcond down to 10⁻¹⁹, refused as singular before its equilibration) must be
        // judged in its own units.
        let mut rng = Rng::new(seed);
        let a = rng.matrix(n, n);
        let b = rng.matrix(n, 1);
        let q = Mat::<f64>::identity(n, n);
        let r = mat(&[&[1.0]]);
        let s: Vec<f64> = (0..n)
            .map(|_| 2f64.powi((rng.normal() * spread as f64 / 2.0).round().clamp(-(spread as f64), spread as f64) as i32))
            .collect();
        let a_s = Mat::from_fn(n, n, |i, j| s[i] * a[(i, j)] / s[j]);
        let b_s = Mat::from_fn(n, 1, |i, j| s[i] * b[(i, j)]);
        let q_s = Mat::from_fn(n, n, |i, j| q[(i, j)] / (s[i] * s[j]));
        let unscale = |x: &Mat<f64>| Mat::from_fn(n, n, |i, j| s[i] * x[(i, j)] * s[j]);
        let e = Mat::<f64>::identity(n, n) + rng.matrix(n, n) * faer::Scale(0.2);
        let e_s = Mat::from_fn(n, n, |i, j| s[i] * e[(i, j)] / s[j]);
        for discrete in [false, true] {
            let solve = |a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, e: &Mat<f64>| {
                if discrete {
                    let d = Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
                    if descriptor { d.descriptor(e.as_ref()).solve() } else { d.solve() }
                } else {
                    let c = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
                    if descriptor { c.descriptor(e.as_ref()).solve() } else { c.solve() }
                }
            };
            let (plain, scaled) = (solve(&a, &b, &q, &e), solve(&a_s, &b_s, &q_s, &e_s));
            let (plain, scaled) = (plain.unwrap(), scaled.unwrap());
            // The residual bound of `random_stabilisable_systems`, for the scaled data: the
            // rounding floor of the terms is invariant under the change of units.
            let floor = if discrete {
                dare_rounding_floor(&a_s, &b_s, &q_s, &r, &scaled.x)
            } else {
                care_rounding_floor(&a_s, &(&b_s * b_s.transpose()), &q_s, &scaled.x)
            };
            // (The floors are those of E = I; with a descriptor the bound is the same order.)
            let bound = if descriptor { 1e-12f64.max(1000.0 * floor) } else { 1e-13f64.max(100.0 * floor) };
            prop_assert!(scaled.residual < bound, "discrete {discrete}: residual {:e} > {bound:e}", scaled.residual);
            // Both are computed, so the bound follows the conditioning of the basis, not the
            // units; below rcond 1e-6 (rare draws) neither answer has digits to compare.
            if plain.rcond < 1e-6 {
                continue;
            }
            let bound = 1e-9 / plain.rcond.min(1.0);
            let err = rel_err(&unscale(&scaled.x), &plain.x);
            prop_assert!(err < bound, "discrete {discrete}: X error {err:e} (rcond {:e})", plain.rcond);
            let k = Mat::from_fn(1, n, |_, j| scaled.k[(0, j)] * s[j]);
            prop_assert!(rel_err(&k, &plain.k) < bound, "discrete {discrete}: K error {:e}", rel_err(&k, &plain.k));
        }
    }

    #[test]
    fn random_bad_input_is_an_error_never_a_panic(seed in any::<u64>(), n in 1usize..5, kind in 0usize..6) {
        let mut rng = Rng::new(seed);
        let mut a = rng.matrix(n, n);
        let mut b = rng.matrix(n, 1);
        let mut q = Mat::<f64>::identity(n, n);
        let mut r = mat(&[&[1.0]]);
        match kind {
            0 => a[(0, 0)] = f64::NAN,
            1 => b[(n - 1, 0)] = f64::INFINITY,
            2 => { if n > 1 { q[(0, 1)] = 1.0 } else { q[(0, 0)] = f64::NEG_INFINITY } }
            3 => r[(0, 0)] = -1.0,
            4 => b = rng.matrix(n + 1, 1),
            _ => q = rng.matrix(n, n + 1),
        }
        prop_assert!(care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).is_err());
        if kind != 3 {
            prop_assert!(dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).is_err());
        }
    }
}

#[test]
fn errors_name_the_argument_and_the_numbers() {
    let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
    let b = mat(&[&[0.0], &[1.0]]);
    let q = mat(&[&[1.0, 0.5], &[0.0, 1.0]]);
    let err = care(a.as_ref(), b.as_ref(), q.as_ref(), mat(&[&[1.0]]).as_ref()).unwrap_err();
    assert!(
        matches!(err, Error::NotSymmetric { argument: "q", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("`q`"));
    let err = care(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        mat(&[&[-2.0]]).as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::NotPositiveDefinite { argument: "r", .. }),
        "{err}"
    );
    let err = Care::new(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .descriptor(mat(&[&[1.0, 1.0], &[1.0, 1.0]]).as_ref())
    .solve()
    .unwrap_err();
    assert!(matches!(err, Error::Singular { what: "e", .. }), "{err}");
    // Empty problems: no states, or no inputs (then the CARE is a Lyapunov equation).
    let z = Mat::<f64>::zeros(0, 0);
    let sol = care(
        z.as_ref(),
        Mat::<f64>::zeros(0, 1).as_ref(),
        z.as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .unwrap();
    assert_eq!((sol.x.nrows(), sol.k.nrows(), sol.k.ncols()), (0, 1, 0));
    let stable = mat(&[&[-1.0]]);
    let sol = care(
        stable.as_ref(),
        Mat::<f64>::zeros(1, 0).as_ref(),
        mat(&[&[2.0]]).as_ref(),
        z.as_ref(),
    )
    .unwrap();
    assert!((sol.x[(0, 0)] - 1.0).abs() < 1e-15);
    let sol = dare(
        mat(&[&[0.5]]).as_ref(),
        Mat::<f64>::zeros(1, 0).as_ref(),
        mat(&[&[0.75]]).as_ref(),
        z.as_ref(),
    )
    .unwrap();
    assert!((sol.x[(0, 0)] - 1.0).abs() < 1e-15);
    // A rounding-level asymmetry passes and is symmetrised.
    let q = mat(&[&[1.0, 0.5], &[0.5 + 1e-17, 1.0]]);
    assert!(care(a.as_ref(), b.as_ref(), q.as_ref(), mat(&[&[1.0]]).as_ref()).is_ok());
}

#[test]
fn lqr_wrappers_check_the_domain_and_the_cost() {
    let cont = StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref(),
        mat(&[&[0.0], &[1.0]]).as_ref(),
        mat(&[&[1.0, 0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let disc = StateSpace::discrete(
        mat(&[&[1.0, 0.1], &[0.0, 1.0]]).as_ref(),
        mat(&[&[0.005], &[0.1]]).as_ref(),
        mat(&[&[1.0, 0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        0.1,
    )
    .unwrap();
    let cost =
        QuadraticCost::new(Mat::<f64>::identity(2, 2).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    assert!(matches!(
        lqr(&disc, &cost),
        Err(Error::WrongDomain {
            function: "lqr",
            ..
        })
    ));
    assert!(matches!(
        dlqr(&cont, &cost),
        Err(Error::WrongDomain {
            function: "dlqr",
            ..
        })
    ));
    let wrong =
        QuadraticCost::new(Mat::<f64>::identity(3, 3).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    assert!(matches!(lqr(&cont, &wrong), Err(Error::Shape { .. })));
    // Cross term: N that makes the joint weight indefinite is refused.
    assert!(matches!(
        cost.clone().with_cross(mat(&[&[2.0], &[0.0]]).as_ref()),
        Err(Error::NotPositiveSemidefinite {
            argument: "[[Q, N], [Nᵀ, R]]",
            ..
        })
    ));
    let with_n = cost
        .clone()
        .with_cross(mat(&[&[0.5], &[0.0]]).as_ref())
        .unwrap();
    let d = lqr(&cont, &with_n).unwrap();
    // K = R⁻¹(BᵀX + Nᵀ).
    let k = mat(&[&[0.0, 1.0]]) * &d.x + mat(&[&[0.5, 0.0]]);
    assert!(rel_err(&d.k, &k) < 1e-14);
    assert!(dlqr(&disc, &with_n)
        .unwrap()
        .poles
        .iter()
        .all(|p| p.norm() < 1.0));
    assert!(matches!(
        QuadraticCost::new(mat(&[&[-1.0]]).as_ref(), mat(&[&[1.0]]).as_ref()),
        Err(Error::NotPositiveSemidefinite { argument: "q", .. })
    ));
}

#[test]
fn extreme_scaling_gives_the_same_solution() {
    // (A, Q, R) → (cA, cQ, R/c) multiplies the CARE by c; (Q, R) → (cQ, cR) multiplies the DARE
    // by c: X is unchanged (resp. scaled by c).
    let mut rng = Rng::new(8);
    let (n, m) = (5, 2);
    let a = rng.matrix(n, n);
    let b = rng.matrix(n, m);
    let g = rng.matrix(n, n);
    let q = &g * g.transpose() + Mat::<f64>::identity(n, n);
    let r = Mat::<f64>::identity(m, m);
    let x = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .unwrap()
        .x;
    let xd = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .unwrap()
        .x;
    for c in [1e-150f64, 1e-60, 1e60, 1e150] {
        let scaled =
            |m: &Mat<f64>, f: f64| Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * f);
        let sol = care(
            scaled(&a, c).as_ref(),
            b.as_ref(),
            scaled(&q, c).as_ref(),
            scaled(&r, 1.0 / c).as_ref(),
        )
        .unwrap();
        assert!(
            rel_err(&sol.x, &x) < 1e-10,
            "care c = {c:e}: {:e}",
            rel_err(&sol.x, &x)
        );
        assert!(sol.residual < 1e-13);
        let sol = dare(
            a.as_ref(),
            b.as_ref(),
            scaled(&q, c).as_ref(),
            scaled(&r, c).as_ref(),
        )
        .unwrap();
        assert!(
            rel_err(&sol.x, &scaled(&xd, c)) < 1e-10,
            "dare c = {c:e}: {:e}",
            rel_err(&sol.x, &scaled(&xd, c))
        );
    }
}

/// A (4 states) and B (2 inputs) of the ill-conditioned-R family, R = U diag(1, d) Uᵀ with U a
/// rotation by 0.3 rad; the same expressions as `tests/data/ill_conditioned_r.py`.
fn ill_conditioned_r_problem(d: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = 4;
    let a = Mat::from_fn(n, n, |i, j| {
        ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.5 + if i == j { 0.2 } else { 0.0 }
    });
    let b = Mat::from_fn(n, 2, |i, j| ((i * 5 + j * 11) % 7) as f64 * 0.2 - 0.4);
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let u = [[c, -s], [s, c]];
    let r = Mat::from_fn(2, 2, |i, j| u[i][0] * u[j][0] * 1.0 + u[i][1] * u[j][1] * d);
    (a, b, Mat::identity(n, n), r)
}

#[test]
// The reference digits exactly as the script prints them (17 significant).
#[allow(clippy::excessive_precision)]
fn ill_conditioned_r_is_solved_through_the_extended_pencil() {
    // Reference X: mpmath at 80 digits (tests/data/ill_conditioned_r.py). The bounds are ~10×
    // the problem's own sensitivity to a 1e-16 relative change of the data (the script prints
    // it: 4e-16, 4e-15, 9e-13, 3e-11) and at or above scipy 1.17's forward error (6e-16, 1e-14,
    // 8e-13, 2e-11). Through the Hamiltonian (G = BR⁻¹Bᵀ formed) the errors were 1.5e-13,
    // 1.3e-11, 1.3e-7 and 8.7e-4: that is why R with rcond < 1e-2 takes the extended pencil.
    let cases: [(f64, f64, [f64; 16]); 4] = [
        (
            1e-3,
            1e-14,
            [
                1.11653206992103904e+00,
                1.20653548267145116e+00,
                1.00369412301274408e+00,
                2.19870245871079062e-01,
                1.20653548267145116e+00,
                2.73746857741825966e+00,
                1.65896684858730259e+00,
                9.92996514060865865e-01,
                1.00369412301274408e+00,
                1.65896684858730259e+00,
                2.02857961291444600e+00,
                1.11213074397328193e+00,
                2.19870245871079062e-01,
                9.92996514060865865e-01,
                1.11213074397328193e+00,
                9.28194122049247117e-01,
            ],
        ),
        (
            1e-6,
            1e-13,
            [
                1.06229944453632275e+00,
                1.18792369537966569e+00,
                9.82261575713168300e-01,
                1.80021259460582589e-01,
                1.18792369537966569e+00,
                2.73001908382926750e+00,
                1.65155489434150726e+00,
                9.78697774652717123e-01,
                9.82261575713168300e-01,
                1.65155489434150726e+00,
                2.02010161658304455e+00,
                1.09635841329038608e+00,
                1.80021259460582589e-01,
                9.78697774652717123e-01,
                1.09635841329038608e+00,
                8.98530602548447854e-01,
            ],
        ),
        (
            1e-10,
            1e-11,
            [
                1.06052020582781537e+00,
                1.18736157106010576e+00,
                9.81556962811917066e-01,
                1.78748776191168968e-01,
                1.18736157106010576e+00,
                2.72984038294199083e+00,
                1.65133222685244863e+00,
                9.78295097747743148e-01,
                9.81556962811917066e-01,
                1.65133222685244863e+00,
                2.01982256827578732e+00,
                1.09585446211246818e+00,
                1.78748776191168968e-01,
                9.78295097747743148e-01,
                1.09585446211246818e+00,
                8.97620136896786325e-01,
            ],
        ),
        (
            1e-13,
            3e-10,
            [
                1.06050279387409940e+00,
                1.18735608534930193e+00,
                9.81550066815988997e-01,
                1.78736334555404414e-01,
                1.18735608534930193e+00,
                2.72983865453460339e+00,
                1.65133005423378254e+00,
                9.78291177891463803e-01,
                9.81550066815988997e-01,
                1.65133005423378254e+00,
                2.01981983711910518e+00,
                1.09584953460626733e+00,
                1.78736334555404414e-01,
                9.78291177891463803e-01,
                1.09584953460626733e+00,
                8.97611246739467794e-01,
            ],
        ),
    ];
    for (d, bound, exact) in cases {
        let (a, b, q, r) = ill_conditioned_r_problem(d);
        let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .unwrap_or_else(|e| panic!("d = {d:e}: {e}"));
        let exact = Mat::from_fn(4, 4, |i, j| exact[4 * i + j]);
        let err = rel_err(&sol.x, &exact);
        assert!(err <= bound, "d = {d:e}: forward error {err:e} > {bound:e}");
        assert!(
            sol.residual < 1e-14,
            "d = {d:e}: residual {:e}",
            sol.residual
        );
        assert!(sol.poles.iter().all(|p| p.re < 0.0), "d = {d:e}");
        // The gain satisfies RK = BᵀX to rounding level of its terms (‖R‖‖K‖ grows like
        // d^-1/2), without R⁻¹ having been formed.
        let gap = (&r * &sol.k - b.transpose() * &sol.x).norm_l2();
        let scale = r.norm_l2() * sol.k.norm_l2() + b.norm_l2() * sol.x.norm_l2();
        assert!(
            gap <= 100.0 * f64::EPSILON * scale,
            "d = {d:e}: {:e}",
            gap / scale
        );
    }
}

#[test]
fn r_singular_to_working_precision_is_refused_with_the_reason() {
    // d = 1e-15 = 4.5·ε·‖R‖: two eigenvalues of the compressed pencil have |β| at rounding level,
    // so which of them is stable cannot be decided. (scipy 1.17 counts α/β = −∞ as stable
    // and happens to return a good X here; the sign of an infinite eigenvalue is a rounding
    // artefact, so this crate refuses.)
    let (a, b, q, r) = ill_conditioned_r_problem(1e-15);
    let err = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap_err();
    assert!(
        matches!(err, Error::NoStabilizingSolution { .. }) && err.to_string().contains("infinite"),
        "{err}"
    );
}

#[test]
fn extended_pencil_handles_the_cross_term_and_the_descriptor() {
    // rcond(R) ≈ 1e-3 (extended pencil). With E and S the solution must satisfy
    // EᵀXE = Y, Y the solution of the same equation for (E⁻¹A, E⁻¹B) — and the cross term
    // must give the CARE in its eliminated form (A − BR⁻¹Sᵀ, Q − SR⁻¹Sᵀ), accurate at this
    // κ(R) to ~1e-13.
    let (a, b, q, r) = ill_conditioned_r_problem(1e-3);
    let e = Mat::from_fn(4, 4, |i, j| {
        if i == j {
            2.0 + 0.25 * i as f64
        } else if j == i + 1 {
            0.5
        } else {
            0.0
        }
    });
    let s = Mat::from_fn(4, 2, |i, j| 0.05 * (i as f64 - j as f64));
    let general = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .cross(s.as_ref())
        .descriptor(e.as_ref())
        .solve()
        .unwrap();
    assert!(general.residual < 1e-14, "residual {:e}", general.residual);
    use faer::linalg::solvers::Solve;
    let inverse = |m: &Mat<f64>| {
        m.partial_piv_lu()
            .solve(Mat::<f64>::identity(m.nrows(), m.nrows()))
    };
    let e_inv = inverse(&e);
    let (ae, be) = (&e_inv * &a, &e_inv * &b);
    let r_inv = inverse(&r);
    let a_s = &ae - &be * &r_inv * s.transpose();
    let q_s = &q - &s * &r_inv * s.transpose();
    let q_s = Mat::from_fn(4, 4, |i, j| 0.5 * (q_s[(i, j)] + q_s[(j, i)]));
    let reduced = care(a_s.as_ref(), be.as_ref(), q_s.as_ref(), r.as_ref()).unwrap();
    let etxe = e.transpose() * &general.x * &e;
    assert!(
        rel_err(&etxe, &reduced.x) < 1e-11,
        "{:e}",
        rel_err(&etxe, &reduced.x)
    );
    // K = R⁻¹(BᵀXE + Sᵀ) = K_reduced + R⁻¹Sᵀ, as B̃ᵀY = BᵀXE.
    let k = &reduced.k + &r_inv * s.transpose();
    assert!(
        rel_err(&general.k, &k) < 1e-10,
        "{:e}",
        rel_err(&general.k, &k)
    );
}

#[test]
// The reference digits exactly as the script prints them (17 significant).
#[allow(clippy::excessive_precision)]
fn ill_conditioned_r_dare_is_refined_on_the_true_equation() {
    // The DARE needs no extended pencil: Hewer's refinement evaluates the equation with
    // (R + BᵀXB)⁻¹, never R⁻¹, and converges to the true solution from the Schur one.
    // Reference X: mpmath at 80 digits (tests/data/ill_conditioned_r.py); scipy 1.17's forward
    // errors 9.6e-16 and 5.0e-16.
    let cases: [(f64, [f64; 16]); 2] = [
        (
            1e-6,
            [
                1.24252560007771184e+00,
                2.63601552446587950e-01,
                -1.29863131251463065e-01,
                1.10561867637076400e-01,
                2.63601552446587950e-01,
                1.30867120526161718e+00,
                -1.90662553665235962e-01,
                1.17884296941437094e-01,
                -1.29863131251463065e-01,
                -1.90662553665235962e-01,
                1.28244211932215624e+00,
                -3.43020193907650872e-01,
                1.10561867637076400e-01,
                1.17884296941437094e-01,
                -3.43020193907650872e-01,
                1.86686636841303333e+00,
            ],
        ),
        (
            1e-13,
            [
                1.24252514840817141e+00,
                2.63602032334818603e-01,
                -1.29862994431468731e-01,
                1.10561735463645228e-01,
                2.63602032334818603e-01,
                1.30867068723511393e+00,
                -1.90662675119970204e-01,
                1.17884398364508203e-01,
                -1.29862994431468731e-01,
                -1.90662675119970204e-01,
                1.28244195933034488e+00,
                -3.43019976218630895e-01,
                1.10561735463645228e-01,
                1.17884398364508203e-01,
                -3.43019976218630895e-01,
                1.86686605475034995e+00,
            ],
        ),
    ];
    for (d, exact) in cases {
        let (a, b, q, r) = ill_conditioned_r_problem(d);
        let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .unwrap_or_else(|e| panic!("d = {d:e}: {e}"));
        let exact = Mat::from_fn(4, 4, |i, j| exact[4 * i + j]);
        let err = rel_err(&sol.x, &exact);
        assert!(err <= 1e-14, "d = {d:e}: forward error {err:e}");
        assert!(
            sol.residual < 1e-15,
            "d = {d:e}: residual {:e}",
            sol.residual
        );
    }
}

#[test]
fn large_solutions_keep_the_accuracy_of_the_schur_method() {
    // Random CAREs with ‖X‖ ~ 10⁸–10⁹ (tests/data/large_x_care.txt; X from mpmath at 60 digits,
    // tests/data/large_x_care.py). The Schur solution's residual (~4·10⁻⁹) is at the rounding
    // floor of the residual formed with G = bbᵀ; Newton steps below that floor lowered it to
    // 2.6·10⁻⁹ while taking the forward error from 7·10⁻⁹ to 1.5·10⁻⁵ (seed 550) and from
    // 1.6·10⁻⁸ to 2·10⁻⁷ (seed 339). Formed from W = bᵀY its floor is ~4·10⁻¹² (K = bᵀX/r is
    // small where X is large), and one step gives 8·10⁻¹³ and forward errors 1.3·10⁻⁹ and
    // 6.8·10⁻¹⁰. scipy 1.17: 1.5·10⁻⁸ and 1.4·10⁻⁸.
    let data = read_reference("large_x_care.txt");
    for seed in ["seed339", "seed550"] {
        let get = |name: &str| &data[&format!("{seed}.{name}")];
        let sol = care(
            get("a").as_ref(),
            get("b").as_ref(),
            get("q").as_ref(),
            get("r").as_ref(),
        )
        .unwrap();
        let err = rel_err(&sol.x, get("x_exact"));
        assert!(err < 5e-9, "{seed}: forward error {err:e}");
        assert!(sol.poles.iter().all(|p| p.re < 0.0), "{seed}");
    }
}

#[test]
fn inputs_in_very_different_units_are_solved_to_working_accuracy() {
    // Random CAREs with R = I and B's columns s^(-j/2) apart (n = 6, m = 3, 12 per s;
    // tests/data/input_spread.txt, X from mpmath at 60 digits by tests/data/input_spread.py).
    // G = BBᵀ has eigenvalues spanning ~s², and its rounding (ε‖G‖ per entry) swamps the small
    // ones. The Hamiltonian's solution carries that error, and a Newton refinement whose
    // residual was formed with G stopped at that residual's rounding floor: worst forward
    // errors 1.0e-13 at s = 10, 1.6e-12 at 10³, 6.5e-12 at 10⁴, 3.8e-11 at 10⁵. Formed from
    // W = BᵀY instead (with its own rounding floor) the refinement reaches the accuracy of
    // the extended pencil. scipy 1.17 (extended pencil, no refinement), worst per s:
    // 4.5e-14, 3.8e-14, 1.0e-13, 1.5e-13, 9.7e-14, 7.6e-13, 8.4e-13, 1.9e-11. The worst cases
    // at 10³ (‖X‖ = 2.5·10⁴) and 10⁵ (5.4·10⁵) are ill conditioned: the exact X rounded to
    // double has residual 2.4·10⁻¹⁴ at 10⁵.
    let data = read_reference("input_spread.txt");
    for (s, bound) in [
        ("1e+00", 2e-14),
        ("3e+00", 2e-14),
        ("1e+01", 2e-14),
        ("3e+01", 2e-14),
        ("1e+02", 2e-14),
        ("1e+03", 5e-13),
        ("1e+04", 1e-13),
        ("1e+05", 1.5e-11),
    ] {
        let mut worst = 0.0f64;
        for k in 0..12 {
            let get = |name: &str| &data[&format!("s{s}_{k}.{name}")];
            let sol = care(
                get("a").as_ref(),
                get("b").as_ref(),
                get("q").as_ref(),
                Mat::<f64>::identity(3, 3).as_ref(),
            )
            .unwrap_or_else(|e| panic!("s = {s}, case {k}: {e}"));
            assert!(
                sol.residual < 1e-13,
                "s = {s}, case {k}: residual {:e}",
                sol.residual
            );
            assert!(sol.poles.iter().all(|p| p.re < 0.0));
            worst = worst.max(rel_err(&sol.x, get("x_exact")));
        }
        assert!(
            worst <= bound,
            "s = {s}: forward error {worst:e} > {bound:e}"
        );
    }
}

#[test]
fn large_dare_solutions_are_accurate() {
    // Ten random single-input DAREs with ‖X‖ = 1.7·10⁷ … 6.2·10¹⁰ (tests/data/large_x_dare.txt,
    // X from mpmath at 60 digits). Forward errors of this crate (Hewer's iteration on the true
    // equation after the Cayley-transformed subspace): 4.7e-11, 3.2e-10, 6.1e-9, 1.8e-11,
    // 3.5e-11, 4.1e-8, 2.9e-10, 4.6e-9, 8.2e-13, 1.3e-11; scipy 1.17: 6.8e-9, 7.6e-9, 2.8e-7,
    // 1.1e-8, 2.9e-10, 2.9e-6, 2.7e-9, 1.8e-7, 7.6e-10, 2.4e-7. The bound is 10× this crate's
    // error, at least 1e-11, and never above scipy's.
    let data = read_reference("large_x_dare.txt");
    let bounds = [
        5e-10, 3e-9, 6e-8, 1e-10, 2.9e-10, 4e-7, 2.7e-9, 4.6e-8, 1e-11, 1.3e-10,
    ];
    for (k, bound) in bounds.iter().enumerate() {
        let get = |name: &str| &data[&format!("c{k}.{name}")];
        let sol = dare(
            get("a").as_ref(),
            get("b").as_ref(),
            get("q").as_ref(),
            get("r").as_ref(),
        )
        .unwrap_or_else(|e| panic!("case {k}: {e}"));
        let err = rel_err(&sol.x, get("x"));
        assert!(err <= *bound, "case {k}: forward error {err:e} > {bound:e}");
        assert!(
            sol.residual < 1e-13,
            "case {k}: residual {:e}",
            sol.residual
        );
    }
}

#[test]
fn an_equation_near_the_limit_of_double_precision_is_solved_and_a_tighter_bound_refused() {
    // 28 states, one input, ‖X‖ = 8.5·10¹³, rcond(U₁₁) = 7·10⁻¹⁵ (beyond550 in
    // tests/data/large_x_care.txt, X from mpmath at 60 digits). The Schur solution has residual
    // 2.5·10⁻³; while refinement measured the residual with G = bbᵀ formed, its rounding
    // floor (~3·10⁻²: X is huge, K = bᵀX/r is not) stopped it there, with forward error
    // 4.8·10⁻³. Formed from W = bᵀY, the floor is 3·10⁻⁹, and two Kleinman steps reach
    // residual 3.9·10⁻¹⁰, forward error 9.6·10⁻⁶ (scipy 1.17: 6.6·10⁻⁴). A bound on the
    // residual below what was reached gives `AccuracyNotMet`, with the residual achieved.
    let data = read_reference("large_x_care.txt");
    let get = |name: &str| &data[&format!("beyond550.{name}")];
    let equation = Care::new(
        get("a").as_ref(),
        get("b").as_ref(),
        get("q").as_ref(),
        get("r").as_ref(),
    );
    let sol = equation.solve().unwrap();
    assert!(sol.residual < 1e-8, "residual {:e}", sol.residual);
    let err = rel_err(&sol.x, get("x_exact"));
    assert!(err < 1e-4, "forward error {err:e}");
    assert!(sol.poles.iter().all(|p| p.re < 0.0));
    let tolerance = sol.residual / 4.0;
    match equation.max_residual(tolerance).solve() {
        Err(Error::AccuracyNotMet {
            solver,
            residual,
            tolerance: bound,
        }) => {
            assert_eq!(solver, "care");
            assert_eq!(bound, tolerance);
            assert_eq!(residual, sol.residual);
        }
        other => panic!("expected AccuracyNotMet, got {other:?}"),
    }
}

#[test]
// The references exactly as the script prints them (20 significant digits).
#[allow(clippy::excessive_precision)]
fn scalar_cares_with_an_ill_conditioned_r_are_solved_to_working_accuracy() {
    // Found by a randomised sweep of CAREs in mixed units: n = 1, three inputs, κ₁(R) = 116…190
    // (below the extended pencil's rcond threshold). Before, the pencil resolved X to 6·10⁻¹¹
    // (weak input; its gain K ~ 10⁻⁷ lost its digits and the equation was refused as
    // AccuracyNotMet), 8·10⁻⁸ (strong input: the norm scaling mixed B's and R's rows in the
    // compression) and 5·10⁻⁸ (weak unstable input; scipy 6·10⁻⁷). References: mpmath at 50
    // digits of the closed form (tests/data/scalar_care_mixed_inputs.{py,txt}).
    let weak = [
        -1.063083815194767e-8,
        -6.856330329077295e-9,
        7.678647624386225e-9,
    ];
    let strong = [-14871043.709618248, 18810543.54220877, -35523823.30960625];
    let weak_unstable = [
        4.419545837910233e-7,
        -1.9951499636693778e-7,
        -2.8508804953253854e-7,
    ];
    let r1 = mat(&[
        &[8.966915265173805, -4.841864139856399, -3.6756704583745217],
        &[-4.841864139856399, 10.036568492821006, 6.99698676869355],
        &[-3.6756704583745217, 6.99698676869355, 5.217202452225806],
    ]);
    let r2 = mat(&[
        &[2.950152901863377, -0.040653547446121326, -0.264377404038152],
        &[
            -0.040653547446121326,
            9.416472970318535,
            -6.0641001982447476,
        ],
        &[-0.264377404038152, -6.0641001982447476, 4.077585250228629],
    ]);
    let r3 = mat(&[
        &[6.896438127363804, 5.89784019745607, -4.336411428935021],
        &[5.89784019745607, 6.959731599591867, -3.2179573764102294],
        &[-4.336411428935021, -3.2179573764102294, 3.0731369095262644],
    ]);
    let cases = [
        (
            "weak",
            -1.6451202713639876,
            weak,
            110.40729599706351,
            &r1,
            33.555995242075239409,
        ),
        (
            "strong",
            -0.531098054375538,
            strong,
            1.0431594623189425e-17,
            &r2,
            9.4497692638935232813e-18,
        ),
        (
            "weak unstable",
            0.529740133020692,
            weak_unstable,
            0.0003404875149151034,
            &r3,
            3628651190589.6912233,
        ),
    ];
    for (name, a, b, q, r, exact) in cases {
        let b = mat(&[&b]);
        let sol = care(
            mat(&[&[a]]).as_ref(),
            b.as_ref(),
            mat(&[&[q]]).as_ref(),
            r.as_ref(),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let err = (sol.x[(0, 0)] - exact).abs() / exact;
        assert!(err <= 1e-14, "{name}: forward error {err:e}");
        assert!(sol.residual <= 1e-14, "{name}: residual {:e}", sol.residual);
        assert!(sol.poles[0].re < 0.0, "{name}");
    }
}

#[test]
fn states_in_mixed_units_with_an_ill_conditioned_r_are_solved() {
    // From the same sweep: n = 5, m = 3, states 10⁸ apart (|A| up to 8·10¹⁵), κ₁(R) = 141. The
    // extended pencil alone refused it ("U1 singular", rcond 6·10⁻¹⁷); the unscaled pencil or
    // the Hamiltonian solve it. scipy 1.17: relative residual 3.2·10⁻¹⁵, abscissa −1.30.
    let a = mat(&[
        &[
            0.2690924416508789,
            -22403.379625576108,
            -695314423.5156136,
            1.3783485745185875e-05,
            55322972951.38694,
        ],
        &[
            -4.380687006562099e-05,
            0.4967955482278946,
            28112.845534499458,
            1.295928295909162e-09,
            -12470036.706424966,
        ],
        &[
            -4.981145747297607e-09,
            -2.2279446516883802e-05,
            0.06651894856355911,
            -2.89958126045797e-14,
            774.186863306936,
        ],
        &[
            -91440.56959982484,
            88719109.65148579,
            -1966878895950.0159,
            0.5846533871887265,
            -8487462023823002.0,
        ],
        &[
            1.504747974790951e-11,
            -4.704934578822845e-08,
            -0.0031936902909350693,
            -3.880489242758093e-17,
            0.9160084839634857,
        ],
    ]);
    let b = mat(&[
        &[-3455.7646217796823, 1315.597661978585, 1282.2019875915053],
        &[
            0.05414544572099945,
            -0.13797339219923496,
            0.07020565346850069,
        ],
        &[
            1.624238683797332e-05,
            -3.0532611215253054e-07,
            5.724921644188786e-06,
        ],
        &[174856270.54964626, 42582781.859848075, 84184771.56662308],
        &[
            -1.1853593117533419e-08,
            1.1210213194868452e-08,
            1.0961078844853209e-08,
        ],
    ]);
    let q = mat(&[
        &[
            2.0120384710391603e-06,
            -0.012511255102643355,
            -500.7544528150633,
            1.135696289508029e-11,
            18553.65030444488,
        ],
        &[
            -0.012511255102643355,
            136.441948099169,
            4346773.837918691,
            -1.4092907089173383e-07,
            297466956.3884629,
        ],
        &[
            -500.7544528150633,
            4346773.837918691,
            257166371686.10406,
            -0.006578259684739054,
            -34925987210468.01,
        ],
        &[
            1.1356962895080288e-11,
            -1.4092907089173383e-07,
            -0.006578259684739053,
            2.643455871351539e-16,
            0.4300282526462925,
        ],
        &[
            18553.65030444488,
            297466956.38846296,
            -34925987210468.01,
            0.43002825264629246,
            1.914505059651938e+16,
        ],
    ]);
    let r = mat(&[
        &[5.6295251168536415, 2.3264711580075335, -4.955777879483902],
        &[2.3264711580075335, 1.2663194281764842, -1.6855539166812625],
        &[-4.955777879483902, -1.6855539166812625, 5.46512867152014],
    ]);
    let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    assert!(sol.residual <= 1e-13, "residual {:e}", sol.residual);
    assert!(sol.poles.iter().all(|p| p.re < 0.0));
}

/// Cheap control on the truck seat: as r → 0 the fast closed-loop pole grows like r^(−1/2)
/// (−2.3·10¹³ at r = 10⁻¹⁶) while the slowest stays at −0.3164, and from r = 10⁻¹¹ the
/// Hamiltonian's boundary test — 10·2n·ε‖H‖κ(λ), with ‖H‖ set by G = BR⁻¹Bᵀ — can no longer
/// separate that pole from the axis. The extended pencil, whose data carry R and B instead of
/// 1/r, resolves it; against 60-digit references (`tests/data/cheap_control_care.py`) scipy's
/// forward errors are 3·10⁻¹³…4·10⁻¹² where it solves (it refuses r = 10⁻¹²) and slycot's
/// 3·10⁻⁴ at 10⁻⁸ growing to 100 % (refused at 10⁻¹²). Before this second opinion lqcontrol
/// solved r ≥ 10⁻¹⁰ and refused the rest with `EigenvalueOnBoundary`.
#[test]
fn cheap_control_beyond_the_hamiltonians_reach_is_solved_through_the_extended_pencil() {
    let reference = read_reference("cheap_control_care.txt");
    let (a, b, q) = (&reference["a"], &reference["b"], &reference["q"]);
    for exponent in [8, 10, 11, 12, 14, 16] {
        let r = Mat::from_fn(1, 1, |_, _| 10f64.powi(-exponent));
        let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .unwrap_or_else(|e| panic!("r = 1e-{exponent}: {e}"));
        let x_error = rel_err(&sol.x, &reference[&format!("x_{exponent}")]);
        let k_error = rel_err(&sol.k, &reference[&format!("k_{exponent}")]);
        // Measured: X ≤ 1.6·10⁻¹⁶, K ≤ 1.9·10⁻¹⁶ relative at every r.
        assert!(
            x_error < 1e-14 && k_error < 1e-14,
            "r = 1e-{exponent}: X {x_error:.1e}, K {k_error:.1e}"
        );
        assert!(
            sol.residual < 1e-14,
            "r = 1e-{exponent}: residual {:.1e}",
            sol.residual
        );
        let slowest = sol.poles.iter().map(|p| p.re).fold(f64::MIN, f64::max);
        assert!(
            (slowest + 0.3164).abs() < 1e-3,
            "r = 1e-{exponent}: slowest pole {slowest}"
        );
    }
}

/// The cheap-control CAREs above in descriptor form (E·A, E·B, E with κ(E) ≈ 10, as rounded in
/// the data file) and with a cross term S = √r·c (the joint weight stays positive
/// semidefinite), against 60-digit references for those rounded data. X is large against the
/// gain here, so BᵀXE formed from the returned X cancels: the gain computed that way was
/// 1.7·10⁻⁴ off at r = 10⁻¹⁶ (1.3·10⁻⁴ with S) and the original form's evaluated residual
/// 9.5·10⁻⁵ (refused by the √ε bound) for an X accurate to 7·10⁻¹³. Gain and residual are now
/// formed from the reduced unknown Y = EᵀXE the solver works in (see `RiccatiSolution::residual`).
#[test]
fn cheap_control_in_descriptor_form_and_with_a_cross_term_keeps_an_accurate_gain() {
    let reference = read_reference("cheap_control_care.txt");
    let (a, b, q) = (&reference["a"], &reference["b"], &reference["q"]);
    let (e, ea, eb) = (&reference["e"], &reference["ea"], &reference["eb"]);
    for exponent in [8, 10, 12, 16] {
        let r = Mat::from_fn(1, 1, |_, _| 10f64.powi(-exponent));
        let s = &reference[&format!("s_{exponent}")];
        let cases = [
            (
                "E",
                Care::new(ea.as_ref(), eb.as_ref(), q.as_ref(), r.as_ref()).descriptor(e.as_ref()),
                "d",
            ),
            (
                "S",
                Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).cross(s.as_ref()),
                "s",
            ),
            (
                "E and S",
                Care::new(ea.as_ref(), eb.as_ref(), q.as_ref(), r.as_ref())
                    .descriptor(e.as_ref())
                    .cross(s.as_ref()),
                "ds",
            ),
        ];
        for (form, equation, key) in cases {
            let sol = equation
                .solve()
                .unwrap_or_else(|err| panic!("{form}, r = 1e-{exponent}: {err}"));
            let x_error = rel_err(&sol.x, &reference[&format!("x{key}_{exponent}")]);
            let k_error = rel_err(&sol.k, &reference[&format!("k{key}_{exponent}")]);
            // Measured: with E, X 7.2·10⁻¹³ and K 1.7·10⁻¹³ at every r — the reduction's
            // solves with E perturb Ã, B̃ by ε·κ(E) relative, which the equation's conditioning
            // (~10⁴ here: residuals ≤ 3·10⁻¹⁶) amplifies; with S alone ≤ 1.7·10⁻¹⁵. scipy
            // (`e=E`) refuses every descriptor case ("eigenvalues too close to the imaginary
            // axis").
            assert!(
                x_error < 1e-11 && k_error < 1e-11,
                "{form}, r = 1e-{exponent}: X {x_error:.1e}, K {k_error:.1e}"
            );
            assert!(
                sol.residual < 1e-14,
                "{form}, r = 1e-{exponent}: {:.1e}",
                sol.residual
            );
        }
    }
}

/// Small CAREs (n ≤ 8, R well conditioned) go through the fast path (`riccati::small`: matrix
/// sign function, then Newton steps with residuals in twofold arithmetic), whose X is the exact
/// solution for the data as given, to X's own rounding: every entry of X and K within two ulps
/// of the 60-digit references (the bound leaves one ulp for a different libm's exp/log2 in the
/// sign iteration's scaling) — the truck seat at the paper's weights
/// (tests/data/truck_seat_care.py) and the 96 random CAREs (n = 6, m = 3, inputs 1…10⁵ apart)
/// of tests/data/input_spread.py, and a lightly damped, nearly uncontrollable plant with
/// ‖X‖ ~ 10⁶ (tests/data/lightly_damped_care.py). Measured here: the truck seat's X has one
/// entry and K two entries 1 ulp off; the other X equal their references rounded. The Schur
/// method's X (the path for larger n) is 7.2·10⁻¹⁶ off entrywise on the truck seat, up to
/// 3.8·10⁻¹¹ on the random set (see above) and 1.2·10⁻⁹ on the damped plant. (A randomised
/// probe of 12 000 CAREs with n ≤ 8 in 14 families — mixed units, cheap and expensive control,
/// weak inputs, indefinite Q, light damping, nearly unstabilisable pairs, data near 10^±100 —
/// found the two paths 10⁻⁹…10⁻⁸ apart in 12 cases; in each the fast path's X equalled the
/// 60-digit solution rounded.)
#[test]
fn small_cares_are_solved_to_the_rounding_of_x() {
    let within_ulps = |x: &Mat<f64>, reference: &Mat<f64>, ulps: f64| {
        (0..x.nrows()).all(|i| {
            (0..x.ncols()).all(|j| {
                let exact = reference[(i, j)];
                (x[(i, j)] - exact).abs() <= ulps * f64::EPSILON * exact.abs()
            })
        })
    };
    let cheap = read_reference("cheap_control_care.txt");
    let seat = read_reference("truck_seat_care.txt");
    let sol = care(
        cheap["a"].as_ref(),
        cheap["b"].as_ref(),
        cheap["q"].as_ref(),
        seat["r"].as_ref(),
    )
    .unwrap();
    assert!(within_ulps(&sol.x, &seat["x"], 2.0), "truck seat X");
    assert!(within_ulps(&sol.k, &seat["k"], 2.0), "truck seat K");
    assert!(
        sol.residual < 1e-15,
        "truck seat residual {:e}",
        sol.residual
    );

    // Lightly damped and nearly uncontrollable (tests/data/lightly_damped_care.py): ‖X‖ ~ 10⁶.
    let damped = read_reference("lightly_damped_care.txt");
    let sol = care(
        damped["a"].as_ref(),
        damped["b"].as_ref(),
        damped["q"].as_ref(),
        Mat::<f64>::identity(1, 1).as_ref(),
    )
    .unwrap();
    assert!(within_ulps(&sol.x, &damped["x"], 2.0), "lightly damped X");
    // The same equation through the Schur method (a descriptor E = I takes it there): to
    // about κ·ε, as before the fast path — measured 1.2·10⁻⁹.
    let eye = Mat::<f64>::identity(4, 4);
    let schur = Care::new(
        damped["a"].as_ref(),
        damped["b"].as_ref(),
        damped["q"].as_ref(),
        Mat::<f64>::identity(1, 1).as_ref(),
    )
    .descriptor(eye.as_ref())
    .solve()
    .unwrap();
    assert!(rel_err(&schur.x, &damped["x"]) < 1e-8);

    let spread = read_reference("input_spread.txt");
    for s in [
        "1e+00", "3e+00", "1e+01", "3e+01", "1e+02", "1e+03", "1e+04", "1e+05",
    ] {
        for k in 0..12 {
            let get = |name: &str| &spread[&format!("s{s}_{k}.{name}")];
            let sol = care(
                get("a").as_ref(),
                get("b").as_ref(),
                get("q").as_ref(),
                Mat::<f64>::identity(3, 3).as_ref(),
            )
            .unwrap();
            assert!(
                within_ulps(&sol.x, get("x_exact"), 2.0),
                "s = {s}, case {k}"
            );
        }
    }
}

/// Scalar CAREs with cheap control (r = 10⁻¹⁰) and a large cross term: the eliminated weight
/// q − s²/r is ~ −10⁸ and the terms of the equation cancel by eight orders, but the equation is
/// well conditioned (closed-loop pole ~ −10⁴). The Schur method missed the √ε residual bound on
/// these five draws of the fast path's randomised probe (relative residuals 1.5·10⁻⁸ … 4.9·10⁻⁸:
/// `AccuracyNotMet`); the fast path's twofold residual of the original equation resolves them.
/// References: the stabilising root in 60-digit mpmath (tests/data/scalar_cross_term_care.py).
#[test]
fn cheap_control_with_a_large_cross_term_is_solved_to_rounding() {
    let data = read_reference("scalar_cross_term_care.txt");
    for k in 0..5 {
        let get = |name: &str| &data[&format!("{name}{k}")];
        let sol = Care::new(
            get("a").as_ref(),
            get("b").as_ref(),
            get("q").as_ref(),
            get("r").as_ref(),
        )
        .cross(get("s").as_ref())
        .solve()
        .unwrap_or_else(|e| panic!("case {k}: {e}"));
        let exact = get("x")[(0, 0)];
        let error = (sol.x[(0, 0)] - exact).abs() / exact.abs();
        // Measured: ≤ 8.7·10⁻¹⁷ (the rounding of x).
        assert!(error <= f64::EPSILON, "case {k}: relative error {error:e}");
        assert!(sol.poles[0].re < -1e3, "case {k}: pole {}", sol.poles[0]);
    }
}

/// DAREs above the stack fast path's orders (n > 8, R well conditioned, no descriptor) go
/// through the doubling route (`riccati::doubling`: structure-preserving doubling, then Hewer
/// steps on the original equation, verified as the Cayley route's solutions): on a 12-state,
/// 3-input DARE with an unstable plant (tests/data/medium_dare.py) its X is as close to the
/// 60-digit reference as the Cayley/Schur route's (reached through a descriptor E = I), with a
/// residual at the same level.
#[test]
fn medium_dares_are_solved_to_working_accuracy() {
    let data = read_reference("medium_dare.txt");
    let (a, b, q, r) = (&data["a"], &data["b"], &data["q"], &data["r"]);
    let exact = &data["x"];
    let sol = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    let eye = Mat::<f64>::identity(12, 12);
    let schur = Dare::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .descriptor(eye.as_ref())
        .solve()
        .unwrap();
    let (error, schur_error) = (rel_err(&sol.x, exact), rel_err(&schur.x, exact));
    // Measured: 1.9·10⁻¹⁵ (residual 1.7·10⁻¹⁶) against the Cayley route's 1.1·10⁻¹⁵ (1.3·10⁻¹⁶);
    // rcond 2.8·10⁻³ against 2.2·10⁻³.
    assert!(error <= 1e-14, "X: {error:e}");
    assert!(
        error <= 4.0 * schur_error.max(f64::EPSILON),
        "{error:e} vs {schur_error:e}"
    );
    assert!(
        sol.residual <= 4.0 * f64::EPSILON,
        "residual {:e}",
        sol.residual
    );
    assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
    assert!((0.1..=10.0).contains(&(sol.rcond / schur.rcond)));
}

/// Small DAREs (n ≤ 8, R well conditioned) go through the DARE's fast path
/// (`riccati::small_dare`: structure-preserving doubling, then Hewer steps with residuals in
/// twofold arithmetic), whose X is the exact solution for the data to X's own rounding: a
/// slowly sampled plant with five poles within 10⁻⁶ of the unit circle and ‖X‖ ~ 10⁶
/// (tests/data/slow_sampled_dare.py), every entry within two ulps of the 60-digit reference
/// (measured: all equal it rounded), where the Cayley/Schur path — reached here through a
/// descriptor E = I — is 1.7·10⁻⁹ off. (The probe that found it, 4000 DAREs with n ≤ 8 in 8
/// families, found only this family apart, the fast path exact in each case checked.)
#[test]
fn small_dares_are_solved_to_the_rounding_of_x() {
    let data = read_reference("slow_sampled_dare.txt");
    let r = Mat::<f64>::identity(1, 1);
    let sol = dare(
        data["a"].as_ref(),
        data["b"].as_ref(),
        data["q"].as_ref(),
        r.as_ref(),
    )
    .unwrap();
    let exact = &data["x"];
    let within_two_ulps = (0..6).all(|i| {
        (0..6).all(|j| {
            (sol.x[(i, j)] - exact[(i, j)]).abs() <= 2.0 * f64::EPSILON * exact[(i, j)].abs()
        })
    });
    assert!(within_two_ulps, "X: {:e}", rel_err(&sol.x, exact));
    assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
    let eye = Mat::<f64>::identity(6, 6);
    let schur = Dare::new(
        data["a"].as_ref(),
        data["b"].as_ref(),
        data["q"].as_ref(),
        r.as_ref(),
    )
    .descriptor(eye.as_ref())
    .solve()
    .unwrap();
    assert!(rel_err(&schur.x, exact) < 1e-8);
}

#[test]
fn lqry_gives_the_gain_whose_output_cost_is_x() {
    // Independent of lqry's carrying of the weights to the states: with u = −Kx the output is
    // y = (C − DK)x and the cost integrand xᵀMx, M = (C − DK)ᵀQ(C − DK) + KᵀRK − (C − DK)ᵀNK
    // − KᵀNᵀ(C − DK); the cost matrix P of the closed loop (a Lyapunov / Stein equation) must
    // be the Riccati solution X that lqry returns, for random plants with feedthrough and a
    // cross weight, in both domains.
    use lqcontrol::{dlyap, lqry, lyap, Domain};
    let mut rng = Rng::new(808);
    for trial in 0..12 {
        let (n, m, p) = (2 + trial % 4, 1 + trial % 2, 1 + trial % 3);
        let discrete = trial % 2 == 1;
        let a = rng.matrix(n, n);
        let a = if discrete {
            Mat::from_fn(n, n, |i, j| a[(i, j)] / (n as f64).sqrt())
        } else {
            a
        };
        let (b, c, d) = (rng.matrix(n, m), rng.matrix(p, n), rng.matrix(p, m));
        let domain = if discrete {
            Domain::Discrete { ts: 0.05 }
        } else {
            Domain::Continuous
        };
        let sys = StateSpace::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), domain).unwrap();
        let g = rng.matrix(p, p);
        let q = &g * g.transpose() + Mat::<f64>::identity(p, p);
        let r = Mat::<f64>::identity(m, m) * 2.0;
        let nw = rng.matrix(p, m) * 0.3;
        let cost = QuadraticCost::new(q.as_ref(), r.as_ref())
            .unwrap()
            .with_cross(nw.as_ref())
            .unwrap();
        let design = lqry(&sys, &cost).unwrap();
        let k = &design.k;
        let c_cl = &c - &d * k;
        let cross = c_cl.transpose() * &nw * k;
        let weight =
            c_cl.transpose() * &q * &c_cl + k.transpose() * &r * k - &cross - cross.transpose();
        let a_cl = &a - &b * k;
        let cost_matrix = if discrete {
            dlyap(a_cl.transpose(), weight.as_ref()).unwrap()
        } else {
            lyap(a_cl.transpose(), weight.as_ref()).unwrap()
        };
        let err = rel_err(&cost_matrix, &design.x);
        assert!(err < 1e-10, "trial {trial} (discrete {discrete}): {err:e}");
    }
}

#[test]
fn the_singular_joint_weight_of_an_output_cost_is_accepted() {
    // J = ∫ yᵀWy with y = Cx + Du, D square and invertible, carried to the states by hand:
    // Q = CᵀWC, N = CᵀWD, R = DᵀWD > 0. The joint weight [C D]ᵀW[C D] has rank p < n + m and
    // Q − NR⁻¹Nᵀ is zero up to rounding (eigenvalues ±10⁻¹⁶, which a tolerance relative to that
    // complement's own size refused). The design must be optimal for this cost: its X is the
    // closed loop's own cost matrix, the Lyapunov solution for (C − DK)ᵀW(C − DK).
    use lqcontrol::lyap;
    let mut rng = Rng::new(4242);
    let (n, m) = (4, 2);
    for trial in 0..4 {
        let (a, b, c) = (rng.matrix(n, n), rng.matrix(n, m), rng.matrix(m, n));
        let d = rng.matrix(m, m) + Mat::<f64>::identity(m, m) * 2.0;
        let g = rng.matrix(m, m);
        let w = &g * g.transpose() + Mat::<f64>::identity(m, m);
        let symmetric =
            |x: Mat<f64>| Mat::from_fn(x.nrows(), x.ncols(), |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
        let q = symmetric(c.transpose() * &w * &c);
        let nx = c.transpose() * &w * &d;
        let r = symmetric(d.transpose() * &w * &d);
        let cost = QuadraticCost::new(q.as_ref(), r.as_ref())
            .unwrap()
            .with_cross(nx.as_ref())
            .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
        let sys = StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        let design = lqr(&sys, &cost).unwrap();
        let c_cl = &c - &d * &design.k;
        let weight = symmetric(c_cl.transpose() * &w * &c_cl);
        let a_cl = &a - &b * &design.k;
        let cost_matrix = lyap(a_cl.transpose(), weight.as_ref()).unwrap();
        let err = rel_err(&cost_matrix, &design.x);
        assert!(err < 1e-10, "trial {trial}: {err:e}");
        // An indefinite joint weight is still refused: N 1 % larger than the cost allows.
        let too_large = &nx * 1.01;
        assert!(matches!(
            QuadraticCost::new(q.as_ref(), r.as_ref())
                .unwrap()
                .with_cross(too_large.as_ref()),
            Err(Error::NotPositiveSemidefinite { .. })
        ));
    }
}

#[test]
fn lqry_refuses_costs_that_do_not_fit_or_leave_u_unweighted() {
    use lqcontrol::lqry;
    let sys = StateSpace::continuous(
        mat(&[&[-1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0], &[2.0]]).as_ref(),
        mat(&[&[1.0], &[0.0]]).as_ref(),
    )
    .unwrap();
    // Two outputs: a 1×1 output weight does not fit.
    let one = QuadraticCost::new(mat(&[&[1.0]]).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    assert!(matches!(
        lqry(&sys, &one),
        Err(Error::Shape {
            argument: "cost.q",
            ..
        })
    ));
    // y₁ = x + u weighed by Q = diag(1, 0), N = [−1; 0], R = 1: R + DᵀQD + DᵀN + NᵀD = 0.
    let unweighted = QuadraticCost::new(
        mat(&[&[1.0, 0.0], &[0.0, 0.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .unwrap()
    .with_cross(mat(&[&[-1.0], &[0.0]]).as_ref())
    .unwrap();
    assert!(matches!(
        lqry(&sys, &unweighted),
        Err(Error::NotPositiveDefinite {
            argument: "R + DᵀQD + DᵀN + NᵀD",
            ..
        })
    ));
}

/// CAREs above the stack fast path's orders go through the CARE's doubling route
/// (`riccati::care_doubling`: SDA on the Cayley-transformed Hamiltonian, then Kleinman steps);
/// against 60-digit solutions (tests/data/medium_care.py) it must be as accurate as the Schur
/// route (reached here through a descriptor E = I), on a well-conditioned 12-state equation and
/// on a 9-state one with ‖X‖ ~ 2·10⁷, whose accuracy its condition limits for both routes.
#[test]
fn medium_cares_are_solved_to_the_accuracy_their_condition_allows() {
    let data = read_reference("medium_care.txt");
    for (case, bound) in [("w", 1e-14), ("h", 1e-8)] {
        let get = |name: &str| &data[&format!("{case}_{name}")];
        let (a, b, q, r, exact) = (get("a"), get("b"), get("q"), get("r"), get("x"));
        let n = a.nrows();
        let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
        let eye = Mat::<f64>::identity(n, n);
        let schur = Care::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .descriptor(eye.as_ref())
            .solve()
            .unwrap();
        let (error, schur_error) = (rel_err(&sol.x, exact), rel_err(&schur.x, exact));
        // Measured: w 3.9·10⁻¹⁶ (Schur route 6.6·10⁻¹⁶), h 2.1·10⁻¹² (3.8·10⁻¹¹); residuals
        // 9.3·10⁻¹⁶ / 2.4·10⁻¹³ (7.4·10⁻¹⁶ / 2.6·10⁻¹³).
        assert!(error <= bound, "{case}: X {error:e}");
        assert!(
            error <= 4.0 * schur_error.max(f64::EPSILON),
            "{case}: {error:e} vs {schur_error:e}"
        );
        assert!(sol.poles.iter().all(|p| p.re < 0.0));
        assert!((0.1..=10.0).contains(&(sol.rcond / schur.rcond)));
    }
}

/// Closed forms of the scalar equations 2ax − (b²/r)x² + q = 0 and
/// x = a²x − (abx)²/(r + b²x) + q, each root in the form without cancellation.
fn scalar_care(a: f64, b: f64, q: f64, r: f64) -> f64 {
    let g = b * b / r;
    let root = a.hypot(g.sqrt() * q.sqrt());
    if a >= 0.0 {
        (a + root) / g
    } else {
        q / (root - a)
    }
}

fn scalar_dare(a: f64, b: f64, q: f64, r: f64) -> f64 {
    let g = b * b / r;
    let c = a * a + g * q - 1.0;
    let discriminant = c.hypot(2.0 * g.sqrt() * q.sqrt());
    if c >= 0.0 {
        (c + discriminant) / (2.0 * g)
    } else {
        2.0 * q / (discriminant - c)
    }
}

#[test]
fn weights_hundreds_of_decades_from_the_dynamics_are_solved() {
    // Q tiny or R huge against the dynamics: X is then set by the unstable modes (x ≈ 2ar/b²)
    // or by Q (x ≈ q/2|a| for a stable mode), not by (q/g)^½. σ = (‖Q‖/‖G‖)^½ made Y = X/σ up
    // to 10¹⁵⁰ and U₁ singular: refused as "no stabilising solution" from Q ~ 10⁻²⁸ (random
    // plants) where scipy 1.17 and slycot solve it; now a second attempt scales by the
    // solution's estimated size. Ten decoupled modes, one input each (m = 10: beyond the fast
    // paths, the Schur and doubling routes), against the scalar closed forms.
    let poles = [1.0, -1.0, 2.5, -0.5, 0.1, -3.0, 4.0, -2.0, 0.7, -0.3];
    let n = poles.len();
    let diagonal =
        |f: &dyn Fn(usize) -> f64| Mat::from_fn(n, n, |i, j| if i == j { f(i) } else { 0.0 });
    let b_of = |i: usize| 1.0 + 0.1 * i as f64;
    for (q_scale, r_scale) in [
        (1e-300, 1.0),
        (1e-40, 1.0),
        (1.0, 1e40),
        (1.0, 1e280),
        (1e-30, 1e30),
    ] {
        let (b, q, r) = (
            diagonal(&b_of),
            diagonal(&|i| q_scale * (1.0 + i as f64)),
            diagonal(&|_| r_scale),
        );
        let a = diagonal(&|i| poles[i]);
        let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .unwrap_or_else(|e| panic!("care q ~ {q_scale:e}, r ~ {r_scale:e}: {e}"));
        let exact = diagonal(&|i| scalar_care(poles[i], b_of(i), q[(i, i)], r_scale));
        let err = rel_err(&sol.x, &exact);
        assert!(
            err < 1e-13,
            "care q ~ {q_scale:e}, r ~ {r_scale:e}: error {err:e}"
        );
        // Normwise, as any backward-stable solver's: where X spans hundreds of decades (an
        // unstable mode's 2ar/b² against a stable one's q/2|a|) the small entries are at the
        // level of the large ones' rounding.
        assert!(sol.poles.iter().all(|p| p.re < 0.0));
        // The discrete plant with the same weights, modes |a| = 2 … 0.1.
        let ad = diagonal(&|i| poles[i] * 0.8);
        let sol = dare(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
            .unwrap_or_else(|e| panic!("dare q ~ {q_scale:e}, r ~ {r_scale:e}: {e}"));
        let exact = diagonal(&|i| scalar_dare(ad[(i, i)], b_of(i), q[(i, i)], r_scale));
        let err = rel_err(&sol.x, &exact);
        assert!(
            err < 1e-13,
            "dare q ~ {q_scale:e}, r ~ {r_scale:e}: error {err:e}"
        );
        assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
    }
}

#[test]
fn random_plants_with_negligible_state_weights_are_solved() {
    // Random unstable plants (n = 2 … 30, m = n/3) with Q scaled down to 10⁻⁴⁰ … 10⁻³⁰⁰ or R
    // up to 10³⁰⁰/g: the weight-scaling sweep that found the refusals above. Solved to the
    // accepted residual, evaluated here in plain f64, with a stable closed loop; and Q and R
    // scaled together by 2^±1000 (X scales with them; their norms' quotient underflowed to 0
    // in σ before, making the Hamiltonian's Q/σ infinite).
    let mut rng = Rng::new(31);
    for n in [2usize, 6, 12, 30] {
        let m = (n / 3).max(1);
        let a = rng.matrix(n, n);
        let b = rng.matrix(n, m);
        let c = rng.matrix(n, n);
        let q0 = &c * c.transpose() + Mat::<f64>::identity(n, n);
        let r0 = Mat::<f64>::identity(m, m);
        let scaled = |x: &Mat<f64>, f: f64| x * faer::Scale(f);
        let reference_c = care(a.as_ref(), b.as_ref(), q0.as_ref(), r0.as_ref())
            .unwrap()
            .x;
        let ad = scaled(&a, 2.0 / (n as f64).sqrt());
        let reference_d = dare(ad.as_ref(), b.as_ref(), q0.as_ref(), r0.as_ref())
            .unwrap()
            .x;
        for (qf, rf) in [(1e-40, 1.0), (1e-300, 1.0), (1.0, 1e32), (1.0, 1e200)] {
            let (q, r) = (scaled(&q0, qf), scaled(&r0, rf));
            let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .unwrap_or_else(|e| panic!("care n = {n}, q ~ {qf:e}, r ~ {rf:e}: {e}"));
            // R = rf·I: G = BBᵀ/rf.
            let g = &b * b.transpose() * faer::Scale(1.0 / rf);
            let (t1, t2) = (a.transpose() * &sol.x + &sol.x * &a, &sol.x * &g * &sol.x);
            let res = (&t1 - &t2 + &q).norm_l2() / (t1.norm_l2() + t2.norm_l2() + q.norm_l2());
            assert!(
                res < 1e-12,
                "care n = {n}, q ~ {qf:e}, r ~ {rf:e}: residual {res:e}"
            );
            assert!(sol.poles.iter().all(|p| p.re < 0.0));
            let sol = dare(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .unwrap_or_else(|e| panic!("dare n = {n}, q ~ {qf:e}, r ~ {rf:e}: {e}"));
            assert!(
                sol.residual < 1e-12,
                "dare n = {n}: residual {:e}",
                sol.residual
            );
            assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
        }
        for f in [2f64.powi(-1000), 2f64.powi(1000)] {
            let (q, r) = (scaled(&q0, f), scaled(&r0, f));
            let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .unwrap_or_else(|e| panic!("care n = {n}, Q, R × {f:e}: {e}"));
            let err = rel_err(&sol.x, &scaled(&reference_c, f));
            assert!(err < 1e-10, "care n = {n}, Q, R × {f:e}: {err:e}");
            let sol = dare(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
                .unwrap_or_else(|e| panic!("dare n = {n}, Q, R × {f:e}: {e}"));
            let err = rel_err(&sol.x, &scaled(&reference_d, f));
            assert!(err < 1e-10, "dare n = {n}, Q, R × {f:e}: {err:e}");
        }
    }
}
