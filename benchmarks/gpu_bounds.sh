# usage: bash benchmarks/gpu_bounds.sh  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# What bounds a small training program's control step (the Daisy4 walk: 3 lanes, U = 4, Warp),
# in one call (~420 s on an H200), each step under its own timeout, the most decisive first:
#   1. step_trace.py --impl warp at B = 3 and 15: the env step's kernels by kind (Warp's,
#      XLA's fusions, copies) and its idle gaps, charged to the kernel after each
#   2. learner_trace.py at a Daisy4 lane's sizes, E = 1, 3, 15: the update's kernel chain
#   3. end_to_end.py at E = 3, the shipped U = 4 (the walk's own program)
#   4. end_to_end.py at E = 105, U = 1 (issue 8's 2 ms target row)
#   5. end_to_end.py at E = 3 with XLA's command buffers over loops (WHILE, CONDITIONAL)
# Brings back $OUT/bounds.log and the RESULTS.md sections it appended ($OUT/RESULTS_bounds.md).
# A CPU smoke (writes RESULTS.md: restore it with git checkout):
#   GPU_TRAIN_INSTALLED=1 PY=.venv/bin/python OUT=/tmp/o SMOKE=1 bash benchmarks/gpu_bounds.sh
source benchmarks/gpu_setup.sh || exit 1
if [ -n "$SMOKE" ]; then IMPL=jax; TINY=--tiny; STEPS=2; BIG=2
else IMPL=warp; TINY=; STEPS=20; BIG=105; fi
step() { echo "== $1 ($(date -u +%T) UTC)"; shift; timeout "$@"; echo "== exit status $?"; }
LOOPS="--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUBLASLT,CUSTOM_CALL,CUDNN,WHILE,CONDITIONAL"
{
  step "step_trace --impl $IMPL, B = 3" 60 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 3 --steps $STEPS
  step "step_trace --impl $IMPL, B = 15" 60 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 15 --steps $STEPS
  # shellcheck disable=SC2086
  step "learner_trace" 90 $PY benchmarks/learner_trace.py --lanes 1,3,15 $TINY
  # shellcheck disable=SC2086
  step "end_to_end E = 3 (shipped)" 110 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 $TINY
  # shellcheck disable=SC2086
  step "end_to_end E = $BIG, U = 1" 150 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes $BIG --chunks 1 $TINY --set agent.learner_steps_per_env_step=1
  # shellcheck disable=SC2086
  XLA_FLAGS="$LOOPS" step "end_to_end E = 3, command buffers over loops" 110 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 $TINY
} 2>&1 | grep --line-buffered -v "^Module " | tee $OUT/bounds.log
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_bounds.md
