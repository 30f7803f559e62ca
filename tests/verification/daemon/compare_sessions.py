"""Independent oracle for the daemon round trip (h5py + numpy, no pdrig code).

usage: compare_sessions.py ORIGINAL.h5 RECORDED.h5 [--prefix] [--expect-complete 0|1]

Checks that every sensor's samples in RECORDED equal ORIGINAL's bit for bit (float32
compared as uint32), all of them or, with --prefix (a file cut by kill -9), the first
rows; that every run of RECORDED has the metadata of the original run with the same
index (label, speed, filling rate, material, diameter, first sample, start time) and
the same sample count (a cut file's last run may be shorter, ending at the last row).
Prints "ok <rows>" or the first difference and exits 1.
"""
import math
import sys

import h5py
import numpy as np


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def main():
    args = sys.argv[1:]
    prefix = "--prefix" in args
    expect = None
    if "--expect-complete" in args:
        expect = int(args[args.index("--expect-complete") + 1])
    orig_path, rec_path = [a for a in args if not a.startswith("--") and not a.isdigit()][:2]
    with h5py.File(orig_path, "r") as o, h5py.File(rec_path, "r") as r:
        if expect is not None and int(r.attrs.get("complete", 0)) != expect:
            fail("complete = %s, expected %d" % (r.attrs.get("complete"), expect))
        rows = {}
        for sid in o["sensors"]:
            a = o["sensors"][sid]["acceleration"][:]
            if sid not in r["sensors"]:
                fail("sensor %s missing" % sid)
            b = r["sensors"][sid]["acceleration"][:]
            if prefix:
                if b.shape[0] > a.shape[0] or b.shape[1] != a.shape[1]:
                    fail("%s: shape %s is not a prefix of %s" % (sid, b.shape, a.shape))
                a = a[: b.shape[0]]
            elif a.shape != b.shape:
                fail("%s: shape %s != %s" % (sid, b.shape, a.shape))
            diff = np.nonzero(a.view(np.uint32) != b.view(np.uint32))
            if len(diff[0]):
                k = diff[0][0]
                fail("%s: row %d differs: %r vs %r" % (sid, k, b[k], a[k]))
            if r["sensors"][sid].attrs["sample_rate_hz"] != o["sensors"][sid].attrs["sample_rate_hz"]:
                fail("%s: sample rate differs" % sid)
            rows[sid] = b.shape[0]
        oruns = [o["runs"][n].attrs for n in sorted(o["runs"])]
        rruns = [r["runs"][n].attrs for n in sorted(r["runs"])]
        if len(rruns) > len(oruns) or (not prefix and len(rruns) != len(oruns)):
            fail("%d runs recorded, original has %d" % (len(rruns), len(oruns)))
        for i, (x, y) in enumerate(zip(rruns, oruns)):
            for key in ("label", "sensor_id", "speed_rpm", "filling_rate", "particle_material",
                        "particle_diameter_m", "first_sample", "start_utc_ns"):
                if not same(x[key], y[key]):
                    fail("run %d: %s = %r, original %r" % (i, key, x[key], y[key]))
            n = int(x["sample_count"])
            last = i == len(rruns) - 1
            if n != int(y["sample_count"]):
                if not (prefix and last and int(x["first_sample"]) + n == rows[x["sensor_id"]]):
                    fail("run %d: sample_count %d, original %d" % (i, n, int(y["sample_count"])))
        print("ok %s" % " ".join("%s=%d" % kv for kv in sorted(rows.items())))


main()
