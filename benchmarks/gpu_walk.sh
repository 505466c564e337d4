# usage: bash benchmarks/gpu_walk.sh SECONDS  (device machine, after gpu_warp_stage.sh; carry [".whl"])
# Issue 9's Daisy4 WalkForward at its 480-episode budget (3 seeds, the shipped learner, Warp
# physics) in /tmp/runs/d4_walk, one <= 600 s call at a time on one warm machine; a rerun resumes.
# The first call on a machine first A/Bs hebijax.warp_ffi's fast FFI entry against Warp's own
# handler (warp_fast_key.py, B = 3, 400 control steps, each entry in its own process) and keeps
# the choice in /tmp/walk_fast_key for the later calls: the fast entry only if it engaged on
# >= 99 % of the calls and its control step is below 0.97x Warp's own (it launches Warp's own
# graphs: no numerical change). Session 41 measured 1.00x: Warp's own handler. Then
# gpu_train.sh for SECONDS (less the A/B's time on the first call) in a call of CALL_S (default
# 590) seconds in all.
# WALK_FAST_KEY=0|1 skips the A/B with that choice (a later session's calls).
# FK_STEPS (default 400) sets the A/B's control steps (a CPU smoke test; then nothing is
# appended to RESULTS.md).
# Afterwards gpu_run_out.sh d4_walk K brings the workdir back in pieces.
export GPU_TRAIN_INSTALLED=${GPU_TRAIN_INSTALLED:-}
source benchmarks/gpu_setup.sh || exit 1
export GPU_TRAIN_INSTALLED=1
BUDGET=$1
[ -z "$WALK_FAST_KEY" ] || echo "$WALK_FAST_KEY" > /tmp/walk_fast_key  # a choice made before: no A/B
if [ ! -f /tmp/walk_fast_key ]; then
  for v in 0 1; do
    (cd benchmarks && HEBIJAX_WARP_FAST_KEY=$v timeout 150 python3 warp_fast_key.py --batch 3 \
      --steps ${FK_STEPS:-400} --reps 3 ${FK_STEPS:+--no-write} --json /tmp/fk_$v.json) 2>&1 \
      | grep -E "^\||Error" | tee -a $OUT/fast_key.log
  done
  python3 - > /tmp/walk_fast_key 2>>$OUT/fast_key.log <<'PY'
import json
own, fast = (json.load(open(f"/tmp/fk_{v}.json")) for v in (0, 1))
paths = fast["paths"]  # a callable's first call is Warp's own (it captures the graph)
engaged = paths.get("fast", 0) >= 0.99 * sum(paths.values()) > 0
print(int(engaged and fast["ms"] < 0.97 * own["ms"]))
PY
  [ -s /tmp/walk_fast_key ] || echo 0 > /tmp/walk_fast_key
  echo "gpu_walk: fast entry chosen: $(cat /tmp/walk_fast_key) ($SECONDS s into the call)" | tee -a $OUT/fast_key.log
  BUDGET=$(( BUDGET - SECONDS ))
  diff /tmp/RESULTS.before benchmarks/RESULTS.md | sed -n 's/^> //p' > $OUT/RESULTS_fast_key.md
fi
[ $BUDGET -ge 60 ] || { echo "gpu_walk: $BUDGET s left for training: none run" | tee -a $OUT/d4_walk.log; exit 0; }
export HEBIJAX_WARP_FAST_KEY=$(cat /tmp/walk_fast_key)
echo "gpu_walk: HEBIJAX_WARP_FAST_KEY=$HEBIJAX_WARP_FAST_KEY, training $BUDGET s" | tee -a $OUT/d4_walk.log
CALL_S=$(( ${CALL_S:-590} - SECONDS )) bash benchmarks/gpu_train.sh single_task.py:daisy4,walk_forward d4_walk $BUDGET \
  --config.physics_impl=warp --config.log.keep_checkpoints=1 --config.log.checkpoint_min_interval_s=240
du -sh /tmp/runs/d4_walk | tee -a $OUT/d4_walk.log
