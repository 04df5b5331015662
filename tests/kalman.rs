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
    let sys = StateSpace::continuous(
        a.as_ref(),
        Mat::<f64>::zeros(n, 1).as_ref(),
        c.as_ref(),
        Mat::<f64>::zeros(p, 1).as_ref(),
    )
    .unwrap();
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

#[test]
fn bad_input_is_an_error() {
    let sys = StateSpace::continuous(
        mat(&[&[-1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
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
