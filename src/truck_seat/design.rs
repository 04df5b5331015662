//! The optimal control law of Section 4 and the weights of Section 6.

use super::params::Seat;
use crate::error::{Error, Result};
use crate::linalg::padded;
use crate::{lqr, lqrd, Lqr, QuadraticCost};
use faer::Mat;
use num_complex::Complex64;
use std::fmt;

/// The gains printed in Section 6, f₁…f₆, as printed (each "×10³"; units not stated).
pub const PUBLISHED_GAINS: [f64; 6] = [
    16.8429e3, -18.2267e3, -2.7056e3, -0.2216e3, -3.7431e3, -18.7855e3,
];

/// The weights of the criterion J = E[q₁(y₁ − z)² + q₂(y₂ − y₁)² + q₃ẏ₁² + q₄ẏ₂² + q₅y₁² + q₆y₂²
/// + r v²] (eq. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// q₁…q₆ (on stroke, cushion deflection, ẏ₁, ẏ₂, y₁, y₂).
    pub q: [f64; 6],
    /// r, on the voltage.
    pub r: f64,
}

/// The six rows c₁…c₆ of eq. 13, over y = [y₁, y₂, ẏ₁, ẏ₂, z, ż].
const COST_ROWS: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, -1.0, 0.0],
    [-1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
];

impl Weights {
    /// Section 6: q = (10⁵, 0, 10⁶, 10³, 10², 10²), r = 10^1.5.
    pub fn paper() -> Self {
        Self {
            q: [1e5, 0.0, 1e6, 1e3, 1e2, 1e2],
            r: 10f64.powf(1.5),
        }
    }

    /// The same weights with another r (the Fig. 7 sweep).
    pub fn with_r(self, r: f64) -> Self {
        Self { r, ..self }
    }

    /// Q = Σ qᵢ cᵢᵀcᵢ (eq. 13) and R = r, as the crate's validated cost.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite qᵢ or r ≤ 0.
    pub fn cost(&self) -> Result<QuadraticCost> {
        for &qi in &self.q {
            if !(qi.is_finite() && qi >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: "q",
                    value: qi,
                    requirement: "each qᵢ must be finite and ≥ 0",
                });
            }
        }
        if !(self.r.is_finite() && self.r > 0.0) {
            return Err(Error::InvalidParameter {
                name: "r",
                value: self.r,
                requirement: "must be finite and > 0",
            });
        }
        let q = padded::from_fn(6, 6, |i, j| {
            (0..6)
                .map(|k| self.q[k] * COST_ROWS[k][i] * COST_ROWS[k][j])
                .sum::<f64>()
        });
        QuadraticCost::new(q.as_ref(), faer::mat![[self.r]].as_ref())
    }
}

/// How the controller is realised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// An analogue controller: continuous LQR (eq. 14–15).
    Continuous,
    /// A digital controller with zero-order hold at sample time `ts` (s), designed by the exact
    /// `lqrd` for the continuous cost — as the paper did with MATLAB's `lqrd`.
    Zoh {
        /// Sample time in seconds.
        ts: f64,
    },
}

/// An optimal design v = −F y.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// How it is realised.
    pub sampling: Sampling,
    /// F (1×6) in V/m and V/(m/s).
    pub k: Mat<f64>,
    /// Closed-loop poles (continuous: s-plane; digital: z-plane).
    pub poles: Vec<Complex64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    /// Reciprocal condition of the Riccati basis.
    pub rcond: f64,
}

impl Design {
    /// f₁…f₆ in V/m (f₁, f₂, f₅, f₆) and V/(m/s) (f₃, f₄).
    pub fn gains(&self) -> [f64; 6] {
        std::array::from_fn(|j| self.k[(0, j)])
    }

    /// f₁…f₆ in mV/m and mV/(m/s) — the paper's printed numbers read as "×10³" of these units.
    pub fn gains_millivolt(&self) -> [f64; 6] {
        self.gains().map(|f| 1000.0 * f)
    }
}

impl fmt::Display for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.sampling {
            Sampling::Continuous => writeln!(f, "continuous LQR")?,
            Sampling::Zoh { ts } => writeln!(f, "digital LQR (lqrd), Ts = {} ms", ts * 1e3)?,
        }
        for (j, g) in self.gains_millivolt().iter().enumerate() {
            writeln!(f, "  f{} = {:>10.4} ×10³ mV/m", j + 1, g / 1000.0)?;
        }
        write!(
            f,
            "  Riccati residual {:.2e}, rcond {:.2e}",
            self.residual, self.rcond
        )
    }
}

impl Seat {
    /// Designs the optimal feedback/feed-forward gains F for the augmented plant with the weights
    /// `weights` (eq. 12–15), continuous or digital.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for invalid seat parameters, weights or sample time; the
    /// Riccati solvers' errors (e.g. [`Error::NoStabilizingSolution`]) — a design whose closed
    /// loop is not stable is never returned.
    pub fn design(&self, weights: &Weights, sampling: Sampling) -> Result<Design> {
        let plant = self.augmented_plant()?.select_inputs(&[0])?;
        let cost = weights.cost()?;
        // A DigitalLqr carries more (Ad, Bd, Qd, …); the design keeps what both realisations share.
        let d: Lqr = match sampling {
            Sampling::Continuous => lqr(&plant, &cost)?,
            Sampling::Zoh { ts } => {
                let d = lqrd(&plant, &cost, ts)?;
                Lqr {
                    k: d.k,
                    x: d.x,
                    poles: d.poles,
                    residual: d.residual,
                    rcond: d.rcond,
                }
            }
        };
        Ok(Design {
            sampling,
            k: d.k,
            poles: d.poles,
            residual: d.residual,
            rcond: d.rcond,
        })
    }
}
