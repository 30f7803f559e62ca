#!/bin/sh
# The time step's convergence set of docs/dem-config.md ("The Rayleigh fraction the study
# uses"): pdrig bed-response on the paper slice at REAL stiffness, 300 rpm, 88 %, radial and
# tangential, the settings of scripts/bed_convergence.sh's points (25.6 kHz output, 40-12000 Hz,
# 0.1 s in 4 periods, the coupled case's 7.31 m/s^2), with the record run at 0.3, 0.2 and 0.1
# of the Rayleigh time FROM ONE SETTLED STATE: the bed settles (and passes the transient
# period) at 0.6 T_R, then --record-step-divisor 2, 3 and 6. The three records then differ by
# the step alone, not by the different beds each step's settling would leave. One point per
# file; a point whose file exists is skipped, so the script resumes where it stopped.
#   usage: scripts/step_convergence.sh [--help] [OUT_DIR]     (default out/step; from the project
#          root of a built tree; env PDRIG, default build/app/pdrig; NICE, default 19)
#   then:  /usr/bin/python3 scripts/bed_response_table.py OUT_DIR/*.h5
# Cost: about 10 minutes of one core for the six points on a quiet machine.
set -e
case ${1:-} in -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0;; esac
PDRIG=${PDRIG:-build/app/pdrig}
OUT=${1:-out/step}
NICE=${NICE:-19}
[ -x "$PDRIG" ] || { echo "step_convergence.sh: $PDRIG is not an executable pdrig (set PDRIG)" >&2; exit 2; }
mkdir -p "$OUT"
CASE=config/sim/paper-rig-calibrated.json
SLICE="--set damper.periodic_z_m=[0,0.0058] --set damper.walls.length_m=0.0058 --set damper.walls.caps=false --set damper.walls.axial_divisions=2"
COMMON="--set flexible_body=null --set output.sample_rate_hz=25600 --band 40:12000 --duration-s 0.1 --periods 4 --threads 1 --quiet"
for dir in radial tangential; do
  for k in 2 3 6; do
    f="$OUT/step-300-88-$dir-k$k.h5"
    [ -e "$f" ] && continue
    echo "$(date -u +%H:%M:%S) start $f (record at 0.6 T_R / $k)"
    OMP_NUM_THREADS=1 nice -n "$NICE" "$PDRIG" bed-response --config $CASE $SLICE $COMMON \
      --set damper.stiffness_scale=1 --set damper.time_step.rayleigh_fraction=0.6 \
      --set output.warmup_revolutions=0.5 --level-m-s2 7.31 --speed-rpm 300 --fill 88% \
      --direction $dir --record-step-divisor $k --out "$f" --json > "$f.json"
    echo "$(date -u +%H:%M:%S) done $f"
  done
done
