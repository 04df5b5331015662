//! DAREX: the benchmark collection for discrete-time algebraic Riccati equations
//! (J. Abels & P. Benner, SLICOT Working Note 1999-16), default parameters of the SLICOT
//! generator `BB02AD`: all of its examples (groups 1, 2 and 4). 1.5–1.8, 1.10, 1.11 and 1.13
//! read the collection's data files (tests/data/slicot). Several have singular R or singular A, a cross term S, or a closed-form X.

mod common;
use common::{diag, eye, mat, rel_err};
use faer::Mat;
use lqcontrol::{Dare, Error};

struct Example {
    name: &'static str,
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
    s: Option<Mat<f64>>,
    exact: Option<Mat<f64>>,
}

fn examples() -> Vec<Example> {
    let mut v = Vec::new();
    // 1.5–1.8 from the collection's data files (tests/data/slicot, BSD-3-Clause); the weights
    // are those BB02AD sets in code.
    let sym = |n: usize, entries: &[((usize, usize), f64)]| {
        let mut w = Mat::<f64>::zeros(n, n);
        for &((i, j), x) in entries {
            w[(i, j)] = x;
            w[(j, i)] = x;
        }
        w
    };
    let files: [(&str, &str, usize, usize, Mat<f64>); 4] = [
        (
            "1.5",
            "BB02105.dat",
            4,
            2,
            sym(
                4,
                &[
                    ((0, 0), 1.87),
                    ((3, 0), -0.244),
                    ((1, 1), 0.744),
                    ((2, 1), 0.205),
                    ((2, 2), 0.589),
                    ((3, 3), 1.048),
                ],
            ),
        ),
        (
            "1.6",
            "BB02106.dat",
            4,
            2,
            Mat::from_fn(4, 4, |i, j| if i == j { 0.01 } else { 0.0 }),
        ),
        ("1.7", "BB02107.dat", 4, 4, {
            // C: ones on and above the diagonal, C₁₃ = 2, C₁₄ = 4, C₂₄ = 2; W tridiagonal.
            let mut c = Mat::from_fn(4, 4, |i, j| if j >= i { 1.0 } else { 0.0 });
            c[(0, 2)] = 2.0;
            c[(0, 3)] = 4.0;
            c[(1, 3)] = 2.0;
            let w = sym(
                4,
                &[
                    ((0, 0), 2.0),
                    ((1, 0), -1.0),
                    ((1, 1), 2.0),
                    ((2, 1), -1.0),
                    ((2, 2), 2.0),
                ],
            );
            c.transpose() * &w * &c
        }),
        ("1.8", "BB02108.dat", 5, 2, eye(5)),
    ];
    for (name, file, n, m, q) in files {
        let mut mats = common::slicot_matrices(file, &[(n, n), (n, m)]);
        let b = mats.pop().unwrap();
        let a = mats.pop().unwrap();
        v.push(Example {
            name,
            a,
            b,
            q,
            r: eye(m),
            s: None,
            exact: None,
        });
    }
    // 1.10 Patnaik et al. 1980: tubular ammonia reactor (n = 9, m = 3); BB02AD sets C₁₁ = C₂₅ = 1,
    // W = diag(50, 50), R = I (IDENT = '0001').
    let mut mats = common::slicot_matrices("BB02110.dat", &[(9, 9), (9, 3)]);
    let b = mats.pop().unwrap();
    let a = mats.pop().unwrap();
    let mut c = Mat::zeros(2, 9);
    c[(0, 0)] = 1.0;
    c[(1, 4)] = 1.0;
    v.push(Example {
        name: "1.10",
        a,
        b,
        q: c.transpose() * diag(&[50.0, 50.0]) * &c,
        r: eye(3),
        s: None,
        exact: None,
    });
    // 1.11 Sima 1996, Sec. 1.2.2: paper machine model with error integrators (n = 11, m = 2);
    // BB02AD sets A₁₀,₁₀ = A₁₁,₁₁ = 1 (as in the file), the 4×11 C below,
    // W = diag(0.5, 5, 0.5, 5) and R = diag(400, 700).
    let mut mats = common::slicot_matrices("BB02111.dat", &[(11, 11), (11, 2)]);
    let b = mats.pop().unwrap();
    let mut a = mats.pop().unwrap();
    a[(9, 9)] = 1.0;
    a[(10, 10)] = 1.0;
    let mut c = Mat::zeros(4, 11);
    c[(0, 5)] = 15.0;
    c[(1, 6)] = 7.0;
    c[(1, 7)] = -5.357;
    c[(1, 8)] = -3.943;
    c[(2, 9)] = 1.0;
    c[(3, 10)] = 1.0;
    v.push(Example {
        name: "1.11",
        a,
        b,
        q: c.transpose() * diag(&[0.5, 5.0, 0.5, 5.0]) * &c,
        r: diag(&[400.0, 700.0]),
        s: None,
        exact: None,
    });
    v.push(darex_1_13());
    // 1.1 Van Dooren 1981, Ex. II: singular R (R = 0).
    let c = mat(&[&[0.0, 1.0]]);
    v.push(Example {
        name: "1.1",
        a: mat(&[&[2.0, -1.0], &[1.0, 0.0]]),
        b: mat(&[&[1.0], &[0.0]]),
        q: c.transpose() * &c,
        r: mat(&[&[0.0]]),
        s: None,
        exact: Some(eye(2)),
    });
    // 1.2 Ionescu/Weiss 1992: singular R, nonzero S, indefinite Q.
    v.push(Example {
        name: "1.2",
        a: mat(&[&[0.0, 1.0], &[0.0, -1.0]]),
        b: mat(&[&[1.0, 0.0], &[2.0, 1.0]]),
        q: mat(&[&[-4.0 / 11.0, -4.0 / 11.0], &[-4.0 / 11.0, 7.0 / 11.0]]),
        r: mat(&[&[9.0, 3.0], &[3.0, 1.0]]),
        s: Some(mat(&[&[3.0, 1.0], &[-1.0, 7.0]])),
        exact: None,
    });
    // 1.3 Jonckheere 1981: (A, B) controllable, no solution X ≤ 0; singular A.
    v.push(Example {
        name: "1.3",
        a: mat(&[&[0.0, 1.0], &[0.0, 0.0]]),
        b: mat(&[&[0.0], &[1.0]]),
        q: mat(&[&[1.0, 2.0], &[2.0, 4.0]]),
        r: eye(1),
        s: None,
        exact: Some(mat(&[&[1.0, 2.0], &[2.0, 2.0 + 5f64.sqrt()]])),
    });
    // 1.4 Sun 1998: R singular, Q indefinite, A singular. BB02AD lists X = diag(1e5, 1e3, 0),
    // but its own data give X₃₃ = −9.9: with X = diag(1e5, 1e3, x) the (3,3) entry of the
    // residual is AᵀXA₃₃ − x + Q₃₃ = 0.1 − x − 10 (the quadratic term has no (3,3) part), so
    // x = −9.9 — the value scipy 1.17's solve_discrete_are also returns.
    v.push(Example {
        name: "1.4",
        a: mat(&[&[0.0, 0.1, 0.0], &[0.0, 0.0, 0.01], &[0.0, 0.0, 0.0]]),
        b: mat(&[&[1.0, 0.0], &[0.0, 0.0], &[0.0, 1.0]]),
        q: diag(&[1e5, 1e3, -10.0]),
        r: mat(&[&[0.0, 0.0], &[0.0, 1.0]]),
        s: None,
        exact: Some(diag(&[1e5, 1e3, -9.9])),
    });
    // 1.9 Davison/Wang 1974: nonzero S.
    let mut a = Mat::zeros(6, 6);
    for (i, j) in [(0, 1), (1, 2), (3, 4), (4, 5)] {
        a[(i, j)] = 1.0;
    }
    let mut b = Mat::zeros(6, 2);
    b[(2, 0)] = 1.0;
    b[(5, 1)] = 1.0;
    let c = mat(&[
        &[1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 1.0, -1.0, 0.0],
    ]);
    let mut s = Mat::zeros(6, 2);
    s[(0, 0)] = 1.0;
    s[(1, 0)] = 1.0;
    s[(3, 0)] = 1.0;
    s[(4, 0)] = -1.0;
    v.push(Example {
        name: "1.9",
        a,
        b,
        q: c.transpose() * &c,
        r: diag(&[3.0, 1.0]),
        s: Some(s),
        exact: None,
    });
    // 1.12 Sima 1996, Ex. 2.6: paper machine model with disturbances (n = 13).
    let mut a = Mat::zeros(13, 13);
    for i in 0..10 {
        a[(i, i + 1)] = 1.0;
    }
    a[(5, 6)] = 0.0;
    a[(7, 8)] = 0.0;
    a[(11, 11)] = 1.0;
    a[(12, 12)] = 1.0;
    a[(11, 0)] = -3.318;
    a[(12, 0)] = -1.5484;
    a[(5, 5)] = 0.7788;
    a[(7, 6)] = -0.4724;
    a[(12, 6)] = 0.3981;
    a[(7, 7)] = 1.3746;
    a[(12, 7)] = 0.5113;
    a[(12, 8)] = 5.7865;
    a[(10, 10)] = 0.8071;
    let mut b = Mat::zeros(13, 2);
    b[(5, 0)] = 1.0;
    b[(7, 1)] = 1.0;
    let mut c = Mat::zeros(4, 13);
    c[(0, 0)] = 3.318;
    c[(1, 0)] = 1.5484;
    c[(1, 6)] = -0.3981;
    c[(1, 7)] = -0.5113;
    c[(1, 8)] = -5.7865;
    c[(2, 11)] = 1.0;
    c[(3, 12)] = 1.0;
    let w = diag(&[0.5, 5.0, 0.5, 5.0]);
    v.push(Example {
        name: "1.12",
        q: c.transpose() * &w * &c,
        a,
        b,
        r: diag(&[400.0, 700.0]),
        s: None,
        exact: None,
    });
    // 2.1 Laub 1979, Ex. 2 with r = 1e6: uncontrollable-unobservable data.
    let eps: f64 = 1e6;
    let w = mat(&[&[9.0, 6.0], &[6.0, 4.0]]);
    let t = (1.0 + (1.0 + 4.0 * eps).sqrt()) / 2.0;
    v.push(Example {
        name: "2.1",
        a: mat(&[&[4.0, 3.0], &[-4.5, -3.5]]),
        b: mat(&[&[1.0], &[-1.0]]),
        exact: Some(Mat::from_fn(2, 2, |i, j| t * w[(i, j)])),
        q: w,
        r: mat(&[&[eps]]),
        s: None,
    });
    // 2.2 Laub 1979, Ex. 3, ε = 1e6: increasingly ill-conditioned R.
    v.push(Example {
        name: "2.2",
        a: diag(&[0.9512, 0.9048]),
        b: mat(&[&[4.877, 4.877], &[-1.1895, 3.569]]),
        q: diag(&[0.005, 0.02]),
        r: diag(&[1.0 / (3.0 * eps), 3.0 * eps]),
        s: None,
        exact: None,
    });
    // 2.3 ε = 1e6: increasingly badly scaled system.
    v.push(Example {
        name: "2.3",
        a: mat(&[&[0.0, eps], &[0.0, 0.0]]),
        b: mat(&[&[0.0], &[1.0]]),
        q: eye(2),
        r: eye(1),
        s: None,
        exact: Some(diag(&[1.0, 1.0 + eps * eps])),
    });
    // 2.4 Petkov et al. 1989, ε = 1e6: increasingly bad scaling.
    let vv = Mat::from_fn(3, 3, |i, j| if i == j { 1.0 } else { 0.0 } - 2.0 / 3.0);
    v.push(Example {
        name: "2.4",
        a: &vv * diag(&[0.0, 1.0, 3.0]) * &vv,
        b: eye(3),
        q: &vv * diag(&[eps, eps, eps]) * &vv,
        r: diag(&[eps, eps, eps]),
        s: None,
        exact: Some(
            &vv * diag(&[
                eps,
                eps * (1.0 + 5f64.sqrt()) / 2.0,
                eps * (9.0 + 85f64.sqrt()) / 2.0,
            ]) * &vv,
        ),
    });
    // 2.5 Pappas et al. 1980 (ε = 1e8, r = 0.25): process control of a paper machine.
    let (e5, r5): (f64, f64) = (1e8, 0.25);
    let tmp = 1.0 / e5;
    let (beta, alpha) = (tmp, 1.0 - tmp);
    let mut a = Mat::zeros(4, 4);
    a[(0, 0)] = alpha;
    for i in 1..4 {
        a[(i, i - 1)] = 1.0;
    }
    let mut b = Mat::zeros(4, 1);
    b[(0, 0)] = beta;
    let c = mat(&[&[0.0, 0.0, 0.0, 1.0]]);
    let b2 = beta * beta;
    let t5 = r5 * (alpha + 1.0) * (alpha - 1.0) + b2;
    let mut x = eye(4);
    x[(0, 0)] = (t5 + (t5 * t5 + 4.0 * b2 * r5).sqrt()) / 2.0 / b2;
    v.push(Example {
        name: "2.5",
        a,
        b,
        q: c.transpose() * &c,
        r: mat(&[&[r5]]),
        s: None,
        exact: Some(x),
    });
    // 4.1 (n = 100, r = 1): X = diag(1, …, n).
    let n = 100;
    v.push(Example {
        name: "4.1",
        a: Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 }),
        b: Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 }),
        q: eye(n),
        r: eye(1),
        s: None,
        exact: Some(Mat::from_fn(n, n, |i, j| {
            if i == j {
                (i + 1) as f64
            } else {
                0.0
            }
        })),
    });
    v
}

/// DAREX 1.13 (Katayama et al. 1985: power plant, n = 26, m = 6) as BB02AD assembles it from
/// BB02113.dat: the plant's A₀ (20×20), B₀ (20×6) and C₀ (6×20), augmented with six output
/// integrators, A = [[A₀, 0], [−C₀, I]], B = [B₀; 0]; C = [[C₀, 0], [0, I]] with
/// W = diag(0, …, 0, w) (w: six numbers from the file), so Q = diag(0, w); R = diag(r) (six
/// numbers from the file).
fn darex_1_13() -> Example {
    let mut mats =
        common::slicot_matrices("BB02113.dat", &[(20, 20), (20, 6), (6, 20), (6, 1), (6, 1)]);
    let r = mats.pop().unwrap();
    let w = mats.pop().unwrap();
    let c0 = mats.pop().unwrap();
    let b0 = mats.pop().unwrap();
    let a0 = mats.pop().unwrap();
    let n = 26;
    let a = Mat::from_fn(n, n, |i, j| match (i < 20, j < 20) {
        (true, true) => a0[(i, j)],
        (false, true) => -c0[(i - 20, j)],
        (false, false) if i == j => 1.0,
        _ => 0.0,
    });
    let b = Mat::from_fn(n, 6, |i, j| if i < 20 { b0[(i, j)] } else { 0.0 });
    let q = Mat::from_fn(n, n, |i, j| {
        if i == j && i >= 20 {
            w[(i - 20, 0)]
        } else {
            0.0
        }
    });
    Example {
        name: "1.13",
        a,
        b,
        q,
        r: Mat::from_fn(6, 6, |i, j| if i == j { r[(i, 0)] } else { 0.0 }),
        s: None,
        exact: None,
    }
}

#[test]
fn every_solvable_darex_example_is_solved_to_working_accuracy() {
    for ex in examples() {
        let mut problem = Dare::new(ex.a.as_ref(), ex.b.as_ref(), ex.q.as_ref(), ex.r.as_ref());
        if let Some(s) = &ex.s {
            problem = problem.cross(s.as_ref());
        }
        let sol = problem
            .solve()
            .unwrap_or_else(|e| panic!("DAREX {}: {e}", ex.name));
        assert!(
            sol.residual <= 1e-13,
            "DAREX {}: residual {:e}",
            ex.name,
            sol.residual
        );
        assert!(
            sol.poles.iter().all(|p| p.norm() < 1.0),
            "DAREX {}: unstable closed loop",
            ex.name
        );
        if let Some(exact) = &ex.exact {
            let err = rel_err(&sol.x, exact);
            // 2.5 (ε = 1e8) is ill conditioned by construction: X₁₁ ≈ 1e8 is determined by
            // β² = 1e-16 terms, so ~8 digits are all any solver can get (κ ≈ 1e8).
            // 2.1 has an eigenvalue of A exactly on the unit circle (λ = 1) in an uncontrollable
            // and unobservable mode; scipy 1.17 reaches a forward error of 3.2e-10 there.
            let bound = match ex.name {
                "2.5" => 1e-7,
                "2.1" => 1e-11,
                _ => 1e-12,
            };
            assert!(
                err <= bound,
                "DAREX {}: forward error {err:e} > {bound:e}",
                ex.name
            );
        }
    }
}

#[test]
fn unit_circle_eigenvalue_is_refused() {
    // x⁺ = x (integrator), B = 0: not stabilisable, symplectic eigenvalue 1 on the circle.
    let err = Dare::new(
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .solve()
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::EigenvalueOnBoundary { .. }
                | Error::NoStabilizingSolution { .. }
                | Error::Singular { .. }
        ),
        "{err}"
    );
}

#[test]
fn unstabilisable_unstable_mode_is_refused() {
    // x⁺ = 2x, no input authority on it.
    let a = mat(&[&[2.0, 0.0], &[0.0, 0.5]]);
    let b = mat(&[&[0.0], &[1.0]]);
    let err = Dare::new(a.as_ref(), b.as_ref(), eye(2).as_ref(), eye(1).as_ref())
        .solve()
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::NoStabilizingSolution { .. } | Error::EigenvalueOnBoundary { .. }
        ),
        "{err}"
    );
}

/// x₁⁺ = εx₂, x₂⁺ = εx₃, …, xₙ⁺ = u with Q = I, R = 1 (DAREX 2.3 for n = 2): u = 0 is optimal
/// and X = diag(1, 1 + ε², 1 + ε² + ε⁴, …) in closed form, spanning ε^(2n−2).
fn shift_chain(n: usize, eps: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { eps } else { 0.0 });
    let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
    let mut x = vec![1.0f64; n];
    for i in 1..n {
        x[i] = 1.0 + eps * eps * x[i - 1];
    }
    (a, b, diag(&x))
}

fn assert_chain_solved(n: usize, eps: f64) {
    let (a, b, exact) = shift_chain(n, eps);
    let sol = Dare::new(a.as_ref(), b.as_ref(), eye(n).as_ref(), eye(1).as_ref())
        .solve()
        .unwrap_or_else(|e| panic!("n = {n}, ε = {eps:e}: {e}"));
    let err = rel_err(&sol.x, &exact);
    assert!(err <= 1e-14, "n = {n}, ε = {eps:e}: forward error {err:e}");
    assert!(
        sol.residual <= 1e-14,
        "n = {n}, ε = {eps:e}: residual {:e}",
        sol.residual
    );
    assert!(
        sol.poles.iter().all(|p| p.norm() < 1.0),
        "n = {n}, ε = {eps:e}"
    );
}

#[test]
fn darex_2_3_is_solved_across_its_parameter_range() {
    // The collection's default is ε = 10⁶; from 10⁸ the basis of the stable subspace has rows
    // 1/ε apart, and before the extended pencil's state rescaling the solver refused ε = 10¹¹
    // and ε ≥ 10¹³ ("U11 singular"). scipy 1.17 on the same data: forward errors up to
    // 7·10⁻¹² at 10¹¹ and 4·10⁻⁹ at 10¹⁶ (tests/data/shift_chain_scipy.{py,txt}). The
    // non-powers of ten keep lucky roundings out.
    for k in -6..=17 {
        for f in [1.0, 3.7] {
            assert_chain_solved(2, f * 10f64.powi(k));
        }
    }
}

#[test]
fn shift_chains_whose_solution_spans_thirty_decades_are_solved() {
    // X spans ε⁴ (n = 3) and ε⁶ (n = 4). scipy 1.17 refuses n = 3 at ε = 10⁶ and from 10⁷,
    // n = 4 from ε = 10⁴ ("Failed to find a finite solution"), with forward errors up to
    // 3·10⁻³ and 1.5·10⁻² before (tests/data/shift_chain_scipy.{py,txt}).
    for eps in [10.0, 3.7e2, 1e4, 3.7e4, 1e6, 3.7e6, 1e8, 3.7e8] {
        assert_chain_solved(3, eps);
    }
    for eps in [10.0, 3.7e1, 1e3, 3.7e3, 1e5, 3.7e5, 1e6] {
        assert_chain_solved(4, eps);
    }
}

#[test]
fn cheap_control_dares_are_solved_down_to_a_zero_weight() {
    // x₁⁺ = x₂, x₂⁺ = −2x₁ − 3x₂ + u, Q = I: with R = 0 the control can zero x₂ in one step,
    // so X = diag(1, 2) exactly, and X = diag(1, 2) + O(R) (scipy 1.17: X₁₂ = 6R, X₂₂ = 2 + 13R
    // at R = 10⁻⁸). A weight R = 10⁻¹⁰⁰ gave a Cayley factor M + L singular to working
    // precision (G = BR⁻¹Bᵀ = 10¹⁰⁰) and the extended pencil, scaled with σ ~ √R, read the
    // stable eigenvalues as infinite; B = 10¹⁰⁰·b with R = 1 is the same equation in other
    // input units. Where BᵀXB overflows (B = 10²⁰⁰) the equation is refused, not solved.
    let a = mat(&[&[0.0, 1.0], &[-2.0, -3.0]]);
    let b = mat(&[&[0.0], &[1.0]]);
    let limit = diag(&[1.0, 2.0]);
    let solve = |b: &Mat<f64>, r: f64| {
        Dare::new(
            a.as_ref(),
            b.as_ref(),
            eye(2).as_ref(),
            mat(&[&[r]]).as_ref(),
        )
        .solve()
    };
    let weights = [1e-20, 1e-30, 1e-50, 1e-100, 1e-150, 1e-300, 0.0];
    let input_scales = [1e50, 1e100, 1e150];
    let cases = weights
        .iter()
        .map(|&r| (1.0, r))
        .chain(input_scales.iter().map(|&s| (s, 1.0)));
    for (scale, r) in cases {
        let sol = solve(&(&b * faer::Scale(scale)), r)
            .unwrap_or_else(|e| panic!("B = {scale:e}·b, R = {r:e}: {e}"));
        let err = rel_err(&sol.x, &limit);
        assert!(
            err <= 1e-14,
            "B = {scale:e}·b, R = {r:e}: forward error {err:e}"
        );
        assert!(sol.residual <= 1e-15, "residual {:e}", sol.residual);
        assert!(sol.poles.iter().all(|p| p.norm() < 1.0));
    }
    assert!(solve(&(&b * faer::Scale(1e200)), 1.0).is_err());
}
