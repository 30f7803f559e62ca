#!/usr/bin/env bash
# The main job on the embedded default: installs dependencies, builds, analyses the
# shipped sample session (synthetic bench data, 3 speeds x 12 filling rates), prints
# the RMS table with the best filling rate per speed, and writes everything to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
./build/app/pdrig analyze recordings/synthetic-bench-session.h5 --out "$out" --quiet
echo
echo "demo outputs in $(pwd)/$out"
