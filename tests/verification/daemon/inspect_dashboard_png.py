"""Pixels of a dashboard screenshot (PNG decoded with zlib by the report test's reader).

usage: inspect_dashboard_png.py SCREENSHOT.png X Y W H

Prints JSON: inside the box (CSS pixels = device pixels at scale 1) the number of
pixels of the simulated series' red (#c0392b) and of the measured series' blue
(#1f4e9c), and outside it the red ones (the overlay is in the PSD plot, not elsewhere).
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "report"))
from inspect_report import png_pixels  # noqa: E402


def main():
    px = png_pixels(sys.argv[1])
    x, y, w, h = (int(round(float(v))) for v in sys.argv[2:6])
    r, g, b = px[:, :, 0], px[:, :, 1], px[:, :, 2]
    red = (r > 150) & (g < 110) & (b < 110)
    blue = (b > 120) & (r < 90) & (g < 120)
    inside = red[y:y + h, x:x + w]
    print(json.dumps({"width": int(px.shape[1]), "height": int(px.shape[0]),
                      "red_in_plot": int(inside.sum()), "blue_in_plot": int(blue[y:y + h, x:x + w].sum()),
                      "red_total": int(red.sum())}))


if __name__ == "__main__":
    main()
