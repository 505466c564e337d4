# usage: bash benchmarks/gpu_unroll_check.sh  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# Session 39's CPU-side changes on a card, in one call (~500 s on an H200), most decisive first
# (predictions S1-S3 and the physics.timed ones in benchmarks/NOTES.md, session 39):
#   1. step_trace.py --impl warp, Daisy4, B = 15 and B = 3, the shipped substep loop beside the
#      unrolled variant (--substep-unroll): XLA kernels per control step and the env step's wall
#   2. warp_ffi_key.py on this machine's host CPU (the Python key of each Warp call)
#   3. end_to_end.py at E = 3, U = 4 with --trace-steps 20 (the walk's program; 6.04 s per chunk
#      on session 39's H200), shipped and with the substeps unrolled (step_trace.substep_unroll)
#   4. physics.py --impl warp at B = 15 and 4096 with the untimed first call
# Brings back $OUT/unroll_check.log and the RESULTS.md sections it appended.
# A CPU smoke (writes RESULTS.md: restore it with git checkout):
#   GPU_TRAIN_INSTALLED=1 PY=.venv/bin/python OUT=/tmp/o SMOKE=1 bash benchmarks/gpu_unroll_check.sh
source benchmarks/gpu_setup.sh || exit 1
if [ -n "$SMOKE" ]; then IMPL=jax; TINY=--tiny; STEPS=2; E2E_T=1
else IMPL=warp; TINY=; STEPS=20; E2E_T=20; fi
step() { echo "== $1 ($(date -u +%T) UTC)"; shift; timeout "$@"; echo "== exit status $?"; }
{
  step "step_trace B = 15, loop and unrolled" 150 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 15 --steps $STEPS --substep-unroll
  step "step_trace B = 3, loop and unrolled" 90 $PY benchmarks/step_trace.py --impl $IMPL --creature daisy4 --batch 3 --steps $STEPS --substep-unroll
  step "warp_ffi_key (host CPU)" 60 $PY benchmarks/warp_ffi_key.py
  # shellcheck disable=SC2086
  step "end_to_end E = 3 (shipped)" 150 $PY benchmarks/end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 $TINY --trace-steps $E2E_T
  # shellcheck disable=SC2086
  step "end_to_end E = 3, substeps unrolled (--no-write)" 150 $PY -c "
import sys; sys.path.insert(0, 'benchmarks')
import step_trace, end_to_end
with step_trace.substep_unroll():
    end_to_end.main(sys.argv[1:])" --creatures daisy4 --lanes 3 --chunks 1 $TINY --trace-steps $E2E_T --no-write
  if [ -z "$SMOKE" ]; then
    step "physics --impl warp" 90 $PY benchmarks/physics.py --impl warp --creatures daisy4 --batch 15,4096 --steps 50 --reps 3 --skip-raw --mjc-steps 5000
  fi
} 2>&1 | grep --line-buffered -v "^Module " | tee $OUT/unroll_check.log
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_unroll_check.md
