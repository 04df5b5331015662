//! The crate's one error type.
//!
//! Every variant carries the numbers that made the input or the problem unacceptable, so that a
//! message such as "argument `r` is not positive definite: smallest pivot -1.0e-3" tells the user
//! which argument to look at and by how much it misses.

use num_complex::Complex64;
use std::fmt;

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong in `lqcontrol`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A matrix argument has the wrong shape.
    Shape {
        /// The argument's name, as in the function's signature (`"a"`, `"q"`, ...).
        argument: &'static str,
        /// What was expected, e.g. `"6×6 (square, like a)"`.
        expected: String,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
    },
    /// An argument contains NaN or an infinity.
    NonFinite {
        /// The argument's name.
        argument: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A scalar parameter is out of its admissible range (sample time, mass, weight, ...).
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The condition it violates, e.g. `"must be finite and > 0"`.
        requirement: &'static str,
    },
    /// A matrix that must be symmetric is not, beyond rounding of its own size.
    NotSymmetric {
        /// The argument's name.
        argument: &'static str,
        /// max |M − Mᵀ| found.
        asymmetry: f64,
        /// The tolerance it was compared with (scaled by the matrix's size and norm).
        tolerance: f64,
    },
    /// A matrix that must be positive definite is not.
    NotPositiveDefinite {
        /// The argument's name.
        argument: &'static str,
        /// Its smallest eigenvalue (or a pivot that shows indefiniteness).
        min_eigenvalue: f64,
    },
    /// A matrix that must be positive semidefinite has a clearly negative eigenvalue.
    NotPositiveSemidefinite {
        /// The argument's name.
        argument: &'static str,
        /// Its smallest eigenvalue, in the units that give it a unit diagonal (scaled by powers
        /// of 2: D⁻¹AD⁻¹, dᵢ ≈ √aᵢᵢ), where the test is made.
        min_eigenvalue: f64,
        /// The rounding tolerance it was compared with (in the same units).
        tolerance: f64,
    },
    /// A matrix that must be inverted is singular to working precision.
    Singular {
        /// What the matrix is (`"e"`, `"R + BᵀXB"`, `"U11"`, ...).
        what: &'static str,
        /// Its estimated reciprocal condition number in the 1-norm.
        rcond: f64,
    },
    /// A Sylvester, Lyapunov or Stein equation is singular or nearly so: two eigenvalues combine
    /// to (nearly) zero, λᵢ + μⱼ ≈ 0 (continuous) or λᵢ μⱼ ≈ 1 (discrete).
    SingularEquation {
        /// The equation (`"lyap"`, `"dlyap"`, `"sylvester"`).
        equation: &'static str,
        /// The first eigenvalue of the pair.
        lambda: Complex64,
        /// The second eigenvalue of the pair.
        mu: Complex64,
        /// |λ + μ| (continuous) or |λμ − 1| (discrete).
        gap: f64,
        /// The threshold below which the equation is declared singular.
        tolerance: f64,
    },
    /// A Hamiltonian or symplectic spectrum has eigenvalues on (or within rounding of) the
    /// stability boundary, so no stabilising Riccati solution can be computed reliably.
    EigenvalueOnBoundary {
        /// `"care"` or `"dare"`.
        equation: &'static str,
        /// The offending eigenvalue.
        eigenvalue: Complex64,
        /// Its distance from the boundary (|Re λ| or ||λ| − 1|).
        distance: f64,
        /// The tolerance the distance was compared with.
        tolerance: f64,
    },
    /// The Riccati equation has no stabilising solution (e.g. (A, B) not stabilisable), or the
    /// computed one does not stabilise the closed loop.
    NoStabilizingSolution {
        /// `"care"` or `"dare"`.
        equation: &'static str,
        /// Why, in words.
        reason: String,
        /// The closed-loop poles that are not stable (may be empty if the failure is structural).
        unstable_poles: Vec<Complex64>,
    },
    /// A system that must be stable is not.
    Unstable {
        /// What needed stability (`"covar"`, `"h2_norm"`, `"design"` ...).
        context: &'static str,
        /// The poles on or outside the stability boundary.
        poles: Vec<Complex64>,
    },
    /// A function for continuous-time systems was given a discrete one or vice versa.
    WrongDomain {
        /// The function called.
        function: &'static str,
        /// The domain it requires: `"continuous"` or `"discrete"`.
        expected: &'static str,
    },
    /// Two systems to be connected are not in the same domain: one continuous and one discrete,
    /// or discrete with different sample times.
    DomainMismatch {
        /// The function called (`"series"`, `"parallel"`, `"feedback"`).
        function: &'static str,
        /// The first system's sample time (`None`: continuous).
        first_ts: Option<f64>,
        /// The second system's sample time (`None`: continuous).
        second_ts: Option<f64>,
    },
    /// An index range (inputs or outputs) does not fit the system.
    IndexOutOfRange {
        /// The argument's name.
        argument: &'static str,
        /// The offending index.
        index: usize,
        /// The number of available items.
        len: usize,
    },
    /// An iterative kernel did not converge.
    NoConvergence {
        /// The algorithm (`"real Schur QR iteration"`, ...).
        algorithm: &'static str,
        /// Iterations spent.
        iterations: usize,
    },
    /// A block swap of the Schur reordering was rejected by the stability test (LAPACK's
    /// `dlaexc` INFO = 1): the two blocks have too close eigenvalues.
    SwapRejected {
        /// Index of the first row of the upper block.
        position: usize,
        /// The size of the element that should have been zero.
        residual: f64,
        /// The threshold it exceeded.
        threshold: f64,
    },
    /// A result does not fit in double precision (an entry overflowed to ±∞ or became NaN),
    /// e.g. the solution of an equation whose data are near the top of the f64 range.
    Overflow {
        /// What overflowed (`"lyap solution"`, `"e^A"`, …).
        what: &'static str,
    },
    /// A solver could not reach the accuracy it promises.
    AccuracyNotMet {
        /// The solver.
        solver: &'static str,
        /// Achieved relative residual.
        residual: f64,
        /// The bound it should meet.
        tolerance: f64,
    },
}

fn fmt_poles(poles: &[Complex64]) -> String {
    let shown: Vec<String> = poles
        .iter()
        .take(8)
        .map(|p| format!("{:.6e}{:+.6e}i", p.re, p.im))
        .collect();
    let more = if poles.len() > 8 {
        format!(" (and {} more)", poles.len() - 8)
    } else {
        String::new()
    };
    format!("[{}]{}", shown.join(", "), more)
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Shape {
                argument,
                expected,
                rows,
                cols,
            } => write!(
                f,
                "argument `{argument}` has shape {rows}×{cols}, expected {expected}"
            ),
            Error::NonFinite {
                argument,
                row,
                col,
                value,
            } => write!(
                f,
                "argument `{argument}` has a non-finite entry {value} at ({row}, {col})"
            ),
            Error::InvalidParameter {
                name,
                value,
                requirement,
            } => write!(f, "parameter `{name}` = {value:e} {requirement}"),
            Error::NotSymmetric {
                argument,
                asymmetry,
                tolerance,
            } => write!(
                f,
                "argument `{argument}` is not symmetric: max |M − Mᵀ| = {asymmetry:.3e} exceeds {tolerance:.3e}"
            ),
            Error::NotPositiveDefinite {
                argument,
                min_eigenvalue,
            } => write!(
                f,
                "argument `{argument}` is not positive definite: smallest eigenvalue {min_eigenvalue:.6e}"
            ),
            Error::NotPositiveSemidefinite {
                argument,
                min_eigenvalue,
                tolerance,
            } => write!(
                f,
                "argument `{argument}` is not positive semidefinite: smallest eigenvalue {min_eigenvalue:.6e} < −{tolerance:.3e}"
            ),
            Error::Singular { what, rcond } => write!(
                f,
                "{what} is singular to working precision (reciprocal condition {rcond:.3e})"
            ),
            Error::SingularEquation {
                equation,
                lambda,
                mu,
                gap,
                tolerance,
            } => write!(
                f,
                "{equation}: the equation is (nearly) singular, eigenvalues {:.6e}{:+.6e}i and {:.6e}{:+.6e}i combine to a gap {gap:.3e} ≤ {tolerance:.3e}",
                lambda.re, lambda.im, mu.re, mu.im
            ),
            Error::EigenvalueOnBoundary {
                equation,
                eigenvalue,
                distance,
                tolerance,
            } => {
                write!(
                    f,
                    "{equation}: eigenvalue {:.6e}{:+.6e}i cannot be separated from the stability boundary ",
                    eigenvalue.re, eigenvalue.im
                )?;
                if tolerance.is_infinite() {
                    write!(f, "(distance {distance:.3e}, and the eigenvalue is defective: its condition number is infinite, so no distance resolves its side)")?;
                } else {
                    write!(f, "(distance {distance:.3e} ≤ {tolerance:.3e}, a threshold that grows with the eigenvalue's condition number)")?;
                }
                write!(f, "; no stabilising solution can be computed reliably")
            }
            Error::NoStabilizingSolution {
                equation,
                reason,
                unstable_poles,
            } => {
                write!(f, "{equation}: no stabilising solution: {reason}")?;
                if !unstable_poles.is_empty() {
                    write!(f, "; unstable closed-loop poles {}", fmt_poles(unstable_poles))?;
                }
                Ok(())
            }
            Error::Unstable { context, poles } => write!(
                f,
                "{context}: the system is not stable; poles on or beyond the boundary: {}",
                fmt_poles(poles)
            ),
            Error::WrongDomain { function, expected } => {
                write!(f, "{function} needs a {expected}-time system")
            }
            Error::DomainMismatch {
                function,
                first_ts,
                second_ts,
            } => {
                let describe = |ts: &Option<f64>| match ts {
                    None => "continuous".to_string(),
                    Some(ts) => format!("discrete with Ts = {ts:e} s"),
                };
                write!(
                    f,
                    "{function}: the systems are not in the same domain (first {}, second {})",
                    describe(first_ts),
                    describe(second_ts)
                )
            }
            Error::IndexOutOfRange {
                argument,
                index,
                len,
            } => write!(
                f,
                "argument `{argument}`: index {index} is out of range for {len} items"
            ),
            Error::NoConvergence {
                algorithm,
                iterations,
            } => write!(f, "{algorithm} did not converge in {iterations} iterations"),
            Error::SwapRejected {
                position,
                residual,
                threshold,
            } => write!(
                f,
                "Schur reordering: swapping the blocks at row {position} was rejected ({residual:.3e} > {threshold:.3e}); the eigenvalues are too close to separate"
            ),
            Error::Overflow { what } => {
                write!(f, "{what} overflows the range of f64 (an entry is ±∞ or NaN)")
            }
            Error::AccuracyNotMet {
                solver,
                residual,
                tolerance,
            } => {
                write!(
                    f,
                    "{solver}: relative residual {residual:.3e} does not meet the bound {tolerance:.3e}; the equation is too ill-conditioned to be solved to that accuracy in double precision"
                )?;
                if matches!(*solver, "care" | "dare") {
                    write!(f, " (a looser bound can be requested, e.g. `Care::max_residual`)")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for Error {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_boundary_eigenvalue_with_an_infinite_threshold_is_reported_as_defective() {
        let refusal = |tolerance| Error::EigenvalueOnBoundary {
            equation: "dare",
            eigenvalue: Complex64::new(1.0, 1e-303),
            distance: 7.9e-312,
            tolerance,
        };
        let defective = refusal(f64::INFINITY).to_string();
        assert!(
            defective.contains("defective") && !defective.contains("inf,"),
            "{defective}"
        );
        let resolved = refusal(1e-14).to_string();
        assert!(resolved.contains("≤ 1.000e-14"), "{resolved}");
    }
}
