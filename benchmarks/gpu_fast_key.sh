# usage: bash benchmarks/gpu_fast_key.sh  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# Session 40's A/B of hebijax.warp_ffi's fast FFI entry against Warp's own handler, in one call:
# warp_ffi_key.py (the host's key cost, this host), warp_fast_key.py at B = 3 with each entry
# (digests must be equal), and the walk's program (end_to_end.py E = 3, the shipped U = 4) with
# each entry. Logs and the RESULTS.md sections it appended go to $OUT.
source benchmarks/gpu_setup.sh || exit 1
cd benchmarks
python3 warp_ffi_key.py 2>&1 | tail -12 | tee $OUT/fast_key.log
for v in 0 1; do
  HEBIJAX_WARP_FAST_KEY=$v python3 warp_fast_key.py --batch 3 --steps 400 --reps 3 2>&1 | tail -6 | tee -a $OUT/fast_key.log
done
for v in 1 0; do
  HEBIJAX_WARP_FAST_KEY=$v timeout 200 python3 end_to_end.py --creatures daisy4 --lanes 3 --chunks 1 2>&1 | grep -v "^\s*$" | tail -25 | tee -a $OUT/fast_key.log
done
cd .. && diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_fast_key.md
