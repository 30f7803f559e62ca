#!/usr/bin/env python3
"""Exact Kirchhoff frequencies of circular and annular plates (oracle for tests/verification/fem).

Model: thin-plate (Kirchhoff) free vibration, w = W(r) cos(n theta) e^{i w t}, radius a = 1,
W = A J_n(l r) + B Y_n(l r) + C I_n(l r) + D K_n(l r), frequency parameter
lambda^2 = w a^2 sqrt(rho h / D_plate), D_plate = E h^3 / (12 (1 - nu^2)).
Edge conditions (Leissa, Vibration of Plates, NASA SP-160, 1969, sec. 2.1-2.2):
  clamped: W = 0, W' = 0
  free:    M_r ~ W'' + nu (W'/r - n^2 W / r^2) = 0,
           V_r ~ (lap W)' + (1 - nu) n^2 (W/r - W') / r^2 = 0.
A solid plate keeps only J_n and I_n (regular at r = 0). The roots of the frequency
determinant are bracketed on a fine grid and refined with scipy's brentq; I_n and K_n are
scaled by constant column factors,
which does not move the roots.

Self-checks run on every call (exit 1 if one fails):
  solid clamped plate: lambda^2 = 10.2158 (n=0), 21.260 (n=1), 34.877 (n=2), 39.771 (n=0,
  one nodal circle) (Leissa, SP-160, Table 2.1);
  solid free plate, nu = 0.3: lambda^2 = 5.358 (n=2), 9.003 (n=0, one nodal circle),
  12.439 (n=3), 20.475 (n=1, one nodal circle) (Blevins, Formulas for Natural Frequency
  and Mode Shape, table 11-1; Leissa sec. 2.1.3);
  annular plates: the lowest root of each n agrees within 1e-4 with a Rayleigh-Ritz
  solution of the Kirchhoff energy (ritz_lambda2), which does not use the edge-force
  formulas. For b/a = 0.5, nu = 0.3 the results are 13.024 (n = 0, clamped-free) and 89.251
  (clamped-clamped), the values of Leissa's annular-plate tables (sec. 2.2, after Vogel &
  Skinner 1965).

usage: fem_annular_plate.py --ratio B_OVER_A --nu NU --inner clamped --outer free
                            [--n-max 4] [--roots 2] [--lambda-max 20]
prints JSON {"modes": [{"n":..,"s":..,"lambda2":..}, ...]} sorted by lambda2.
"""
import argparse
import json
import sys

import numpy as np
from scipy import optimize, special

# (value, first, second derivative, sign s with lap f = s l^2 f) of the radial functions at x.
# I_n and K_n are multiplied by the constant column factors scale["I"], scale["K"] (the same
# for both edges, so the determinant only changes by a positive factor).
def _basis(n, x, kinds, scale):
    out = []
    for k in kinds:
        if k == "J":
            out.append((special.jv(n, x), special.jvp(n, x, 1), special.jvp(n, x, 2), -1.0))
        elif k == "Y":
            out.append((special.yv(n, x), special.yvp(n, x, 1), special.yvp(n, x, 2), -1.0))
        elif k == "I":
            s = scale["I"]
            out.append((special.iv(n, x) * s, special.ivp(n, x, 1) * s, special.ivp(n, x, 2) * s, 1.0))
        elif k == "K":
            s = scale["K"]
            out.append((special.kv(n, x) * s, special.kvp(n, x, 1) * s, special.kvp(n, x, 2) * s, 1.0))
    return out


def _edge_rows(kind, n, lam, r, nu, kinds, scale):
    """Two rows of the frequency matrix for an edge at radius r (a = 1)."""
    rows = ([], [])
    for f, fp, fpp, s in _basis(n, lam * r, kinds, scale):
        w, w1, w2 = f, lam * fp, lam * lam * fpp
        if kind == "clamped":
            rows[0].append(w)
            rows[1].append(w1)
        elif kind == "free":
            rows[0].append(w2 + nu * (w1 / r - n * n * w / (r * r)))
            rows[1].append(s * lam ** 3 * fp + (1 - nu) * n * n * (w / r - w1) / (r * r))
        else:
            raise ValueError(f"edge condition '{kind}': expected clamped or free")
    return rows


def determinant(lam, n, ratio, nu, inner, outer):
    scale = {"I": np.exp(-lam), "K": np.exp(lam * ratio)}  # I_n largest at r = 1, K_n at r = b
    if ratio == 0:
        kinds = "JI"
        m = _edge_rows(outer, n, lam, 1.0, nu, kinds, scale)
    else:
        kinds = "JYIK"
        m = _edge_rows(inner, n, lam, ratio, nu, kinds, scale) + _edge_rows(outer, n, lam, 1.0, nu, kinds, scale)
    a = np.array(m, dtype=float)  # (rows, cols) or (rows, cols, len(lam)) for an array lam
    return np.linalg.det(np.moveaxis(a, (0, 1), (-2, -1)) if a.ndim == 3 else a)


def roots(n, ratio, nu, inner, outer, count, lam_max):
    grid = np.linspace(0.05, lam_max, int(2000 * lam_max))
    d = determinant(grid, n, ratio, nu, inner, outer)
    found = []
    for i in range(len(grid) - 1):
        if np.sign(d[i]) != np.sign(d[i + 1]) and np.isfinite(d[i]) and np.isfinite(d[i + 1]):
            x = optimize.brentq(determinant, grid[i], grid[i + 1], args=(n, ratio, nu, inner, outer),
                                xtol=1e-14, rtol=1e-14)
            found.append(x * x)
            if len(found) == count:
                break
    return found


def ritz_lambda2(n, ratio, nu, inner, outer, terms=12):
    """Lowest lambda^2 by Rayleigh-Ritz on the Kirchhoff energy (independent of the edge-force
    formulas above; only clamped edges are imposed, on the basis): W = c(r) P_k(s), P_k
    Legendre in s in [-1, 1] over [b, 1], c(r) = (r - b)^2 for a clamped inner edge times
    (r - 1)^2 for a clamped outer edge. Gauss-Legendre quadrature, 100 points."""
    x, wq = np.polynomial.legendre.leggauss(100)
    r = ratio + (1 - ratio) * (x + 1) / 2
    wq = wq * (1 - ratio) / 2
    s_of_r = np.poly1d([2 / (1 - ratio), -2 * ratio / (1 - ratio) - 1])
    c = np.poly1d([1.0])
    if inner == "clamped":
        c = c * np.poly1d([1, -ratio]) ** 2
    if outer == "clamped":
        c = c * np.poly1d([1, -1]) ** 2
    w0, w1, w2 = [], [], []
    for k in range(terms):
        coef = np.polynomial.legendre.leg2poly(np.eye(terms)[k][:k + 1])
        p = np.poly1d([0.0])
        for j, cj in enumerate(coef):
            p = p + cj * s_of_r ** j
        p = p * c
        w0.append(p(r)), w1.append(p.deriv()(r)), w2.append(p.deriv(2)(r))
    w0, w1, w2 = map(np.array, (w0, w1, w2))
    lap = w2 + w1 / r - n * n * w0 / r ** 2
    a = w1 / r - n * n * w0 / r ** 2
    b = w1 / r - w0 / r ** 2
    # strain energy density (D = 1): (lap w)^2 - 2 (1 - nu) [w_rr (w_r / r + w_tt / r^2) - (d/dr(w_t / r))^2]
    k_mat = (lap * wq * r) @ lap.T - (1 - nu) * ((w2 * wq * r) @ a.T + (a * wq * r) @ w2.T) \
        + 2 * (1 - nu) * n * n * (b * wq * r) @ b.T
    m_mat = (w0 * wq * r) @ w0.T
    from scipy import linalg
    return float(np.sqrt(linalg.eigh(k_mat, m_mat, eigvals_only=True)[0]))


def self_check():
    checks = [(roots(0, 0.0, 0.3, None, "clamped", 1, 8)[0], 10.2158, 1e-4),
              (roots(1, 0.0, 0.3, None, "clamped", 1, 8)[0], 21.260, 1e-3),
              (roots(2, 0.0, 0.3, None, "clamped", 1, 8)[0], 34.877, 1e-3),
              (roots(0, 0.0, 0.3, None, "clamped", 2, 8)[1], 39.771, 1e-3),
              (roots(2, 0.0, 0.3, None, "free", 1, 8)[0], 5.358, 1e-3),
              (roots(0, 0.0, 0.3, None, "free", 1, 8)[0], 9.003, 1e-3),
              (roots(3, 0.0, 0.3, None, "free", 1, 8)[0], 12.439, 1e-3),
              (roots(1, 0.0, 0.3, None, "free", 1, 8)[0], 20.475, 1e-3)]
    for got, want, tol in checks:
        if abs(got - want) > tol:
            sys.exit(f"oracle self-check failed: lambda^2 = {got:.5f}, expected {want} +- {tol}")
    return checks[0][0]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ratio", type=float, required=True, help="inner / outer radius b/a (0: solid plate)")
    p.add_argument("--nu", type=float, required=True)
    p.add_argument("--inner", default="clamped")
    p.add_argument("--outer", default="free")
    p.add_argument("--n-max", type=int, default=4)
    p.add_argument("--roots", type=int, default=2)
    p.add_argument("--lambda-max", type=float, default=20.0, help="largest lambda (not lambda^2) searched")
    a = p.parse_args()
    if not 0 <= a.ratio < 1:
        sys.exit(f"--ratio {a.ratio}: must be in [0, 1)")
    solid = self_check()
    modes = []
    for n in range(a.n_max + 1):
        found = roots(n, a.ratio, a.nu, a.inner, a.outer, a.roots, a.lambda_max)
        if a.ratio > 0 and found:
            ritz = ritz_lambda2(n, a.ratio, a.nu, a.inner, a.outer)
            if abs(ritz - found[0]) > 1e-4 * found[0]:
                sys.exit(f"oracle self-check failed: n = {n}: determinant root lambda^2 = {found[0]:.6f}, "
                         f"Rayleigh-Ritz {ritz:.6f}")
        for s, l2 in enumerate(found):
            modes.append({"n": n, "s": s, "lambda2": l2})
    modes.sort(key=lambda m: m["lambda2"])
    print(json.dumps({"solid_clamped_lambda2": solid, "ratio": a.ratio, "nu": a.nu, "inner": a.inner,
                      "outer": a.outer, "modes": modes}, indent=1))


if __name__ == "__main__":
    main()
