#!/usr/bin/env python3
"""Reference values for lqcontrol's integration tests, from scipy and python-control.

Run by hand (never by CI):  python3 tests/data/make_reference.py > tests/data/reference.txt
Versions used for the committed file are written in its header.

Format: blocks "name rows cols" followed by `rows` lines of `cols` numbers (repr, round-trip exact).
Inputs (random matrices, fixed seed) are written too, so the Rust side uses exactly the same data.
"""
import sys
import numpy as np
import scipy
import scipy.linalg as sl
import scipy.signal as ss
import control

out = sys.stdout


def emit(name, m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    out.write(f"{name} {m.shape[0]} {m.shape[1]}\n")
    for row in m:
        out.write(" ".join(repr(float(v)) for v in row) + "\n")


out.write(f"# numpy {np.__version__}, scipy {scipy.__version__}, python-control {control.__version__}\n")
rng = np.random.default_rng(20261213)


def stable(n, shift=0.5):
    a = rng.standard_normal((n, n))
    ev = np.linalg.eigvals(a)
    return a - (ev.real.max() + shift) * np.eye(n)


# --- c2d: scipy.signal.cont2discrete ---------------------------------------------------------
systems = {
    "c2d_lag": (np.array([[-2.0]]), np.array([[3.0]]), np.array([[1.0]]), np.array([[0.5]])),
    "c2d_osc": (np.array([[0.0, 1.0], [-4.0, -0.4]]), np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), np.array([[0.0]])),
}
a3 = stable(3)
systems["c2d_rand"] = (a3, rng.standard_normal((3, 2)), rng.standard_normal((2, 3)), rng.standard_normal((2, 2)))
for name, (a, b, c, d) in systems.items():
    emit(f"{name}_a", a); emit(f"{name}_b", b); emit(f"{name}_c", c); emit(f"{name}_d", d)
    for method, tag in (("zoh", "zoh"), ("foh", "foh"), ("bilinear", "tustin")):
        ad, bd, cd, dd, _ = ss.cont2discrete((a, b, c, d), 0.1, method=method)
        emit(f"{name}_{tag}_ad", ad); emit(f"{name}_{tag}_bd", bd); emit(f"{name}_{tag}_cd", cd); emit(f"{name}_{tag}_dd", dd)

# --- Lyapunov / Sylvester ----------------------------------------------------------------------
for n in (3, 7):
    a = stable(n)
    q = rng.standard_normal((n, n)); q = q @ q.T
    emit(f"lyap{n}_a", a); emit(f"lyap{n}_q", q)
    emit(f"lyap{n}_x", sl.solve_continuous_lyapunov(a, -q))      # A X + X Aᵀ + Q = 0
    ad = a / (1.1 * np.abs(np.linalg.eigvals(a)).max())
    emit(f"dlyap{n}_a", ad)
    emit(f"dlyap{n}_x", sl.solve_discrete_lyapunov(ad, q))        # A X Aᵀ − X + Q = 0
a = rng.standard_normal((4, 4)); b = rng.standard_normal((3, 3)) + 6 * np.eye(3); c = rng.standard_normal((4, 3))
emit("sylv_a", a); emit("sylv_b", b); emit("sylv_c", c); emit("sylv_x", sl.solve_sylvester(a, b, c))

# --- CARE / DARE -------------------------------------------------------------------------------
for n, m in ((4, 2), (8, 3)):
    a = rng.standard_normal((n, n)); b = rng.standard_normal((n, m))
    q = rng.standard_normal((n, n)); q = q @ q.T; r = rng.standard_normal((m, m)); r = r @ r.T + np.eye(m)
    s = 0.1 * rng.standard_normal((n, m))
    tag = f"ric{n}"
    emit(f"{tag}_a", a); emit(f"{tag}_b", b); emit(f"{tag}_q", q); emit(f"{tag}_r", r); emit(f"{tag}_s", s)
    emit(f"{tag}_care_x", sl.solve_continuous_are(a, b, q, r))
    emit(f"{tag}_care_s_x", sl.solve_continuous_are(a, b, q, r, s=s))
    ad = a / (0.9 * np.abs(np.linalg.eigvals(a)).max()) * 1.3   # some unstable modes
    emit(f"{tag}_ad", ad)
    emit(f"{tag}_dare_x", sl.solve_discrete_are(ad, b, q, r))
    emit(f"{tag}_dare_s_x", sl.solve_discrete_are(ad, b, q, r, s=s))

# --- lqrd: Van Loan (scipy expm, accurate on this non-stiff plant) + python-control dlqr ---------
a = np.array([[0.0, 1.0, 0.0], [-2.0, -0.3, 1.0], [0.0, 0.0, -5.0]])
b = np.array([[0.0], [0.0], [5.0]])
q = np.diag([10.0, 1.0, 0.1]); r = np.array([[0.5]]); nn = np.array([[0.1], [0.0], [0.0]])
ts = 0.05
n, m = 3, 1
f = np.zeros((n + m, n + m)); f[:n, :n] = a; f[:n, n:] = b
w = np.block([[q, nn], [nn.T, r]])
big = np.zeros((2 * (n + m), 2 * (n + m)))
big[: n + m, : n + m] = -f.T; big[: n + m, n + m :] = w; big[n + m :, n + m :] = f
e = sl.expm(big * ts)
phi = e[n + m :, n + m :]
integral = phi.T @ e[: n + m, n + m :]
integral = (integral + integral.T) / 2
qd, nd, rd = integral[:n, :n], integral[:n, n:], integral[n:, n:]
ad, bd = phi[:n, :n], phi[:n, n:]
k, x, _ = control.dlqr(ad, bd, qd, rd, nd)
for name, v in (("lqrd_a", a), ("lqrd_b", b), ("lqrd_q", q), ("lqrd_r", r), ("lqrd_n", nn), ("lqrd_qd", qd),
                ("lqrd_rd", rd), ("lqrd_nd", nd), ("lqrd_k", k), ("lqrd_x", x)):
    emit(name, v)
emit("lqrd_ts", [[ts]])
