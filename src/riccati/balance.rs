//! Symplectic balancing: the diagonal similarity T = diag(D, D⁻¹) that equalises the row and
//! column norms of a 2n×2n matrix with the Hamiltonian block layout [[A, G], [Q, Aᵀ]] (signs
//! aside) while keeping its structure — T⁻¹HT is Hamiltonian when H is, and T⁻¹(M ± L)T comes
//! from a symplectic pencil when M ± L does. The solution transforms as X' = DXD.
//!
//! Without it, a plant whose input or output is scaled by many orders of magnitude (CAREX 2.9:
//! B = 8·10⁵ against weights of 10⁻¹⁴) gives a Hamiltonian whose norm is set by one block; the
//! QR algorithm's backward error ε‖H‖ then swamps the stable eigenvalues closest to the axis,
//! and the boundary test rightly refuses them. Balancing restores the information: it is the
//! scaling step of LAPACK's `dgebal` (Parlett & Reinsch, Numer. Math. 13 (1969); James, Langou &
//! Lowery, "On matrix balancing and eigenvector computation", arXiv:1401.5766, 2014, for the
//! 2-norms) constrained to pairs (dᵢ, 1/dᵢ), as in Benner, "Symplectic balancing of Hamiltonian
//! matrices", SIAM J. Sci. Comput. 22 (2001). Factors are powers of 2, so scaling is exact; the
//! search is the one of [`crate::linalg::balance`].

use crate::linalg::balance::{best_exponent, pow2, sweep, sweep_in};
use crate::linalg::small::{from_entries, Square};
use faer::Mat;

/// T = diag(D, D⁻¹) (powers of 2), kept with its inverse.
pub(crate) struct SymplecticScaling {
    /// The diagonal of T = diag(D, D⁻¹) (length 2n) and of T⁻¹.
    t: Vec<f64>,
    t_inv: Vec<f64>,
}

impl SymplecticScaling {
    /// The balancing of H = [[A, −σG], [−Q/σ, −Aᵀ]] (G, Q symmetric); `None` when no pair of
    /// indices gains (well-scaled data, the common case: one sweep of O(n²) work).
    pub fn balance(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, sigma: f64) -> Option<Self> {
        Self::balance_entries(
            a.nrows(),
            (|i, j| a[(i, j)], |i, j| g[(i, j)], |i, j| q[(i, j)]),
            sigma,
        )
    }

    /// [`SymplecticScaling::balance`] for (A, G, Q) given entry by entry.
    #[inline(always)]
    fn balance_entries<A, G, Q>(n: usize, (a, g, q): (A, G, Q), sigma: f64) -> Option<Self>
    where
        A: Fn(usize, usize) -> f64,
        G: Fn(usize, usize) -> f64,
        Q: Fn(usize, usize) -> f64,
    {
        let balanced = sweep(
            n,
            #[inline(always)]
            |i, current, d: &[f64], inv: &[f64]| {
                let q_over_sigma = |i, j| q(i, j) / sigma;
                let sigma_g = |i, j| sigma * g(i, j);
                RowColumn::of(i, n, (&a, &sigma_g, &q_over_sigma), (d, inv)).best_exponent(current)
            },
        );
        balanced.map(|(d, inv)| Self {
            t: d.iter().chain(&inv).copied().collect(),
            t_inv: inv.iter().chain(&d).copied().collect(),
        })
    }

    /// D of [`SymplecticScaling::balance`] (`None`: D = I) for the N×N stack arrays of the
    /// small-plant fast paths (columns `a[j]`), on stack arrays and inlined whole into their
    /// dispatched kernels: the same factors.
    #[inline(always)]
    pub fn d_on_stack<const N: usize>(
        (a, g, q): (&Square<N>, &Square<N>, &Square<N>),
        sigma: f64,
    ) -> Option<[f64; N]> {
        // σG and Q/σ once, the roundings made at each use above.
        let sigma_g: Square<N> = from_entries(|i, j| sigma * g[j][i]);
        let q_over_sigma: Square<N> = from_entries(|i, j| q[j][i] / sigma);
        let (mut exponent, mut d, mut inv) = ([0i32; N], [1.0f64; N], [1.0f64; N]);
        // The closure is marked too, so that the fast paths' dispatched kernels compile it for
        // their instruction set (`crate::linalg::simd`).
        let changed = sweep_in(
            (&mut exponent, &mut d, &mut inv),
            #[inline(always)]
            |i, current, d: &[f64], inv: &[f64]| {
                let entries = (
                    &|i: usize, j: usize| a[j][i],
                    &|i: usize, j: usize| sigma_g[j][i],
                    &|i: usize, j: usize| q_over_sigma[j][i],
                );
                RowColumn::of(i, N, entries, (d, inv)).best_exponent(current)
            },
        );
        changed.then_some(d)
    }

    /// The factor t_j / t_i that entry (i, j) of a 2n×2n matrix is multiplied by in T⁻¹HT.
    pub fn factor(&self, i: usize, j: usize) -> f64 {
        self.t[j] * self.t_inv[i]
    }

    /// dᵢ.
    pub fn d(&self, i: usize) -> f64 {
        self.t[i]
    }
}

/// The squared 2-norms of row i and column i of the scaled H, off its diagonal, split by how
/// they change when dᵢ is multiplied by f: column i (A and the off-diagonal Q part) by f, its
/// Q_ii entry by f²; row i (A and the off-diagonal G part) by 1/f, its G_ii entry by 1/f².
/// Row and column n + i are the same numbers by the block symmetry.
struct RowColumn {
    column: f64,
    column_diagonal: f64,
    row: f64,
    row_diagonal: f64,
}

impl RowColumn {
    /// The sums for index i from the entries of A, σG and Q/σ.
    #[inline(always)]
    fn of(
        i: usize,
        n: usize,
        (a, sigma_g, q_over_sigma): (
            &impl Fn(usize, usize) -> f64,
            &impl Fn(usize, usize) -> f64,
            &impl Fn(usize, usize) -> f64,
        ),
        (d, inv): (&[f64], &[f64]),
    ) -> Self {
        // Column i: aⱼᵢdᵢ/dⱼ and (qⱼᵢ/σ)dᵢdⱼ; row i: aᵢⱼdⱼ/dᵢ and σgᵢⱼ/(dᵢdⱼ) — dᵢ factored out.
        let (mut column, mut row) = (0.0, 0.0);
        for j in (0..n).filter(|&j| j != i) {
            column += (a(j, i) * inv[j]).powi(2) + (q_over_sigma(j, i) * d[j]).powi(2);
            row += (a(i, j) * d[j]).powi(2) + (sigma_g(i, j) * inv[j]).powi(2);
        }
        Self {
            column: column * d[i] * d[i],
            column_diagonal: (q_over_sigma(i, i) * d[i] * d[i]).abs(),
            row: row * inv[i] * inv[i],
            row_diagonal: (sigma_g(i, i) * inv[i] * inv[i]).abs(),
        }
    }

    /// ‖row i‖ + ‖column i‖ after multiplying dᵢ by 2ᵏ.
    #[inline(always)]
    fn cost(&self, k: i32) -> f64 {
        let (up, down) = (pow2(2 * k), pow2(-2 * k));
        (up * self.column + (up * self.column_diagonal).powi(2)).sqrt()
            + (down * self.row + (down * self.row_diagonal).powi(2)).sqrt()
    }

    /// The exponent step for dᵢ (see [`best_exponent`]); `None` also when a side is empty.
    #[inline(always)]
    fn best_exponent(&self, current: i32) -> Option<i32> {
        let empty_column = self.column == 0.0 && self.column_diagonal == 0.0;
        let empty_row = self.row == 0.0 && self.row_diagonal == 0.0;
        if empty_column || empty_row {
            return None;
        }
        best_exponent(
            #[inline(always)]
            |k| self.cost(k),
            current,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::padded;

    #[test]
    fn balanced_data_are_left_alone() {
        let a = padded::from_fn(3, 3, |i, j| 1.0 + (i + 2 * j) as f64 * 0.1);
        let g = padded::identity(3, 3);
        let q = padded::identity(3, 3);
        assert!(SymplecticScaling::balance(&a, &g, &q, 1.0).is_none());
    }

    #[test]
    fn the_stack_kernels_balancing_is_the_schur_paths() {
        // Random (A, G, Q) with states in units up to 2²⁰ apart: the same D on both routes.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || 0.5 * crate::riccati::fast_path_checks::uniform(&mut state);
        let mut rebalanced = 0;
        for _ in 0..300 {
            let units: [f64; 5] = std::array::from_fn(|_| 2f64.powi((uniform() * 40.0) as i32));
            let a: Square<5> =
                std::array::from_fn(|j| std::array::from_fn(|i| uniform() * units[i] / units[j]));
            let symmetric = |scale: f64, uniform: &mut dyn FnMut() -> f64| {
                let upper: Square<5> = std::array::from_fn(|_| std::array::from_fn(|_| uniform()));
                let m: Square<5> = std::array::from_fn(|j| {
                    std::array::from_fn(|i| scale * upper[j.max(i)][j.min(i)])
                });
                m
            };
            let g = symmetric(1.0, &mut uniform);
            let q = symmetric(100.0, &mut uniform);
            let sigma = 2f64.powf(uniform() * 8.0);
            let to_mat = |m: &Square<5>| padded::from_fn(5, 5, |i, j| m[j][i]);
            let heap = SymplecticScaling::balance(&to_mat(&a), &to_mat(&g), &to_mat(&q), sigma);
            let stack = SymplecticScaling::d_on_stack((&a, &g, &q), sigma);
            assert_eq!(
                stack.map(|d| d.to_vec()),
                heap.map(|s| (0..5).map(|i| s.d(i)).collect::<Vec<_>>())
            );
            rebalanced += usize::from(stack.is_some());
        }
        assert!(rebalanced > 200, "{rebalanced} of 300 rebalanced");
    }

    #[test]
    fn a_badly_scaled_state_is_rescaled_and_the_structure_kept() {
        // State 0 is measured in units 2⁴⁰ times too small: x₀' = 2⁴⁰x₀.
        let s = 2f64.powi(40);
        let base = padded::from_fn(2, 2, |i, j| [[-1.0, 2.0], [0.5, -3.0]][i][j]);
        let unit = [s, 1.0];
        let a = padded::from_fn(2, 2, |i, j| base[(i, j)] * unit[i] / unit[j]);
        let g = padded::from_fn(2, 2, |i, j| {
            unit[i] * unit[j] * if i == j { 1.0 } else { 0.0 }
        });
        let q = padded::from_fn(2, 2, |i, j| {
            if i == j {
                1.0 / (unit[i] * unit[j])
            } else {
                0.0
            }
        });
        let scaling = SymplecticScaling::balance(&a, &g, &q, 1.0).expect("must rescale");
        // The scaled A is within a factor 2¹⁰ of the unscaled one (the rest is G against Q).
        let ratio = scaling.d(0) / scaling.d(1);
        assert!(
            (ratio.log2() - 40.0).abs() <= 10.0,
            "d₀/d₁ = 2^{}",
            ratio.log2()
        );
        // Hamiltonian structure: factor(i, j) for block (2, 2) is the transpose's of block (1, 1).
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(scaling.factor(2 + i, 2 + j), scaling.factor(j, i));
                assert_eq!(scaling.factor(i, 2 + j), scaling.factor(j, 2 + i));
            }
        }
    }
}
