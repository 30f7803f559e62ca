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

# Live acquisition: start the daemon on loopback (ephemeral ports), replay the sample
# session into it as a sensor would, stop it cleanly (SIGTERM) and analyse the file it
# recorded; the round trip is sample-exact, so its table equals the one printed below.
live="$out/live"
rm -rf "$live"
mkdir -p "$live"
$pdrig serve --config config/rig.json --recording-folder "$live" --ephemeral-ports \
  --port-file "$live/ports.json" --log-level warn 2> "$live/serve.log" &
serve_pid=$!
trap 'kill "$serve_pid" 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -s "$live/ports.json" ] && break; sleep 0.1; done
port_of() { grep -o "\"$1\": [0-9]*" "$live/ports.json" | grep -o '[0-9]*$'; }
$pdrig replay recordings/synthetic-bench-session.h5 --to "127.0.0.1:$(port_of binary_tcp_port)" --speed max --quiet
status() { exec 3<>"/dev/tcp/127.0.0.1/$(port_of http_port)"; printf 'GET /api/status HTTP/1.0\r\n\r\n' >&3; cat <&3; exec 3<&-; }
for _ in $(seq 100); do status | grep -q '"frames_recorded":294912' && break; sleep 0.1; done
kill -TERM "$serve_pid"
wait "$serve_pid"
trap - EXIT
session=$(ls "$live"/*.h5)
$pdrig analyze "$session" --out "$live/analysis" --quiet > "$live/analysis.txt"
echo "live acquisition: sample session replayed through pdrig serve into $session;"
echo "  its analysis is in $live/analysis/ (same table as below)"
echo
$pdrig analyze recordings/synthetic-bench-session.h5 --out "$out" --quiet
echo
# Quick simulation case (300 rpm, no particles and 88 %: gear model + DEM damper slice).
$pdrig sim --config config/sim/quick.json --out "$out/sim-quick.h5" --quiet
$pdrig report recordings/synthetic-bench-session.h5 --sim "$out/sim-quick.h5" --out "$out/report" --quiet
echo
echo "demo outputs in $(pwd)/$out"
echo "report: $(pwd)/$out/report/report.html"
