//! `discretize_cost` and `lqrd`: against an independent composite Gauss–Legendre quadrature of the
//! defining integral (stiff truck-seat plant, random stable and unstable plants), closed forms,
//! the Ts → 0 limit and python-control's `dlqr` on Van Loan weights.

mod common;
use common::{mat, read_reference, rel_err, Rng};
use faer::Mat;
use lqcontrol::linalg::quadrature::gauss_legendre_8;
use lqcontrol::truck_seat::{Actuator, Seat, Weights};
use lqcontrol::{discretize_cost, expm, lqr, lqrd, Error, QuadraticCost, StateSpace};

/// F = [[A, B], [0, 0]] and W = [[Q, N], [Nᵀ, R]] of the defining integral.
fn generator_and_weight(sys: &StateSpace, cost: &QuadraticCost) -> (Mat<f64>, Mat<f64>) {
    let (n, m) = (sys.n_states(), sys.n_inputs());
    let f = Mat::from_fn(n + m, n + m, |i, j| {
        if i < n && j < n {
            sys.a()[(i, j)]
        } else if i < n {
            sys.b()[(i, j - n)]
        } else {
            0.0
        }
    });
    let w = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => cost.q()[(i, j)],
        (true, false) => cost.n()[(i, j - n)],
        (false, true) => cost.n()[(j, i - n)],
        (false, false) => cost.r()[(i - n, j - n)],
    });
    (f, w)
}

/// ∫₀^Ts Mᵀ W M dt with M(t) = e^{[[A, B], [0, 0]] t} (= [[Φ, Γ], [0, I]]), by composite 8-point
/// Gauss–Legendre on panels short enough that ‖F‖·h ≤ 1/4; e^{Ft} at every node by `expm`
/// directly (no doubling, no recursion: independent of the crate's algorithm).
fn quadrature(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let (n, m) = (sys.n_states(), sys.n_inputs());
    let (f, w) = generator_and_weight(sys, cost);
    let fnorm = (0..n + m)
        .map(|j| (0..n + m).map(|i| f[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let panels = ((4.0 * fnorm * ts).ceil() as usize).max(64);
    let h = ts / panels as f64;
    let mut total = Mat::<f64>::zeros(n + m, n + m);
    for p in 0..panels {
        for (t, wt) in gauss_legendre_8(p as f64 * h, (p + 1) as f64 * h) {
            let e = expm(Mat::from_fn(n + m, n + m, |i, j| f[(i, j)] * t).as_ref()).unwrap();
            total += Mat::from_fn(n + m, n + m, |i, j| wt * (e.transpose() * &w * &e)[(i, j)]);
        }
    }
    (
        total.submatrix(0, 0, n, n).to_owned(),
        total.submatrix(n, n, m, m).to_owned(),
        total.submatrix(0, n, n, m).to_owned(),
    )
}

fn check_against_quadrature(label: &str, sys: &StateSpace, cost: &QuadraticCost, ts: f64) {
    let d = discretize_cost(sys, cost, ts).unwrap();
    let (qd, rd, nd) = quadrature(sys, cost, ts);
    // Each block against its own size: their scales differ by orders of magnitude.
    for (name, got, want) in [("Qd", &d.qd, &qd), ("Rd", &d.rd, &rd), ("Nd", &d.nd, &nd)] {
        let err = rel_err(got, want);
        assert!(
            err <= 1e-10,
            "{label}, Ts = {ts}: {name} relative error {err:e}"
        );
    }
}

#[test]
fn stiff_truck_seat_plant_matches_quadrature() {
    // Table 1 with the physical sign of b: a pole near −3.3e4 rad/s.
    let seat = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let poles = plant.poles().unwrap();
    assert!(
        poles.iter().any(|p| p.re < -3.0e4),
        "the plant should be stiff"
    );
    let cost = Weights::paper().cost().unwrap();
    for ts in [1e-4, 1e-3, 1e-2] {
        check_against_quadrature("truck seat", &plant, &cost, ts);
    }
}

#[test]
fn random_stable_and_unstable_plants_match_quadrature() {
    let mut rng = Rng::new(99);
    for (k, shift) in [(0usize, 1.0), (1, -0.5), (2, 0.0)] {
        let (n, m) = (4, 2);
        let a = rng.matrix(n, n);
        let a = Mat::from_fn(n, n, |i, j| a[(i, j)] - if i == j { shift } else { 0.0 });
        let b = rng.matrix(n, m);
        let sys = StateSpace::continuous(
            a.as_ref(),
            b.as_ref(),
            Mat::<f64>::identity(n, n).as_ref(),
            Mat::<f64>::zeros(n, m).as_ref(),
        )
        .unwrap();
        let g = rng.matrix(n, n);
        let q = &g * g.transpose() + Mat::<f64>::identity(n, n);
        let cost = QuadraticCost::new(q.as_ref(), Mat::<f64>::identity(m, m).as_ref())
            .unwrap()
            .with_cross(Mat::from_fn(n, m, |i, j| 0.05 * (i as f64 - j as f64)).as_ref())
            .unwrap();
        for ts in [0.01, 0.3, 2.0] {
            check_against_quadrature(&format!("random plant {k}"), &sys, &cost, ts);
        }
    }
}

#[test]
fn integrator_matches_the_textbook_closed_form() {
    // ẋ = u, J = ∫ q x² + r u²: Qd = qT, Nd = qT²/2, Rd = rT + qT³/3,
    // X = √(qr + q²T²/12), K = (TX + qT²/2)/(rT + qT³/3 + T²X).
    let (q, r) = (3.0f64, 0.5f64);
    let sys = StateSpace::continuous(
        mat(&[&[0.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let cost = QuadraticCost::new(mat(&[&[q]]).as_ref(), mat(&[&[r]]).as_ref()).unwrap();
    for t in [0.01f64, 0.2, 1.5] {
        let d = lqrd(&sys, &cost, t).unwrap();
        assert!((d.qd[(0, 0)] - q * t).abs() <= 1e-15 * q * t);
        assert!((d.nd[(0, 0)] - q * t * t / 2.0).abs() <= 1e-15 * q * t * t);
        assert!(
            (d.rd[(0, 0)] - (r * t + q * t.powi(3) / 3.0)).abs() <= 1e-15 * (r * t + q * t.powi(3))
        );
        let x = (q * r + q * q * t * t / 12.0).sqrt();
        let k = (t * x + q * t * t / 2.0) / (r * t + q * t.powi(3) / 3.0 + t * t * x);
        assert!((d.x[(0, 0)] - x).abs() <= 1e-13 * x, "T = {t}");
        assert!((d.k[(0, 0)] - k).abs() <= 1e-13 * k, "T = {t}");
    }
}

#[test]
fn digital_gain_tends_to_the_continuous_gain() {
    // First-order convergence K(Ts) = K + O(Ts): each decade of Ts gains a factor ≈ 10. The
    // truck seat's fast closed-loop mode (|λ| ≈ 2e4 rad/s) sets the constant, so at 1 µs the gap
    // is still ~2 % (and the asymptotic regime starts below 10 µs); on a non-stiff plant the gap
    // is below 1e-4 at Ts = 1e-5.
    let seat = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    let k = lqr(&plant, &cost).unwrap().k;
    let errors: Vec<f64> = [1e-5, 1e-6, 1e-7]
        .iter()
        .map(|&ts| rel_err(&lqrd(&plant, &cost, ts).unwrap().k, &k))
        .collect();
    for pair in errors.windows(2) {
        assert!(
            pair[1] < pair[0] / 5.0,
            "not first-order convergence: {errors:?}"
        );
    }
    let di = StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref(),
        mat(&[&[0.0], &[1.0]]).as_ref(),
        mat(&[&[1.0, 0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let cost =
        QuadraticCost::new(Mat::<f64>::identity(2, 2).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    let k = lqr(&di, &cost).unwrap().k;
    let err = rel_err(&lqrd(&di, &cost, 1e-5).unwrap().k, &k);
    assert!(err < 1e-4, "{err:e}");
}

#[test]
fn agrees_with_python_control_dlqr_on_van_loan_weights() {
    let r = read_reference("reference.txt");
    let sys = StateSpace::continuous(
        r["lqrd_a"].as_ref(),
        r["lqrd_b"].as_ref(),
        Mat::<f64>::identity(3, 3).as_ref(),
        Mat::<f64>::zeros(3, 1).as_ref(),
    )
    .unwrap();
    let cost = QuadraticCost::new(r["lqrd_q"].as_ref(), r["lqrd_r"].as_ref())
        .unwrap()
        .with_cross(r["lqrd_n"].as_ref())
        .unwrap();
    let ts = r["lqrd_ts"][(0, 0)];
    let d = lqrd(&sys, &cost, ts).unwrap();
    assert!(rel_err(&d.qd, &r["lqrd_qd"]) < 1e-12);
    assert!(rel_err(&d.rd, &r["lqrd_rd"]) < 1e-12);
    assert!(rel_err(&d.nd, &r["lqrd_nd"]) < 1e-12);
    assert!(
        rel_err(&d.k, &r["lqrd_k"]) < 1e-11,
        "{:e}",
        rel_err(&d.k, &r["lqrd_k"])
    );
    assert!(rel_err(&d.x, &r["lqrd_x"]) < 1e-11);
    assert!(d.residual < 1e-13);
}

#[test]
fn any_sample_time_on_a_stable_plant_gives_a_result_or_an_error_never_nan() {
    let seat = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    for ts in [1e-7, 1e-3, 0.1, 1.0, 100.0, 1e4] {
        let d = discretize_cost(&plant, &cost, ts).unwrap();
        for m in [&d.qd, &d.rd, &d.nd, &d.ad, &d.bd] {
            assert!(
                (0..m.nrows()).all(|i| (0..m.ncols()).all(|j| m[(i, j)].is_finite())),
                "Ts = {ts}"
            );
        }
        if let Ok(design) = lqrd(&plant, &cost, ts) {
            assert!(
                design.k.norm_max().is_finite() && design.poles.iter().all(|p| p.norm() < 1.0),
                "Ts = {ts}"
            );
        }
    }
    for ts in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            lqrd(&plant, &cost, ts),
            Err(Error::InvalidParameter { name: "ts", .. })
        ));
    }
}

/// The textbook formula (MATLAB's `lqrd`): one exponential of [[−Fᵀ, W], [0, F]]·Ts, then
/// I = e^{FᵀTs} · (upper-right block). Kept here only to document why the crate does not use it.
fn van_loan(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> Option<Mat<f64>> {
    let (n, m) = (sys.n_states(), sys.n_inputs());
    let k = n + m;
    let (f, w) = generator_and_weight(sys, cost);
    let big = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
        (true, true) => -f[(j, i)] * ts,
        (true, false) => w[(i, j - k)] * ts,
        (false, true) => 0.0,
        (false, false) => f[(i - k, j - k)] * ts,
    });
    let e = expm(big.as_ref()).ok()?;
    let phi = e.submatrix(k, k, k, k).to_owned();
    let g12 = e.submatrix(0, k, k, k).to_owned();
    Some(phi.transpose() * g12)
}

#[test]
fn textbook_van_loan_formula_fails_on_the_stiff_plant() {
    // The claim of docs/algorithms.md, checked: on the b > 0 Table 1 plant the single-exponential
    // formula is accurate at 0.1 ms, misses the 1e-10 bar by orders of magnitude at 1 ms and
    // returns garbage at 10 ms (measured 2026-12-13: worst block 2.1e-15, 1.6e-3, 7e125).
    let seat = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    let worst_block_error = |ts: f64| {
        let (qd, rd, nd) = quadrature(&plant, &cost, ts);
        match van_loan(&plant, &cost, ts) {
            Some(i) => {
                let q = i.submatrix(0, 0, 6, 6).to_owned();
                let r = i.submatrix(6, 6, 1, 1).to_owned();
                let n = i.submatrix(0, 6, 6, 1).to_owned();
                rel_err(&q, &qd).max(rel_err(&r, &rd)).max(rel_err(&n, &nd))
            }
            None => f64::INFINITY,
        }
    };
    let errors: Vec<f64> = [1e-4, 1e-3, 1e-2]
        .iter()
        .map(|&ts| worst_block_error(ts))
        .collect();
    eprintln!("Van Loan worst relative block error at 0.1, 1, 10 ms: {errors:?}");
    assert!(errors[0] < 1e-10, "Van Loan should still be fine at 0.1 ms");
    assert!(errors[1] > 1e-6, "Van Loan at 1 ms: {:e}", errors[1]);
    assert!(
        errors[2] >= 1.0 || errors[2].is_nan(),
        "Van Loan at 10 ms: {:e}",
        errors[2]
    );
}

/// The largest relative change of the closed loop Ad − BdK over `trials` perturbations of the
/// sampled data (Ad, Bd, Qd, Rd, Nd) by relative amounts of up to 2ε entry by entry: an
/// experiment on how far the data's own rounding determines the controller.
fn closed_loop_spread_under_rounding(sys: &StateSpace, cost: &QuadraticCost, ts: f64) -> f64 {
    use lqcontrol::Dare;
    let d = discretize_cost(sys, cost, ts).unwrap();
    let solve = |ad: &Mat<f64>, bd: &Mat<f64>, qd: &Mat<f64>, rd: &Mat<f64>, nd: &Mat<f64>| {
        Dare::new(ad.as_ref(), bd.as_ref(), qd.as_ref(), rd.as_ref())
            .cross(nd.as_ref())
            .solve()
            .map(|sol| &d.ad - &d.bd * &sol.k)
    };
    let Ok(base) = solve(&d.ad, &d.bd, &d.qd, &d.rd, &d.nd) else {
        return f64::INFINITY;
    };
    let mut rng = Rng::new(2026);
    let mut spread = 0.0f64;
    for _ in 0..10 {
        let mut perturb = |m: &Mat<f64>| {
            Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
                m[(i, j)] * (1.0 + 2.0 * f64::EPSILON * rng.normal().clamp(-1.0, 1.0))
            })
        };
        let symmetric =
            |m: Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
        let (ad, bd, nd) = (perturb(&d.ad), perturb(&d.bd), perturb(&d.nd));
        let (qd, rd) = (symmetric(perturb(&d.qd)), symmetric(perturb(&d.rd)));
        spread = match solve(&ad, &bd, &qd, &rd, &nd) {
            Ok(acl) => spread.max((&acl - &base).norm_l2() / base.norm_l2()),
            Err(_) => f64::INFINITY,
        };
    }
    spread
}

#[test]
fn sample_times_whose_data_do_not_determine_the_controller_are_refused() {
    // Table 1's printed actuator: the plant has a pole at +3.27e4 rad/s and grows by e^{32.7}
    // per millisecond; its sampled weights Qd, Nd, Rd become nearly proportional. lqrd must
    // design where ε-sized perturbations of the sampled data move the closed loop by less than
    // √ε (relative) and refuse, naming the sample time, where they move it by more — an
    // experiment independent of lqrd's first-order estimate. Measured: 9·10⁻⁹ at 0.3 ms,
    // 1.6·10⁻⁷ at 0.35 ms, 2·10⁻³ at 0.5 ms, a refused or unstable DARE at 1 ms.
    let plant = Seat::table1()
        .augmented_plant()
        .unwrap()
        .select_inputs(&[0])
        .unwrap();
    let cost = Weights::paper().cost().unwrap();
    for ts in [1e-4, 2e-4, 3e-4, 3.5e-4, 5e-4, 1e-3] {
        let spread = closed_loop_spread_under_rounding(&plant, &cost, ts);
        match lqrd(&plant, &cost, ts) {
            Ok(_) => assert!(
                spread <= 1.5e-8,
                "Ts = {ts}: designed, but spread {spread:e}"
            ),
            Err(Error::InvalidParameter { name: "ts", .. }) => {
                assert!(spread > 1.5e-8, "Ts = {ts}: refused, but spread {spread:e}")
            }
            Err(e) => panic!("Ts = {ts}: {e}"),
        }
    }
    // ẋ = x + u, Q = R = 1: at 10 s the closed loop is determined (X = 18.48865032 by an
    // 80-digit iteration; lqrd's is within 2·10⁻⁹), at 20 s the rounded data are solved
    // exactly by X = 0 (the true X is 38.49) and the design is refused.
    let unstable = StateSpace::continuous(
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let unit = QuadraticCost::new(mat(&[&[1.0]]).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    let x = lqrd(&unstable, &unit, 10.0).unwrap().x[(0, 0)];
    assert!((x - 18.4886503203166).abs() <= 2e-9 * 18.49, "X = {x}");
    for ts in [20.0, 50.0, 200.0] {
        assert!(
            matches!(
                lqrd(&unstable, &unit, ts),
                Err(Error::InvalidParameter { name: "ts", .. })
            ),
            "Ts = {ts}"
        );
    }
    // A cost whose reduced weight vanishes ((x₁ + x₂ + u)² on a double integrator) has X ~ Ts²
    // with a poor relative accuracy at small Ts, but a determined gain: not refused.
    let double = StateSpace::continuous(
        mat(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref(),
        mat(&[&[0.0], &[1.0]]).as_ref(),
        mat(&[&[1.0, 0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    let degenerate = QuadraticCost::new(
        mat(&[&[1.0, 1.0], &[1.0, 1.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
    )
    .unwrap()
    .with_cross(mat(&[&[1.0], &[1.0]]).as_ref())
    .unwrap();
    for ts in [1e-8, 1e-4, 1e-1] {
        let k = lqrd(&double, &degenerate, ts).unwrap().k;
        // lqr's gain is (1, 1); the digital one tends to it as Ts → 0.
        assert!(
            (k[(0, 0)] - 1.0).abs() < ts && (k[(0, 1)] - 1.0).abs() < ts,
            "Ts = {ts}: {k:?}"
        );
    }
}

/// Accuracy of `lqrd` as Ts → 0, against the exact sampled gains of ẋ = ±x + u, Q = R = 1
/// (closed-form data and DARE in 80 digits: `tests/data/lqrd_small_ts.py`). The sampled data
/// themselves carry the limit: Ad = e^{aTs} is stored to ε absolute, so I − Ad — which with
/// Bd ~ Ts carries all the dynamics — has relative error ~ε/(|a|Ts), and the gain inherits
/// about ε/(Ts|λ|), λ = −√2 the closed-loop pole. Measured (a = −1): 2·10⁻¹³ at Ts = 10⁻⁴,
/// 4·10⁻⁹ at 10⁻⁸, 1.6·10⁻⁵ at 10⁻¹², 5.7·10⁻⁴ at 10⁻¹⁴ — each below that bound, so the
/// solver adds nothing to the data's own error (against the exact DARE of the rounded data
/// the errors are 2·10⁻¹³ … 5·10⁻⁷, its conditioning ~1/Ts). The docs of `lqrd` state this.
#[test]
fn gains_at_tiny_sample_times_are_accurate_to_the_rounding_of_the_sampled_data() {
    let reference = read_reference("lqrd_small_ts.txt");
    let cost = QuadraticCost::new(mat(&[&[1.0]]).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    let closed_loop_rate = 2f64.sqrt();
    for a in ["-1", "1"] {
        let plant = StateSpace::continuous(
            mat(&[&[a.parse().unwrap()]]).as_ref(),
            mat(&[&[1.0]]).as_ref(),
            mat(&[&[1.0]]).as_ref(),
            mat(&[&[0.0]]).as_ref(),
        )
        .unwrap();
        for ts in ["1e-4", "1e-6", "1e-8", "1e-10", "1e-12", "1e-14"] {
            let exact = reference[&format!("a_{a}_ts_{ts}")][(0, 0)];
            let t: f64 = ts.parse().unwrap();
            let k = lqrd(&plant, &cost, t).unwrap().k[(0, 0)];
            let error = (k - exact).abs() / exact;
            let data_limit = f64::EPSILON / (t * closed_loop_rate);
            assert!(
                error <= 4.0 * data_limit + 1e-13,
                "a = {a}, Ts = {ts}: relative error {error:.1e}, data limit {data_limit:.1e}"
            );
        }
    }
}

#[test]
fn sample_times_too_short_to_resolve_the_sampled_poles_are_refused_as_such() {
    // At ts = 1e-300 every sampled pole e^{λ·ts} rounds onto the unit circle: the DARE refuses
    // its eigenvalues at the boundary, while the continuous problem is solvable, so the error
    // names the sample time. (ẋ = ±x + u, Q = R = 1: the closed loop decays at √2 /s.)
    let cost = QuadraticCost::new(mat(&[&[1.0]]).as_ref(), mat(&[&[1.0]]).as_ref()).unwrap();
    for a in [-1.0, 1.0] {
        let plant = StateSpace::continuous(
            mat(&[&[a]]).as_ref(),
            mat(&[&[1.0]]).as_ref(),
            mat(&[&[1.0]]).as_ref(),
            mat(&[&[0.0]]).as_ref(),
        )
        .unwrap();
        for ts in [1e-300, 1e-200] {
            match lqrd(&plant, &cost, ts) {
                Err(Error::InvalidParameter {
                    name: "ts", value, ..
                }) => assert_eq!(value, ts),
                other => panic!("a = {a}, ts = {ts:e}: {other:?}"),
            }
        }
    }
    // An integrator the input cannot reach has no stabilising solution at any sample time: that
    // error is kept, not blamed on ts.
    let unreachable = StateSpace::continuous(
        mat(&[&[0.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
        mat(&[&[1.0]]).as_ref(),
        mat(&[&[0.0]]).as_ref(),
    )
    .unwrap();
    for ts in [1e-300, 0.1] {
        let result = lqrd(&unreachable, &cost, ts);
        assert!(
            matches!(
                result,
                Err(Error::EigenvalueOnBoundary { .. } | Error::NoStabilizingSolution { .. })
            ),
            "ts = {ts:e}: {result:?}"
        );
    }
}
