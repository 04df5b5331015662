//! The truck-seat module: the reproduction of the published gains, the model's conventions, the
//! rms evaluation and the trade-off, and bad parameters.

mod common;

use faer::Mat;
use lqcontrol::truck_seat::{
    band_rms_from_psd, output, Actuator, FloorFilter, Sampling, Seat, Weights, PUBLISHED_GAINS,
};
use lqcontrol::{covar, Error};

fn fitted() -> Seat {
    Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap()
}

fn calibrated() -> Seat {
    let s = fitted();
    s.with_floor(s.floor.with_floor_rms(1.158, 0.0..20.0).unwrap())
        .unwrap()
}

fn worst(gains: [f64; 6]) -> f64 {
    gains
        .iter()
        .zip(PUBLISHED_GAINS)
        .map(|(f, p)| ((f - p / 1000.0) / (p / 1000.0)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn fitted_actuator_reproduces_all_six_published_gains() {
    let design = fitted()
        .design(&Weights::paper(), Sampling::Zoh { ts: 1e-3 })
        .unwrap();
    for (j, (f, p)) in design.gains().iter().zip(PUBLISHED_GAINS).enumerate() {
        let rel = (f - p / 1000.0) / (p / 1000.0);
        assert!(
            rel.abs() <= 5e-4,
            "f{}: {f} vs {} (rel {rel:e})",
            j + 1,
            p / 1000.0
        );
    }
    assert!(design.residual < 1e-14);
    assert!(design.poles.iter().all(|z| z.norm() < 1.0));
    assert!((design.gains_millivolt()[0] - 16842.6).abs() < 1.0);
}

#[test]
fn table1_actuator_does_not_reproduce_the_gains() {
    let printed = Seat::table1()
        .design(&Weights::paper(), Sampling::Continuous)
        .unwrap();
    assert!(
        worst(printed.gains()) > 10.0,
        "printed actuator, continuous: {:?}",
        printed.gains()
    );
    for ts in [1e-4, 2e-4] {
        let d = Seat::table1()
            .design(&Weights::paper(), Sampling::Zoh { ts })
            .unwrap();
        assert!(worst(d.gains()) > 0.95, "printed actuator at Ts = {ts}");
    }
    // From ~0.35 ms the printed (unstable, +3.27e4 rad/s) plant grows so much within a sample
    // (e^{16} at 0.5 ms, e^{32.7} at 1 ms) that the sampled weights cancel below their rounding:
    // ε-sized perturbations of the sampled data move the closed loop by 2·10⁻³ at 0.5 ms and
    // make the DARE unsolvable at 1 ms (tests/lqrd.rs,
    // `sample_times_whose_data_do_not_determine_the_controller_are_refused`). lqrd refuses
    // those sample times rather than return a gain the data do not determine (before, 1 ms gave
    // a gain reproducible to 10⁻¹³ or an `EigenvalueOnBoundary`, depending on Ts to 10⁻¹²).
    for ts in [
        5e-4,
        1e-3,
        1e-3 * (1.0 + 1e-12),
        1e-3 * (1.0 - 1e-12),
        1e-3 * (1.0 + 1e-9),
    ] {
        let err = Seat::table1()
            .design(&Weights::paper(), Sampling::Zoh { ts })
            .unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { name: "ts", .. }),
            "Ts = {ts}: {err}"
        );
    }
    let physical = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())
        .unwrap();
    for ts in [1e-4, 1e-3, 1e-2] {
        let d = physical
            .design(&Weights::paper(), Sampling::Zoh { ts })
            .unwrap();
        assert!(worst(d.gains()) > 0.95, "b > 0 at Ts = {ts}");
    }
}

#[test]
fn model_matches_the_paper_equations() {
    let seat = Seat::table1();
    assert!((seat.suspension_frequency_hz() - 2.573).abs() < 1e-3);
    assert!((seat.cushion_frequency_hz() - 5.400).abs() < 1e-3);
    let plant = seat.augmented_plant().unwrap();
    assert_eq!(
        (plant.n_states(), plant.n_inputs(), plant.n_outputs()),
        (6, 2, 7)
    );
    // The printed actuator has a pole near +3.27e4 rad/s, the physical sign one near −3.31e4.
    let p = plant.poles().unwrap();
    assert!(p.iter().any(|l| (l.re - 3.27e4).abs() < 0.01e4));
    let q = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())
        .unwrap()
        .augmented_plant()
        .unwrap()
        .poles()
        .unwrap();
    assert!(q.iter().any(|l| (l.re + 3.31e4).abs() < 0.01e4));
    // Eq. 5: the force output equals −(ẏ1 − ż)/b + (a/b) v.
    let act = seat.actuator;
    let c = plant.c();
    let d = plant.d();
    assert!(
        (c[(output::FORCE, 2)] + 1.0 / act.b).abs() < 1e-6
            && (c[(output::FORCE, 5)] - 1.0 / act.b).abs() < 1e-6
    );
    assert!((d[(output::FORCE, 0)] - act.a / act.b).abs() < 1e-6);
    assert_eq!(act.force(0.1, 0.0), -0.1 / act.b);
    // Floor filter eq. 8: z̈/w = s²/(s² + 2ζωs + ω²) → 1 at high frequency, 0 at dc.
    let f = seat.floor_filter().unwrap();
    let h = f.freqresp(&[1e4]).unwrap();
    assert!((h[0][(2, 0)].re - 1.0).abs() < 1e-5);
    // Passive: no motor damping, force and voltage identically zero.
    let passive = seat.passive_plant().unwrap();
    assert_eq!(passive.c()[(output::FORCE, 2)], 0.0);
    assert!(passive.is_stable().unwrap());
}

#[test]
fn weights_build_eq_13() {
    let cost = Weights::paper().cost().unwrap();
    let q = cost.q();
    // q1 (y1 − z)² + q3 ẏ1² + q4 ẏ2² + q5 y1² + q6 y2² with q2 = 0.
    assert_eq!(q[(0, 0)], 1e5 + 1e2);
    assert_eq!(q[(0, 4)], -1e5);
    assert_eq!(q[(4, 4)], 1e5);
    assert_eq!(q[(2, 2)], 1e6);
    assert_eq!(q[(3, 3)], 1e3);
    assert_eq!(q[(1, 1)], 1e2);
    assert_eq!(cost.r()[(0, 0)], 10f64.powf(1.5));
}

#[test]
fn floor_calibration_and_rms_report() {
    // Table 1's W gives ≈ 0.115 m/s² over 0–20 Hz, not 1.158.
    let w_rms = FloorFilter::table1().band_rms(0.0..20.0).unwrap();
    assert!((w_rms - 0.115).abs() < 0.001, "{w_rms}");
    let seat = calibrated();
    assert!((seat.floor.band_rms(0.0..20.0).unwrap() - 1.158).abs() < 1e-12);
    let design = seat
        .design(&Weights::paper(), Sampling::Zoh { ts: 1e-3 })
        .unwrap();
    let report = seat.rms_report(&design).unwrap();
    // Without actuator ≈ 1 m/s² at the hip (paper); the controller needs ≈ 1 V (paper: 1.0 V).
    assert!((report.passive.hip_accel - 1.0886).abs() < 1e-3);
    assert!((report.active.voltage - 0.978).abs() < 2e-3);
    // Convention-free ratio (REPRODUCTION.md: ≈ 0.9 V per m/s² of passive hip rms).
    assert!((report.active.voltage / report.passive.hip_accel - 0.898).abs() < 0.005);
    // The linear model predicts a much larger reduction than the experiment's 0.5 m/s².
    assert!(report.active.hip_accel < 0.1);
    assert_eq!(report.passive.voltage, 0.0);
    let avg = report.active_intersample.unwrap();
    // Voltage is held: its average over the interval equals its value at the samples.
    assert!((avg.voltage - report.active.voltage).abs() < 1e-9 * report.active.voltage);
    // Installed but off: the motor's damping 1/b ≈ 6.5e4 N s/m nearly locks the suspension.
    assert!(report.installed_off.stroke < 0.1 * report.passive.stroke);
}

#[test]
fn continuous_rms_is_consistent_with_the_spectra() {
    // Band-limited integral of the PSD over 0–40 Hz against the exact (Lyapunov) variance.
    let seat = calibrated();
    let design = seat
        .design(&Weights::paper(), Sampling::Continuous)
        .unwrap();
    let freqs: Vec<f64> = (0..=16000).map(|k| k as f64 * 0.0025).collect();
    let spectra = seat.spectra(&design, &freqs).unwrap();
    let report = seat.rms_report(&design).unwrap();
    let band = band_rms_from_psd(&freqs, &spectra.hip_passive, 0.0..40.0).unwrap();
    assert!(
        (band - report.passive.hip_accel).abs() < 0.01 * report.passive.hip_accel,
        "{band} vs {}",
        report.passive.hip_accel
    );
    let closed = seat
        .augmented_plant()
        .unwrap()
        .with_state_feedback(design.k.as_ref(), 0..1)
        .unwrap();
    let exact = covar(
        &closed,
        Mat::from_fn(1, 1, |_, _| seat.floor.intensity).as_ref(),
    )
    .unwrap();
    assert_eq!(exact.output_rms()[output::FLOOR_ACCEL], f64::INFINITY);
    assert!((exact.output_rms()[output::HIP_ACCEL] - report.active.hip_accel).abs() < 1e-12);
}

#[test]
fn tradeoff_follows_fig_7() {
    let seat = calibrated();
    let r: Vec<f64> = (0..=8).map(|k| 10f64.powf(1.5 + 0.25 * k as f64)).collect();
    let sweep = seat
        .tradeoff(&Weights::paper(), Sampling::Zoh { ts: 1e-3 }, &r)
        .unwrap();
    for w in sweep.windows(2) {
        assert!(w[1].voltage < w[0].voltage);
        assert!(w[1].hip_accel > w[0].hip_accel);
        assert!(w[1].stroke < w[0].stroke);
    }
}

#[test]
fn bad_parameters_are_errors() {
    let mut s = Seat::table1();
    s.m1 = -15.0;
    assert!(matches!(
        s.augmented_plant(),
        Err(Error::InvalidParameter { name: "m1", .. })
    ));
    let mut s = Seat::table1();
    s.k2 = f64::NAN;
    assert!(matches!(
        s.design(&Weights::paper(), Sampling::Continuous),
        Err(Error::InvalidParameter { name: "k2", .. })
    ));
    let mut s = Seat::table1();
    s.c1 = 0.0;
    assert!(s.plant().is_err());
    assert!(Seat::table1()
        .with_actuator(Actuator { a: -0.05, b: 0.0 })
        .is_err());
    assert!(Seat::table1()
        .with_actuator(Actuator {
            a: f64::INFINITY,
            b: 1e-5
        })
        .is_err());
    assert!(matches!(
        fitted().design(&Weights::paper().with_r(0.0), Sampling::Continuous),
        Err(Error::InvalidParameter { name: "r", .. })
    ));
    assert!(matches!(
        fitted().design(&Weights::paper().with_r(-1.0), Sampling::Continuous),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        fitted().design(&Weights::paper(), Sampling::Zoh { ts: 0.0 }),
        Err(Error::InvalidParameter { name: "ts", .. })
    ));
    let mut w = Weights::paper();
    w.q[2] = -1.0;
    assert!(w.cost().is_err());
    assert!(FloorFilter::table1()
        .with_floor_rms(-1.0, 0.0..20.0)
        .is_err());
    assert!(FloorFilter::table1().band_rms(20.0..10.0).is_err());
    assert!(Seat::table1()
        .with_floor(FloorFilter {
            omega: 0.0,
            zeta: 0.15,
            intensity: 1.0
        })
        .is_err());
    // The printed actuator installed but off is unstable: the rms report is an error, not NaN.
    let d = Seat::table1()
        .design(&Weights::paper(), Sampling::Continuous)
        .unwrap();
    assert!(matches!(
        Seat::table1().rms_report(&d),
        Err(Error::Unstable { .. })
    ));
}

/// The floor filter's band rms against 40-digit quadrature (`tests/data/floor_band_rms.py`)
/// for damping down to ζ = 10⁻⁵, where the resonance peak (height ~1/(4ζ²), width ~ζω_f)
/// carries almost all of the variance: rms ≈ √(Φω_f/(4ζ)) = 587.8 for ζ = 10⁻⁵, Φ = 1.
/// Fixed panels (400 Gauss–Legendre panels over 0–20 Hz, the previous rule) were 2 % off at
/// ζ = 0.001.
#[test]
fn floor_band_rms_is_accurate_for_light_damping() {
    let reference = common::read_reference("floor_band_rms.txt");
    for zeta in ["0.15", "0.01", "0.001", "1e-5"] {
        // Φ = W/2 = 1.
        let floor = FloorFilter::from_psd_level(13.82, zeta.parse().unwrap(), 2.0);
        for (lo, hi) in [("0", "20"), ("1", "2.5"), ("2.5", "40")] {
            let band = lo.parse::<f64>().unwrap()..hi.parse::<f64>().unwrap();
            let rms = floor.band_rms(band).unwrap();
            let exact = reference[&format!("zeta_{zeta}_band_{lo}_{hi}")][(0, 0)];
            let error = (rms - exact).abs() / exact;
            assert!(
                error < 1e-13,
                "ζ = {zeta}, {lo}–{hi} Hz: {rms} vs {exact} ({error:.1e})"
            );
        }
    }
    // The fields are public: an invalid filter is refused, not integrated.
    let undamped = FloorFilter::from_psd_level(13.82, 0.0, 2.0);
    assert!(undamped.band_rms(0.0..20.0).is_err());
}
