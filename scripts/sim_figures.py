#!/usr/bin/python3
"""Per-run figures of simulated sessions (pdrig sim / sweep output): filling rate, speed,
particles, stiffness scale, dissipated power, peak elastic cavity-wall displacement and
the wall-time split (DEM, FE body, gear model, the rest: setup, fill, coupling), read from
/simulation/run_NNNN. Wall time per recorded second includes the warm-up.

usage: /usr/bin/python3 scripts/sim_figures.py SIM.h5 [SIM.h5 ...]
"""
import sys

import h5py


def main(files):
    if not files or files[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if files else 2
    print("file,label,speed_rpm,filling_rate,particles,stiffness_scale,recorded_s,dissipated_power_w,"
          "cavity_displacement_peak_um,wall_total_s,wall_dem_s,wall_fem_s,wall_gear_s,wall_rest_s,wall_s_per_recorded_s")
    for name in files:
        with h5py.File(name, "r") as f:
            rate = float(next(iter(f["sensors"].values())).attrs["sample_rate_hz"])
            sim = f["simulation"]
            for i, key in enumerate(sorted(k for k in sim.keys() if k.startswith("run_"))):
                a = sim[key].attrs
                total = float(a["wall_time_total_s"])
                dem, gear = float(a["wall_time_dem_s"]), float(a["wall_time_gear_s"])
                fem = float(a.get("wall_time_flexible_s", 0.0))
                power = float(a["dissipated_power_w"])
                run = f["runs"][key].attrs
                label = run["label"].decode() if isinstance(run["label"], bytes) else str(run["label"])
                recorded = float(run["sample_count"]) / rate
                rpm = float(a["speed_rpm"])
                print(f"{name},{label},{rpm:g},{float(a['filling_rate']):g},{int(a['particles'])},"
                      f"{float(a['stiffness_scale']):g},{recorded:.4g},{power:.4g},"
                      f"{1e6 * float(a.get('cavity_displacement_peak_m', float('nan'))):.3g},"
                      f"{total:.1f},{dem:.1f},{fem:.2f},{gear:.2f},{total - dem - fem - gear:.2f},"
                      f"{total / recorded:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
