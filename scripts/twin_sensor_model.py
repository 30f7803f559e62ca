#!/usr/bin/python3
"""The sensor model of the twin-experiment session: turns a simulated session's bearing-cap
acceleration (pdrig sweep of config/sim/twin-rig.json, sampled at 25.6 kHz) into what a
MEMS triaxial accelerometer on that bearing cap would record at 6.4 kHz, and writes it as a
pdrig session (docs/recording-format.md) marked synthetic, with the true parameter values
of the case as provenance attributes.

usage: /usr/bin/python3 scripts/twin_sensor_model.py OUT.h5 CASE.json SIMULATED.h5...
       /usr/bin/python3 scripts/twin_sensor_model.py --mounting-response OUT.csv
  SIMULATED.h5: simulated sessions (e.g. the point files of a pdrig sweep); every run of
  their sim-bearing-cap sensor becomes one run of OUT.h5, ordered by speed and fill.
  --mounting-response: writes the amplitude response |H| of step 1 (the mounting
  resonance, as the discrete filter applies it) per axis from 0 to 3200 Hz in 10 Hz steps,
  the sensor's "calibration sheet" in the format of pdrig calibrate --sensor-response
  (docs/calibrate.md); steps 2-4 are not in it (the anti-alias filter is the simulation's
  output.anti_alias_oversampling, the noise the objective's noise model).

Model, per axis and per run (units m/s^2, s, Hz), in the order a real sensor applies it:
1. Mounting resonance: the sensing element sits on a compliant mount (adhesive pad and the
   node's case), a base-excited single degree of freedom; the acceleration it feels is the
   base acceleration through the transmissibility
       H(s) = (2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2)
   (e.g. Harris' Shock and Vibration Handbook, ch. 2), w_n = 2 pi f_n with f_n = 4.5 / 5.0
   / 6.0 kHz for x / y / z and zeta = 0.05 (Q = 10); discretised by the bilinear transform
   prewarped at f_n.
2. Noise floor: white Gaussian noise of density 75 ug/sqrt(Hz) per axis (a wide-band MEMS
   triaxial sensor of the class used on wireless vibration nodes), i.e. a standard
   deviation of density sqrt(fs / 2) at the model rate fs; fixed seed per run (the seed,
   the speed and the filling rate).
3. Anti-alias filter and decimation 25.6 kHz -> 6.4 kHz: the sensor's digital decimation
   filter, a causal linear-phase FIR (Kaiser window, passband to 0.4 x 6.4 kHz, at least
   90 dB down from 0.5 x 6.4 kHz), then every 4th sample. The filter's start-up (its
   length) is cut from the front of each run: the simulated run is that much longer.
4. ADC quantisation: full scale +-16 g at 16 bits (1 LSB = 32 g / 65536 =
   4.79e-3 m/s^2), rounded to the nearest step and clipped at full scale.
No code of pdrig's C++ is involved here: this is a post-processing step (docs/report.md and
recordings/README.md say so).
"""
import datetime
import json
import sys

import h5py
import numpy as np
from scipy import signal

G = 9.80665                          # m/s^2 per g (standard gravity)
FS_MODEL_HZ = 25600.0
DECIMATION = 4
FS_OUT_HZ = FS_MODEL_HZ / DECIMATION
MOUNT_HZ = [4500.0, 5000.0, 6000.0]  # x, y, z
MOUNT_ZETA = 0.05
NOISE_DENSITY = 75e-6 * G            # m/s^2 / sqrt(Hz)
FULL_SCALE = 16 * G                  # m/s^2
LSB = 2 * FULL_SCALE / 65536         # m/s^2
SEED = 20261225
RECORD_S = 0.32                      # kept per run after the filter's start-up is cut


def mount_filter(f_n):
    w = 2 * FS_MODEL_HZ * np.tan(np.pi * f_n / FS_MODEL_HZ)  # prewarped
    b, a = signal.bilinear([2 * MOUNT_ZETA * w, w * w], [1, 2 * MOUNT_ZETA * w, w * w], FS_MODEL_HZ)
    return b, a


def anti_alias_fir():
    nyq = FS_MODEL_HZ / 2
    numtaps, beta = signal.kaiserord(90.0, (0.5 - 0.4) * FS_OUT_HZ / nyq)
    numtaps |= 1  # odd: a whole-sample delay
    return signal.firwin(numtaps, 0.45 * FS_OUT_HZ, window=("kaiser", beta), fs=FS_MODEL_HZ)


def sensor(acc, rng):
    """acc: [n, 3] at FS_MODEL_HZ -> [m, 3] at FS_OUT_HZ."""
    fir = anti_alias_fir()
    keep = int(round(RECORD_S * FS_MODEL_HZ))
    cut = acc.shape[0] - keep
    if cut < len(fir):
        raise SystemExit(f"twin_sensor_model.py: a run has {acc.shape[0]} samples; needs {keep} + {len(fir)} "
                         f"(record {RECORD_S} s plus the anti-alias filter's start-up)")
    out = np.empty((keep // DECIMATION, 3))
    for a in range(3):
        b, den = mount_filter(MOUNT_HZ[a])
        x = signal.lfilter(b, den, acc[:, a], zi=signal.lfilter_zi(b, den) * acc[0, a])[0]
        x = x + rng.normal(0.0, NOISE_DENSITY * np.sqrt(FS_MODEL_HZ / 2), x.shape)
        y = signal.lfilter(fir, 1.0, x)[cut:]
        y = y[::DECIMATION]
        out[:, a] = np.clip(np.round(y / LSB) * LSB, -FULL_SCALE, FULL_SCALE)
    return out


def true_values(case):
    gp, h = case["gear_pair"], case["housing"]["driver"]
    t = {
        "gear_pair.driver.bearing_stiffness_n_per_m": gp["driver"]["bearing_stiffness_n_per_m"],
        "gear_pair.mesh_damping_ratio": gp["mesh_damping_ratio"],
    }
    for i, te in enumerate(gp["transmission_error"]):
        t[f"gear_pair.transmission_error.{i}.amplitude_um"] = te["amplitude_um"]
    for i, k in enumerate(h["stiffness_n_per_m"]):
        t[f"housing.driver.stiffness_n_per_m.{i}"] = k
    t["damper.stiffness_scale"] = case["damper"]["stiffness_scale"]
    return t


def write_mounting_response(path):
    f = np.arange(0.0, FS_OUT_HZ / 2 + 1e-9, 10.0)
    gains = []
    for f_n in MOUNT_HZ:
        b, a = mount_filter(f_n)
        gains.append(np.abs(signal.freqz(b, a, worN=f, fs=FS_MODEL_HZ)[1]))
    with open(path, "w") as out:
        out.write("# Amplitude response |H| of the twin session's sensor mounting (scripts/twin_sensor_model.py\n"
                  "# step 1: base-excited resonance at %s Hz on x / y / z, damping ratio %g, bilinear at %g Hz).\n"
                  % (" / ".join("%g" % x for x in MOUNT_HZ), MOUNT_ZETA, FS_MODEL_HZ))
        out.write("frequency_hz,x,y,z\n")
        for k in range(len(f)):
            out.write("%g,%.9f,%.9f,%.9f\n" % (f[k], gains[0][k], gains[1][k], gains[2][k]))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--mounting-response":
        write_mounting_response(sys.argv[2])
        return
    if len(sys.argv) < 4 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        raise SystemExit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)
    out_path, case_path, sim_paths = sys.argv[1], sys.argv[2], sys.argv[3:]
    case = json.load(open(case_path))
    runs, rig = [], None
    for sim_path in sorted(sim_paths):
        with h5py.File(sim_path, "r") as f:
            cap = f["sensors/sim-bearing-cap"]
            fs = float(cap.attrs["sample_rate_hz"])
            if fs != FS_MODEL_HZ:
                raise SystemExit(f"twin_sensor_model.py: {sim_path}: sim-bearing-cap at {fs} Hz, expected {FS_MODEL_HZ}")
            data = cap["acceleration"][...].astype(np.float64)
            for name in sorted(f["runs"]):
                a = dict(f["runs"][name].attrs)
                if a["sensor_id"] != "sim-bearing-cap":
                    continue
                first, n = int(a["first_sample"]), int(a["sample_count"])
                runs.append((a, data[first:first + n]))
            rig = dict(f["rig"].attrs)
    runs.sort(key=lambda r: (float(r[0]["speed_rpm"]), float(r[0]["filling_rate"])))
    # Each run's noise comes from its own stream, seeded by the seed, the speed and the fill,
    # so a run's samples do not depend on which other points the session holds.
    runs = [(a, sensor(x, np.random.default_rng([SEED, int(round(float(a["speed_rpm"]))),
                                                 int(round(float(a["filling_rate"]) * 1e4))])))
            for a, x in runs]
    start_ns = 1798761600 * 10**9  # 2027-01-01T00:00:00Z, fixed so a remake is the same file but created_utc
    samples = np.concatenate([r[1] for r in runs]).astype(np.float32)
    truth = true_values(case)
    with h5py.File(out_path, "w", libver=("v108", "v108")) as o:
        root = o.attrs
        root["format"] = "pdrig-session"
        root["format_version"] = np.int64(1)
        root["session_id"] = "twin-sample"
        root["description"] = (
            "SYNTHETIC twin-experiment session, not bench data: pdrig's coupled simulator (case "
            + case["case"]["name"] + ", parameters differing from the quick case's; true values in the "
            "true.* attributes) seen through a sensor model (mounting resonance, MEMS noise floor, anti-alias "
            "filter, 16-bit ADC; scripts/twin_sensor_model.py). Particles at REDUCED stiffness "
            "(damper.stiffness_scale " + str(case["damper"]["stiffness_scale"]) + "). Made by "
            "scripts/make_twin_session.sh.")
        root["source"] = "measured"
        root["synthetic"] = np.int64(1)
        root["software_version"] = "pdrig twin_sensor_model.py"
        root["start_utc"] = "2027-01-01T00:00:00.000000000Z"
        root["start_utc_ns"] = np.int64(start_ns)
        root["created_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
        root["complete"] = np.int64(1)
        root["generator"] = "scripts/make_twin_session.sh (pdrig sweep of config/sim/twin-rig.json, then scripts/twin_sensor_model.py)"
        root["twin_case"] = "config/sim/twin-rig.json"
        for k, v in truth.items():
            root["true." + k] = np.float64(v)
        root["true.damper.stiffness_note"] = "particles at reduced stiffness: Young's moduli x %g" % case["damper"]["stiffness_scale"]
        root["sensor_model"] = (
            "mounting resonance %s Hz (x, y, z), zeta %g; noise %g ug/sqrt(Hz) per axis; anti-alias FIR "
            "(pass 0.4 fs, >= 90 dB from 0.5 fs) and decimation %g -> %g Hz; ADC +-16 g, 16 bit (LSB %.4g m/s^2); seed %d"
            % ("/".join("%g" % f for f in MOUNT_HZ), MOUNT_ZETA, NOISE_DENSITY / G * 1e6, FS_MODEL_HZ, FS_OUT_HZ, LSB, SEED))
        g = o.create_group("rig")
        g.attrs["name"] = "pdrig twin-experiment rig (SYNTHETIC: config/sim/twin-rig.json)"
        g.attrs["driver_teeth"] = np.int64(rig["driver_teeth"])
        g.attrs["driven_teeth"] = np.int64(rig["driven_teeth"])
        s = o.create_group("sensors/bearing-cap")
        s.attrs["sensor_id"] = "bearing-cap"
        s.attrs["location"] = "bearing cap nearest the test gear (SYNTHETIC: simulated housing + sensor model)"
        s.attrs["sample_rate_hz"] = np.float64(FS_OUT_HZ)
        s.attrs["unit"] = "m/s^2"
        s.attrs["sensitivity"] = ""
        s.attrs["axis_mapping"] = "x=x,y=y,z=z"
        s.attrs["axes"] = "x,y,z"
        s.attrs["t0_utc_ns"] = np.int64(start_ns)
        s.attrs["sample_count"] = np.int64(samples.shape[0])
        d = s.create_dataset("acceleration", data=samples, dtype="<f4", chunks=(8192, 3), maxshape=(None, 3),
                             shuffle=True, compression="gzip", compression_opts=4, fillvalue=np.float32("nan"))
        d.attrs["unit"] = "m/s^2"
        d.attrs["sample_rate_hz"] = np.float64(FS_OUT_HZ)
        d.attrs["axis"] = "x,y,z"
        d.attrs["t0_utc_ns"] = np.int64(start_ns)
        gap_t = np.dtype([("sample_index", "<i8"), ("lost_samples", "<i8"), ("reason", "S32")])
        gaps = s.create_dataset("gaps", shape=(0,), maxshape=(None,), dtype=gap_t, chunks=(64,))
        gaps.attrs["unit"] = "samples"
        rg = o.create_group("runs")
        rg.attrs["count"] = np.int64(len(runs))
        first = 0
        for i, (a, x) in enumerate(runs):
            r = rg.create_group("run_%04d" % i)
            rpm, phi = float(a["speed_rpm"]), float(a["filling_rate"])
            r.attrs["label"] = "%grpm-%g%%" % (rpm, round(phi * 100, 6))
            r.attrs["sensor_id"] = "bearing-cap"
            r.attrs["speed_rpm"] = np.float64(rpm)
            r.attrs["filling_rate"] = np.float64(phi)
            r.attrs["particle_material"] = "tungsten" if phi > 0 else ""
            r.attrs["particle_diameter_m"] = np.float64(0.002 if phi > 0 else np.nan)
            r.attrs["first_sample"] = np.int64(first)
            r.attrs["sample_count"] = np.int64(x.shape[0])
            r.attrs["start_utc_ns"] = np.int64(start_ns + round(first / FS_OUT_HZ * 1e9))
            first += x.shape[0]
    print(f"{out_path}: {len(runs)} runs, {samples.shape[0]} frames at {FS_OUT_HZ:g} Hz")


if __name__ == "__main__":
    main()
