"""Twin-experiment verification of `pdrig calibrate` (docs/calibrate.md, "Twin
experiments"): true parameter sets drawn at random within the bounds (fixed seed), each
simulated on the quick case's gear pair (0.16 s records, no FE body, the bearing-cap
sensor behind the driver housing), 2 % white noise added (make_measured.py), then
calibrated from the nominal case. Each fit is counted twice (docs/calibrate.md, "Twin
experiments").
The issue's literal table, per parameter:
  recovered: the verdict is "reaches" and every parameter reported identifiable lies
             within 2 std of its truth;
  flagged:   the verdict is not "reaches", or it is but a parameter the runs depend on is
             reported not identifiable (its std disputed by the profile, poorly
             constrained, or on a bound: the table says so; "flagged-p" in the row);
             a parameter without effect (near-zero sensitivity) flags nothing;
             "flagged-c" when the objective is chaotic at the fit (its reruns move
             it by more than the noise floor): judged against what the model can
             repeat, and no std;
  wrong:     the verdict is "reaches" but a parameter reported identifiable lies more than
             2 std from its truth.
The sound table, joint, from the reported covariance over the identifiable parameters
(p of them; d^2 = (u - u_true)^T Cov_u^-1 (u - u_true), the Mahalanobis distance in the
normalised coordinates):
  recovered: d^2 <= chi2(p, 0.95), the truth inside the joint 95 % region;
  marginal:  chi2(p, 0.95) < d^2 <= chi2(p, 0.999): what an honest std gives by chance in
             5 % of the fits (the expected count is printed beside it);
  wrong:     d^2 > chi2(p, 0.999): confidently wrong beyond what chance explains (0.1 %).
  flagged as above.
A per-parameter 2-std count cannot be zero with an honest std (a 3-parameter fit misses at
least one of its three 2-std intervals in about 13 % of fits); the issue's "wrong and not
flagged must be zero" is judged on the sound table. Prints one row per fit as it ends (so a
stopped run keeps what it did), then both tables, the evaluations and the wall time per fit
and the host's load.
usage (from the repository root):
  nice -n 19 /usr/bin/python3 bench/calibrate/twin_bench.py [--pdrig ./build/app/pdrig]
      [--sets 20] [--only-sets 3,13] [--parameters 3,6] [--loads 1200,600] [--speeds 300,600]
      [--seed 2026] [--jobs 1] [--keep DIR] [--rejudge-from DIR]
  /usr/bin/python3 bench/calibrate/twin_bench.py --tables-from ROWS.txt ... (the tables of
      earlier runs' rows, e.g. a stopped run and its resumption with --only-sets)
Row: err/std per parameter, |fitted - true| / std; "(z/ratio)!" where the profile disputes
the std (not identifiable, no std): z in the curvature's std, ratio = profile's std / the
curvature's; "(z)~" where its own profile agrees but it trades off against a disputed one
(not identifiable, no std; z in the curvature's std).
"""
import argparse
import json
import math
import os
import random
import re
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.stats import chi2

PARAMETERS = [  # key, lower, upper (all log scale: the bounds span a decade or more)
    ("gear_pair.driver.bearing_stiffness_n_per_m", 1e8, 5e9),
    ("gear_pair.mesh_damping_ratio", 0.01, 0.2),
    ("housing.driver.stiffness_n_per_m.1", 1e9, 2e10),
    ("gear_pair.transmission_error.0.amplitude_um", 0.5, 20),
    ("gear_pair.driven.bearing_stiffness_n_per_m", 2e8, 1e10),
    ("damper.stiffness_scale", 1e-4, 1e-2),
]


def at(j, key):
    for part in key.split("."):
        j = j[int(part)] if isinstance(j, list) else j[part]
    return j


def put(j, key, value):
    parts = key.split(".")
    for part in parts[:-1]:
        j = j[int(part)] if isinstance(j, list) else j[part]
    last = parts[-1]
    if isinstance(j, list):
        j[int(last)] = value
    else:
        j[last] = value


def u_of(value, lo, hi, scale):
    """The normalised coordinate of `pdrig calibrate` (docs/calibrate.md, "Parameters")."""
    if scale == "log":
        return math.log(value / lo) / math.log(hi / lo)
    return (value - lo) / (hi - lo)


def nominal_case(load, speeds):
    c = json.load(open("config/sim/quick.json"))
    c["output"]["duration_s"] = 0.16
    c["output"]["warmup_revolutions"] = 0.5
    c["runs"] = {"speeds_rpm": speeds, "filling_rates": [0]}
    g = c["gear_pair"]
    g["load_torque_n_m"] = load
    g["driver"]["bearing_stiffness_n_per_m"] = 5e8
    g["mesh_damping_ratio"] = 0.05
    c["housing"]["driver"]["mass_kg"] = 40
    c["housing"]["driver"]["stiffness_n_per_m"][1] = 4e9
    c["housing"]["sensor"]["housing"] = "driver"
    c.pop("flexible_body", None)
    return c


def print_tables(table):
    """Both tables; table rows: (n, load, fits, counts, joint, wall/fit, evals/fit, lowest load, highest load)."""
    print("\nPer parameter (the issue's literal table: within 2 reported std on every parameter):")
    print("parameters  load [N m]  fits  recovered  flagged  wrong-unflagged  failed")
    for n, load, fits, c, jt, w, e, l0, l1 in table:
        print("%10d  %10g  %4d  %9d  %7d  %15d  %6d" % (n, load, fits, c["recovered"], c["flagged"], c["wrong"],
                                                      c["other"]))
    print("\nJoint (the truth against the reported covariance; marginal: between the 95 and 99.9 % regions):")
    print("parameters  load [N m]  fits  recovered  flagged  marginal (expected)  wrong-unflagged (expected)"
          "  evals/fit  wall/fit [s]  host load")
    for n, load, fits, c, jt, w, e, l0, l1 in table:
        print("%10d  %10g  %4d  %9d  %7d  %8d (%8.2f)  %15d (%8.3f)  %9.0f  %12.1f  %.1f-%.1f" % (
            n, load, fits, jt["recovered"], c["flagged"], jt["marginal"], 0.049 * jt["reported"], jt["wrong"],
            0.001 * jt["reported"], e, w, l0, l1))


ROW = re.compile(r"n=(\d+) load=(\S+) set +(\d+): (\S+) +joint (\S+) .* (\d+) evals ([\d.]+) s load ([\d.]+)")


def tables_from_rows(files):
    """The tables from the rows of earlier runs (a run stopped and resumed with --only-sets):
    the last row of each (parameters, load, set) counts."""
    last = {}
    for f in files:
        for line in open(f):
            m = ROW.match(line.strip())
            if m:
                last[(int(m.group(1)), float(m.group(2)), int(m.group(3)))] = m
    table = []
    for n, load in sorted(set(k[:2] for k in last), key=lambda x: (x[0], -x[1])):
        rows = [m for k, m in sorted(last.items()) if k[:2] == (n, load)]
        counts = {"recovered": 0, "flagged": 0, "wrong": 0, "other": 0}
        joint = {"recovered": 0, "marginal": 0, "wrong": 0, "reported": 0}
        for m in rows:
            counts["flagged" if m.group(4).startswith("flagged") else m.group(4)] += 1
            if m.group(5) != "-":
                joint[m.group(5)] += 1
                joint["reported"] += 1
        walls = [float(m.group(7)) for m in rows]
        loads = [float(m.group(8)) for m in rows]
        table.append((n, load, len(rows), counts, joint, sum(walls) / len(rows),
                      sum(int(m.group(6)) for m in rows) / len(rows), min(loads), max(loads)))
    print_tables(table)
    return 1 if any(t[4]["wrong"] for t in table) else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pdrig", default="./build/app/pdrig")
    ap.add_argument("--sets", type=int, default=20)
    ap.add_argument("--parameters", default="3,6")
    ap.add_argument("--loads", default="1200,600")
    ap.add_argument("--speeds", default="300,600")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only-sets", default="", help="run only these sets (the others are drawn and skipped)")
    ap.add_argument("--keep", default="", help="folder to keep each fit's --json output and truth in")
    ap.add_argument("--rejudge-from", default="", metavar="DIR",
                    help="no fit where DIR holds a kept fit of the set (--keep): calibrate from its optimum with no "
                         "search (--global-evaluations -1 --local-evaluations -1 --refine-iterations 0), so the "
                         "verdict, std and checks of today's code are judged at yesterday's end point")
    ap.add_argument("--tables-from", nargs="+", default=[], metavar="ROWS.txt",
                    help="print the tables from the rows of earlier runs (no fit)")
    a = ap.parse_args()
    if a.tables_from:
        return tables_from_rows(a.tables_from)
    speeds = [float(s) for s in a.speeds.split(",")]
    rng = random.Random(a.seed)
    only = set(int(x) for x in a.only_sets.split(",")) if a.only_sets else None
    table = []
    with tempfile.TemporaryDirectory() as d:
        for n in [int(x) for x in a.parameters.split(",")]:
            for load in [float(x) for x in a.loads.split(",")]:
                counts = {"recovered": 0, "flagged": 0, "wrong": 0, "other": 0}
                joint = {"recovered": 0, "marginal": 0, "wrong": 0, "reported": 0}
                walls, evals, loads = [], [], []
                for k in range(a.sets):
                    nominal = nominal_case(load, speeds)
                    truth = json.loads(json.dumps(nominal))
                    true_values = {}
                    for key, lo, hi in PARAMETERS[:n]:
                        u = rng.uniform(0.05, 0.95)
                        true_values[key] = lo * (hi / lo) ** u
                        put(truth, key, true_values[key])
                    if only is not None and k not in only:
                        continue
                    json.dump(nominal, open(d + "/nominal.json", "w"), indent=1)
                    json.dump(truth, open(d + "/truth.json", "w"), indent=1)
                    subprocess.run([a.pdrig, "sim", "--quiet", "--config", d + "/truth.json", "--out", d + "/truth.h5"],
                                   check=True, stdout=subprocess.DEVNULL)
                    subprocess.run(["/usr/bin/python3", "tests/verification/calibrate/make_measured.py", d + "/truth.h5",
                                    d + "/measured.h5", "--noise", "0.02", "--seed", str(k + 1)], check=True)
                    args = [a.pdrig, "calibrate", "--quiet", "--json", d + "/measured.h5", "--config",
                            d + "/nominal.json", "--out", d + "/cal.json", "--jobs", str(a.jobs)]
                    for key, lo, hi in PARAMETERS[:n]:
                        args += ["--parameter", "%s=%g:%g" % (key, lo, hi)]
                    kept = os.path.join(a.rejudge_from, "n%d-l%g-set%02d.json" % (n, load, k)) if a.rejudge_from else ""
                    old_fit = None
                    if kept and os.path.exists(kept):
                        old_fit = json.load(open(kept))["fit"]
                        for q in old_fit["parameters"]:
                            args += ["--set", "%s=%r" % (q["key"], q["optimum"])]
                        args += ["--global-evaluations", "-1", "--local-evaluations", "-1", "--refine-iterations", "0"]
                    t0 = time.time()
                    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    p = subprocess.run(args, capture_output=True, text=True)
                    wall = time.time() - t0
                    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    cpu = c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime  # the fit's CPU time: what load does not inflate
                    walls.append(wall)
                    loads.append(os.getloadavg()[0])
                    if p.returncode != 0:
                        counts["other"] += 1
                        print("n=%d load=%g set %d: calibrate failed: %s" % (n, load, k, p.stderr.strip()[-300:]))
                        continue
                    r = json.loads(p.stdout)
                    if old_fit is not None:
                        r["starts"] = old_fit["starts"]  # the search's, not the re-judging's single start
                    if a.keep:
                        os.makedirs(a.keep, exist_ok=True)
                        json.dump({"truth": true_values, "fit": r}, open(
                            os.path.join(a.keep, "n%d-l%g-set%02d.json" % (n, load, k)), "w"), indent=1)
                    evals.append(r["evaluations"])
                    reaches = r["verdict"] == "reaches"
                    wrong, errors, flag_p, ident = False, [], False, []
                    for j, q in enumerate(r["parameters"]):
                        t = true_values[q["key"]]
                        std = q["std"] if q["identifiable"] else None
                        z = abs(q["fitted"] - t) / std if std else None
                        if q.get("std_check") == "disagrees":
                            # Disputed: no std; the curvature's error in its own std and the
                            # profile's std over the curvature's, "(z/ratio)!".
                            zc = abs(q["fitted"] - t) / q["std_curvature"]
                            ratio = q["std_profile"] / q["std_curvature"] if q["std_profile"] else float("inf")
                            errors.append("(%.2f/%.2f)!" % (zc, ratio))  # no rise at all: inf
                        elif q.get("std_check") == "trades-off":
                            # Its own profile agrees, but it trades off against a disputed one:
                            # no std; the curvature's error in its own std, "(z)~".
                            errors.append("(%.2f)~" % (abs(q["fitted"] - t) / q["std_curvature"]))
                        else:
                            errors.append("%.2f" % z if z is not None else "-")
                        if reaches and std and z > 2:
                            wrong = True
                        if std:
                            ident.append(j)
                        elif reaches and "near-zero sensitivity" not in q.get("note", ""):
                            flag_p = True
                    if not reaches:
                        kind = "flagged"
                    elif r["objective"].get("chaotic"):
                        kind = "flagged-c"  # reaches what the chaotic model repeats; no std
                    elif flag_p:
                        kind = "flagged-p"
                    elif wrong:
                        kind = "wrong"
                    else:
                        kind = "recovered"
                    counts["flagged" if kind.startswith("flagged") else kind] += 1
                    # Joint: the Mahalanobis distance in u over the identifiable parameters.
                    d2, jkind = None, "-"
                    if kind in ("recovered", "wrong") and ident:
                        cov = np.array([[r["covariance_u"][i][j] for j in ident] for i in ident], dtype=float)
                        du = []
                        for i in ident:
                            q = r["parameters"][i]
                            lo, hi = q["lower"], q["upper"]
                            uf = u_of(q["optimum"], lo, hi, q["scale"])
                            ut = u_of(true_values[q["key"]], lo, hi, q["scale"])
                            du.append(uf - ut)
                        du = np.array(du)
                        d2 = float(du @ np.linalg.solve(cov, du))
                        pdim = len(ident)
                        jkind = ("recovered" if d2 <= chi2.ppf(0.95, pdim) else
                                 "marginal" if d2 <= chi2.ppf(0.999, pdim) else "wrong")
                        joint[jkind] += 1
                        joint["reported"] += 1
                    print("n=%d load=%g set %2d: %-9s joint %-9s d2 %s F %.4g floor %.4g ratio %.3g (thr %.3g) "
                          "starts %d/%d err/std [%s] %d evals %.1f s load %.1f cpu %.1f s%s" % (
                              n, load, k, kind, jkind, "%.2f" % d2 if d2 is not None else "-",
                              r["objective"]["final"], r["objective"]["noise_floor"] or float("nan"),
                              r["objective"]["ratio"] or float("nan"), r["objective"]["threshold"] or float("nan"),
                              r["starts"]["in_best_basin"], r["starts"]["count"], " ".join(errors),
                              r["evaluations"], wall, loads[-1], cpu,
                              " (re-judged at the kept optimum of %s)" % kept if old_fit is not None else ""),
                          flush=True)
                table.append((n, load, len(walls), counts, joint, sum(walls) / max(1, len(walls)),
                              sum(evals) / max(1, len(evals)), min(loads or [0]), max(loads or [0])))
    print_tables(table)
    print("seed %d, speeds %s rpm, load %s (host load at the end: %s)" % (
        a.seed, a.speeds, a.loads, open("/proc/loadavg").read().split()[:3]))
    return 1 if any(t[4]["wrong"] for t in table) else 0


if __name__ == "__main__":
    sys.exit(main())
