#!/usr/bin/env python3
"""Exact solutions for the CAREs in tests/data/large_x_care.txt (random data with ‖X‖ ~ 1e8–1e9).

Reads the input blocks seedN.{a,b,q,r} of that file, computes each stabilising X with mpmath at
60 digits (Hamiltonian's stable eigenvectors, on the double-precision data) and rewrites the file
with the blocks seedN.x_exact added. Prints scipy 1.17's forward error for comparison with the
bound in tests/riccati_lqr.rs (`large_solutions_keep_the_accuracy_of_the_schur_method`).

Run by hand:  python3 tests/data/large_x_care.py
"""
import os

import mpmath as mp
import numpy as np
import scipy.linalg as sl

PATH = os.path.join(os.path.dirname(__file__), "large_x_care.txt")


def read_blocks(text):
    blocks, lines = {}, [l for l in text.splitlines() if l.strip() and not l.startswith("#")]
    i = 0
    while i < len(lines):
        name, r, c = lines[i].split()
        r, c = int(r), int(c)
        blocks[name] = np.array([[float(v) for v in lines[i + 1 + k].split()] for k in range(r)])
        i += 1 + r
    return blocks


def exact_x(a, b, q, r):
    n = a.shape[0]
    am, qm = mp.matrix(a.tolist()), mp.matrix(q.tolist())
    gm = mp.matrix(b.tolist()) * mp.inverse(mp.matrix(r.tolist())) * mp.matrix(b.tolist()).T
    h = mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            h[i, j], h[i, j + n] = am[i, j], -gm[i, j]
            h[i + n, j], h[i + n, j + n] = -qm[i, j], -am[j, i]
    values, vectors = mp.eig(h)
    stable = [k for k in range(2 * n) if mp.re(values[k]) < 0]
    assert len(stable) == n
    u1 = mp.matrix([[vectors[i, k] for k in stable] for i in range(n)])
    u2 = mp.matrix([[vectors[i + n, k] for k in stable] for i in range(n)])
    x = u2 * mp.inverse(u1)
    return np.array([[float(mp.re(x[i, j])) for j in range(n)] for i in range(n)])


mp.mp.dps = 60
text = open(PATH).read()
blocks = read_blocks(text)
header = [l for l in text.splitlines() if l.startswith("#")]
out = header[:]
for seed in sorted({k.split(".")[0] for k in blocks}):
    a, b, q, r = (blocks[f"{seed}.{k}"] for k in "abqr")
    x = exact_x(a, b, q, r)
    err = np.linalg.norm(sl.solve_continuous_are(a, b, q, r) - x) / np.linalg.norm(x)
    print(f"{seed}: ||X|| = {np.linalg.norm(x):.2e}, scipy forward error {err:.1e}")
    for name, m in [("a", a), ("b", b), ("q", q), ("r", r), ("x_exact", x)]:
        out.append(f"{seed}.{name} {m.shape[0]} {m.shape[1]}")
        out.extend(" ".join(repr(float(v)) for v in row) for row in m)
open(PATH, "w").write("\n".join(out) + "\n")
