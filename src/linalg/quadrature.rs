//! Gauss–Legendre quadrature, for the few integrals the crate evaluates numerically (the
//! band-limited spectra of the truck seat; the tests' independent reference for the cost and
//! noise integrals).

// Nodes and weights as tabulated (round to the nearest double).
#![allow(clippy::excessive_precision)]

/// Abscissae (positive half) of the 8-point Gauss–Legendre rule on [−1, 1].
const NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329_0,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// The matching weights.
const WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362_0,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// The 8 (node, weight) pairs of the Gauss–Legendre rule mapped to [lo, hi]; the rule is exact
/// for polynomials of degree ≤ 15.
pub fn gauss_legendre_8(lo: f64, hi: f64) -> [(f64, f64); 8] {
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let mut out = [(0.0, 0.0); 8];
    for (k, (x, w)) in NODES.iter().zip(WEIGHTS.iter()).enumerate() {
        out[2 * k] = (mid - half * x, half * w);
        out[2 * k + 1] = (mid + half * x, half * w);
    }
    out
}

/// ∫ₗₒʰⁱ f by the composite 8-point Gauss–Legendre rule on `panels` equal panels.
///
/// # Example
/// ```
/// use lqcontrol::linalg::quadrature::integrate;
/// let v = integrate(|x: f64| x.sin(), 0.0, std::f64::consts::PI, 4);
/// assert!((v - 2.0).abs() < 1e-14);
/// ```
pub fn integrate(f: impl Fn(f64) -> f64, lo: f64, hi: f64, panels: usize) -> f64 {
    let panels = panels.max(1);
    let h = (hi - lo) / panels as f64;
    (0..panels)
        .map(|p| {
            let a = lo + p as f64 * h;
            gauss_legendre_8(a, a + h)
                .iter()
                .map(|&(x, w)| w * f(x))
                .sum::<f64>()
        })
        .sum()
}

/// ∫ f over [`breakpoints[0]`, last breakpoint] by adaptive bisection of the 8-point
/// Gauss–Legendre rule: a panel is accepted when its rule and the sum over its two halves agree
/// to `rel_tol` times the whole integral's magnitude (estimated from the panels between the
/// breakpoints), and split otherwise, down to 2⁻⁴⁰ of its width. Breakpoints at an
/// integrand's narrow features (a resonance) let the first estimate see them. Meant for
/// smooth, non-negative or mildly oscillating integrands; returns NaN if `f` does.
pub(crate) fn integrate_adaptive(f: impl Fn(f64) -> f64, breakpoints: &[f64], rel_tol: f64) -> f64 {
    let rule =
        |a: f64, b: f64| -> f64 { gauss_legendre_8(a, b).iter().map(|&(x, w)| w * f(x)).sum() };
    let halves = |a: f64, b: f64| {
        let m = 0.5 * (a + b);
        rule(a, m) + rule(m, b)
    };
    let panels: Vec<(f64, f64)> = breakpoints
        .windows(2)
        .filter(|p| p[1] > p[0])
        .map(|p| (p[0], p[1]))
        .collect();
    let scale: f64 = panels.iter().map(|&(a, b)| halves(a, b).abs()).sum();
    let mut total = 0.0;
    // Each panel carries its own rule's value, which its parent computed as one of its halves.
    let mut stack: Vec<(f64, f64, usize, f64)> =
        panels.iter().map(|&(a, b)| (a, b, 0, rule(a, b))).collect();
    while let Some((a, b, depth, coarse)) = stack.pop() {
        let m = 0.5 * (a + b);
        let (left, right) = (rule(a, m), rule(m, b));
        let fine = left + right;
        if !fine.is_finite() {
            return f64::NAN;
        }
        if (fine - coarse).abs() <= rel_tol * scale || depth >= 40 {
            total += fine;
        } else {
            stack.push((a, m, depth + 1, left));
            stack.push((m, b, depth + 1, right));
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adaptive_rule_resolves_a_narrow_peak_the_composite_rule_misses() {
        // ∫₋₁¹ d/(x² + d²) dx = 2·atan(1/d), a peak of width d = 10⁻⁶ at 0.
        let d = 1e-6;
        let f = |x: f64| d / (x * x + d * d);
        let exact = 2.0 * (1.0 / d).atan();
        let adaptive = integrate_adaptive(f, &[-1.0, 0.0, 1.0], 1e-14);
        assert!(
            (adaptive / exact - 1.0).abs() < 1e-13,
            "{adaptive} vs {exact}"
        );
        let composite = integrate(f, -1.0, 1.0, 400);
        assert!(
            (composite / exact - 1.0).abs() > 1e-3,
            "the composite rule should miss it"
        );
    }
}
