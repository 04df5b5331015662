//! Stationary covariance, rms and H2 norm against closed forms and a seeded Monte Carlo run.

mod common;
use common::{mat, Rng};
use faer::Mat;
use lqcontrol::{c2d, covar, h2_norm, sampled_noise, Discretization, Error, StateSpace};

fn oscillator(w: f64, z: f64) -> StateSpace {
    // ẍ + 2ζω ẋ + ω² x = input; outputs x and ẋ.
    StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[-w * w, -2.0 * z * w]]).as_ref(),
        mat(&[&[0.0], &[1.0]]).as_ref(),
        mat(&[&[1.0, 0.0], &[0.0, 1.0]]).as_ref(),
        mat(&[&[0.0], &[0.0]]).as_ref(),
    )
    .unwrap()
}

#[test]
fn first_order_lag_has_variance_w_over_2a() {
    let sys = StateSpace::continuous(
        mat(&[&[-4.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[2.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let cov = covar(&sys, mat(&[&[3.0]]).as_ref()).unwrap();
    assert!((cov.state[(0, 0)] - 3.0 / 8.0).abs() < 1e-16);
    assert!((cov.output[(0, 0)] - 4.0 * 3.0 / 8.0).abs() < 1e-15);
}

#[test]
fn mass_spring_damper_driven_by_white_force() {
    // m ẍ + c ẋ + k x = f, E[f f] = W δ: var(x) = W / (2 c k), var(ẋ) = W / (2 c m).
    let (m, c, k, w) = (2.0, 0.7, 5.0, 1.3);
    let sys = StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[-k / m, -c / m]]).as_ref(),
        mat(&[&[0.0], &[1.0 / m]]).as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::zeros(2, 1).as_ref(),
    )
    .unwrap();
    let cov = covar(&sys, mat(&[&[w]]).as_ref()).unwrap();
    assert!((cov.state[(0, 0)] - w / (2.0 * c * k)).abs() < 1e-15);
    assert!((cov.state[(1, 1)] - w / (2.0 * c * m)).abs() < 1e-15);
    assert!(cov.state[(0, 1)].abs() < 1e-15);
}

#[test]
fn discrete_ar1() {
    let sys = StateSpace::discrete(
        mat(&[&[0.8]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.5]]).as_ref(),
        1.0,
    )
    .unwrap();
    let cov = covar(&sys, mat(&[&[2.0]]).as_ref()).unwrap();
    assert!((cov.state[(0, 0)] - 2.0 / (1.0 - 0.64)).abs() < 1e-14);
    // Discrete feedthrough is finite: var(y) = P + D² W.
    assert!((cov.output[(0, 0)] - (2.0 / 0.36 + 0.25 * 2.0)).abs() < 1e-14);
}

#[test]
fn continuous_feedthrough_makes_only_that_output_infinite() {
    let sys = StateSpace::continuous(
        mat(&[&[-1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0], &[1.0]]).as_ref(),
        mat(&[&[0.0], &[1.0]]).as_ref(),
    )
    .unwrap();
    let cov = covar(&sys, mat(&[&[1.0]]).as_ref()).unwrap();
    let rms = cov.output_rms();
    assert!((rms[0] - 0.5f64.sqrt()).abs() < 1e-15);
    assert_eq!(rms[1], f64::INFINITY);
    assert!(!cov.output[(0, 1)].is_nan());
}

#[test]
fn singular_noise_intensity_is_fine() {
    let sys = StateSpace::continuous(
        mat(&[&[-1.0, 0.0], &[0.0, -2.0]]).as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::identity(2, 2).as_ref(),
        Mat::<f64>::zeros(2, 2).as_ref(),
    )
    .unwrap();
    let w = mat(&[&[1.0, 1.0], &[1.0, 1.0]]);
    let cov = covar(&sys, w.as_ref()).unwrap();
    // P_ij = W_ij / −(a_i + a_j).
    assert!((cov.state[(0, 1)] - 1.0 / 3.0).abs() < 1e-15);
}

#[test]
fn bad_input_and_unstable_systems() {
    let sys = oscillator(1.0, 0.1);
    assert!(matches!(
        covar(&sys, Mat::<f64>::identity(2, 2).as_ref()),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        covar(&sys, mat(&[&[f64::NAN]]).as_ref()),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        covar(&sys, mat(&[&[-1.0]]).as_ref()),
        Err(Error::NotPositiveSemidefinite { .. })
    ));
    let two = StateSpace::continuous(
        Mat::<f64>::zeros(1, 1).as_ref(),
        mat(&[&[1.0, 1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0, 0.0]]).as_ref(),
    )
    .unwrap();
    assert!(matches!(
        covar(&two, mat(&[&[1.0, 2.0], &[0.0, 1.0]]).as_ref()),
        Err(Error::NotSymmetric { .. })
    ));
    let unstable = oscillator(1.0, -0.1);
    match covar(&unstable, mat(&[&[1.0]]).as_ref()) {
        Err(Error::Unstable { poles, .. }) => assert_eq!(poles.len(), 2),
        other => panic!("{other:?}"),
    }
    assert_eq!(h2_norm(&unstable).unwrap(), f64::INFINITY);
}

#[test]
fn h2_norm_closed_forms() {
    // ‖1/(s² + 2ζωs + ω²)‖₂² = 1/(4ζω³).
    let (w, z) = (2.0, 0.3);
    let sys = oscillator(w, z).select_outputs(&[0]).unwrap();
    assert!((h2_norm(&sys).unwrap() - (1.0 / (4.0 * z * w.powi(3))).sqrt()).abs() < 1e-15);
    let fed = StateSpace::continuous(
        mat(&[&[-1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .unwrap();
    assert_eq!(h2_norm(&fed).unwrap(), f64::INFINITY);
    // Discrete: ‖z/(z − a)‖₂² = Σ a^{2k} = 1/(1 − a²), i.e. C = a, D = 1 for x⁺ = a x + u.
    let d = StateSpace::discrete(
        mat(&[&[0.5]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.5]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        1.0,
    )
    .unwrap();
    assert!((h2_norm(&d).unwrap() - (1.0f64 / 0.75).sqrt()).abs() < 1e-15);
}

#[test]
fn continuous_covariance_is_the_limit_of_the_sampled_one() {
    // Sampling with the exact noise covariance gives the continuous P at every Ts; sampling the
    // input as W/Ts on the ZOH system converges to it as Ts → 0.
    let sys = oscillator(2.0, 0.3);
    let p = covar(&sys, mat(&[&[1.5]]).as_ref()).unwrap().state;
    for ts in [0.5, 0.05, 0.005] {
        let noise = sampled_noise(&sys, mat(&[&[1.5]]).as_ref(), ts).unwrap();
        let pd = lqcontrol::dlyap(noise.ad.as_ref(), noise.qd.as_ref()).unwrap();
        assert!(
            common::rel_err(&pd, &p) < 1e-12,
            "exact sampling at Ts = {ts}"
        );
        let zoh = c2d(&sys, ts, Discretization::Zoh).unwrap();
        let approx = covar(&zoh, mat(&[&[1.5 / ts]]).as_ref()).unwrap().state;
        assert!(common::rel_err(&approx, &p) < 2.0 * ts, "W/Ts at Ts = {ts}");
    }
}

#[test]
fn monte_carlo_simulation_agrees_within_its_statistical_error() {
    // Exact discrete simulation of the oscillator driven by white noise (intensity W): the sample
    // variance of x over 400 000 steps, with a standard error from 40 batch means.
    let (w, z, intensity, ts) = (2.0, 0.3, 1.5, 0.05);
    let sys = oscillator(w, z);
    let exact = covar(&sys, mat(&[&[intensity]]).as_ref()).unwrap().state;
    let noise = sampled_noise(&sys, mat(&[&[intensity]]).as_ref(), ts).unwrap();
    let (q, ad) = (noise.qd, noise.ad);
    let l11 = q[(0, 0)].sqrt();
    let l21 = q[(1, 0)] / l11;
    let l22 = (q[(1, 1)] - l21 * l21).sqrt();
    let mut rng = Rng::new(20261213);
    let (steps, batches) = (400_000usize, 40usize);
    let (mut x0, mut x1) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let (e0, e1) = (rng.normal(), rng.normal());
        (x0, x1) = (
            ad[(0, 0)] * x0 + ad[(0, 1)] * x1 + l11 * e0,
            ad[(1, 0)] * x0 + ad[(1, 1)] * x1 + l21 * e0 + l22 * e1,
        );
    }
    let mut batch = vec![0.0f64; batches];
    for k in 0..steps {
        let slot = k * batches / steps;
        let (e0, e1) = (rng.normal(), rng.normal());
        (x0, x1) = (
            ad[(0, 0)] * x0 + ad[(0, 1)] * x1 + l11 * e0,
            ad[(1, 0)] * x0 + ad[(1, 1)] * x1 + l21 * e0 + l22 * e1,
        );
        batch[slot] += x0 * x0 / (steps / batches) as f64;
    }
    let mean = batch.iter().sum::<f64>() / batches as f64;
    let var = batch.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
    let standard_error = (var / batches as f64).sqrt();
    let want = exact[(0, 0)];
    assert!(
        (mean - want).abs() <= 4.0 * standard_error,
        "simulated {mean:.5} vs exact {want:.5} ± {standard_error:.5}"
    );
    assert!(
        standard_error < 0.05 * want,
        "run too short to be a check: se {standard_error}"
    );
}
