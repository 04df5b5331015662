//! Complex generalized Schur form (QZ) of a real matrix pencil, and its reordering.
//!
//! M − λL = Q (S − λT) Zᴴ with Q, Z unitary and S, T upper triangular: faer's QR of L, its
//! generalized Hessenberg reduction and its complex QZ iteration (Moler & Stewart, SIAM J. Numer.
//! Anal. 10 (1973); LAPACK `zgges`). The complex form is used, although the pencil is real,
//! because its diagonal has no 2×2 blocks: reordering needs only the swap of two adjacent 1×1
//! blocks (Kågström, "A direct method for reordering eigenvalues in the generalized real Schur
//! form of a regular matrix pair (A, B)", in *Linear Algebra for Large Scale and Real-Time
//! Applications*, 1993; Kågström & Poromaa, ACM TOMS 22 (1996); LAPACK `ztgex2`/`ztgsen`), which
//! faer does not provide. A real invariant quantity computed from the reordered form (such as
//! the Riccati solution U₂U₁⁻¹ of a subspace closed under conjugation) is real up to rounding.

use crate::error::{Error, Result};
use faer::{Mat, MatRef};
use num_complex::Complex64;

type C = Complex64;

/// The complex generalized Schur form of a real pencil M − λL: M = Q S Zᴴ, L = Q T Zᴴ.
pub(crate) struct ComplexQz {
    pub s: Mat<C>,
    pub t: Mat<C>,
    pub q: Mat<C>,
    pub z: Mat<C>,
}

/// A generalized eigenvalue α/β (β = 0: infinite).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PencilEigenvalue {
    pub alpha: C,
    pub beta: C,
}

impl PencilEigenvalue {
    /// α/β, or `None` for an infinite eigenvalue (|β| at rounding level of ‖L‖).
    pub fn finite(&self, l_norm: f64) -> Option<C> {
        (self.beta.norm() > 8.0 * f64::EPSILON * l_norm).then(|| self.alpha / self.beta)
    }
}

impl ComplexQz {
    /// The QZ decomposition of the real pencil (m, l), both square of the same order.
    pub fn new(m: MatRef<'_, f64>, l: MatRef<'_, f64>) -> Result<Self> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::evd::ComputeEigenvectors;
        use faer::linalg::gevd::{gen_hessenberg, qz_cplx, GeneralizedSchurParams};
        use faer::{Auto, Par};
        let n = m.nrows();
        let complex = |a: MatRef<'_, f64>| Mat::from_fn(n, n, |i, j| C::new(a[(i, j)], 0.0));
        // L = Q₀R, then the pencil (Q₀ᴴM, R) with R upper triangular, as the reduction needs.
        let qr = complex(l).qr();
        let q0 = qr.compute_Q();
        let mut t = qr.R().to_owned();
        let mut s = q0.adjoint() * complex(m);
        let mut q = q0;
        let mut z = Mat::<C>::identity(n, n);
        let hessenberg_params = <gen_hessenberg::GeneralizedHessenbergParams as Auto<C>>::auto();
        let schur_params = <GeneralizedSchurParams as Auto<C>>::auto();
        let scratch = gen_hessenberg::generalized_hessenberg_scratch::<C>(n, hessenberg_params).or(
            qz_cplx::hessenberg_to_qz_scratch::<C>(n, Par::Seq, schur_params),
        );
        let mut buffer = MemBuffer::new(scratch);
        let stack = MemStack::new(&mut buffer);
        gen_hessenberg::generalized_hessenberg(
            s.as_mut(),
            t.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            Par::Seq,
            stack,
            hessenberg_params,
        );
        let mut alpha = faer::Col::<C>::zeros(n);
        let mut beta = faer::Col::<C>::zeros(n);
        qz_cplx::hessenberg_to_qz(
            s.as_mut(),
            t.as_mut(),
            Some(q.as_mut()),
            Some(z.as_mut()),
            alpha.as_mut(),
            beta.as_mut(),
            ComputeEigenvectors::Yes,
            Par::Seq,
            schur_params,
            stack,
        );
        for j in 0..n {
            for i in j + 1..n {
                s[(i, j)] = C::new(0.0, 0.0);
                t[(i, j)] = C::new(0.0, 0.0);
            }
        }
        let finite = |a: &Mat<C>| a.col_iter().all(|c| c.iter().all(|v| v.is_finite()));
        if !(finite(&s) && finite(&t) && finite(&q) && finite(&z)) {
            return Err(Error::NoConvergence {
                algorithm: "QZ iteration",
                iterations: 30 * n,
            });
        }
        Ok(Self { s, t, q, z })
    }

    pub fn order(&self) -> usize {
        self.s.nrows()
    }

    pub fn eigenvalue(&self, k: usize) -> PencilEigenvalue {
        PencilEigenvalue {
            alpha: self.s[(k, k)],
            beta: self.t[(k, k)],
        }
    }

    /// Reorders the form so that every eigenvalue `select` accepts comes first (as `ztgsen`),
    /// by adjacent swaps; returns how many were selected.
    pub fn reorder(&mut self, select: impl Fn(PencilEigenvalue) -> bool) -> Result<usize> {
        let n = self.order();
        let selected: Vec<bool> = (0..n).map(|k| select(self.eigenvalue(k))).collect();
        let mut placed = 0;
        for (k, &chosen) in selected.iter().enumerate() {
            if chosen {
                // Bubble the eigenvalue at k up to position `placed`.
                for j in (placed..k).rev() {
                    self.swap(j)?;
                }
                placed += 1;
            }
        }
        Ok(placed)
    }

    /// Swaps the 1×1 blocks at j and j + 1 by unitary rotations from both sides; rejected (as
    /// `ztgex2`'s weak and strong stability tests do) when the swapped pencil is not within
    /// 100·ε·‖block‖_F of an equivalent of the original one.
    fn swap(&mut self, j: usize) -> Result<()> {
        let n = self.order();
        let (s11, s12, s22) = (self.s[(j, j)], self.s[(j, j + 1)], self.s[(j + 1, j + 1)]);
        let (t11, t12, t22) = (self.t[(j, j)], self.t[(j, j + 1)], self.t[(j + 1, j + 1)]);
        // The right eigenvector z of the lower eigenvalue (s22, t22) spans the kernel of
        // t22·S − s22·T = [[f, g], [0, 0]]; Z's first column is z.
        let f = t22 * s11 - s22 * t11;
        let g = t22 * s12 - s22 * t12;
        let (zc, zs) = unit_pair(g, -f);
        let zrot = [[zc, -zs.conj()], [zs, zc.conj()]];
        // S z and T z are parallel; Q's first column is the direction of the better determined
        // of the two (the one with the larger norm relative to its block).
        let s_block = [[s11, s12], [C::new(0.0, 0.0), s22]];
        let t_block = [[t11, t12], [C::new(0.0, 0.0), t22]];
        let sz = apply2(&s_block, &[zc, zs]);
        let tz = apply2(&t_block, &[zc, zs]);
        let s_norm = frob2(&s_block);
        let t_norm = frob2(&t_block);
        let use_s = norm2(&sz) * t_norm >= norm2(&tz) * s_norm;
        let (qc, qs) = if use_s {
            unit_pair(sz[0], sz[1])
        } else {
            unit_pair(tz[0], tz[1])
        };
        let qrot = [[qc, -qs.conj()], [qs, qc.conj()]];
        let new_s = equivalence(&qrot, &s_block, &zrot);
        let new_t = equivalence(&qrot, &t_block, &zrot);
        let eps = f64::EPSILON;
        let thresh_s = (100.0 * eps * s_norm).max(f64::MIN_POSITIVE / eps);
        let thresh_t = (100.0 * eps * t_norm).max(f64::MIN_POSITIVE / eps);
        let weak = new_s[1][0].norm() <= thresh_s && new_t[1][0].norm() <= thresh_t;
        // Strong test: Q·(swapped, with the (2,1) entries set to zero)·Zᴴ reproduces the block.
        let back = |new: &[[C; 2]; 2], old: &[[C; 2]; 2]| {
            let mut triangular = *new;
            triangular[1][0] = C::new(0.0, 0.0);
            let restored = equivalence_back(&qrot, &triangular, &zrot);
            let mut d = 0.0f64;
            for i in 0..2 {
                for k in 0..2 {
                    d += (restored[i][k] - old[i][k]).norm_sqr();
                }
            }
            d.sqrt()
        };
        let strong =
            weak && back(&new_s, &s_block) <= thresh_s && back(&new_t, &t_block) <= thresh_t;
        if !strong {
            return Err(Error::SwapRejected {
                position: j,
                residual: new_s[1][0].norm().max(new_t[1][0].norm()),
                threshold: thresh_s.max(thresh_t),
            });
        }
        for a in [&mut self.s, &mut self.t] {
            rotate_columns(a, j, &zrot, 0..j + 2);
            rotate_rows(a, j, &qrot, j..n);
            a[(j + 1, j)] = C::new(0.0, 0.0);
        }
        rotate_columns(&mut self.z, j, &zrot, 0..n);
        rotate_columns(&mut self.q, j, &qrot, 0..n);
        Ok(())
    }
}

/// (c, s) = (a, b)/‖(a, b)‖, or (1, 0) for a zero vector.
fn unit_pair(a: C, b: C) -> (C, C) {
    let r = (a.norm_sqr() + b.norm_sqr()).sqrt();
    if r == 0.0 || !r.is_finite() {
        // A zero direction: both eigenvalues coincide (f = g = 0), the identity swaps nothing
        // and the stability tests decide.
        return (C::new(1.0, 0.0), C::new(0.0, 0.0));
    }
    (a / r, b / r)
}

fn apply2(a: &[[C; 2]; 2], v: &[C; 2]) -> [C; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

fn norm2(v: &[C; 2]) -> f64 {
    (v[0].norm_sqr() + v[1].norm_sqr()).sqrt()
}

fn frob2(a: &[[C; 2]; 2]) -> f64 {
    a.iter().flatten().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

/// Qᴴ A Z for 2×2 matrices.
fn equivalence(q: &[[C; 2]; 2], a: &[[C; 2]; 2], z: &[[C; 2]; 2]) -> [[C; 2]; 2] {
    let mut out = [[C::new(0.0, 0.0); 2]; 2];
    for i in 0..2 {
        for k in 0..2 {
            for p in 0..2 {
                for r in 0..2 {
                    out[i][k] += q[p][i].conj() * a[p][r] * z[r][k];
                }
            }
        }
    }
    out
}

/// Q A Zᴴ for 2×2 matrices (the inverse of [`equivalence`]).
fn equivalence_back(q: &[[C; 2]; 2], a: &[[C; 2]; 2], z: &[[C; 2]; 2]) -> [[C; 2]; 2] {
    let mut out = [[C::new(0.0, 0.0); 2]; 2];
    for i in 0..2 {
        for k in 0..2 {
            for p in 0..2 {
                for r in 0..2 {
                    out[i][k] += q[i][p] * a[p][r] * z[k][r].conj();
                }
            }
        }
    }
    out
}

/// Columns j, j + 1 of `a` (rows in `rows`) times the 2×2 unitary `u`.
fn rotate_columns(a: &mut Mat<C>, j: usize, u: &[[C; 2]; 2], rows: std::ops::Range<usize>) {
    for i in rows {
        let (x, y) = (a[(i, j)], a[(i, j + 1)]);
        a[(i, j)] = x * u[0][0] + y * u[1][0];
        a[(i, j + 1)] = x * u[0][1] + y * u[1][1];
    }
}

/// Rows j, j + 1 of `a` (columns in `cols`) times uᴴ from the left.
fn rotate_rows(a: &mut Mat<C>, j: usize, u: &[[C; 2]; 2], cols: std::ops::Range<usize>) {
    for k in cols {
        let (x, y) = (a[(j, k)], a[(j + 1, k)]);
        a[(j, k)] = u[0][0].conj() * x + u[1][0].conj() * y;
        a[(j + 1, k)] = u[0][1].conj() * x + u[1][1].conj() * y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pencil(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>) {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let m = Mat::from_fn(n, n, |_, _| next());
        let l = Mat::from_fn(n, n, |i, j| next() + if i == j { 2.0 } else { 0.0 });
        (m, l)
    }

    fn backward_error(qz: &ComplexQz, m: &Mat<f64>, l: &Mat<f64>) -> f64 {
        let n = m.nrows();
        let mut worst = 0.0f64;
        for (a, f) in [(m, &qz.s), (l, &qz.t)] {
            let back = &qz.q * f * qz.z.adjoint();
            let d = Mat::from_fn(n, n, |i, j| back[(i, j)] - C::new(a[(i, j)], 0.0));
            worst = worst.max(d.norm_l2() / a.norm_l2());
        }
        let unitary = |u: &Mat<C>| (u.adjoint() * u - Mat::<C>::identity(n, n)).norm_l2();
        worst.max(unitary(&qz.q)).max(unitary(&qz.z))
    }

    #[test]
    fn qz_is_a_backward_stable_unitary_equivalence() {
        for seed in 1..6 {
            let (m, l) = pencil(9, seed);
            let qz = ComplexQz::new(m.as_ref(), l.as_ref()).unwrap();
            assert!(backward_error(&qz, &m, &l) < 1e-14, "seed {seed}");
        }
    }

    #[test]
    fn reordering_moves_the_selected_eigenvalues_first_and_keeps_the_equivalence() {
        for seed in 1..6 {
            let (m, l) = pencil(10, seed);
            let mut qz = ComplexQz::new(m.as_ref(), l.as_ref()).unwrap();
            let before: Vec<C> = (0..10)
                .map(|k| qz.eigenvalue(k).finite(1.0).unwrap())
                .collect();
            let stable = |e: PencilEigenvalue| (e.alpha / e.beta).re < 0.0;
            let count = qz.reorder(stable).unwrap();
            assert_eq!(count, before.iter().filter(|l| l.re < 0.0).count());
            for k in 0..10 {
                let lambda = qz.eigenvalue(k).finite(1.0).unwrap();
                assert_eq!(lambda.re < 0.0, k < count, "seed {seed}, position {k}");
                // Each eigenvalue survives the swaps to rounding level.
                let nearest = before
                    .iter()
                    .map(|b| (b - lambda).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-12 * (1.0 + lambda.norm()), "seed {seed}");
            }
            assert!(backward_error(&qz, &m, &l) < 1e-14, "seed {seed}");
        }
    }
}
