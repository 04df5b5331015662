#![doc = include_str!("../README.md")]
//!
//! # Conventions
//!
//! * Matrices are faer's: inputs are `MatRef<'_, f64>` (pass `m.as_ref()`), results owned `Mat<f64>`;
//!   complex values are `num_complex::Complex64`.
//! * Equations follow MATLAB's signs, stated on every function:
//!   `lyap`: A X + X Aᵀ + Q = 0; `dlyap`: A X Aᵀ − X + Q = 0; `sylvester`: A X + X B = C;
//!   `care`: Aᵀ X + X A − (X B + S) R⁻¹ (Bᵀ X + Sᵀ) + Q = 0;
//!   `dare`: Aᵀ X A − X − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0; gains act as u = −K x.
//! * Noise: continuous white noise of intensity W has E\[w(t)w(s)ᵀ\] = W δ(t − s); discrete white
//!   noise E\[wₖwⱼᵀ\] = W δₖⱼ.
//! * Validation scales with the data (symmetry ‖M − Mᵀ‖ ≤ 100·n·ε·‖M‖, and what passes is
//!   symmetrised); every failure is an [`Error`] variant carrying the numbers.
//!
//! # Module map
//! Data flows one way: [`linalg`] ← [`lyapunov`], [`riccati`], [`discretize`] ← [`lqr`](mod@lqr),
//! [`covariance`] ← [`truck_seat`]; `truck_seat` uses only the public API.
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// `!(x > tol)` is used on purpose throughout: unlike `x <= tol` it is true for NaN, so a NaN
// never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cost;
pub mod covariance;
pub mod discretize;
pub mod error;
pub mod interconnect;
pub mod kalman;
pub mod linalg;
pub mod lqr;
pub mod lti;
pub mod lyapunov;
pub mod riccati;
pub mod simulate;
pub mod truck_seat;

pub use cost::QuadraticCost;
pub use covariance::{covar, h2_norm, Covariance};
pub use discretize::{
    c2d, discretize_cost, sampled_noise, DiscreteCost, Discretization, SampledNoise,
};
pub use error::{Error, Result};
pub use interconnect::FeedbackSign;
pub use kalman::{dlqe, lqe, lqe_correlated, Kalman};
pub use linalg::expm::expm;
pub use lqr::{dlqr, lqr, lqrd, lqry, DigitalLqr, Lqr};
pub use lti::{Domain, StateSpace};
pub use lyapunov::{dlyap, dlyap_descriptor, lyap, lyap_descriptor, sylvester};
pub use riccati::{care, dare, Care, Dare, RiccatiSolution, DEFAULT_MAX_RESIDUAL};
