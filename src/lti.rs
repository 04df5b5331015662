//! Linear time-invariant systems in state-space form.
//!
//! Continuous: ẋ = A x + B u, y = C x + D u. Discrete (sample time Ts): x⁺ = A x + B u,
//! y = C x + D u. Matrices are validated once, at construction: shapes, finiteness, Ts.

use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::{self, check_finite, check_shape, mul};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use num_complex::Complex64;
use std::ops::Range;

/// Time domain of a system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// Continuous time (ẋ = A x + B u).
    Continuous,
    /// Discrete time with sample time `ts` seconds (x⁺ = A x + B u).
    Discrete {
        /// Sample time in seconds, finite and > 0.
        ts: f64,
    },
}

/// A validated state-space system (A, B, C, D) with n states, m inputs and p outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    domain: Domain,
}

/// Relative margin used by [`StateSpace::is_stable`]: a continuous pole counts as stable when
/// Re λ < −`STABILITY_MARGIN`·‖D⁻¹AD‖₁, D the diagonal balancing of A (relative: stability
/// depends neither on the time unit nor on the state units); a discrete one when
/// |λ| < 1 − `STABILITY_MARGIN`.
pub const STABILITY_MARGIN: f64 = 1e3 * f64::EPSILON;

impl StateSpace {
    /// A continuous-time system ẋ = A x + B u, y = C x + D u.
    ///
    /// # Errors
    /// [`Error::Shape`] unless A is n×n, B n×m, C p×n and D p×m; [`Error::NonFinite`] for NaN/∞.
    /// n = 0 (a pure gain y = D u) is allowed.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::StateSpace;
    /// // First-order lag 1/(s + 2).
    /// let sys = StateSpace::continuous(
    ///     mat![[-2.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[0.0]].as_ref(),
    /// ).unwrap();
    /// assert_eq!(sys.n_states(), 1);
    /// assert!((sys.dcgain().unwrap()[(0, 0)] - 0.5).abs() < 1e-15);
    /// ```
    pub fn continuous(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
    ) -> Result<Self> {
        Self::new(a, b, c, d, Domain::Continuous)
    }

    /// A discrete-time system x⁺ = A x + B u, y = C x + D u with sample time `ts` seconds.
    ///
    /// # Errors
    /// As [`StateSpace::continuous`], and [`Error::InvalidParameter`] unless `ts` is finite and > 0.
    pub fn discrete(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        ts: f64,
    ) -> Result<Self> {
        check_sample_time(ts)?;
        Self::new(a, b, c, d, Domain::Discrete { ts })
    }

    /// A system in the given domain (validated as the two constructors above).
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        domain: Domain,
    ) -> Result<Self> {
        if let Domain::Discrete { ts } = domain {
            check_sample_time(ts)?;
        }
        let n = a.nrows();
        check_shape("a", a, n, n, "square")?;
        let m = b.ncols();
        check_shape("b", b, n, m, "rows = states of a")?;
        let p = c.nrows();
        check_shape("c", c, p, n, "columns = states of a")?;
        check_shape("d", d, p, m, "rows of c × columns of b")?;
        for (name, mat) in [("a", a), ("b", b), ("c", c), ("d", d)] {
            check_finite(name, mat)?;
        }
        Ok(Self {
            a: a.to_padded(),
            b: b.to_padded(),
            c: c.to_padded(),
            d: d.to_padded(),
            domain,
        })
    }

    /// The state matrix A (n×n).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// The input matrix B (n×m).
    pub fn b(&self) -> MatRef<'_, f64> {
        self.b.as_ref()
    }
    /// The output matrix C (p×n).
    pub fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    /// The feedthrough matrix D (p×m).
    pub fn d(&self) -> MatRef<'_, f64> {
        self.d.as_ref()
    }
    /// The time domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }
    /// Sample time in seconds for a discrete system, `None` for a continuous one.
    pub fn ts(&self) -> Option<f64> {
        match self.domain {
            Domain::Continuous => None,
            Domain::Discrete { ts } => Some(ts),
        }
    }
    /// `true` for a continuous-time system.
    pub fn is_continuous(&self) -> bool {
        self.domain == Domain::Continuous
    }
    /// `Ok` for a continuous-time system, else [`Error::WrongDomain`] naming `function`.
    pub(crate) fn require_continuous(&self, function: &'static str) -> Result<()> {
        self.require(function, true)
    }
    /// `Ok` for a discrete-time system, else [`Error::WrongDomain`] naming `function`.
    pub(crate) fn require_discrete(&self, function: &'static str) -> Result<()> {
        self.require(function, false)
    }
    fn require(&self, function: &'static str, continuous: bool) -> Result<()> {
        if self.is_continuous() == continuous {
            return Ok(());
        }
        Err(Error::WrongDomain {
            function,
            expected: if continuous { "continuous" } else { "discrete" },
        })
    }
    /// Number of states n.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The poles (eigenvalues of A), from the real Schur form of the diagonally balanced A
    /// (see [`crate::linalg::schur::eigenvalues`]: states in very different units do not cost
    /// accuracy).
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the QR iteration fails (not observed in practice).
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        linalg::schur::eigenvalues(self.a())
    }

    /// Asymptotic stability: every continuous pole has Re λ < −[`STABILITY_MARGIN`]·‖D⁻¹AD‖₁
    /// (D: the diagonal balancing of A, as in [`crate::linalg::schur::eigenvalues`]);
    /// every discrete pole |λ| < 1 − [`STABILITY_MARGIN`]. The margin keeps a pole that is on the
    /// boundary up to rounding (an integrator perturbed by ε) from counting as stable; being
    /// relative to the balanced ‖A‖₁, the verdict depends neither on the time unit nor on the
    /// units of the states.
    /// A system without states is stable.
    pub fn is_stable(&self) -> Result<bool> {
        Ok(self.unstable_poles()?.is_empty())
    }

    /// The poles that fail the test of [`StateSpace::is_stable`].
    pub fn unstable_poles(&self) -> Result<Vec<Complex64>> {
        let scale = linalg::balance::balanced_norm1(self.a());
        Ok(self.unstable_among(&self.poles()?, scale))
    }

    /// The members of `poles` (eigenvalues of A) that fail the test of [`StateSpace::is_stable`],
    /// `scale` being ‖D⁻¹AD‖₁ (computed by the caller, which has balanced A already).
    pub(crate) fn unstable_among(&self, poles: &[Complex64], scale: f64) -> Vec<Complex64> {
        poles
            .iter()
            .copied()
            .filter(|p| match self.domain {
                Domain::Continuous => p.re >= -STABILITY_MARGIN * scale,
                Domain::Discrete { .. } => p.norm() >= 1.0 - STABILITY_MARGIN,
            })
            .collect()
    }

    /// Frequency response at the angular frequencies `w` (rad/s): H(jω) = C (jωI − A)⁻¹ B + D,
    /// or H(e^{jωTs}) for a discrete system, one p×m complex matrix per frequency. Each value is
    /// obtained by an LU solve with (sI − A), never by forming an inverse, in diagonally balanced
    /// state coordinates (D⁻¹AD, D⁻¹B, CD; powers of 2, the transfer function unchanged) so that
    /// states in very different units do not make (sI − A) look singular.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite frequency; [`Error::Singular`] when s is a pole;
    /// [`Error::Overflow`] when a value does not fit in f64 (C = 10¹⁵⁰ against B = 10³⁰⁰).
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::StateSpace;
    /// let lag = StateSpace::continuous(
    ///     mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), mat![[0.0]].as_ref(),
    /// ).unwrap();
    /// let h = lag.freqresp(&[1.0]).unwrap();           // 1/(j + 1) = (1 − j)/2
    /// assert!((h[0][(0, 0)].re - 0.5).abs() < 1e-15 && (h[0][(0, 0)].im + 0.5).abs() < 1e-15);
    /// ```
    pub fn freqresp(&self, w: &[f64]) -> Result<Vec<Mat<Complex64>>> {
        let (n, m, p) = (self.n_states(), self.n_inputs(), self.n_outputs());
        let mut out = Vec::with_capacity(w.len());
        let balanced = self.balanced_coordinates();
        let (a, b, c) = balanced.as_ref().map_or(
            (self.a.as_ref(), self.b.as_ref(), self.c.as_ref()),
            |(a, b, c)| (a.as_ref(), b.as_ref(), c.as_ref()),
        );
        let bc = padded::from_fn(n, m, |i, j| Complex64::new(b[(i, j)], 0.0));
        for (k, &wk) in w.iter().enumerate() {
            if !wk.is_finite() {
                return Err(Error::NonFinite {
                    argument: "w",
                    row: k,
                    col: 0,
                    value: wk,
                });
            }
            let s = match self.domain {
                Domain::Continuous => Complex64::new(0.0, wk),
                Domain::Discrete { ts } => Complex64::from_polar(1.0, wk * ts),
            };
            let si_a = padded::from_fn(n, n, |i, j| {
                let diag = if i == j { s } else { Complex64::new(0.0, 0.0) };
                diag - a[(i, j)]
            });
            let x = solve_complex(si_a.as_ref(), bc.as_ref(), s)?;
            let h = padded::from_fn(p, m, |i, j| {
                let mut v = Complex64::new(self.d[(i, j)], 0.0);
                for t in 0..n {
                    v += c[(i, t)] * x[(t, j)];
                }
                v
            });
            let finite = (0..m)
                .all(|j| (0..p).all(|i| h[(i, j)].re.is_finite() && h[(i, j)].im.is_finite()));
            if !finite {
                return Err(Error::Overflow {
                    what: "the frequency response",
                });
            }
            out.push(h);
        }
        Ok(out)
    }

    /// Steady-state (zero-frequency) gain: D − C A⁻¹ B (continuous) or D + C (I − A)⁻¹ B
    /// (discrete).
    ///
    /// # Errors
    /// [`Error::Singular`] when the system has a pole at s = 0 (z = 1): the gain is infinite;
    /// [`Error::Overflow`] when it does not fit in f64.
    pub fn dcgain(&self) -> Result<Mat<f64>> {
        let n = self.n_states();
        let balanced = self.balanced_coordinates();
        let (a, b, c) = balanced.as_ref().map_or(
            (self.a.as_ref(), self.b.as_ref(), self.c.as_ref()),
            |(a, b, c)| (a.as_ref(), b.as_ref(), c.as_ref()),
        );
        let m_shift = match self.domain {
            Domain::Continuous => padded::from_fn(n, n, |i, j| -a[(i, j)]),
            Domain::Discrete { .. } => {
                padded::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - a[(i, j)])
            }
        };
        let lu = linalg::lu_checked(
            "dcgain: sI − A at s = 0 (zI − A at z = 1 when discrete; a pole there)",
            m_shift.as_ref(),
        )?;
        let x = lu.solve(b);
        let mut g = self.d.clone();
        linalg::mul_add(&mut g, c, x.as_ref(), 1.0);
        linalg::check_result("the dc gain", g.as_ref())?;
        Ok(g)
    }

    /// The same system in balanced state coordinates x = Dx̃ — (D⁻¹AD, D⁻¹B, CD) with D of
    /// powers of 2, so exactly — or `None` when A is balanced already. The transfer function is
    /// unchanged, but (sI − A) of a plant whose states are in very different units is as badly
    /// scaled as A: its LU was refused as singular away from any pole (rcond 2·10⁻¹⁸ in a
    /// change-of-units test), the balanced one is not.
    fn balanced_coordinates(&self) -> Option<(Mat<f64>, Mat<f64>, Mat<f64>)> {
        let (d, a) = linalg::balance::balance(self.a())?;
        let (n, m, p) = (self.n_states(), self.n_inputs(), self.n_outputs());
        Some((
            a,
            padded::from_fn(n, m, |i, j| self.b[(i, j)] / d[i]),
            padded::from_fn(p, n, |i, j| self.c[(i, j)] * d[j]),
        ))
    }

    /// Closes u_c = −K x on the inputs `control_inputs` (a contiguous range); the other inputs
    /// remain, in their order, as exogenous inputs:
    /// A_cl = A − B_c K, B_cl = B_e, C_cl = C − D_c K, D_cl = D_e.
    ///
    /// # Errors
    /// [`Error::IndexOutOfRange`] for a range beyond the inputs; [`Error::Shape`] unless K is
    /// (len of range)×n; [`Error::NonFinite`] for NaN/∞ in K.
    ///
    /// # Example
    /// ```
    /// use faer::mat;
    /// use lqcontrol::StateSpace;
    /// // Double integrator with inputs [u, w]; closing u = −[1 2] x leaves w as input.
    /// let sys = StateSpace::continuous(
    ///     mat![[0.0, 1.0], [0.0, 0.0]].as_ref(), mat![[0.0, 0.0], [1.0, 1.0]].as_ref(),
    ///     mat![[1.0, 0.0]].as_ref(), mat![[0.0, 0.0]].as_ref(),
    /// ).unwrap();
    /// let cl = sys.with_state_feedback(mat![[1.0, 2.0]].as_ref(), 0..1).unwrap();
    /// assert_eq!(cl.n_inputs(), 1);
    /// assert!(cl.is_stable().unwrap()); // s² + 2s + 1
    /// ```
    pub fn with_state_feedback(
        &self,
        k: MatRef<'_, f64>,
        control_inputs: Range<usize>,
    ) -> Result<Self> {
        let (n, m) = (self.n_states(), self.n_inputs());
        if control_inputs.end > m || control_inputs.start > control_inputs.end {
            return Err(Error::IndexOutOfRange {
                argument: "control_inputs",
                index: control_inputs.end.max(control_inputs.start),
                len: m,
            });
        }
        let mc = control_inputs.len();
        check_shape("k", k, mc, n, "controlled inputs × states")?;
        check_finite("k", k)?;
        let bc = self.b.subcols(control_inputs.start, mc);
        let dc = self.d.subcols(control_inputs.start, mc);
        let a = &self.a - mul(bc, k);
        let c = &self.c - mul(dc, k);
        let exo: Vec<usize> = (0..m).filter(|j| !control_inputs.contains(j)).collect();
        let b = padded::from_fn(n, exo.len(), |i, j| self.b[(i, exo[j])]);
        let d = padded::from_fn(self.n_outputs(), exo.len(), |i, j| self.d[(i, exo[j])]);
        Ok(Self {
            a,
            b,
            c,
            d,
            domain: self.domain,
        })
    }

    /// The subsystem from the listed inputs (in the given order; repetition allowed).
    ///
    /// # Errors
    /// [`Error::IndexOutOfRange`] for an index ≥ the number of inputs.
    pub fn select_inputs(&self, inputs: &[usize]) -> Result<Self> {
        check_indices("inputs", inputs, self.n_inputs())?;
        let b = padded::from_fn(self.n_states(), inputs.len(), |i, j| self.b[(i, inputs[j])]);
        let d = padded::from_fn(self.n_outputs(), inputs.len(), |i, j| {
            self.d[(i, inputs[j])]
        });
        Ok(Self {
            b,
            d,
            ..self.clone()
        })
    }

    /// The subsystem to the listed outputs (in the given order; repetition allowed).
    ///
    /// # Errors
    /// [`Error::IndexOutOfRange`] for an index ≥ the number of outputs.
    pub fn select_outputs(&self, outputs: &[usize]) -> Result<Self> {
        check_indices("outputs", outputs, self.n_outputs())?;
        let c = padded::from_fn(outputs.len(), self.n_states(), |i, j| {
            self.c[(outputs[i], j)]
        });
        let d = padded::from_fn(outputs.len(), self.n_inputs(), |i, j| {
            self.d[(outputs[i], j)]
        });
        Ok(Self {
            c,
            d,
            ..self.clone()
        })
    }

    /// The same system with extra outputs y_extra = C_extra x + D_extra u appended below.
    ///
    /// # Errors
    /// [`Error::Shape`] unless C_extra has n columns and D_extra m columns and as many rows;
    /// [`Error::NonFinite`] for NaN/∞.
    pub fn with_outputs(&self, c_extra: MatRef<'_, f64>, d_extra: MatRef<'_, f64>) -> Result<Self> {
        let q = c_extra.nrows();
        check_shape("c_extra", c_extra, q, self.n_states(), "rows × states")?;
        check_shape(
            "d_extra",
            d_extra,
            q,
            self.n_inputs(),
            "rows of c_extra × inputs",
        )?;
        check_finite("c_extra", c_extra)?;
        check_finite("d_extra", d_extra)?;
        let p = self.n_outputs();
        let c = padded::from_fn(p + q, self.n_states(), |i, j| {
            if i < p {
                self.c[(i, j)]
            } else {
                c_extra[(i - p, j)]
            }
        });
        let d = padded::from_fn(p + q, self.n_inputs(), |i, j| {
            if i < p {
                self.d[(i, j)]
            } else {
                d_extra[(i - p, j)]
            }
        });
        Ok(Self {
            c,
            d,
            ..self.clone()
        })
    }
}

fn check_indices(argument: &'static str, idx: &[usize], len: usize) -> Result<()> {
    match idx.iter().find(|&&i| i >= len) {
        Some(&index) => Err(Error::IndexOutOfRange {
            argument,
            index,
            len,
        }),
        None => Ok(()),
    }
}

/// Validates a sample time: finite and > 0.
pub(crate) fn check_sample_time(ts: f64) -> Result<()> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "ts",
            value: ts,
            requirement: "must be finite and > 0 (seconds)",
        })
    }
}

/// Solves (sI − A) X = B in complex arithmetic, refusing s at (or numerically at) a pole.
fn solve_complex(
    m: MatRef<'_, Complex64>,
    b: MatRef<'_, Complex64>,
    s: Complex64,
) -> Result<Mat<Complex64>> {
    let n = m.nrows();
    if n == 0 {
        return Ok(padded::zeros(0, b.ncols()));
    }
    let lu = m.partial_piv_lu();
    let x = lu.solve(b);
    let finite = (0..x.nrows())
        .all(|i| (0..x.ncols()).all(|j| x[(i, j)].re.is_finite() && x[(i, j)].im.is_finite()));
    let u = lu.U();
    let mut umin = f64::INFINITY;
    let mut umax = 0.0f64;
    for i in 0..n {
        umin = umin.min(u[(i, i)].norm());
        umax = umax.max(u[(i, i)].norm());
    }
    if !finite || umin <= (n as f64) * f64::EPSILON * umax.max(s.norm()) {
        return Err(Error::Singular {
            what: "freqresp: (sI − A) at a pole",
            rcond: if umax > 0.0 { umin / umax } else { 0.0 },
        });
    }
    Ok(x)
}
