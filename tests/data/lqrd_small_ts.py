"""Exact sampled LQ gains of scalar plants at very small sample times (tests/lqrd.rs,
`gains_at_tiny_sample_times_are_accurate_to_the_rounding_of_the_sampled_data`).

Plant x' = a x + b u with cost q x^2 + r u^2 under a zero-order hold of length T. The sampled
data have closed forms (with E1 = e^{aT}, E2 = e^{2aT}):
  Ad = E1, Bd = b (E1 - 1)/a,
  Qd = q (E2 - 1)/(2a),
  Nd = (q b/a) [(E2 - 1)/(2a) - (E1 - 1)/a],
  Rd = (q b^2/a^2) [(E2 - 1)/(2a) - 2 (E1 - 1)/a + T] + r T,
and the scalar DARE x = Ad^2 x - (Ad Bd x + Nd)^2/(Rd + Bd^2 x) + Qd reduces to the quadratic
Bd^2 x^2 + [(1 - Ad^2) Rd - Qd Bd^2 + 2 Ad Bd Nd] x + (Nd^2 - Qd Rd) = 0, whose positive root
is the stabilising solution; K = (Ad Bd x + Nd)/(Rd + Bd^2 x). Everything in 80-digit mpmath.

Run by hand: python3 lqrd_small_ts.py > lqrd_small_ts.txt (mpmath only).
"""
import mpmath as mp

mp.mp.dps = 80


def exact_gain(a, b, q, r, t):
    a, b, q, r, t = (mp.mpf(v) for v in (a, b, q, r, t))
    e1, e2 = mp.e ** (a * t), mp.e ** (2 * a * t)
    ad = e1
    bd = b * (e1 - 1) / a
    qd = q * (e2 - 1) / (2 * a)
    nd = (q * b / a) * ((e2 - 1) / (2 * a) - (e1 - 1) / a)
    rd = (q * b * b / (a * a)) * ((e2 - 1) / (2 * a) - 2 * (e1 - 1) / a + t) + r * t
    qa = bd * bd
    qb = (1 - ad * ad) * rd - qd * bd * bd + 2 * ad * bd * nd
    qc = nd * nd - qd * rd
    x = (-qb + mp.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    return (ad * bd * x + nd) / (rd + bd * bd * x)


print("# exact sampled LQ gains (tests/data/lqrd_small_ts.py); block name a_<a>_ts_<T>")
for a in ("-1", "1"):
    for t in ("1e-4", "1e-6", "1e-8", "1e-10", "1e-12", "1e-14"):
        k = exact_gain(a, 1, 1, 1, t)
        print("a_%s_ts_%s 1 1" % (a, t))
        print(mp.nstr(k, 25, min_fixed=-1, max_fixed=1))
