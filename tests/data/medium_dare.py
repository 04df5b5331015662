"""A 12-state DARE with three inputs (tests/riccati_lqr.rs,
`medium_dares_are_solved_to_working_accuracy`), the first order above the stack fast paths,
solved by the doubling route (`riccati::doubling`): A = 1.3·(Gaussian)/sqrt(12), unstable
(spectral radius ~1.4), B Gaussian 12x3, Q = C'C + I/10 with C Gaussian, R = diag(1, 2, 4);
numpy's default_rng(2026), printed literally as doubles. X from the stable eigenvectors of the
symplectic matrix in 60-digit mpmath (mp_riccati.dare_x), printed as the doubles nearest to it.

Run by hand: python3 medium_dare.py > medium_dare.txt (numpy, mpmath).
"""
import mpmath as mp
import numpy as np

from mp_riccati import dare_x, print_block

mp.mp.dps = 60
n, m = 12, 3
rng = np.random.default_rng(2026)
A = 1.3 * rng.standard_normal((n, n)) / np.sqrt(n)
B = rng.standard_normal((n, m))
C = rng.standard_normal((n, n))
Q = C.T @ C + 0.1 * np.eye(n)
Q = 0.5 * (Q + Q.T)
R = np.diag([1.0, 2.0, 4.0])

x = dare_x(A, B, Q, R)
print("# 12-state DARE (tests/data/medium_dare.py), 60-digit X rounded to double")
print("# spectral radius of A: %.3f" % max(abs(np.linalg.eigvals(A))))
print_block("a", A)
print_block("b", B)
print_block("q", Q)
print_block("r", R)
print_block("x", np.array([[float(v) for v in row] for row in x.tolist()]))
