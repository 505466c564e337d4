"""Probe: would a float16 replay (`agent.obs_16bit`) change the learner's updates?

Issue 8 asks to keep replay observations in 16 bits where it does not change learning. A
float16 replay hands the learner every observation rounded to float16 (about 3 significant
digits); nothing else changes. This probe measures that rounding on a trained run's own replay:

1. the rounding itself, per observation dimension: the RMS error against that dimension's spread
   (std over the sampled observations), and the worst dimension;
2. what it does to one learner step: each batch's critic and policy gradients (the update's
   first half, `agent.update_gradients`, with the same value-sample and policy-sample keys) on
   the float32 observations and on the same observations rounded to float16. Their relative
   difference ||g16 - g32|| / ||g32|| is set beside the relative difference between the
   gradients of two independent batches, the sampling noise every update has anyway.

The float16-vs-float32 column is the change relative to the gradient itself. Sampling noise
averages out over updates; rounding does not (the same observation rounds the same way every
time), so the probe also compares the batches' mean gradients: the systematic part. A change far
below both is evidence, not proof, that learning is unchanged; only a learning A/B measures that
(the GPU queue's). It also prints what float16 saves: the replay's bytes per lane.

Usage:
    python benchmarks/obs16_probe.py /tmp/runs/cpu_dog_stand_s101 [--batches 64] [--lane 0]
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np


def rounding_stats(obs: np.ndarray) -> dict:
    """obs [N, O] float32 -> the float16 rounding's per-dimension RMS error relative to each
    dimension's std (dimensions with std 0 are left out), its max and median, the dimension of
    the max, and the largest absolute error."""
    obs = np.asarray(obs, np.float32)
    err = obs.astype(np.float16).astype(np.float32) - obs  # [N, O]
    rms = np.sqrt(np.mean(err**2, axis=0))  # [O]
    std = np.std(obs, axis=0)  # [O]
    live = std > 0
    rel = np.where(live, rms / np.where(live, std, 1.0), 0.0)  # [O]
    return {
        "max_rel": float(rel.max()),
        "median_rel": float(np.median(rel[live])) if live.any() else 0.0,
        "argmax_rel": int(rel.argmax()),
        "max_abs": float(np.abs(err).max()),
        "live_dims": int(live.sum()),
    }


def dimension_name(layout: dict[str, slice], dim: int) -> str:
    """'name[i]' of observation dimension `dim` in `env.obs_layout`'s named slices."""
    for name, sl in layout.items():
        if sl.start <= dim < sl.stop:
            return f"{name}[{dim - sl.start}]"
    return f"dimension {dim}"


def relative_difference(a, b) -> float:
    """||a - b|| / ||b|| over every leaf of two same-structured trees (0 when both are 0)."""
    import optax

    diff, norm = tree_norm(optax.tree.sub(a, b)), tree_norm(b)
    return diff / norm if norm > 0 else float(diff > 0)


def tree_norm(tree) -> float:
    """The L2 norm over every leaf of a tree."""
    import optax

    return float(optax.tree.norm(tree))


def round_obs(seg):
    """The batch `seg` with its observations rounded to float16 (and back to float32), as a
    float16 replay would hand them to the learner (`replay.sample` casts to float32)."""
    import jax.numpy as jnp

    return seg.replace(obs=seg.obs.astype(jnp.float16).astype(jnp.float32))


def gradients_fn(parts):
    """Jitted fn(lane state, seg, key) -> ((grad_q, grad_pi), (loss_q, loss_pi)) with the
    value and policy sample keys split from `key` as one learner step does."""
    import jax

    from hebijax.sacx import agent

    def fn(st, seg, key):
        k_v, k_pi = jax.random.split(key)
        grads, losses, _ = agent.update_gradients(parts, st, seg, k_v, k_pi)
        return grads, losses

    return jax.jit(fn)


def replay_bytes(replay) -> tuple[int, int]:
    """(bytes of one lane's replay as stored, of the same replay with float16 observations)."""
    import common

    total, obs = common.tree_bytes(replay), replay.data.obs
    return total, total - obs.size * obs.dtype.itemsize + obs.size * 2


TABLE_ROWS = 8  # batches shown one per row; the medians and means are over all of them
HEAD = (
    "| batch | critic: float16 vs float32 | critic: batch vs batch | policy: float16 vs float32 "
    "| policy: batch vs batch | critic loss rel. change | policy loss rel. change |\n"
    "|---|---|---|---|---|---|---|"
)


def batch_row(i: int, g32, g16, g_other, l32, l16) -> tuple[str, tuple[float, float]]:
    """A table row for batch i and its (critic, policy) ratios of rounding to sampling noise."""
    q16, q_noise = relative_difference(g16[0], g32[0]), relative_difference(g_other[0], g32[0])
    p16, p_noise = relative_difference(g16[1], g32[1]), relative_difference(g_other[1], g32[1])
    pairs = zip(l32, l16, strict=True)
    dl = [abs(float(b) - float(a)) / max(abs(float(a)), 1e-12) for a, b in pairs]  # losses
    row = (
        f"| {i} | {q16:.2e} | {q_noise:.2e} | {p16:.2e} | {p_noise:.2e} | {dl[0]:.2e} "
        f"| {dl[1]:.2e} |"
    )
    return row, (q16 / max(q_noise, 1e-30), p16 / max(p_noise, 1e-30))


def compare(parts, st, batches: int):
    """Batches 0..batches-1 of lane state `st`: (table rows of the first TABLE_ROWS, ratios
    [batches, 2] of rounding to sampling noise (critic, policy), the observations seen [N, O]
    per batch, the sums over batches of (g32, g16), the sums of (|g32_q|, |g32_pi|))."""
    import jax

    from hebijax import replay as rb

    grads = gradients_fn(parts)
    sample = jax.jit(lambda r, k: rb.sample(r, k, parts.config.batch_size))
    base = jax.random.key(12345)
    rows, ratios, seen, sums, norm_sum = [], [], [], None, np.zeros(2)
    for i in range(batches):
        k_seg, k_other, k_upd = jax.random.split(jax.random.fold_in(base, i), 3)
        seg, other = sample(st.replay, k_seg), sample(st.replay, k_other)
        g32, l32 = grads(st, seg, k_upd)
        g16, l16 = grads(st, round_obs(seg), k_upd)
        g_other, _ = grads(st, other, k_upd)
        g32, g16, g_other, l32, l16 = jax.device_get((g32, g16, g_other, l32, l16))
        row, ratio = batch_row(i, g32, g16, g_other, l32, l16)
        sums = (g32, g16) if sums is None else jax.tree.map(np.add, sums, (g32, g16))
        norm_sum += [tree_norm(g32[0]), tree_norm(g32[1])]
        rows += [row] if i < TABLE_ROWS else []
        ratios.append(ratio)
        seen.append(np.asarray(seg.obs).reshape(-1, seg.obs.shape[-1]))
    return rows, np.asarray(ratios), seen, sums, norm_sum


def main(argv=None) -> None:
    import common
    import jax

    from hebijax import env as henv
    from hebijax import render
    from hebijax import replay as rb
    from hebijax.sacx import agent

    p = argparse.ArgumentParser(prog="obs16_probe", description=__doc__.splitlines()[0])
    p.add_argument("workdir", type=pathlib.Path)
    p.add_argument("--lane", type=int, default=0)
    p.add_argument("--batches", type=int, default=64, help="batches compared (the table shows 8)")
    p.add_argument("--no-write", action="store_true", help="do not append to RESULTS.md")
    args = p.parse_args(argv)

    exp, state, host = render.restore_run(args.workdir)
    if not 0 <= args.lane < exp.num_lanes:
        raise SystemExit(
            f"obs16_probe: --lane={args.lane}: the run has lanes 0-{exp.num_lanes - 1}"
        )
    st = jax.tree.map(lambda x: x[args.lane], state)
    if st.replay.data.obs.dtype != np.float32:
        raise SystemExit(
            f"obs16_probe: {args.workdir}'s replay holds {st.replay.data.obs.dtype} observations"
            " (agent.obs_16bit): nothing to compare; probe a float32 run"
        )
    parts = agent.build(exp.agent_config, exp.env_fns)
    rows, ratios, seen, sums, norm_sum = compare(parts, st, args.batches)
    r = rounding_stats(np.concatenate(seen))
    signal = [tree_norm(sums[0][j]) / norm_sum[j] for j in (0, 1)]  # |mean g| / mean |g|
    stored, half = replay_bytes(st.replay)
    body = "\n".join(
        [
            f"- run: `{args.workdir}` lane {args.lane}, checkpoint after chunk "
            f"{host.get('chunk', '?')}, {int(rb.size(st.replay))} committed segments, batch "
            f"{parts.config.batch_size} x {parts.config.segment_length} steps",
            f"- rounding over the {len(seen)} sampled batches' observations: RMS error / std "
            f"median {r['median_rel']:.2e}, max {r['max_rel']:.2e} (dimension "
            f"{r['argmax_rel']} of {exp.env_fns.obs_dim}, "
            f"{dimension_name(henv.obs_layout(exp.creature, exp.env_config), r['argmax_rel'])}; "
            f"{r['live_dims']} non-constant); "
            f"largest absolute error {r['max_abs']:.3g}",
            "",
            HEAD,
            *rows,
            "",
            f"- rounding / sampling noise, median over the {args.batches} batches: critic "
            f"{np.median(ratios[:, 0]):.2e}, policy {np.median(ratios[:, 1]):.2e} (max "
            f"{ratios[:, 0].max():.2e}, {ratios[:, 1].max():.2e})",
            f"- the mean gradient over the {args.batches} batches, float16 vs float32 (the "
            f"systematic part): critic {relative_difference(sums[1][0], sums[0][0]):.2e}, "
            f"policy {relative_difference(sums[1][1], sums[0][1]):.2e}; the mean's norm is "
            f"{signal[0]:.2f} (critic) and {signal[1]:.2f} (policy) of a batch's (pure noise: "
            f"about {1 / np.sqrt(args.batches):.2f})",
            f"- one lane's replay at this budget: {stored / 2**20:.1f} MiB as float32 "
            f"observations, {half / 2**20:.1f} MiB with float16 ({half / stored:.2f}x)",
            "",
        ]
    )
    title = "float16 replay observations: rounding vs the learner's sampling noise"
    common.emit(title, body, args.no_write)


if __name__ == "__main__":
    main()
