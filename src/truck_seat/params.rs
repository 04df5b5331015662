//! Physical parameters: Table 1 of the paper, every value named and with its unit.

use crate::error::{Error, Result};
use crate::linalg::quadrature::integrate_adaptive;
use std::ops::Range;

/// The servomotor/ball-screw actuator, ẏ₁ − ż = a v − b u (eq. 5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Velocity per volt at zero force, a = a'α, in (m/s)/V.
    pub a: f64,
    /// Velocity drop per newton of force, b = b'α², in (m/s)/N (b > 0 for a physical motor; the
    /// damping it adds to the suspension is 1/b N·s/m).
    pub b: f64,
}

impl Actuator {
    /// Table 1 as printed: a = −4.640·10⁻² (m/s)/V, b = −2.026·10⁻⁶ (m/s)/N. With b < 0 the
    /// motor term is a *negative* damping of ≈ 4.9·10⁵ N·s/m: the open-loop plant has a pole
    /// near +3.27·10⁴ rad/s.
    pub const fn table1() -> Self {
        Self {
            a: -4.640e-2,
            b: -2.026e-6,
        }
    }

    /// Table 1 with the physical sign of b (b = +2.026·10⁻⁶): a stable but very stiff plant with
    /// a pole near −3.31·10⁴ rad/s.
    pub const fn table1_damping_sign() -> Self {
        Self {
            a: -4.640e-2,
            b: 2.026e-6,
        }
    }

    /// **Fitted**, not printed: a = −0.054137 (m/s)/V, b = +1.5394·10⁻⁵ (m/s)/N, the constants
    /// for which the paper's model, cost and weights with `lqrd` at Ts = 1 ms reproduce all six
    /// published gains (to ≤ 2·10⁻⁴ relative, reading the printed ×10³ as mV/m). They were found
    /// by a least-squares fit of (a, b) to the six printed gains; `examples/fit_actuator.rs`
    /// repeats that fit with this crate's own `lqrd`, and `docs/truck_seat.md` shows the result.
    pub const fn fitted_to_published_gains() -> Self {
        Self {
            a: -0.054137,
            b: 1.5394e-5,
        }
    }

    /// The actuator's force u = −(ẏ₁ − ż)/b + (a/b) v (eq. 5), in N.
    pub fn force(&self, relative_velocity: f64, voltage: f64) -> f64 {
        (-relative_velocity + self.a * voltage) / self.b
    }

    fn validate(&self) -> Result<()> {
        positive_or_err("actuator.a (magnitude)", self.a.abs(), self.a)?;
        positive_or_err("actuator.b (magnitude)", self.b.abs(), self.b)
    }
}

/// The cab-floor shaping filter G_f(s) = s²/(s² + 2ζω s + ω²) from white noise w to z̈ (eq. 8–9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorFilter {
    /// Natural frequency ω_f in rad/s.
    pub omega: f64,
    /// Damping ratio ζ_f (dimensionless).
    pub zeta: f64,
    /// Intensity Φ of the white noise w, E[w(t)w(s)] = Φ δ(t − s), in (m/s²)²·s.
    /// A one-sided PSD level W in (m/s²)²/Hz is Φ = W/2.
    pub intensity: f64,
}

impl FloorFilter {
    /// Table 1: ω_f = 13.82 rad/s, ζ_f = 0.150, W = 4.4·10⁻⁴ (m/s²)²/Hz read as a one-sided PSD
    /// level (Φ = 2.2·10⁻⁴). This W does *not* give Table 1's floor rms of 1.158 m/s² (it gives
    /// ≈ 0.12 m/s² over 0–20 Hz); use [`FloorFilter::with_floor_rms`] to calibrate.
    pub fn table1() -> Self {
        Self::from_psd_level(13.82, 0.150, 4.4e-4)
    }

    /// A filter whose white-noise input has the one-sided PSD level `w_one_sided` (m/s²)²/Hz.
    pub fn from_psd_level(omega: f64, zeta: f64, w_one_sided: f64) -> Self {
        Self {
            omega,
            zeta,
            intensity: 0.5 * w_one_sided,
        }
    }

    /// |G_f(jω)|².
    pub fn gain_squared(&self, w: f64) -> f64 {
        let (wf, z) = (self.omega, self.zeta);
        let w2 = w * w;
        w2 * w2 / ((wf * wf - w2).powi(2) + (2.0 * z * wf * w).powi(2))
    }

    /// The rms floor acceleration over a frequency band (Hz), (1/π)∫|G_f(jω)|²Φ dω over
    /// 2π·band, by adaptive 8-point Gauss–Legendre with panels split at the resonance
    /// ω_f(1 ± ζ_f) and ω_f (relative error ~10⁻¹⁴ for any ζ_f > 0: the resonance peak has
    /// height ~1/(4ζ²) and width ~ζω_f, which fixed panels miss for light damping — 400 equal
    /// panels were 2 % off at ζ = 0.001).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless 0 ≤ band.start < band.end < ∞, and for a filter
    /// with ω ≤ 0, ζ ≤ 0, Φ < 0 or non-finite values (the fields are public).
    pub fn band_rms(&self, band: Range<f64>) -> Result<f64> {
        check_band(&band)?;
        self.validate()?;
        let two_pi = 2.0 * std::f64::consts::PI;
        let (lo, hi) = (two_pi * band.start, two_pi * band.end);
        let (wf, z) = (self.omega, self.zeta);
        let mut breakpoints = vec![lo, hi];
        breakpoints.extend(
            [wf * (1.0 - z), wf, wf * (1.0 + z)]
                .into_iter()
                .filter(|&w| w > lo && w < hi),
        );
        breakpoints.sort_by(f64::total_cmp);
        let integral = integrate_adaptive(|w| self.gain_squared(w), &breakpoints, 1e-15);
        Ok((self.intensity * integral / std::f64::consts::PI).sqrt())
    }

    /// The same filter with Φ calibrated so that the floor acceleration has the rms value
    /// `rms` (m/s²) over `band` (Hz) — e.g. Table 1's 1.158 m/s² over 0–20 Hz.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive or non-finite rms or a bad band.
    pub fn with_floor_rms(self, rms: f64, band: Range<f64>) -> Result<Self> {
        positive_or_err("rms", rms, rms)?;
        let unit = Self {
            intensity: 1.0,
            ..self
        }
        .band_rms(band)?;
        Ok(Self {
            intensity: (rms / unit).powi(2),
            ..self
        })
    }

    pub(crate) fn validate(&self) -> Result<()> {
        positive_or_err("floor.omega", self.omega, self.omega)?;
        positive_or_err("floor.zeta", self.zeta, self.zeta)?;
        if !(self.intensity.is_finite() && self.intensity >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "floor.intensity",
                value: self.intensity,
                requirement: "must be finite and ≥ 0",
            });
        }
        Ok(())
    }
}

/// The seat: suspension, cushion, masses, actuator and floor model (Table 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seat {
    /// Suspension stiffness k₁, N/m.
    pub k1: f64,
    /// Suspension damping c₁, N·s/m.
    pub c1: f64,
    /// Cushion stiffness k₂, N/m.
    pub k2: f64,
    /// Cushion damping c₂, N·s/m.
    pub c2: f64,
    /// Seat-frame mass m₁, kg.
    pub m1: f64,
    /// Reduced driver mass on the cushion m₂, kg (legs excluded; 60 kg of a 70 kg driver).
    pub m2: f64,
    /// The actuator.
    pub actuator: Actuator,
    /// The cab-floor model.
    pub floor: FloorFilter,
}

impl Seat {
    /// Table 1 exactly as printed (including its actuator, see [`Actuator::table1`]):
    /// k₁ = 1.960·10⁴ N/m, c₁ = 2.156·10³ N·s/m, k₂ = 6.907·10⁴ N/m, c₂ = 7.247·10² N·s/m,
    /// m₁ = 15 kg, m₂ = 60 kg, ω_f = 13.82 rad/s, ζ_f = 0.150, W = 4.4·10⁻⁴ (m/s²)²/Hz.
    pub fn table1() -> Self {
        Self {
            k1: 1.960e4,
            c1: 2.156e3,
            k2: 6.907e4,
            c2: 7.247e2,
            m1: 15.0,
            m2: 60.0,
            actuator: Actuator::table1(),
            floor: FloorFilter::table1(),
        }
    }

    /// The same seat with another actuator (validated).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a zero or non-finite a or b.
    pub fn with_actuator(self, actuator: Actuator) -> Result<Self> {
        actuator.validate()?;
        Ok(Self { actuator, ..self })
    }

    /// The same seat with another floor model (validated).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for ω ≤ 0, ζ ≤ 0, Φ < 0 or non-finite values.
    pub fn with_floor(self, floor: FloorFilter) -> Result<Self> {
        floor.validate()?;
        Ok(Self { floor, ..self })
    }

    /// Natural frequency of the seat on its suspension, √(k₁/(m₁ + m₂))/2π, in Hz ("2.6 Hz").
    pub fn suspension_frequency_hz(&self) -> f64 {
        (self.k1 / (self.m1 + self.m2)).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// Natural frequency of the driver on the cushion, √(k₂/m₂)/2π, in Hz ("5.4 Hz").
    pub fn cushion_frequency_hz(&self) -> f64 {
        (self.k2 / self.m2).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// Checks every parameter: masses, stiffnesses and damping finite and > 0, a valid actuator
    /// and floor.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first offending parameter.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("k1", self.k1),
            ("c1", self.c1),
            ("k2", self.k2),
            ("c2", self.c2),
            ("m1", self.m1),
            ("m2", self.m2),
        ] {
            positive_or_err(name, v, v)?;
        }
        self.actuator.validate()?;
        self.floor.validate()
    }
}

fn positive_or_err(name: &'static str, v: f64, shown: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: shown,
            requirement: "must be finite and > 0",
        })
    }
}

pub(crate) fn check_band(band: &Range<f64>) -> Result<()> {
    if !(band.start.is_finite()
        && band.end.is_finite()
        && band.start >= 0.0
        && band.end > band.start)
    {
        return Err(Error::InvalidParameter {
            name: "band",
            value: band.end,
            requirement: "must satisfy 0 ≤ start < end < ∞ (Hz)",
        });
    }
    Ok(())
}
