"""Scalar CAREs with three inputs and an ill-conditioned R, found by a randomised sweep of
CARE/DAREs in mixed units; references for tests/riccati_lqr.rs
(`scalar_cares_with_an_ill_conditioned_r_are_solved_to_working_accuracy`).

a x + x a - x g x + q = 0 with g = b R^-1 b^T (exact in mpmath at 50 digits on the double data):
x = q / (sqrt(a^2 + g q) - a), written as (a + sqrt(a^2 + g q)) / g for a > 0 (no
cancellation). Also prints scipy's relative error. Run by hand: python3 scalar_care_mixed_inputs.py
"""
import mpmath as mp
import numpy as np
import scipy.linalg as sl

mp.mp.dps = 50
R1 = [[8.966915265173805, -4.841864139856399, -3.6756704583745217],
      [-4.841864139856399, 10.036568492821006, 6.99698676869355],
      [-3.6756704583745217, 6.99698676869355, 5.217202452225806]]
R2 = [[2.950152901863377, -0.040653547446121326, -0.264377404038152],
      [-0.040653547446121326, 9.416472970318535, -6.0641001982447476],
      [-0.264377404038152, -6.0641001982447476, 4.077585250228629]]
R3 = [[6.896438127363804, 5.89784019745607, -4.336411428935021],
      [5.89784019745607, 6.959731599591867, -3.2179573764102294],
      [-4.336411428935021, -3.2179573764102294, 3.0731369095262644]]
CASES = [
    ("weak input", -1.6451202713639876,
     [-1.063083815194767e-8, -6.856330329077295e-9, 7.678647624386225e-9], 110.40729599706351, R1),
    ("strong input", -0.531098054375538,
     [-14871043.709618248, 18810543.54220877, -35523823.30960625], 1.0431594623189425e-17, R2),
    ("weak input, unstable", 0.529740133020692,
     [4.419545837910233e-7, -1.9951499636693778e-7, -2.8508804953253854e-7], 0.0003404875149151034, R3),
]
for name, a, b, q, r in CASES:
    B, Rm = mp.matrix([b]), mp.matrix(r)
    g = (B * mp.inverse(Rm) * B.T)[0, 0]
    a_, q_ = mp.mpf(a), mp.mpf(q)
    root = mp.sqrt(a_ ** 2 + g * q_)
    x = (a_ + root) / g if a > 0 else q_ / (root - a_)
    xs = sl.solve_continuous_are(np.array([[a]]), np.array([b]), np.array([[q]]), np.array(r))[0, 0]
    print(f"{name}: X = {mp.nstr(x, 20)}, scipy relative error {float((xs - x) / x):.1e}")
