//! A seeded randomised sweep of CAREs and DAREs with the difficulties users' plants bring: states
//! in units up to 10⁸ apart, an input far weaker than the rest, unstable modes the inputs barely
//! reach, rank-one Q, nearly singular R, singular A, singular R (DARE), cross terms and
//! descriptors. Every equation must be solved with a stable closed loop, a positive
//! semidefinite X (to 10⁻⁸‖X‖ + 10⁻¹²‖[[Q, S], [Sᵀ, R]]‖ in the drawn units) and a relative
//! residual below 10⁻¹¹ (10⁻¹⁰ where the basis has rcond < 10⁻⁶, 10⁻⁸ below 10⁻⁸; the worst
//! such cases are equations scipy refuses). Seeds 1–55 with 4000 equations per test pass.
//!
//! CI runs a few hundred equations of orders 1–6; `SWEEP_CASES=4000 SWEEP_SEED=… cargo test
//! --release --test riccati_sweep -- --nocapture` runs more (the sweeps behind CHANGELOG's
//! *Fixed* entries ran 4000 per seed and configuration), and `SWEEP_ORDERS=9-16` other orders.

mod common;
use common::Rng;
use faer::Mat;
use lqcontrol::{Care, Dare, RiccatiSolution};

/// What makes a drawn equation hard (cycled through by case number).
#[derive(Clone, Copy, Debug)]
enum Difficulty {
    Plain,
    /// States in units up to 10⁴ apart.
    MixedUnits,
    /// States in units up to 10⁸ apart.
    WidelyMixedUnits,
    /// An unstable diagonal shift: modes the inputs must reach.
    Unstable,
    /// One state's row of B scaled by 10⁻⁷ (a nearly uncontrollable mode).
    WeakInput,
    /// Q of rank one and R nearly singular.
    RankOneQ,
    /// A with a zero column (singular A).
    SingularA,
    /// R of rank one (the DARE only; the CARE keeps its R).
    SingularR,
}

const DIFFICULTIES: [Difficulty; 8] = [
    Difficulty::Plain,
    Difficulty::MixedUnits,
    Difficulty::WidelyMixedUnits,
    Difficulty::Unstable,
    Difficulty::WeakInput,
    Difficulty::RankOneQ,
    Difficulty::SingularA,
    Difficulty::SingularR,
];

/// One drawn equation, in the states x = T x' of `units` (X in the drawn units is T⁻¹XT⁻¹).
struct Drawn {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
    s: Mat<f64>,
    e: Mat<f64>,
    units: Vec<f64>,
}

fn draw(rng: &mut Rng, n: usize, m: usize, discrete: bool, difficulty: Difficulty) -> Drawn {
    let spread = match difficulty {
        Difficulty::Plain => 0.0,
        Difficulty::MixedUnits => 4.0,
        Difficulty::WidelyMixedUnits => 8.0,
        _ => 2.0,
    };
    let units: Vec<f64> = (0..n)
        .map(|_| 10f64.powf(spread * rng.normal().clamp(-2.0, 2.0) / 2.0))
        .collect();
    let mut a = rng.matrix(n, n);
    if discrete {
        a = &a * faer::Scale(0.6 / (n as f64).sqrt());
    }
    match difficulty {
        Difficulty::Unstable => {
            for i in 0..n {
                a[(i, i)] += if discrete { 0.2 } else { 0.5 };
            }
        }
        Difficulty::SingularA => {
            for i in 0..n {
                a[(i, 0)] = 0.0;
            }
        }
        _ => {}
    }
    let mut b = rng.matrix(n, m);
    if matches!(difficulty, Difficulty::WeakInput) {
        for j in 0..m {
            b[(0, j)] *= 1e-7;
        }
    }
    let q_rank = if matches!(difficulty, Difficulty::RankOneQ) {
        1
    } else {
        n
    };
    let c = rng.matrix(q_rank, n);
    let q = c.transpose() * &c;
    let rr = rng.matrix(m, m);
    let shift = if matches!(difficulty, Difficulty::RankOneQ) {
        1e-6
    } else {
        0.1
    };
    let mut r = &rr * rr.transpose() + Mat::<f64>::identity(m, m) * faer::Scale(shift);
    if discrete && matches!(difficulty, Difficulty::SingularR) {
        let v = rng.matrix(m, 1);
        r = &v * v.transpose();
    }
    // A cross term through Q's factor keeps [[Q, S], [Sᵀ, R + WᵀW]] positive semidefinite.
    let w = rng.matrix(q_rank, m) * faer::Scale(0.3);
    let s = c.transpose() * &w;
    let r_with_cross = &r + w.transpose() * &w;
    let e = Mat::<f64>::identity(n, n) + rng.matrix(n, n) * faer::Scale(0.2);
    let t = &units;
    Drawn {
        a: Mat::from_fn(n, n, |i, j| a[(i, j)] * t[j] / t[i]),
        b: Mat::from_fn(n, m, |i, j| b[(i, j)] / t[i]),
        q: Mat::from_fn(n, n, |i, j| t[i] * q[(i, j)] * t[j]),
        r: r_with_cross,
        s: Mat::from_fn(n, m, |i, j| t[i] * s[(i, j)]),
        e: Mat::from_fn(n, n, |i, j| e[(i, j)] * t[j] / t[i]),
        units: units.clone(),
    }
}

fn smallest_eigenvalue(x: &Mat<f64>) -> f64 {
    let n = x.nrows();
    let sym = Mat::from_fn(n, n, |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
    sym.self_adjoint_eigenvalues(faer::Side::Lower)
        .unwrap()
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

fn check(sol: &RiccatiSolution, drawn: &Drawn, discrete: bool, what: &str) {
    let stable = sol
        .poles
        .iter()
        .all(|p| if discrete { p.norm() < 1.0 } else { p.re < 0.0 });
    assert!(stable, "{what}: unstable closed loop {:?}", sol.poles);
    // X in the drawn (balanced) units, X = T⁻¹X'T⁻¹, where its eigenvalues are meaningful.
    let t = &drawn.units;
    let n = t.len();
    let x = Mat::from_fn(n, n, |i, j| sol.x[(i, j)] / (t[i] * t[j]));
    // Relative to ‖X‖, or to the weights' scale where X is at rounding level: a cost that an
    // input can null has X = 0 in exact arithmetic, and with a weight [[Q, S], [Sᵀ, R]] singular
    // to rounding (m > n with a cross term) X is that rounding amplified, ±10⁻¹¹‖W‖.
    let q = Mat::from_fn(n, n, |i, j| drawn.q[(i, j)] / (t[i] * t[j]));
    let s = Mat::from_fn(n, drawn.s.ncols(), |i, j| drawn.s[(i, j)] / t[i]);
    let weights = q.norm_l2() + s.norm_l2() + drawn.r.norm_l2();
    let smallest = smallest_eigenvalue(&x);
    let tolerance = 1e-8 * x.norm_l2() + 1e-12 * weights;
    assert!(
        smallest >= -tolerance,
        "{what}: X indefinite ({smallest:e} < −{tolerance:e})"
    );
    // An ill-conditioned basis is solved less well; the worst seen in 660 000 equations:
    // 5.5·10⁻¹¹ at rcond 3·10⁻⁷ and 2.2·10⁻⁹ at rcond 1.6·10⁻⁹ (DAREs, n = 6, states in mixed
    // units, cross term and descriptor), both refused by scipy.
    let bound = if sol.rcond < 1e-8 {
        1e-8
    } else if sol.rcond < 1e-6 {
        1e-10
    } else {
        1e-11
    };
    assert!(
        sol.residual <= bound,
        "{what}: residual {:e} (rcond {:e})",
        sol.residual,
        sol.rcond
    );
}

fn sweep(seed: u64, cases: usize, cross: bool, descriptor: bool) {
    let mut rng = Rng::new(seed);
    let orders = orders();
    for case in 0..cases {
        let (n, m) = (orders.0 + case % orders.1, 1 + (case / orders.1) % 3);
        let discrete = case % 2 == 1;
        let difficulty = DIFFICULTIES[(case / (3 * orders.1)) % DIFFICULTIES.len()];
        let d = draw(&mut rng, n, m, discrete, difficulty);
        let what = format!(
            "seed {seed}, case {case}: n = {n}, m = {m}, {} {difficulty:?}, cross {cross}, \
             descriptor {descriptor}",
            if discrete { "DARE" } else { "CARE" }
        );
        let result = if discrete {
            let mut eq = Dare::new(d.a.as_ref(), d.b.as_ref(), d.q.as_ref(), d.r.as_ref());
            if cross {
                eq = eq.cross(d.s.as_ref());
            }
            if descriptor {
                eq = eq.descriptor(d.e.as_ref());
            }
            eq.solve()
        } else {
            let mut eq = Care::new(d.a.as_ref(), d.b.as_ref(), d.q.as_ref(), d.r.as_ref());
            if cross {
                eq = eq.cross(d.s.as_ref());
            }
            if descriptor {
                eq = eq.descriptor(d.e.as_ref());
            }
            eq.solve()
        };
        let sol = result.unwrap_or_else(|e| panic!("{what}: {e}"));
        check(&sol, &d, discrete, &what);
    }
}

fn cases() -> usize {
    std::env::var("SWEEP_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(288)
}

/// The orders drawn: (smallest, how many), 1–6 unless `SWEEP_ORDERS=lo-hi` asks for others
/// (e.g. 9-16 for the DARE's doubling route, which starts above the stack fast paths' 8).
fn orders() -> (usize, usize) {
    std::env::var("SWEEP_ORDERS")
        .ok()
        .and_then(|s| {
            let (lo, hi) = s.split_once('-')?;
            let (lo, hi): (usize, usize) = (lo.parse().ok()?, hi.parse().ok()?);
            (1 <= lo && lo <= hi).then_some((lo, hi - lo + 1))
        })
        .unwrap_or((1, 6))
}

fn seed(default: u64) -> u64 {
    std::env::var("SWEEP_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
fn random_equations_in_mixed_units_are_solved() {
    sweep(seed(7), cases(), false, false);
}

#[test]
fn random_equations_with_cross_terms_are_solved() {
    sweep(seed(8), cases(), true, false);
}

#[test]
fn random_descriptor_equations_with_cross_terms_are_solved() {
    sweep(seed(9), cases(), true, true);
}
