//! Exact rms responses (no simulation), the Fig. 7 trade-off and the Figs. 4–6 spectra.

use super::design::{Design, Sampling, Weights};
use super::params::Seat;
use super::plant::output;
use crate::error::Result;
use crate::linalg::padded;
use crate::{c2d, covar, dlyap, lyap, sampled_noise, Discretization, StateSpace};
use faer::Mat;
use std::ops::Range;

/// rms values of one configuration (finite: none of these has white-noise feedthrough).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RmsValues {
    /// Hip-point acceleration ÿ₂, m/s².
    pub hip_accel: f64,
    /// Seat-frame acceleration ÿ₁, m/s².
    pub seat_accel: f64,
    /// Suspension stroke y₁ − z, m.
    pub stroke: f64,
    /// Cushion deflection y₂ − y₁, m.
    pub cushion: f64,
    /// Actuator force u, N.
    pub force: f64,
    /// Motor voltage v, V.
    pub voltage: f64,
}

impl RmsValues {
    fn from_output_covariance(cov: &Mat<f64>) -> Self {
        let rms = |i: usize| cov[(i, i)].max(0.0).sqrt();
        Self {
            hip_accel: rms(output::HIP_ACCEL),
            seat_accel: rms(output::SEAT_ACCEL),
            stroke: rms(output::STROKE),
            cushion: rms(output::CUSHION),
            force: rms(output::FORCE),
            voltage: rms(output::VOLTAGE),
        }
    }
}

/// rms responses to the floor model's white noise: without actuator, actuator installed but off,
/// and with the designed controller.
#[derive(Debug, Clone, PartialEq)]
pub struct RmsReport {
    /// Actuator removed (u ≡ 0): the paper's "without the actuator".
    pub passive: RmsValues,
    /// Actuator installed, v = 0: the motor's damping 1/b remains.
    pub installed_off: RmsValues,
    /// With the controller. For a digital design: at the sample instants (exact discrete
    /// covariance of the sampled-data loop with the exactly sampled noise).
    pub active: RmsValues,
    /// For a digital design: the exact time average over the sample interval of the mean-square
    /// values (inter-sample behaviour included); `None` for a continuous design.
    pub active_intersample: Option<RmsValues>,
    /// The floor acceleration's rms over 0–20 Hz (band-limited: z̈ has white-noise feedthrough).
    pub floor_rms_0_20hz: f64,
}

/// One point of the Fig. 7 trade-off curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TradeoffPoint {
    /// The voltage weight r.
    pub r: f64,
    /// rms voltage, V.
    pub voltage: f64,
    /// rms hip acceleration, m/s².
    pub hip_accel: f64,
    /// rms seat-frame acceleration, m/s².
    pub seat_accel: f64,
    /// rms suspension stroke, m.
    pub stroke: f64,
}

/// One-sided power spectral densities, (m/s²)²/Hz, at the given frequencies (Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    /// Frequencies, Hz.
    pub freq_hz: Vec<f64>,
    /// Floor acceleration z̈.
    pub floor: Vec<f64>,
    /// Hip acceleration without actuator.
    pub hip_passive: Vec<f64>,
    /// Seat-frame acceleration without actuator.
    pub seat_passive: Vec<f64>,
    /// Hip acceleration with the controller.
    pub hip_active: Vec<f64>,
    /// Seat-frame acceleration with the controller.
    pub seat_active: Vec<f64>,
}

/// The sampled-data closed loop of a digital design, at the sample instants.
struct SampledLoop {
    /// Ad − Bd K.
    acl: Mat<f64>,
    /// Covariance of the sampled floor noise.
    qn: Mat<f64>,
    /// Output map at the sample instants, C − D_v K (7×6).
    c: Mat<f64>,
    /// Stationary state covariance at the sample instants.
    p: Mat<f64>,
}

impl Seat {
    fn noise(&self) -> Mat<f64> {
        faer::mat![[self.floor.intensity]]
    }

    fn sampled_loop(&self, design: &Design, ts: f64) -> Result<SampledLoop> {
        let plant = self.augmented_plant()?;
        let control = c2d(&plant.select_inputs(&[0])?, ts, Discretization::Zoh)?;
        let noise = sampled_noise(&plant.select_inputs(&[1])?, self.noise().as_ref(), ts)?;
        let acl = control.a() - control.b() * &design.k;
        let c = plant.c() - plant.d().subcols(0, 1) * &design.k;
        let p = dlyap(acl.as_ref(), noise.qd.as_ref())?;
        Ok(SampledLoop {
            acl,
            qn: noise.qd,
            c,
            p,
        })
    }

    /// Exact rms responses for a design (see [`RmsReport`]).
    ///
    /// # Errors
    /// [`crate::Error::Unstable`] if a configuration is unstable (e.g. Table 1's printed
    /// actuator installed but off), and the errors of the underlying solvers.
    pub fn rms_report(&self, design: &Design) -> Result<RmsReport> {
        let w = self.noise();
        let passive = covar(&self.passive_plant()?.select_inputs(&[1])?, w.as_ref())?;
        let off = covar(&self.augmented_plant()?.select_inputs(&[1])?, w.as_ref())?;
        let (active, active_intersample) = match design.sampling {
            Sampling::Continuous => {
                let closed = self
                    .augmented_plant()?
                    .with_state_feedback(design.k.as_ref(), 0..1)?;
                (
                    RmsValues::from_output_covariance(&covar(&closed, w.as_ref())?.output),
                    None,
                )
            }
            Sampling::Zoh { ts } => {
                let lp = self.sampled_loop(design, ts)?;
                let at_samples = &lp.c * &lp.p * lp.c.transpose();
                let average = self.intersample_output_covariance(design, &lp, ts)?;
                (
                    RmsValues::from_output_covariance(&at_samples),
                    Some(RmsValues::from_output_covariance(&average)),
                )
            }
        };
        Ok(RmsReport {
            passive: RmsValues::from_output_covariance(&passive.output),
            installed_off: RmsValues::from_output_covariance(&off.output),
            active,
            active_intersample,
            floor_rms_0_20hz: self.floor.band_rms(0.0..20.0)?,
        })
    }

    /// (1/Ts)∫₀^Ts E[y(kTs + τ) y(kTs + τ)ᵀ] dτ for the sampled-data loop, exactly.
    ///
    /// With z = [x; v] (v held), z(τ) = e^{Fτ} [I; −K] xₖ + [ξ(τ); 0], F = [[A, b], [0, 0]] and
    /// ξ the noise accumulated since the sample, E\[ξξᵀ\](τ) = Qn(τ). The average of the first
    /// part is a Gramian integral; that of the second, R = ∫₀^Ts Qn(τ)dτ, solves the Lyapunov
    /// equation A R + R Aᵀ = Qn(Ts) − Ts·G Φ Gᵀ (integrate Q̇n = A Qn + Qn Aᵀ + GΦGᵀ).
    fn intersample_output_covariance(
        &self,
        design: &Design,
        lp: &SampledLoop,
        ts: f64,
    ) -> Result<Mat<f64>> {
        let plant = self.augmented_plant()?;
        let (a, g) = (plant.a(), plant.b().subcols(1, 1));
        let n = 6;
        let f = padded::from_fn(n + 1, n + 1, |i, j| {
            if i < n && j < n {
                a[(i, j)]
            } else if i < n {
                plant.b()[(i, 0)]
            } else {
                0.0
            }
        });
        let t = padded::from_fn(n + 1, n, |i, j| {
            if i < n {
                f64::from(u8::from(i == j))
            } else {
                -design.k[(0, j)]
            }
        });
        let start = &t * &lp.p * t.transpose();
        let augmented = StateSpace::continuous(
            f.as_ref(),
            padded::identity(n + 1, n + 1).as_ref(),
            padded::zeros(0, n + 1).as_ref(),
            padded::zeros(0, n + 1).as_ref(),
        )?;
        let deterministic = sampled_noise(
            &augmented,
            crate::linalg::symmetric_part(start.as_ref()).as_ref(),
            ts,
        )?
        .qd;
        let gpg = g * &self.noise() * g.transpose();
        let rhs = padded::from_fn(n, n, |i, j| ts * gpg[(i, j)] - lp.qn[(i, j)]);
        let noise_part = lyap(a, rhs.as_ref())?;
        let mut s = deterministic;
        for i in 0..n {
            for j in 0..n {
                s[(i, j)] += noise_part[(i, j)];
            }
        }
        let s = padded::from_fn(n + 1, n + 1, |i, j| s[(i, j)] / ts);
        // Outputs over z = [x; v]: [C, D_v].
        let cz = padded::from_fn(7, n + 1, |i, j| {
            if j < n {
                plant.c()[(i, j)]
            } else {
                plant.d()[(i, 0)]
            }
        });
        Ok(&cz * &s * cz.transpose())
    }

    /// The Fig. 7 trade-off: for each r, the design with the other weights of `weights` and its
    /// rms voltage, hip and seat-frame acceleration and stroke (at the sample instants for a
    /// digital design).
    ///
    /// # Errors
    /// As [`Seat::design`] and [`Seat::rms_report`].
    pub fn tradeoff(
        &self,
        weights: &Weights,
        sampling: Sampling,
        r_values: &[f64],
    ) -> Result<Vec<TradeoffPoint>> {
        r_values
            .iter()
            .map(|&r| {
                let design = self.design(&weights.with_r(r), sampling)?;
                let rms = self.rms_report(&design)?.active;
                Ok(TradeoffPoint {
                    r,
                    voltage: rms.voltage,
                    hip_accel: rms.hip_accel,
                    seat_accel: rms.seat_accel,
                    stroke: rms.stroke,
                })
            })
            .collect()
    }

    /// One-sided PSDs of floor, hip and seat-frame acceleration without actuator and with the
    /// design (Figs. 4–6): 2Φ|H(j2πf)|² for continuous loops; for a digital design the spectrum
    /// of the sampled output sequence, 2Ts·H(e^{jωTs}) Qn H(e^{jωTs})ᴴ (valid below Nyquist).
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] for a non-finite frequency and the solvers' errors.
    pub fn spectra(&self, design: &Design, freq_hz: &[f64]) -> Result<Spectra> {
        let w: Vec<f64> = freq_hz
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let phi = self.floor.intensity;
        let passive = self
            .passive_plant()?
            .select_inputs(&[1])?
            .select_outputs(&[output::HIP_ACCEL, output::SEAT_ACCEL, output::FLOOR_ACCEL])?;
        let hp = passive.freqresp(&w)?;
        let psd = |h: &Mat<num_complex::Complex64>, i: usize| 2.0 * phi * h[(i, 0)].norm_sqr();
        let (hip_active, seat_active) = match design.sampling {
            Sampling::Continuous => {
                let closed = self
                    .augmented_plant()?
                    .with_state_feedback(design.k.as_ref(), 0..1)?;
                let h = closed
                    .select_outputs(&[output::HIP_ACCEL, output::SEAT_ACCEL])?
                    .freqresp(&w)?;
                (
                    h.iter().map(|h| psd(h, 0)).collect(),
                    h.iter().map(|h| psd(h, 1)).collect(),
                )
            }
            Sampling::Zoh { ts } => {
                let lp = self.sampled_loop(design, ts)?;
                let c = padded::from_fn(2, 6, |i, j| {
                    lp.c[([output::HIP_ACCEL, output::SEAT_ACCEL][i], j)]
                });
                let sys = StateSpace::discrete(
                    lp.acl.as_ref(),
                    padded::identity(6, 6).as_ref(),
                    c.as_ref(),
                    padded::zeros(2, 6).as_ref(),
                    ts,
                )?;
                let h = sys.freqresp(&w)?;
                let qn =
                    padded::from_fn(6, 6, |i, j| num_complex::Complex64::new(lp.qn[(i, j)], 0.0));
                let quad = |h: &Mat<num_complex::Complex64>, i: usize| {
                    let row = h.submatrix(i, 0, 1, 6);
                    let v = row * &qn * row.adjoint();
                    2.0 * ts * v[(0, 0)].re
                };
                (
                    h.iter().map(|h| quad(h, 0)).collect(),
                    h.iter().map(|h| quad(h, 1)).collect(),
                )
            }
        };
        Ok(Spectra {
            freq_hz: freq_hz.to_vec(),
            floor: hp.iter().map(|h| psd(h, 2)).collect(),
            hip_passive: hp.iter().map(|h| psd(h, 0)).collect(),
            seat_passive: hp.iter().map(|h| psd(h, 1)).collect(),
            hip_active,
            seat_active,
        })
    }
}

/// rms over `band` of a one-sided PSD sampled on a frequency grid: √(∫ psd df over the band),
/// by the trapezoid rule on the grid, with the PSD interpolated linearly where an end of the
/// band falls inside a grid interval (so the band is integrated exactly as given, not rounded
/// to whole intervals). A convenience for comparing spectra with band-limited measurements.
///
/// # Errors
/// [`crate::Error::Shape`] when `psd` and `freq_hz` differ in length;
/// [`crate::Error::NonFinite`] for a non-finite frequency or PSD value (its index as the row);
/// [`crate::Error::InvalidParameter`] for a grid that is not strictly increasing (`freq_hz`,
/// the first value not above its predecessor), a negative PSD value (`psd`), or a band that is
/// empty, non-finite or not inside the grid (`band`: its start or end) — the PSD outside the
/// grid is unknown.
///
/// # Example
/// ```
/// use lqcontrol::truck_seat::band_rms_from_psd;
/// // A flat PSD of 2 (m/s²)²/Hz over 1…3 Hz: rms = √(2·2) = 2, whatever the grid.
/// let freq = [0.0, 0.7, 1.9, 2.6, 4.0];
/// let rms = band_rms_from_psd(&freq, &[2.0; 5], 1.0..3.0).unwrap();
/// assert!((rms - 2.0).abs() < 1e-15);
/// ```
pub fn band_rms_from_psd(freq_hz: &[f64], psd: &[f64], band: Range<f64>) -> Result<f64> {
    use crate::Error;
    if psd.len() != freq_hz.len() {
        return Err(Error::Shape {
            argument: "psd",
            expected: format!("{} values (one per frequency)", freq_hz.len()),
            rows: psd.len(),
            cols: 1,
        });
    }
    for (argument, values) in [("freq_hz", freq_hz), ("psd", psd)] {
        if let Some((row, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFinite {
                argument,
                row,
                col: 0,
                value,
            });
        }
    }
    if let Some(pair) = freq_hz.windows(2).find(|pair| !(pair[1] > pair[0])) {
        return Err(Error::InvalidParameter {
            name: "freq_hz",
            value: pair[1],
            requirement: "must be strictly increasing",
        });
    }
    if let Some(&value) = psd.iter().find(|&&v| v < 0.0) {
        return Err(Error::InvalidParameter {
            name: "psd",
            value,
            requirement: "must be ≥ 0 (a power spectral density)",
        });
    }
    let (first, last) = match (freq_hz.first(), freq_hz.last()) {
        (Some(&first), Some(&last)) => (first, last),
        _ => (f64::NAN, f64::NAN),
    };
    let band_error = |value: f64| Error::InvalidParameter {
        name: "band",
        value,
        requirement: "must be a non-empty finite range inside the frequency grid",
    };
    if !(band.start >= first && band.start < band.end) {
        return Err(band_error(band.start));
    }
    if !(band.end <= last) {
        return Err(band_error(band.end));
    }
    // Each grid interval clipped to the band, the PSD linear on it.
    let mut total = 0.0;
    for k in 1..freq_hz.len() {
        let (f0, f1, p0, p1) = (freq_hz[k - 1], freq_hz[k], psd[k - 1], psd[k]);
        let (lo, hi) = (f0.max(band.start), f1.min(band.end));
        if lo < hi {
            let at = |f: f64| p0 + (p1 - p0) * ((f - f0) / (f1 - f0));
            total += 0.5 * (at(lo) + at(hi)) * (hi - lo);
        }
    }
    Ok(total.sqrt())
}

#[cfg(test)]
mod band_rms_tests {
    use super::band_rms_from_psd;
    use crate::Error;

    #[test]
    fn a_linear_psd_is_integrated_exactly_over_a_band_that_cuts_grid_intervals() {
        // psd = f on a coarse grid: ∫ f df over [1.3, 3.1] = (3.1² − 1.3²)/2 = 3.96.
        let freq = [0.0, 1.0, 2.0, 3.5, 5.0];
        let rms = band_rms_from_psd(&freq, &freq, 1.3..3.1).unwrap();
        assert!((rms * rms - 3.96).abs() < 1e-14, "{}", rms * rms);
        // The whole grid: ∫₀⁵ f df = 12.5.
        let all = band_rms_from_psd(&freq, &freq, 0.0..5.0).unwrap();
        assert!((all * all - 12.5).abs() < 1e-14);
    }

    #[test]
    fn bad_grids_spectra_and_bands_are_refused_with_the_argument_named() {
        let freq = [0.0, 1.0, 2.0];
        let psd = [1.0, 1.0, 1.0];
        let name = |e: Error| match e {
            Error::Shape { argument, .. } | Error::NonFinite { argument, .. } => argument,
            Error::InvalidParameter { name, .. } => name,
            other => panic!("unexpected {other}"),
        };
        let call = |f: &[f64], p: &[f64], band: std::ops::Range<f64>| {
            name(band_rms_from_psd(f, p, band).unwrap_err())
        };
        assert_eq!(call(&freq, &psd[..2], 0.0..1.0), "psd");
        assert_eq!(call(&[0.0, f64::NAN, 2.0], &psd, 0.0..1.0), "freq_hz");
        assert_eq!(call(&freq, &[1.0, f64::INFINITY, 1.0], 0.0..1.0), "psd");
        assert_eq!(call(&[0.0, 2.0, 1.0], &psd, 0.0..1.0), "freq_hz");
        assert_eq!(call(&[0.0, 1.0, 1.0], &psd, 0.0..1.0), "freq_hz");
        assert_eq!(call(&freq, &[1.0, -1e-3, 1.0], 0.0..1.0), "psd");
        assert_eq!(call(&freq, &psd, 1.0..1.0), "band");
        assert_eq!(call(&freq, &psd, -0.5..1.0), "band");
        assert_eq!(call(&freq, &psd, 0.5..2.5), "band");
        assert_eq!(call(&freq, &psd, 0.5..f64::NAN), "band");
        assert_eq!(call(&[], &[], 0.0..1.0), "band");
    }
}
