//! The run-time controller in the simulated sampled-data loop: agreement with the exact linear
//! prediction when no limit is active, the limits' effect on a rougher floor, and bad samples.

use lqcontrol::simulate::GaussianSource;
use lqcontrol::truck_seat::{
    Accelerations, Actuator, Controller, Limits, Sampling, Seat, Weights, DEFAULT_ANTI_ALIAS_HZ,
    DEFAULT_CORNER_HZ,
};

const TS: f64 = 1e-3;
const CORNER_HZ: f64 = DEFAULT_CORNER_HZ;
const ANTI_ALIAS_HZ: f64 = DEFAULT_ANTI_ALIAS_HZ;

fn seat() -> Seat {
    let s = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    s.with_floor(s.floor.with_floor_rms(1.158, 0.0..20.0).unwrap())
        .unwrap()
}

fn gains(seat: &Seat) -> [f64; 6] {
    seat.design(&Weights::paper(), Sampling::Zoh { ts: TS })
        .unwrap()
        .gains()
}

/// Batch means: (mean of x², its standard error) over `batches` equal batches.
fn mean_square_with_error(x: &[f64], batches: usize) -> (f64, f64) {
    let per = x.len() / batches;
    let means: Vec<f64> = (0..batches)
        .map(|b| x[b * per..(b + 1) * per].iter().map(|v| v * v).sum::<f64>() / per as f64)
        .collect();
    let mean = means.iter().sum::<f64>() / batches as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
    (mean, (var / batches as f64).sqrt())
}

#[test]
fn linear_loop_simulation_agrees_with_the_covariance_prediction() {
    let seat = seat();
    let f = gains(&seat);
    let sensors = seat.sensor_loop(TS, ANTI_ALIAS_HZ).unwrap();
    let predicted = sensors.predicted_rms(f, CORNER_HZ).unwrap();
    let mut controller = Controller::new(f, TS, seat.actuator, Limits::none(), CORNER_HZ).unwrap();
    let run = sensors
        .simulate(
            &mut controller,
            400_000,
            20_000,
            1.0,
            &mut GaussianSource::new(7),
        )
        .unwrap();
    assert_eq!(run.force_limited + run.voltage_limited + run.guard_off, 0.0);
    for (name, series, want) in [
        ("hip", &run.hip_accel, predicted.hip_accel),
        ("stroke", &run.stroke, predicted.stroke),
        ("voltage", &run.voltage, predicted.voltage),
    ] {
        let (ms, se) = mean_square_with_error(series, 40);
        let want2 = want * want;
        assert!(
            (ms - want2).abs() <= 4.0 * se,
            "{name}: simulated {ms:e} vs predicted {want2:e} ± {se:e}"
        );
        assert!(se < 0.1 * want2, "{name}: run too short to check ({se:e})");
    }
    // Measuring the states through accelerometers and leaky integrators costs performance against
    // the ideal state feedback of the design (docs/truck_seat.md): the hip rms about triples
    // (0.055 → 0.18 m/s²) while the voltage stays within 5 %.
    let ideal = seat
        .rms_report(
            &seat
                .design(&Weights::paper(), Sampling::Zoh { ts: TS })
                .unwrap(),
        )
        .unwrap()
        .active;
    assert!(
        (predicted.voltage / ideal.voltage - 1.0).abs() < 0.05,
        "{} vs {}",
        predicted.voltage,
        ideal.voltage
    );
    assert!(
        predicted.hip_accel > ideal.hip_accel && predicted.hip_accel < 0.5,
        "{} vs {}",
        predicted.hip_accel,
        ideal.hip_accel
    );
}

#[test]
fn limits_engage_on_a_rough_floor() {
    let seat = seat();
    let f = gains(&seat);
    let sensors = seat.sensor_loop(TS, ANTI_ALIAS_HZ).unwrap();
    let mut previous_stroke = 0.0;
    for scale in [1.0, 3.0, 10.0] {
        let mut controller =
            Controller::new(f, TS, seat.actuator, Limits::paper(), CORNER_HZ).unwrap();
        let run = sensors
            .simulate(
                &mut controller,
                60_000,
                5_000,
                scale,
                &mut GaussianSource::new(11),
            )
            .unwrap();
        assert!(run.voltage.iter().all(|v| v.abs() <= 10.0 + 1e-12));
        assert!(run.rms.stroke > previous_stroke);
        previous_stroke = run.rms.stroke;
        if scale == 10.0 {
            assert!(
                run.force_limited > 0.1,
                "force limit should engage at ×10: {}",
                run.force_limited
            );
        }
    }
}

#[test]
fn bad_samples_switch_the_actuator_off_without_corrupting_the_state() {
    let seat = seat();
    let mut c =
        Controller::new(gains(&seat), TS, seat.actuator, Limits::paper(), CORNER_HZ).unwrap();
    for _ in 0..10 {
        c.step(Accelerations {
            hip: 0.3,
            seat: 0.2,
            floor: 0.1,
        });
    }
    let before = c.state_estimate();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            c.step(Accelerations {
                hip: 0.0,
                seat: bad,
                floor: 0.0
            }),
            0.0
        );
        assert!(c.status().fault);
        assert_eq!(c.state_estimate(), before);
    }
    assert!(!c
        .step(Accelerations {
            hip: 0.3,
            seat: 0.2,
            floor: 0.1
        })
        .is_nan());
    assert!(!c.status().fault);
    // Invalid construction is an error.
    assert!(Controller::new([f64::NAN; 6], TS, seat.actuator, Limits::paper(), CORNER_HZ).is_err());
    assert!(Controller::new([0.0; 6], 0.0, seat.actuator, Limits::paper(), CORNER_HZ).is_err());
    assert!(Controller::new([0.0; 6], TS, seat.actuator, Limits::paper(), -1.0).is_err());
    let mut l = Limits::paper();
    l.stroke_rearm = 2.0 * l.stroke_guard;
    assert!(Controller::new([0.0; 6], TS, seat.actuator, l, CORNER_HZ).is_err());
    assert!(seat.sensor_loop(TS, 0.0).is_err());
}

#[test]
fn stroke_guard_switches_off_and_rearms_with_hysteresis() {
    let seat = seat();
    let mut c = Controller::new(
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        TS,
        seat.actuator,
        Limits::paper(),
        CORNER_HZ,
    )
    .unwrap();
    // A sustained seat-frame acceleration drives the estimated stroke y₁ − z beyond the guard.
    let mut k = 0;
    while !c.status().guard_off {
        c.step(Accelerations {
            hip: 0.0,
            seat: 5.0,
            floor: 0.0,
        });
        k += 1;
        assert!(k < 10_000, "guard never engaged");
    }
    assert_eq!(
        c.step(Accelerations {
            hip: 0.0,
            seat: 0.0,
            floor: 0.0
        }),
        0.0
    );
    // It re-arms only once the (leaky) estimate has decayed below the re-arm level.
    let mut k = 0;
    while c.status().guard_off {
        c.step(Accelerations {
            hip: 0.0,
            seat: 0.0,
            floor: 0.0,
        });
        k += 1;
        assert!(k < 200_000, "guard never re-armed");
    }
    let y = c.state_estimate();
    assert!((y[0] - y[4]).abs() < Limits::paper().stroke_rearm);
}
