#!/usr/bin/python3
"""Figures of pdrig bed-response files for docs/bed-response.md: one CSV row per point, the
change of M(f) from one stiffness scale to the next, and an SVG plot.

For each point (speed, fill, direction, stiffness scale) of the files given:
  bed_kg            bed mass (load scale applied) [kg]
  peak_hz           frequency of the largest -Im M (the bed's most dissipative line) [Hz]
  peak_neg_im_kg    -Im M there [kg]
  m_low_kg          Re M at the lowest line [kg] (tends to the bed mass for a rigid bed)
  wall_w            power the shaking walls put in (walls' work / record) [W]
  spectral_w        the same from M(f): sum of -|a_k|^2 Im M_k / (2 w_k) [W]
  dissipated_w      the DEM's dissipation book over the record [W]
  residual_pct      energy-balance residual, % of the dissipated energy
  coherence_min     lowest coherence over the lines of the band
  wall_s            wall time of the point [s]
Then, per (speed, fill, direction), the change of M(f) between successive scales:
  rms |M_s - M_next| / bed mass over the lines up to 3.2 kHz (the mesh harmonics to the
  6.4 kHz output's Nyquist frequency) and up to 12 kHz (the FE body's modes at 6-8 kHz).
Then, where one scale has points at several DEM steps (scripts/step_convergence.sh: one
settled state, the record at dt_s = the settling step / record_step_divisor), each step
against the finest: the same rms change of M(f), and the change of the walls' power and of
the book's dissipation, % of the finest step's.

With --spectra OUT.csv, every point's M(f) and coherence in one long CSV (4 digits).

usage: /usr/bin/python3 scripts/bed_response_table.py FILE.h5 [...] [--svg OUT.svg --plot RPM,FILL,DIR]
                                                      [--spectra OUT.csv]
"""
import math
import sys

import h5py
import numpy as np


def points(files):
    out = []
    for name in files:
        with h5py.File(name, "r") as f:
            for key in sorted(k for k in f if k.startswith("point_")):
                g = f[key]
                a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
                e = dict(g["energy_balance"].attrs)
                p = dict(a)
                p["file"] = name
                p["f"] = g["frequency_hz"][()]
                p["m"] = g["effective_mass_real_kg"][()] + 1j * g["effective_mass_imag_kg"][()]
                p["coh"] = g["coherence"][()]
                p["energy"] = e
                p["fill_pct"] = round(100 * a["filling_rate"]) if "filling_rate" in a else -1
                out.append(p)
    return out


def row(p):
    neg = -p["m"].imag
    k = int(np.argmax(neg))
    e = p["energy"]
    return {"scale": p["stiffness_scale"], "dt_over_tr": p["dt_s"] / p["rayleigh_time_s"], "record_s": p["record_s"], "rpm": p["speed_rpm"], "fill_pct": p["fill_pct"], "direction": p["direction"],
            "bed_kg": p["bed_mass_kg"], "peak_hz": p["f"][k], "peak_neg_im_kg": neg[k], "m_low_kg": p["m"][0].real,
            "wall_w": p["wall_power_w"], "spectral_w": p["spectral_power_w"], "dissipated_w": p["dissipated_power_w"],
            "residual_pct": 100 * e["residual_fraction"], "coherence_min": float(np.min(p["coh"])),
            "wall_s": p["wall_time_s"]}


def fmt(v):
    return "%.4g" % v if isinstance(v, float) else str(v)


def svg(pts, which, out):
    rpm, fill, direction = which
    sel = [p for p in pts if p["speed_rpm"] == rpm and p["fill_pct"] == fill and p["direction"] == direction]
    # the record (short or full) with the most scales at this point
    records = sorted({p["record_s"] for p in sel}, key=lambda r: -sum(1 for p in sel if p["record_s"] == r))
    sel = sorted([p for p in sel if p["record_s"] == records[0]], key=lambda p: p["stiffness_scale"]) if sel else []
    W, H, L, B = 720, 300, 60, 40
    colours = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"]
    s = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">' % (W, 2 * H)]
    # Panel 1: -Im M(f) [kg], log frequency.
    fmin, fmax = 40.0, 12000.0
    ymax = max(float(np.max(-p["m"].imag)) for p in sel) * 1.1 if sel else 1
    X = lambda f: L + (W - L - 20) * (math.log10(f) - math.log10(fmin)) / (math.log10(fmax) - math.log10(fmin))
    Y = lambda v: H - B - (H - B - 30) * max(0.0, v) / ymax
    s.append('<text x="%d" y="18">-Im M(f) [kg], %g rpm, %d %%, %s (paper slice, load x 22.4; %g s record)</text>' % (
        L, rpm, fill, direction, sel[0]["record_s"] if sel else 0))
    s.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, H - B, W - 20, H - B))
    s.append('<line x1="%d" y1="30" x2="%d" y2="%d" stroke="black"/>' % (L, L, H - B))
    for f in [50, 100, 200, 500, 1000, 2000, 5000, 10000]:
        s.append('<text x="%.1f" y="%d" text-anchor="middle">%g</text>' % (X(f), H - B + 14, f))
    s.append('<text x="%d" y="%d" text-anchor="middle">frequency [Hz]</text>' % ((L + W) // 2, H - 8))
    for v in np.linspace(0, ymax, 5):
        s.append('<text x="%d" y="%.1f" text-anchor="end">%.2g</text>' % (L - 4, Y(v) + 4, v))
    s.append('<line x1="%.1f" y1="30" x2="%.1f" y2="%d" stroke="grey" stroke-dasharray="4"/>' % (X(3200), X(3200), H - B))
    for i, p in enumerate(sel):
        pts_txt = " ".join("%.1f,%.1f" % (X(f), Y(-m.imag)) for f, m in zip(p["f"], p["m"]) if fmin <= f <= fmax)
        c = colours[i % len(colours)]
        s.append('<polyline fill="none" stroke="%s" points="%s"/>' % (c, pts_txt))
        s.append('<text x="%d" y="%d" fill="%s">E x %g</text>' % (W - 120, 40 + 14 * i, c, p["stiffness_scale"]))
    # Panel 2: peak frequency against the scale, every (speed, fill, direction), log-log.
    y0 = H
    groups = {}
    for p in pts:
        groups.setdefault((p["speed_rpm"], p["fill_pct"], p["direction"], p["record_s"]), []).append(row(p))
    smin, smax = 1e-3, 1.0
    peaks = [r["peak_hz"] for g in groups.values() for r in g]
    # the slope-1/3 reference lines end at scale 1: keep them inside the panel
    peaks += [min(r["peak_hz"] for r in g if r["scale"] == min(x["scale"] for x in g)) * (smax / min(x["scale"] for x in g)) ** (1 / 3)
              for g in groups.values()]
    pmin, pmax = (min(peaks) / 1.5, max(peaks) * 1.5) if peaks else (10, 1e4)
    XS = lambda v: L + (W - L - 200) * (math.log10(v) - math.log10(smin)) / (math.log10(smax) - math.log10(smin))
    YS = lambda f: y0 + H - B - (H - B - 30) * (math.log10(f) - math.log10(pmin)) / (math.log10(pmax) - math.log10(pmin))
    s.append('<text x="%d" y="%d">peak frequency of -Im M [Hz] against the stiffness scale (dashed: slope 1/3, Hertz)</text>' % (L, y0 + 18))
    s.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, y0 + H - B, W - 200, y0 + H - B))
    s.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, y0 + 30, L, y0 + H - B))
    for v in [1e-3, 1e-2, 1e-1, 1]:
        s.append('<text x="%.1f" y="%d" text-anchor="middle">%g</text>' % (XS(v), y0 + H - B + 14, v))
    s.append('<text x="%d" y="%d" text-anchor="middle">stiffness scale (E multiplied by)</text>' % ((L + W - 200) // 2, y0 + H - 8))
    for f in [10, 30, 100, 300, 1000, 3000, 10000]:
        if pmin <= f <= pmax:
            s.append('<text x="%d" y="%.1f" text-anchor="end">%g</text>' % (L - 4, YS(f) + 4, f))
    for i, (key, g) in enumerate(sorted(groups.items())):
        g = sorted(g, key=lambda r: r["scale"])
        c = colours[i % len(colours)]
        s.append('<polyline fill="none" stroke="%s" points="%s"/>' % (c, " ".join("%.1f,%.1f" % (XS(r["scale"]), YS(r["peak_hz"])) for r in g)))
        for r in g:
            s.append('<circle cx="%.1f" cy="%.1f" r="3" fill="%s"/>' % (XS(r["scale"]), YS(r["peak_hz"]), c))
        s.append('<text x="%d" y="%d" fill="%s">%g rpm %d %% %s, %g s</text>' % (W - 190, y0 + 40 + 14 * i, c, key[0], key[1], key[2], key[3]))
        ref = g[0]
        s.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" stroke-dasharray="3"/>' % (
            XS(ref["scale"]), YS(ref["peak_hz"]), XS(smax), YS(ref["peak_hz"] * (smax / ref["scale"]) ** (1 / 3)), c))
    s.append("</svg>")
    with open(out, "w") as f:
        f.write("\n".join(s) + "\n")


def main(argv):
    files, svg_out, which, spectra = [], None, None, None
    i = 0
    while i < len(argv):
        if argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        if argv[i] == "--svg":
            svg_out = argv[i + 1]
            i += 2
        elif argv[i] == "--spectra":
            spectra = argv[i + 1]
            i += 2
        elif argv[i] == "--plot":
            r, fl, d = argv[i + 1].split(",")
            which = (float(r), int(fl), d)
            i += 2
        else:
            files.append(argv[i])
            i += 1
    pts = points(files)
    rows = sorted((row(p) for p in pts), key=lambda r: (r["record_s"], r["rpm"], r["fill_pct"], r["direction"], r["scale"]))
    if rows:
        print(",".join(rows[0].keys()))
        for r in rows:
            print(",".join(fmt(v) for v in r.values()))
    print()
    print("record_s,rpm,fill_pct,direction,scale,next_scale,change_to_3200hz_pct,change_to_12000hz_pct")
    groups = {}
    for p in pts:
        groups.setdefault((p["record_s"], p["speed_rpm"], p["fill_pct"], p["direction"]), []).append(p)
    for key, g in sorted(groups.items()):
        g = sorted(g, key=lambda p: p["stiffness_scale"])
        for a, b in zip(g, g[1:]):
            if a["stiffness_scale"] == b["stiffness_scale"]:
                continue  # the same scale at another step: the step table below
            if len(a["f"]) != len(b["f"]) or not np.allclose(a["f"], b["f"]):
                continue
            d = np.abs(a["m"] - b["m"]) / a["bed_mass_kg"]
            lo = a["f"] <= 3200
            print("%g,%g,%d,%s,%g,%g,%.3g,%.3g" % (key[0], key[1], key[2], key[3], a["stiffness_scale"], b["stiffness_scale"],
                                               100 * math.sqrt(np.mean(d[lo] ** 2)), 100 * math.sqrt(np.mean(d ** 2))))
    steps = {}
    for p in pts:
        steps.setdefault((p["record_s"], p["speed_rpm"], p["fill_pct"], p["direction"], p["stiffness_scale"]), []).append(p)
    steps = {k: sorted(g, key=lambda p: p["dt_s"]) for k, g in steps.items() if len({p["dt_s"] for p in g}) > 1}
    if steps:
        print()
        print("record_s,rpm,fill_pct,direction,scale,dt_over_tr,finest_dt_over_tr,m_change_to_3200hz_pct,"
              "m_change_to_12000hz_pct,wall_power_change_pct,dissipated_change_pct")
    for key, g in sorted(steps.items()):
        fine = g[0]
        for a in g[1:]:
            if len(a["f"]) != len(fine["f"]) or not np.allclose(a["f"], fine["f"]):
                continue
            d = np.abs(a["m"] - fine["m"]) / fine["bed_mass_kg"]
            lo = fine["f"] <= 3200
            print("%g,%g,%d,%s,%g,%.3g,%.3g,%.3g,%.3g,%.3g,%.3g" % (
                key[0], key[1], key[2], key[3], key[4], a["dt_s"] / a["rayleigh_time_s"],
                fine["dt_s"] / fine["rayleigh_time_s"], 100 * math.sqrt(np.mean(d[lo] ** 2)), 100 * math.sqrt(np.mean(d ** 2)),
                100 * (a["wall_power_w"] / fine["wall_power_w"] - 1), 100 * (a["dissipated_power_w"] / fine["dissipated_power_w"] - 1)))
    if spectra:
        with open(spectra, "w") as f:
            f.write("scale,rpm,fill_pct,direction,frequency_hz,effective_mass_real_kg,effective_mass_imag_kg,coherence\n")
            for p in sorted(pts, key=lambda p: (p["speed_rpm"], p["fill_pct"], p["direction"], p["stiffness_scale"])):
                for fr, m, c in zip(p["f"], p["m"], p["coh"]):
                    f.write("%g,%g,%d,%s,%g,%.4g,%.4g,%.4g\n" % (p["stiffness_scale"], p["speed_rpm"], p["fill_pct"],
                                                              p["direction"], fr, m.real, m.imag, c))
    if svg_out and which:
        svg(pts, which, svg_out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
