#!/bin/sh
# Wall time of one simulated revolution of the paper slice at 300 rpm with the FE driver body
# in the loop (issue 24's benchmark), beside the DEM's own figure on the same slice.
# The run: `pdrig sim` of config/sim/paper-rig-calibrated.json as docs/study.md slices it
# (5.8 mm periodic slice, 2908 spheres at 88 %, load x 22.4), real stiffness (the case's:
# DEM step 0.2 T_R = 2.65e-7 s), 300 rpm, the case's FE gear body in the loop (one way, the
# cavity walls following its rigid part), one DEM thread. A whole revolution (0.2 s, about
# 755,000 DEM steps) takes tens of minutes, so by default the script simulates WARMUP + RECORD
# revolutions twice, RECORD and 2 RECORD (default 0.01 + 0.02 and 0.01 + 0.04: 0.006 and 0.01
# s, about 23,000 and 38,000 steps) and scales the difference of the two runs' wall times to
# one revolution: set-up (the FE body's model build, about 20 s, and the fill) and warm-up
# cancel. The same difference of the run's own split (attributes wall_time_* of
# /simulation/run_0000) gives the loop's time (DEM, FE body, gear model), which set-up time
# does not disturb; the whole run's difference adds the coupling and output but carries
# whatever the set-up's time varied between the runs on a loaded machine. Printed first: the DEM alone on the benchmark slice (`dem_bench --geom
# slice --no-liggghts --threads 1`, particle-steps per second), so a change of the DEM shows
# beside the revolution it buys. Also the runs' CPU time (one thread: the work, which other jobs
# on the machine hardly change), the same difference per revolution. The bed in these runs is freshly filled and still falling
# onto the wall (the study warms up for a whole revolution): the per-step cost of a settled
# bed differs by its contact count.
# Not a test, and its absolute times are only comparable on a quiet machine (check `uptime`).
#   bench/dem/revolution_bench.sh [PDRIG [DEM_BENCH]]     (from the project root of a built tree)
#   WARMUP=0.2 RECORD=0.1 bench/dem/revolution_bench.sh  (a settled bed, longer stretches)
#   THREADS=2 bench/dem/revolution_bench.sh              (DEM threads of the pdrig runs, default 1;
#                                                          their CPU time is then the threads' sum)
set -e
PDRIG=${1:-build/app/pdrig}
DEM_BENCH=${2:-build/bench/dem/dem_bench}
WARMUP=${WARMUP:-0.01}
RECORD=${RECORD:-0.02}
RPM=300
THREADS=${THREADS:-1}
CASE=config/sim/paper-rig-calibrated.json
SLICE="--set damper.periodic_z_m=[0,0.0058] --set damper.walls.length_m=0.0058 --set damper.walls.caps=false --set damper.walls.axial_divisions=2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "uptime: $(uptime)"
echo "DEM alone (dem_bench, benchmark slice, real stiffness, 1 thread):"
"$DEM_BENCH" --geom slice --nwarm 200 --nprod 1000 --no-liggghts --threads 1 | grep -E '^(workload|pdrig )'
RECORD2=$(/usr/bin/python3 -c "print(2 * $RECORD)")
for rec in "$RECORD" "$RECORD2"; do
  echo "pdrig sim: paper slice, 300 rpm, 88 %, real stiffness, FE body in the loop, $WARMUP + $rec revolutions, $THREADS DEM thread(s) ..."
  # The run's CPU time (user + system) beside its wall time: at one thread it is the work.
  OMP_NUM_THREADS=$THREADS /usr/bin/python3 -c 'import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(r.ru_utime + r.ru_stime)' "$PDRIG" sim --config $CASE $SLICE --set damper.stiffness_scale=1 \
    --set output.warmup_revolutions=$WARMUP --set output.revolutions=$rec --speed-rpm $RPM --fill 0.88 \
    --quiet --out "$tmp/r$rec.h5" > "$tmp/cpu$rec"
done
/usr/bin/python3 - "$tmp/r$RECORD.h5" "$tmp/r$RECORD2.h5" "$RECORD" "$RPM" "$THREADS" <<'PY'
import os
import sys
import h5py
short, long_, record, rpm = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
threads = int(sys.argv[5])
def run(path):
    with h5py.File(path, "r") as f:
        a = dict(f["simulation/run_0000"].attrs)
    a["rest"] = a["wall_time_total_s"] - a["wall_time_dem_s"] - a["wall_time_flexible_s"] - a["wall_time_gear_s"]
    head, name = os.path.split(path)  # r<revolutions>.h5 beside cpu<revolutions>
    a["cpu_s"] = float(open(os.path.join(head, "cpu" + name[1:-3])).read())
    return a
a, b = run(short), run(long_)
assert "wall_time_flexible_s" in b, "the run has no FE body in the loop"
rev_s = 60.0 / rpm
steps_per_rev = rev_s / b["dem_dt_s"]
per_rev = lambda k: (b[k] - a[k]) / record  # the extra `record` revolutions, scaled to one
print("particles %d, DEM dt %.3g s, coupling interval %.3g s, stiffness scale %g" % (
    b["particles"], b["dem_dt_s"], b["coupling_interval_s"], b["stiffness_scale"]))
print("wall time of the runs: %.1f s and %.1f s, CPU time %.1f s and %.1f s (the second %.3g revolutions longer)" % (
    a["wall_time_total_s"], b["wall_time_total_s"], a["cpu_s"], b["cpu_s"], record))
loop = per_rev("wall_time_dem_s") + per_rev("wall_time_flexible_s") + per_rev("wall_time_gear_s")
total = per_rev("wall_time_total_s")
print("one revolution at %g rpm (%.3g s simulated, %.0f DEM steps), scaled from %.3g revolutions:" % (
    rpm, rev_s, steps_per_rev, record))
print("  loop (DEM + FE body + gear model): %.0f s of wall time (DEM %.0f s, FE body %.1f s, gear model %.1f s; "
      "%.3g particle-steps/s in the DEM)" % (loop, per_rev("wall_time_dem_s"), per_rev("wall_time_flexible_s"),
                                              per_rev("wall_time_gear_s"),
                                              b["particles"] * steps_per_rev / per_rev("wall_time_dem_s")))
print("  whole run: %.0f s (the loop plus the coupling and output; the difference of the two runs' wall times, "
      "so it also carries any change of their set-up time%s)" % (
          total, ": it did change, read the loop's figure" if total < loop else ""))
print("  CPU time of the whole run (%s): %.0f s" % (
    "one thread: the work itself, steadier than wall time on a loaded machine" if threads == 1 else
    "%d threads: their sum, waiting in barriers included" % threads, per_rev("cpu_s")))
PY
