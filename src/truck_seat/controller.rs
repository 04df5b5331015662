//! The paper's digital controller (Fig. 1) as a run-time component: every Ts it reads three
//! accelerometers (hip point ÿ₂, seat frame ÿ₁, cab floor z̈), integrates them to the state
//! variables, and drives the servomotor with v = −F ŷ, within a voltage limit, a force limit
//! checked through the motor model (eq. 5) and a stroke guard.
//!
//! # Design choices (numbers in `docs/truck_seat.md`)
//! * **Band-limited integration.** A pure double integrator drifts without bound on sensor
//!   offset and low-frequency noise. Each accelerometer feeds two leaky integrators,
//!   velocity = a/(s + ω_c), displacement = velocity/(s + ω_c), with ω_c = 2π·f_c, discretised
//!   exactly for a held input (ZOH). Each stage leads the ideal integrator's phase by
//!   atan(f_c/f) and has the gain 1/√(1 + (f_c/f)²): for the default f_c =
//!   [`DEFAULT_CORNER_HZ`] = 0.5 Hz that is 14.0° and 0.970 at 2 Hz (displacement: 28.1°, 0.941),
//!   3.6° and 0.998 at 8 Hz (7.2°, 0.996). A lower corner estimates the displacements better in
//!   the 2–8 Hz band but lets the loop wander at low frequency: with 50 Hz anti-alias filters the
//!   exact prediction gives a stroke of 25.7 mm rms at f_c = 0.1 Hz, 9.6 mm at 0.3 Hz and 6.5 mm
//!   at 0.5 Hz (table in `docs/truck_seat.md`).
//! * **Timing.** The sample aₖ taken at tₖ updates the integrators (held over the preceding
//!   interval) and vₖ = −F ŷₖ is applied at once and held until tₖ₊₁ — the timing `lqrd`
//!   assumes.
//! * **Limits.** |v| ≤ v_max; the force u = −(ẏ₁ − ż)/b + (a/b)v of eq. 5, with the estimated
//!   relative velocity, is kept within ±u_max by clipping v; the actuator is switched off (v = 0)
//!   when the estimated stroke |y₁ − z| exceeds the guard, and back on below the re-arm level
//!   (hysteresis) — the paper's "for very rough road the actuator should be deactivated".
//! * **Faults.** A non-finite sample switches the actuator off for that step, leaves the
//!   integrators untouched and raises [`Status::fault`]. `step` never panics and never allocates.

use super::params::Actuator;
use crate::error::{Error, Result};
use crate::{c2d, Discretization, StateSpace};

/// The integrators' default corner frequency, Hz (see the module docs for its effect).
pub const DEFAULT_CORNER_HZ: f64 = 0.5;

/// One sample of the three accelerometers, m/s².
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Accelerations {
    /// Hip point ÿ₂.
    pub hip: f64,
    /// Seat frame ÿ₁.
    pub seat: f64,
    /// Cab floor z̈.
    pub floor: f64,
}

/// Limits of the actuator and the suspension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest |v|, V.
    pub voltage: f64,
    /// Largest |u| (eq. 5), N.
    pub force: f64,
    /// Estimated |y₁ − z| above which the actuator is switched off, m.
    pub stroke_guard: f64,
    /// Estimated |y₁ − z| below which it is switched on again, m.
    pub stroke_rearm: f64,
}

impl Limits {
    /// The paper's actuator: control force 200 N, stroke ±37.5 mm (guard at 80 %, re-arm at
    /// 50 %); the voltage limit of 10 V is an assumption (the paper gives none).
    pub fn paper() -> Self {
        Self {
            voltage: 10.0,
            force: 200.0,
            stroke_guard: 0.8 * 0.0375,
            stroke_rearm: 0.5 * 0.0375,
        }
    }

    /// No limits at all: the controller is then exactly linear.
    pub fn none() -> Self {
        Self {
            voltage: f64::INFINITY,
            force: f64::INFINITY,
            stroke_guard: f64::INFINITY,
            stroke_rearm: f64::INFINITY,
        }
    }

    fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("limits.voltage", self.voltage),
            ("limits.force", self.force),
            ("limits.stroke_guard", self.stroke_guard),
        ] {
            if !(v > 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v,
                    requirement: "must be > 0 (∞ for no limit)",
                });
            }
        }
        if !(self.stroke_rearm > 0.0 && self.stroke_rearm <= self.stroke_guard) {
            return Err(Error::InvalidParameter {
                name: "limits.stroke_rearm",
                value: self.stroke_rearm,
                requirement: "must satisfy 0 < stroke_rearm ≤ stroke_guard",
            });
        }
        Ok(())
    }
}

/// What the controller did at the last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Status {
    /// The actuator is switched off by the stroke guard.
    pub guard_off: bool,
    /// The voltage limit clipped v.
    pub voltage_limited: bool,
    /// The force limit clipped v.
    pub force_limited: bool,
    /// The last sample was not finite: v = 0 was output and the integrators were not updated.
    pub fault: bool,
}

/// The discretised leaky double integrator of one accelerometer: state [velocity, displacement].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Integrator {
    pub phi: [[f64; 2]; 2],
    pub gamma: [f64; 2],
}

impl Integrator {
    /// Exact ZOH discretisation of [v̇; ẋ] = [[−ω, 0], [1, −ω]] [v; x] + [1; 0] a.
    pub(crate) fn new(corner_hz: f64, ts: f64) -> Result<Self> {
        let w = 2.0 * std::f64::consts::PI * corner_hz;
        let a = faer::mat![[-w, 0.0], [1.0, -w]];
        let b = faer::mat![[1.0], [0.0]];
        let c = faer::mat![[1.0, 0.0]];
        let d = faer::mat![[0.0]];
        let sys = c2d(
            &StateSpace::continuous(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())?,
            ts,
            Discretization::Zoh,
        )?;
        Ok(Self {
            phi: [
                [sys.a()[(0, 0)], sys.a()[(0, 1)]],
                [sys.a()[(1, 0)], sys.a()[(1, 1)]],
            ],
            gamma: [sys.b()[(0, 0)], sys.b()[(1, 0)]],
        })
    }

    #[inline]
    fn update(&self, s: &mut [f64; 2], a: f64) {
        let v = self.phi[0][0] * s[0] + self.phi[0][1] * s[1] + self.gamma[0] * a;
        let x = self.phi[1][0] * s[0] + self.phi[1][1] * s[1] + self.gamma[1] * a;
        *s = [v, x];
    }
}

/// The run-time controller: gains in, volts out (usable without the design code).
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    gains: [f64; 6],
    actuator: Actuator,
    limits: Limits,
    integrator: Integrator,
    /// [velocity, displacement] of hip, seat frame, floor.
    hip: [f64; 2],
    seat: [f64; 2],
    floor: [f64; 2],
    status: Status,
}

impl Controller {
    /// A controller with gains F = [f₁ … f₆] (V/m, V/(m/s), on y = [y₁, y₂, ẏ₁, ẏ₂, z, ż]), sample
    /// time `ts`, the actuator model used for the force limit, the limits, and the integrators'
    /// corner frequency `corner_hz` ([`DEFAULT_CORNER_HZ`], see the module docs).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for non-finite gains, `ts` not finite and > 0, a corner not
    /// finite and > 0, or invalid limits or actuator constants.
    ///
    /// # Example
    /// ```
    /// use lqcontrol::truck_seat::{Accelerations, Actuator, Controller, Limits, DEFAULT_CORNER_HZ};
    /// let f = [16.84, -18.23, -2.706, -0.2216, -3.744, -18.79];
    /// let mut c = Controller::new(f, 1e-3, Actuator::fitted_to_published_gains(), Limits::paper(), DEFAULT_CORNER_HZ).unwrap();
    /// let v = c.step(Accelerations { hip: 0.1, seat: 0.2, floor: 0.3 });
    /// assert!(v.is_finite() && v.abs() <= 10.0);
    /// // A broken sensor: the actuator is switched off and the fault reported.
    /// assert_eq!(c.step(Accelerations { hip: f64::NAN, seat: 0.0, floor: 0.0 }), 0.0);
    /// assert!(c.status().fault);
    /// ```
    pub fn new(
        gains: [f64; 6],
        ts: f64,
        actuator: Actuator,
        limits: Limits,
        corner_hz: f64,
    ) -> Result<Self> {
        if let Some(&g) = gains.iter().find(|g| !g.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "gains",
                value: g,
                requirement: "must be finite",
            });
        }
        if !(corner_hz.is_finite() && corner_hz > 0.0) {
            return Err(Error::InvalidParameter {
                name: "corner_hz",
                value: corner_hz,
                requirement: "must be finite and > 0",
            });
        }
        crate::lti::check_sample_time(ts)?;
        limits.validate()?;
        super::Seat::table1().with_actuator(actuator)?;
        Ok(Self {
            gains,
            actuator,
            limits,
            integrator: Integrator::new(corner_hz, ts)?,
            hip: [0.0; 2],
            seat: [0.0; 2],
            floor: [0.0; 2],
            status: Status::default(),
        })
    }

    /// The state estimate ŷ = [y₁, y₂, ẏ₁, ẏ₂, z, ż] from the integrators.
    pub fn state_estimate(&self) -> [f64; 6] {
        [
            self.seat[1],
            self.hip[1],
            self.seat[0],
            self.hip[0],
            self.floor[1],
            self.floor[0],
        ]
    }

    /// What the last step did.
    pub fn status(&self) -> Status {
        self.status
    }

    /// Resets the integrators and the guard.
    pub fn reset(&mut self) {
        self.hip = [0.0; 2];
        self.seat = [0.0; 2];
        self.floor = [0.0; 2];
        self.status = Status::default();
    }

    /// One control period: integrate the new accelerations, then v = −F ŷ within the limits.
    /// Returns the voltage to hold until the next sample.
    pub fn step(&mut self, a: Accelerations) -> f64 {
        let guard_was_off = self.status.guard_off;
        self.status = Status {
            guard_off: guard_was_off,
            ..Status::default()
        };
        if !(a.hip.is_finite() && a.seat.is_finite() && a.floor.is_finite()) {
            self.status.fault = true;
            return 0.0;
        }
        self.integrator.update(&mut self.hip, a.hip);
        self.integrator.update(&mut self.seat, a.seat);
        self.integrator.update(&mut self.floor, a.floor);
        let y = self.state_estimate();
        let stroke = (y[0] - y[4]).abs();
        if stroke > self.limits.stroke_guard {
            self.status.guard_off = true;
        } else if stroke < self.limits.stroke_rearm {
            self.status.guard_off = false;
        }
        if self.status.guard_off {
            return 0.0;
        }
        let mut v = -(0..6).map(|i| self.gains[i] * y[i]).sum::<f64>();
        if v.abs() > self.limits.voltage {
            v = v.signum() * self.limits.voltage;
            self.status.voltage_limited = true;
        }
        // Eq. 5: u = (−(ẏ₁ − ż) + a v)/b; keep |u| ≤ u_max by clipping v.
        let relative_velocity = y[2] - y[5];
        let force = self.actuator.force(relative_velocity, v);
        if force.abs() > self.limits.force {
            let target = force.signum() * self.limits.force;
            let clipped = (target * self.actuator.b + relative_velocity) / self.actuator.a;
            // Never exceed the voltage limit while meeting the force limit.
            v = clipped.clamp(-self.limits.voltage, self.limits.voltage);
            self.status.force_limited = true;
        }
        if v.is_finite() {
            v
        } else {
            self.status.fault = true;
            0.0
        }
    }
}
