#!/usr/bin/env bash
# The RRS ablation on rain-tiny's default (mask geometry tokens): no retargeting, linear and
# RRS label sets on the ladder's 80 DART demonstrations, 2 training seeds, id / object /
# layout splits of 20 episodes. Two lanes share the 2 cores. Resumable: a step whose output
# exists is skipped. Usage:
#   bash docs/results/ablation_geometry/run_ablation.sh LADDER_WORKDIR WORKDIR
# LADDER_WORKDIR is run_ladder.sh's (its demo, plain dataset, splits20 and seed-0 plain run).
set -euo pipefail
L=${1:?ladder workdir}; W=${2:-ablation_geometry}
RRS=${RRS:-.venv/bin/rrs}
export MUJOCO_GL=${MUJOCO_GL:-egl} OMP_NUM_THREADS=1
mkdir -p "$W/runs" "$W/logs"
step() { local out=$1; shift; if [ -e "$out" ]; then echo "skip: $*"; else echo "$ $*"; /usr/bin/time -f "  %e s" "$@"; fi; }
data() { [ "$1" = plain ] && echo "$L/plain" || echo "$W/$1"; }

augment() {  # $1 method: retarget label sets on top of the plain annotation
  step "$W/$1" $RRS augment "$L/plain" --out "$W/$1" --method "$1" --seed 0 --quiet \
    --json "$W/augment_$1.json"
}
train() {  # $1 variant, $2 seed (seed 0 plain is the ladder's rung b: same data, budget, seed)
  if [ "$1$2" = plain0 ] && [ -e "$L/runs/b_geometry/config.json" ]; then
    [ -e "$W/runs/plain_s0" ] || ln -s "$(realpath "$L/runs/b_geometry")" "$W/runs/plain_s0"
    return
  fi
  step "$W/runs/$1_s$2/config.json" $RRS train "$(data "$1")" --preset rain-tiny \
    --random-encoder --out "$W/runs/$1_s$2" --overwrite --seed "$2" --stage1-steps 8000 \
    --stage2-steps 1000 --num-workers 0 --device cpu --groups-per-batch 8 --image-shift 2 \
    --cache-frames 24000 --quiet --json "$W/runs/$1_s$2.json"
}
evaluate() {  # $1 variant, $2 seed: closed loop on three splits, open-loop plan end, probe
  step "$W/eval_$1_s$2.json" $RRS eval "$W/runs/$1_s$2" --variants "$1" \
    --split "$L/splits20/id.json" "$L/splits20/object.json" "$L/splits20/layout.json" \
    --render-size 64 --completion-filter median3 --open-loop --probe --quiet \
    --json "$W/eval_$1_s$2.json" --table "$W/eval_$1_s$2.md"
}
job() { train "$1" "$2" && evaluate "$1" "$2"; }

{ augment linear; job linear 0; job plain 0; job plain 1; job rrs 1; } > "$W/logs/lane1.log" 2>&1 &
{ augment rrs; job rrs 0; job linear 1; } > "$W/logs/lane2.log" 2>&1 &
wait
echo "ablation done: $W/eval_*.md"
