# usage: bash benchmarks/gpu_speed_queue.sh [LANES]  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# Session 37's speed questions in one call (~450 s on an H200, each step under its own timeout,
# so one that hangs costs only its share; the most decisive first): where the shipped program's
# control step goes.
#   1. end_to_end.py at E = LANES, the shipped U = 4 and U = 1 (U1 in NOTES.md)
#   2. step_trace.py --impl warp: the env step under Warp at B = LANES, traced (R4, R5 in NOTES.md)
#   3. kernel_count.py --impl warp: the XLA around Warp as this card compiles it (the CPU's
#      structure: 1,658 instructions per control step, 502 zero-size)
#   4. learner.py at a Daisy4 single-task lane's own sizes (K 1, obs 166, act 12), E = 1, 6, 15
# Default LANES 15. Brings back $OUT/speed_queue.log and the RESULTS.md sections it appended
# ($OUT/RESULTS_speed_queue.md). A CPU smoke (writes RESULTS.md: restore it with git checkout):
#   GPU_TRAIN_INSTALLED=1 PY=.venv/bin/python OUT=/tmp/o SMOKE=1 bash benchmarks/gpu_speed_queue.sh 1
source benchmarks/gpu_setup.sh || exit 1
E=${1:-15}
# SMOKE=1: the CPU's stand-ins (JAX physics, Warp's CPU back end, tiny sizes), to test this script
if [ -n "$SMOKE" ]; then IMPL=jax; WARP_CPU=--warp-cpu; TINY=--tiny; STEPS=2; RATES="--matmul-n 256 --stream-mb 16"
else IMPL=warp; WARP_CPU=; TINY=; STEPS=20; RATES=; fi
step() { echo "== $1 ($(date -u +%T) UTC)"; shift; timeout "$@"; echo "== exit status $?"; }
{
  for u in "" "--set agent.learner_steps_per_env_step=1"; do  # the shipped U = 4, then U = 1
    # shellcheck disable=SC2086
    step "end_to_end ${u:-(shipped)}" 150 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes $E --chunks 1 $TINY $u
  done
  step "step_trace --impl $IMPL" 120 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch $E --steps $STEPS
  # shellcheck disable=SC2086
  step "kernel_count --impl warp" 90 $PY benchmarks/kernel_count.py --impl warp $WARP_CPU --creature daisy4 --batch $E
  # shellcheck disable=SC2086
  step "learner at Daisy4 sizes" 120 $PY benchmarks/learner.py --lanes 1,6,$E --obs-dim 166 --act-dim 12 --tasks 1 $TINY $RATES
} 2>&1 | grep --line-buffered -v "^Module " | tee $OUT/speed_queue.log
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_speed_queue.md
