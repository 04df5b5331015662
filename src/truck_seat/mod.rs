//! The active truck-seat suspension of Shimogo et al. (the paper in `shared/paper/`): a 2-DOF seat
//! (seat frame m₁ on the suspension k₁, c₁; the driver's reduced mass m₂ on the cushion k₂, c₂),
//! a DC servomotor with ball screw in parallel with the suspension, a second-order shaping filter
//! for the cab-floor vibration, the augmented 6-state plant (eq. 1–11), the LQ cost (eq. 12–13),
//! the optimal gains and the exact rms evaluation.
//!
//! Everything here is built on the crate's public generic API (`StateSpace`, `QuadraticCost`,
//! `lqr`, `lqrd`, `covar`, `sampled_noise`, `dlyap`, `freqresp`).
//!
//! # Conventions
//! * State y = [y₁, y₂, ẏ₁, ẏ₂, z, ż] (m, m/s), y₁ seat frame, y₂ hip point, z cab floor.
//! * Actuator (eq. 5): ẏ₁ − ż = a v − b u, so the force is u = −(ẏ₁ − ż)/b + (a/b) v (N), v the
//!   motor voltage (V). A physical motor has b > 0 (its back-EMF damps the suspension).
//! * Noise: w is continuous white noise of intensity Φ, E[w(t)w(s)] = Φ δ(t − s), and drives the
//!   floor acceleration through z̈ = s²/(s² + 2ζω s + ω²) · w. A one-sided PSD level W in
//!   (m/s²)²/Hz is Φ = W/2.
//! * Gains: v = −F y, F in V/m and V/(m/s). The paper prints F "×10³"; only the reading mV/m
//!   (i.e. F/1000 in V/m) matches any actuator that reproduces the gains (`docs/truck_seat.md`).
//!
//! # Reproducing the published gains
//! ```
//! use lqcontrol::truck_seat::{Actuator, Sampling, Seat, Weights, PUBLISHED_GAINS};
//! let seat = Seat::table1().with_actuator(Actuator::fitted_to_published_gains()).unwrap();
//! let design = seat.design(&Weights::paper(), Sampling::Zoh { ts: 1e-3 }).unwrap();
//! for (f, published) in design.gains().iter().zip(PUBLISHED_GAINS) {
//!     let published_v_per_m = published / 1000.0; // printed ×10³, read as mV/m
//!     assert!(((f - published_v_per_m) / published_v_per_m).abs() < 5e-4);
//! }
//! // Table 1's own actuator (as printed, or with the physical sign of b) gives gains that
//! // miss the published ones by far more than 95 %, for an analogue or a 1 ms digital design.
//! let worst = |d: &lqcontrol::truck_seat::Design| {
//!     d.gains().iter().zip(PUBLISHED_GAINS)
//!         .map(|(f, p)| ((f - p / 1000.0) / (p / 1000.0)).abs())
//!         .fold(0.0f64, f64::max)
//! };
//! let printed = Seat::table1().design(&Weights::paper(), Sampling::Continuous).unwrap();
//! assert!(worst(&printed) > 10.0);
//! let damping = Seat::table1().with_actuator(Actuator::table1_damping_sign()).unwrap()
//!     .design(&Weights::paper(), Sampling::Zoh { ts: 1e-3 }).unwrap();
//! assert!(worst(&damping) > 0.95);
//! ```

mod closed_loop;
mod controller;
mod design;
mod params;
mod plant;
mod report;

pub use closed_loop::{LoopRms, LoopRun, SensorLoop, DEFAULT_ANTI_ALIAS_HZ};
pub use controller::{Accelerations, Controller, Limits, Status, DEFAULT_CORNER_HZ};
pub use design::{Design, Sampling, Weights, PUBLISHED_GAINS};
pub use params::{Actuator, FloorFilter, Seat};
pub use plant::output;
pub use report::{band_rms_from_psd, RmsReport, RmsValues, Spectra, TradeoffPoint};
