"""Independent reference numbers for `pdrig analyze`, from numpy/scipy/h5py only.

Modes (all print JSON on stdout):
  session FILE.h5 NPERSEG   per run: label, speed, fill, per-axis RMS after mean removal,
                            vector RMS, the 10-1000 Hz band RMS from scipy's Welch PSD,
                            and the full PSD of run 0 (scipy.signal.welch, Hann, 50 %)
  adi FILE.csv              ADI CbM export: ';' separated, CRLF, time column, first row
                            with three extra fields; per-axis count, mean, RMS, rate
  mat FILE VAR...           per variable (column vector): count, mean, RMS
  gfd FILE.csv              header a1..a4; per-column count, mean, RMS
The band integral uses the rule stated in daq/analysis/band_rms.hpp: each bin's
density is constant over [f - df/2, f + df/2] (DC and Nyquist bins doubled and
halved in width), bins cut by a band edge count with the fraction inside.
"""
import json
import sys

import numpy as np
import scipy.io
import scipy.signal


def band_rms(f, p, lo, hi, fs):
    df = f[1] - f[0]
    total = 0.0
    for k, fk in enumerate(f):
        a, b, dens = fk - df / 2, fk + df / 2, p[k]
        if k == 0:
            a, dens = 0.0, 2 * p[k]
        if k == len(f) - 1 and abs(fk - fs / 2) < 1e-9 * fs:  # even nperseg: Nyquist bin
            b, dens = fk, 2 * p[k]
        overlap = max(0.0, min(b, hi) - max(a, lo))
        total += dens * overlap
    return float(np.sqrt(total))


def stats(x):
    x = np.asarray(x, dtype=np.float64)
    return {"count": int(x.size), "mean": float(x.mean()), "rms": float(x.std())}


def session(path, nperseg):
    import h5py
    out = {"runs": []}
    with h5py.File(path, "r") as f:
        for name in sorted(f["runs"].keys()):
            a = f["runs"][name].attrs
            sensor = f["sensors"][a["sensor_id"]]
            fs = float(sensor.attrs["sample_rate_hz"])
            first, n = int(a["first_sample"]), int(a["sample_count"])
            x = sensor["acceleration"][first:first + n].astype(np.float64)
            rms = x.std(axis=0)
            fr, p = scipy.signal.welch(x, fs=fs, window="hann", nperseg=nperseg,
                                       noverlap=nperseg // 2, axis=0)
            run = {"label": a["label"], "speed_rpm": float(a["speed_rpm"]),
                   "filling_rate": float(a["filling_rate"]),
                   "rms": rms.tolist(), "vector_rms": float(np.sqrt((rms ** 2).sum())),
                   "band_10_1000": [band_rms(fr, p[:, i], 10.0, 1000.0, fs) for i in range(x.shape[1])]}
            if not out["runs"]:
                run["psd_frequency_hz"] = fr.tolist()
                run["psd"] = p.T.tolist()
            out["runs"].append(run)
    json.dump(out, sys.stdout)


def adi(path):
    with open(path, newline="") as fh:
        rows = [line.rstrip("\r\n").split(";") for line in fh if line.strip()]
    data = np.array([[float(v) for v in r[:4]] for r in rows])
    t = data[:, 0]
    out = {"rate_hz": float(1.0 / np.median(np.diff(t))),
           "axes": [stats(data[:, i]) for i in (1, 2, 3)]}
    json.dump(out, sys.stdout)


def mat(path, names):
    m = scipy.io.loadmat(path)
    json.dump({"vars": [stats(m[n].ravel()) for n in names]}, sys.stdout)


def gfd(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    json.dump({"columns": [stats(data[:, i]) for i in range(data.shape[1])]}, sys.stdout)


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "session":
        session(sys.argv[2], int(sys.argv[3]))
    elif mode == "adi":
        adi(sys.argv[2])
    elif mode == "mat":
        mat(sys.argv[2], sys.argv[3:])
    elif mode == "gfd":
        gfd(sys.argv[2])
    else:
        sys.exit("unknown mode " + mode)
