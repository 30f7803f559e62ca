#!/usr/bin/python3
"""Per-point figures of simulated sessions for docs/study.md, one CSV row per point.

For each point (speed, filling rate) of a pdrig sim / sweep session, or of a sweep's point
folder (so a running sweep's finished points can be read before it merges):
  cap_x, cap_y, cap_z   RMS acceleration of the sim-bearing-cap sensor per axis [m/s^2]
  cap_vector            vector RMS of the three axes [m/s^2] (sqrt of the sum of squares)
  cap_change_pct        cap_vector against the fill-0 point of the same source and speed [%]
  centre_vector_xy      vector RMS (x, y) of the sim-gear-centre sensor [m/s^2] (the paper's)
  cap_vector_per_rev    cap_vector over each recorded driver revolution, '/'-separated
  bearing_driver_n, bearing_driven_n
                        RMS of the dynamic radial (x, y) force each bearing puts on its housing
                        [N] (static load removed)
                        (/simulation/run_NNNN/bearing_force_n)
  dissipated_w          the particles' mean dissipated power over the record [W]
  wall_s                the point's wall time, warm-up included [s]
  gamma_radial_rms, gamma_tangential_rms, gamma_axial_rms,
  gamma_radial_peak, gamma_tangential_peak, gamma_axial_peak
                        Gamma by component from the cavity wall (docs/sim-case.md, "Gamma by
                        component"): the RMS (over the record and the wall surface) and the peak of
                        the DEM wall's radial, tangential and axial vibration acceleration in the
                        gear-fixed frame, elastic wall motion included, over the field F (radial,
                        axial) or friction x F (tangential); empty for runs without particles and
                        sessions written before the attributes existed
  gamma_field_m_per_s2  F = omega^2 r_c - |g| [m/s^2], the weakest pressing field of a revolution
  gamma_friction        the particle-wall sliding friction used
RMS as pdrig analyze computes it with config/analysis.json (each axis's mean over the record
removed, detrend "constant"), so cap_vector is pdrig analyze's vector_rms.

usage: /usr/bin/python3 scripts/study_table.py SIM.h5|POINTS_DIR [...]
"""
import glob
import os
import sys

import h5py
import numpy as np


# The /simulation/run_NNNN attributes of Gamma by component, in column order.
GAMMA = ("gamma_radial_rms", "gamma_tangential_rms", "gamma_axial_rms", "gamma_radial_peak",
         "gamma_tangential_peak", "gamma_axial_peak", "gamma_field_m_per_s2", "gamma_friction")


def rms(a):
    return float(np.sqrt(np.mean(np.square(a))))


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def point_files(path):
    if os.path.isdir(path):
        return sorted(glob.glob(os.path.join(path, "*.h5")))
    if not os.path.isfile(path):
        raise SystemExit(f"study_table.py: {path}: no such file or folder")
    return [path]


def rows(name):
    with h5py.File(name, "r") as f:
        if "simulation" not in f:
            raise SystemExit(f"study_table.py: {name}: not a simulated session (no /simulation group)")
        sim = f["simulation"]

        def samples(run):
            r = f["runs"][f"run_{run:04d}"].attrs
            first, count = int(r["first_sample"]), int(r["sample_count"])
            a = f["sensors"][text(r["sensor_id"])]["acceleration"][first:first + count, :]
            return a - a.mean(axis=0)

        for key in sorted(k for k in sim.keys() if k.startswith("run_")):
            a = sim[key].attrs
            cap, centre = samples(int(a["bearing_cap_run"])), samples(int(a["gear_centre_run"]))
            rate = float(f["sensors"]["sim-bearing-cap"]["acceleration"].attrs["sample_rate_hz"])
            rpm = float(a["speed_rpm"])
            per_rev = rate * 60.0 / rpm
            revs = max(1, int(round(cap.shape[0] / per_rev)))
            norm = np.linalg.norm(cap, axis=1)
            by_rev = [rms(norm[int(round(i * per_rev)):int(round((i + 1) * per_rev))]) for i in range(revs)]
            bf = sim[key]["bearing_force_n"][:]
            bf = bf - bf.mean(axis=0)  # the static bearing load removed
            yield {
                "rpm": rpm, "fill": float(a["filling_rate"]),
                "cap": [rms(cap[:, i]) for i in range(3)], "cap_vec": rms(norm),
                "centre_vec": rms(np.linalg.norm(centre[:, :2], axis=1)), "by_rev": by_rev,
                "b1": rms(np.linalg.norm(bf[:, 0:2], axis=1)), "b2": rms(np.linalg.norm(bf[:, 3:5], axis=1)),
                "power": float(a["dissipated_power_w"]) if "dissipated_power_w" in a else 0.0,
                "wall": float(a["wall_time_total_s"]),
                "gamma": [float(a[k]) if k in a else None for k in GAMMA],
            }


def main(args):
    if not args or args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if args else 2
    files = [(path, point_files(path)) for path in args]  # every input checked before any output
    print("source,speed_rpm,fill,cap_x,cap_y,cap_z,cap_vector,cap_change_pct,centre_vector_xy,"
          "cap_vector_per_rev,bearing_driver_n,bearing_driven_n,dissipated_w,wall_s," + ",".join(GAMMA))
    for path, names in files:
        source = os.path.basename(os.path.normpath(path))
        points = [r for name in names for r in rows(name)]
        points.sort(key=lambda r: (r["rpm"], r["fill"]))
        base = {r["rpm"]: r["cap_vec"] for r in points if r["fill"] == 0}
        for r in points:
            change = f"{100 * (r['cap_vec'] / base[r['rpm']] - 1):+.2f}" if r["rpm"] in base else ""
            revs = "/".join(f"{v:.4g}" for v in r["by_rev"])
            print(f"{source},{r['rpm']:g},{r['fill']:g},{r['cap'][0]:.4g},{r['cap'][1]:.4g},{r['cap'][2]:.4g},"
                  f"{r['cap_vec']:.4g},{change},{r['centre_vec']:.4g},{revs},{r['b1']:.4g},{r['b2']:.4g},"
                  f"{r['power']:.4g},{r['wall']:.1f},"
                  + ",".join("" if v is None else f"{v:.4g}" for v in r["gamma"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
