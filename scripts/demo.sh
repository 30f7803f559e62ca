#!/usr/bin/env bash
# The main job on the embedded default: installs dependencies, builds, and runs pdrig's
# workflow against a KNOWN TRUTH: the shipped sample session recordings/twin-session.h5 is
# a SYNTHETIC twin experiment (pdrig's own coupled simulator for a rig with known
# parameters, seen through a sensor model; recordings/README.md), not bench data. The demo
# analyses it, calibrates the demo's fit case (config/sim/demo-fit.json) on its no-particle
# runs and prints the recovered parameters beside the truth with their std and the verdict,
# predicts a particle run with the calibrated case and writes the comparison report.
# Everything goes to out/demo/. MODE=staged bash scripts/demo.sh: all 8 parameters from their
# nominal values in two stages; MODE=full: all 8 in one fit (about 8 minutes of CPU); the
# default fits 3 with the other 5 set to the truth.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
pdrig=./build/app/pdrig
sample=recordings/twin-session.h5
py=/usr/bin/python3

echo "SYNTHETIC DATA: $sample is a twin experiment, made by pdrig's simulator (config/sim/twin-rig.json)"
echo "  and a sensor model (scripts/twin_sensor_model.py), not measured on a bench. Its particles ran at"
echo "  REDUCED stiffness (Young's moduli x 0.001): its fill effects are the reduced-stiffness model's."
echo

# Live acquisition with the live twin: start the daemon on loopback (ephemeral ports)
# with the quick case as its simulation (config/rig-twin.json, docs/live-twin.md), queue
# the 300 rpm points at 0 and 90 %, replay the sample session into it as a sensor would,
# wait for the two points, fetch the served report (measured against simulated), stop
# it cleanly (SIGTERM: the other queued points are not simulated) and analyse the file
# it recorded; the round trip is sample-exact, so its table equals the one printed below.
live="$out/live"
rm -rf "$live"
mkdir -p "$live"
frames=$($py -c "import h5py, sys; print(int(h5py.File(sys.argv[1])['sensors/bearing-cap'].attrs['sample_count']))" "$sample")
$pdrig serve --config config/rig-twin.json --recording-folder "$live" --ephemeral-ports \
  --port-file "$live/ports.json" --log-level warn 2> "$live/serve.log" &
serve_pid=$!
trap 'kill "$serve_pid" 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -s "$live/ports.json" ] && break; sleep 0.1; done
port_of() { grep -o "\"$1\": [0-9]*" "$live/ports.json" | grep -o '[0-9]*$'; }
http() {  # METHOD PATH [BODY]: the response body
  local body="${3:-}"
  exec 3<>"/dev/tcp/127.0.0.1/$(port_of http_port)"
  printf '%s %s HTTP/1.0\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n%s' "$1" "$2" "${#body}" "$body" >&3
  sed '1,/^\r$/d' <&3
  exec 3<&-
}
http POST /api/sim/points '{"points": [{"speed_rpm": 300, "filling_rate": 0}, {"speed_rpm": 300, "filling_rate": 0.9}]}' > /dev/null
$pdrig replay "$sample" --to "127.0.0.1:$(port_of binary_tcp_port)" --speed max --quiet
for _ in $(seq 100); do http GET /api/status | grep -q "\"frames_recorded\":$frames" && break; sleep 0.1; done
echo "live twin: simulating the quick case at 300 rpm, 0 and 90 % beside acquisition (GET /api/sim) ..."
points300() { http GET /api/sim | grep -o '"label":"300rpm-\(0\|90\)%"[^}]*"state":"[a-z]*"'; }
for _ in $(seq 1800); do
  [ "$(points300 | grep -c '"state":"done"')" -ge 2 ] && break
  points300 | grep -q '"state":"failed"' && { echo "live twin: a 300 rpm point failed (see $live/sim.json)"; break; }
  sleep 1
done
http GET /api/sim > "$live/sim.json"
name=$(basename "$(grep -o '"session_file": "[^"]*"' "$live/ports.json" | cut -d'"' -f4)")
http GET "/report?session=$name" > "$live/report.html"
kill -TERM "$serve_pid"
wait "$serve_pid"
trap - EXIT
session=$(ls "$live"/*.h5)
$pdrig analyze "$session" --out "$live/analysis" --quiet > "$live/analysis.txt"
echo "live acquisition: the sample session replayed through pdrig serve into $session;"
echo "  its analysis is in $live/analysis/ (same table as below); the live twin's points"
echo "  are in $live/sim.json, the served report with the simulated curves in $live/report.html"
echo

echo "analysis of the SYNTHETIC twin session (a best filling rate is named only where the points show one"
echo "beyond their spread: docs/analysis-json.md, \"Best filling rate\"):"
$pdrig analyze "$sample" --out "$out" --quiet | sed -n '/by filling rate (rows)/,$p'
echo

# Calibration (docs/calibrate.md): fit the eight parameters the twin rig changes, from the
# quick case's nominal values, to the twin's no-particle runs, then print them beside the
# truth the session records (its true.* attributes). The fitted model is the rig model with
# the parts a test engineer knows (config/sim/demo-fit.json): the FE driver body on a
# coarser mesh than the twin's (16 against 12 mm), the sensor's anti-alias filter, its
# mounting resonance (--sensor-response, its calibration sheet). The twin stays richer
# (finer mesh, its own sensor filter on a 25.6 kHz model, noise, 16-bit ADC), so the fit is
# not the same model run twice. What the fit leaves out, and why (recordings/README.md):
#   1000 rpm: the twin's response there is chaotic (a 1e-9 change of the load diverges to
#     full amplitude within 0.1 s), so no single simulated record can match it bin for bin;
#   above 2500 Hz: the sensor's anti-alias filter rolls off and its noise is not white;
#   bins more than 30 dB below a spectrum's peak: between the lines the PSD of a 0.32 s
#     record depends on where the record starts against the shafts' angles.
# By default three of the eight parameters are fitted on the 300 rpm run, the other five set
# to their true values (known, as from a separate test of the rig; what the test TwinSession.*
# runs): about two minutes of CPU, and it recovers the three within their std. A real user
# does not know the truth: MODE=staged fits all eight from the NOMINAL values in two stages,
# the first one's calibrated case the second one's start:
#   stage 1, the 300 rpm run: driver bearing stiffness, mesh damping, transmission error at
#     orders 1 and 2, by a global design (32 Sobol points, 2 local starts): the bearing
#     stiffness moves the driver's lateral mode across mesh harmonics, each crossing a ridge
#     of the objective, so a local fit from the nominal 5e8 N/m stops at one; the other four
#     stay at their nominal values;
#   stage 2, the 300 and 600 rpm runs: all eight, a local fit (Levenberg-Marquardt) from
#     stage 1's result.
# Its cost and result are in recordings/README.md ("What calibration makes of it"). MODE=full
# fits all eight at once on 300 and 600 rpm: at 4b76509, before calibrate's zoom stage
# (f017b6d), 505 s of CPU, ending in a local minimum (driver bearing stiffness 6.4e8 against
# the true 1.2e9 N/m) that its verdict named; not rerun since.
mode=${MODE:-short}
fit=(--config config/sim/demo-fit.json --sensor-response config/sensor/twin-mounting.csv
     --band 10:2500 --dynamic-range-db 30)
all8=(--parameter gear_pair.driver.bearing_stiffness_n_per_m=2.5e8:2.5e9
      --parameter gear_pair.mesh_damping_ratio=0.03:0.2
      --parameter gear_pair.transmission_error.0.amplitude_um=0.5:20
      --parameter gear_pair.transmission_error.1.amplitude_um=0.2:10
      --parameter gear_pair.transmission_error.2.amplitude_um=0.1:5
      --parameter housing.driver.stiffness_n_per_m.0=1.5e9:1e10
      --parameter housing.driver.stiffness_n_per_m.1=1.5e9:1e10
      --parameter housing.driver.stiffness_n_per_m.2=7.5e8:5e9)
if [ "$mode" = short ]; then
  fit+=(--speed-rpm 300 --set calibration=null --global-evaluations -1 --starts 1 --local-evaluations 30
        --refine-iterations 6
        --parameter gear_pair.mesh_damping_ratio=0.03:0.2 --parameter gear_pair.transmission_error.0.amplitude_um=0.5:20
        --parameter gear_pair.transmission_error.1.amplitude_um=0.2:10)
  for key in gear_pair.driver.bearing_stiffness_n_per_m gear_pair.transmission_error.2.amplitude_um \
             housing.driver.stiffness_n_per_m.0 housing.driver.stiffness_n_per_m.1 housing.driver.stiffness_n_per_m.2; do
    fit+=(--set "$key=$($py -c "import h5py, sys; print(repr(float(h5py.File(sys.argv[1]).attrs['true.' + sys.argv[2]])))" "$sample" "$key")")
  done
  echo "calibrating config/sim/demo-fit.json (3 parameters, the other 5 set to the truth; MODE=staged: all 8 from"
  echo "  the nominal values) on the 300 rpm no-particle run of the SYNTHETIC twin session (progress on stderr) ..."
elif [ "$mode" = staged ]; then
  echo "calibrating config/sim/demo-fit.json from its nominal values on the no-particle runs of the SYNTHETIC"
  echo "  twin session (progress on stderr), stage 1 of 2: 4 parameters on the 300 rpm run (global design) ..."
  $pdrig calibrate "$sample" "${fit[@]}" --speed-rpm 300 --set calibration=null "${all8[@]:0:8}" \
    --global-evaluations 32 --starts 2 --local-evaluations 30 --refine-iterations 6 \
    --out "$out/calibrated-stage1.json" --json > "$out/calibration-stage1.json"
  $py scripts/truth_table.py "$sample" "$out/calibration-stage1.json" "$out/calibrated-stage1.json" | tee "$out/calibration-stage1.txt"
  echo
  echo "stage 2 of 2: all 8 parameters on the 300 and 600 rpm runs, a local fit from stage 1's case ..."
  fit=("${fit[@]:2}" --config "$out/calibrated-stage1.json" --speed-rpm 300,600 "${all8[@]}"
       --global-evaluations -1 --starts 1 --local-evaluations -1 --refine-iterations 8)
else
  fit+=(--speed-rpm 300,600 --global-evaluations 32 --starts 1 --local-evaluations 48 --refine-iterations 8)
  echo "calibrating config/sim/demo-fit.json (MODE=full: 8 parameters) on the 300 and 600 rpm no-particle runs"
  echo "  of the SYNTHETIC twin session (progress on stderr; before calibrate's zoom stage it took 505 s of CPU"
  echo "  and ended in a local minimum; the verdict below says whether this run reaches the floor) ..."
fi
$pdrig calibrate "$sample" "${fit[@]}" --out "$out/calibrated.json" --json > "$out/calibration.json"
$py scripts/truth_table.py "$sample" "$out/calibration.json" "$out/calibrated.json" | tee "$out/calibration.txt"
echo

# Prediction with the calibrated case: the particle run at 300 rpm and 90 % is simulated, not
# fitted (one DEM point with the FE body, a few minutes), with its no-particle partner; the
# nominal fit case is simulated at 0 % for the before/after figures.
rm -rf "$out/sim-calibrated.h5.points"
echo "predicting the 300 rpm, 90 % run with the calibrated case (one DEM point, a few minutes) ..."
$pdrig sweep --config "$out/calibrated.json" --speed-rpm 300 --fill 0.9 \
  --out "$out/sim-calibrated.h5" --quiet > /dev/null
$pdrig sim --config config/sim/demo-fit.json --speed-rpm 300 --fill 0 --out "$out/sim-nominal.h5" --quiet
$pdrig report "$sample" --sim "$out/sim-calibrated.h5" \
  --uncalibrated-sim "$out/sim-nominal.h5" --out "$out/report" --quiet \
  --title "pdrig demo: calibrated fit case against the SYNTHETIC twin-experiment session (known truth)"
echo "report: the simulated side has one filled point, so it names no best filling rate"
echo "  (\"1 filled point(s): no optimum\"); the fit case's particles, like the twin's, are at reduced stiffness."
echo
echo "demo outputs in $(pwd)/$out"
echo "report: $(pwd)/$out/report/report.html"
