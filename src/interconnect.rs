//! Interconnections of state-space systems: [`StateSpace::series`], [`StateSpace::parallel`]
//! and [`StateSpace::feedback`] (MATLAB's and python-control's `series`, `parallel` and
//! `feedback`). The result's state is [x₁; x₂], the first system's states first (as
//! python-control orders them); both systems must share their domain and sample time.
//!
//! Built on the public API of [`StateSpace`] only: block matrices of the two realisations, no
//! inverse but the one the feedback loop's well-posedness requires, which is an LU solve with
//! its condition checked.

use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::{lu_checked_equilibrated, mul};
use crate::lti::{Domain, StateSpace};
use faer::{Mat, MatRef};

/// The sign with which the feedback path's output enters the forward path's input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// u₁ = r − y₂ (MATLAB's and python-control's default).
    Negative,
    /// u₁ = r + y₂.
    Positive,
}

impl FeedbackSign {
    fn value(self) -> f64 {
        match self {
            FeedbackSign::Negative => -1.0,
            FeedbackSign::Positive => 1.0,
        }
    }
}

/// Sample times closer than this (relative) are the same: 10⁻³ computed as 1/1000 and as
/// 0.1·0.01 differ in the last bit.
const SAME_SAMPLE_TIME: f64 = 4.0 * f64::EPSILON;

impl StateSpace {
    /// The cascade u → `self` → `next` → y (MATLAB's `series(sys1, sys2)`, the product
    /// sys2·sys1): transfer function G₂G₁, state [x₁; x₂],
    /// A = [[A₁, 0], [B₂C₁, A₂]], B = [B₁; B₂D₁], C = [D₂C₁, C₂], D = D₂D₁.
    ///
    /// # Errors
    /// [`Error::Shape`] unless `next` has as many inputs as `self` has outputs;
    /// [`Error::DomainMismatch`] unless both are continuous or both discrete with the same
    /// sample time.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::StateSpace;
    /// let lag = |p: f64| StateSpace::continuous(
    ///     mat![[-p]].as_ref(), mat![[1.0]].as_ref(), mat![[p]].as_ref(), mat![[0.0]].as_ref(),
    /// ).unwrap();
    /// // p/(s + p) twice: unit dc gain, two states.
    /// let both = lag(1.0).series(&lag(10.0)).unwrap();
    /// assert_eq!(both.n_states(), 2);
    /// assert!((both.dcgain().unwrap()[(0, 0)] - 1.0).abs() < 1e-15);
    /// ```
    pub fn series(&self, next: &StateSpace) -> Result<StateSpace> {
        let domain = common_domain("series", self, next)?;
        check_port(
            "next",
            next,
            Port::Inputs,
            self.n_outputs(),
            "outputs of the first system",
        )?;
        let (n1, n2) = (self.n_states(), next.n_states());
        let a = blocks(
            [
                &[self.a(), zeros(n1, n2)],
                &[mul(next.b(), self.c()).as_ref(), next.a()],
            ],
            n1 + n2,
            n1 + n2,
        );
        let b = stacked(&[self.b(), mul(next.b(), self.d()).as_ref()]);
        let c = side_by_side(&[mul(next.d(), self.c()).as_ref(), next.c()]);
        let d = mul(next.d(), self.d());
        StateSpace::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), domain)
    }

    /// The sum of `self` and `other` driven by the same input (MATLAB's `parallel`):
    /// transfer function G₁ + G₂, state [x₁; x₂], A = diag(A₁, A₂), B = [B₁; B₂],
    /// C = [C₁, C₂], D = D₁ + D₂.
    ///
    /// # Errors
    /// [`Error::Shape`] unless both have the same numbers of inputs and of outputs;
    /// [`Error::DomainMismatch`] as for [`StateSpace::series`].
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::StateSpace;
    /// // 1/(s + 1) + 1: dc gain 2, a direct feedthrough of 1.
    /// let lag = StateSpace::continuous(
    ///     mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[0.0]].as_ref(),
    /// ).unwrap();
    /// let gain = StateSpace::continuous(
    ///     faer::Mat::<f64>::zeros(0, 0).as_ref(), faer::Mat::<f64>::zeros(0, 1).as_ref(),
    ///     faer::Mat::<f64>::zeros(1, 0).as_ref(), mat![[1.0]].as_ref(),
    /// ).unwrap();
    /// let sum = lag.parallel(&gain).unwrap();
    /// assert!((sum.dcgain().unwrap()[(0, 0)] - 2.0).abs() < 1e-15);
    /// assert_eq!(sum.d()[(0, 0)], 1.0);
    /// ```
    pub fn parallel(&self, other: &StateSpace) -> Result<StateSpace> {
        let domain = common_domain("parallel", self, other)?;
        check_port(
            "other",
            other,
            Port::Inputs,
            self.n_inputs(),
            "inputs of the first system",
        )?;
        check_port(
            "other",
            other,
            Port::Outputs,
            self.n_outputs(),
            "outputs of the first system",
        )?;
        let (n1, n2) = (self.n_states(), other.n_states());
        let a = blocks(
            [&[self.a(), zeros(n1, n2)], &[zeros(n2, n1), other.a()]],
            n1 + n2,
            n1 + n2,
        );
        let b = stacked(&[self.b(), other.b()]);
        let c = side_by_side(&[self.c(), other.c()]);
        let d = self.d() + other.d();
        StateSpace::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), domain)
    }

    /// The closed loop of `self` (forward path, input u₁ and output y₁ = y) with
    /// `feedback_path` in the return path (input y₁, output y₂), u₁ = r ± y₂ (MATLAB's
    /// `feedback(sys1, sys2, sign)`): transfer function (I ∓ G₁G₂)⁻¹G₁ from r to y, state
    /// [x₁; x₂].
    ///
    /// With E = I − sD₁D₂ (s = ±1) the loop's algebraic equation y₁ = C₁x₁ + D₁(r + s(C₂x₂ +
    /// D₂y₁)) gives y₁ = E⁻¹(C₁x₁ + sD₁C₂x₂ + D₁r), and the closed loop is written from it:
    /// C = E⁻¹[C₁, sD₁C₂], D = E⁻¹D₁, u₁ = sD₂(Cx + Dr) + [0, sC₂]x + r,
    /// A = diag(A₁, A₂) + [B₁(u₁'s x part); B₂C], B = [B₁(I + sD₂D); B₂D].
    ///
    /// # Errors
    /// [`Error::Shape`] unless `feedback_path` has as many inputs as `self` has outputs and as
    /// many outputs as it has inputs; [`Error::DomainMismatch`] as for [`StateSpace::series`];
    /// [`Error::Singular`] when the loop is not well posed: E = I − sD₁D₂ singular to working
    /// precision (reciprocal condition ≤ p·ε with its rows and columns equilibrated by powers of
    /// 2, so that outputs in different units do not count as singularity), the feedthroughs
    /// alone forming an algebraic loop without a unique solution.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::{FeedbackSign, StateSpace};
    /// // An integrator 1/s with unit negative feedback is the lag 1/(s + 1).
    /// let integrator = StateSpace::continuous(
    ///     mat![[0.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[0.0]].as_ref(),
    /// ).unwrap();
    /// let unit = StateSpace::continuous(
    ///     faer::Mat::<f64>::zeros(0, 0).as_ref(), faer::Mat::<f64>::zeros(0, 1).as_ref(),
    ///     faer::Mat::<f64>::zeros(1, 0).as_ref(), mat![[1.0]].as_ref(),
    /// ).unwrap();
    /// let closed = integrator.feedback(&unit, FeedbackSign::Negative).unwrap();
    /// assert_eq!(closed.a()[(0, 0)], -1.0);
    /// assert!((closed.dcgain().unwrap()[(0, 0)] - 1.0).abs() < 1e-15);
    /// ```
    pub fn feedback(&self, feedback_path: &StateSpace, sign: FeedbackSign) -> Result<StateSpace> {
        let domain = common_domain("feedback", self, feedback_path)?;
        let (m1, p1) = (self.n_inputs(), self.n_outputs());
        check_port(
            "feedback_path",
            feedback_path,
            Port::Inputs,
            p1,
            "outputs of the forward path",
        )?;
        check_port(
            "feedback_path",
            feedback_path,
            Port::Outputs,
            m1,
            "inputs of the forward path",
        )?;
        let s = sign.value();
        let (n1, n2) = (self.n_states(), feedback_path.n_states());
        let (d1, d2) = (self.d(), feedback_path.d());
        let loop_matrix = padded::identity(p1, p1) - mul(d1, d2) * faer::Scale(s);
        let well_posed = lu_checked_equilibrated(
            "I − sign·D₁D₂ (the loop's algebraic equation)",
            loop_matrix.as_ref(),
        )?;
        // [C, D] = E⁻¹[C₁, sD₁C₂, D₁]: one solve for the whole output map.
        let d1_c2 = mul(d1, feedback_path.c()) * faer::Scale(s);
        let output_map = well_posed.solve(side_by_side(&[self.c(), d1_c2.as_ref(), d1]).as_ref());
        let c = output_map.subcols(0, n1 + n2).to_padded();
        let d = output_map.subcols(n1 + n2, m1).to_padded();
        // u₁ = sD₂y₁ + sC₂x₂ + r.
        let mut u_state = mul(d2, c.as_ref()) * faer::Scale(s);
        let c2 = feedback_path.c();
        for j in 0..n2 {
            for i in 0..m1 {
                u_state[(i, n1 + j)] += s * c2[(i, j)];
            }
        }
        let u_input = padded::identity(m1, m1) + mul(d2, d.as_ref()) * faer::Scale(s);
        let mut a = blocks(
            [
                &[self.a(), zeros(n1, n2)],
                &[zeros(n2, n1), feedback_path.a()],
            ],
            n1 + n2,
            n1 + n2,
        );
        a += stacked(&[
            mul(self.b(), u_state.as_ref()).as_ref(),
            mul(feedback_path.b(), c.as_ref()).as_ref(),
        ]);
        let b = stacked(&[
            mul(self.b(), u_input.as_ref()).as_ref(),
            mul(feedback_path.b(), d.as_ref()).as_ref(),
        ]);
        StateSpace::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), domain)
    }
}

/// The domain both systems share, or [`Error::DomainMismatch`].
fn common_domain(
    function: &'static str,
    first: &StateSpace,
    second: &StateSpace,
) -> Result<Domain> {
    match (first.domain(), second.domain()) {
        (Domain::Continuous, Domain::Continuous) => Ok(Domain::Continuous),
        (Domain::Discrete { ts: t1 }, Domain::Discrete { ts: t2 })
            if (t1 - t2).abs() <= SAME_SAMPLE_TIME * t1.max(t2) =>
        {
            Ok(Domain::Discrete { ts: t1 })
        }
        _ => Err(Error::DomainMismatch {
            function,
            first_ts: first.ts(),
            second_ts: second.ts(),
        }),
    }
}

/// The side of a system a connection joins.
#[derive(Clone, Copy)]
enum Port {
    Inputs,
    Outputs,
}

/// [`Error::Shape`] unless `sys` has `count` inputs or outputs (`port`), matching `what` of the
/// other system; the shape reported is the system's (outputs × inputs, as its D).
fn check_port(
    argument: &'static str,
    sys: &StateSpace,
    port: Port,
    count: usize,
    what: &str,
) -> Result<()> {
    let (found, name) = match port {
        Port::Inputs => (sys.n_inputs(), "inputs"),
        Port::Outputs => (sys.n_outputs(), "outputs"),
    };
    if found == count {
        return Ok(());
    }
    Err(Error::Shape {
        argument,
        expected: format!("a system with {count} {name} (the {what})"),
        rows: sys.n_outputs(),
        cols: sys.n_inputs(),
    })
}

/// An r×c zero block, borrowed from a shared empty-or-zero matrix.
fn zeros(rows: usize, cols: usize) -> MatRef<'static, f64> {
    faer::MatRef::from_repeated_ref(&0.0, rows, cols)
}

/// The 2×2 block matrix [[M₁₁, M₁₂], [M₂₁, M₂₂]] of the given total size.
fn blocks(rows_of_blocks: [&[MatRef<'_, f64>; 2]; 2], rows: usize, cols: usize) -> Mat<f64> {
    let top = rows_of_blocks[0][0].nrows();
    let left = rows_of_blocks[0][0].ncols();
    padded::from_fn(rows, cols, |i, j| {
        let (bi, ii) = if i < top { (0, i) } else { (1, i - top) };
        let (bj, jj) = if j < left { (0, j) } else { (1, j - left) };
        rows_of_blocks[bi][bj][(ii, jj)]
    })
}

/// The blocks one above the other (equal column counts).
fn stacked(parts: &[MatRef<'_, f64>]) -> Mat<f64> {
    concatenated(parts, Join::Stacked)
}

/// The blocks side by side (equal row counts).
fn side_by_side(parts: &[MatRef<'_, f64>]) -> Mat<f64> {
    concatenated(parts, Join::SideBySide)
}

/// How [`concatenated`] joins its blocks.
#[derive(Clone, Copy)]
enum Join {
    Stacked,
    SideBySide,
}

fn concatenated(parts: &[MatRef<'_, f64>], join: Join) -> Mat<f64> {
    let (rows, cols) = match join {
        Join::Stacked => (parts.iter().map(|p| p.nrows()).sum(), parts[0].ncols()),
        Join::SideBySide => (parts[0].nrows(), parts.iter().map(|p| p.ncols()).sum()),
    };
    let mut out = padded::zeros(rows, cols);
    let mut offset = 0;
    for p in parts {
        let ((i, j), size) = match join {
            Join::Stacked => ((offset, 0), p.nrows()),
            Join::SideBySide => ((0, offset), p.ncols()),
        };
        out.as_mut()
            .submatrix_mut(i, j, p.nrows(), p.ncols())
            .copy_from(p);
        offset += size;
    }
    out
}
