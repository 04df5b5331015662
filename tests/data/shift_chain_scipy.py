"""scipy's solve_discrete_are on the shift chains of tests/darex.rs (DAREX 2.3 for n = 2).

x1+ = eps*x2, ..., xn+ = u, Q = I, R = 1: X = diag(1, 1 + eps^2, 1 + eps^2 + eps^4, ...) in
closed form. The tests compare lqcontrol against that closed form; this script prints the
incumbent's forward errors quoted in their comments. Run by hand: python3 shift_chain_scipy.py
(numpy, scipy; the figures in the tests are from scipy 1.17.1).
"""
import numpy as np
import scipy
import scipy.linalg as sl

print("scipy", scipy.__version__)
for n, exponents in [(2, range(6, 18)), (3, range(1, 9)), (4, range(1, 9))]:
    for k in exponents:
        for f in (1.0, 3.7):
            eps = f * 10.0**k
            a = np.diag([eps] * (n - 1), 1)
            b = np.zeros((n, 1))
            b[-1] = 1.0
            x = [1.0]
            for _ in range(1, n):
                x.append(1.0 + eps * eps * x[-1])
            exact = np.diag(x)
            try:
                xs = sl.solve_discrete_are(a, b, np.eye(n), np.eye(1))
                out = "%.1e" % (np.linalg.norm(xs - exact) / np.linalg.norm(exact))
            except Exception as exc:  # scipy raises on some of these
                out = "refused: %s" % exc
            print("n = %d, eps = %.1e: %s" % (n, eps, out))
