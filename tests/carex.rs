//! CAREX: the benchmark collection for continuous-time algebraic Riccati equations
//! (J. Abels & P. Benner, SLICOT Working Note 1999-14; Benner, Laub & Mehrmann, TU Chemnitz
//! SPC 95_22, 1995), with the default parameters of the SLICOT generator `BB01AD`: all 21
//! examples. 1.3–1.6, 2.9 and 4.4 read the collection's data files (tests/data/slicot) and are
//! assembled as `BB01AD` assembles them.
//!
//! Every solvable example must give a stable closed loop and a small relative residual; where the
//! collection gives the exact X, the forward error is checked against a bound that scales with
//! the problem's conditioning (κ estimated as ‖X‖/(rcond·‖X‖) is not available, so the bounds
//! are stated per example with the reason).

mod common;
use common::{diag, eye, mat, rel_err};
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
    // 1.6 Davison/Gesing 1978: J-100 jet engine (n = 30, m = 3, p = 5); BB01AD reads A, B
    // and C and sets W = I, R = I (IDENT = '0011'), so Q = CᵀC.
    let mut mats = common::slicot_matrices("BB01106.dat", &[(30, 30), (30, 3), (5, 30)]);
    let c = mats.pop().unwrap();
    let b = mats.pop().unwrap();
    let a = mats.pop().unwrap();
    v.push(Example {
        name: "1.6",
        a,
        b,
        q: ctwc(&c, &eye(5)),
        r: eye(3),
        exact: None,
    });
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
        // Not a closed form: mpmath at 80 digits on the double-precision data
        // (tests/data/carex_2_2_exact_residual.py).
        exact: Some(mat(&[
            &[74.700_062_938_388_36, 829.956_009_313_818],
            &[829.956_009_313_818, 9_221.360_295_829_609],
        ])),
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
    v.push(carex_2_4(1e-7));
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
    // 2.9 IFAC benchmark #90-06: LQG design for a modified Boeing B-767 at flutter condition
    // (n = 55, m = 2, p = 10), the optimal state-feedback CARE (IPAR(1) = 1, the default).
    v.push(carex_2_9());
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
    // 4.2 Rosen/Wang 1992: LQ control of 1-D heat flow, n = 100, a = 0.01, b = c = 1,
    // β = γ = [0.2, 0.3].
    v.push(carex_4_2(100, 0.01, 1.0, 1.0, [0.2, 0.3], [0.2, 0.3]));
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

/// CAREX 2.4 (Bai & Qian 1994): A = [[1 + ε, 1], [1, 1 + ε]], B = R = I, Q = ε²I, with its
/// closed-form X; the closed loop has a pole at −√2·ε, so the Hamiltonian's eigenvalues ±√2·ε
/// approach the imaginary axis as ε → 0.
fn carex_2_4(e: f64) -> Example {
    let temp = e + 1.0;
    let x11 = (2.0 * temp + 2f64.sqrt() * ((temp * temp + 1.0).sqrt() + e)) / 2.0;
    let x12 = x11 / (x11 - temp);
    Example {
        name: "2.4",
        a: mat(&[&[temp, 1.0], &[1.0, temp]]),
        b: eye(2),
        q: mat(&[&[e * e, 0.0], &[0.0, e * e]]),
        r: eye(2),
        exact: Some(mat(&[&[x11, x12], &[x12, x11]])),
    }
}

/// CAREX 2.9 as BB01AD assembles it from BB012091.dat: 2×2 diagonal blocks of A at
/// (1, 1), (3, 3), …, (27, 27) and (30, 30), …, (44, 44), each row by row; then rows 1…55 of
/// A's columns 46…55; A₂₉,₂₉ = −5.301; B₄₈,₁ = B₅₁,₂ = 8·10⁵; R = diag(364.7, 14.59); rows 1…6
/// of C over columns 1…45 from the file, C₇,₄₇ = C₈,₄₆ = C₉,₅₀ = C₁₀,₄₉ = 1; and
/// W = diag(0, 3.76·10⁻¹⁴, 1.20·10⁻¹³, 0, 0, 2.45·10⁻¹², 0, 0, 0, 0) (1-based indices).
fn carex_2_9() -> Example {
    let (n, m, p) = (55, 2, 10);
    let numbers = common::slicot_numbers("BB012091.dat");
    let mut next = numbers.iter().copied();
    let mut a = Mat::zeros(n, n);
    for start in (0..27).step_by(2).chain((29..44).step_by(2)) {
        for i in 0..2 {
            for j in 0..2 {
                a[(start + i, start + j)] = next.next().unwrap();
            }
        }
    }
    for i in 0..n {
        for j in 45..n {
            a[(i, j)] = next.next().unwrap();
        }
    }
    a[(28, 28)] = -5.301;
    let mut b = Mat::zeros(n, m);
    b[(47, 0)] = 0.8e6;
    b[(50, 1)] = 0.8e6;
    let mut c = Mat::zeros(p, n);
    for i in 0..6 {
        for j in 0..45 {
            c[(i, j)] = next.next().unwrap();
        }
    }
    assert!(next.next().is_none(), "BB012091.dat: unread numbers");
    for (i, j) in [(6, 46), (7, 45), (8, 49), (9, 48)] {
        c[(i, j)] = 1.0;
    }
    let w = diag(&[
        0.0, 0.376e-13, 0.120e-12, 0.0, 0.0, 0.245e-11, 0.0, 0.0, 0.0, 0.0,
    ]);
    Example {
        name: "2.9",
        q: ctwc(&c, &w),
        a,
        b,
        r: diag(&[0.3647e3, 0.1459e2]),
        exact: None,
    }
}

/// CAREX 4.2: the heat equation on [0, 1] with thermal conductivity `a`, discretised by n
/// linear finite elements (mesh 1/(n+1)): A = M⁻¹K with the Gramian M = tridiag(1, 4, 1)/(6(n+1))
/// and the stiffness K = a(n+1)·tridiag(1, −2, 1); B = M⁻¹ b·(∫_β φᵢ)ᵢ, C = c·(∫_γ φᵢ)ᵢᵀ
/// with the hat functions φᵢ; Q = CᵀC, R = 1 (BB01AD, IDENT = '0011').
fn carex_4_2(n: usize, a: f64, b: f64, c: f64, beta: [f64; 2], gamma: [f64; 2]) -> Example {
    let h_inv = (n + 1) as f64;
    let gramian = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 4.0 / (6.0 * h_inv),
        1 => 1.0 / (6.0 * h_inv),
        _ => 0.0,
    });
    let stiffness = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => -2.0 * a * h_inv,
        1 => a * h_inv,
        _ => 0.0,
    });
    // ∫ over [lo, hi] of the hat function centred at i/(n+1) (1-based i).
    let hat_integral = |i: usize, [lo, hi]: [f64; 2]| {
        let i = i as f64;
        let (lo, hi) = (lo.max((i - 1.0) / h_inv), hi.min((i + 1.0) / h_inv));
        if lo >= hi {
            return 0.0;
        }
        let centre = i / h_inv;
        let rising = |x: f64| x + h_inv * x * x / 2.0 - i * x;
        let falling = |x: f64| x - h_inv * x * x / 2.0 + i * x;
        let up = hi.min(centre);
        let down = lo.max(centre);
        let mut s = 0.0;
        if lo < up {
            s += rising(up) - rising(lo);
        }
        if down < hi {
            s += falling(hi) - falling(down);
        }
        s
    };
    let load = Mat::from_fn(n, 1, |i, _| b * hat_integral(i + 1, beta));
    let c = Mat::from_fn(1, n, |_, j| c * hat_integral(j + 1, gamma));
    let lu = gramian.partial_piv_lu();
    Example {
        name: "4.2",
        a: faer::linalg::solvers::Solve::solve(&lu, &stiffness),
        b: faer::linalg::solvers::Solve::solve(&lu, &load),
        q: ctwc(&c, &eye(1)),
        r: eye(1),
        exact: None,
    }
}

/// CAREX 4.4 (Lang/Penzl 1994: rotating axle with l = 211 disks, n = 2l − 1 = 421,
/// m = p = l) as BB01AD assembles it from BB01404.dat's vectors μ (l), δ (l), γ (l − 1), κ
/// (l − 1); R = I (IDENT = '0001'). The loops below follow BB01AD's index by index.
fn carex_4_4() -> Example {
    let numbers = common::slicot_numbers("BB01404.dat");
    let l = 211;
    assert_eq!(numbers.len(), 4 * l - 2, "BB01404.dat");
    let n = 2 * l - 1;
    // The file's vectors, 1-based as in BB01AD: μ(i), δ(i) for i ≤ l; γ(i), κ(i) for i < l.
    let mu = |i: usize| numbers[i - 1];
    let delta = |i: usize| numbers[l + i - 1];
    let gamma = |i: usize| numbers[2 * l + i - 1];
    let kappa = |i: usize| numbers[3 * l + i - 2];
    let mut a = Mat::<f64>::zeros(n, n);
    // Fortran A(i, j), 1-based.
    let mut set = |i: usize, j: usize, x: f64| a[(i - 1, j - 1)] = x;
    for i in 1..l {
        set(l + i, 1 + i, 1.0);
    }
    set(1, 2, -gamma(1) / mu(1));
    for i in 2..=l {
        let (t, tt) = (gamma(i - 1) / mu(i - 1), gamma(i - 1) / mu(i));
        if i > 2 {
            set(i - 1, i, t);
        }
        set(i, i, -(t + tt));
        if i < l {
            set(i + 1, i, tt);
        }
    }
    let mut temp = delta(1) / mu(1);
    a[(0, 0)] = -temp;
    for i in 2..=l {
        let previous = temp;
        temp = delta(i) / mu(i);
        let sum = previous - temp;
        a[(i - 1, 0)] = -sum;
        a[(i - 1, i - 1)] -= temp;
        for j in 2..i.saturating_sub(1) {
            a[(i - 1, j - 1)] = sum;
        }
        if i > 2 {
            a[(i - 1, i - 2)] += sum;
        }
    }
    a[(0, l)] = -kappa(1) / mu(1);
    for i in 2..=l {
        let (t, tt) = (kappa(i - 1) / mu(i - 1), kappa(i - 1) / mu(i));
        if i > 2 {
            a[(i - 2, l + i - 2)] = t;
        }
        a[(i - 1, l + i - 2)] = -(t + tt);
        if i < l {
            a[(i, l + i - 2)] = tt;
        }
    }
    let mut b = Mat::<f64>::zeros(n, l);
    b[(0, 0)] = 1.0 / mu(1);
    for i in 1..=l {
        let t = 1.0 / mu(i);
        if i > 1 {
            b[(i - 1, i - 1)] = -t;
        }
        if i < l {
            b[(i, i - 1)] = t;
        }
    }
    let mut c = Mat::<f64>::zeros(l, n);
    let mut w = vec![0.0; l];
    c[(0, 0)] = 1.0;
    w[0] = 1.0;
    for i in 2..=l {
        let (t, tt) = (gamma(i - 1), kappa(i - 1));
        c[(i - 1, i - 1)] = t;
        c[(i - 1, l + i - 2)] = tt;
        w[i - 1] = 1.0 / (t * t + tt * tt);
    }
    Example {
        name: "4.4",
        q: ctwc(&c, &diag(&w)),
        a,
        b,
        r: eye(l),
        exact: None,
    }
}

#[test]
fn every_solvable_carex_example_is_solved_to_working_accuracy() {
    for ex in examples() {
        let sol = care(ex.a.as_ref(), ex.b.as_ref(), ex.q.as_ref(), ex.r.as_ref())
            .unwrap_or_else(|e| panic!("CAREX {}: {e}", ex.name));
        // 2.2 has R with condition 4·10⁸ (ε = 1e-8), so it is solved through the extended
        // pencil (no R⁻¹), and its reported residual is that of the two-equation form (see
        // RiccatiSolution::residual). Its forward error is checked below against X from
        // mpmath at 80 digits (tests/data/carex_2_2_exact_residual.py): 5.8e-14 (1.0e-12
        // before the pencil's inputs were equilibrated), where scipy 1.17 reaches 3.1e-13,
        // slycot sb02od 1.4e-9, sb02md 7.1e-9, python-control 7.8e-9, and this crate's
        // Hamiltonian method (G = BR⁻¹Bᵀ) reached 7.7e-10. The Riccati
        // residual with R⁻¹ evaluated exactly is 5.0e-11 (scipy 2.9e-10): at this κ(R) that
        // residual amplifies the forward error ~10³-fold and is no measure of accuracy.
        let residual_bound = 1e-13;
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
                "2.2" => 2e-13,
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
fn carex_2_4_is_solved_or_refused_with_its_reason_as_its_pole_nears_the_axis() {
    // ε = 10⁻ᵏ. The Hamiltonian's eigenvalues ±√2·ε are resolved thanks to the norm scaling
    // (Q/σ = εI instead of ε²I, which the unscaled Hamiltonian rounds away: scipy and slycot
    // then find ±ε and a closed-loop pole at −ε instead of −√2·ε). From k = 8 a Newton step
    // from the subspace solution could leave the stabilising solution (the closed loop's
    // Lyapunov operator has an eigenvalue −2√2·ε): at k = 8, 10 the refined X had a pole at
    // +1.4·10⁻⁸ / +1.9·10⁻⁷ and was refused as "not stabilising" although the equation has a
    // stabilising solution; now refinement is redone accepting only stabilising steps.
    // Forward errors of this crate for k = 8…12: 1.1e-8, 3.9e-8, 1.9e-10, 8.8e-13, 3.8e-8;
    // scipy 1.17 and slycot sb02md: about 0.1·ε (1.0e-9 … 1.0e-13), normwise closer with the
    // wrong pole. At k = 13 the subspace solution's residual (3·10⁻⁶) misses the accuracy bound
    // and k = 14 is within the boundary test's tolerance: both refused with that reason.
    for k in 0..=14 {
        let ex = carex_2_4(10f64.powi(-k));
        let result = care(ex.a.as_ref(), ex.b.as_ref(), ex.q.as_ref(), ex.r.as_ref());
        match k {
            13 => assert!(
                matches!(result, Err(lqcontrol::Error::AccuracyNotMet { .. })),
                "k = 13"
            ),
            14 => assert!(
                matches!(result, Err(lqcontrol::Error::EigenvalueOnBoundary { .. })),
                "k = 14"
            ),
            _ => {
                let sol = result.unwrap_or_else(|e| panic!("k = {k}: {e}"));
                assert!(sol.poles.iter().all(|p| p.re < 0.0), "k = {k}: unstable");
                let err = rel_err(&sol.x, ex.exact.as_ref().unwrap());
                let bound = if k <= 7 { 1e-14 } else { 5e-8 };
                assert!(err <= bound, "k = {k}: forward error {err:e}");
            }
        }
    }
}

#[test]
fn carex_2_8_is_solved_or_refused_at_the_boundary_as_its_spectrum_closes_in() {
    // ε = 10⁻ᵏ: A has eigenvalues ±ε ± i, the closed loop keeps the pair −ε ± i. Down to
    // ε = 10⁻⁶ the equation is solved; from 10⁻⁷ the Hamiltonian's pair at ≈ ±i is within the
    // boundary test's tolerance (scipy 1.17 still returns X at 10⁻⁷, with a closed-loop
    // abscissa of −5·10⁻¹⁵, and refuses from 10⁻⁸). At 10⁻¹⁰ the Schur form had given up
    // after 300 sweeps (see `blocks_whose_eigenvalues_come_from_off_diagonal_entries_converge`).
    for k in 0..=12 {
        let e = 10f64.powi(-k);
        let a = mat(&[
            &[-e, 1.0, 0.0, 0.0],
            &[-1.0, -e, 0.0, 0.0],
            &[0.0, 0.0, e, 1.0],
            &[0.0, 0.0, -1.0, e],
        ]);
        let b = mat(&[&[1.0], &[1.0], &[1.0], &[1.0]]);
        let q = ctwc(&mat(&[&[1.0, 1.0, 1.0, 1.0]]), &eye(1));
        match care(a.as_ref(), b.as_ref(), q.as_ref(), eye(1).as_ref()) {
            Ok(sol) => {
                assert!(k <= 6, "k = {k}: solved");
                assert!(
                    sol.residual <= 1e-13,
                    "k = {k}: residual {:e}",
                    sol.residual
                );
                assert!(sol.poles.iter().all(|p| p.re < 0.0), "k = {k}");
            }
            Err(lqcontrol::Error::EigenvalueOnBoundary { .. }) => assert!(k >= 7, "k = {k}"),
            Err(err) => panic!("k = {k}: {err}"),
        }
    }
}

#[test]
fn carex_4_1_beyond_its_default_size_is_refused_not_returned_inaccurate() {
    // Laub's Ex. 6 (a chain of n integrators, Q = e₁e₁ᵀ): ‖X‖ grows like the binomials, 2·10⁹ at
    // the default n = 21 (solved above to 10⁻¹⁶; scipy 1.17: 9.7e-8, slycot sb02od: 7.4e-8,
    // python-control 0.10: 4.5e-8) and 7·10¹³ at n = 30, where the stable basis U₁₁ has rcond
    // 2.6e-15 < n·ε. scipy then returns a relative residual of 1.6e-4, slycot 2.6e-3 and
    // python-control 2.4e-3; at n = 40 all three fail ("no finite solution", "singular";
    // tests/data/carex_incumbents.py). This crate refuses, and says why.
    for n in [30usize, 40] {
        let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
        let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
        let q = Mat::from_fn(n, n, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 });
        let err = care(a.as_ref(), b.as_ref(), q.as_ref(), eye(1).as_ref()).unwrap_err();
        assert!(
            matches!(err, Error::NoStabilizingSolution { .. }),
            "n = {n}: {err}"
        );
        assert!(err.to_string().contains("U11 singular"), "n = {n}: {err}");
    }
}

#[test]
fn carex_4_4_is_solved_where_the_incumbents_fail() {
    // The rotating axle (n = 421, m = 211): ‖A‖₁ = 6.6·10¹¹ against open-loop modes
    // −0.016 ± 18 081i. Its 211 inputs spread G = BBᵀ's eigenvalues over many decades, and the
    // Hamiltonian, which carries G's rounding, has eigenvalues near the origin that depend on
    // the balancing (LAPACK's dgeev on scipy's balancing: ±0.350; this crate's QR: −1.2·10⁻⁶ ±
    // 0.19i) — its boundary test refuses the equation. The extended pencil, whose data carry
    // B's rounding instead, separates the spectrum; its subspace solution has residual 9·10⁻⁹
    // and two Kleinman steps take it to 4·10⁻¹⁴, the closed loop's abscissa being the
    // untouched open-loop −0.016. The incumbents (tests/data/carex_incumbents.py): scipy 1.17
    // returns an X with residual 3.4·10⁻⁵ (unbalanced: a reordering failure), python-control
    // 0.10 / slycot SB02MD raise "cannot be appropriately ordered"; scipy followed by Kleinman
    // steps with scipy's Lyapunov solver (tests/data/carex_4_4_newton.py) stalls at 2·10⁻⁹ with
    // an indefinite X. Checked here independently of the solver's own report: the residual,
    // the closed loop's eigenvalues and X ≥ 0.
    let ex = carex_4_4();
    let sol = care(ex.a.as_ref(), ex.b.as_ref(), ex.q.as_ref(), ex.r.as_ref()).unwrap();
    let x = &sol.x;
    let atx = ex.a.transpose() * x;
    let xb = x * &ex.b;
    let xgx = &xb * xb.transpose();
    let res = &atx + atx.transpose() - &xgx + &ex.q;
    let residual = res.norm_l2() / (2.0 * atx.norm_l2() + xgx.norm_l2() + ex.q.norm_l2());
    assert!(residual <= 1e-13, "residual {residual:e}");
    let k = xb.transpose();
    let closed_loop = &ex.a - &ex.b * k;
    let abscissa = common::spectral_abscissa(&closed_loop);
    assert!(abscissa < -0.01, "closed-loop abscissa {abscissa:e}");
    let eigenvalues = x
        .as_ref()
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .unwrap();
    let largest = eigenvalues.iter().copied().fold(0.0f64, f64::max);
    let smallest = eigenvalues.iter().copied().fold(f64::MAX, f64::min);
    assert!(
        smallest >= -1e-14 * largest,
        "X has eigenvalue {smallest:e}"
    );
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
