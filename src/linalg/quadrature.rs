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
