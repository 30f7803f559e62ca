"""Independent reader for pdrig session files: h5py only, no pdrig code.

Prints a JSON summary (root/sensor/run attributes, sample statistics, gaps) that
the C++ tests compare with what they wrote. It follows docs/recording-format.md
literally, so a change of layout that the document does not describe fails here.
Usage: /usr/bin/python3 read_recording.py FILE.h5
"""
import json
import sys

import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def main(path):
    out = {}
    with h5py.File(path, "r") as f:
        out["root"] = {k: (text(v) if isinstance(v, (str, bytes)) else v.item())
                       for k, v in f.attrs.items()}
        out["rig"] = {k: (text(v) if isinstance(v, (str, bytes)) else v.item())
                      for k, v in f["rig"].attrs.items()}
        out["sensors"] = {}
        for sid, g in f["sensors"].items():
            ds = g["acceleration"]
            data = ds[...]
            gaps = g["gaps"][...]
            out["sensors"][sid] = {
                "attrs": {k: (text(v) if isinstance(v, (str, bytes)) else v.item())
                          for k, v in g.attrs.items()},
                "dataset_attrs": {k: (text(v) if isinstance(v, (str, bytes)) else v.item())
                                  for k, v in ds.attrs.items()},
                "dtype": str(ds.dtype),
                "shape": list(ds.shape),
                "chunks": list(ds.chunks) if ds.chunks else None,
                "compression": ds.compression,
                "shuffle": bool(ds.shuffle),
                "sum": data.astype(np.float64).sum(axis=0).tolist(),
                "first": data[0].astype(np.float64).tolist() if len(data) else [],
                "last": data[-1].astype(np.float64).tolist() if len(data) else [],
                "gaps": [[int(r["sample_index"]), int(r["lost_samples"]),
                          text(r["reason"]).rstrip("\x00")] for r in gaps],
            }
        out["runs"] = []
        for name in sorted(f["runs"].keys()):
            a = f["runs"][name].attrs
            out["runs"].append({"name": name, **{k: (text(v) if isinstance(v, (str, bytes))
                                                     else (None if isinstance(v.item(), float) and np.isnan(v.item()) else v.item()))
                                                 for k, v in a.items()}})
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
