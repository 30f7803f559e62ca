#!/usr/bin/env python3
"""Oracle for a sphere's oblique impact on a wall in full stick (Mindlin no-slip).

Normal:     m d'' = -4/3 E* sqrt(R) d^1.5                      (Hertz, elastic)
Tangential: u' = w (contact-point velocity), m_t w' = -8 G* sqrt(R d) u,
            m_t = m / (1 + m R^2 / I) = 2/7 m (rigid lever R).
Integrated with scipy solve_ivp (DOP853, rtol 1e-11) from first touch until d returns to 0.
Args: E* G* m R v_n tan_theta...; prints "tan_theta e_t" with e_t = w_out / w_in."""
import math
import sys

from scipy.integrate import solve_ivp

es, gs, m, r, vn = map(float, sys.argv[1:6])
mt = m / 3.5
for a in sys.argv[6:]:
    tt = float(a)

    def rhs(_, s):
        d, dd, u, w = s
        dp = max(d, 0.0)
        return [dd, -4.0 / 3.0 * es * math.sqrt(r) * dp ** 1.5 / m, w, -8.0 * gs * math.sqrt(r * dp) * u / mt]

    def out(_, s):
        return s[0]
    out.terminal = True
    out.direction = -1
    sol = solve_ivp(rhs, [0, 1.0], [1e-18, vn, 0.0, tt * vn], events=out, rtol=1e-11, atol=1e-20,
                    method="DOP853", max_step=1e-8)
    w_out = sol.y_events[0][0][3]
    print(f"{tt:.17g} {w_out / (tt * vn):.10f}")
