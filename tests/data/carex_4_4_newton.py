"""Independent evidence that CAREX 4.4 (rotating axle, n = 421, m = 211) has a stabilising
solution that double precision can compute: scipy's solve_continuous_are (the extended pencil
with QZ) followed by Kleinman's Newton iteration, each step a scipy Lyapunov solve
(A - BK)^T X + X (A - BK) = -(Q + K^T R K). Kleinman (IEEE TAC 13, 1968): from a stabilising
gain the iterates stay stabilising and converge to the stabilising solution. Prints the
residual after each step (as tests/carex.rs measures it), the spectral abscissa of the closed
loop and the invariants tests/carex.rs compares with. Run by hand (numpy, scipy):

    python3 tests/data/carex_4_4_newton.py
"""
import os
import sys

import numpy as np
import scipy
import scipy.linalg as sl

sys.path.insert(0, os.path.dirname(__file__))
from carex_incumbents import carex_4_4, residual  # noqa: E402


def main():
    print(f"numpy {np.__version__}, scipy {scipy.__version__}")
    a, b, q, r = carex_4_4()
    x = sl.solve_continuous_are(a, b, q, r, balanced=True)
    for step in range(8):
        k = np.linalg.solve(r, b.T @ x)
        abscissa = max(np.linalg.eigvals(a - b @ k).real)
        print(f"step {step}: residual {residual(a, b, q, r, x):.2e}, "
              f"closed-loop spectral abscissa {abscissa:.6e}")
        if abscissa >= 0:
            print("  not stabilising: Kleinman's iteration does not apply")
            return
        acl = a - b @ k
        x = sl.solve_continuous_lyapunov(acl.T, -(q + k.T @ r @ k))
        x = (x + x.T) / 2
    k = np.linalg.solve(r, b.T @ x)
    print(f"trace(X) = {np.trace(x):.15e}")
    print(f"||X||_F = {np.linalg.norm(x):.15e}")
    print(f"||K||_F = {np.linalg.norm(k):.15e}")
    print(f"min eig(X) / max eig(X) = {min(np.linalg.eigvalsh(x)) / max(np.linalg.eigvalsh(x)):.3e}")


if __name__ == "__main__":
    main()
