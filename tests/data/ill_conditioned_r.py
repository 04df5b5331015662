#!/usr/bin/env python3
"""CAREs with an ill-conditioned input weight R = U diag(1, d) U^T (U a rotation by 0.3 rad),
A, B fixed 4x2 data, Q = I: the reference solutions for tests/riccati_lqr.rs
(`ill_conditioned_r_is_solved_through_the_extended_pencil`).

X is computed with mpmath at 80 digits from the Hamiltonian's stable eigenvectors, on the
double-precision data (so it is the exact solution of the problem the test poses). Also prints
the forward error of scipy's solve_continuous_are (LAPACK QZ on the extended pencil), and how
much X moves when every entry of A, B, R is perturbed by a relative 1e-16 (the problem's own
sensitivity), for comparison with the bounds in the test; then the DARE's references for the
same data (`ill_conditioned_r_dare_is_refined_on_the_true_equation`)."""
import math

import mpmath as mp
import numpy as np
import scipy.linalg as sl

from mp_riccati import care_x as exact_x, dare_x as exact_x_discrete

mp.mp.dps = 80
N = 4
A = np.array([[((i * 7 + j * 3) % 5) * 0.3 - 0.5 + (0.2 if i == j else 0.0) for j in range(N)] for i in range(N)])
B = np.array([[((i * 5 + j * 11) % 7) * 0.2 - 0.4 for j in range(2)] for i in range(N)])
Q = np.eye(N)
C, S = math.cos(0.3), math.sin(0.3)
U = np.array([[C, -S], [S, C]])


def r_of(d):
    # The same expression, in the same order, as the Rust test.
    return np.array([[U[i][0] * U[j][0] * 1.0 + U[i][1] * U[j][1] * d for j in range(2)] for i in range(2)])


rng = np.random.default_rng(1)
for d in [1e-3, 1e-6, 1e-10, 1e-13]:
    r = r_of(d)
    x = exact_x(A, B, Q, r)
    scipy_err = np.linalg.norm(sl.solve_continuous_are(A, B, Q, r) - x) / np.linalg.norm(x)
    pert = lambda m: m * (1 + 1e-16 * rng.standard_normal(m.shape))
    rp = pert(r)
    moved = np.linalg.norm(exact_x(pert(A), pert(B), Q, (rp + rp.T) / 2) - x) / np.linalg.norm(x)
    print(f"d = {d:.0e}: scipy forward error {scipy_err:.1e}, data perturbation 1e-16 moves X by {moved:.1e}")
    print("  X =", ", ".join(f"{v:.17e}" for v in x.flatten()))

print("DARE (the same A, B, Q, R):")
for d in [1e-6, 1e-13]:
    r = r_of(d)
    x = exact_x_discrete(A, B, Q, r)
    scipy_err = np.linalg.norm(sl.solve_discrete_are(A, B, Q, r) - x) / np.linalg.norm(x)
    print(f"d = {d:.0e}: scipy forward error {scipy_err:.1e}")
    print("  X =", ", ".join(f"{v:.17e}" for v in x.flatten()))
