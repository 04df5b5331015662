//! Time-domain simulation: `lsim` for discrete systems and for continuous systems driven through
//! a zero-order hold (exact, through the ZOH discretisation, never Euler), `step`, `impulse`, and
//! sampled white noise whose statistics at the sample instants match a continuous intensity
//! exactly.

use crate::discretize::{c2d, sampled_noise, Discretization};
use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::{check_finite, check_shape, mul};
use crate::lti::{check_sample_time, Domain, StateSpace};
use faer::{Mat, MatRef};

/// A simulated response: N samples of time, state and output.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sample instants tₖ = k·Ts, k = 0 … N−1 (seconds).
    pub t: Vec<f64>,
    /// States, N × n (row k is x(tₖ)).
    pub x: Mat<f64>,
    /// Outputs, N × p (row k is y(tₖ) = C x(tₖ) + D u(tₖ)).
    pub y: Mat<f64>,
}

/// The discrete system the simulation steps: (Ad, Bd) with the sample time.
fn stepping_system(sys: &StateSpace, ts: Option<f64>) -> Result<(StateSpace, f64)> {
    match (sys.domain(), ts) {
        (Domain::Discrete { ts: own }, None) => Ok((sys.clone(), own)),
        (Domain::Discrete { ts: own }, Some(given)) => {
            if (given - own).abs() > 1e-12 * own {
                return Err(Error::InvalidParameter {
                    name: "ts",
                    value: given,
                    requirement: "must equal the discrete system's own sample time (or be None)",
                });
            }
            Ok((sys.clone(), own))
        }
        (Domain::Continuous, Some(given)) => {
            check_sample_time(given)?;
            Ok((c2d(sys, given, Discretization::Zoh)?, given))
        }
        (Domain::Continuous, None) => Err(Error::InvalidParameter {
            name: "ts",
            value: f64::NAN,
            requirement: "is required for a continuous system (the hold interval of the input)",
        }),
    }
}

/// Simulates the response to the input samples `u` (N × m, row k = u(tₖ)) from the state `x0`
/// (zeros when `None`), as MATLAB's `lsim`.
///
/// * Discrete system: x_{k+1} = A xₖ + B uₖ; `ts` is `None` or the system's own sample time.
/// * Continuous system: the input is held constant over [tₖ, tₖ₊₁) (zero-order hold, `ts`
///   required); the states at the sample instants are exact, from the ZOH discretisation.
///
/// # Errors
/// [`Error::Shape`] unless u has m columns and x0 n entries; [`Error::NonFinite`] for NaN/∞ in
/// u or x0; [`Error::InvalidParameter`] for a missing, non-positive or mismatched `ts`, or one
/// at which the plant overflows; [`Error::Overflow`] if the response itself overflows (an
/// unstable system simulated too long).
///
/// # Example
/// ```
/// use faer::{mat, Mat};
/// use lqcontrol::{simulate::lsim, StateSpace};
/// // ẋ = −x + u, u = 1 held: x(t) = 1 − e^{−t}, exactly at the samples.
/// let sys = StateSpace::continuous(mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let u = Mat::from_fn(11, 1, |_, _| 1.0);
/// let r = lsim(&sys, u.as_ref(), None, Some(0.1)).unwrap();
/// assert!((r.y[(10, 0)] - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
/// ```
pub fn lsim(
    sys: &StateSpace,
    u: MatRef<'_, f64>,
    x0: Option<&[f64]>,
    ts: Option<f64>,
) -> Result<Response> {
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    check_shape("u", u, u.nrows(), m, "samples × inputs")?;
    check_finite("u", u)?;
    let x0 = initial_state(x0, n)?;
    let (d, ts) = stepping_system(sys, ts)?;
    let samples = u.nrows();
    let mut x = padded::zeros(samples, n);
    let mut state = x0;
    for k in 0..samples {
        for i in 0..n {
            x[(k, i)] = state[(i, 0)];
        }
        if k + 1 < samples {
            let uk = u.subrows(k, 1).transpose().to_padded();
            let mut next = mul(d.a(), state.as_ref());
            crate::linalg::mul_add(&mut next, d.b(), uk.as_ref(), 1.0);
            state = next;
        }
    }
    crate::linalg::check_result("simulated state", x.as_ref())?;
    let y = &x * sys.c().transpose() + u * sys.d().transpose();
    crate::linalg::check_result("simulated output", y.as_ref())?;
    debug_assert_eq!(y.ncols(), p);
    Ok(Response {
        t: (0..samples).map(|k| k as f64 * ts).collect(),
        x,
        y,
    })
}

fn initial_state(x0: Option<&[f64]>, n: usize) -> Result<Mat<f64>> {
    match x0 {
        None => Ok(padded::zeros(n, 1)),
        Some(v) => {
            let m = padded::from_fn(v.len(), 1, |i, _| v[i]);
            check_shape("x0", m.as_ref(), n, 1, "one entry per state")?;
            check_finite("x0", m.as_ref())?;
            Ok(m)
        }
    }
}

fn check_input_index(sys: &StateSpace, input: usize) -> Result<()> {
    if input >= sys.n_inputs() {
        return Err(Error::IndexOutOfRange {
            argument: "input",
            index: input,
            len: sys.n_inputs(),
        });
    }
    Ok(())
}

/// Unit-step response from input `input` over `samples` instants spaced `ts` (continuous: exact,
/// the step is piecewise constant; discrete: `ts` as for [`lsim`]).
///
/// # Errors
/// [`Error::IndexOutOfRange`] for a bad input index, and the errors of [`lsim`].
pub fn step(sys: &StateSpace, input: usize, samples: usize, ts: Option<f64>) -> Result<Response> {
    check_input_index(sys, input)?;
    let u = padded::from_fn(
        samples,
        sys.n_inputs(),
        |_, j| if j == input { 1.0 } else { 0.0 },
    );
    lsim(sys, u.as_ref(), None, ts)
}

/// Impulse response from input `input`.
///
/// * Continuous: a unit Dirac impulse, x(0⁺) = B eᵢ, then the free response, so
///   y(tₖ) = C e^{A tₖ} B eᵢ for tₖ > 0 (the D δ(t) term is not representable and is omitted, as
///   in MATLAB's `impulse`).
/// * Discrete: the unit pulse u₀ = eᵢ, uₖ = 0 otherwise.
///
/// # Errors
/// As [`step`].
pub fn impulse(
    sys: &StateSpace,
    input: usize,
    samples: usize,
    ts: Option<f64>,
) -> Result<Response> {
    check_input_index(sys, input)?;
    if sys.is_continuous() {
        let x0: Vec<f64> = (0..sys.n_states()).map(|i| sys.b()[(i, input)]).collect();
        let free = StateSpace::continuous(
            sys.a(),
            padded::zeros(sys.n_states(), 1).as_ref(),
            sys.c(),
            padded::zeros(sys.n_outputs(), 1).as_ref(),
        )?;
        lsim(&free, padded::zeros(samples, 1).as_ref(), Some(&x0), ts)
    } else {
        let u = padded::from_fn(samples, sys.n_inputs(), |k, j| {
            if k == 0 && j == input {
                1.0
            } else {
                0.0
            }
        });
        lsim(sys, u.as_ref(), None, ts)
    }
}

/// A seeded Gaussian generator with a stream that is fixed forever (xoshiro256** seeded by
/// SplitMix64, normal deviates by Box–Muller), so simulations are reproducible across versions.
#[derive(Debug, Clone)]
pub struct GaussianSource {
    s: [u64; 4],
    spare: Option<f64>,
}

impl GaussianSource {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Self {
            s: [next(), next(), next(), next()],
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// A standard normal deviate.
    pub fn normal(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let u1 = 1.0 - (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let u2 = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// Simulates ẋ = A x + B w with continuous white noise w of intensity W (E\[w(t)w(s)ᵀ\] = Wδ(t−s))
/// at the instants k·Ts, exactly in distribution: x_{k+1} = Ad xₖ + wₖ with
/// E\[wₖwₖᵀ\] = ∫₀^Ts e^{At} B W Bᵀ e^{Aᵀt} dt (not W/Ts on the input). The noise covariance may be
/// singular; it is factored by a symmetric eigendecomposition.
///
/// # Errors
/// [`Error::WrongDomain`] for a discrete system, the errors of [`sampled_noise`], and
/// [`Error::Overflow`] if the simulation overflows.
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::simulate::{simulate_white_noise, GaussianSource};
/// use lqcontrol::StateSpace;
/// let sys = StateSpace::continuous(mat![[-1.0]].as_ref(), mat![[1.0]].as_ref(),
///     mat![[1.0]].as_ref(), mat![[0.0]].as_ref()).unwrap();
/// let r = simulate_white_noise(&sys, mat![[2.0]].as_ref(), 0.05, 20_000, &mut GaussianSource::new(1)).unwrap();
/// let var = (0..20_000).map(|k| r.y[(k, 0)].powi(2)).sum::<f64>() / 20_000.0;
/// assert!((var - 1.0).abs() < 0.15); // W/(2a) = 1
/// ```
pub fn simulate_white_noise(
    sys: &StateSpace,
    w: MatRef<'_, f64>,
    ts: f64,
    samples: usize,
    source: &mut GaussianSource,
) -> Result<Response> {
    let noise = sampled_noise(sys, w, ts)?;
    let n = sys.n_states();
    let factor = crate::linalg::psd_factor(noise.qd.as_ref())?;
    let mut x = padded::zeros(samples, n);
    let mut state = vec![0.0f64; n];
    let mut draw = vec![0.0f64; n];
    for k in 0..samples {
        for i in 0..n {
            x[(k, i)] = state[i];
        }
        for v in draw.iter_mut() {
            *v = source.normal();
        }
        let next: Vec<f64> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| noise.ad[(i, j)] * state[j] + factor[(i, j)] * draw[j])
                    .sum()
            })
            .collect();
        state = next;
    }
    crate::linalg::check_result("simulated state", x.as_ref())?;
    let y = &x * sys.c().transpose();
    crate::linalg::check_result("simulated output", y.as_ref())?;
    Ok(Response {
        t: (0..samples).map(|k| k as f64 * ts).collect(),
        x,
        y,
    })
}
