#!/usr/bin/env bash
# Wall time of `pdrig calibrate` (target: 3-6 parameters on three speeds in under
# 2 minutes on 2 cores), side by side with the same calibration on one thread (the
# parallel speed-up of evaluating each candidate's speeds at once).
# A stand-in measured session is the quick case's gear pair (0.16 s records, 300/600/1000
# rpm, no particles) simulated with known parameters plus 2 % noise
# (tests/verification/calibrate/make_measured.py); the calibration starts from the case.
# usage: bash bench/calibrate/calibrate_bench.sh [PDRIG] [PARAMETERS: 3|6]   (from the repository root)
set -euo pipefail
pdrig=${1:-./build/app/pdrig}
n=${2:-6}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
/usr/bin/python3 - "$dir" <<'EOF'
import json, sys
d = sys.argv[1]
c = json.load(open("config/sim/quick.json"))
c["runs"] = {"speeds_rpm": [300, 600, 1000], "filling_rates": [0]}
json.dump(c, open(d + "/nominal.json", "w"), indent=1)
g = c["gear_pair"]
g["driver"]["bearing_stiffness_n_per_m"] *= 1.6
g["mesh_damping_ratio"] *= 0.6
g["transmission_error"][0]["amplitude_um"] *= 1.3
g["driven"]["bearing_stiffness_n_per_m"] *= 0.8
json.dump(c, open(d + "/truth.json", "w"), indent=1)
EOF
"$pdrig" sim --quiet --config "$dir/truth.json" --out "$dir/truth.h5" > /dev/null
/usr/bin/python3 tests/verification/calibrate/make_measured.py "$dir/truth.h5" "$dir/measured.h5" --noise 0.02
params=(--parameter gear_pair.driver.bearing_stiffness_n_per_m=1e8:5e9
        --parameter gear_pair.mesh_damping_ratio=0.01:0.2
        --parameter gear_pair.transmission_error.0.amplitude_um=0.5:20)
if [ "$n" = 6 ]; then
  params+=(--parameter gear_pair.driven.bearing_stiffness_n_per_m=2e8:1e10
           --parameter gear_pair.driver.bearing_damping_ratio=0.005:0.2
           --parameter damper.stiffness_scale=1e-4:1e-2)
fi
for jobs in 2 1; do
  start=$(date +%s.%N)
  "$pdrig" calibrate --quiet --json "$dir/measured.h5" --config "$dir/nominal.json" --out "$dir/cal.json" \
    --jobs "$jobs" "${params[@]}" > "$dir/result-$jobs.json"
  end=$(date +%s.%N)
  wall=$(echo "$end - $start" | bc)
  evals=$(/usr/bin/python3 -c "import json; print(json.load(open('$dir/result-$jobs.json'))['evaluations'])")
  echo "calibrate: $n parameters, 3 speeds, --jobs $jobs: ${wall} s wall, $evals evaluations"
  eval "wall_$jobs=$wall"
done
/usr/bin/python3 -c "import json; r = json.load(open('$dir/result-2.json')); print(json.dumps(r, indent=1))"
echo "speed-up of 2 threads over 1: $(echo "scale=2; $wall_1 / $wall_2" | bc)x (load: $(cut -d' ' -f1-3 /proc/loadavg))"
