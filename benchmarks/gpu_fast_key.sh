# usage: bash benchmarks/gpu_fast_key.sh A|B  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# The A/Bs of two host-side levers of the Warp control step (benchmarks/NOTES.md, session 40):
# hebijax.warp_ffi's fast FFI entry (HEBIJAX_WARP_FAST_KEY=1) against Warp's own handler, and the
# refresh by MJX's JAX kinematics (env.JAX_REFRESH_UNDER_WARP), in two calls on one warm machine:
#   A (~200 s on an H200): warp_fast_key.py at B = 3 with each entry (its "calls by path" must
#     show the fast entry engaged), then step_trace.py at B = 3 with the fast entry, shipped and
#     with --jax-refresh (Warp's own handler's trace at B = 3: session 40, 4.08 ms per step)
#   B (~250 s): the walk's program, end_to_end.py E = 3 (the shipped U = 4): fast entry, Warp's
#     own handler, fast entry + the JAX refresh (the last --no-write: a variant)
#   C (~200 s): B without the fast entry (session 41 found it gains nothing): the walk's program,
#     end_to_end.py E = 3, Warp's own handler, shipped and with the JAX refresh (--no-write),
#     then step_trace.py at B = 3 with the JAX refresh (J1, J2 in NOTES.md, session 40)
# Session 40 ran a first version (warp_ffi_key.py, one step_trace), whose fast path never
# engaged. Logs and the RESULTS.md sections it appended go to $OUT.
source benchmarks/gpu_setup.sh || exit 1
cd benchmarks
LOG=$OUT/fast_key_$1.log
e2e_jax_refresh() {  # the walk's E = 3 chunk with the JAX refresh (a variant: --no-write); $1: fast entry
  HEBIJAX_WARP_FAST_KEY=$1 timeout 150 python3 -c "
import sys; sys.path.insert(0, '.')
import step_trace, end_to_end
with step_trace.jax_refresh():
    end_to_end.main(sys.argv[1:])" --creatures daisy4 --lanes 3 --chunks 2 --no-write 2>&1 | grep -v "^\s*$" | tail -12 | tee -a $LOG
}
case "$1" in
  A)
    for v in 0 1; do
      HEBIJAX_WARP_FAST_KEY=$v python3 warp_fast_key.py --batch 3 --steps 400 --reps 3 2>&1 | tail -6 | tee -a $LOG
    done
    HEBIJAX_WARP_FAST_KEY=1 timeout 120 python3 step_trace.py --impl warp --creature daisy4 --batch 3 --steps 20 --jax-refresh 2>&1 | grep "^|" | head -60 | tee -a $LOG ;;
  B)
    for v in 1 0; do
      HEBIJAX_WARP_FAST_KEY=$v timeout 150 python3 end_to_end.py --creatures daisy4 --lanes 3 --chunks 2 2>&1 | grep -v "^\s*$" | tail -20 | tee -a $LOG
    done
    e2e_jax_refresh 1 ;;
  C)
    HEBIJAX_WARP_FAST_KEY=0 timeout 150 python3 end_to_end.py --creatures daisy4 --lanes 3 --chunks 2 2>&1 | grep -v "^\s*$" | tail -20 | tee -a $LOG
    e2e_jax_refresh 0
    HEBIJAX_WARP_FAST_KEY=0 timeout 120 python3 step_trace.py --impl warp --creature daisy4 --batch 3 --steps 20 --jax-refresh 2>&1 | grep "^|" | head -60 | tee -a $LOG ;;
  *) echo "gpu_fast_key.sh: part '$1': allowed A, B or C" >&2; exit 2 ;;
esac
cd .. && diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_fast_key_$1.md
