"""Cheap-control CAREs of the truck seat (tests/riccati_lqr.rs,
`cheap_control_beyond_the_hamiltonians_reach_is_solved_through_the_extended_pencil`).

The 6-state truck-seat plant with the fitted actuator and the paper's state weights (the data of
benches/compare's `truck_seat` system, printed by lqcontrol to 17 digits and copied here), with
the input weight r = 1e-8 ... 1e-16 instead of the paper's 10^1.5: as r -> 0 the fast
closed-loop pole grows like r^(-1/2) (to -2.3e13 at r = 1e-16) while the slowest stays at
-0.3164, so the Hamiltonian's norm swamps that pole. Reference X and K = R^-1 B'X from the
stable eigenvectors of the Hamiltonian in 60-digit mpmath (mp_riccati.care_x) on these
double-precision data. What the incumbents return on the same data is printed as comments
(scipy's solve_continuous_are and python-control's lqr via slycot, when installed).

The same equations in descriptor form, E A, E B with E below (rows of E·A and E·B rounded to
double as written here): the 60-digit reference solves the reduced data E^-1(E A), E^-1(E B)
formed in mpmath from those rounded doubles, and maps back X = E^-T Y E^-1, K = R^-1 (E B)' X E.
With a cross term S = sqrt(r) c (c_i = +-sqrt(Q_ii)/2, so the joint weight stays positive
semidefinite) the reference eliminates S in mpmath (A - B R^-1 S', Q - S R^-1 S') and
K = R^-1 (B' X + S') (E B)' X E + S' in descriptor form).

Run by hand: python3 cheap_control_care.py > cheap_control_care.txt (numpy, mpmath; scipy and
control optional).
"""
import mpmath as mp
import numpy as np

from mp_riccati import care_x

mp.mp.dps = 60

A = np.array([
    [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    [-5.911333333333333e3, 4.604666666666667e3, -4.522738278117015e3, 4.831333333333334e1,
     1.3066666666666667e3, 4.474424944783682e3],
    [1.1511666666666667e3, -1.1511666666666667e3, 1.2078333333333335e1, -1.2078333333333335e1,
     0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, 0.0, 0.0, -1.909924e2, -4.146e0],
])
B = np.array([[0.0], [0.0], [-2.3445065176908753e2], [0.0], [0.0], [0.0]])
Q = np.array([
    [1.001e5, 0.0, 0.0, 0.0, -1e5, 0.0],
    [0.0, 1e2, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 1e6, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 1e3, 0.0, 0.0],
    [-1e5, 0.0, 0.0, 0.0, 1e5, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
])


def block(name, m):
    print("%s %d %d" % (name, m.shape[0], m.shape[1]))
    for row in m:
        print(" ".join("%.17e" % v for v in row))


def incumbents(r, x):
    notes = []
    try:
        import scipy.linalg as sl
        xs = sl.solve_continuous_are(A, B, Q, np.array([[r]]))
        notes.append("scipy %.1e" % (np.linalg.norm(xs - x) / np.linalg.norm(x)))
    except Exception as exc:  # scipy refuses some of these
        notes.append("scipy refused (%s)" % str(exc).splitlines()[0])
    try:
        import control
        _, xc, _ = control.lqr(A, B, Q, np.array([[r]]))
        notes.append("slycot %.1e" % (np.linalg.norm(xc - x) / np.linalg.norm(x)))
    except Exception as exc:
        notes.append("slycot refused (%s)" % str(exc).strip().splitlines()[0])
    return ", ".join(notes)


print("# cheap-control truck-seat CAREs (tests/data/cheap_control_care.py), 60-digit references")
block("a", A)
block("b", B)
block("q", Q)
E = np.array([[(2.0 + i) if i == j else 0.3 * ((i * 7 + j * 3) % 5) - 0.5 for j in range(6)]
              for i in range(6)])
EA, EB = E @ A, E @ B
block("e", E)
block("ea", EA)
block("eb", EB)


def cross_term(r):
    """S = sqrt(r) c, c_i = +-sqrt(Q_ii)/2 (the sign of the stroke row's partner flipped)."""
    return np.array([[0.5 * np.sqrt(r) * np.sqrt(Q[i, i]) * (-1.0 if i == 4 else 1.0)]
                     for i in range(6)])


def reference(a, b, r, s=None, e=None):
    """X and K of A'XE + E'XA - (E'XB + S) R^-1 (B'XE + S') + Q = 0 for double data, in
    mpmath: E and S eliminated exactly, the stabilising solution from the Hamiltonian."""
    to_obj = lambda m: np.array([[m[i, j] for j in range(m.cols)] for i in range(m.rows)], dtype=object)
    as_np = lambda m: np.array([[float(m[i, j]) for j in range(m.cols)] for i in range(m.rows)])
    em = mp.eye(6) if e is None else mp.matrix(e.tolist())
    e_inv = mp.inverse(em)
    a_red = e_inv * mp.matrix(a.tolist())
    b_red = e_inv * mp.matrix(b.tolist())
    rm = mp.mpf(r)
    sm = mp.zeros(6, 1) if s is None else mp.matrix(s.tolist())
    a_s = a_red - b_red * sm.T / rm
    q_s = mp.matrix(Q.tolist()) - sm * sm.T / rm
    y = care_x(to_obj(a_s), to_obj(b_red), to_obj(q_s), np.array([[rm]], dtype=object))
    ym = mp.matrix(y.tolist())
    x = e_inv.T * ym * e_inv
    k = (mp.matrix(b.tolist()).T * x * em + sm.T) / rm
    return as_np(x), as_np(k)


def descriptor_reference(r):
    """X and K of A'XE + E'XA - E'XB R^-1 B'XE + Q = 0 for the data (EA, EB, E) as doubles."""
    return reference(EA, EB, r, e=E)


for exponent in (8, 10, 11, 12, 14, 16):
    r = 10.0 ** -exponent
    x = care_x(A, B, Q, np.array([[r]]))
    k = B.T @ x / r
    print("# r = 1e-%d: forward errors of X: %s" % (exponent, incumbents(r, x)))
    block("x_%d" % exponent, x)
    block("k_%d" % exponent, k)
    xd, kd = descriptor_reference(r)
    block("xd_%d" % exponent, xd)
    block("kd_%d" % exponent, kd)
    s = cross_term(r)
    block("s_%d" % exponent, s)
    xs, ks = reference(A, B, r, s=s)
    block("xs_%d" % exponent, xs)
    block("ks_%d" % exponent, ks)
    xds, kds = reference(EA, EB, r, s=s, e=E)
    block("xds_%d" % exponent, xds)
    block("kds_%d" % exponent, kds)
