#!/usr/bin/env bash
# The main job on the embedded default: installs dependencies, builds, analyses the
# shipped sample session (synthetic bench data, 3 speeds x 12 filling rates), prints
# the RMS table with the best filling rate per speed, simulates the quick case and
# writes the comparison report. Everything goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
pdrig=./build/app/pdrig

$pdrig analyze recordings/synthetic-bench-session.h5 --out "$out" --quiet
echo
$pdrig sim --config config/sim/gear-baseline.json --out "$out/sim-baseline.h5" --quiet
$pdrig report recordings/synthetic-bench-session.h5 --sim "$out/sim-baseline.h5" --out "$out/report" --quiet
echo
echo "demo outputs in $(pwd)/$out"
echo "report: $(pwd)/$out/report/report.html"
