"""The truck-seat CARE at the paper's weights, to 60 digits (tests/riccati_lqr.rs,
`small_cares_are_solved_to_the_rounding_of_x`).

The 6-state plant and state weight are the double-precision data of cheap_control_care.txt
(blocks a, b, q: the plant with the fitted actuator, as lqcontrol builds it), the input weight
the paper's r = 10^1.5 as the double lqcontrol's `Weights::paper()` holds (31.622776601683793).
X from the stable eigenvectors of the Hamiltonian in 60-digit mpmath (mp_riccati.care_x) on
those doubles, K = R^-1 B'X, each entry printed as the double nearest the 60-digit value.

Run by hand: python3 truck_seat_care.py > truck_seat_care.txt (numpy, mpmath).
"""
import os

import mpmath as mp
import numpy as np

from mp_riccati import care_x, print_block, read_blocks

mp.mp.dps = 60
HERE = os.path.dirname(os.path.abspath(__file__))
data = read_blocks(open(os.path.join(HERE, "cheap_control_care.txt")).read())
A, B, Q = data["a"], data["b"], data["q"]
R = np.array([[31.622776601683793]])
assert R[0, 0] == 10 ** 1.5


x = care_x(A, B, Q, R)
xm = mp.matrix(x.tolist()) if not isinstance(x, mp.matrix) else x
km = mp.matrix(B.T.tolist()) * xm / mp.mpf(R[0, 0])
print("# truck-seat CARE at the paper's weights (tests/data/truck_seat_care.py), 60 digits")
print_block("r", R)
print_block("x", np.array([[float(xm[i, j]) for j in range(6)] for i in range(6)]))
print_block("k", np.array([[float(km[0, j]) for j in range(6)]]))
