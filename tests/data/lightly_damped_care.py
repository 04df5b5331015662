"""A lightly damped, nearly uncontrollable CARE (tests/riccati_lqr.rs,
`small_cares_are_solved_to_the_rounding_of_x`): two identical oscillators
A = blockdiag([[-d, 1], [-1, -d]], [[-d, 1], [-1, -d]]), d = 1e-6, driven by one input, so one
oscillation mode is uncontrollable and decays only at the rate d; X is ~1e6 in its direction
(rcond(U11) ~ 3e-6). B and Q = C'C are one draw of the randomised probe that found the
Schur method's X 1.2e-9 off on this family (kept literally, as doubles). X from the stable
eigenvectors of the Hamiltonian in 60-digit mpmath (mp_riccati.care_x), printed as the
doubles nearest to it.

Run by hand: python3 lightly_damped_care.py > lightly_damped_care.txt (numpy, mpmath).
"""
import mpmath as mp
import numpy as np

from mp_riccati import care_x, print_block

mp.mp.dps = 60
d = 1e-6
A = np.array([[-d, 1.0, 0.0, 0.0], [-1.0, -d, 0.0, 0.0], [0.0, 0.0, -d, 1.0], [0.0, 0.0, -1.0, -d]])
B = np.array([[-0.5945863941293217], [-0.20661251007434944], [-0.06659868878852082],
              [-0.1576440446922056]])
Q = np.array([
    [2.1534382892045505, 0.4470454784068442, 0.9856937693865964, -1.4489845651088844],
    [0.4470454784068442, 0.7426168055367766, 0.2717587398671476, 0.17862210349056043],
    [0.9856937693865964, 0.2717587398671476, 1.0950028894321862, -1.2669812133321066],
    [-1.4489845651088844, 0.17862210349056043, -1.2669812133321066, 2.2364158171585684],
])
R = np.array([[1.0]])


x = care_x(A, B, Q, R)
print("# lightly damped CARE (tests/data/lightly_damped_care.py), 60-digit X rounded to double")
print_block("a", A)
print_block("b", B)
print_block("q", Q)
print_block("x", np.array([[float(v) for v in row] for row in x.tolist()]))
