#!/usr/bin/python3
"""Independent reader of what Chromium made of a pdrig report.

usage: inspect_report.py DOM.html SCREENSHOT.png

DOM.html is `chromium --dump-dom` output (the DOM after parsing and layout), read
with Python's html.parser; SCREENSHOT.png is decoded with zlib (PNG, 8-bit RGB or
RGBA, filters 0-4 as in the PNG specification, section 9; numpy for the arithmetic). Prints one JSON object:
  figures: {id: {series: {name: points}, legend: [names], markers: [labels]}}
  png: {width, height, nonwhite_fraction, pixel_std, distinct_colours, red_pixels, blue_pixels}
'points' counts the M/L commands of the series' path.
"""
import json
import re
import struct
import sys
import zlib

import numpy
from html.parser import HTMLParser


class Dom(HTMLParser):
    def __init__(self):
        super().__init__()
        self.figures = {}
        self.svg_id = None
        self.series = None
        self.depth = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = (a.get("class") or "").split()
        if tag == "svg" and "figure" in classes:
            self.svg_id = a.get("id")
            self.figures[self.svg_id] = {"series": {}, "legend": [], "markers": []}
            return
        if self.svg_id is None:
            return
        fig = self.figures[self.svg_id]
        if tag == "g" and "series" in classes:
            self.series = a.get("data-series")
            fig["series"][self.series] = 0
        elif tag == "g" and "legend-entry" in classes:
            fig["legend"].append(a.get("data-series"))
        elif tag == "line" and "marker-line" in classes:
            fig["markers"].append(a.get("data-label"))
        elif tag == "path" and self.series is not None:
            fig["series"][self.series] += len(re.findall(r"[ML]", a.get("d") or ""))

    def handle_endtag(self, tag):
        if tag == "svg":
            self.svg_id = None
        if tag == "g":
            self.series = None


def png_pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG file")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise SystemExit(f"{path}: unsupported PNG (depth {depth}, colour type {ctype})")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = numpy.frombuffer(zlib.decompress(idat), dtype=numpy.uint8).reshape(height, stride_of(width, bpp) + 1)
    stride = width * bpp
    out = numpy.zeros((height, stride), dtype=numpy.uint8)
    prev = numpy.zeros(stride, dtype=numpy.int64)
    for y in range(height):
        f = raw[y, 0]
        line = raw[y, 1:].astype(numpy.int64)
        if f == 1:  # Sub: running sum per channel
            line = numpy.cumsum(line.reshape(width, bpp), axis=0).reshape(stride) % 256
        elif f == 2:  # Up
            line = (line + prev) % 256
        elif f in (3, 4):  # Average, Paeth: sequential within the row
            cur = [0] * stride
            lst, prv = line.tolist(), prev.tolist()
            for i in range(stride):
                left = cur[i - bpp] if i >= bpp else 0
                up = prv[i]
                if f == 3:
                    cur[i] = (lst[i] + (left + up) // 2) & 255
                else:
                    ul = prv[i - bpp] if i >= bpp else 0
                    p = left + up - ul
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - ul)
                    pr = left if pa <= pb and pa <= pc else (up if pb <= pc else ul)
                    cur[i] = (lst[i] + pr) & 255
            line = numpy.array(cur, dtype=numpy.int64)
        out[y] = line
        prev = line
    return out.reshape(height, width, bpp)[:, :, :3].astype(numpy.int64)


def stride_of(width, bpp):
    return width * bpp


def png_summary(path):
    px = png_pixels(path)
    r, g, b = px[:, :, 0], px[:, :, 1], px[:, :, 2]
    height, width = r.shape
    colours = numpy.unique(r * 65536 + g * 256 + b).size
    return {"width": int(width), "height": int(height),
            "nonwhite_fraction": float(((r < 240) | (g < 240) | (b < 240)).mean()),
            "pixel_std": float(px.std()),
            "distinct_colours": int(colours),
            # the simulated series' red (#c0392b) and the measured series' blue (#1f4e9c)
            "red_pixels": int(((r > 150) & (g < 110) & (b < 110)).sum()),
            "blue_pixels": int(((b > 120) & (r < 90) & (g < 120)).sum())}


def main():
    dom = Dom()
    dom.feed(open(sys.argv[1], encoding="utf-8").read())
    print(json.dumps({"figures": dom.figures, "png": png_summary(sys.argv[2])}))


if __name__ == "__main__":
    main()
