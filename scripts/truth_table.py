#!/usr/bin/python3
"""Prints the parameters `pdrig calibrate --json` fitted beside the true values that a
twin-experiment session records (its root attributes true.<key path>, written by
scripts/twin_sensor_model.py), with the fit's std and the error in std.

usage: /usr/bin/python3 scripts/truth_table.py SESSION.h5 CALIBRATION.json [CALIBRATED.json]
  CALIBRATED.json (the case pdrig calibrate wrote): a true value that was not fitted is then
  named "set to the truth" where the case holds it, else "held" with the case's value (a
  difference from the truth the fit cannot remove).
"""
import json
import math
import sys

import h5py


def case_value(case, key):
    """The number at a --set key path of a case (an array element by its index), or None."""
    v = case
    for part in key.split("."):
        if isinstance(v, list) and part.isdigit() and int(part) < len(v):
            v = v[int(part)]
        elif isinstance(v, dict) and part in v:
            v = v[part]
        else:
            return None
    return v if isinstance(v, (int, float)) else None


def main():
    if len(sys.argv) not in (3, 4) or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        raise SystemExit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)
    with h5py.File(sys.argv[1], "r") as f:
        truth = {k[len("true."):]: float(v) for k, v in f.attrs.items() if k.startswith("true.") and
                 not isinstance(v, (str, bytes))}
        synthetic = int(f.attrs.get("synthetic", 0))
    cal = json.load(open(sys.argv[2]))
    print("%-46s %11s %11s %11s %11s %9s  %s" % ("parameter", "truth", "nominal", "fitted", "std", "error", "note"))
    for p in cal["parameters"]:
        key, fitted, std = p["key"], p["fitted"], p.get("std")
        true = truth.get(key)
        err = "n/a"
        if true is not None and std not in (None, 0) and math.isfinite(std):
            err = "%+.1f std" % ((fitted - true) / std)
        note = []
        if not p.get("identifiable", True):
            note.append("not identifiable" + (": " + p["note"] if p.get("note") else ""))
        if p.get("at_bound"):
            note.append("at the %s bound" % p["at_bound"])
        print("%-46s %11s %11.4g %11.4g %11s %9s  %s" % (
            key, "%.4g" % true if true is not None else "unknown", p["initial"], fitted,
            "%.3g" % std if std is not None else "-", err, "; ".join(note)))
    # The stiffness scale is the particles' (the same 0.001 in the twin rig and the quick
    # case), not a parameter of the no-particle runs the fit sees.
    not_fitted = sorted(k for k in truth if k not in {p["key"] for p in cal["parameters"]} and
                        k != "damper.stiffness_scale")
    known, held = [], []
    if len(sys.argv) == 4:
        case = json.load(open(sys.argv[3]))
        known = [k for k in not_fitted if case_value(case, k) == truth[k]]
        held = [k for k in not_fitted if k not in known and case_value(case, k) is not None]
        if known:
            print("set to their true values, not fitted (known): " +
                  ", ".join("%s = %.4g" % (k, truth[k]) for k in known))
        if held:
            print("not fitted, held at the case's value (truth in brackets; the difference stays in the model): " +
                  ", ".join("%s = %.4g (%.4g)" % (k, case_value(case, k), truth[k]) for k in held))
    left = [k for k in not_fitted if k not in known and k not in held]
    if left:
        print("true values not fitted (model differences the fit cannot remove): " +
              ", ".join("%s = %.4g" % (k, truth[k]) for k in left))
    o = cal.get("objective", {})
    if o:
        print("objective %.4g -> %.4g dB^2 in %s evaluations" % (o.get("initial", float("nan")),
                                                                 o.get("final", float("nan")), cal.get("evaluations")))
    if cal.get("verdict_text"):  # pdrig calibrate's noise-floor verdict (docs/calibrate.md)
        print("noise floor: " + cal["verdict_text"])
    if synthetic:
        print("(the truth is known because the session is SYNTHETIC: a twin experiment, not bench data)")


if __name__ == "__main__":
    main()
