//! Lyapunov, Stein and Sylvester equations by the Bartels–Stewart method, with Smith's doubling
//! (`smith.rs`) tried first by `lyap` and `dlyap` from n = 9, and below that the Kronecker form
//! on the stack (`kronecker.rs`), each kept only when its residual is at rounding level.
//!
//! Each coefficient matrix is reduced once to real Schur form (O(n³)), the transformed equation is
//! solved by block back-substitution on the quasi-triangular factors, and the solution is
//! transformed back. This is backward stable in the sense of Higham (*Accuracy and Stability of
//! Numerical Algorithms*, §16.2): the residual is O(ε(‖A‖‖X‖ + ‖Q‖)), with the forward error
//! governed additionally by the separation of the spectra.

mod descriptor;
mod kronecker;
pub(crate) mod smith;

pub use descriptor::{dlyap_descriptor, lyap_descriptor};

use crate::error::{Error, Result};
use crate::linalg::padded::{self, ToPadded};
use crate::linalg::schur::{quasi_triangular_eigenvalues, real_schur, RealSchur};
use crate::linalg::sylvester::{
    flipped_transpose_into, quasi_triangular_stein, quasi_triangular_sylvester,
    reverse_columns_into,
};
use crate::linalg::{self, check_shape, check_square_finite, mul3};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solves the continuous Lyapunov equation **A X + X Aᵀ + Q = 0** (MATLAB's `lyap(A, Q)`).
///
/// A unique solution exists iff λᵢ + λⱼ ≠ 0 for all eigenvalues of A; if A is stable and Q ≥ 0,
/// X is the (positive semidefinite) controllability-type Gramian ∫₀^∞ e^{At} Q e^{Aᵀt} dt.
/// X is returned exactly symmetric when Q is symmetric (to rounding of its own size).
///
/// # Algorithm
/// For n ≤ 8 and a symmetric Q, first the Kronecker form of the equation restricted to
/// symmetric X (n(n+1)/2 ≤ 36 unknowns), solved by Gaussian elimination with partial pivoting
/// on the diagonally balanced A and returned when its relative residual in the original
/// equation is ≤ 10√n·ε (2–4× faster than the Schur form at n = 2–8; `lyapunov::kronecker`).
/// For 9 ≤ n ≤ 256, Smith's doubling first: with p = ‖A‖_F/√n, X solves the Stein equation
/// FXFᵀ − X + C = 0 of the Cayley transform F = (pI − A)⁻¹(pI + A), C = 2p(pI − A)⁻¹Q(pI − A)⁻ᵀ,
/// and X = Σₖ FᵏC(Fᵀ)ᵏ is summed by squaring (three matrix products per doubling, at most 30);
/// returned when the sum converges with a relative residual ≤ 10√n·ε in the original equation
/// (1.7–2.6× faster than the method below at n = 20–200 on the comparison systems, with
/// residuals 10× smaller; above n = 256 the method below is the faster). Otherwise: Bartels &
/// Stewart, "Solution of the matrix equation AX + XB = C", CACM 15 (1972): A = U T Uᵀ, then
/// T Y + Y Tᵀ = −UᵀQU by block back-substitution, X = U Y Uᵀ — applied to the diagonally
/// balanced D⁻¹AD (powers of 2;
/// X = DX̃D exactly), with the balanced solution checked by its residual in the original units
/// (see `docs/algorithms.md`, "Balancing"): states in very different units cost no accuracy.
/// This one also serves unstable A (any A with λᵢ + λⱼ ≠ 0).
///
/// # Errors
/// [`Error::Shape`] for non-square A or Q of another size, [`Error::NonFinite`],
/// [`Error::SingularEquation`] when some |λᵢ + λⱼ| ≤ 10·n·ε·‖D⁻¹AD‖₁ (naming λᵢ, λⱼ);
/// [`Error::Overflow`] if X does not fit in double precision; [`Error::AccuracyNotMet`] when
/// the computed X leaves a relative residual ‖AX + XAᵀ + Q‖_F/(2‖AX‖_F + ‖Q‖_F) above √ε
/// (strongly non-normal A: the method is backward stable, but the terms can be far below
/// ‖A‖‖X‖ — such an X is refused, not returned).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::lyap;
/// // Scalar: a x + x a + q = 0 ⇒ x = −q/(2a).
/// let x = lyap(mat![[-3.0]].as_ref(), mat![[6.0]].as_ref()).unwrap();
/// assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
/// ```
pub fn lyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    smith_then_schur(
        Equation::Continuous,
        (a, q),
        SMITH_FROM..=LYAP_SMITH_UP_TO,
        smith::lyapunov_by_doubling,
    )
}

/// One of [`smith`]'s sums: X from (A, Q, Q symmetric), `None` when it does not converge.
type SmithSum = fn(MatRef<'_, f64>, MatRef<'_, f64>, bool) -> Option<Mat<f64>>;

/// [`lyap`] and [`dlyap`]: the checks of [`validated_schur`], then for n ≤
/// [`kronecker::MAX_ORDER`] and a symmetric Q the Kronecker solve, and for n in `orders`
/// Smith's `sum`, each returned if it is finite with a relative residual in the original units
/// at most [`smith_accepted`]; otherwise Bartels–Stewart on the balanced A.
fn smith_then_schur(
    equation: Equation,
    (a, q): (MatRef<'_, f64>, MatRef<'_, f64>),
    orders: std::ops::RangeInclusive<usize>,
    sum: SmithSum,
) -> Result<Mat<f64>> {
    let n = check_square_finite("a", a)?;
    check_rhs("q", q, n, n)?;
    // Clean copies of the caller's matrices, whose padding rows may slow every product
    // (`linalg::padded`).
    let (a, q) = (a.to_padded(), q.to_padded());
    let (a, q) = (a.as_ref(), q.as_ref());
    let symmetric = is_symmetric(q);
    if n <= kronecker::MAX_ORDER && symmetric {
        if let Some(x) = kronecker::solve(equation, a, q) {
            if relative_residual(equation, a, q, &x) <= smith_accepted(n) {
                return Ok(x);
            }
        }
    }
    if orders.contains(&n) {
        if let Some(x) = sum(a, q, symmetric) {
            let rel = relative_residual(equation, a, q, &x);
            let finite = linalg::check_result("Lyapunov solution", x.as_ref()).is_ok();
            if rel <= smith_accepted(n) && finite {
                return Ok(x);
            }
        }
    }
    BalancedSchur::new(a)?.solve(equation, q)
}

/// [`lyap`] without its accuracy check (validation and every other error kept): for Newton
/// corrections, which their callers accept only if they lower the outer equation's residual —
/// CAREX 4.4's Kleinman steps take its residual from 9·10⁻⁹ to 4·10⁻¹⁴ with Lyapunov solutions
/// whose own relative residuals exceed √ε (‖A‖ = 6.6·10¹¹).
pub(crate) fn lyap_unverified(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    validated_schur(a, q)?.solve_unverified(Equation::Continuous, q)
}

/// The checks common to `lyap` and `dlyap` (A square and finite, Q of A's size), then the
/// balanced Schur form of A.
fn validated_schur(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<BalancedSchur> {
    let n = check_square_finite("a", a)?;
    check_rhs("q", q, n, n)?;
    BalancedSchur::new(a)
}

/// Solves the discrete Lyapunov (Stein) equation **A X Aᵀ − X + Q = 0** (MATLAB's `dlyap(A, Q)`).
///
/// A unique solution exists iff λᵢ λⱼ ≠ 1; for |λ(A)| < 1 and Q ≥ 0, X = Σₖ Aᵏ Q (Aᵀ)ᵏ ≥ 0.
///
/// # Algorithm
/// For n ≤ 8 and a symmetric Q, first the Kronecker form restricted to symmetric X
/// (n(n+1)/2 ≤ 36 unknowns) by Gaussian elimination with partial pivoting on the balanced A,
/// returned when its relative residual is ≤ 10√n·ε (2–4× faster than the Schur form there).
/// From n = 9, Smith's doubling first (Smith, SIAM J. Appl. Math. 16 (1968), in its squared
/// form): X = Σₖ Aᵏ Q (Aᵀ)ᵏ summed by Xⱼ₊₁ = Xⱼ + AⱼXⱼAⱼᵀ, Aⱼ₊₁ = Aⱼ², three matrix products per
/// doubling (3–4× faster than the Schur form at n = 20–200), returned when the sum converges
/// within 30 doublings (ρ(A) ≤ 1 − 3.4·10⁻⁸) with a relative residual ≤ 10√n·ε. Otherwise, and
/// below n = 9: the discrete Bartels–Stewart method (Barraud, "A numerical algorithm to solve
/// AᵀXA − X = Q", IEEE TAC 22 (1977)): A = U T Uᵀ, T Y Tᵀ − Y = −UᵀQU by block
/// back-substitution, on the balanced A as for [`lyap`]; this one also serves unstable A
/// (any A with λᵢλⱼ ≠ 1).
///
/// # Errors
/// As [`lyap`], with [`Error::SingularEquation`] when some
/// |λᵢλⱼ − 1| ≤ 10·n·ε·‖D⁻¹AD‖₁·(|λᵢ| + |λⱼ|), and the residual
/// ‖AXAᵀ − X + Q‖_F/(‖AXAᵀ‖_F + ‖X‖_F + ‖Q‖_F) of [`Error::AccuracyNotMet`].
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::dlyap;
/// // AR(1) x⁺ = 0.9 x + w, var(w) = 1: stationary variance 1/(1 − 0.81).
/// let x = dlyap(mat![[0.9]].as_ref(), mat![[1.0]].as_ref()).unwrap();
/// assert!((x[(0, 0)] - 1.0 / 0.19).abs() < 1e-13);
/// ```
pub fn dlyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    smith_then_schur(
        Equation::Discrete,
        (a, q),
        SMITH_FROM..=usize::MAX,
        smith::stein_by_doubling,
    )
}

/// Order from which [`lyap`] and [`dlyap`] try Smith's doubling ([`smith`]) before
/// Bartels–Stewart (`dlyap`'s figures; `lyap` adds an LU and two solves for its Cayley
/// transform: n = 20, 50 against 88 µs in one timing run): three
/// products per doubling beat the Schur form from about here (n = 20: 31 against 91 µs;
/// n = 200: 7.5 against 21.8 ms, on the comparison systems with ρ = 0.91).
const SMITH_FROM: usize = 9;

/// Order up to which [`lyap`] tries Smith's doubling: its sum on the Cayley transform takes
/// more doublings than `dlyap`'s (10–11 on the comparison systems) and the multishift Schur
/// form with tiled back-substitution gains on it with n — 10.4 against 18.5 ms at n = 200,
/// but 100–146 against 92–98 ms at n = 400 in this session's timing runs.
const LYAP_SMITH_UP_TO: usize = 256;

/// Relative residual up to which Smith's sum is returned: 10√n·ε, the level of a
/// backward-stable solution, whose inner products of n terms accumulate rounding like √n
/// (Bartels–Stewart's on the comparison systems: 2.5·10⁻¹⁵ at n = 20, 3.5·10⁻¹⁴ at n = 400
/// for `lyap`; the sum's 1.5·10⁻¹⁶…2.2·10⁻¹⁵ at n = 20–200, where a flat 10ε refused `lyap`'s
/// at n = 400 and cost it the attempt). Above it — a slowly convergent sum, a strongly
/// non-normal A — Bartels–Stewart decides, with its eigenvalue test and errors.
fn smith_accepted(n: usize) -> f64 {
    10.0 * (n as f64).sqrt() * f64::EPSILON
}

/// [`dlyap`] without its accuracy check, for Newton (Hewer) corrections (see
/// [`lyap_unverified`]).
pub(crate) fn dlyap_unverified(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    validated_schur(a, q)?.solve_unverified(Equation::Discrete, q)
}

/// Solves the Sylvester equation **A X + X B = C** (MATLAB's `sylvester(A, B, C)`), A m×m,
/// B n×n, C m×n. Unique iff λᵢ(A) + μⱼ(B) ≠ 0.
///
/// # Algorithm
/// Bartels & Stewart (1972): A = U S Uᵀ, B = V R Vᵀ, S Y + Y R = UᵀCV, X = U Y Vᵀ, with A and B
/// each diagonally balanced first (Ã = D_A⁻¹AD_A, B̃ = D_B⁻¹BD_B, X = D_A X̃ D_B⁻¹ exactly).
///
/// # Errors
/// [`Error::Shape`], [`Error::NonFinite`], [`Error::SingularEquation`] when some
/// |λᵢ + μⱼ| ≤ 10·max(m, n)·ε·(‖Ã‖₁ + ‖B̃‖₁).
///
/// # Example
/// ```
/// use faer::mat;
/// use lqcontrol::sylvester;
/// let a = mat![[1.0, 2.0], [0.0, 3.0]];
/// let b = mat![[4.0]];
/// let c = mat![[1.0], [2.0]];
/// let x = sylvester(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
/// let res = &a * &x + &x * &b - &c;
/// assert!(res.norm_max() < 1e-14);
/// ```
pub fn sylvester(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let m = check_square_finite("a", a)?;
    let n = check_square_finite("b", b)?;
    check_rhs("c", c, m, n)?;
    // With Ã = D_A⁻¹AD_A and B̃ = D_B⁻¹BD_B: ÃX̃ + X̃B̃ = D_A⁻¹CD_B, X = D_A X̃ D_B⁻¹.
    let (sa, sb) = (BalancedSchur::new(a)?, BalancedSchur::new(b)?);
    let tol = 10.0 * (m.max(n).max(1) as f64) * f64::EPSILON * (sa.a_norm + sb.a_norm);
    check_pairs(
        "sylvester",
        &sa.schur.eigenvalues(),
        &sb.schur.eigenvalues(),
        |_, _| tol,
        |l, mu| (l + mu).norm(),
    )?;
    let c = padded::from_fn(m, n, |i, j| c[(i, j)] * sb.d(j) / sa.d(i));
    let rhs = mul3(sa.schur.z.transpose(), c.as_ref(), sb.schur.z.as_ref());
    let y = quasi_triangular_sylvester(sa.schur.t.as_ref(), sb.schur.t.as_ref(), rhs.as_ref());
    let x = mul3(sa.schur.z.as_ref(), y.as_ref(), sb.schur.z.transpose());
    let x = padded::from_fn(m, n, |i, j| x[(i, j)] * sa.d(i) / sb.d(j));
    linalg::check_result("sylvester solution", x.as_ref())?;
    Ok(x)
}

fn check_rhs(argument: &'static str, q: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    check_shape(argument, q, rows, cols, "matching the coefficient matrices")?;
    linalg::check_finite(argument, q)
}

/// `true` when Q is symmetric to rounding of its own size (then X is symmetrised).
fn is_symmetric(q: MatRef<'_, f64>) -> bool {
    linalg::require_symmetric("q", q).is_ok()
}

/// The two Lyapunov equations the Schur-form solver handles.
#[derive(Clone, Copy, PartialEq)]
enum Equation {
    /// A X + X Aᵀ + Q = 0.
    Continuous,
    /// A X Aᵀ − X + Q = 0.
    Discrete,
}

/// The real Schur form of the diagonally balanced D⁻¹AD (D of powers of 2,
/// [`crate::linalg::balance`]), shared by the stability test of `covar` and the solve.
///
/// Why: the Bartels–Stewart method is backward stable relative to ‖A‖, so a matrix in mixed
/// units (states 2³⁰ apart: ‖A‖ ~ 2⁶⁰ with O(1) eigenvalues) had its stable eigenvalues computed
/// with O(1) errors — refused as "singular" or solved with relative errors up to 10⁹ in a
/// change-of-units test (300 seeded cases: 33 refusals, worst error 1.1·10⁹; with balancing:
/// none, worst error 4.7·10⁻¹⁴). Balancing is exact, so AX + XAᵀ + Q = 0 becomes
/// ÃX̃ + X̃Ãᵀ + D⁻¹QD⁻¹ = 0 with X = DX̃D (the same for the Stein equation). Balanced A is left
/// exactly as given.
///
/// Balancing looks at A alone, and it can be driven by entries at rounding level (a nearly
/// nilpotent closed loop with a 10⁻²⁹ entry next to 10⁻²: DAREX 1.4's Hewer step); Q̃ = D⁻¹QD⁻¹
/// then spans 10³⁰ and the orthogonal Schur vectors smear its largest entries over the small
/// ones. So a balanced solution is verified by its residual in the original units, and when
/// that is not at rounding level the unbalanced solve is taken too and the better one kept.
pub(crate) struct BalancedSchur {
    /// Schur form of D⁻¹AD.
    pub schur: RealSchur,
    /// ‖D⁻¹AD‖₁, the scale of the singularity and stability tests.
    pub a_norm: f64,
    /// The original A (for the residual check).
    a: Mat<f64>,
    /// D, when balancing changed A.
    balancing: Option<Vec<f64>>,
}

/// Relative residual (in the original units) above which a solution is refused as
/// [`Error::AccuracyNotMet`]: √ε. Bartels–Stewart is backward stable, ‖Res‖ ≲ cε‖A‖²‖X‖, but
/// for a strongly non-normal A the terms ‖AXAᵀ‖, ‖X‖ can be far below ‖A‖²‖X‖, and the solution
/// then does not satisfy its equation to half its digits: a seeded sweep of e^{0.1A} for
/// stable A with couplings 10⁴ above the diagonal had dlyap return X with relative residuals up
/// to 0.92 (the eigenvalue test cannot see it: the computed eigenvalues carry ε‖A‖·κ errors).
const ACCURACY_BOUND: f64 = 1.4901161193847656e-8;

/// `x` if its relative residual `rel` is within [`ACCURACY_BOUND`]; [`Error::Overflow`] if `x`
/// is not finite (a solution beyond the range of f64: x = −q/(2ae) for a = 4·10⁻³²⁰ was
/// returned as −∞ by the descriptor solver, whose scaling back from the equilibrated units
/// comes after its own check), otherwise [`Error::AccuracyNotMet`].
fn accurate_enough(solver: &'static str, x: Mat<f64>, rel: f64) -> Result<Mat<f64>> {
    linalg::check_result("Lyapunov solution", x.as_ref())?;
    if rel <= ACCURACY_BOUND {
        Ok(x)
    } else {
        Err(Error::AccuracyNotMet {
            solver,
            residual: rel,
            tolerance: ACCURACY_BOUND,
        })
    }
}

/// Relative residual (in the original units) below which a balanced solution is accepted
/// without trying the unbalanced one: 100·n·ε.
fn residual_accepted(n: usize) -> f64 {
    100.0 * (n.max(1) as f64) * f64::EPSILON
}

/// The relative residual of X for the equation: ‖AX + XAᵀ + Q‖/(2‖AX‖ + ‖Q‖) or
/// ‖AXAᵀ − X + Q‖/(‖AXAᵀ‖ + ‖X‖ + ‖Q‖) (Frobenius norms).
fn relative_residual(
    equation: Equation,
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: &Mat<f64>,
) -> f64 {
    // The products and the residual in one workspace (at large n each fresh n×n matrix is
    // fresh pages: `linalg::workspace`).
    let mut workspace = linalg::workspace::Workspace::new(a.nrows(), 3);
    let [mut ax, mut second, mut res] = workspace.split();
    ax.set_product(a, x.as_ref());
    let terms = match equation {
        Equation::Continuous => {
            second.set_product(x.as_ref(), a.transpose());
            [(1.0, ax.as_ref()), (1.0, second.as_ref()), (1.0, q)]
        }
        Equation::Discrete => {
            second.set_product(ax.as_ref(), a.transpose());
            [(1.0, second.as_ref()), (-1.0, x.as_ref()), (1.0, q)]
        }
    };
    res.set_combination(&terms);
    linalg::relative_residual(res.as_ref(), &terms.map(|(_, m)| linalg::norm_fro(m)))
}

/// [`relative_residual`] estimated from three fixed pseudo-random probes V (n×3, the crate's
/// seeded Gaussian stream): ‖Res V‖_F against the terms' ‖T V‖_F (E‖MV‖²_F = 3‖M‖²_F for
/// independent unit-variance entries), O(n²) instead of the O(n³) products; a screen, not a
/// verdict (see its caller).
fn relative_residual_estimate(
    equation: Equation,
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    x: &Mat<f64>,
) -> f64 {
    use crate::linalg::{combination, mul, norm_fro};
    let mut source = crate::simulate::GaussianSource::new(0x2545_f491_4f6c_dd1d);
    let v = padded::from_fn(a.nrows(), 3, |_, _| source.normal());
    let qv = mul(q, v.as_ref());
    // (first, second, sign of second): A X V + X Aᵀ V, or A X Aᵀ V − X V.
    let (first, second, sign) = match equation {
        Equation::Continuous => (
            mul(a, mul(x.as_ref(), v.as_ref()).as_ref()),
            mul(x.as_ref(), mul(a.transpose(), v.as_ref()).as_ref()),
            1.0,
        ),
        Equation::Discrete => {
            let xatv = mul(x.as_ref(), mul(a.transpose(), v.as_ref()).as_ref());
            (mul(a, xatv.as_ref()), mul(x.as_ref(), v.as_ref()), -1.0)
        }
    };
    let res = combination(&[
        (1.0, first.as_ref()),
        (sign, second.as_ref()),
        (1.0, qv.as_ref()),
    ]);
    linalg::relative_residual(
        res.as_ref(),
        &[
            norm_fro(first.as_ref()),
            norm_fro(second.as_ref()),
            norm_fro(qv.as_ref()),
        ],
    )
}

impl BalancedSchur {
    pub fn new(a: MatRef<'_, f64>) -> Result<Self> {
        let balanced = linalg::balance::balance(a);
        let m = balanced.as_ref().map_or(a, |(_, b)| b.as_ref());
        Ok(Self {
            schur: real_schur(m)?,
            a_norm: linalg::norm1(m),
            a: a.to_padded(),
            balancing: balanced.map(|(d, _)| d),
        })
    }

    fn d(&self, i: usize) -> f64 {
        self.balancing.as_ref().map_or(1.0, |d| d[i])
    }

    /// Solves A X + X Aᵀ + Q = 0.
    pub fn lyap(&self, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
        self.solve(Equation::Continuous, q)
    }

    /// Solves A X Aᵀ − X + Q = 0.
    pub fn dlyap(&self, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
        self.solve(Equation::Discrete, q)
    }

    /// The solution, refused as [`Error::AccuracyNotMet`] above [`ACCURACY_BOUND`].
    fn solve(&self, equation: Equation, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
        let (x, rel) = self.solve_with_residual(equation, q)?;
        let solver = match equation {
            Equation::Continuous => "lyap",
            Equation::Discrete => "dlyap",
        };
        accurate_enough(solver, x, rel)
    }

    fn solve_unverified(&self, equation: Equation, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
        self.solve_with_residual(equation, q).map(|(x, _)| x)
    }

    /// The solution and its relative residual in the original units.
    fn solve_with_residual(
        &self,
        equation: Equation,
        q: MatRef<'_, f64>,
    ) -> Result<(Mat<f64>, f64)> {
        let symmetric = is_symmetric(q);
        let a = &self.a;
        // A candidate as returned (symmetrised for a symmetric Q) with its residual: the
        // residual judged is that of the X the caller gets.
        let candidate = |mut x: Mat<f64>| {
            if symmetric {
                linalg::symmetrise(x.as_mut());
            }
            let rel = relative_residual(equation, a.as_ref(), q, &x);
            (x, rel)
        };
        let (x, rel) = match &self.balancing {
            // Unbalanced (well-scaled) data: the residual is estimated by probes, O(n²), and
            // evaluated in full only when the estimate comes within 10× of the bound.
            None => {
                let mut x = solve_with_schur(equation, &self.schur, q, self.a_norm)?;
                if symmetric {
                    linalg::symmetrise(x.as_mut());
                }
                let estimate = relative_residual_estimate(equation, a.as_ref(), q, &x);
                if estimate <= 0.1 * ACCURACY_BOUND {
                    (x, estimate)
                } else {
                    let rel = relative_residual(equation, a.as_ref(), q, &x);
                    (x, rel)
                }
            }
            Some(d) => {
                let n = q.nrows();
                let q_balanced = padded::from_fn(n, n, |i, j| q[(i, j)] / (d[i] * d[j]));
                // An error here is final: the balanced eigenvalues are the accurate ones.
                let x = solve_with_schur(equation, &self.schur, q_balanced.as_ref(), self.a_norm)?;
                let (x, rel) = candidate(padded::from_fn(n, n, |i, j| x[(i, j)] * d[i] * d[j]));
                if rel <= residual_accepted(n) {
                    (x, rel)
                } else {
                    let plain = real_schur(a.as_ref()).and_then(|schur| {
                        solve_with_schur(equation, &schur, q, linalg::norm1(a.as_ref()))
                    });
                    match plain.map(candidate) {
                        Ok((p, r)) if r < rel => (p, r),
                        _ => (x, rel),
                    }
                }
            }
        };
        linalg::check_result("Lyapunov solution", x.as_ref())?;
        Ok((x, rel))
    }
}

/// Bartels–Stewart for either equation: refuse a singular one from the eigenvalue pairs, then
/// T Y' + Y' R = −ZᵀQZ·J (continuous) or T Y' R − Y' = −ZᵀQZ·J (discrete) with R = J Tᵀ J
/// upper quasi-triangular and Y = Y' J, X = Z Y Zᵀ.
fn solve_with_schur(
    equation: Equation,
    schur: &RealSchur,
    q: MatRef<'_, f64>,
    a_norm: f64,
) -> Result<Mat<f64>> {
    let n = schur.t.nrows();
    let ev = quasi_triangular_eigenvalues(schur.t.as_ref());
    let scale = 10.0 * (n.max(1) as f64) * f64::EPSILON;
    match equation {
        Equation::Continuous => check_pairs(
            "lyap",
            &ev,
            &ev,
            |_, _| scale * a_norm,
            |l, mu| (l + mu).norm(),
        )?,
        // A perturbation of A of size ε‖A‖ moves λμ by about ε‖A‖(|λ| + |μ|): the eigenvalues'
        // own size, not ‖A‖², which for a non-normal A (‖A‖ = 10¹², eigenvalues 0.5) had
        // refused equations whose pairs are 0.75 from singular.
        Equation::Discrete => check_pairs(
            "dlyap",
            &ev,
            &ev,
            |l, mu| scale * a_norm * (l.norm() + mu.norm()),
            |l, mu| (l * mu - 1.0).norm(),
        )?,
    }
    // Zᵀ Q Z, the reversed right-hand side, the flipped Tᵀ and Z Y Zᵀ in one workspace
    // (`linalg::workspace`). The Sylvester/Stein kernels solve T Y' + Y' (J Tᵀ J) = −C J for
    // Y' = Y J (J the reversal).
    let mut workspace = linalg::workspace::Workspace::new(n, 3);
    let [mut first, mut second, mut third] = workspace.split();
    first.set_product(schur.z.transpose(), q);
    second.set_product(first.as_ref(), schur.z.as_ref());
    reverse_columns_into(second.as_ref(), -1.0, first.as_mut());
    flipped_transpose_into(schur.t.as_ref(), third.as_mut());
    let (t, r, rhs) = (schur.t.as_ref(), third.as_ref(), first.as_ref());
    let y = match equation {
        Equation::Continuous => quasi_triangular_sylvester(t, r, rhs),
        Equation::Discrete => quasi_triangular_stein(t, r, rhs),
    };
    reverse_columns_into(y.as_ref(), 1.0, second.as_mut());
    drop(y);
    first.set_product(schur.z.as_ref(), second.as_ref());
    let x = linalg::mul(first.as_ref(), schur.z.transpose());
    linalg::check_finite("q", q)?;
    Ok(x)
}

/// Refuses a (nearly) singular equation: some pair of eigenvalues with
/// `gap(λ, μ) ≤ tolerance(λ, μ)`.
fn check_pairs(
    equation: &'static str,
    lambdas: &[Complex64],
    mus: &[Complex64],
    tolerance: impl Fn(Complex64, Complex64) -> f64,
    gap: impl Fn(Complex64, Complex64) -> f64,
) -> Result<()> {
    for &lambda in lambdas {
        for &mu in mus {
            let (g, tolerance) = (gap(lambda, mu), tolerance(lambda, mu));
            if !(g > tolerance) {
                return Err(Error::SingularEquation {
                    equation,
                    lambda,
                    mu,
                    gap: g,
                    tolerance,
                });
            }
        }
    }
    Ok(())
}
