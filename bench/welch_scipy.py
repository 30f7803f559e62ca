#!/usr/bin/python3
"""scipy side of bench/welch_bench: times scipy.signal.welch on the same samples.

  welch_scipy.py --samples F --axes A --fs FS --nperseg N --noverlap M --repeat R --out O

F holds float32 samples interleaved frame by frame. They are widened to float64 before
timing (scipy on float32 input computes in single precision; the C++ side computes in
double), and only the welch call is timed; best of R runs. Also times the call on the
float32 array as it is, for reference. Writes the float64 PSD (A x (N/2+1)) of the
double run to O and prints "key=value" lines.
"""

import argparse
import time

import numpy as np
import scipy
import scipy.signal


def best_of(repeat, fn):
    best = float("inf")
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", required=True)
    ap.add_argument("--axes", type=int, required=True)
    ap.add_argument("--fs", type=float, required=True)
    ap.add_argument("--nperseg", type=int, required=True)
    ap.add_argument("--noverlap", type=int, required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    x32 = np.fromfile(a.samples, dtype="<f4").reshape(-1, a.axes).T.copy()
    x64 = x32.astype(np.float64)

    def run(x):
        return scipy.signal.welch(x, fs=a.fs, window="hann", nperseg=a.nperseg,
                                  noverlap=a.noverlap, detrend="constant",
                                  scaling="density", average="mean", axis=-1)

    t64, (_, p64) = best_of(a.repeat, lambda: run(x64))
    t32, _ = best_of(a.repeat, lambda: run(x32))
    np.ascontiguousarray(p64, dtype="<f8").tofile(a.out)
    print(f"scipy_version={scipy.__version__}")
    print(f"numpy_version={np.__version__}")
    print(f"samples={x64.size}")
    print(f"seconds_float64={t64:.6f}")
    print(f"seconds_float32={t32:.6f}")


if __name__ == "__main__":
    main()
