#!/usr/bin/env python3
"""CAREX 2.2 (Arnold & Laub 1984, Ex. 2, eps = 1e-8, R with condition 4e8): the relative residual
||A'X + XA - X B R^-1 B' X + Q||_F / (2||A'X||_F + ||XGX||_F + ||Q||_F) of a solution X,
evaluated in exact rational arithmetic on the double-precision data and X (so it measures X, not
the evaluation). Prints scipy's, slycot's (sb02od, sb02md) and python-control's; pass another solver's X as four numbers x11 x12 x21 x22
(e.g. lqcontrol's, printed with {:.17e}) to evaluate it too. Also prints each solver's forward
error against X computed with mpmath at 80 digits (the Hamiltonian's stable eigenvectors, from
the same double-precision data). Quoted in tests/carex.rs."""
import math
import sys
from fractions import Fraction as F

import numpy as np
import scipy.linalg as sl


def mat(rows):
    return [[F(x) for x in r] for r in rows]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def add(a, b, s=1):
    return [[a[i][j] + s * b[i][j] for j in range(len(a[0]))] for i in range(len(a))]


def tr(a):
    return [list(r) for r in zip(*a)]


def fro(a):
    return math.sqrt(float(sum(x * x for r in a for x in r)))


EPS = 1e-8
A = [[-0.1, 0.0], [0.0, -0.02]]
B = [[0.1, 0.0], [0.001, 0.01]]
C = [[10.0, 100.0]]
R = [[1.0 + EPS, 1.0], [1.0, 1.0]]

a, b, c, r = mat(A), mat(B), mat(C), mat(R)
q = mul(tr(c), c)
det = r[0][0] * r[1][1] - r[0][1] * r[1][0]
r_inv = [[r[1][1] / det, -r[0][1] / det], [-r[1][0] / det, r[0][0] / det]]
g = mul(mul(b, r_inv), tr(b))


def exact_solution():
    import mpmath as mp

    mp.mp.dps = 80
    am, qm = mp.matrix(A), mp.matrix(C).T * mp.matrix(C)
    gm = mp.matrix(B) * mp.inverse(mp.matrix(R)) * mp.matrix(B).T
    h = mp.matrix(4, 4)
    for i in range(2):
        for j in range(2):
            h[i, j], h[i, j + 2] = am[i, j], -gm[i, j]
            h[i + 2, j], h[i + 2, j + 2] = -qm[i, j], -am[j, i]
    values, vectors = mp.eig(h)
    stable = [k for k in range(4) if mp.re(values[k]) < 0]
    u1 = mp.matrix([[vectors[i, k] for k in stable] for i in range(2)])
    u2 = mp.matrix([[vectors[i + 2, k] for k in stable] for i in range(2)])
    x = u2 * mp.inverse(u1)
    return np.array([[float(mp.re(x[i, j])) for j in range(2)] for i in range(2)])


X_EXACT = exact_solution()


def forward_error(x_float):
    x = np.array(x_float)
    return np.linalg.norm(x - X_EXACT) / np.linalg.norm(X_EXACT)


def relative_residual(x_float):
    x = mat(x_float)
    atx = mul(tr(a), x)
    xgx = mul(mul(x, g), x)
    res = add(add(add(atx, tr(atx)), xgx, -1), q)
    return fro(res) / (2 * fro(atx) + fro(xgx) + fro(q))


A_, B_, Q_, R_ = np.array(A), np.array(B), np.array(C).T @ np.array(C), np.array(R)
x_scipy = sl.solve_continuous_are(A_, B_, Q_, R_)
print(f"scipy {relative_residual(x_scipy.tolist()):.2e} forward {forward_error(x_scipy):.1e}")
try:
    import control
    import slycot

    # sb02od returns X first (then rcond, ...); sb02md solves the Hamiltonian with G = B R^-1 B'.
    x_od = slycot.sb02od(2, 2, A_, B_, Q_, R_, "C")[0]
    print(f"slycot sb02od {relative_residual(x_od.tolist()):.2e} forward {forward_error(x_od):.1e}")
    x_md = slycot.sb02md(2, A_, B_ @ np.linalg.solve(R_, B_.T), Q_, "C")[0]
    print(f"slycot sb02md {relative_residual(x_md.tolist()):.2e} forward {forward_error(x_md):.1e}")
    x_pc = np.array(control.care(A_, B_, Q_, R_)[0])
    print(f"python-control care {relative_residual(x_pc.tolist()):.2e} forward {forward_error(x_pc):.1e}")
except ImportError:
    pass
if len(sys.argv) == 5:
    v = [float(s) for s in sys.argv[1:]]
    print(f"given X {relative_residual([v[:2], v[2:]]):.2e} forward {forward_error([v[:2], v[2:]]):.1e}")
print("exact X (mpmath, 80 digits):", " ".join(f"{v:.17e}" for v in X_EXACT.flatten()))
