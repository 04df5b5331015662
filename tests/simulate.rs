//! Time-domain simulation against closed forms and the exact stationary covariance.

mod common;
use common::mat;
use faer::Mat;
use lqcontrol::simulate::{impulse, lsim, simulate_white_noise, step, GaussianSource};
use lqcontrol::{covar, Error, StateSpace};

fn oscillator(w: f64, z: f64) -> StateSpace {
    StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[-w * w, -2.0 * z * w]]).as_ref(),
        mat(&[&[0.0], &[w * w]]).as_ref(),
        mat(&[&[1.0, 0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap()
}

#[test]
fn continuous_step_response_is_exact_at_the_samples() {
    // Underdamped unit-dc-gain oscillator: y(t) = 1 − e^{−ζωt}(cos ωd t + ζ/√(1−ζ²) sin ωd t).
    let (w, z) = (3.0f64, 0.2f64);
    let wd = w * (1.0 - z * z).sqrt();
    let r = step(&oscillator(w, z), 0, 201, Some(0.01)).unwrap();
    for k in [0usize, 1, 37, 200] {
        let t = r.t[k];
        let exact =
            1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
        assert!((r.y[(k, 0)] - exact).abs() < 1e-13, "t = {t}");
    }
}

#[test]
fn impulse_responses() {
    // 1/(s + a): y(t) = e^{−at}.
    let lag = StateSpace::continuous(
        mat(&[&[-2.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let r = impulse(&lag, 0, 11, Some(0.1)).unwrap();
    for k in 0..11 {
        assert!((r.y[(k, 0)] - (-2.0 * 0.1 * k as f64).exp()).abs() < 1e-15);
    }
    // Discrete x⁺ = a x + u, y = x: y₀ = 0, yₖ = a^{k−1}.
    let d = StateSpace::discrete(
        mat(&[&[0.5]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        1.0,
    )
    .unwrap();
    let r = impulse(&d, 0, 5, None).unwrap();
    assert_eq!(r.y[(0, 0)], 0.0);
    for k in 1..5 {
        assert_eq!(r.y[(k, 0)], 0.5f64.powi(k as i32 - 1));
    }
}

#[test]
fn discrete_lsim_follows_the_recursion_with_feedthrough() {
    let d = StateSpace::discrete(
        mat(&[&[0.9]]).as_ref(),
        mat(&[&[2.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.5]]).as_ref(),
        0.1,
    )
    .unwrap();
    let u = Mat::from_fn(4, 1, |k, _| [1.0, -1.0, 0.5, 0.0][k]);
    let r = lsim(&d, u.as_ref(), Some(&[1.0]), Some(0.1)).unwrap();
    let mut x = 1.0;
    for k in 0..4 {
        assert!((r.y[(k, 0)] - (x + 0.5 * u[(k, 0)])).abs() < 1e-15);
        x = 0.9 * x + 2.0 * u[(k, 0)];
    }
    assert!((r.t[3] - 0.3).abs() < 1e-15);
}

#[test]
fn bad_input_is_an_error() {
    let sys = oscillator(1.0, 0.5);
    let u = Mat::<f64>::zeros(10, 1);
    assert!(matches!(
        lsim(&sys, u.as_ref(), None, None),
        Err(Error::InvalidParameter { name: "ts", .. })
    ));
    assert!(matches!(
        lsim(&sys, u.as_ref(), None, Some(0.0)),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        lsim(&sys, Mat::<f64>::zeros(10, 2).as_ref(), None, Some(0.1)),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        lsim(&sys, u.as_ref(), Some(&[1.0]), Some(0.1)),
        Err(Error::Shape { .. })
    ));
    let mut bad = u.clone();
    bad[(3, 0)] = f64::NAN;
    assert!(matches!(
        lsim(&sys, bad.as_ref(), None, Some(0.1)),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        step(&sys, 1, 10, Some(0.1)),
        Err(Error::IndexOutOfRange { .. })
    ));
    let d = StateSpace::discrete(
        mat(&[&[0.5]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        1.0,
    )
    .unwrap();
    assert!(matches!(
        lsim(&d, Mat::<f64>::zeros(3, 1).as_ref(), None, Some(0.5)),
        Err(Error::InvalidParameter { .. })
    ));
    // An unstable system simulated long enough to overflow is an error, not ∞.
    let unstable = StateSpace::continuous(
        mat(&[&[50.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    assert!(lsim(
        &unstable,
        Mat::from_fn(2000, 1, |_, _| 1.0).as_ref(),
        None,
        Some(1.0)
    )
    .is_err());
    assert!(simulate_white_noise(
        &d,
        mat(&[&[1.0]]).as_ref(),
        0.1,
        10,
        &mut GaussianSource::new(1)
    )
    .is_err());
}

#[test]
fn white_noise_simulation_matches_the_stationary_covariance() {
    // Oscillator driven by white noise of intensity W: simulated variance of the output against
    // covar, with a standard error from 40 batch means; the sampling is exact at every Ts.
    let sys = oscillator(2.0, 0.3);
    let w = mat(&[&[0.7]]);
    let exact = covar(&sys, w.as_ref()).unwrap().output[(0, 0)];
    let (samples, batches) = (400_000usize, 40usize);
    let r = simulate_white_noise(
        &sys,
        w.as_ref(),
        0.05,
        samples,
        &mut GaussianSource::new(42),
    )
    .unwrap();
    let per = samples / batches;
    let means: Vec<f64> = (0..batches)
        .map(|b| {
            (b * per..(b + 1) * per)
                .map(|k| r.y[(k, 0)].powi(2))
                .sum::<f64>()
                / per as f64
        })
        .collect();
    let mean = means.iter().sum::<f64>() / batches as f64;
    let se = (means.iter().map(|m| (m - mean).powi(2)).sum::<f64>()
        / ((batches - 1) * batches) as f64)
        .sqrt();
    assert!(
        (mean - exact).abs() <= 4.0 * se,
        "simulated {mean} vs exact {exact} ± {se}"
    );
    assert!(se < 0.05 * exact);
}
