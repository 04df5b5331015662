//! The seat, the floor filter, the accelerometers' anti-alias filters and the run-time
//! [`Controller`] as one sampled-data loop: its exact linear prediction (a discrete Lyapunov
//! equation of the 15-state loop) and a seeded simulation with the controller's limits active.
//!
//! Accelerometers: the floor acceleration has a white-noise feedthrough, so it cannot be sampled
//! as it is; each accelerometer is modelled with a first-order anti-alias low-pass
//! ω_aa/(s + ω_aa) before sampling ([`DEFAULT_ANTI_ALIAS_HZ`] = 50 Hz at Ts = 1 ms: a lag of
//! 2.3° at 2 Hz and 9.1° at 8 Hz), part of the continuous plant. It also smooths the seat-frame
//! accelerometer's response to the voltage steps (234 m/s² per volt with the fitted actuator,
//! decaying in 0.2 ms), which the integrators would otherwise mis-integrate: at 300 Hz the
//! predicted stroke grows to 32 mm rms (f_c = 0.5 Hz).
//! The simulation is exact at the sample instants: plant and filters are stepped by their ZOH
//! discretisation with the exactly sampled floor noise.

use super::controller::{Accelerations, Controller, Integrator};
use super::params::Seat;
use super::plant::output;
use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::simulate::GaussianSource;
use crate::{c2d, dlyap, sampled_noise, Discretization, StateSpace};
use faer::Mat;

/// Default corner of the accelerometers' anti-alias filters, Hz.
pub const DEFAULT_ANTI_ALIAS_HZ: f64 = 50.0;

const N_PLANT: usize = 6;
const N: usize = 9;

/// rms values of the loop at the sample instants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopRms {
    /// Hip-point acceleration, m/s².
    pub hip_accel: f64,
    /// Suspension stroke y₁ − z, m.
    pub stroke: f64,
    /// Motor voltage, V.
    pub voltage: f64,
    /// Actuator force, N.
    pub force: f64,
}

/// A simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopRun {
    /// Sample instants, s.
    pub t: Vec<f64>,
    /// Hip-point acceleration, m/s².
    pub hip_accel: Vec<f64>,
    /// Suspension stroke, m.
    pub stroke: Vec<f64>,
    /// Voltage, V.
    pub voltage: Vec<f64>,
    /// Force, N.
    pub force: Vec<f64>,
    /// rms over the run.
    pub rms: LoopRms,
    /// Fraction of samples with the stroke guard off / the voltage limit / the force limit active.
    pub guard_off: f64,
    /// See `guard_off`.
    pub voltage_limited: f64,
    /// See `guard_off`.
    pub force_limited: f64,
}

/// The sampled plant with anti-alias filters: x = [y (6), filtered ÿ₂, ÿ₁, z̈ (3)].
#[derive(Debug, Clone, PartialEq)]
pub struct SensorLoop {
    ad: Mat<f64>,
    bd: Mat<f64>,
    qn: Mat<f64>,
    noise_factor: Mat<f64>,
    /// Output rows over x and v: hip, stroke, force.
    c_out: Mat<f64>,
    d_out: Mat<f64>,
    ts: f64,
}

impl Seat {
    /// The seat with accelerometers (anti-alias corner `anti_alias_hz`) sampled every `ts`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for invalid parameters, `ts` or corner frequency.
    pub fn sensor_loop(&self, ts: f64, anti_alias_hz: f64) -> Result<SensorLoop> {
        if !(anti_alias_hz.is_finite() && anti_alias_hz > 0.0) {
            return Err(Error::InvalidParameter {
                name: "anti_alias_hz",
                value: anti_alias_hz,
                requirement: "must be finite and > 0",
            });
        }
        let plant = self.augmented_plant()?;
        let w_aa = 2.0 * std::f64::consts::PI * anti_alias_hz;
        let sensed = [output::HIP_ACCEL, output::SEAT_ACCEL, output::FLOOR_ACCEL];
        let a = padded::from_fn(N, N, |i, j| match (i < N_PLANT, j < N_PLANT) {
            (true, true) => plant.a()[(i, j)],
            (true, false) => 0.0,
            (false, true) => w_aa * plant.c()[(sensed[i - N_PLANT], j)],
            (false, false) => {
                if i == j {
                    -w_aa
                } else {
                    0.0
                }
            }
        });
        let b = padded::from_fn(N, 2, |i, j| {
            if i < N_PLANT {
                plant.b()[(i, j)]
            } else {
                w_aa * plant.d()[(sensed[i - N_PLANT], j)]
            }
        });
        let sys = StateSpace::continuous(
            a.as_ref(),
            b.as_ref(),
            padded::identity(N, N).as_ref(),
            padded::zeros(N, 2).as_ref(),
        )?;
        let control = c2d(&sys.select_inputs(&[0])?, ts, Discretization::Zoh)?;
        let noise = sampled_noise(
            &sys.select_inputs(&[1])?,
            faer::mat![[self.floor.intensity]].as_ref(),
            ts,
        )?;
        let noise_factor = crate::linalg::psd_factor(noise.qd.as_ref())?;
        let rows = [output::HIP_ACCEL, output::STROKE, output::FORCE];
        let c_out = padded::from_fn(3, N, |i, j| {
            if j < N_PLANT {
                plant.c()[(rows[i], j)]
            } else {
                0.0
            }
        });
        let d_out = padded::from_fn(3, 1, |i, _| plant.d()[(rows[i], 0)]);
        Ok(SensorLoop {
            ad: control.a().to_padded(),
            bd: control.b().to_padded(),
            qn: noise.qd,
            noise_factor,
            c_out,
            d_out,
            ts,
        })
    }
}

/// Maps the integrator states s = [ẏ₂, y₂, ẏ₁, y₁, ż, z] to the gain: v = −K_c s.
fn controller_gain(gains: &[f64; 6]) -> [f64; 6] {
    [gains[3], gains[1], gains[2], gains[0], gains[5], gains[4]]
}

impl SensorLoop {
    /// Sample time.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// The exact rms of the linear loop (controller without limits) at the sample instants:
    /// the 15-state closed loop ζₖ = [xₖ; sₖ₋₁] of plant, filters and integrators, from one
    /// discrete Lyapunov equation.
    ///
    /// # Errors
    /// [`Error::Unstable`] if the loop with these sensors and integrators is not stable.
    pub fn predicted_rms(&self, gains: [f64; 6], corner_hz: f64) -> Result<LoopRms> {
        let integ = Integrator::new(corner_hz, self.ts)?;
        let kc = controller_gain(&gains);
        // s_k = Φ_c s_{k−1} + Γ_c C_m x_k; v_k = M x_k + L s_{k−1}.
        let phi_c = padded::from_fn(6, 6, |i, j| {
            if i / 2 == j / 2 {
                integ.phi[i % 2][j % 2]
            } else {
                0.0
            }
        });
        let gamma_cm = padded::from_fn(6, N, |i, j| {
            if j == N_PLANT + i / 2 {
                integ.gamma[i % 2]
            } else {
                0.0
            }
        });
        let kc = padded::from_fn(1, 6, |_, j| kc[j]);
        let m = -(&kc * &gamma_cm);
        let l = -(&kc * &phi_c);
        let dim = N + 6;
        let top = &self.ad + &self.bd * &m;
        let bl = &self.bd * &l;
        let acl = padded::from_fn(dim, dim, |i, j| match (i < N, j < N) {
            (true, true) => top[(i, j)],
            (true, false) => bl[(i, j - N)],
            (false, true) => gamma_cm[(i - N, j)],
            (false, false) => phi_c[(i - N, j - N)],
        });
        let closed = StateSpace::discrete(
            acl.as_ref(),
            padded::identity(dim, dim).as_ref(),
            padded::zeros(0, dim).as_ref(),
            padded::zeros(0, dim).as_ref(),
            self.ts,
        )?;
        let unstable = closed.unstable_poles()?;
        if !unstable.is_empty() {
            return Err(Error::Unstable {
                context: "sensor loop",
                poles: unstable,
            });
        }
        let q = padded::from_fn(
            dim,
            dim,
            |i, j| {
                if i < N && j < N {
                    self.qn[(i, j)]
                } else {
                    0.0
                }
            },
        );
        let p = dlyap(acl.as_ref(), q.as_ref())?;
        // Output rows over ζ: hip, stroke, force = C x + D v; voltage = [M, L].
        let row = |c: &dyn Fn(usize) -> f64| padded::from_fn(1, dim, |_, j| c(j));
        let rms = |r: Mat<f64>| (&r * &p * r.transpose())[(0, 0)].max(0.0).sqrt();
        let v_row = |j: usize| if j < N { m[(0, j)] } else { l[(0, j - N)] };
        let out_row = |k: usize| {
            row(&|j| if j < N { self.c_out[(k, j)] } else { 0.0 } + self.d_out[(k, 0)] * v_row(j))
        };
        Ok(LoopRms {
            hip_accel: rms(out_row(0)),
            stroke: rms(out_row(1)),
            voltage: rms(row(&v_row)),
            force: rms(out_row(2)),
        })
    }

    /// Simulates `samples` steps with `controller` in the loop (its limits active), the floor
    /// noise scaled by `noise_scale` in amplitude, after `burn_in` unrecorded steps.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite or negative `noise_scale`;
    /// [`Error::Overflow`] if the run diverges.
    pub fn simulate(
        &self,
        controller: &mut Controller,
        samples: usize,
        burn_in: usize,
        noise_scale: f64,
        source: &mut GaussianSource,
    ) -> Result<LoopRun> {
        if !(noise_scale.is_finite() && noise_scale >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "noise_scale",
                value: noise_scale,
                requirement: "must be finite and ≥ 0",
            });
        }
        let mut x = [0.0f64; N];
        let mut xi = [0.0f64; N];
        let mut run = LoopRun {
            t: Vec::with_capacity(samples),
            hip_accel: Vec::with_capacity(samples),
            stroke: Vec::with_capacity(samples),
            voltage: Vec::with_capacity(samples),
            force: Vec::with_capacity(samples),
            rms: LoopRms {
                hip_accel: 0.0,
                stroke: 0.0,
                voltage: 0.0,
                force: 0.0,
            },
            guard_off: 0.0,
            voltage_limited: 0.0,
            force_limited: 0.0,
        };
        for k in 0..burn_in + samples {
            let v = controller.step(Accelerations {
                hip: x[N_PLANT],
                seat: x[N_PLANT + 1],
                floor: x[N_PLANT + 2],
            });
            if k >= burn_in {
                let out = |r: usize| {
                    (0..N).map(|j| self.c_out[(r, j)] * x[j]).sum::<f64>() + self.d_out[(r, 0)] * v
                };
                run.t.push((k - burn_in) as f64 * self.ts);
                run.hip_accel.push(out(0));
                run.stroke.push(out(1));
                run.force.push(out(2));
                run.voltage.push(v);
                let st = controller.status();
                run.guard_off += f64::from(u8::from(st.guard_off));
                run.voltage_limited += f64::from(u8::from(st.voltage_limited));
                run.force_limited += f64::from(u8::from(st.force_limited));
            }
            for e in xi.iter_mut() {
                *e = noise_scale * source.normal();
            }
            let next: [f64; N] = std::array::from_fn(|i| {
                (0..N)
                    .map(|j| self.ad[(i, j)] * x[j] + self.noise_factor[(i, j)] * xi[j])
                    .sum::<f64>()
                    + self.bd[(i, 0)] * v
            });
            if next.iter().any(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    argument: "simulated state",
                    row: k,
                    col: 0,
                    value: f64::INFINITY,
                });
            }
            x = next;
        }
        let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len().max(1) as f64).sqrt();
        run.rms = LoopRms {
            hip_accel: rms(&run.hip_accel),
            stroke: rms(&run.stroke),
            voltage: rms(&run.voltage),
            force: rms(&run.force),
        };
        let total = samples.max(1) as f64;
        run.guard_off /= total;
        run.voltage_limited /= total;
        run.force_limited /= total;
        Ok(run)
    }
}
