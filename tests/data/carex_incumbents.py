"""What scipy, python-control and slycot achieve on CAREX 2.9, 4.4 and 4.1 beyond its default
size (n = 30, 40), the evidence quoted in
tests/carex.rs and docs/algorithms.md. Run by hand (needs numpy, scipy, control, slycot):

    python3 tests/data/carex_incumbents.py

The matrices are assembled from tests/data/slicot/BB012091.dat and BB01404.dat exactly as
SLICOT's BB01AD does (and as tests/carex.rs does); residual = ||Res||_F over the sum of the
Frobenius norms of A'X, XA, XGX and Q.
"""
import os
import re

import numpy as np
import scipy
import scipy.linalg as sl

DATA = os.path.join(os.path.dirname(__file__), "slicot")


def numbers(name):
    out = []
    for t in open(os.path.join(DATA, name)).read().split():
        t = t.replace("D", "e").replace("d", "e")
        if "e" not in t:  # Fortran list-directed input also reads 0.12317-02
            t = re.sub(r"(?<=[0-9.])([+-])", r"e\1", t)
        out.append(float(t))
    return out


def carex_2_9():
    v = iter(numbers("BB012091.dat"))
    n, m, p = 55, 2, 10
    a = np.zeros((n, n))
    for s in list(range(0, 27, 2)) + list(range(29, 44, 2)):
        for i in range(2):
            for j in range(2):
                a[s + i, s + j] = next(v)
    for i in range(n):
        for j in range(45, n):
            a[i, j] = next(v)
    a[28, 28] = -5.301
    b = np.zeros((n, m))
    b[47, 0] = b[50, 1] = 0.8e6
    c = np.zeros((p, n))
    for i in range(6):
        for j in range(45):
            c[i, j] = next(v)
    for i, j in [(6, 46), (7, 45), (8, 49), (9, 48)]:
        c[i, j] = 1.0
    w = np.diag([0, 0.376e-13, 0.120e-12, 0, 0, 0.245e-11, 0, 0, 0, 0])
    return a, b, c.T @ w @ c, np.diag([364.7, 14.59])


def carex_4_4():
    raw = numbers("BB01404.dat")
    l = 211
    n = 2 * l - 1
    dw = lambda k: raw[k - 1]  # BB01AD's DWORK, 1-based
    a = np.zeros((n, n))
    for i in range(1, l):
        a[l + i - 1, i] = 1.0
    pos = 2 * l + 1
    a[0, 1] = -dw(pos) / dw(1)
    for i in range(2, l + 1):
        t, tt = dw(pos) / dw(i - 1), dw(pos) / dw(i)
        if i > 2:
            a[i - 2, i - 1] = t
        a[i - 1, i - 1] = -(t + tt)
        if i < l:
            a[i, i - 1] = tt
        pos += 1
    temp = dw(l + 1) / dw(1)
    a[0, 0] = -temp
    for i in range(2, l + 1):
        prev, temp = temp, dw(l + i) / dw(i)
        s = prev - temp
        a[i - 1, 0] = -s
        a[i - 1, i - 1] -= temp
        for j in range(2, i - 1):
            a[i - 1, j - 1] = s
        if i > 2:
            a[i - 1, i - 2] += s
    pos = 3 * l
    a[0, l] = -dw(3 * l) / dw(1)
    for i in range(2, l + 1):
        t, tt = dw(pos) / dw(i - 1), dw(pos) / dw(i)
        if i > 2:
            a[i - 2, l + i - 2] = t
        a[i - 1, l + i - 2] = -(t + tt)
        if i < l:
            a[i, l + i - 2] = tt
        pos += 1
    b = np.zeros((n, l))
    b[0, 0] = 1 / dw(1)
    for i in range(1, l + 1):
        if i > 1:
            b[i - 1, i - 1] = -1 / dw(i)
        if i < l:
            b[i, i - 1] = 1 / dw(i)
    c = np.zeros((l, n))
    w = np.zeros(l)
    c[0, 0] = w[0] = 1.0
    for i in range(2, l + 1):
        t, tt = dw(2 * l - 1 + i), dw(3 * l - 2 + i)
        c[i - 1, i - 1], c[i - 1, l + i - 2] = t, tt
        w[i - 1] = 1 / (t * t + tt * tt)
    return a, b, c.T @ np.diag(w) @ c, np.eye(l)


def carex_4_1(n):
    a = np.diag(np.ones(n - 1), 1)
    b = np.zeros((n, 1))
    b[-1, 0] = 1.0
    q = np.zeros((n, n))
    q[0, 0] = 1.0
    return a, b, q, np.eye(1)


def residual(a, b, q, r, x):
    g = b @ np.linalg.solve(r, b.T)
    terms = [a.T @ x, x @ a, x @ g @ x, q]
    res = terms[0] + terms[1] - terms[2] + terms[3]
    return np.linalg.norm(res) / sum(np.linalg.norm(t) for t in terms)


def main():
    import control

    print(f"numpy {np.__version__}, scipy {scipy.__version__}, control {control.__version__}")
    cases = [("2.9", carex_2_9()), ("4.4", carex_4_4())]
    cases += [(f"4.1 (n = {n})", carex_4_1(n)) for n in (21, 30, 40)]
    for name, (a, b, q, r) in cases:
        print(f"CAREX {name}: n = {a.shape[0]}, m = {b.shape[1]}, ||A||_1 = {np.linalg.norm(a, 1):.3e}")
        for balanced in (True, False):
            try:
                x = sl.solve_continuous_are(a, b, q, r, balanced=balanced)
                print(f"  scipy balanced={balanced}: residual {residual(a, b, q, r, x):.2e}")
            except Exception as e:  # noqa: BLE001 - the failure is the result
                print(f"  scipy balanced={balanced}: {type(e).__name__}: {e}")
        try:
            _, x, _ = control.lqr(a, b, q, r)
            print(f"  python-control lqr (slycot): residual {residual(a, b, q, r, x):.2e}")
        except Exception as e:  # noqa: BLE001
            print(f"  python-control lqr (slycot): {type(e).__name__}: {' '.join(str(e).split())}")
        try:
            import slycot

            x = slycot.sb02od(a.shape[0], b.shape[1], a, b, q, r, "C")[0]
            print(f"  slycot sb02od: residual {residual(a, b, q, r, x):.2e}")
        except Exception as e:  # noqa: BLE001
            print(f"  slycot sb02od: {type(e).__name__}: {' '.join(str(e).split())}")


if __name__ == "__main__":
    main()
