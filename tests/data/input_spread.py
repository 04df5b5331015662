#!/usr/bin/env python3
"""Random CAREs whose inputs are in very different units: R = I, B = B0 diag(s^(-j/(m-1)))
(B0, A ~ N(0, 1), Q = C C^T + I; n = 6, m = 3), so that the singular values of B spread over
about s. Reference X from mpmath at 60 digits (the Hamiltonian's stable eigenvectors, on the
double-precision data as written), and scipy's forward error for comparison. Writes
tests/data/input_spread.txt, read by tests/riccati_lqr.rs
(`inputs_in_very_different_units_are_solved_to_the_extended_pencils_accuracy`) and used to
choose care's routing threshold (docs/algorithms.md). Run by hand:

    python3 tests/data/input_spread.py
"""
import os

import mpmath as mp
import numpy as np
import scipy.linalg as sl

from mp_riccati import care_x

mp.mp.dps = 60
N, M = 6, 3
SPREADS = [1.0, 3.0, 10.0, 30.0, 1e2, 1e3, 1e4, 1e5]
PER_SPREAD = 12


def block(out, name, m):
    out.append(f"{name} {m.shape[0]} {m.shape[1]}")
    for row in m:
        out.append(" ".join(repr(float(v)) for v in row))


def main():
    rng = np.random.default_rng(2026_12_13)
    out = [
        "# Random CAREs with inputs in different units (tests/data/input_spread.py): R = I,",
        "# B = B0 diag(s^(-j/(m-1))), n = 6, m = 3; x_exact from mpmath at 60 digits.",
    ]
    for s in SPREADS:
        errors = []
        for k in range(PER_SPREAD):
            a = rng.standard_normal((N, N))
            c = rng.standard_normal((N, N))
            q = c @ c.T + np.eye(N)
            b = rng.standard_normal((N, M)) * np.array([s ** (-j / (M - 1)) for j in range(M)])
            x = care_x(a, b, q, np.eye(M))
            xs = sl.solve_continuous_are(a, b, q, np.eye(M))
            errors.append(np.linalg.norm(xs - x) / np.linalg.norm(x))
            name = f"s{s:.0e}_{k}"
            for label, m in (("a", a), ("b", b), ("q", q), ("x_exact", x)):
                block(out, f"{name}.{label}", m)
        print(f"spread {s:.0e}: scipy forward error median {np.median(errors):.1e}, max {max(errors):.1e}")
    path = os.path.join(os.path.dirname(__file__), "input_spread.txt")
    open(path, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
