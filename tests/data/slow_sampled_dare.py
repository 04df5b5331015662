"""A slowly sampled DARE (tests/riccati_lqr.rs, `small_dares_are_solved_to_the_rounding_of_x`):
six modes at z = 0.999999 (A = 0.999999 I, a plant sampled far faster than it moves) and one
input, so five closed-loop poles stay within ~1e-6 of the unit circle and X is ~1e6 in their
directions (the Cayley basis has rcond ~ 1e-6). B and Q = C'C are one draw of the randomised
probe of the DARE's fast path, on which the Cayley/Schur path's X was 1.7e-9 off; kept
literally, as doubles. X from the stable eigenvectors of the symplectic matrix in 60-digit
mpmath (mp_riccati.dare_x), printed as the doubles nearest to it.

Run by hand: python3 slow_sampled_dare.py > slow_sampled_dare.txt (numpy, mpmath).
"""
import mpmath as mp
import numpy as np

from mp_riccati import dare_x, print_block

mp.mp.dps = 60
A = 0.999999 * np.eye(6)
B = np.array([[-0.04218388370429649], [-0.8624786546583871], [0.23824271286045562],
              [-0.4466453637875285], [0.027339094223799654], [-0.595279465563127]])
Q = np.array([
    [0.9452421258848515, 0.1211695750121193, -0.37546456544870427, -0.41808518302677555, -0.10327794781612681, -0.10771482273590102],
    [0.1211695750121193, 3.229638738434233, -1.4254627676662819, 0.22810836550582822, -0.5447789631390041, -2.21202434639038],
    [-0.37546456544870427, -1.4254627676662819, 1.3463418238259612, 0.1447804278337131, 1.140059802974847, 0.9396827970876642],
    [-0.41808518302677555, 0.22810836550582822, 0.1447804278337131, 0.5767909831602569, 0.06402579195989214, -0.5936401619168288],
    [-0.10327794781612681, -0.5447789631390041, 1.140059802974847, 0.06402579195989214, 2.333445738066777, -0.10266355189528849],
    [-0.10771482273590102, -2.21202434639038, 0.9396827970876642, -0.5936401619168288, -0.10266355189528849, 2.42630402631039],
])
R = np.array([[1.0]])


x = dare_x(A, B, Q, R)
print("# slowly sampled DARE (tests/data/slow_sampled_dare.py), 60-digit X rounded to double")
print_block("a", A)
print_block("b", B)
print_block("q", Q)
print_block("x", np.array([[float(v) for v in row] for row in x.tolist()]))
