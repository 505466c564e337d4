# usage: bash benchmarks/gpu_fast_key.sh  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# The A/B of hebijax.warp_ffi's fast FFI entry against Warp's own handler, in one call (~420 s on
# an H200): warp_fast_key.py at B = 3 with each entry (its "calls by path" must show the fast
# entry engaged), step_trace.py at B = 3 with the fast entry (the gaps before each Warp call;
# Warp's own handler's trace is session 40's, 4.08 ms, `docs/results/session40_gpu/`), and the
# walk's program (end_to_end.py E = 3, the shipped U = 4) with each entry. Session 40 ran the
# first version (with warp_ffi_key.py, no step_trace), whose fast path never engaged.
# Logs and the RESULTS.md sections it appended go to $OUT.
source benchmarks/gpu_setup.sh || exit 1
cd benchmarks
: > $OUT/fast_key.log
for v in 0 1; do
  HEBIJAX_WARP_FAST_KEY=$v python3 warp_fast_key.py --batch 3 --steps 400 --reps 3 2>&1 | tail -6 | tee -a $OUT/fast_key.log
done
HEBIJAX_WARP_FAST_KEY=1 timeout 90 python3 step_trace.py --impl warp --creature daisy4 --batch 3 --steps 20 2>&1 | grep "^|" | head -40 | tee -a $OUT/fast_key.log
for v in 1 0; do
  HEBIJAX_WARP_FAST_KEY=$v timeout 200 python3 end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 2>&1 | grep -v "^\s*$" | tail -25 | tee -a $OUT/fast_key.log
done
cd .. && diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_fast_key.md
