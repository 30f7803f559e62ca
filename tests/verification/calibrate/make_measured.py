"""Turns a simulated pdrig session into a stand-in "measured" one for the calibration
tests, with h5py only (docs/recording-format.md): keeps one sensor (the first whose id
contains "bearing-cap", else the first) and its runs, adds white Gaussian measurement
noise of `noise` times each axis' RMS (per run, fixed seed), sets /runs' `count` to the
runs kept, marks the file
source = "measured", and can overwrite run attributes (to build bad input).
Usage: /usr/bin/python3 make_measured.py IN.h5 OUT.h5 [--noise 0.02] [--seed 1]
                                          [--set-run INDEX NAME VALUE ...]
"""
import argparse
import shutil

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--set-run", nargs=3, action="append", default=[], metavar=("INDEX", "NAME", "VALUE"))
    a = ap.parse_args()
    shutil.copyfile(a.input, a.output)
    rng = np.random.default_rng(a.seed)
    with h5py.File(a.output, "r+") as f:
        ids = list(f["sensors"].keys())
        keep = next((s for s in ids if "bearing-cap" in s), ids[0])
        for s in ids:
            if s != keep:
                del f["sensors"][s]
        for name in list(f["runs"].keys()):
            sid = f["runs"][name].attrs["sensor_id"]
            if (sid.decode() if isinstance(sid, bytes) else sid) != keep:
                del f["runs"][name]
        # /runs carries the number of runs (docs/recording-format.md): the ones kept.
        f["runs"].attrs["count"] = np.int64(len(f["runs"].keys()))
        ds = f["sensors"][keep]["acceleration"]
        data = ds[...].astype(np.float64)
        for name in sorted(f["runs"].keys()):
            r = f["runs"][name].attrs
            lo, n = int(r["first_sample"]), int(r["sample_count"])
            block = data[lo:lo + n]
            rms = np.sqrt(np.mean((block - block.mean(axis=0)) ** 2, axis=0))
            block += rng.standard_normal(block.shape) * (a.noise * rms)
        ds[...] = data.astype(np.float32)
        f.attrs["source"] = "measured"
        f.attrs["description"] = "stand-in measured session: a simulation with known parameters plus noise"
        runs = sorted(f["runs"].keys())
        for index, key, value in a.set_run:
            f["runs"][runs[int(index)]].attrs[key] = float(value)


if __name__ == "__main__":
    main()
