//! lqcontrol (docs filled below)
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// `!(x > tol)` is used on purpose throughout: unlike `x <= tol` it is true for NaN, so a NaN
// never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod linalg;
pub mod lti;

pub use error::{Error, Result};
pub use linalg::expm::expm;
pub use lti::{Domain, StateSpace};
pub mod cost;
pub mod covariance;
pub mod discretize;
pub mod lyapunov;
pub mod riccati;

pub use cost::QuadraticCost;
pub use covariance::{covar, h2_norm, Covariance};
pub use discretize::{
    c2d, discretize_cost, sampled_noise, DiscreteCost, Discretization, SampledNoise,
};
pub use lyapunov::{dlyap, lyap, sylvester};
pub use riccati::{care, dare, Care, Dare, RiccatiSolution};
pub mod lqr;
pub use lqr::{dlqr, lqr, lqrd, DigitalLqr, Lqr};
pub mod truck_seat;
