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

from mp_riccati import care_x as exact_x, read_blocks

PATH = os.path.join(os.path.dirname(__file__), "large_x_care.txt")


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
