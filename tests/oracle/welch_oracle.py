#!/usr/bin/python3
"""Reference spectra and windows from scipy for tests/verification/analysis.

Run by /usr/bin/python3 (Debian's numpy and scipy 1.10). Three commands:

  welch   --samples F --axes A --fs FS --cases C --out O
      F: float32 little-endian samples, interleaved frame by frame (A per frame).
      C: text, one case per line: "window detrend scaling average nperseg noverlap"
         (window rectangular|hann|hamming|blackman|flattop, detrend none|constant|linear).
      O: for each case in order: int64 nbins, int64 n_axes, float64 frequency[nbins],
         float64 value[n_axes][nbins] from scipy.signal.welch(x, fs, window, nperseg,
         noverlap, detrend, return_onesided=True, scaling, axis=-1, average).
      The float32 samples are widened to float64 first: scipy on float32 input computes
      in single precision (complex64), and we check the double-precision definition.
  windows --cases C --out O
      C: "window n" per line; O: float64 scipy.signal.get_window(window, n) (fftbins).
  csv     --csv PATH --out O
      Parses an ADI CbM "*.Wfm.csv" (t; x; y; z with ';', CRLF, trailing spaces, first row
      carrying three extra fields) independently of the C++ loader: O gets float32 x,y,z.
"""

import argparse
import sys

import numpy as np
import scipy
import scipy.signal


def scipy_window_name(name):
    return "boxcar" if name == "rectangular" else name


def cmd_welch(a):
    x32 = np.fromfile(a.samples, dtype="<f4")
    if x32.size % a.axes:
        sys.exit(f"{a.samples}: {x32.size} values, not a multiple of {a.axes} axes")
    x = x32.reshape(-1, a.axes).T.astype(np.float64)
    with open(a.cases) as f, open(a.out, "wb") as out:
        for line in f:
            if not line.strip():
                continue
            window, detrend, scaling, average, nperseg, noverlap = line.split()
            nperseg, noverlap = int(nperseg), int(noverlap)
            if nperseg > x.shape[1]:
                sys.exit(f"case '{line.strip()}': nperseg > {x.shape[1]} samples")
            freq, p = scipy.signal.welch(
                x, fs=a.fs, window=scipy_window_name(window), nperseg=nperseg,
                noverlap=noverlap, detrend=False if detrend == "none" else detrend,
                return_onesided=True, scaling=scaling, axis=-1, average=average)
            p = np.atleast_2d(p)
            np.array([freq.size, p.shape[0]], dtype="<i8").tofile(out)
            freq.astype("<f8").tofile(out)
            np.ascontiguousarray(p, dtype="<f8").tofile(out)


def cmd_windows(a):
    with open(a.cases) as f, open(a.out, "wb") as out:
        for line in f:
            if not line.strip():
                continue
            name, n = line.split()
            w = scipy.signal.get_window(scipy_window_name(name), int(n))
            w.astype("<f8").tofile(out)


def cmd_csv(a):
    rows = []
    with open(a.csv, "rb") as f:
        for i, raw in enumerate(f):
            fields = raw.decode("ascii").strip().split(";")
            if len(fields) < 4:
                sys.exit(f"{a.csv}:{i + 1}: {len(fields)} fields, expected >= 4")
            rows.append([float(v) for v in fields[1:4]])
    np.asarray(rows, dtype="<f4").tofile(a.out)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("welch")
    w.add_argument("--samples", required=True)
    w.add_argument("--axes", type=int, required=True)
    w.add_argument("--fs", type=float, required=True)
    w.add_argument("--cases", required=True)
    w.add_argument("--out", required=True)
    v = sub.add_parser("windows")
    v.add_argument("--cases", required=True)
    v.add_argument("--out", required=True)
    c = sub.add_parser("csv")
    c.add_argument("--csv", required=True)
    c.add_argument("--out", required=True)
    a = ap.parse_args()
    if scipy.__version__.split(".")[:2] != ["1", "10"]:
        print(f"note: scipy {scipy.__version__}, definitions checked against 1.10",
              file=sys.stderr)
    {"welch": cmd_welch, "windows": cmd_windows, "csv": cmd_csv}[a.cmd](a)


if __name__ == "__main__":
    main()
