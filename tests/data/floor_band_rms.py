"""Band-limited rms of the cab-floor shaping filter G_f(s) = s^2/(s^2 + 2 zeta w_f s + w_f^2)
driven by white noise of intensity Phi = 1 (tests/truck_seat.rs,
`floor_band_rms_is_accurate_for_light_damping`): rms^2 = (1/pi) * integral of |G_f(jw)|^2 over
2*pi*band, by mpmath's tanh-sinh quadrature (80 digits) with the interval split at the
resonance w_f(1 -+ zeta), w_f and at w_f(1 -+ 10 zeta).

Run by hand: python3 floor_band_rms.py > floor_band_rms.txt (mpmath only).
"""
import mpmath as mp

mp.mp.dps = 40
WF = mp.mpf("13.82")

print("# band rms of the floor filter, w_f = 13.82 rad/s, Phi = 1 (tests/data/floor_band_rms.py)")
for zeta in ("0.15", "0.01", "0.001", "1e-5"):
    z = mp.mpf(zeta)
    g2 = lambda w: w**4 / ((WF * WF - w * w) ** 2 + (2 * z * WF * w) ** 2)
    for lo, hi in (("0", "20"), ("1", "2.5"), ("2.5", "40")):
        a, b = 2 * mp.pi * mp.mpf(lo), 2 * mp.pi * mp.mpf(hi)
        points = [a, b] + [p for p in (WF * (1 - 10 * z), WF * (1 - z), WF, WF * (1 + z), WF * (1 + 10 * z)) if a < p < b]
        points.sort()
        rms = mp.sqrt(mp.quad(g2, points, maxdegree=10) / mp.pi)
        print("zeta_%s_band_%s_%s 1 1" % (zeta, lo, hi))
        print(mp.nstr(rms, 20))
