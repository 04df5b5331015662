//! Lyapunov and Stein equations of order n ≤ [`MAX_ORDER`] with a symmetric right-hand side,
//! solved on the stack: the Kronecker form restricted to symmetric X, n(n+1)/2 ≤ 36 unknowns,
//! by Gaussian elimination with partial pivoting (`linalg::small::lyapunov` / `stein`, the
//! kernels of the small-plant Riccati fast paths' Newton corrections), on the diagonally
//! balanced A (D⁻¹AD, D powers of 2: X = DX̃D exactly, as Bartels–Stewart's route balances).
//! For such orders this costs less than a real Schur form and its transformations, and it
//! allocates only the result. `lyap` and `dlyap` try it first and return its X only when its
//! relative residual in the original units is at rounding level, as they do for Smith's sum;
//! anything else (a singular or ill-conditioned system, a residual above that level) goes to
//! Bartels–Stewart, which has the eigenvalue test and the errors.

use super::Equation;
use crate::linalg::balance::diagonal_balance;
use crate::linalg::padded;
use crate::linalg::small::{lyapunov, stein, Square};
use faer::{Mat, MatRef};

/// The largest order solved this way (36 unknowns).
pub(super) const MAX_ORDER: usize = 8;

/// X with A X + X Aᵀ + Q = 0 (`Continuous`) or A X Aᵀ − X + Q = 0 (`Discrete`) for a
/// symmetric Q, exactly symmetric; `None` for n = 0 or n > [`MAX_ORDER`], or when the system
/// is numerically singular or its solution not finite. Q's symmetric part is used.
pub(super) fn solve(
    equation: Equation,
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Option<Mat<f64>> {
    match a.nrows() {
        1 => at_order::<1, 1>(equation, a, q),
        2 => at_order::<2, 3>(equation, a, q),
        3 => at_order::<3, 6>(equation, a, q),
        4 => at_order::<4, 10>(equation, a, q),
        5 => at_order::<5, 15>(equation, a, q),
        6 => at_order::<6, 21>(equation, a, q),
        7 => at_order::<7, 28>(equation, a, q),
        8 => at_order::<8, 36>(equation, a, q),
        _ => None,
    }
}

/// [`solve`] at order N (K = N(N + 1)/2 unknowns).
fn at_order<const N: usize, const K: usize>(
    equation: Equation,
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Option<Mat<f64>> {
    let d = diagonal_balance(a).unwrap_or_else(|| vec![1.0; N]);
    // The kernels solve ÃᵀX̃ + X̃Ã + C = 0 and ÃᵀX̃Ã − X̃ + C = 0: pass (D⁻¹AD)ᵀ, whose column j
    // is row j of D⁻¹AD, and C = D⁻¹(Q + Qᵀ)/2 D⁻¹.
    let balanced_t: Square<N> =
        std::array::from_fn(|j| std::array::from_fn(|i| a[(j, i)] * (d[i] / d[j])));
    let c: Square<N> = std::array::from_fn(|j| {
        std::array::from_fn(|i| 0.5 * (q[(i, j)] + q[(j, i)]) / (d[i] * d[j]))
    });
    let x = match equation {
        Equation::Continuous => lyapunov::<N, K>(&balanced_t, &c)?,
        Equation::Discrete => stein::<N, K>(&balanced_t, &c)?,
    };
    Some(padded::from_fn(N, N, |i, j| x[j][i] * (d[i] * d[j])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lyapunov::BalancedSchur;

    /// Deterministic entries in [−½, ½).
    fn noise(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    #[test]
    fn kronecker_solutions_agree_with_bartels_stewart_also_in_mixed_units() {
        let mut state = 11;
        for n in 1..=MAX_ORDER {
            for units in [0, 6] {
                // States in units up to 10^±units apart: A = T⁻¹A₀T, Q = T⁻¹Q₀T⁻¹ with
                // T = diag(10^k), so X = T⁻¹X₀T⁻¹ (compared as X₀, of order 1).
                let t: Vec<f64> = (0..n)
                    .map(|i| 10f64.powi(((i * 7) % (2 * units + 1)) as i32 - units as i32))
                    .collect();
                let a0 = padded::from_fn(n, n, |i, j| {
                    noise(&mut state) / (n as f64).sqrt() - if i == j { 1.2 } else { 0.0 }
                });
                let g = padded::from_fn(n, n, |_, _| noise(&mut state));
                let q0 = &g * g.transpose() + Mat::<f64>::identity(n, n);
                let a = padded::from_fn(n, n, |i, j| a0[(i, j)] * t[j] / t[i]);
                let q = padded::from_fn(n, n, |i, j| q0[(i, j)] / (t[i] * t[j]));
                // A stable discrete A for the Stein equation.
                let ad = padded::from_fn(n, n, |i, j| {
                    a[(i, j)] * 0.3 + if i == j { 0.5 } else { 0.0 }
                });
                for (equation, a) in [(Equation::Continuous, &a), (Equation::Discrete, &ad)] {
                    let mine = solve(equation, a.as_ref(), q.as_ref()).unwrap();
                    let reference = BalancedSchur::new(a.as_ref())
                        .unwrap()
                        .solve(equation, q.as_ref())
                        .unwrap();
                    // Entrywise, in the units that make X of order 1 (X = T X₀ Tᵀ).
                    for j in 0..n {
                        for i in 0..n {
                            let to_unit = t[i] * t[j];
                            let (x, r) = (mine[(i, j)] * to_unit, reference[(i, j)] * to_unit);
                            let size = (0..n)
                                .map(|k| (reference[(k, k)] * t[k] * t[k]).abs())
                                .fold(0.0, f64::max);
                            assert!(
                                (x - r).abs() <= 1e-12 * size,
                                "n = {n}, units ±{units}: ({i}, {j}) {x:e} against {r:e}"
                            );
                            assert_eq!(mine[(i, j)], mine[(j, i)]);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_singular_operator_is_declined() {
        // Eigenvalues 1 and −1: λᵢ + λⱼ = 0 (continuous); 2 and ½: λᵢλⱼ = 1 (discrete).
        let q = Mat::<f64>::identity(2, 2);
        let a = padded::from_fn(2, 2, |i, j| [[1.0, 0.0], [0.0, -1.0]][i][j]);
        assert!(solve(Equation::Continuous, a.as_ref(), q.as_ref()).is_none());
        let a = padded::from_fn(2, 2, |i, j| [[2.0, 0.0], [0.0, 0.5]][i][j]);
        assert!(solve(Equation::Discrete, a.as_ref(), q.as_ref()).is_none());
        assert!(solve(
            Equation::Discrete,
            Mat::<f64>::zeros(9, 9).as_ref(),
            Mat::<f64>::zeros(9, 9).as_ref()
        )
        .is_none());
    }
}
