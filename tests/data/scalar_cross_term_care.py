"""Scalar CAREs with cheap control and a large cross term (tests/riccati_lqr.rs,
`cheap_control_with_a_large_cross_term_is_solved_to_rounding`).

2 a x - (x b + s)^2 / r + q = 0 with r = 1e-10 and |s| ~ 0.1: the eliminated weight
q - s^2/r is ~ -1e8 (the joint weight is indefinite), the closed-loop pole ~ -1e4, and the
equation is well conditioned, but its terms cancel by eight orders. Five draws of the
randomised probe of the small-CARE fast path, on which the Schur method missed the
sqrt(eps) residual bound (relative residuals 1.5e-8 ... 4.9e-8: AccuracyNotMet). The
stabilising root x = r (a_s + sqrt(a_s^2 + b^2 q_s / r)) / b^2, a_s = a - b s / r,
q_s = q - s^2 / r, in 60-digit mpmath from the doubles below, printed as the nearest double.

Run by hand: python3 scalar_cross_term_care.py > scalar_cross_term_care.txt (mpmath).
"""
import mpmath as mp

mp.mp.dps = 60
# (a, b, q, r, s) as doubles.
CASES = [
    (-7.58946993535093650e-1, 7.36506453425309626e-1, 6.62341730140826979e-1, 1.00000000000000004e-10, -2.56807274675730335e-1),
    (1.16147700837087609e0, -4.68166442988828146e-1, 1.19446849233083074e-1, 1.00000000000000004e-10, 6.01751546575855362e-2),
    (6.18284537818380997e-3, -3.80383963966248295e-1, 3.16034632453399578e-1, 1.00000000000000004e-10, 2.87118522688986633e-1),
    (-1.85855643180164787e-1, 5.69751700326215360e-1, 5.05116575409111299e-2, 1.00000000000000004e-10, -4.82436318963348904e-2),
    (-1.86683254365448770e0, -3.88849002148362377e-1, 1.08686572503862253e-1, 1.00000000000000004e-10, -1.97272139416918929e-1),
]
print("# scalar cheap-control CAREs with a cross term (tests/data/scalar_cross_term_care.py)")
for k, (a, b, q, r, s) in enumerate(CASES):
    a, b, q, r, s = (mp.mpf(v) for v in (a, b, q, r, s))
    a_s, q_s = a - b * s / r, q - s * s / r
    x = r * (a_s + mp.sqrt(a_s ** 2 + b ** 2 * q_s / r)) / b ** 2
    for name, v in (("a", a), ("b", b), ("q", q), ("r", r), ("s", s), ("x", x)):
        print("%s%d 1 1" % (name, k))
        print("%.17e" % float(v))
