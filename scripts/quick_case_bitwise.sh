#!/usr/bin/env bash
# Behaviour-unchanged check: the quick case simulated by two pdrig builds must give the
# same session, bit for bit (every dataset; attributes except the writing run's times, timings and
# version, see scripts/session_bitwise.py). Attributes that only the NEW build writes (a figure
# it adds, such as the runs' gamma_*) are listed and not compared: everything the OLD build
# wrote must be in the NEW session unchanged.
# usage: scripts/quick_case_bitwise.sh OLD_PDRIG NEW_PDRIG [CASE.json]
#   e.g. scripts/quick_case_bitwise.sh /tmp/pdrig-325fa65 build/app/pdrig
# Both run single-threaded (OMP_NUM_THREADS=1) on the same case file (default: this
# tree's config/sim/quick.json); exit status 0 when the sessions are equal.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD_PDRIG NEW_PDRIG [CASE.json]" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
old=$1 new=$2 case_file=${3:-$here/config/sim/quick.json}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
OMP_NUM_THREADS=1 "$old" sim --config "$case_file" --quiet --out "$tmp/old.h5" >/dev/null
OMP_NUM_THREADS=1 "$new" sim --config "$case_file" --quiet --out "$tmp/new.h5" >/dev/null
/usr/bin/python3 "$here/scripts/session_bitwise.py" --allow-added-attributes "$tmp/old.h5" "$tmp/new.h5"
