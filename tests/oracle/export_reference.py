"""Reads pdrig export output with other tools' readers and compares it with the
session it came from (h5py, docs/recording-format.md):
  mat5  FILE.mat SESSION.h5   scipy.io.loadmat
  mat73 FILE.mat SESSION.h5   h5py (MAT v7.3 is HDF5; MATLAB's column-major arrays
                              appear transposed)
  wav   DIR SESSION.h5        scipy.io.wavfile
  csv   DIR SESSION.h5        Python float() rounded to float32 by numpy
  sessions A.h5 B.h5         B holds A's runs (label, sensor, speed, filling rate,
                              rate, unit, axes) with the same samples bit for bit
  psd   NPERSEG SESSION.h5 RUN_INDEX AXIS FREQ_AND_VALUES.json
                              scipy.signal.welch (Hann, 50 %, constant detrend)
Prints JSON: runs found, samples compared, samples that differ bit for bit, problems.
"""
import csv
import json
import os
import sys

import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def session_runs(path):
    with h5py.File(path, "r") as f:
        out = []
        for i, k in enumerate(sorted(f["runs"].keys())):
            a = f["runs"][k].attrs
            s = f["sensors"][text(a["sensor_id"])]
            first, n = int(a["first_sample"]), int(a["sample_count"])
            out.append({"index": i, "label": text(a["label"]), "sensor": text(a["sensor_id"]),
                        "speed_rpm": float(a["speed_rpm"]), "filling_rate": float(a["filling_rate"]),
                        "fs": float(s.attrs["sample_rate_hz"]), "unit": text(s.attrs["unit"]),
                        "axes": text(s.attrs["axes"]).split(","),
                        "x": s["acceleration"][first:first + n]})
        return out, len(f["sensors"])


def same_float(a, b):
    return float(a) == float(b) or (np.isnan(a) and np.isnan(b))


def report():
    return {"runs": 0, "compared": 0, "differing": 0, "problems": []}


def compare(r, got, want, name):
    got = np.asarray(got)
    if got.shape != want.shape:
        r["problems"].append(f"{name}: shape {got.shape} != {want.shape}")
        return
    r["compared"] += want.size
    r["differing"] += int((got.astype(np.float32).view(np.uint32) != want.view(np.uint32)).sum()
                          if got.dtype != np.float64 else (got != want.astype(np.float64)).sum())


def mat5(path, session):
    import scipy.io
    m = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=True)
    runs, _ = session_runs(session)
    r = report()
    for run in runs:
        name = "run_%04d" % run["index"]
        if name not in m:
            continue
        s = m[name][0, 0]
        r["runs"] += 1
        if str(s["label"][0]) != run["label"]:
            r["problems"].append(f"{name} label {s['label']}")
        if not same_float(s["speed_rpm"][0, 0], run["speed_rpm"]) or \
           not same_float(s["filling_rate"][0, 0], run["filling_rate"]):
            r["problems"].append(f"{name} speed/fill")
        if s["acceleration"].dtype != np.float32:
            r["problems"].append(f"{name} acceleration dtype {s['acceleration'].dtype}")
        compare(r, s["acceleration"], run["x"], name)
    return r


def mat73(path, session):
    runs, _ = session_runs(session)
    r = report()
    with h5py.File(path, "r") as f:
        for run in runs:
            name = "run_%04d" % run["index"]
            if name not in f:
                continue
            g = f[name]
            r["runs"] += 1
            acc = g["acceleration"][...].T  # MATLAB column-major: stored [axes, frames]
            if acc.dtype != np.float32:
                r["problems"].append(f"{name} acceleration dtype {acc.dtype}")
            compare(r, acc, run["x"], name)
            label = "".join(chr(c) for c in g["label"][...].ravel())
            if label != run["label"]:
                r["problems"].append(f"{name} label {label!r}")
            if not same_float(g["speed_rpm"][...].ravel()[0], run["speed_rpm"]):
                r["problems"].append(f"{name} speed_rpm")
            if "frequency_hz" in g:
                r["spectra_bins"] = int(g["frequency_hz"].size)
    return r


def stem(run, n_sensors):
    s = "".join("pct" if c == "%" else (c if c.isalnum() or c in "-_." else "_") for c in run["label"])
    return s + ("." + run["sensor"] if n_sensors > 1 else "")


def wav(folder, session):
    import scipy.io.wavfile
    runs, n_sensors = session_runs(session)
    r = report()
    for run in runs:
        p = os.path.join(folder, stem(run, n_sensors) + ".wav")
        if not os.path.exists(p):
            continue
        rate, data = scipy.io.wavfile.read(p)
        r["runs"] += 1
        if rate != run["fs"]:
            r["problems"].append(f"{p}: rate {rate}")
        if data.dtype != np.float32:
            r["problems"].append(f"{p}: dtype {data.dtype}")
        compare(r, data.reshape(len(data), -1), run["x"], p)
    return r


def csv_dir(folder, session):
    runs, n_sensors = session_runs(session)
    r = report()
    for run in runs:
        p = os.path.join(folder, stem(run, n_sensors) + ".csv")
        if not os.path.exists(p):
            continue
        with open(p, newline="") as f:
            rows = [row for row in csv.reader(f) if row and not row[0].startswith("#")]
        r["runs"] += 1
        if rows[0] != ["time_s"] + run["axes"]:
            r["problems"].append(f"{p}: header {rows[0]}")
        body = rows[1:]
        vals = np.array([[float(v) for v in row[1:]] for row in body], dtype=np.float32)
        compare(r, vals, run["x"], p)
        t = np.array([float(row[0]) for row in body])
        if len(t) > 1 and abs((t[1] - t[0]) * run["fs"] - 1) > 1e-12:
            r["problems"].append(f"{p}: time step {t[1] - t[0]}")
    return r


def psd(nperseg, session, index, axis, values_json):
    import scipy.signal
    runs, _ = session_runs(session)
    run = runs[int(index)]
    x = run["x"][:, run["axes"].index(axis)].astype(np.float64)
    f, p = scipy.signal.welch(x, fs=run["fs"], window="hann", nperseg=int(nperseg),
                              noverlap=int(nperseg) // 2, detrend="constant")
    got = json.load(open(values_json))
    fg, pg = np.array(got["frequency_hz"]), np.array(got["values"])
    return {"bins": len(f), "got_bins": len(fg),
            "max_freq_error_hz": float(np.abs(fg - f).max()) if len(fg) == len(f) else None,
            "max_rel_error": float((np.abs(pg - p) / np.abs(p).max()).max()) if len(pg) == len(p) else None}


def sessions(a, b):
    ra, _ = session_runs(a)
    rb, _ = session_runs(b)
    r = report()
    if len(ra) != len(rb):
        r["problems"].append(f"{len(rb)} runs, expected {len(ra)}")
        return r
    for x, y in zip(ra, rb):
        r["runs"] += 1
        for key in ("label", "sensor", "speed_rpm", "filling_rate", "fs", "unit", "axes"):
            if not (x[key] == y[key] or (isinstance(x[key], float) and np.isnan(x[key]) and np.isnan(y[key]))):
                r["problems"].append(f"run {x['index']} {key}: {y[key]!r} != {x[key]!r}")
        compare(r, y["x"], x["x"], x["label"])
    return r


if __name__ == "__main__":
    mode = sys.argv[1]
    fn = {"mat5": mat5, "mat73": mat73, "wav": wav, "csv": csv_dir, "psd": psd, "sessions": sessions}[mode]
    print(json.dumps(fn(*sys.argv[2:])))
