# usage: bash benchmarks/gpu_f12_ab.sh SECONDS  (device machine, after gpu_warp_stage.sh; carry
# [".whl"] on the machine's first call, GPU_TRAIN_INSTALLED=1 on the later ones)
# Finding 12's A/B (docs/results/README.md; the rule in docs/results/session41_gpu/README.md):
# Daisy4 WalkForward, Warp physics, 9 lanes = 3 arms x seeds 0-2: base (the shipped learner),
# clip (agent.policy_grad_clip=10), rate (agent.policy_kl_dual_rate=0.001), trained in
# /tmp/runs/d4_f12 for SECONDS by gpu_train.sh in a call of CALL_S (default 590) seconds; a
# rerun on the same warm machine resumes. Then benchmarks/kl_spikes.py --by-arm scores the arms
# so far into $OUT/f12_arms.md (the metrics also come back in gpu_train.sh's d4_f12.tar.gz).
export GPU_TRAIN_INSTALLED=${GPU_TRAIN_INSTALLED:-}
source benchmarks/gpu_setup.sh || exit 1
export GPU_TRAIN_INSTALLED=1
CALL_S=$(( ${CALL_S:-590} - SECONDS - 10 )) bash benchmarks/gpu_train.sh single_task.py:daisy4,walk_forward \
  d4_f12 "$1" --config.physics_impl=warp --config.log.keep_checkpoints=1 \
  --config.log.checkpoint_min_interval_s=240 \
  "--config.arms=base;clip:policy_grad_clip=10;rate:policy_kl_dual_rate=0.001"
timeout 10 python3 benchmarks/kl_spikes.py /tmp/runs/d4_f12 --by-arm > $OUT/f12_arms.md 2>&1
tail -n 8 $OUT/f12_arms.md
