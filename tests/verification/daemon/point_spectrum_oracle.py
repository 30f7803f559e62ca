"""Independent oracle for GET /api/sim/point (h5py + scipy, no pdrig code).

usage: point_spectrum_oracle.py POINT.h5 NPERSEG

Reads the one run of a point file of the live twin's point store as
docs/recording-format.md describes it, and prints JSON with what the daemon must
answer, computed as docs/live-twin.md defines it: scipy.signal.welch(x, fs, 'hann',
nperseg, nperseg // 2, detrend='constant', scaling='density') per axis, the amplitude
spectrum sqrt(2 P_spectrum) (sqrt(P) at DC and Nyquist; the 1/S1^2 scaling of the
spectrum-scaled Welch already takes out the window's coherent gain), and the RMS of x - mean(x) per axis and their vector sum.
"""
import json
import sys

import h5py
import numpy as np
from scipy import signal


def main(path, nperseg):
    with h5py.File(path, "r") as f:
        run = f["runs/run_0000"]
        sid = run.attrs["sensor_id"]
        sid = sid.decode() if isinstance(sid, bytes) else str(sid)
        first = int(run.attrs["first_sample"])
        count = int(run.attrs["sample_count"])
        g = f["sensors/" + sid]
        fs = float(g.attrs["sample_rate_hz"])
        data = np.asarray(g["acceleration"][first:first + count, :], dtype=np.float64)
        axes = g.attrs["axes"]
        axes = axes.decode() if isinstance(axes, bytes) else str(axes)
        axes = axes.split(",")
    out = {"sample_rate_hz": fs, "rms": {}, "psd": {}, "amplitude": {}}
    vec = 0.0
    for a, name in enumerate(axes):
        x = data[:, a]
        freq, p = signal.welch(x, fs, "hann", nperseg, nperseg // 2, detrend="constant", scaling="density")
        _, ps = signal.welch(x, fs, "hann", nperseg, nperseg // 2, detrend="constant", scaling="spectrum")
        amp = np.sqrt(2 * ps)
        amp[0] = np.sqrt(ps[0])
        if nperseg % 2 == 0:
            amp[-1] = np.sqrt(ps[-1])
        out["psd"][name] = p.tolist()
        out["amplitude"][name] = amp.tolist()
        r = float(np.sqrt(np.mean((x - x.mean()) ** 2)))
        out["rms"][name] = r
        vec += r * r
    out["rms"]["vector"] = float(np.sqrt(vec))
    out["frequency_hz"] = freq.tolist()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
