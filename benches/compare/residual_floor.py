#!/usr/bin/env python3
"""Why every solver's CARE residual on the comparison systems is 1e-13 … 1e-10 at n >= 20:
prints ‖X‖²‖G‖ / ‖XGX‖ (how much the product XGX cancels) for scipy's solution, and the
residual after three Newton (Kleinman) steps in numpy, which does not go lower.
Reads target/compare/systems.txt (run `cargo bench --bench compare -- generate` first)."""
import os
import sys

import numpy as np
import scipy.linalg as sl

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from incumbents import DIR, care_residual, read_blocks  # noqa: E402

systems = read_blocks(os.path.join(DIR, "systems.txt"))
for n in ["6", "20", "50", "100"]:
    a, b, q, r = (systems[f"{n}/{k}"] for k in "abqr")
    g = b @ np.linalg.solve(r, b.T)
    x = sl.solve_continuous_are(a, b, q, r)
    ratio = np.linalg.norm(x) ** 2 * np.linalg.norm(g) / np.linalg.norm(x @ g @ x)
    line = f"n={n}: |X|^2|G|/|XGX| = {ratio:.2e}, scipy residual {care_residual(a, b, q, r, x):.2e}"
    for _ in range(3):
        res = a.T @ x + x @ a - x @ g @ x + q
        x = x + sl.solve_continuous_lyapunov((a - g @ x).T, -res)
        x = (x + x.T) / 2
    print(line + f", after 3 Newton steps {care_residual(a, b, q, r, x):.2e}")
