"""Checks a report page served by `pdrig serve` against the session it reports, read
independently with h5py: for every speed among the session's runs the page holds the
figures spectra-<rpm>rpm-particles and rms-<rpm>rpm; each rms figure has one marker per
run at that speed, at the run's filling rate; and the lowest marker (smallest RMS) sits
at the filling rate the emulator made best (88 %, stated in the file's description).

Marker positions are printed with 0.1 px over a 0-100 % axis drawn across the plot
frame (526 px), so a filling rate is recovered to 0.05 px = 0.01 %; the tolerance of
0.05 % covers that rounding with margin and is still far below the 2 % spacing of the
sample session's filling rates.

usage: inspect_report_html.py PAGE.html SESSION.h5  -> prints "ok <speeds>" or the failures
"""
import re
import sys

import h5py

page, session = sys.argv[1], sys.argv[2]
html = open(page, encoding="utf-8").read()
failures = []

with h5py.File(session, "r") as f:
    runs = [dict(f["runs"][k].attrs) for k in sorted(f["runs"].keys())]
    description = str(f.attrs["description"])
best_fill = 0.88 if "best at 88 %" in description else None

speeds = sorted({float(r["speed_rpm"]) for r in runs})
figures = re.findall(r'<figure id="fig-([^"]+)"', html)
for rpm in speeds:
    name = "%grpm" % rpm
    for fig in ("spectra-%s-particles" % name, "rms-%s" % name):
        if fig not in figures:
            failures.append("figure %s missing (have %s)" % (fig, figures))
    m = re.search(r'<figure id="fig-rms-%s">(.*?)</figure>' % re.escape(name), html, re.S)
    if not m:
        continue
    fig = m.group(1)
    frame = re.search(r'<clipPath id="rms-%s-clip"><rect x="([0-9.]+)" y="[0-9.]+" width="([0-9.]+)"' % re.escape(name), fig)
    series = re.search(r'<g class="series" data-series="measured"[^>]*>(.*?)</g>', fig, re.S)
    if not frame or not series:
        failures.append("rms-%s: no plot frame or no measured series" % name)
        continue
    x0, width = float(frame.group(1)), float(frame.group(2))
    ticks = dict((t, float(x)) for x, t in re.findall(r'<text class="tick" x="([0-9.]+)" y="[0-9.]+" text-anchor="middle"[^>]*>([^<]+)</text>', fig))
    if abs(ticks.get("0", -1) - x0) > 0.05 or abs(ticks.get("100", -1) - (x0 + width)) > 0.05:
        failures.append("rms-%s: x axis is not 0..100 %% across the frame: %s" % (name, ticks))
        continue
    circles = [(float(x), float(y)) for x, y in re.findall(r'<circle cx="([0-9.]+)" cy="([0-9.]+)"', series.group(1))]
    drawn = sorted(100.0 * (x - x0) / width for x, _ in circles)
    expected = sorted(100.0 * float(r["filling_rate"]) for r in runs if float(r["speed_rpm"]) == rpm)
    if len(drawn) != len(expected) or any(abs(a - b) > 0.05 for a, b in zip(drawn, expected)):
        failures.append("rms-%s: markers at %s %%, runs at %s %%" % (name, drawn, expected))
        continue
    if best_fill is not None:
        lowest = max(circles, key=lambda c: c[1])  # SVG y grows downwards
        at = 100.0 * (lowest[0] - x0) / width
        if abs(at - 100.0 * best_fill) > 0.05:
            failures.append("rms-%s: lowest RMS drawn at %.2f %%, expected %.0f %%" % (name, at, 100 * best_fill))
        if "measured %d %% (best)" % round(100 * best_fill) not in html:
            failures.append("spectra-%s-particles: no 'measured 88 %% (best)' series" % name)

print("\n".join(failures) if failures else "ok " + ",".join("%g" % s for s in speeds))
