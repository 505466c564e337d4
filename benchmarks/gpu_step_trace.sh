# usage: [IMPL=jax|warp] bash benchmarks/gpu_step_trace.sh [LANES] [CREATURE]  (device machine; carry [".whl"])
# A jax.profiler trace of the env step at the shipped solver tolerance (1e-8) and at 1e-4, read
# back by step_trace.py: kernels run per control step, GPU busy share, idle gap per kernel, and
# the solver trips per physics step that the count implies, from kernel_count.py's H100 count
# for daisy4 at B = 15 (4,325 kernels at 1 trip, +1,990 per further trip; NOTES.md, session 30;
# for another creature or batch pass BASE= and PER_TRIP= from kernel_count.py on that card).
# Defaults: LANES 15,105, CREATURE daisy4. Brings back $OUT/trace.log and the RESULTS.md sections
# it appended ($OUT/RESULTS_trace.md). Predictions: NOTES.md ("What the solver's trips are",
# R1-R3). ~300 s.
source benchmarks/gpu_setup.sh || exit 1
E=${1:-15,105}; C=${2:-daisy4}; IMPL=${IMPL:-jax}  # IMPL=warp: after gpu_warp_stage.sh
{
  for B in ${E//,/ }; do
    TRIPS=""
    if [ "$C" = daisy4 ] && [ "$B" = 15 ] && [ -z "$BASE" ]; then TRIPS="--base 4325 --per-trip 1990"; fi
    if [ -n "$BASE" ]; then TRIPS="--base $BASE --per-trip $PER_TRIP"; fi
    # shellcheck disable=SC2086
    $PY benchmarks/step_trace.py --impl $IMPL --creature $C --batch $B --steps 20 --opt tolerance=1e-8 --opt tolerance=1e-4 $TRIPS
  done
} 2>&1 | tee $OUT/trace.log
diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_trace.md
