"""The incumbents on the weight-scaling sweep of docs/algorithms.md (CARE step 2), run by hand:
random plants (xorshift uniform entries in [-1/2, 1/2), n = 2, 6, 12, 30, m = max(1, n/3)),
Q, R or A scaled by 10^k, k = -40, -36, ..., 40. Per k: "." residual < 1e-13, "r" < 1e-8,
"R" larger, "N" non-finite, "E" raised. Needs numpy, scipy, slycot."""
import numpy as np, scipy.linalg as sl, warnings
warnings.simplefilter("ignore")
def rnd(n, m, st):
    out = np.zeros((n, m))
    # faer from_fn is column-major fill? Mat::from_fn(n, m, |i, j|) order: columns outer -> check
    for j in range(m):
        for i in range(n):
            s = st[0]
            s ^= (s << 13) & 0xFFFFFFFFFFFFFFFF; s ^= s >> 7; s ^= (s << 17) & 0xFFFFFFFFFFFFFFFF
            st[0] = s
            out[i, j] = (s >> 11) / float(1 << 53) - 0.5
    return out
def care_res(a, b, q, r, x):
    t1 = a.T @ x + x @ a; l = x @ b; t2 = l @ np.linalg.solve(r, l.T)
    return np.linalg.norm(t1 - t2 + q) / (np.linalg.norm(t1) + np.linalg.norm(t2) + np.linalg.norm(q))
def dare_res(a, b, q, r, x):
    t1 = a.T @ x @ a; l = a.T @ x @ b; t3 = l @ np.linalg.solve(r + b.T @ x @ b, l.T)
    return np.linalg.norm(t1 - x - t3 + q) / (np.linalg.norm(t1) + np.linalg.norm(x) + np.linalg.norm(t3) + np.linalg.norm(q))
try:
    from slycot import sb02od
except ImportError:
    sb02od = None
for n in [2, 6, 12, 30]:
    for which in "qra":
        line = {"scipy_c": "", "slycot_c": "", "scipy_d": "", "slycot_d": ""}
        for k in range(-40, 41, 4):
            f = 10.0 ** k
            st = [0x1234 + n]
            a0 = rnd(n, n, st); b = rnd(n, max(1, n // 3), st); g = rnd(n, n, st); m = b.shape[1]
            a, q, r = a0.copy(), g @ g.T + np.eye(n), np.eye(m)
            if which == "q": q = q * f
            elif which == "r": r = r * f
            else: a = a * f
            ad = a0 * 2.0 * (f if which == "a" else 1.0)
            def mark(fn, res):
                try:
                    x = fn()
                    if not np.all(np.isfinite(x)): return "N"
                    rr = res(x)
                    return "." if rr < 1e-13 else ("r" if rr < 1e-8 else "R")
                except Exception as e:
                    return "E"
            line["scipy_c"] += mark(lambda: sl.solve_continuous_are(a, b, q, r), lambda x: care_res(a, b, q, r, x))
            line["scipy_d"] += mark(lambda: sl.solve_discrete_are(ad, b, q, r), lambda x: dare_res(ad, b, q, r, x))
            if sb02od:
                line["slycot_c"] += mark(lambda: sb02od(n, m, a, b, q, r, 'C')[0], lambda x: care_res(a, b, q, r, x))
                line["slycot_d"] += mark(lambda: sb02od(n, m, ad, b, q, r, 'D')[0], lambda x: dare_res(ad, b, q, r, x))
        print(f"n{n:>2} {which} care scipy {line['scipy_c']} slycot {line['slycot_c']}   dare scipy {line['scipy_d']} slycot {line['slycot_d']}")
