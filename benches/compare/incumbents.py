#!/usr/bin/env python3
"""Times the incumbents (scipy, slycot, python-control) on problems of the sizes and kinds that
lqcontrol's criterion benches use, on this machine. Run by hand (not by CI):

    python3 benches/compare/incumbents.py

The 6-state truck seat is built from the paper's formulas (same matrices as the Rust benches);
the random problems have the same sizes and construction (stable shift, Q = GGᵀ + I, m = n/3) but
numpy's generator, so the matrices differ from the Rust ones (timings depend on sizes, not entries).
Prints a table of median times (µs) and the residual each achieved.
"""
import os
import time
import numpy as np
import scipy
import scipy.linalg as sl

try:
    import slycot
except ImportError:
    slycot = None
import control


def median_time(f, min_time=0.5):
    f()
    reps, t0 = 0, time.perf_counter()
    samples = []
    while time.perf_counter() - t0 < min_time or reps < 5:
        t = time.perf_counter(); f(); samples.append(time.perf_counter() - t); reps += 1
    return 1e6 * float(np.median(samples))


def truck_seat():
    k1, c1, k2, c2, m1, m2 = 1.960e4, 2.156e3, 6.907e4, 7.247e2, 15.0, 60.0
    a_, b_ = -0.054137, 1.5394e-5
    wf, zf = 13.82, 0.150
    md = 1.0 / b_
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = 1.0
    A[2, :4] = [-(k1 + k2) / m1, k2 / m1, -(c1 + c2 + md) / m1, c2 / m1]
    A[3, :4] = [k2 / m2, -k2 / m2, c2 / m2, -c2 / m2]
    A[2, 4], A[2, 5] = k1 / m1, (c1 + md) / m1
    A[4, 5] = 1.0
    A[5, 4], A[5, 5] = -wf ** 2, -2 * zf * wf
    B = np.zeros((6, 1)); B[2, 0] = (a_ / b_) / m1
    rows = np.array([[1, 0, 0, 0, -1, 0], [-1, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]], float)
    q = [1e5, 0, 1e6, 1e3, 1e2, 1e2]
    Q = sum(qi * np.outer(r, r) for qi, r in zip(q, rows))
    R = np.array([[10 ** 1.5]])
    return A, B, Q, R


def care_residual(A, B, Q, R, X):
    G = B @ np.linalg.solve(R, B.T); atx = A.T @ X; xgx = X @ G @ X
    return np.linalg.norm(atx + atx.T - xgx + Q) / (2 * np.linalg.norm(atx) + np.linalg.norm(xgx) + np.linalg.norm(Q))


def main():
    rng = np.random.default_rng(1)
    print(f"# numpy {np.__version__}, scipy {scipy.__version__}, python-control {control.__version__}, slycot {getattr(slycot, '__version__', 'absent')}")
    try:
        from threadpoolctl import threadpool_info
        print("# BLAS:", [(i.get('internal_api'), i.get('version'), i.get('architecture')) for i in threadpool_info()])
    except ImportError:
        print("# BLAS: threadpoolctl not installed")
    print("# OPENBLAS_CORETYPE =", os.environ.get("OPENBLAS_CORETYPE"))
    A, B, Q, R = truck_seat()
    X = sl.solve_continuous_are(A, B, Q, R)
    print(f"truck_seat scipy.care {median_time(lambda: sl.solve_continuous_are(A, B, Q, R)):.1f} us residual {care_residual(A, B, Q, R, X):.1e}")
    print(f"truck_seat control.lqr {median_time(lambda: control.lqr(A, B, Q, R)):.1f} us")
    if slycot is not None:
        n, m = 6, 1
        def sb02od():
            return slycot.sb02od(n, m, A, B, Q, R, 'C')
        print(f"truck_seat slycot.sb02od {median_time(sb02od):.1f} us")
    for n in (6, 20, 50, 200):
        m = max(n // 3, 1)
        a = rng.standard_normal((n, n)) / np.sqrt(n); b = rng.standard_normal((n, m))
        g = rng.standard_normal((n, n)); q = g @ g.T + np.eye(n); r = np.eye(m)
        t_care = median_time(lambda: sl.solve_continuous_are(a, b, q, r))
        t_dare = median_time(lambda: sl.solve_discrete_are(a, b, q, r))
        line = f"n={n} scipy.care {t_care:.1f} us scipy.dare {t_dare:.1f} us"
        if slycot is not None:
            line += f" slycot.sb02od(C) {median_time(lambda: slycot.sb02od(n, m, a, b, q, r, 'C')):.1f} us"
            line += f" slycot.sb02od(D) {median_time(lambda: slycot.sb02od(n, m, a, b, q, r, 'D')):.1f} us"
        print(line)
    for n in (6, 50, 200):
        m0 = rng.standard_normal((n, n))
        a = m0 - (np.linalg.eigvals(m0).real.max() + 0.5) * np.eye(n)
        g = rng.standard_normal((n, n)); q = g @ g.T
        rho = np.abs(np.linalg.eigvals(a)).max(); ad = a / (1.1 * rho)
        line = f"n={n} scipy.lyap {median_time(lambda: sl.solve_continuous_lyapunov(a, -q)):.1f} us"
        line += f" scipy.dlyap {median_time(lambda: sl.solve_discrete_lyapunov(ad, q)):.1f} us"
        if slycot is not None:
            line += f" slycot.sb03md(C) {median_time(lambda: slycot.sb03md(n, -q, a, np.zeros((n, n)), 'C')):.1f} us"
        s = 2.0 / np.linalg.norm(m0, 2) * np.sqrt(n)
        e = m0 * s
        line += f" scipy.expm {median_time(lambda: sl.expm(e)):.1f} us"
        print(line)


if __name__ == "__main__":
    main()
