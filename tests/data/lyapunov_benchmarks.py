#!/usr/bin/env python3
"""The scalable examples 4.1-4.4 of the Lyapunov benchmark collections CTLEX and DTLEX
(Kressner, Mehrmann & Penzl, "CTLEX/DTLEX - a collection of benchmark examples for
continuous-/discrete-time Lyapunov equations", SLICOT Working Notes 1999-6 and 1999-7; the
generators ship with the SLICOT reference as BB03AD/BB04AD), at their default parameters and
at harder ones; 4.1-4.2 with E = I:

    CTLEX  A'X + XA = Y,      DTLEX  A'XA - X = Y,      Y = -B'B,

    A = H2 S H1 A0 H1 S^-1 H2,  B = b0' H1 S^-1 H2,  H1 = I - (2/n) e e',
    H2 = I - (2/n) f f' (e = ones, f = (-1, 1, -1, ...)), S = diag(s^(i-1)),
    4.1: A0 = diag(-r^(i-1))            (CTLEX, b0 = (1..n)),
         A0 = diag((r^(i-1)-1)/(r^(i-1)+1))  (DTLEX, b0 = e1),
    4.2: A0 = lambda I + (ones on the superdiagonal), b0 = e1 (a Jordan block: the operator's
         condition grows quickly with n).

Examples 4.3 and 4.4 have E != I (generalized equations A'XE + E'XA = Y, A'XA - E'XE = Y):
4.3 with the exact X = ones(n) (A upper triangular, ones above a diagonal (i-1) + 2^-t resp.
i + 2^-t, E unit lower triangular with 2^-t below the diagonal; Y formed from X), 4.4 with
n = 3q (A of 3x3 blocks in -t^i resp. 1 - t^-i, rows accumulated, E = hankel(min(i, j)),
Y = -(i*j)). They are solved by lyap_descriptor / dlyap_descriptor and compared with slycot's
sg03ad and python-control 0.10 (scipy has no generalized Lyapunov solver).

The data are formed in mpmath at 60 digits and rounded to double; X is the exact solution of
the rounded data (to ~30 digits: mixed-precision iterative refinement, scipy's solver for the
corrections, the residual in mpmath), so a forward error measures the solver alone. The
incumbents' forward errors on the same data are recorded (scipy 1.17 solve_continuous_lyapunov /
solve_discrete_lyapunov, slycot 0.7 sb03md), and tests/schur_lyapunov.rs
(`ctlex_and_dtlex_examples_are_solved_as_accurately_as_lapack`) asserts that lqcontrol's error
is no worse than theirs (within a factor). In this crate's convention (`lyap`: A X + X A' + Q = 0,
`dlyap`: A X A' - X + Q = 0) the equations are lyap(A', B'B) and dlyap(A', B'B).
Run by hand (numpy, scipy, slycot, python-control, mpmath):

    python3 tests/data/lyapunov_benchmarks.py
"""
import os
import warnings

import mpmath as mp
import numpy as np
import scipy.linalg as sl
import control
import slycot

mp.mp.dps = 60
warnings.filterwarnings("ignore", category=DeprecationWarning)  # slycot's sb03md signature


def householder(v):
    n = len(v)
    return mp.eye(n) - mp.mpf(2) / n * (mp.matrix(v) * mp.matrix(v).T)


def generate(kind, example, n, p1, p2):
    """(A, B) in mpmath."""
    e = [1] * n
    f = [1 - 2 * ((j + 1) % 2) for j in range(n)]
    h1, h2 = householder(e), householder(f)
    s = mp.diag([mp.mpf(p2) ** i for i in range(n)])
    s_inv = mp.diag([mp.mpf(p2) ** (-i) for i in range(n)])
    a0 = mp.zeros(n, n)
    b0 = mp.zeros(1, n)
    if example == 1:
        for i in range(n):
            t = mp.mpf(p1) ** i
            a0[i, i] = -t if kind == "ct" else (t - 1) / (t + 1)
            b0[0, i] = i + 1 if kind == "ct" else (1 if i == 0 else 0)
    else:
        for i in range(n):
            a0[i, i] = mp.mpf(p1)
            if i + 1 < n:
                a0[i, i + 1] = 1
        b0[0, 0] = 1
    a = h2 * s * h1 * a0 * h1 * s_inv * h2
    b = b0 * h1 * s_inv * h2
    return a, b


def generate_descriptor(kind, example, p1, p2):
    """(A, E, Y) of examples 4.3 (p1 = n, p2 = t) and 4.4 (p1 = q, p2 = t), in mpmath."""
    if example == 3:
        n, temp = p1, mp.mpf(2) ** (-p2)
        a, e = mp.zeros(n, n), mp.zeros(n, n)
        for i in range(n):
            e[i, i] = 1
            a[i, i] = (i if kind == "ct" else i + 1) + temp
            for j in range(n):
                if j > i:
                    a[i, j] = 1
                if j < i:
                    e[i, j] = temp
        x = mp.ones(n, n)
        y = a.T * x * e + e.T * x * a if kind == "ct" else a.T * x * a - e.T * x * e
        return a, e, y
    q, t = p1, mp.mpf(p2)
    n = 3 * q
    a = mp.zeros(n, n)
    for i in range(1, q + 1):
        if kind == "ct":
            low, high = -(t ** i), 2 * -(t ** i)
            last = -(t ** i)
        else:
            ttemp = 1 - 1 / t ** i
            low, high, last = ttemp, 2 * (-ttemp / mp.sqrt(2)), -ttemp / mp.sqrt(2)
        r3, r2, r1 = n - 3 * i + 2, n - 3 * i + 1, n - 3 * i  # 0-based rows N-3i+3, +2, +1
        for j in range(1, i):
            for k in range(3):
                a[r3, 3 * j - k - 1] = low
                a[r2, 3 * j - k - 1] = high
        a[r3, 3 * i - 3] = low
        a[r2, 3 * i - 3] = high
        a[r2, 3 * i - 2] = high
        a[r2, 3 * i - 1] = last
        a[r1, 3 * i - 1] = last
    for j in range(1, n):
        for c in range(n):
            a[j, c] += a[j - 1, c]
    e, y = mp.zeros(n, n), mp.zeros(n, n)
    for j in range(n):
        for i in range(n):
            e[i, n - 1 - j] = min(i + 1, j + 1)
            y[i, j] = -(i + 1) * (j + 1)
    return a, e, y


def to_np(m):
    return np.array([[float(m[i, j]) for j in range(m.cols)] for i in range(m.rows)])


def exact_solution(kind, a, e, q):
    """X of a X e' + e X a' + q = 0 (ct) or a X a' - e X e' + q = 0 (dt) for the rounded data
    (e = I for examples 4.1-4.2): scipy's solution of the standard equation in e^-1 a refined
    by corrections d solving it with the residual (formed in mpmath) as right-hand side, until
    ||d|| <= 1e-32 ||X||."""
    ei = np.linalg.inv(e)
    ae = ei @ a
    if kind == "ct":
        correction = lambda rhs: sl.solve_continuous_lyapunov(ae, -(ei @ rhs @ ei.T))
    else:
        correction = lambda rhs: sl.solve_discrete_lyapunov(ae, ei @ rhs @ ei.T)
    am, em, qm = (mp.matrix(m.tolist()) for m in (a, e, q))
    residual = (lambda x: am * x * em.T + em * x * am.T + qm) if kind == "ct" else (
        lambda x: am * x * am.T - em * x * em.T + qm)
    xm = mp.matrix(correction(q).tolist())
    for step in range(60):
        d = correction(to_np(residual(xm)))
        xm = xm + mp.matrix(d.tolist())
        if np.linalg.norm(d) <= 1e-32 * mp.norm(xm):
            break
    else:
        raise RuntimeError("refinement did not converge")
    return to_np((xm + xm.T) / 2), step + 1


def slycot_descriptor(kind, a, e, q, collection_orientation):
    """sg03ad on the same equation, with the QZ form of the collection's pencil (A, E) =
    (a', e') (trans = 'N': A'XE + E'XA = Y) or of this crate's (a, e) (trans = 'T':
    aXe' + eXa' = Y, what python-control's lyap(a, q, E=e) calls); Y = -q."""
    n = a.shape[0]
    if collection_orientation:
        a_in, e_in, trans = a.T.copy(), e.T.copy(), "N"
    else:
        a_in, e_in, trans = a.copy(), e.copy(), "T"
    out = slycot.sg03ad("C" if kind == "ct" else "D", "X", "N", trans, "U", n, a_in, e_in,
                        np.zeros((n, n)), np.zeros((n, n)), -q.copy(), max(2 * n * n, 8 * n + 16))
    x, scale = out[4], out[5]
    return x / scale


def incumbents(kind, a, q):
    if kind == "ct":
        xs = sl.solve_continuous_lyapunov(a, -q)
        # sb03md: A_data' X + X A_data = C (ct), A_data' X A_data - X = C (dt), C = -q.
        xy = slycot.sb03md(a.shape[0], -q.copy(), a.T.copy(), np.eye(a.shape[0]), "C", "X")[0]
    else:
        xs = sl.solve_discrete_lyapunov(a, q)
        xy = slycot.sb03md(a.shape[0], -q.copy(), a.T.copy(), np.eye(a.shape[0]), "D", "X")[0]
    return xs, xy


CASES = [
    # (kind, example, n, first parameter, s): defaults first (n = 10, r = s = 1.5;
    # lambda = -0.5, s = 1.5), then harder ones.
    ("ct", 1, 10, 1.5, 1.5),
    ("ct", 1, 20, 1.5, 1.5),
    ("ct", 1, 10, 1.1, 3.0),
    ("ct", 1, 30, 1.2, 1.2),
    ("ct", 2, 10, -0.5, 1.5),
    ("ct", 2, 6, -1.0, 2.0),
    ("ct", 2, 14, -0.5, 1.5),
    ("dt", 1, 10, 1.5, 1.5),
    ("dt", 1, 20, 2.0, 1.2),
    ("dt", 1, 10, 1.1, 3.0),
    ("dt", 2, 10, -0.5, 1.5),
    ("dt", 2, 10, 0.9, 1.5),
    ("dt", 2, 14, -0.5, 1.5),
]

DESCRIPTOR_CASES = [
    # (kind, example, n or q, t): defaults (4.3: n = 10, t = 10; 4.4: q = 10, t = 1.5) first.
    ("ct", 3, 10, 10),
    ("ct", 3, 20, 30),
    ("ct", 4, 10, 1.5),
    ("ct", 4, 3, 1.5),
    ("dt", 3, 10, 10),
    ("dt", 3, 20, 30),
    ("dt", 4, 10, 1.5),
    ("dt", 4, 3, 3.0),
]

out = []
for k, (kind, example, n, p1, p2) in enumerate(CASES):
    am, bm = generate(kind, example, n, p1, p2)
    a_data, b_data = to_np(am), to_np(bm)
    # lqcontrol's form: the transpose of the collection's A, and Q = B'B of the rounded B.
    a = a_data.T.copy()
    q = to_np(mp.matrix(b_data.T.tolist()) * mp.matrix(b_data.tolist()))
    x, steps = exact_solution(kind, a, np.eye(a.shape[0]), q)
    xs, xy = incumbents(kind, a, q)
    err = lambda y: np.linalg.norm(y - x) / np.linalg.norm(x)
    es, ey = err(xs), err(xy)
    name = f"{'CTLEX' if kind == 'ct' else 'DTLEX'} {4}.{example} n={n} p=({p1}, {p2})"
    print(f"case {k}: {name}: |X| = {np.linalg.norm(x):.2e} ({steps} refinement steps), "
          f"scipy {es:.1e}, slycot {ey:.1e}")
    out.append(f"# case {k}: {name}")
    for lab, m in (("a", a), ("q", q), ("x", x),
                   ("kind", np.array([[0.0 if kind == "ct" else 1.0]])),
                   ("incumbent_errors", np.array([[es, ey]]))):
        out.append(f"c{k}.{lab} {m.shape[0]} {m.shape[1]}")
        out += [" ".join(repr(float(v)) for v in row) for row in m]
for k, (kind, example, p1, p2) in enumerate(DESCRIPTOR_CASES):
    am, em, ym = generate_descriptor(kind, example, p1, p2)
    # This crate's form: a = A', e = E', q = -Y (Y of the rounded data: A, E, Y rounded).
    a, e, q = to_np(am).T.copy(), to_np(em).T.copy(), -to_np(ym)
    x, steps = exact_solution(kind, a, e, q)
    err = lambda y: np.linalg.norm(y - x) / np.linalg.norm(x)
    pc = control.lyap(a, q, E=e) if kind == "ct" else control.dlyap(a, q, E=e)
    errors = [err(slycot_descriptor(kind, a, e, q, True)),
              err(slycot_descriptor(kind, a, e, q, False)), err(pc)]
    name = f"{'CTLEX' if kind == 'ct' else 'DTLEX'} 4.{example} p=({p1}, {p2}) n={a.shape[0]}"
    print(f"descriptor case {k}: {name}: |X| = {np.linalg.norm(x):.2e} ({steps} refinement "
          f"steps), sg03ad on (A, E) {errors[0]:.1e}, on (a, e) {errors[1]:.1e}, "
          f"python-control {errors[2]:.1e}")
    out.append(f"# descriptor case {k}: {name}")
    for lab, m in (("a", a), ("e", e), ("q", q), ("x", x),
                   ("kind", np.array([[0.0 if kind == "ct" else 1.0]])),
                   ("incumbent_errors", np.array([errors]))):
        out.append(f"d{k}.{lab} {m.shape[0]} {m.shape[1]}")
        out += [" ".join(repr(float(v)) for v in row) for row in m]
open(os.path.join(os.path.dirname(__file__), "lyapunov_benchmarks.txt"), "w").write(
    "# CTLEX/DTLEX examples 4.1-4.4 (tests/data/lyapunov_benchmarks.py); x exact for the\n"
    "# rounded data (mpmath refinement), incumbent_errors = (scipy, slycot) forward errors,\n"
    "# for 4.3-4.4 (E != I) incumbent_errors = (sg03ad on (A, E), sg03ad on (a, e),\n"
    "# python-control lyap/dlyap with E).\n"
    + "\n".join(out) + "\n"
)
