"""Benchmark: Warp physics with and without hebijax.warp_ffi's fast FFI entry, and a digest.

Runs B lanes of a creature's env (Warp physics) for T control steps of fixed random set-points in
one jitted scan, and prints the median wall time per control step and a SHA-256 digest of every
step's observations, qpos and qvel. `HEBIJAX_WARP_FAST_KEY` (0 or 1) picks Warp's own FFI handler
or the fast entry for the whole process (Warp binds its handler when MJX first makes a callable),
so an A/B is two processes; the times say what the host's key costs, and the fast entry's
calls by path say whether it engaged. On the CPU it never does (Warp's CPU path captures no
graphs): both runs are Warp's own handler there.

Usage:
    HEBIJAX_WARP_FAST_KEY=1 python benchmarks/warp_fast_key.py [--creature daisy4] [--batch 3]
        [--steps 200] [--reps 3] [--no-write]
Appends a dated section to benchmarks/RESULTS.md unless --no-write.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import time

import common
import jax
import jax.numpy as jnp
import numpy as np

from hebijax import creatures, warp_ffi
from hebijax import env as henv


def rollout_fn(creature, cfg, batch: int, steps: int):
    """jit(() -> (obs [T, B, O], qpos [T, B, nq], qvel [T, B, nv])) of fixed set-points."""
    keys = jax.random.split(jax.random.key(0), batch)
    low, high = np.asarray(creature.spec.action_low), np.asarray(creature.spec.action_high)
    u = np.asarray(jax.random.uniform(jax.random.key(1), (steps, batch, creature.spec.act_dim)))
    actions = jnp.asarray(low + (high - low) * u)  # [T, B, A]

    def rollout():
        s, _, _ = jax.vmap(lambda k: henv.reset(creature, cfg, k))(keys)

        def body(s, a):
            s, obs, _, _ = jax.vmap(lambda s_, a_: henv.step(creature, cfg, s_, a_))(s, a)
            return s, (obs, s.data.qpos, s.data.qvel)

        return jax.lax.scan(body, s, actions)[1]

    return jax.jit(rollout)


def digest(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a)).tobytes())
    return h.hexdigest()[:16]


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--creature", default="daisy4", help="a creature of hebijax.creatures")
    p.add_argument("--batch", type=int, default=3, help="lanes B")
    p.add_argument("--steps", type=int, default=200, help="control steps T per timed rollout")
    p.add_argument("--reps", type=int, default=3, help="timed rollouts (after one untimed)")
    p.add_argument("--no-write", action="store_true", help="print only, do not touch RESULTS.md")
    p.add_argument("--json", default="", help="also write ms, entry and paths to this JSON file")
    args = p.parse_args(argv)
    for field in ("batch", "steps", "reps"):
        if getattr(args, field) < 1:
            p.error(f"--{field}={getattr(args, field)}: need >= 1")
    return args


def main(argv=None) -> None:
    args = parse(argv)
    fast = warp_ffi.install_from_env()
    creature = creatures.with_physics_impl(creatures.load(args.creature), "warp", worlds=args.batch)
    fn = rollout_fn(creature, henv.EnvConfig(), args.batch, args.steps)
    first = jax.block_until_ready(fn())  # compile, Warp's module load and graph captures
    times = []
    for _ in range(args.reps):
        start = time.perf_counter()
        out = jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    same = digest(out) == digest(first)
    drift = max(
        float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
        for a, b in zip(out, first, strict=True)
    )
    ms = 1e3 * float(np.median(times)) / args.steps
    entry = "fast entry (hebijax.warp_ffi)" if fast else "Warp's own handler"
    paths = ", ".join(f"{k} {v}" for k, v in sorted(warp_ffi.STATS.items())) or "none counted"
    if warp_ffi.LAYOUT_SEEN:
        paths += f" (first uneven struct spacing, bytes: {warp_ffi.LAYOUT_SEEN})"
    body = common.markdown_table(
        ["creature", "B", "FFI entry", "ms / control step (median)", "digest", "repeatable",
         "max abs diff to the untimed rollout", "calls by path (fast entry)"],
        [[args.creature, args.batch, entry, ms, digest(out), same, drift, paths]],
    )  # fmt: skip
    body += (
        f"\n\n{args.steps} control steps of fixed random set-points per rollout, {args.reps} "
        "timed after one untimed; digest: SHA-256 of every step's obs, qpos and qvel, compared "
        "with the untimed rollout's (on the GPU Warp's rollouts are not bitwise repeatable in "
        "one process, session 40, so equal digests across entries are not expected there; the "
        "fast entry launches Warp's own graphs, `tests/test_warp_ffi.py`). "
        f"{warp_ffi.ENV_VAR}={os.environ.get(warp_ffi.ENV_VAR, '(unset)')}."
    )
    common.emit("Warp FFI entry A/B (warp_fast_key.py)", body, args.no_write)
    if args.json:  # for a shell script's decision (benchmarks/gpu_walk.sh)
        with open(args.json, "w") as f:
            json.dump({"ms": ms, "fast_entry": bool(fast), "paths": dict(warp_ffi.STATS)}, f)


if __name__ == "__main__":
    main()
