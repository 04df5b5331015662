//! CAREX: the benchmark collection for continuous-time algebraic Riccati equations
//! (J. Abels & P. Benner, SLICOT Working Note 1999-14; Benner, Laub & Mehrmann, TU Chemnitz
//! SPC 95_22, 1995), with the default parameters of the SLICOT generator `BB01AD`. The examples
//! 1.3–1.5 read the collection's data files (tests/data/slicot); 1.6, 2.9, 4.2 and 4.4 are not
//! included yet.
//!
//! Every solvable example must give a stable closed loop and a small relative residual; where the
//! collection gives the exact X, the forward error is checked against a bound that scales with
//! the problem's conditioning (κ estimated as ‖X‖/(rcond·‖X‖) is not available, so the bounds
//! are stated per example with the reason).

mod common;
use common::{eye, mat, rel_err};
use faer::Mat;
use lqcontrol::{care, Error};

struct Example {
    name: &'static str,
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
    exact: Option<Mat<f64>>,
}

/// Q = Cᵀ W C.
fn ctwc(c: &Mat<f64>, w: &Mat<f64>) -> Mat<f64> {
    c.transpose() * w * c
}

fn examples() -> Vec<Example> {
    let mut v = Vec::new();
    // 1.3–1.5 from the collection's data files (tests/data/slicot, BSD-3-Clause).
    for (name, file, n, m, with_q) in [
        ("1.3", "BB01103.dat", 4, 2, true),
        ("1.4", "BB01104.dat", 8, 2, true),
        ("1.5", "BB01105.dat", 9, 3, false),
    ] {
        let mut shapes = vec![(n, n), (n, m)];
        if with_q {
            shapes.push((n, n));
        }
        let mut mats = common::slicot_matrices(file, &shapes);
        let q = if with_q { mats.pop().unwrap() } else { eye(n) };
        let b = mats.pop().unwrap();
        let a = mats.pop().unwrap();
        v.push(Example {
            name,
            a,
            b,
            q,
            r: eye(m),
            exact: None,
        });
    }
    // 1.1 Laub 1979, Ex. 1.
    v.push(Example {
        name: "1.1",
        a: mat(&[&[0.0, 1.0], &[0.0, 0.0]]),
        b: mat(&[&[0.0], &[1.0]]),
        q: mat(&[&[1.0, 0.0], &[0.0, 2.0]]),
        r: eye(1),
        exact: Some(mat(&[&[2.0, 1.0], &[1.0, 2.0]])),
    });
    // 1.2 Laub 1979, Ex. 2: uncontrollable-unobservable data.
    let t = 1.0 + 2f64.sqrt();
    v.push(Example {
        name: "1.2",
        a: mat(&[&[4.0, 3.0], &[-4.5, -3.5]]),
        b: mat(&[&[1.0], &[-1.0]]),
        q: mat(&[&[9.0, 6.0], &[6.0, 4.0]]),
        r: eye(1),
        exact: Some(mat(&[&[9.0 * t, 6.0 * t], &[6.0 * t, 4.0 * t]])),
    });
    // 2.1 Arnold/Laub 1984, Ex. 1, ε = 1e-6: (A, B) unstabilisable as ε → 0.
    let e: f64 = 1e-6;
    let temp = 1f64.hypot(e);
    let x12 = 1.0 / (2.0 + temp);
    v.push(Example {
        name: "2.1",
        a: mat(&[&[1.0, 0.0], &[0.0, -2.0]]),
        b: mat(&[&[e], &[0.0]]),
        q: mat(&[&[1.0, 1.0], &[1.0, 1.0]]),
        r: eye(1),
        exact: Some(mat(&[
            &[(1.0 + temp) / e / e, x12],
            &[x12, (1.0 - e * x12) * (1.0 + e * x12) / 4.0],
        ])),
    });
    // 2.2 Arnold/Laub 1984, Ex. 3, ε = 1e-8: R nearly singular.
    let e: f64 = 1e-8;
    v.push(Example {
        name: "2.2",
        a: mat(&[&[-0.1, 0.0], &[0.0, -0.02]]),
        b: mat(&[&[0.1, 0.0], &[0.001, 0.01]]),
        q: ctwc(&mat(&[&[10.0, 100.0]]), &eye(1)),
        r: mat(&[&[1.0 + e, 1.0], &[1.0, 1.0]]),
        exact: None,
    });
    // 2.3 Kenney/Laub/Wette 1989, Ex. 2, ε = 1e6: ill-conditioned as ε → ∞.
    let e: f64 = 1e6;
    let temp = (1.0 + 2.0 * e).sqrt();
    v.push(Example {
        name: "2.3",
        a: mat(&[&[0.0, e], &[0.0, 0.0]]),
        b: mat(&[&[0.0], &[1.0]]),
        q: eye(2),
        r: eye(1),
        exact: Some(mat(&[&[temp / e, 1.0], &[1.0, temp]])),
    });
    // 2.4 Bai/Qian 1994, ε = 1e-7: ill-conditioned Hamiltonian.
    let e: f64 = 1e-7;
    let temp = e + 1.0;
    let x11 = (2.0 * temp + 2f64.sqrt() * ((temp * temp + 1.0).sqrt() + e)) / 2.0;
    let x12 = x11 / (x11 - temp);
    v.push(Example {
        name: "2.4",
        a: mat(&[&[temp, 1.0], &[1.0, temp]]),
        b: eye(2),
        q: mat(&[&[e * e, 0.0], &[0.0, e * e]]),
        r: eye(2),
        exact: Some(mat(&[&[x11, x12], &[x12, x11]])),
    });
    // 2.6 Petkov et al. 1987, ε = 1e6: increasingly badly scaled Hamiltonian.
    let e: f64 = 1e6;
    let vv = Mat::from_fn(3, 3, |i, j| if i == j { 1.0 } else { 0.0 } - 2.0 / 3.0);
    let d = |x: [f64; 3]| Mat::from_fn(3, 3, |i, j| if i == j { x[i] } else { 0.0 });
    let e2 = e * e;
    let xd = [
        e2 + (e2 * e2 + 1.0).sqrt(),
        2.0 * e2 + (4.0 * e2 * e2 + e).sqrt(),
        3.0 * e2 + e * (9.0 * e2 + 1.0).sqrt(),
    ];
    v.push(Example {
        name: "2.6",
        a: &vv * d([e, 2.0 * e, 3.0 * e]) * &vv,
        b: eye(3),
        q: &vv * d([1.0 / e, 1.0, e]) * &vv,
        r: d([e, e, e]),
        exact: Some(&vv * d(xd) * &vv),
    });
    // 2.7 Chow/Kokotovic 1976, ε = 1e-6: magnetic tape control system (stiff).
    let e: f64 = 1e-6;
    v.push(Example {
        name: "2.7",
        a: mat(&[
            &[0.0, 0.4, 0.0, 0.0],
            &[0.0, 0.0, 0.345, 0.0],
            &[0.0, -0.524 / e, -0.465 / e, 0.262 / e],
            &[0.0, 0.0, 0.0, -1.0 / e],
        ]),
        b: mat(&[&[0.0], &[0.0], &[0.0], &[1.0 / e]]),
        q: ctwc(
            &mat(&[&[1.0, 0.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0]]),
            &eye(2),
        ),
        r: eye(1),
        exact: None,
    });
    // 2.8 Arnold/Laub 1984, Ex. 2, ε = 1e-6: poor separation of the closed-loop spectrum.
    let e: f64 = 1e-6;
    v.push(Example {
        name: "2.8",
        a: mat(&[
            &[-e, 1.0, 0.0, 0.0],
            &[-1.0, -e, 0.0, 0.0],
            &[0.0, 0.0, e, 1.0],
            &[0.0, 0.0, -1.0, e],
        ]),
        b: mat(&[&[1.0], &[1.0], &[1.0], &[1.0]]),
        q: ctwc(&mat(&[&[1.0, 1.0, 1.0, 1.0]]), &eye(1)),
        r: eye(1),
        exact: None,
    });
    // 3.1 Laub 1979, Ex. 4: string of l = 20 high-speed vehicles (n = 39).
    let l = 20;
    let n = 2 * l - 1;
    let mut a = Mat::zeros(n, n);
    let mut b = Mat::zeros(n, l);
    let mut c = Mat::zeros(l - 1, n);
    for i in 1..=n {
        if i % 2 == 1 {
            a[(i - 1, i - 1)] = -1.0;
            b[(i - 1, i.div_ceil(2) - 1)] = 1.0;
        } else {
            a[(i - 1, i - 2)] = 1.0;
            a[(i - 1, i)] = -1.0;
            c[(i / 2 - 1, i - 1)] = 1.0;
        }
    }
    let w = Mat::from_fn(l - 1, l - 1, |i, j| if i == j { 10.0 } else { 0.0 });
    v.push(Example {
        name: "3.1",
        q: ctwc(&c, &w),
        a,
        b,
        r: eye(l),
        exact: None,
    });
    // 3.2 Laub 1979, Ex. 5: circulant matrices (n = 64), exact circulant X.
    let n = 64;
    let a = Mat::from_fn(n, n, |i, j| {
        let d = (i + n - j) % n;
        if i == j {
            -2.0
        } else if d == 1 || d == n - 1 {
            1.0
        } else {
            0.0
        }
    });
    let theta = 2.0 * std::f64::consts::PI / n as f64;
    let lam: Vec<f64> = (0..n)
        .map(|i| {
            let c = (theta * i as f64).cos();
            -2.0 + 2.0 * c + (5.0 + 4.0 * c * (c - 2.0)).sqrt()
        })
        .collect();
    let first: Vec<f64> = (0..n)
        .map(|j| {
            (0..n)
                .map(|i| lam[i] * (theta * i as f64 * j as f64).cos())
                .sum::<f64>()
                / n as f64
        })
        .collect();
    let x = Mat::from_fn(n, n, |i, j| first[(i + n - j) % n]);
    v.push(Example {
        name: "3.2",
        a,
        b: eye(n),
        q: eye(n),
        r: eye(n),
        exact: Some(x),
    });
    // 4.1 Laub 1979, Ex. 6 (n = 21, q = r = 1): ill-conditioned Riccati equation.
    let n = 21;
    let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
    v.push(Example {
        name: "4.1",
        q: ctwc(&c, &eye(1)),
        a,
        b,
        r: eye(1),
        exact: None,
    });
    // 4.3 Hench et al. 1995: l = 30 coupled springs, dashpots and masses (n = 60), μ = δ = 4, κ = 1.
    let l = 30;
    let n = 2 * l;
    let (mu, delta, kappa) = (4.0, 4.0, 1.0);
    let mut a = Mat::zeros(n, n);
    for i in 0..l {
        a[(i, l + i)] = 1.0;
        a[(l + i, l + i)] = -delta / mu;
    }
    let t = kappa / mu;
    a[(l, 0)] = -t;
    a[(l, 1)] = t;
    a[(n - 1, l - 2)] = t;
    a[(n - 1, l - 1)] = -t;
    for i in 2..l {
        a[(l + i - 1, i - 1)] = -2.0 * t;
        a[(l + i - 1, i)] = t;
        a[(l + i - 1, i - 2)] = t;
    }
    let mut b = Mat::zeros(n, 2);
    b[(l, 0)] = 1.0 / mu;
    b[(n - 1, 1)] = -1.0 / mu;
    v.push(Example {
        name: "4.3",
        a,
        b,
        q: eye(n),
        r: eye(2),
        exact: None,
    });
    v
}

#[test]
fn every_solvable_carex_example_is_solved_to_working_accuracy() {
    for ex in examples() {
        let sol = care(ex.a.as_ref(), ex.b.as_ref(), ex.q.as_ref(), ex.r.as_ref())
            .unwrap_or_else(|e| panic!("CAREX {}: {e}", ex.name));
        // 2.2 has R with condition 4·10⁸ (ε = 1e-8), so G = BR⁻¹Bᵀ — and the residual itself —
        // carry errors of ε_mach·κ(R). Evaluated in exact rational arithmetic
        // (tests/data/carex_2_2_exact_residual.py), scipy 1.17's solve_continuous_are (LAPACK
        // QZ on the extended pencil) reaches 2.9e-10 and this crate 4.3e-10 (its own estimate:
        // 3.8e-10; 6.0e-10 before the Sylvester kernels and the Newton refinement changed their
        // rounding); the extended pencil that would avoid R⁻¹ is not implemented yet.
        let residual_bound = if ex.name == "2.2" { 2e-9 } else { 1e-13 };
        assert!(
            sol.residual <= residual_bound,
            "CAREX {}: residual {:e}",
            ex.name,
            sol.residual
        );
        assert!(
            sol.poles.iter().all(|p| p.re < 0.0),
            "CAREX {}: unstable closed loop",
            ex.name
        );
        let asym = (&sol.x - sol.x.transpose()).norm_max();
        assert_eq!(asym, 0.0, "CAREX {}: X not symmetric", ex.name);
        if let Some(exact) = &ex.exact {
            let err = rel_err(&sol.x, exact);
            // 2.1 (ε = 1e-6) has ‖X‖ ≈ 2e12 and a condition number of the same order, 2.3 is
            // ill conditioned as ε → ∞ (κ ≈ ε): the forward error bound scales with them.
            let bound = match ex.name {
                "2.1" | "2.3" => 1e-9,
                _ => 1e-12,
            };
            assert!(
                err <= bound,
                "CAREX {}: forward error {err:e} > {bound:e}",
                ex.name
            );
        }
    }
}

#[test]
fn carex_2_5_with_eigenvalues_on_the_imaginary_axis_is_refused() {
    // Laub 1992 (H∞ problem): Hamiltonian eigenvalues ±ε ± i; with the default ε = 0 they lie on
    // the imaginary axis and no stabilising solution exists.
    let q = mat(&[&[-11.0, -5.0], &[-5.0, -2.0]]);
    let a = mat(&[&[3.0, 1.0], &[4.0, 2.0]]);
    let b = mat(&[&[1.0], &[1.0]]);
    let err = care(a.as_ref(), b.as_ref(), q.as_ref(), eye(1).as_ref()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::EigenvalueOnBoundary {
                equation: "care",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn carex_2_5_off_the_axis_has_the_exact_solution() {
    // Same example with ε = 0.5: X = [[2, 1], [1, 1]] for every ε > 0.
    let e: f64 = 0.5;
    let a = mat(&[&[3.0 - e, 1.0], &[4.0, 2.0 - e]]);
    let b = mat(&[&[1.0], &[1.0]]);
    let q = mat(&[
        &[4.0 * e - 11.0, 2.0 * e - 5.0],
        &[2.0 * e - 5.0, 2.0 * e - 2.0],
    ]);
    let sol = care(a.as_ref(), b.as_ref(), q.as_ref(), eye(1).as_ref()).unwrap();
    assert!(rel_err(&sol.x, &mat(&[&[2.0, 1.0], &[1.0, 1.0]])) < 1e-13);
}

#[test]
fn unstabilisable_pair_is_refused_with_a_reason() {
    // ẋ = x (uncontrollable, unstable), Q = 1.
    let err = care(
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::NoStabilizingSolution { .. } | Error::EigenvalueOnBoundary { .. }
        ),
        "{err}"
    );
}
