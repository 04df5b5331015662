#!/usr/bin/env python3
"""Random single-input DAREs with a large solution (A ~ 1.5 N(0,1), b ~ 0.05 N(0,1),
Q = CC^T, R = 1; n = 3..7, kept when scipy's ||X|| >= 1e7): X from mpmath at 60 digits (the
stable eigenvectors of L^-1 M for the symplectic pencil, on the double-precision data), and
scipy 1.17's forward error for comparison. Writes tests/data/large_x_dare.txt, read by
tests/riccati_lqr.rs (`large_dare_solutions_are_accurate`). Run by hand (numpy, scipy, mpmath):

    python3 tests/data/large_x_dare.py
"""
import os

import mpmath as mp
import numpy as np
import scipy.linalg as sl

from mp_riccati import dare_x as exact_dare

mp.mp.dps = 60
rng = np.random.default_rng(7)
out = []
count = 0
for trial in range(400):
    n = int(rng.integers(3, 8))
    a = rng.standard_normal((n, n)) * 1.5
    b = rng.standard_normal((n, 1)) * 0.05
    c = rng.standard_normal((n, n)); q = c @ c.T
    r = np.eye(1)
    try:
        xs = sl.solve_discrete_are(a, b, q, r)
    except Exception:
        continue
    nx = np.linalg.norm(xs)
    if nx < 1e7:
        continue
    try:
        x = exact_dare(a, b, q, r)
    except AssertionError:
        continue
    err = np.linalg.norm(xs - x) / np.linalg.norm(x)
    print(f"case {count}: n={n} |X|={np.linalg.norm(x):.1e} scipy err {err:.1e}")
    for lab, m in (("a", a), ("b", b), ("q", q), ("r", r), ("x", x)):
        out.append(f"c{count}.{lab} {m.shape[0]} {m.shape[1]}")
        out += [" ".join(repr(float(v)) for v in row) for row in m]
    count += 1
    if count >= 10:
        break
open(os.path.join(os.path.dirname(__file__), "large_x_dare.txt"), "w").write(
    "# Random DAREs with large X (tests/data/large_x_dare.py); x from mpmath at 60 digits.\n"
    + "\n".join(out) + "\n"
)
