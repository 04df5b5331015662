//! Matrix exponential: closed forms, the stiff matrix of scipy issue #19584, badly scaled input,
//! and algebraic identities as property tests.

mod common;
use common::{mat, rel_err, Rng};
use faer::Mat;
use lqcontrol::{expm, Error};
use proptest::prelude::*;

#[test]
fn stiff_lower_triangular_matrix_of_scipy_issue_19584() {
    // e^{[[a, 0], [c, d]]} = [[e^a, 0], [c (e^a − e^d)/(a − d), e^d]], here at several scales t.
    for &t in &[1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0] {
        let (a, c, d) = (-494.0 * t, 12566.0 * t, -12566.0 * t);
        let e = expm(mat(&[&[a, 0.0], &[c, d]]).as_ref()).unwrap();
        let off = c * (a.exp() - d.exp()) / (a - d);
        let exact = mat(&[&[a.exp(), 0.0], &[off, d.exp()]]);
        for i in 0..2 {
            for j in 0..2 {
                let (got, want) = (e[(i, j)], exact[(i, j)]);
                assert!(got.is_finite(), "t = {t}: entry ({i},{j}) not finite");
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs() + 1e-300,
                    "t = {t}: ({i},{j}) {got:e} vs {want:e}"
                );
            }
        }
    }
}

#[test]
fn strongly_nonnormal_triangular_matrices_have_their_closed_form() {
    // e^{[[a, b], [0, c]]} = [[e^a, b (e^a − e^c)/(a − c)], [0, e^c]] (b e^a for a = c), and for
    // A = I + N with N the 3×3 shift times b: e·(I + N + N²/2). For b ≥ 10¹⁰ the degree chosen
    // from ‖Aᵏ‖^(1/k) (A² − 2A + I = 0) left the Padé denominator with rcond 2.5·10⁻¹⁸, and it
    // was refused as singular; scipy 1.17 returns these to 1e-16.
    for &b in &[1e5, 1e10, 1e15] {
        for &(a, c) in &[(1.0f64, 1.0f64), (0.0, 0.0), (2.0, 1.0), (-1.0, -1.0)] {
            let e = expm(mat(&[&[a, b], &[0.0, c]]).as_ref())
                .unwrap_or_else(|err| panic!("b = {b:e}, a = {a}, c = {c}: {err}"));
            let off = if a == c {
                b * a.exp()
            } else {
                b * (a.exp() - c.exp()) / (a - c)
            };
            let exact = mat(&[&[a.exp(), off], &[0.0, c.exp()]]);
            assert!(
                rel_err(&e, &exact) < 1e-15,
                "b = {b:e}, a = {a}, c = {c}: {:e}",
                rel_err(&e, &exact)
            );
        }
        let a = mat(&[&[1.0, b, 0.0], &[0.0, 1.0, b], &[0.0, 0.0, 1.0]]);
        let e1 = 1f64.exp();
        let exact = mat(&[
            &[e1, e1 * b, e1 * b * b / 2.0],
            &[0.0, e1, e1 * b],
            &[0.0, 0.0, e1],
        ]);
        let e = expm(a.as_ref()).unwrap();
        assert!(
            rel_err(&e, &exact) < 1e-15,
            "3×3, b = {b:e}: {:e}",
            rel_err(&e, &exact)
        );
    }
}

#[test]
fn classic_test_matrices_match_mpmath() {
    // Moler & Van Loan's 2×2, Ward's three, and stiff, nonnormal, Jordan, rotation, mixed-unit
    // and Hilbert cases, against mpmath at 60 digits (tests/data/expm_classics.py, which also
    // prints scipy 1.17's errors: 4.5e-15, 1.1e-13, 2.4e-13, 4.1e-14, 1.4e-16, 1.1e-16,
    // 1.8e-15, 9.7e-12, 4.2e-16, 1.4e-15 in the order below). Bounds are 10–20× what this crate
    // reaches, at least 1e-14. Ward's third has eigenvalues −1, −2, −20 with a condition of the
    // exponential near 10⁵ (Ward 1977): 1.5e-13 here. The rotation through 10³ rad loses
    // ~log10(10³) digits in the squarings (1.0e-13 here, scipy 9.7e-12).
    let data = common::read_reference("expm_classics.txt");
    for (name, bound) in [
        ("moler_vanloan", 2e-13),
        ("ward1", 1e-14),
        ("ward2", 2e-13),
        ("ward3", 2e-12),
        ("nonnormal_1e10", 1e-14),
        ("stiff", 1e-14),
        ("jordan4", 1e-14),
        ("rotation_1e3", 1e-12),
        ("mixed_units", 1e-14),
        ("hilbert8_times_minus20", 5e-14),
    ] {
        let a = &data[&format!("{name}.a")];
        let exact = &data[&format!("{name}.e")];
        let e = expm(a.as_ref()).unwrap_or_else(|err| panic!("{name}: {err}"));
        let err = rel_err(&e, exact);
        assert!(err <= bound, "{name}: relative error {err:e} > {bound:e}");
    }
}

#[test]
fn rotation_generator() {
    for &th in &[0.1, 1.0, 3.0, 30.0] {
        let e = expm(mat(&[&[0.0, th], &[-th, 0.0]]).as_ref()).unwrap();
        let exact = mat(&[&[th.cos(), th.sin()], &[-th.sin(), th.cos()]]);
        assert!((&e - &exact).norm_max() < 1e-14 * th.max(1.0), "θ = {th}");
    }
}

#[test]
fn nilpotent_jordan_block_gives_the_finite_series() {
    // N⁵ = 0: e^{N} = I + N + N²/2 + N³/6 + N⁴/24, entries 1/(j − i)!.
    let n = 5;
    let nil = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let e = expm(nil.as_ref()).unwrap();
    let fact = [1.0, 1.0, 2.0, 6.0, 24.0];
    for i in 0..n {
        for j in 0..n {
            let want = if j >= i { 1.0 / fact[j - i] } else { 0.0 };
            assert!((e[(i, j)] - want).abs() < 1e-15, "({i},{j})");
        }
    }
}

#[test]
fn diagonalisable_matrix_with_known_exponent() {
    // A = V diag(λ) V⁻¹ with V = [[1, 1, 0], [0, 1, 1], [0, 0, 1]] (V⁻¹ known exactly).
    let v = mat(&[&[1.0, 1.0, 0.0], &[0.0, 1.0, 1.0], &[0.0, 0.0, 1.0]]);
    let vinv = mat(&[&[1.0, -1.0, 1.0], &[0.0, 1.0, -1.0], &[0.0, 0.0, 1.0]]);
    let lam: [f64; 3] = [-1.0, 0.5, -3.0];
    let d = Mat::from_fn(3, 3, |i, j| if i == j { lam[i] } else { 0.0 });
    let ed = Mat::from_fn(3, 3, |i, j| if i == j { lam[i].exp() } else { 0.0 });
    let a = &v * &d * &vinv;
    let exact = &v * &ed * &vinv;
    assert!(rel_err(&expm(a.as_ref()).unwrap(), &exact) < 1e-14);
}

#[test]
fn matrix_with_norm_1e4() {
    // Upper triangular [[−1e4, 1e4], [0, −1]]: e = [[e^{-1e4}, 1e4 (e^{-1} − e^{-1e4})/(1e4 − 1)], [0, e^{-1}]].
    let a = mat(&[&[-1e4, 1e4], &[0.0, -1.0]]);
    let e = expm(a.as_ref()).unwrap();
    let off = 1e4 * ((-1f64).exp() - (-1e4f64).exp()) / (1e4 - 1.0);
    assert!((e[(0, 1)] - off).abs() < 1e-14 * off);
    assert!((e[(1, 1)] - (-1f64).exp()).abs() < 1e-15);
    assert!(e[(0, 0)].abs() < 1e-300 && e[(1, 0)] == 0.0);
}

#[test]
fn bad_input_is_an_error() {
    assert!(matches!(
        expm(Mat::<f64>::zeros(2, 3).as_ref()),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        expm(mat(&[&[f64::NAN]]).as_ref()),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        expm(mat(&[&[1.0, f64::INFINITY], &[0.0, 1.0]]).as_ref()),
        Err(Error::NonFinite { .. })
    ));
    // e^{1000} overflows: an error, not ∞.
    assert!(expm(mat(&[&[1000.0]]).as_ref()).is_err());
    assert_eq!(expm(Mat::<f64>::zeros(0, 0).as_ref()).unwrap().nrows(), 0);
}

fn random_matrix(seed: u64, n: usize, scale: f64) -> Mat<f64> {
    let mut rng = Rng::new(seed);
    let m = rng.matrix(n, n);
    let norm = m.norm_l2();
    Mat::from_fn(n, n, |i, j| m[(i, j)] * scale / norm)
}

proptest! {
    #![proptest_config(common::proptest_config(48))]

    #[test]
    fn exponential_identities_hold(seed in any::<u64>(), n in 1usize..8, scale in 0.01f64..4.0) {
        let a = random_matrix(seed, n, scale);
        let e = expm(a.as_ref()).unwrap();
        // Condition-scaled tolerance: errors grow with e^{‖A‖} for non-normal A.
        let tol = 200.0 * n as f64 * f64::EPSILON * (2.0 * scale).exp();
        let minus = Mat::from_fn(n, n, |i, j| -a[(i, j)]);
        let prod = &e * expm(minus.as_ref()).unwrap();
        prop_assert!((&prod - Mat::<f64>::identity(n, n)).norm_max() <= tol);
        let et = expm(a.transpose().to_owned().as_ref()).unwrap();
        prop_assert!((&et - e.transpose()).norm_max() <= tol * e.norm_max().max(1.0));
        let twice = Mat::from_fn(n, n, |i, j| 2.0 * a[(i, j)]);
        let e2 = expm(twice.as_ref()).unwrap();
        prop_assert!((&e2 - &e * &e).norm_max() <= tol * e2.norm_max().max(1.0));
    }
}

#[test]
fn huge_stable_modes_decay_to_zero_instead_of_failing() {
    // ‖A‖ ~ 10¹⁰⁰: A⁴ overflows, which had reached the Padé denominator as ∞ ("V − U
    // singular") although e^A is representable. Closed forms: e^{diag(−c, −1)} = diag(0, e⁻¹);
    // for the upper triangular [[−c, c], [0, −1]], the (0, 1) entry is
    // c·(e⁻¹ − e⁻ᶜ)/(c − 1) → e⁻¹. scipy 1.17 returns NaN for the companion form at 10⁵⁰.
    let e1 = (-1.0f64).exp();
    for c in [1e50, 1e100, 1e200, 1e300] {
        let d = expm(mat(&[&[-c, 0.0], &[0.0, -1.0]]).as_ref()).unwrap();
        assert_eq!(
            (d[(0, 0)], d[(0, 1)], d[(1, 0)]),
            (0.0, 0.0, 0.0),
            "c = {c:e}"
        );
        assert!((d[(1, 1)] - e1).abs() <= 2e-16, "c = {c:e}: {}", d[(1, 1)]);
        let t = expm(mat(&[&[-c, c], &[0.0, -1.0]]).as_ref()).unwrap();
        assert!((t[(0, 1)] - e1).abs() <= 1e-15, "c = {c:e}: {}", t[(0, 1)]);
        assert!((t[(1, 1)] - e1).abs() <= 2e-16 && t[(0, 0)] == 0.0 && t[(1, 0)] == 0.0);
        let companion = expm((mat(&[&[0.0, 1.0], &[-2.0, -3.0]]) * faer::Scale(c)).as_ref());
        assert!(companion.unwrap().norm_max() == 0.0, "c = {c:e}");
    }
}
