# usage: bash benchmarks/gpu_session39.sh A|B  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# Session 39's queue (docs/results/session38_gpu/README.md), two calls of <= 600 s each:
#   A: step_trace.py --impl warp, Daisy4, B = 15 and 105, with MuJoCo Warp's graph conditional
#      off (graph_conditional=0) and, on the same machine, the shipped default beside it (G1-G3)
#      and the control step's refresh as a whole mjx.forward (before session 39; R1, R2)
#   B: end_to_end.py at E = 3, U = 4, one chunk traced (--trace-steps 20), under the fixed update
#      loop (shipped), the dynamic one, and the fixed one with graph_conditional=0 (F1-F3)
# Brings back $OUT/session39_$1.log and the RESULTS.md sections it appended.
# CPU smoke (writes RESULTS.md: restore it with git checkout):
#   GPU_TRAIN_INSTALLED=1 PY=.venv/bin/python OUT=/tmp/o SMOKE=1 bash benchmarks/gpu_session39.sh A
source benchmarks/gpu_setup.sh || exit 1
if [ -n "$SMOKE" ]; then IMPL=jax; TINY=--tiny; STEPS=2; BIG=4; GC=; T=1
else IMPL=warp; TINY=; STEPS=20; BIG=105; GC="--warp-opt graph_conditional=0"; T=20; fi
step() { echo "== $1 ($(date -u +%T) UTC)"; shift; timeout "$@"; echo "== exit status $?"; }
{
if [ "$1" = A ]; then
  # the first Warp build on a fresh machine takes ~60 s: the first step has the longest limit
  # shellcheck disable=SC2086
  step "step_trace B = 15, graph_conditional=0" 150 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 15 --steps $STEPS $GC
  step "step_trace B = 15, shipped and refresh = mjx.forward" 150 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 15 --steps $STEPS --refresh-forward
  # shellcheck disable=SC2086
  step "step_trace B = $BIG, graph_conditional=0" 150 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch $BIG --steps $STEPS $GC
  step "step_trace B = $BIG, shipped and refresh = mjx.forward" 180 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch $BIG --steps $STEPS --refresh-forward
else
  # shellcheck disable=SC2086
  step "end_to_end E = 3, fixed loop (shipped)" 170 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 $TINY --trace-steps $T
  # shellcheck disable=SC2086
  step "end_to_end E = 3, dynamic loop" 170 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 $TINY --trace-steps $T --set agent.update_loop=dynamic
  if [ -z "$SMOKE" ]; then
    step "end_to_end E = 3, fixed loop, graph_conditional=0" 170 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 --trace-steps $T --set physics_warp_opt=graph_conditional=0
  fi
fi
} 2>&1 | grep --line-buffered -v "^Module " | tee "$OUT/session39_$1.log"
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > "$OUT/RESULTS_session39_$1.md"
