#!/usr/bin/env python3
"""Classic test matrices for the matrix exponential with mpmath references (60 digits, on the
double-precision data as written), and scipy 1.17's relative error on each for comparison.
Writes tests/data/expm_classics.txt, read by tests/expm.rs
(`classic_test_matrices_match_mpmath`). Run by hand (numpy, scipy, mpmath):

    python3 tests/data/expm_classics.py

Sources: Moler & Van Loan, "Nineteen dubious ways..." (SIAM Rev. 1978/2003), the 2x2 example;
Ward, "Numerical computation of the matrix exponential with accuracy estimate" (SIAM J. Numer.
Anal. 14, 1977), examples 1-3; Higham, "The scaling and squaring method for the matrix
exponential revisited" (2005) and Al-Mohy & Higham (2009) for the nonnormal and stiff cases.
"""
import os

import mpmath as mp
import numpy as np
import scipy
import scipy.linalg as sl

mp.mp.dps = 60
CASES = {
    "moler_vanloan": [[-49.0, 24.0], [-64.0, 31.0]],
    "ward1": [[4.0, 2.0, 0.0], [1.0, 4.0, 1.0], [1.0, 1.0, 4.0]],
    "ward2": [[29.87942128909879, 0.7815750847907159, -2.289519314033932],
              [0.7815750847907159, 25.72656945571064, 8.680737820540137],
              [-2.289519314033932, 8.680737820540137, 34.39400925519054]],
    "ward3": [[-131.0, 19.0, 18.0], [-390.0, 56.0, 54.0], [-387.0, 57.0, 52.0]],
    "nonnormal_1e10": [[1.0, 1e10], [0.0, 1.0]],
    "stiff": [[-1e4, 1e4], [0.0, -1.0]],
    "jordan4": [[-5.0, 1.0, 0.0, 0.0], [0.0, -5.0, 1.0, 0.0], [0.0, 0.0, -5.0, 1.0], [0.0, 0.0, 0.0, -5.0]],
    "rotation_1e3": [[0.0, 1e3], [-1e3, 0.0]],
    "mixed_units": [[0.0, 2.0 ** 30], [-(2.0 ** -30), -1.0]],
    "hilbert8_times_minus20": [[-20.0 / (i + j + 1) for j in range(8)] for i in range(8)],
}


def main():
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, mpmath {mp.__version__}")
    out = ["# Classic expm test matrices (tests/data/expm_classics.py); e = exp(a) by mpmath, 60 digits."]
    for name, rows in CASES.items():
        a = np.array(rows)
        e = mp.expm(mp.matrix(rows))
        exact = np.array([[float(e[i, j]) for j in range(a.shape[0])] for i in range(a.shape[0])])
        err = np.linalg.norm(sl.expm(a) - exact) / np.linalg.norm(exact)
        print(f"{name}: scipy relative error {err:.1e}")
        for label, m in (("a", a), ("e", exact)):
            out.append(f"{name}.{label} {m.shape[0]} {m.shape[1]}")
            out.extend(" ".join(repr(float(v)) for v in row) for row in m)
    path = os.path.join(os.path.dirname(__file__), "expm_classics.txt")
    open(path, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
