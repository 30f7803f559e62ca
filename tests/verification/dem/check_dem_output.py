#!/usr/bin/env python3
"""Independent reader for `pdrig dem` output: ParaView's own VTK XML reader (python3-vtk9)
for the .vtp files and h5py for the HDF5 result. Exits non-zero with a message on any
mismatch. Args: RESULT.h5 VTK_DIR EXPECTED_PARTICLES"""
import glob
import os
import sys

import h5py
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

h5_path, vtk_dir, n_expected = sys.argv[1], sys.argv[2], int(sys.argv[3])


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


with h5py.File(h5_path, "r") as f:
    for key in ["stiffness_scale", "dt_s", "rayleigh_time_s", "contact_model"]:
        if key not in f.attrs:
            fail(f"root attribute {key} missing")
    t = f["time_s"][:]
    force = f["damper/force_n"][:]
    if force.shape != (len(t), 3):
        fail(f"damper/force_n shape {force.shape}")
    for name in ["damper/force_n", "damper/moment_nm", "energy/dissipated_normal_j", "particles/position_m"]:
        for a in ["unit", "sample_rate_hz", "axis", "t0_utc_ns"]:
            if a not in f[name].attrs:
                fail(f"{name} lacks attribute {a}")
    if f["damper/force_n"].attrs["unit"].decode() != "N":
        fail("damper/force_n unit is not N")
    # docs/dem-config.md: string attributes are fixed-length NUL-terminated ASCII of size
    # length + 1 (h5py gives bytes), as in every earlier result file.
    for obj, key in [(f, "pdrig_kind"), (f, "contact_model"), (f, "frame"), (f["time_s"], "axis"),
                     (f["particles/position_m"], "unit")]:
        tid = obj.attrs.get_id(key).get_type()
        value = obj.attrs[key]
        if (tid.get_class() != h5py.h5t.STRING or tid.is_variable_str() or tid.get_cset() != h5py.h5t.CSET_ASCII
                or tid.get_strpad() != h5py.h5t.STR_NULLTERM or tid.get_size() != len(value) + 1
                or not isinstance(value, bytes)):
            fail(f"{obj.name} attribute {key} is not a fixed-length NUL-terminated ASCII string of its length + 1")
    if f.attrs["pdrig_kind"] != b"dem_result" or f.attrs["frame"] != b"co_rotating":
        fail(f"pdrig_kind {f.attrs['pdrig_kind']!r}, frame {f.attrs['frame']!r}")
    pos = f["particles/position_m"][:]
    if pos.shape[1] != n_expected:
        fail(f"{pos.shape[1]} particles in HDF5, expected {n_expected}")
    # Wall load: the damper force equals the sum of the wall contact forces of that output.
    wo = f["contacts/wall_offset"][:]
    wf = f["contacts/wall_force_on_wall_n"][:]
    k = len(t) - 1
    s = wf[wo[k]:wo[k + 1]].sum(axis=0)
    if not np.allclose(s, force[k], rtol=1e-9, atol=1e-12):
        fail(f"damper force {force[k]} != sum of wall contacts {s}")
    po = f["contacts/pair_offset"][:]
    pair_counts = np.diff(po)
    diss = f["energy/dissipated_normal_j"][:] + f["energy/dissipated_friction_j"][:] + f["energy/dissipated_rolling_j"][:]
    res = f["energy/balance_residual_j"][:]
    print(f"outputs {len(t)}, dissipated {diss[-1]:.4e} J, residual {res[-1]:.3e} J")

files = sorted(glob.glob(os.path.join(vtk_dir, "particles_*.vtp")))
if not files:
    fail("no particles_*.vtp")
for kind in ["particles", "contacts", "walls"]:
    for path in sorted(glob.glob(os.path.join(vtk_dir, kind + "_*.vtp"))):
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(path)
        r.Update()
        if r.GetErrorCode() != 0:
            fail(f"{path}: VTK reader error {r.GetErrorCode()}")
        pd = r.GetOutput()
        if kind == "particles":
            if pd.GetNumberOfPoints() != n_expected:
                fail(f"{path}: {pd.GetNumberOfPoints()} points")
            rad = vtk_to_numpy(pd.GetPointData().GetArray("radius_m"))
            if not np.allclose(rad, 1e-3):
                fail(f"{path}: radius_m not 1 mm")
        if kind == "contacts":
            frame = int(os.path.basename(path)[9:15])
            if pd.GetNumberOfLines() != pair_counts[frame]:
                fail(f"{path}: {pd.GetNumberOfLines()} lines, HDF5 says {pair_counts[frame]} contacts")
            if pd.GetNumberOfLines() and pd.GetCellData().GetArray("force_n") is None:
                fail(f"{path}: no force_n")
        if kind == "walls":
            ids = vtk_to_numpy(pd.GetCellData().GetArray("element_id"))
            if pd.GetNumberOfPolys() == 0 or ids[0] != 0:
                fail(f"{path}: walls without element ids")
        print(f"{os.path.basename(path)}: {pd.GetNumberOfPoints()} points, {pd.GetNumberOfCells()} cells")
print("ok")
