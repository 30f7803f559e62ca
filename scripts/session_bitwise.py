#!/usr/bin/python3
"""Bitwise comparison of two HDF5 sessions (a "behaviour unchanged" check).

usage: /usr/bin/python3 scripts/session_bitwise.py [--allow-added-attributes] A.h5 B.h5

Every group and dataset must exist in both files; datasets must match in shape, dtype and
every byte of their data; attributes must match in value except those naming when or by which
build a file was written (VOLATILE below), which differ between any two runs.
--allow-added-attributes: B (the newer build's file) may carry attributes A lacks (a figure
the newer build adds, e.g. the runs' gamma_* of docs/sim-case.md); they are listed by name and
not counted as differences. Everything A has must still be in B, bit for bit.
Exit status 0 when equal, 1 with one line per difference otherwise.
"""
import sys

import h5py
import numpy as np

# Attributes that record the writing run (when, by which build, how long it took), not
# the simulated data: wall-clock times and the wall_time_* timings of /simulation.
VOLATILE = {"created_utc", "software_version", "written_utc", "t0_utc_ns", "start_utc", "start_utc_ns"}


def volatile(key):
    return key in VOLATILE or key.startswith("wall_time_")


def items(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj))
    out["/"] = f
    return out


def same_attr(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def main(path_a, path_b, allow_added=False):
    diffs, checked, skipped, added = [], 0, set(), set()
    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        ia, ib = items(fa), items(fb)
        for name in sorted(set(ia) ^ set(ib)):
            diffs.append(f"{name}: only in {path_a if name in ia else path_b}")
        for name in sorted(set(ia) & set(ib)):
            a, b = ia[name], ib[name]
            if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
                diffs.append(f"{name}: dataset in one file, group in the other")
                continue
            if isinstance(a, h5py.Dataset):
                checked += 1
                if a.shape != b.shape or a.dtype != b.dtype:
                    diffs.append(f"{name}: shape/dtype {a.shape} {a.dtype} vs {b.shape} {b.dtype}")
                elif np.asarray(a[()]).tobytes() != np.asarray(b[()]).tobytes():
                    diffs.append(f"{name}: data differ")
            for key in sorted(set(a.attrs) | set(b.attrs)):
                if volatile(key):
                    skipped.add(key)
                elif allow_added and key not in a.attrs:
                    added.add(key)
                elif key not in a.attrs or key not in b.attrs:
                    diffs.append(f"{name}@{key}: attribute in one file only")
                elif not same_attr(a.attrs[key], b.attrs[key]):
                    diffs.append(f"{name}@{key}: {a.attrs[key]!r} vs {b.attrs[key]!r}")
    for d in diffs:
        print(d)
    if added:
        print(f"attributes only in {path_b} (added, not compared): {', '.join(sorted(added))}")
    print(f"{checked} datasets compared, attributes not compared: {', '.join(sorted(skipped)) or 'none'}; "
          f"{'EQUAL' if not diffs else f'{len(diffs)} difference(s)'}")
    return 0 if not diffs else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    allow = "--allow-added-attributes" in args
    args = [a for a in args if a != "--allow-added-attributes"]
    if len(args) != 2 or any(a.startswith("-") for a in args):
        sys.exit(__doc__)
    sys.exit(main(args[0], args[1], allow))
