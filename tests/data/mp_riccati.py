"""High-precision reference solutions shared by the scripts in tests/data/ (and
benches/compare/care_accuracy.py): the stabilising solutions of the CARE and the DARE from the
stable eigenvectors of the Hamiltonian matrix, resp. of L^-1 M for the symplectic pencil, in
mpmath at the caller's mp.mp.dps, on double-precision numpy data; and the block-file reader
for the format of tests/common/mod.rs (`read_blocks`)."""
import mpmath as mp
import numpy as np


def _stable_graph(values, vectors, n, stable):
    """X = U2 U1^-1 from the eigenvectors whose eigenvalues satisfy `stable`."""
    chosen = [k for k in range(2 * n) if stable(values[k])]
    assert len(chosen) == n, f"{len(chosen)} stable eigenvalues, not {n}"
    u1 = mp.matrix([[vectors[i, k] for k in chosen] for i in range(n)])
    u2 = mp.matrix([[vectors[i + n, k] for k in chosen] for i in range(n)])
    x = u2 * mp.inverse(u1)
    return np.array([[float(mp.re(x[i, j])) for j in range(n)] for i in range(n)])


def care_x(a, b, q, r):
    """A'X + XA - X B R^-1 B' X + Q = 0: the eigenvectors of H = [[A, -G], [-Q, -A']] for
    Re(lambda) < 0, G = B R^-1 B'."""
    n = a.shape[0]
    am, bm, qm, rm = (mp.matrix(m.tolist()) for m in (a, b, q, r))
    g = bm * mp.inverse(rm) * bm.T
    h = mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            h[i, j], h[i, j + n] = am[i, j], -g[i, j]
            h[i + n, j], h[i + n, j + n] = -qm[i, j], -am[j, i]
    values, vectors = mp.eig(h)
    return _stable_graph(values, vectors, n, lambda v: mp.re(v) < 0)


def dare_x(a, b, q, r):
    """A'XA - X - A'XB (R + B'XB)^-1 B'XA + Q = 0: the eigenvectors of L^-1 M for |z| < 1,
    M = [[A, 0], [-Q, I]], L = [[I, G], [0, A']] (A must be invertible)."""
    n = a.shape[0]
    am, bm, qm, rm = (mp.matrix(m.tolist()) for m in (a, b, q, r))
    g = bm * mp.inverse(rm) * bm.T
    m, l = mp.matrix(2 * n, 2 * n), mp.matrix(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            m[i, j], m[i + n, j] = am[i, j], -qm[i, j]
            l[i, j + n], l[i + n, j + n] = g[i, j], am[j, i]
        m[i + n, i + n], l[i, i] = 1, 1
    values, vectors = mp.eig(mp.inverse(l) * m)
    return _stable_graph(values, vectors, n, lambda v: abs(v) < 1)


def read_blocks(text):
    """{name: matrix} from the text of a block file: a header "name rows cols", then rows
    lines of cols numbers; blank lines and lines starting with '#' are skipped."""
    lines = [l for l in text.splitlines() if l.strip() and not l.startswith("#")]
    blocks, i = {}, 0
    while i < len(lines):
        name, r, c = lines[i].split()
        r, c = int(r), int(c)
        blocks[name] = np.array([[float(v) for v in lines[i + 1 + k].split()] for k in range(r)])
        i += 1 + r
    return blocks


def print_block(name, m):
    """Prints a block ("name rows cols", then the rows to 17 digits) as read_blocks reads it."""
    print("%s %d %d" % (name, m.shape[0], m.shape[1]))
    for row in m:
        print(" ".join("%.17e" % v for v in row))
