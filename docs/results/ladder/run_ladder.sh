#!/usr/bin/env bash
# The diagnostic ladder: one dataset, one budget, one seed; rungs differ only in what the
# policy is given. Resumable: a step whose output exists is skipped. Usage:
#   bash docs/results/ladder/run_ladder.sh WORKDIR
set -euo pipefail
W=${1:-ladder}
RRS=${RRS:-.venv/bin/rrs}
export MUJOCO_GL=${MUJOCO_GL:-egl} OMP_NUM_THREADS=1
mkdir -p "$W/runs"
step() { local out=$1; shift; if [ -e "$out" ]; then echo "skip: $*"; else echo "$ $*"; /usr/bin/time -f "  %e s" "$@"; fi; }

# 80 DART demonstrations (40 layouts, each clean and once perturbed), joint-absolute, 64 px
step "$W/demo" $RRS demo-data --out "$W/demo" --episodes 80 --seed 0 --resolution 64 \
  --action-space joint --joint-noise 0.03 --noisy-copies 1 --workers 2 --quiet
step "$W/plain" $RRS annotate "$W/demo" --out "$W/plain" --registry tabletop --workers 2 --quiet
step "$W/splits20" .venv/bin/python -m examples.evaluation.builder --episodes 20 --out "$W/splits20"

# rung (c): today's image + mask (the paper's TCE); rung (b): + target geometry tokens;
# rung (a): + the true interaction point (privileged: the upper bound of control)
train() {  # $1 rung name, then its model flags
  step "$W/runs/$1/config.json" $RRS train "$W/plain" --preset rain-tiny --random-encoder \
    --out "$W/runs/$1" --overwrite --seed 0 --stage1-steps 8000 --stage2-steps 1000 \
    --num-workers 0 --device cpu --groups-per-batch 8 --image-shift 2 --cache-frames 24000 \
    "${@:2}" --quiet --json "$W/runs/$1.json"
}
train c_tce --no-target-geometry > "$W/train_c.log" 2>&1 &
train b_geometry --target-geometry > "$W/train_b.log" 2>&1 &
train a_privileged --no-target-geometry --privileged-target > "$W/train_a.log" 2>&1 &
wait
for r in c_tce b_geometry a_privileged; do
  [ -e "$W/runs/$r/config.json" ] || { echo "training $r failed: see $W/train_*.log"; exit 1; }
done

evaluate() {  # $1 rung: closed loop on id and layout, open-loop plan end, probe, switching
  step "$W/eval_$1.json" $RRS eval "$W/runs/$1" --variants "$1" \
    --split "$W/splits20/id.json" "$W/splits20/layout.json" --render-size 64 --open-loop \
    --probe --switching --quiet --json "$W/eval_$1.json" --table "$W/eval_$1.md"
}
for r in c_tce b_geometry a_privileged; do evaluate $r > "$W/eval_$r.log" 2>&1 & done
wait
echo "ladder done: $W/eval_*.md"
