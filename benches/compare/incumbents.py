#!/usr/bin/env python3
"""Times the incumbents (scipy, slycot, python-control) on the systems that
`cargo bench --bench compare -- generate` wrote to target/compare/systems.txt, and writes
target/compare/incumbents.txt, which `cargo bench --bench compare -- run` turns into the ratio
tables of docs/performance.md. Run by hand through benches/compare/run.sh (not by CI), which
alternates this script with the Rust runner for several rounds: each run keeps, per solver, the
faster of its own call and the one an earlier round recorded in incumbents.txt (the residual is
the same computation each round), and counts the rounds.

Timing rule, identical to the Rust runner: one warm-up call, then calls until 0.5 s have passed
and at least 3 calls were made; the fastest call is reported (the estimator least disturbed by
other load on a shared machine, as the `timeit` documentation advises). Python call overhead is included, as
users see it. Residuals: ||Res||_F over the sum of the Frobenius norms of the equation's terms,
the same formulas as benches/compare/main.rs.

Output lines: "routine size solver time_us residual"; '#' lines record versions and the BLAS.
"""
import os
import sys
import time

import numpy as np
import scipy
import scipy.linalg as sl

try:
    import slycot
except ImportError:
    slycot = None
try:
    import control
except ImportError:
    control = None

HERE = os.path.dirname(os.path.abspath(__file__))
DIR = os.path.join(HERE, "..", "..", "target", "compare")


def read_blocks(path):
    """The block format of tests/common::read_blocks: 'name rows cols' then the rows."""
    out = {}
    with open(path) as f:
        lines = (l for l in f if l.strip() and not l.startswith("#"))
        for header in lines:
            name, rows, cols = header.split()
            rows, cols = int(rows), int(cols)
            m = np.empty((rows, cols))
            for i in range(rows):
                m[i] = np.array(next(lines).split(), dtype=float)
            out[name] = m
    return out


def timed(f, min_time=0.5, min_calls=3):
    first = f()
    samples, start = [], time.perf_counter()
    while len(samples) < min_calls or time.perf_counter() - start < min_time:
        t = time.perf_counter()
        f()
        samples.append(time.perf_counter() - t)
    return 1e6 * float(np.min(samples)), first


fro = np.linalg.norm


def care_residual(a, b, q, r, x):
    g = b @ np.linalg.solve(r, b.T)
    atx = a.T @ x
    xgx = x @ g @ x
    return fro(atx + atx.T - xgx + q) / (2 * fro(atx) + fro(xgx) + fro(q))


def dare_residual(a, b, q, r, x):
    atxa = a.T @ x @ a
    atxb = a.T @ x @ b
    quad = atxb @ np.linalg.solve(r + b.T @ x @ b, atxb.T)
    return fro(atxa - x - quad + q) / (fro(atxa) + fro(x) + fro(quad) + fro(q))


def lyap_residual(a, q, x):
    ax = a @ x
    return fro(ax + ax.T + q) / (2 * fro(ax) + fro(q))


def dlyap_residual(a, q, x):
    axa = a @ x @ a.T
    return fro(axa - x + q) / (fro(axa) + fro(x) + fro(q))


def merged_with_earlier_rounds(path, lines):
    """`lines` of this round with each measurement replaced by the faster of it and the one in
    `path` from earlier rounds (a failure stays a failure); the round count in a
    "# rounds k" line, provenance lines from this round."""
    earlier, rounds = {}, 0
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if line.startswith("# rounds "):
                    rounds = int(line.split()[2])
                elif not line.startswith("#") and line.strip():
                    fields = line.split()
                    earlier[tuple(fields[:3])] = float(fields[3])
    merged = [f"# rounds {rounds + 1}"]
    for line in lines:
        fields = line.split()
        if line.startswith("#") or tuple(fields[:3]) not in earlier:
            merged.append(line)
            continue
        t, before = float(fields[3]), earlier[tuple(fields[:3])]
        fields[3] = f"{float('nan') if np.isnan(t) or np.isnan(before) else min(t, before):.3f}"
        merged.append(" ".join(fields))
    return merged


def provenance():
    lines = [
        f"numpy {np.__version__}, scipy {scipy.__version__}, "
        f"slycot {getattr(slycot, '__version__', 'absent')}, "
        f"python-control {getattr(control, '__version__', 'absent')}",
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')}",
    ]
    try:
        from threadpoolctl import threadpool_info

        # Sorted: the order threadpoolctl finds the libraries in varies between runs.
        for i in sorted(threadpool_info(), key=lambda i: str(i.get("version"))):
            lines.append(
                f"BLAS {i.get('internal_api')} {i.get('version')} kernel {i.get('architecture')}, "
                f"{i.get('num_threads')} threads"
            )
    except ImportError:
        lines.append("BLAS kernel not recorded (threadpoolctl not installed)")
    return lines


def main():
    systems = read_blocks(os.path.join(DIR, "systems.txt"))
    sizes = sorted({k.split("/")[0] for k in systems}, key=lambda s: (s != "truck_seat", int(s) if s.isdigit() else 0))
    out = ["# " + line for line in provenance()]

    def record(routine, size, solver, t, res):
        line = f"{routine} {size} {solver} {t:.3f} {res:.3e}"
        print(line, flush=True)
        out.append(line)

    def attempt(routine, size, solver, call, residual):
        """Times `call` and records its residual; a solver that raises is recorded as failed
        (time and residual NaN) with the reason on stderr."""
        try:
            t, result = timed(call)
        except Exception as err:  # scipy raises LinAlgError, slycot SlycotArithmeticError
            print(f"{routine} {size} {solver} failed: {err}", file=sys.stderr)
            record(routine, size, solver, float("nan"), float("nan"))
            return
        record(routine, size, solver, t, residual(result))

    for size in sizes:
        m = lambda name: systems[f"{size}/{name}"]
        a, b, q, r = m("a"), m("b"), m("q"), m("r")
        n, nu = b.shape
        care_res = lambda x: care_residual(a, b, q, r, x)
        attempt("care", size, "scipy", lambda: sl.solve_continuous_are(a, b, q, r), care_res)
        if slycot is not None:
            attempt("care", size, "slycot", lambda: slycot.sb02od(n, nu, a, b, q, r, "C")[0], care_res)
        if size == "truck_seat":
            # lqr = CARE + gain; scipy and slycot have no lqr, so their CARE plus K = R⁻¹BᵀX.
            lqr_res = lambda xk: care_residual(a, b, q, r, xk[0])

            def with_gain(x):
                return x, np.linalg.solve(r, b.T @ x)

            attempt("lqr", size, "scipy", lambda: with_gain(sl.solve_continuous_are(a, b, q, r)), lqr_res)
            if slycot is not None:
                attempt("lqr", size, "slycot", lambda: with_gain(slycot.sb02od(n, nu, a, b, q, r, "C")[0]), lqr_res)
            if control is not None:
                attempt("lqr", size, "python-control", lambda: control.lqr(a, b, q, r)[1::-1], lqr_res)
            continue
        dare_res = lambda x: dare_residual(a, b, q, r, x)
        attempt("dare", size, "scipy", lambda: sl.solve_discrete_are(a, b, q, r), dare_res)
        if slycot is not None:
            attempt("dare", size, "slycot", lambda: slycot.sb02od(n, nu, a, b, q, r, "D")[0], dare_res)
        a_s, a_d, e = m("as"), m("ad"), m("e")
        attempt("lyap", size, "scipy", lambda: sl.solve_continuous_lyapunov(a_s, -q), lambda x: lyap_residual(a_s, q, x))
        attempt("dlyap", size, "scipy", lambda: sl.solve_discrete_lyapunov(a_d, q), lambda x: dlyap_residual(a_d, q, x))
        if slycot is not None:
            # sb03md (SLICOT 5.7 signature) with trana='T' solves A X + X Aᵀ = scale·C
            # (continuous) and A X Aᵀ − X = scale·C (discrete); C = −Q. Returns (T, U, X, scale, …).
            attempt("lyap", size, "slycot", lambda: slycot.sb03md57(a_s, None, -q, "C", trana="T"),
                    lambda res: lyap_residual(a_s, q, res[2] / res[3]))
            attempt("dlyap", size, "slycot", lambda: slycot.sb03md57(a_d, None, -q, "D", trana="T"),
                    lambda res: dlyap_residual(a_d, q, res[2] / res[3]))
        attempt("expm", size, "scipy", lambda: sl.expm(e), lambda _: float("nan"))
    path = os.path.join(DIR, "incumbents.txt")
    out = merged_with_earlier_rounds(path, out)
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    sys.exit(main())
