//! Kalman filters: the steady-state error covariance satisfies the filter's own Lyapunov
//! equation (an independent check of P and L), and bad input.

mod common;
use common::{mat, rel_err, Rng};
use faer::Mat;
use lqcontrol::{dlqe, dlyap, lqe, lyap, Error, StateSpace};

#[test]
fn continuous_error_covariance_solves_the_filter_lyapunov_equation() {
    // e' = (A − LC) e + G w − L v: P = E[eeᵀ] solves (A − LC)P + P(A − LC)ᵀ + GQGᵀ + LRLᵀ = 0.
    let mut rng = Rng::new(4);
    let (n, p, w) = (5, 2, 3);
    let a = rng.matrix(n, n);
    let c = rng.matrix(p, n);
    let g = rng.matrix(n, w);
    let qn = Mat::<f64>::identity(w, w);
    let rn = mat(&[&[0.5, 0.1], &[0.1, 0.3]]);
    let sys = output_plant(&a, &c);
    let k = lqe(&sys, g.as_ref(), qn.as_ref(), rn.as_ref()).unwrap();
    let ae = &a - &k.l * &c;
    let noise = &g * &qn * g.transpose() + &k.l * &rn * k.l.transpose();
    let pe = lyap(ae.as_ref(), noise.as_ref()).unwrap();
    assert!(rel_err(&pe, &k.p) < 1e-10, "{:e}", rel_err(&pe, &k.p));
    assert!(k.poles.iter().all(|l| l.re < 0.0) && k.residual < 1e-13);
}

#[test]
fn discrete_error_covariance_solves_the_filter_stein_equation() {
    // a-priori error eₖ₊₁ = (A − AMC) eₖ + G wₖ − AM vₖ.
    let mut rng = Rng::new(5);
    let (n, p, w) = (4, 1, 2);
    let a = rng.matrix(n, n);
    let c = rng.matrix(p, n);
    let g = rng.matrix(n, w);
    let qn = Mat::<f64>::identity(w, w);
    let rn = mat(&[&[0.2]]);
    let sys = StateSpace::discrete(
        a.as_ref(),
        Mat::<f64>::zeros(n, 1).as_ref(),
        c.as_ref(),
        Mat::<f64>::zeros(p, 1).as_ref(),
        0.1,
    )
    .unwrap();
    let k = dlqe(&sys, g.as_ref(), qn.as_ref(), rn.as_ref()).unwrap();
    let am = &a * &k.l;
    let ae = &a - &am * &c;
    let noise = &g * &qn * g.transpose() + &am * &rn * am.transpose();
    let pe = dlyap(ae.as_ref(), noise.as_ref()).unwrap();
    assert!(rel_err(&pe, &k.p) < 1e-10, "{:e}", rel_err(&pe, &k.p));
    assert!(k.poles.iter().all(|z| z.norm() < 1.0));
}

/// ẋ = Ax (+ a zero input), y = Cx: a plant for the filters, whose noise enters through G.
fn output_plant(a: &Mat<f64>, c: &Mat<f64>) -> StateSpace {
    StateSpace::continuous(
        a.as_ref(),
        Mat::<f64>::zeros(a.nrows(), 1).as_ref(),
        c.as_ref(),
        Mat::<f64>::zeros(c.nrows(), 1).as_ref(),
    )
    .unwrap()
}

/// ẋ = −x + u, y = x: the filters' scalar examples (the input does not enter them).
fn first_order_plant() -> StateSpace {
    StateSpace::continuous(
        mat(&[&[-1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap()
}

#[test]
fn bad_input_is_an_error() {
    let sys = first_order_plant();
    let one = mat(&[&[1.0]]);
    assert!(matches!(
        dlqe(&sys, one.as_ref(), one.as_ref(), one.as_ref()),
        Err(Error::WrongDomain { .. })
    ));
    assert!(matches!(
        lqe(
            &sys,
            Mat::<f64>::zeros(2, 1).as_ref(),
            one.as_ref(),
            one.as_ref()
        ),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        lqe(
            &sys,
            one.as_ref(),
            one.as_ref(),
            mat(&[&[f64::NAN]]).as_ref()
        ),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        lqe(&sys, one.as_ref(), one.as_ref(), mat(&[&[-1.0]]).as_ref()),
        Err(Error::NotPositiveDefinite { .. })
    ));
}

/// A random continuous plant with correlated noise: joint covariance ΣΣᵀ of (w, v), w of size
/// `w`, v of size p; returns (system, G, Qn, Rn, Nn).
fn correlated_noise_plant(
    rng: &mut Rng,
    n: usize,
    p: usize,
    w: usize,
) -> (StateSpace, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = rng.matrix(n, n);
    let c = rng.matrix(p, n);
    let g = rng.matrix(n, w);
    let root = rng.matrix(w + p, w + p);
    let joint = &root * root.transpose();
    let qn = Mat::from_fn(w, w, |i, j| joint[(i, j)]);
    let nn = Mat::from_fn(w, p, |i, j| joint[(i, w + j)]);
    let rn = Mat::from_fn(p, p, |i, j| joint[(w + i, w + j)]);
    let sys = output_plant(&a, &c);
    (sys, g, qn, rn, nn)
}

/// The error covariance of the filter x̂' = Ax̂ + L(y − Cx̂) for correlated noise:
/// e' = (A − LC)e + Gw − Lv, so P solves (A − LC)P + P(A − LC)ᵀ + [G −L]Σ[G −L]ᵀ = 0 with
/// [G −L]Σ[G −L]ᵀ = GQGᵀ − GNLᵀ − LNᵀGᵀ + LRLᵀ.
fn error_covariance(
    sys: &StateSpace,
    (g, qn, rn, nn): (&Mat<f64>, &Mat<f64>, &Mat<f64>, &Mat<f64>),
    l: &Mat<f64>,
) -> Mat<f64> {
    let a = sys.a().to_owned();
    let c = sys.c().to_owned();
    let ae = &a - l * &c;
    let gnl = g * nn * l.transpose();
    let noise = g * qn * g.transpose() - &gnl - gnl.transpose() + l * rn * l.transpose();
    lyap(ae.as_ref(), noise.as_ref()).unwrap()
}

#[test]
fn correlated_noise_filter_has_the_smallest_error_covariance() {
    // Independent of the Riccati equation: the returned P is the covariance of the returned
    // filter's own error (a Lyapunov equation), and any other stabilising gain L + δ has a
    // larger one — P(L + δ) − P(L) = ∫ e^{(A−L'C)t} δRδᵀ e^{(A−L'C)ᵀt} dt ≥ 0 for the optimal L.
    use lqcontrol::lqe_correlated;
    let mut rng = Rng::new(77);
    for trial in 0..6 {
        let (n, p, w) = (2 + trial % 4, 1 + trial % 2, 1 + trial % 3);
        let (sys, g, qn, rn, nn) = correlated_noise_plant(&mut rng, n, p, w);
        let k = lqe_correlated(&sys, g.as_ref(), qn.as_ref(), rn.as_ref(), nn.as_ref()).unwrap();
        let data = (&g, &qn, &rn, &nn);
        let own = error_covariance(&sys, data, &k.l);
        assert!(
            rel_err(&own, &k.p) < 1e-10,
            "trial {trial}: {:e}",
            rel_err(&own, &k.p)
        );
        assert!(k.poles.iter().all(|l| l.re < 0.0) && k.residual < 1e-13);
        for _ in 0..4 {
            let delta = rng.matrix(n, p) * (1e-2 * k.l.norm_max().max(1.0));
            let other = error_covariance(&sys, data, &(&k.l + &delta));
            let excess = &other - &k.p;
            let lowest = excess.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
            assert!(
                lowest > -1e-10 * k.p.norm_max() && excess.diagonal().column_vector().sum() > 0.0,
                "trial {trial}: a perturbed gain has a smaller error covariance ({lowest:e})"
            );
        }
        // Without the correlation the filter is another one (the test above has teeth).
        let uncorrelated = lqcontrol::lqe(&sys, g.as_ref(), qn.as_ref(), rn.as_ref()).unwrap();
        assert!(rel_err(&uncorrelated.l, &k.l) > 1e-6, "trial {trial}");
    }
}

#[test]
fn fully_correlated_noise_is_accepted() {
    // w = v (one noise source on both the state and the output): the joint covariance
    // [[1, 1], [1, 1]] is singular. ẋ = −x + w, y = x + w: L = (p + 1), with
    // −2p − (p + 1)² + 1 = 0, i.e. p² + 4p = 0 and the stabilising p = 0 (the output reveals
    // w exactly, so the error does not grow): L = 1, A − LC = −2.
    use lqcontrol::lqe_correlated;
    let sys = first_order_plant();
    let one = mat(&[&[1.0]]);
    let k = lqe_correlated(&sys, one.as_ref(), one.as_ref(), one.as_ref(), one.as_ref()).unwrap();
    assert!(k.p[(0, 0)].abs() < 1e-15 && (k.l[(0, 0)] - 1.0).abs() < 1e-15);
    assert!((k.poles[0].re + 2.0).abs() < 1e-14);
}

#[test]
fn noise_covariances_are_checked_and_named() {
    use lqcontrol::lqe_correlated;
    let mut rng = Rng::new(5);
    let (sys, g, qn, rn, nn) = correlated_noise_plant(&mut rng, 3, 2, 2);
    let skewed = |m: &Mat<f64>| {
        let mut s = m.clone();
        s[(0, 1)] += 0.1;
        s
    };
    let named = |r: Result<lqcontrol::Kalman, Error>, expected: &str| match r {
        Err(Error::NotSymmetric { argument, .. })
        | Err(Error::NotPositiveSemidefinite { argument, .. })
        | Err(Error::NotPositiveDefinite { argument, .. })
        | Err(Error::Shape { argument, .. })
        | Err(Error::NonFinite { argument, .. }) => assert_eq!(argument, expected),
        other => panic!("expected an error naming {expected}, got {other:?}"),
    };
    named(
        lqe(&sys, g.as_ref(), skewed(&qn).as_ref(), rn.as_ref()),
        "qn",
    );
    named(
        lqe(&sys, g.as_ref(), qn.as_ref(), skewed(&rn).as_ref()),
        "rn",
    );
    let indefinite = mat(&[&[1.0, 0.0], &[0.0, -1.0]]);
    named(
        lqe(&sys, g.as_ref(), indefinite.as_ref(), rn.as_ref()),
        "qn",
    );
    named(
        lqe(&sys, g.as_ref(), qn.as_ref(), indefinite.as_ref()),
        "rn",
    );
    let discrete = StateSpace::discrete(sys.a(), sys.b(), sys.c(), sys.d(), 0.1).unwrap();
    named(
        dlqe(&discrete, g.as_ref(), indefinite.as_ref(), rn.as_ref()),
        "qn",
    );
    let with_cross =
        |nn: &Mat<f64>| lqe_correlated(&sys, g.as_ref(), qn.as_ref(), rn.as_ref(), nn.as_ref());
    named(with_cross(&Mat::<f64>::zeros(3, 2)), "nn");
    let mut nan = nn.clone();
    nan[(1, 0)] = f64::NAN;
    named(with_cross(&nan), "nn");
    // Nn beyond what the variances allow: |E[w₁v₁]| > √(E[w₁²]E[v₁²]).
    let too_large = &nn
        + Mat::from_fn(2, 2, |i, j| {
            if (i, j) == (0, 0) {
                2.0 * (qn[(0, 0)] * rn[(0, 0)]).sqrt()
            } else {
                0.0
            }
        });
    named(with_cross(&too_large), "[[Qn, Nn], [Nnᵀ, Rn]]");
    assert!(matches!(
        lqe_correlated(&discrete, g.as_ref(), qn.as_ref(), rn.as_ref(), nn.as_ref()),
        Err(Error::WrongDomain {
            function: "lqe_correlated",
            ..
        })
    ));
}
