//! Property tests across module boundaries (seeded, bounded): discretisation, covariance, LQR and
//! lqrd agree with each other's limits, and random bad input is always an `Err`, never a panic.

mod common;
use common::Rng;
use faer::Mat;
use lqcontrol::{c2d, covar, lqr, lqrd, Discretization, QuadraticCost, StateSpace};
use proptest::prelude::*;

/// A random stable continuous system (spectral abscissa −shift) with n states and m inputs.
fn stable_system(seed: u64, n: usize, m: usize, shift: f64) -> StateSpace {
    let mut rng = Rng::new(seed);
    let a = rng.matrix(n, n);
    let abscissa = lqcontrol::linalg::schur::real_schur(a.as_ref())
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::MIN, f64::max);
    let a = Mat::from_fn(n, n, |i, j| {
        a[(i, j)] - if i == j { abscissa + shift } else { 0.0 }
    });
    let b = rng.matrix(n, m);
    let c = rng.matrix(2, n);
    StateSpace::continuous(
        a.as_ref(),
        b.as_ref(),
        c.as_ref(),
        Mat::<f64>::zeros(2, m).as_ref(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(common::proptest_config(24))]

    #[test]
    fn zoh_maps_poles_to_their_exponentials(seed in any::<u64>(), n in 1usize..7, ts in 0.001f64..0.5) {
        let sys = stable_system(seed, n, 1, 0.2);
        let d = c2d(&sys, ts, Discretization::Zoh).unwrap();
        let mut want: Vec<_> = sys.poles().unwrap().iter().map(|l| (l * ts).exp()).collect();
        let mut got = d.poles().unwrap();
        let key = |z: &num_complex::Complex64| (z.re, z.im);
        want.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        got.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        for (g, w) in got.iter().zip(want.iter()) {
            prop_assert!((g - w).norm() <= 1e-9 * (1.0 + w.norm()), "{g} vs {w}");
        }
    }

    #[test]
    fn continuous_covariance_is_the_limit_of_the_sampled_one(seed in any::<u64>(), n in 1usize..6) {
        // The ZOH system driven by discrete noise of intensity W/Ts tends to the continuous
        // covariance as Ts → 0, with an O(Ts) error.
        let sys = stable_system(seed, n, 1, 0.5);
        let w = faer::mat![[1.3]];
        let p = covar(&sys, w.as_ref()).unwrap().state;
        let scale = lqcontrol::linalg::schur::real_schur(sys.a()).unwrap().eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max);
        let mut last = f64::INFINITY;
        for k in 1..=3 {
            let ts = 0.1 / scale / 10f64.powi(k);
            let d = c2d(&sys, ts, Discretization::Zoh).unwrap();
            let pd = covar(&d, faer::mat![[1.3 / ts]].as_ref()).unwrap().state;
            let err = common::rel_err(&pd, &p);
            prop_assert!(err < last || err < 1e-9, "Ts = {ts}: {err:e} after {last:e}");
            last = err;
        }
        prop_assert!(last < 1e-2, "{last:e}");
    }

    #[test]
    fn lqrd_tends_to_lqr(seed in any::<u64>(), n in 1usize..6) {
        let sys = stable_system(seed, n, 1, -0.5); // some unstable modes
        let q = Mat::<f64>::identity(n, n);
        let cost = QuadraticCost::new(q.as_ref(), faer::mat![[1.0]].as_ref()).unwrap();
        let Ok(k) = lqr(&sys, &cost).map(|d| d.k) else { return Ok(()) };
        let scale = lqcontrol::linalg::schur::real_schur(sys.a()).unwrap().eigenvalues().iter().map(|l| l.norm()).fold(1.0, f64::max);
        let ts = 1e-4 / scale;
        let d = lqrd(&sys, &cost, ts).unwrap();
        prop_assert!(common::rel_err(&d.k, &k) < 1e-2, "{:e}", common::rel_err(&d.k, &k));
        prop_assert!(d.poles.iter().all(|z| z.norm() < 1.0));
    }

    #[test]
    fn random_bad_input_never_panics(seed in any::<u64>(), n in 1usize..5, kind in 0usize..8) {
        let mut rng = Rng::new(seed);
        let mut a = rng.matrix(n, n);
        let mut b = rng.matrix(n, 1);
        let c = rng.matrix(1, n);
        let d = Mat::<f64>::zeros(1, 1);
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][(seed % 3) as usize];
        match kind {
            0 => a[(0, n - 1)] = bad,
            1 => b[(n - 1, 0)] = bad,
            _ => {}
        }
        let sys = StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref());
        if kind < 2 {
            prop_assert!(sys.is_err());
            return Ok(());
        }
        let sys = sys.unwrap();
        let w = match kind {
            2 => faer::mat![[-1.0]],
            3 => faer::mat![[bad]],
            _ => faer::mat![[1.0]],
        };
        let ts = match kind { 4 => -1e-3, 5 => bad, _ => 1e-2 };
        let wrong = Mat::<f64>::identity(n + 1, n + 1);
        // Whatever the outcome, no call may panic; malformed input must be an Err.
        let r_covar = covar(&sys, w.as_ref());
        let r_c2d = c2d(&sys, ts, Discretization::Zoh);
        let r_cost = QuadraticCost::new(wrong.as_ref(), faer::mat![[1.0]].as_ref()).map(|cost| lqr(&sys, &cost));
        let r_lqrd = QuadraticCost::new(Mat::<f64>::identity(n, n).as_ref(), faer::mat![[1.0]].as_ref()).map(|cost| lqrd(&sys, &cost, ts));
        if kind == 2 || kind == 3 { prop_assert!(r_covar.is_err()); }
        if kind == 4 || kind == 5 {
            prop_assert!(r_c2d.is_err());
            prop_assert!(matches!(r_lqrd, Ok(Err(_))));
        }
        prop_assert!(matches!(r_cost, Ok(Err(_))), "a 1-state-larger Q must not fit");
        let _ = sys.freqresp(&[bad, 1.0]);
        let _ = sys.with_state_feedback(Mat::<f64>::zeros(1, n + 1).as_ref(), 0..1);
        prop_assert!(sys.select_inputs(&[3]).is_err());
    }
}
