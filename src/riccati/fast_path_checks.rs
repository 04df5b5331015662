//! Test support shared by the CARE's and the DARE's fast-path tests: seeded random equations
//! and the comparison of a fast path with its Schur path.

use super::problem::Problem;
use super::RiccatiSolution;
use crate::error::Result;
use crate::linalg::padded;
use faer::Mat;
use num_complex::Complex64;

/// A deterministic pseudo-random number in (−1, 1) (splitmix64 of `state`, advanced).
pub(crate) fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// A random Riccati equation of order n with m inputs: A with entries in (−1, 1)·`a_scale`/√n,
/// Q = CᵀC + I, R = DᵀD + I and, with `cross`, S = 0.2·CᵀD (so that [[Q, S], [Sᵀ, R]] > 0).
pub(crate) fn random_problem(
    n: usize,
    m: usize,
    cross: bool,
    a_scale: f64,
    state: &mut u64,
) -> Problem {
    let scale = a_scale / (n as f64).sqrt();
    let mut draw = |r: usize, c: usize, f: f64| padded::from_fn(r, c, |_, _| f * uniform(state));
    let a = draw(n, n, scale);
    let b = draw(n, m, 1.0);
    let c = draw(n, n, 1.0);
    let d = draw(n, m, 1.0);
    let q = c.transpose() * &c + padded::identity(n, n);
    let r = d.transpose() * &d + padded::identity(m, m);
    let s = (c.transpose() * &d) * faer::Scale(0.2);
    let s = cross.then_some(s.as_ref());
    Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), s, None).unwrap()
}

/// A random equation as [`random_problem`] (with `a_scale`) whose last `unreached` states,
/// before a permutation of all states (so that they are not the trailing ones), the inputs do
/// not reach: A = [[A₁₁, A₁₂], [0, A₂₂]] with A₂₂ = `diagonal`·I + entries in
/// (−`spread`, `spread`) (a disturbance's shaping filter: stable for −1.5 and 0.5 in continuous
/// time, 0.5 and 0.15 in discrete time) and B = [B₁; 0].
pub(crate) fn random_problem_with_unreached(
    (n, unreached, m, cross): (usize, usize, usize, bool),
    a_scale: f64,
    (diagonal, spread): (f64, f64),
    state: &mut u64,
) -> Problem {
    let p = random_problem(n, m, cross, a_scale, state);
    let reached = n - unreached;
    // A random permutation (Fisher–Yates): position i of the structured model is state order[i].
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = ((uniform(state) + 1.0) * 0.5 * (i + 1) as f64) as usize;
        order.swap(i, j.min(i));
    }
    let filter = padded::from_fn(unreached, unreached, |i, j| {
        spread * uniform(state) + if i == j { diagonal } else { 0.0 }
    });
    let mut a = padded::zeros(n, n);
    let mut b = padded::zeros(n, m);
    for i in 0..n {
        for j in 0..n {
            a[(order[i], order[j])] = match (i < reached, j < reached) {
                (false, false) => filter[(i - reached, j - reached)],
                (false, true) => 0.0,
                _ => p.a[(i, j)],
            };
        }
        for c in 0..m {
            b[(order[i], c)] = if i < reached { p.b[(i, c)] } else { 0.0 };
        }
    }
    let s = cross.then_some(p.s.as_ref());
    Problem::new(a.as_ref(), b.as_ref(), p.q.as_ref(), p.r.as_ref(), s, None).unwrap()
}

/// [`assert_fast_path_agrees_on`] for plants of orders 2–8 with one to three states the inputs
/// do not reach ([`random_problem_with_unreached`] with `a_scale` and `filter`): `fast` must
/// take every draw.
pub(crate) fn assert_fast_path_agrees_with_unreached_states(
    (a_scale, filter): (f64, (f64, f64)),
    seed: u64,
    schur: impl Fn(&Problem) -> Result<RiccatiSolution>,
    fast: impl Fn(&Problem) -> Option<RiccatiSolution>,
    stable: impl Fn(Complex64) -> bool,
) {
    for unreached in 1..=3 {
        assert_fast_path_agrees_on(
            |n, m, cross, state: &mut u64| {
                let shape = (n, unreached.min(n - 1), m, cross);
                random_problem_with_unreached(shape, a_scale, filter, state)
            },
            2..=8,
            seed + unreached as u64,
            &schur,
            (&fast, Expect::EveryDraw),
            &stable,
        );
    }
}

/// On random equations of orders 1–8 with 1–3 inputs, with and without a cross term (`a_scale`
/// as in [`random_problem`]), `solve` — a fast path compiled for the baseline with [`Split`]
/// product errors, and the same path through the instruction-set dispatch — returns a
/// solution each time, the same both times to the bit.
///
/// On a CPU with AVX2 + FMA (or NEON) the dispatched path uses [`Fused`] product errors, so
/// this compares the two TwoProducts through a whole solve; elsewhere the dispatch runs the
/// baseline itself, and the products' agreement is left to the `compensated` module's test
/// (building a third, Fused-on-baseline copy of every fast path for the test alone doubled
/// the crate's test build).
///
/// [`Split`]: crate::linalg::compensated::Split
/// [`Fused`]: crate::linalg::compensated::Fused
pub(crate) fn assert_product_errors_agree(
    a_scale: f64,
    solve: impl Fn(&Problem) -> [Option<RiccatiSolution>; 2],
) {
    let mut state = 3;
    for n in 1..=8 {
        for cross in [false, true] {
            let p = random_problem(n, 1 + n % 3, cross, a_scale, &mut state);
            let [baseline, dispatched] = solve(&p).map(|sol| {
                let sol = sol.unwrap_or_else(|| panic!("n = {n}, cross = {cross}: declined"));
                let bits = |m: &Mat<f64>| {
                    (0..m.ncols())
                        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)].to_bits()))
                        .collect::<Vec<_>>()
                };
                let poles: Vec<_> = sol
                    .poles
                    .iter()
                    .map(|l| (l.re.to_bits(), l.im.to_bits()))
                    .collect();
                (
                    bits(&sol.x),
                    bits(&sol.k),
                    poles,
                    sol.residual.to_bits(),
                    sol.rcond.to_bits(),
                )
            });
            assert_eq!(baseline, dispatched, "n = {n}, cross = {cross}");
        }
    }
}

/// On random equations of the given `orders` (the stack fast paths: 1–8), 1–3 inputs, with and
/// without a cross term (three draws each, `a_scale` as in [`random_problem`]): `fast` takes
/// them as `expect` says ([`Expect`]),
/// and X, K and the poles agree with `schur`'s to that path's accuracy — its X is off by up to
/// 10⁻¹¹ on draws with ‖X‖ ~ 10⁶, where the fast path's equals the 50-digit solution rounded —
/// the residual (twofold-evaluated on the stack paths) is at the rounding level of the Schur
/// path's (evaluated in double), the poles are the Schur form's eigenvalues of A − BK for the fast path's own K
/// (within ε·κ(λ)·‖A − BK‖: condition numbers reach 2·10⁵ in these draws) and satisfy
/// `stable`, and rcond is within a factor 100 of the Schur path's.
pub(crate) fn assert_fast_path_agrees(
    orders: impl IntoIterator<Item = usize>,
    a_scale: f64,
    seed: u64,
    schur: impl Fn(&Problem) -> Result<RiccatiSolution>,
    fast: (impl Fn(&Problem) -> Option<RiccatiSolution>, Expect),
    stable: impl Fn(Complex64) -> bool,
) {
    let draw = |n, m, cross, state: &mut u64| random_problem(n, m, cross, a_scale, state);
    assert_fast_path_agrees_on(draw, orders, seed, schur, fast, stable);
}

/// [`assert_fast_path_agrees`] on the equations `draw(n, m, cross, state)` gives.
pub(crate) fn assert_fast_path_agrees_on(
    mut draw: impl FnMut(usize, usize, bool, &mut u64) -> Problem,
    orders: impl IntoIterator<Item = usize>,
    seed: u64,
    schur: impl Fn(&Problem) -> Result<RiccatiSolution>,
    (fast, expect): (impl Fn(&Problem) -> Option<RiccatiSolution>, Expect),
    stable: impl Fn(Complex64) -> bool,
) {
    let mut state = seed;
    let (mut drawn, mut taken) = (0usize, 0usize);
    for n in orders {
        for m in 1..=3 {
            for cross in [false, true] {
                for _ in 0..3 {
                    let p = draw(n, m, cross, &mut state);
                    let reference = schur(&p).expect("a stabilisable random equation");
                    drawn += 1;
                    let Some(sol) = fast(&p) else {
                        assert!(expect != Expect::EveryDraw, "declined: n = {n}, m = {m}");
                        continue;
                    };
                    taken += 1;
                    // Both routes' X are accurate to about ε/rcond at best (κ(U₁₁) bounds how
                    // rounding in the basis reaches X): on ill-conditioned draws (‖X‖ ~ 10⁸…10¹⁰
                    // with one input, rcond ~ 10⁻¹⁰) agreement is asked to that level.
                    let tolerance = 1e-10f64.max(f64::EPSILON / sol.rcond.min(reference.rcond));
                    let close = |a: &Mat<f64>, b: &Mat<f64>| {
                        (a - b).norm_l2() <= tolerance * b.norm_l2().max(1.0)
                    };
                    assert!(close(&sol.x, &reference.x), "X, n = {n}, m = {m}");
                    assert!(close(&sol.k, &reference.k), "K, n = {n}, m = {m}");
                    let residual_bound = match expect {
                        Expect::EveryDraw => 2.0 * reference.residual + 1e-15,
                        Expect::AtLeast(_) => (4.0 * reference.residual).max(1e-13),
                    };
                    assert!(
                        sol.residual <= residual_bound,
                        "residual {:e} vs {:e}",
                        sol.residual,
                        reference.residual
                    );
                    let acl = &p.a - &p.b * &sol.k;
                    let mut eigenvalues = crate::linalg::schur::eigenvalues(acl.as_ref()).unwrap();
                    let mut poles = sol.poles.clone();
                    let key = |l: &Complex64| (l.re, l.im);
                    poles.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
                    eigenvalues.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
                    let scale = crate::linalg::norm1(acl.as_ref());
                    for (x, y) in poles.iter().zip(&eigenvalues) {
                        assert!((x - y).norm() <= 1e-8 * scale, "poles {x} vs {y}");
                        assert!(stable(*x), "pole {x}");
                    }
                    assert!(sol.rcond > 0.0 && sol.rcond <= 1.0);
                    let ratio = sol.rcond / reference.rcond;
                    assert!(
                        (0.01..=100.0).contains(&ratio),
                        "rcond {} vs {}",
                        sol.rcond,
                        reference.rcond
                    );
                }
            }
        }
    }
    if let Expect::AtLeast(fraction) = expect {
        assert!(
            taken as f64 >= fraction * drawn as f64,
            "taken {taken} of {drawn}, fewer than {fraction}"
        );
    }
}

/// What [`assert_fast_path_agrees`] requires of a route on its random draws.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) enum Expect {
    /// Take every draw, with a residual at most twice the Schur path's (+10⁻¹⁵): the stack
    /// paths (residuals evaluated in twofold) and the DARE's doubling route.
    EveryDraw,
    /// Take at least this fraction of the draws, with residuals at most four times the Schur
    /// path's or within the bar of 10⁻¹³: the CARE's doubling route, which declines
    /// ill-conditioned solutions, and whose residual is evaluated in double as the Schur
    /// path's and, like it, ends at the evaluation's rounding floor (10⁻¹⁵…10⁻¹³ with YGY;
    /// which of the two is lower there says nothing of which X is closer: on a 9-state CARE
    /// with ‖X‖ ~ 10⁸ the one with the larger residual was the more accurate).
    AtLeast(f64),
}

/// A DARE of order n with a mode the input does not reach: state 0 at `pole`, the others at
/// 0.5 and driven by one input; Q weighs the other states, and state 0 too if `weigh_first`.
fn unreached_mode_dare(n: usize, pole: f64, weigh_first: bool) -> Problem {
    let a = padded::from_fn(n, n, |i, j| match (i == j, i) {
        (true, 0) => pole,
        (true, _) => 0.5,
        _ => 0.0,
    });
    let b = padded::from_fn(n, 1, |i, _| if i == 0 { 0.0 } else { 1.0 });
    let q = padded::from_fn(n, n, |i, j| {
        if i == j && (i > 0 || weigh_first) {
            1.0
        } else {
            0.0
        }
    });
    let r = padded::identity(1, 1);
    Problem::new(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, None).unwrap()
}

/// What a DARE route other than the Cayley route must leave to it, at order n: a closed-loop
/// pole at 1 − 10⁻⁹ (a slow mode without weight; taken at 1 − 10⁻³), an unstable mode the
/// input does not reach, a singular R (a DARE may have one; G = BR⁻¹Bᵀ does not exist) and a
/// descriptor; `take` tells whether the route returned a solution.
pub(crate) fn assert_dare_route_declines(n: usize, take: impl Fn(&Problem) -> bool) {
    assert!(take(&unreached_mode_dare(n, 1.0 - 1e-3, false)));
    assert!(!take(&unreached_mode_dare(n, 1.0 - 1e-9, false)));
    assert!(!take(&unreached_mode_dare(n, 1.5, true)));
    let mut state = 3u64;
    assert!(take(&random_problem(n, 2, false, 1.5, &mut state)));
    let singular_r = Problem {
        r: padded::zeros(2, 2),
        ..random_problem(n, 2, false, 1.5, &mut state)
    };
    assert!(!take(&singular_r));
    let with_e = Problem {
        e: Some(padded::identity(n, n) * faer::Scale(2.0)),
        ..random_problem(n, 2, false, 1.5, &mut state)
    };
    assert!(!take(&with_e));
}
