"""Checks a pdrig session's sensors against the columns of the CSV they came from.

Independent of pdrig: h5py reads the session as docs/recording-format.md describes it,
Python's csv module and float() read the text, numpy rounds each value to float32 the
way an IEEE single stores it. Prints JSON: per sensor its axes, attributes, row count
and the number of samples that differ bit for bit from the CSV column.
Usage: /usr/bin/python3 session_vs_csv.py SESSION.h5 FILE.csv SENSOR=COL,COL[,COL] ...
(COL: header names of FILE.csv)
"""
import csv
import json
import sys

import h5py
import numpy as np


def plain(v):
    """JSON-safe attribute value: text, number, or None for NaN."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, str):
        return v
    v = v.item()
    return None if isinstance(v, float) and v != v else v


def main(session, text, groups):
    with open(text, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {name: np.array([float(r[i]) for r in body], dtype=np.float32)
            for i, name in enumerate(header)}
    out = {"sensors": {}}
    with h5py.File(session, "r") as h:
        out["sensor_ids"] = sorted(h["sensors"].keys())
        out["runs"] = [{k: plain(v) for k, v in h["runs"][n].attrs.items()}
                       for n in sorted(h["runs"].keys())]
        for spec in groups:
            sid, names = spec.split("=")
            names = names.split(",")
            g = h["sensors"][sid]
            data = g["acceleration"][...]
            want = np.stack([cols[n] for n in names], axis=1)
            same_shape = data.shape == want.shape
            differ = int((data.view(np.uint32) != want.view(np.uint32)).sum()) if same_shape else -1
            attrs = {k: plain(v) for k, v in g.attrs.items()}
            out["sensors"][sid] = {"shape": list(data.shape), "differing_samples": differ,
                                   "axes": attrs["axes"], "axis_mapping": attrs["axis_mapping"],
                                   "sample_rate_hz": attrs["sample_rate_hz"]}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
