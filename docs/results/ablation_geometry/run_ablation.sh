#!/usr/bin/env bash
# The RRS ablation on rain-tiny's default (mask geometry tokens): no retargeting, linear and
# RRS label sets on the ladder's 80 DART demonstrations, training seeds 0 and 1, id / object /
# layout splits of 20 episodes, the checkpoints' own switching rule (0.7 twice, raw readings).
# Two lanes share the 2 cores. Resumable: a step whose output exists is skipped. Usage:
#   bash docs/results/ablation_geometry/run_ablation.sh LADDER_WORKDIR WORKDIR
# LADDER_WORKDIR is run_ladder.sh's: its demo, plain dataset and splits20, and its rung (b),
# which is the plain variant's seed 0 (same data, budget and seed), with its id and layout
# evaluation (eval_b_geometry.json).
set -euo pipefail
L=${1:?ladder workdir}; W=${2:-ablation_geometry}
RRS=${RRS:-.venv/bin/rrs}
export MUJOCO_GL=${MUJOCO_GL:-egl} OMP_NUM_THREADS=1
mkdir -p "$W/runs" "$W/logs"
step() { local out=$1; shift; if [ -e "$out" ]; then echo "skip: $*"; else echo "$ $*"; /usr/bin/time -f "  %e s" "$@"; fi; }
data() { [ "$1" = plain ] && echo "$L/plain" || echo "$W/$1"; }
S=$L/splits20

augment() {  # $1 method: retarget label sets on top of the plain annotation
  step "$W/$1" $RRS augment "$L/plain" --out "$W/$1" --method "$1" --seed 0 --quiet \
    --json "$W/augment_$1.json"
}
ln -sfn "$(realpath "$L/runs/b_geometry")" "$W/runs/plain_s0"  # rung (b) is plain, seed 0
train() {  # $1 variant, $2 seed
  [ "$1$2" = plain0 ] && return
  while pgrep -f "rrs train .* --out $W/runs/$1_s$2 " > /dev/null; do sleep 30; done
  step "$W/runs/$1_s$2/config.json" $RRS train "$(data "$1")" --preset rain-tiny \
    --random-encoder --out "$W/runs/$1_s$2" --overwrite --seed "$2" --stage1-steps 8000 \
    --stage2-steps 1000 --num-workers 0 --device cpu --groups-per-batch 8 --image-shift 2 \
    --cache-frames 24000 --quiet --json "$W/runs/$1_s$2.json"
}
evaluate() {  # $1 variant, $2 seed, $3 name, then split files: closed loop, open loop, probe
  step "$W/eval_$1_s$2$3.json" $RRS eval "$W/runs/$1_s$2" --variants "$1" --split "${@:4}" \
    --render-size 64 --open-loop --probe --quiet --json "$W/eval_$1_s$2$3.json" \
    --table "$W/eval_$1_s$2$3.md"
}
all3() { train "$1" "$2" && evaluate "$1" "$2" "" "$S/id.json" "$S/object.json" "$S/layout.json"; }

lane1() { augment linear; all3 linear 0; all3 plain 1; all3 rrs 1; }
lane2() { augment rrs; all3 rrs 0; evaluate plain 0 _object "$S/object.json"; all3 linear 1; }
case ${LANE:-both} in  # LANE=1, LANE=2 or LANE="VARIANT SEED" runs that in the foreground
  1) lane1; exit ;;
  2) lane2; exit ;;
  both) ;;
  *) all3 $LANE; exit ;;
esac
lane1 > "$W/logs/lane1.log" 2>&1 &
lane2 > "$W/logs/lane2.log" 2>&1 &
wait
echo "ablation done: $W/eval_*.md"
