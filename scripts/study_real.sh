#!/usr/bin/env bash
# The filling-rate study at REAL stiffness (docs/study.md "The study at real stiffness"):
# the paper rig's damper as a 5.8 mm periodic slice (2908 spheres at 88 %, loads x 22.4),
# Young's moduli unscaled, the FE gear body in the loop two way with deforming cavity
# walls (flexible_body.coupling two_way, elastic_walls full), the energy balance written
# with every run (a run whose balance does not close is flagged on stderr and is not used).
# Each phase is one `pdrig sweep` (its fill-0 baseline included) with its own point store,
# so an interrupted phase resumes where it stopped: run the script again.
#
# usage: scripts/study_real.sh [--help] OUTDIR PHASE...
#   PHASE   dt        300 rpm, 88 %, DEM step 0.1 / 0.2 / 0.3 of the Rayleigh time (which step
#                     the study can use: docs/dem-config.md "The time step at real stiffness")
#           fills-RPM the study's fills at RPM (300, 600 or 1000), seed 1
#           seeds-RPM seeds 2 and 3 at 85, 87, 88, 89, 90, 92 % at RPM
#           driven-RPM, friction-RPM, mode-RPM, frozen-RPM: the controls at 85, 88, 92 %
#                     (damper in the driven gear; wall friction 0.1 and 0.3; the body's first
#                     mode, the 1999 Hz torsion nearest the bed's resonances, at 0.9 and 1.1
#                     times its frequency; the bed frozen after the warm-up, coupling.frozen_bed:
#                     added mass only)
#   env     PDRIG (default build/app/pdrig), RAYLEIGH (the study's fraction, default 0.2),
#           NICE (default 19)
# Example: scripts/study_real.sh out/real dt fills-300
set -euo pipefail

usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; }
if [[ $# -lt 1 || $1 == -h || $1 == --help ]]; then usage; exit $([[ $# -lt 1 ]] && echo 2 || echo 0); fi
out=$1; shift
[[ $# -ge 1 ]] || { echo "study_real.sh: no PHASE given (dt, fills-RPM, seeds-RPM, ...; see --help)" >&2; exit 2; }
PDRIG=${PDRIG:-build/app/pdrig}
RAYLEIGH=${RAYLEIGH:-0.2}
NICE=${NICE:-19}
[[ -x $PDRIG ]] || { echo "study_real.sh: $PDRIG is not an executable pdrig (set PDRIG)" >&2; exit 2; }
mkdir -p "$out"

CASE=config/sim/paper-rig-calibrated.json
COMMON=(--set 'damper.periodic_z_m=[0,0.0058]' --set damper.walls.length_m=0.0058
        --set damper.walls.caps=false --set damper.walls.axial_divisions=2
        --set damper.stiffness_scale=1 --set flexible_body.coupling=two_way
        --set flexible_body.elastic_walls=full --set output.energy_balance=true)
FILLS=0.6,0.8,0.85,0.87,0.88,0.89,0.9,0.92,0.95  # pdrig sweep runs them in this (ascending) order
SEED_FILLS=0.85,0.87,0.88,0.89,0.9,0.92
CONTROL_FILLS=0.85,0.88,0.92

# Whole driver revolutions, warm-up + recorded, as in the E/1000 study.
revolutions() {
  case $1 in
    300) echo "--set output.warmup_revolutions=1 --set output.revolutions=1" ;;
    600) echo "--set output.warmup_revolutions=2 --set output.revolutions=1" ;;
    1000) echo "--set output.warmup_revolutions=3 --set output.revolutions=2" ;;
    *) echo "study_real.sh: speed '$1' is not 300, 600 or 1000 rpm" >&2; return 2 ;;
  esac
}

# sweep NAME RPM FILLS [--set ...]: one phase, logged with its command and wall time.
sweep() {
  local name=$1 rpm=$2 fills=$3; shift 3
  local revs
  revs=$(revolutions "$rpm")
  # shellcheck disable=SC2086
  local cmd=(nice -n "$NICE" env OMP_NUM_THREADS=1 "$PDRIG" sweep --config "$CASE" "${COMMON[@]}" $revs
             --speed-rpm "$rpm" --fill "$fills" --jobs 1 --out "$out/$name.h5" "$@")
  echo "== $name: ${cmd[*]}" | tee -a "$out/commands.log"
  local t0=$SECONDS
  "${cmd[@]}"
  echo "== $name: done in $((SECONDS - t0)) s" | tee -a "$out/commands.log"
}

for phase in "$@"; do
  rate=(--set "damper.time_step.rayleigh_fraction=$RAYLEIGH")
  case $phase in
    dt) for f in 0.1 0.2 0.3; do sweep "dt$f-300" 300 0.88 --set "damper.time_step.rayleigh_fraction=$f"; done ;;
    fills-*) sweep "$phase" "${phase#fills-}" "$FILLS" "${rate[@]}" ;;
    seeds-*) for s in 2 3; do sweep "seed$s-${phase#seeds-}" "${phase#seeds-}" "$SEED_FILLS" "${rate[@]}" \
               --set "damper.particles.seed=$s"; done ;;
    driven-*) sweep "$phase" "${phase#driven-}" "$CONTROL_FILLS" "${rate[@]}" --set coupling.damper_gear=driven \
                --set housing.sensor.housing=driven --set output.sensor_gear=driven --set output.revolutions=3 ;;
    friction-*) for mu in 0.1 0.3; do sweep "wallmu$mu-${phase#friction-}" "${phase#friction-}" "$CONTROL_FILLS" \
                  "${rate[@]}" --set "damper.interactions.1.sliding_friction=$mu"; done ;;
    frozen-*) sweep "$phase" "${phase#frozen-}" "$CONTROL_FILLS" "${rate[@]}" --set coupling.frozen_bed=true ;;
    mode-*) for f in 0.9 1.1; do sweep "mode1x$f-${phase#mode-}" "${phase#mode-}" "$CONTROL_FILLS" "${rate[@]}" \
              --set "flexible_body.mode_shift={\"mode\":1,\"factor\":$f}"; done ;;
    *) echo "study_real.sh: unknown phase '$phase' (see --help)" >&2; exit 2 ;;
  esac
done
