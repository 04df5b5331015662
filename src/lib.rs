//! lqcontrol (docs filled below)
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod error;
pub mod linalg;
pub mod lti;

pub use error::{Error, Result};
pub use linalg::expm::expm;
pub use lti::{Domain, StateSpace};
