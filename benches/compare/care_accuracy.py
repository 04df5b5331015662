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
mp.mp.dps = 50


def read_blocks(path):
    out, lines = {}, [l for l in open(path).read().splitlines() if l.strip() and not l.startswith("#")]
    i = 0
    while i < len(lines):
        name, r, c = lines[i].split()
        r, c = int(r), int(c)
        out[name] = np.array([[float(v) for v in lines[i + 1 + k].split()] for k in range(r)])
        i += 1 + r
    return out


def exact_x(a, b, q, r):
    n = a.shape[0]
    a, b, q, r = (mp.matrix(m.tolist()) for m in (a, b, q, r))
    g = b * mp.inverse(r) * b.T
    h = mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            h[i, j], h[i, j + n] = a[i, j], -g[i, j]
            h[i + n, j], h[i + n, j + n] = -q[i, j], -a[j, i]
    values, vectors = mp.eig(h)
    stable = [k for k in range(2 * n) if mp.re(values[k]) < 0]
    assert len(stable) == n
    u1 = mp.matrix([[vectors[i, k] for k in stable] for i in range(n)])
    u2 = mp.matrix([[vectors[i + n, k] for k in stable] for i in range(n)])
    x = u2 * mp.inverse(u1)
    return np.array([[float(mp.re(x[i, j])) for j in range(n)] for i in range(n)])


def main():
    systems = read_blocks(os.path.join(ROOT, "target", "compare", "systems.txt"))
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
