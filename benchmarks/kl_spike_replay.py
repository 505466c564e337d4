"""Finding 12's mechanism replayed: learner updates from a run's checkpoint, the trust-region
weight forced to an event's value, with and without the policy gradient clip or the
normalised trust region (agent.policy_kl_normalize).

Restores one lane of a run (`hebijax.render.restore_run`: its TrainState with the replay, Adam
state and target copies) and runs --updates learner updates on its replay alone (no new data)
in a jitted scan, in variants: the weight as checkpointed (control), and the mean KL weight
set to each --weights value (an event reaches ~1e3) with each --clips value (0: off) and each
--normalize value (0: off, 1: on) and each --rates value (the trust region's dual rate,
agent.policy_kl_dual_rate; default: the lane's own); the program compiles in whatever a
variant uses. Every
variant starts from the same state and keys. Prints, per variant, the KL to the target
policy, the policy's gradient norm, the adapted weight and the norm of Adam's second moment
of the policy every --every updates, and the longest run of updates with the KL below
--frozen-kl (0.1): the policy held at its target copy.

Usage:
    python benchmarks/kl_spike_replay.py --workdir /tmp/wk/d4_walk [--lane 0] [--updates 3000]
        [--weights 1000] [--clips 0,10] [--normalize 0] [--rates 0.001] [--every 250]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

import jax
import jax.numpy as jnp
import numpy as np
import optax

from hebijax import render
from hebijax.sacx import agent


def run_updates(parts, lane_state, updates: int):
    """[updates] arrays of KL to the target, grad norm, weight and |Adam nu| of the policy."""

    def body(st, _):
        st, m = agent.learner_update(parts, st)
        nu = optax.tree.norm(st.policy_opt[0].nu)
        return st, (m["kl_mean_to_target"], m["policy_grad_norm"], m["kl_mean_weight"], nu)

    _, out = jax.jit(lambda s: jax.lax.scan(body, s, None, length=updates))(lane_state)
    return [np.asarray(x) for x in out]


def frozen_updates(kl: np.ndarray, limit: float) -> tuple[int, int]:
    """(first update, 1-based, of the longest run of consecutive updates with the KL below
    `limit`, that run's length); (0, 0) if the KL never falls below it."""
    below = np.concatenate([[False], kl < limit, [False]])
    edges = np.flatnonzero(np.diff(below.astype(np.int8)))  # starts, ends alternating
    if not edges.size:
        return 0, 0
    starts, ends = edges[0::2], edges[1::2]
    longest = int(np.argmax(ends - starts))
    return int(starts[longest]) + 1, int(ends[longest] - starts[longest])


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workdir", required=True, help="a run's workdir with a checkpoint")
    p.add_argument("--lane", type=int, default=0)
    p.add_argument("--updates", type=int, default=3000)
    p.add_argument("--weights", default="1000", help="forced mean KL weights, comma-separated")
    p.add_argument("--clips", default="0,10", help="policy_grad_clip values (0: off)")
    p.add_argument("--normalize", default="0", help="policy_kl_normalize values (0, 1)")
    p.add_argument("--rates", default="", help="dual rates (default: the lane's own)")
    p.add_argument("--every", type=int, default=250)
    p.add_argument("--frozen-kl", type=float, default=0.1)
    args = p.parse_args(argv)
    exp, state, host = render.restore_run(args.workdir)
    num_lanes = exp.num_lanes
    # lane args.lane of every [E, ...] leaf (some physics-state leaves are empty: kept as they are)
    pick = lambda x: x[args.lane] if x.ndim and x.shape[0] == num_lanes else x
    lane = jax.tree.map(pick, state)
    clips = [float(c) for c in args.clips.split(",")]
    norms = [float(n) for n in args.normalize.split(",")]
    compiled = dict(policy_grad_clip=max(clips), policy_kl_normalize=max(norms))
    parts = agent.build(dataclasses.replace(exp.agent_config, **compiled), exp.env_fns)
    print(f"{args.workdir} lane {args.lane} at chunk {host['chunk']}: learner step "
          f"{int(lane.learner_step)}, mean KL weight {float(lane.kl_weight[0]):.3g}, "
          f"{jax.devices()[0].platform}")  # fmt: skip
    variants = [("as checkpointed, clip off", lane)]
    rates = [float(r) for r in args.rates.split(",")] if args.rates else [None]
    for weight, clip, norm, rate in itertools.product(
        (float(w) for w in args.weights.split(",")), clips, norms, rates
    ):
        forced = lane.kl_weight.at[0].set(weight)
        name = f"weight {weight:g}, clip {'off' if clip == 0 else f'{clip:g}'}"
        name += ", normalised" if norm else ""
        st = lane.replace(
            kl_weight=forced, policy_grad_clip=jnp.float32(clip), kl_normalize=jnp.float32(norm)
        )
        if rate is not None:
            name += f", dual rate {rate:g}"
            st = st.replace(kl_dual_rate=jnp.float32(rate))
        variants.append((name, st))
    marks = list(range(0, args.updates, args.every)) + [args.updates - 1]
    print("| variant | update | KL to target | policy grad norm | KL weight | Adam nu norm |")
    print("|---|---|---|---|---|---|")
    for name, st in variants:
        kl, grad, weight, nu = run_updates(parts, st, args.updates)
        for i in marks:
            print(f"| {name} | {i + 1} | {kl[i]:.3g} | {grad[i]:.3g} | {weight[i]:.3g} | "
                  f"{nu[i]:.3g} |")  # fmt: skip
        start, held = frozen_updates(kl, args.frozen_kl)
        run = f"longest run of KL < {args.frozen_kl:g}: from update {start}, {held} long"
        print(f"| {name} | {run} | | max {grad.max():.3g} | | max {nu.max():.3g} |")


if __name__ == "__main__":
    main()
