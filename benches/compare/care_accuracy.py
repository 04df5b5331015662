"""Forward accuracy of the CARE solutions on the comparison systems (run by hand after
`cargo bench --bench compare -- generate`; needs numpy, scipy, mpmath, slycot).

The comparison tables report each solver's relative residual with G = BR^-1B' formed, whose
evaluation has a rounding floor of ~1e-13 at n = 20 and ~1e-12 at n = 50 on these systems, so
they cannot rank solutions below it. This script computes X with mpmath (50 digits, the
Hamiltonian's stable eigenvectors on the double-precision data) and prints scipy's and
slycot's forward errors; it writes the exact X to target/compare/care_exact_<n>.txt, which
`cargo bench --bench compare -- accuracy` reads to print lqcontrol's.

    python3 benches/compare/care_accuracy.py [sizes...]   # default: 6 20
"""
import os
import sys

import mpmath as mp
import numpy as np
import scipy.linalg as sl

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tests", "data"))
from mp_riccati import care_x as exact_x, read_blocks  # noqa: E402

mp.mp.dps = 50


def main():
    systems = read_blocks(open(os.path.join(ROOT, "target", "compare", "systems.txt")).read())
    for n in [int(s) for s in sys.argv[1:]] or [6, 20]:
        a, b, q, r = (systems[f"{n}/{k}"] for k in "abqr")
        x = exact_x(a, b, q, r)
        err = lambda y: np.linalg.norm(y - x) / np.linalg.norm(x)
        line = f"n = {n}: scipy {err(sl.solve_continuous_are(a, b, q, r)):.1e}"
        try:
            import slycot

            y = slycot.sb02od(n, b.shape[1], a, b, q, r, "C")[0]
            line += f", slycot sb02od {err(y):.1e}"
        except ImportError:
            pass
        print(line)
        with open(os.path.join(ROOT, "target", "compare", f"care_exact_{n}.txt"), "w") as f:
            f.write(f"x {n} {n}\n")
            for row in x:
                f.write(" ".join(repr(float(v)) for v in row) + "\n")


if __name__ == "__main__":
    main()
